//! Writes the example fleet: `cargo run --example make_fleet -- examples/fleet/logs`.
//!
//! Five rovers drive from the yard's corner to the dock, logged as Parquet with
//! irregular timestamps (10 Hz with ±30 ms jitter and about 3 % of messages
//! dropped), a millisecond UTC `time`, the position as a struct `pose { x, y }`
//! and `speed` as a 32-bit float. Rover 4 speeds (2.4 m/s for a few seconds):
//! it breaks the mission's speed limit; the others satisfy the mission. The output
//! is deterministic (a fixed pseudo-random sequence).

use std::sync::Arc;

use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch, StructArray, TimestampMillisecondArray};
use arrow_schema::{DataType, Field, Fields, Schema, TimeUnit};
use parquet::arrow::ArrowWriter;

/// A small linear congruential generator: the same logs on every machine.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "examples/fleet/logs".into());
    std::fs::create_dir_all(&out).expect("create the output directory");
    for rover in 1..=5u64 {
        let mut rng = Lcg(rover * 7919);
        // 2026-12-14 08:00 UTC, a minute apart.
        let start_ms: i64 = 1_797_235_200_000 + rover as i64 * 60_000;
        let (mut x, mut y) = (5.0 + rng.next(), 5.0 + rng.next());
        let (dock_x, dock_y) = (44.0 + 2.0 * rng.next(), 24.0 + 2.0 * rng.next());
        let (mut times, mut xs, mut ys, mut speeds) = (vec![], vec![], vec![], vec![]);
        let mut t = 0.0f64;
        let mut last = 0.0f64;
        while t < 66.0 {
            let dist = ((dock_x - x).powi(2) + (dock_y - y).powi(2)).sqrt();
            let mut speed = if dist > 0.05 { 1.5 + 0.2 * (rng.next() - 0.5) } else { 0.0 };
            if rover == 4 && (18.0..22.0).contains(&t) {
                speed = 2.4;
            }
            let step = (t - last).max(0.0);
            last = t;
            let travel = (speed * step).min(dist);
            if dist > 0.0 {
                x += (dock_x - x) / dist * travel;
                y += (dock_y - y) / dist * travel;
            }
            // About 3 % of the messages never arrive.
            if rng.next() > 0.03 {
                times.push(start_ms + (t * 1000.0).round() as i64);
                xs.push(x);
                ys.push(y);
                speeds.push(speed as f32);
            }
            t += 0.1 + 0.06 * (rng.next() - 0.5);
        }
        let pose_fields = Fields::from(vec![Field::new("x", DataType::Float64, false), Field::new("y", DataType::Float64, false)]);
        let pose = StructArray::new(pose_fields.clone(), vec![Arc::new(Float64Array::from(xs)) as ArrayRef, Arc::new(Float64Array::from(ys))], None);
        let schema = Arc::new(Schema::new(vec![
            Field::new("time", DataType::Timestamp(TimeUnit::Millisecond, Some("UTC".into())), false),
            Field::new("pose", DataType::Struct(pose_fields), false),
            Field::new("speed", DataType::Float32, false),
        ]));
        let columns: Vec<ArrayRef> = vec![Arc::new(TimestampMillisecondArray::from(times).with_timezone("UTC")), Arc::new(pose), Arc::new(Float32Array::from(speeds))];
        let batch = RecordBatch::try_new(schema.clone(), columns).expect("a consistent batch");
        let path = format!("{out}/rover-{rover:02}.parquet");
        let file = std::fs::File::create(&path).expect("create the log");
        let mut writer = ArrowWriter::try_new(file, schema, None).expect("a Parquet writer");
        writer.write(&batch).expect("write the batch");
        writer.close().expect("finish the file");
        println!("{path}: {} rows", batch.num_rows());
    }
}
