//! Timestamped logs: CSV, JSON Lines, Parquet and Arrow IPC with irregular
//! times give, with `--time --dt`, exactly the signal of a plain per-step CSV
//! built here by an independent zero-order hold (in integer milliseconds), or
//! within rounding the one of an independent linear interpolation. Gaps,
//! nulls, NaN, truncated files and backwards time are errors or reports, never
//! silently bridged.

use std::path::{Path, PathBuf};

use super::common::{code, scratch, stlc, text};

const SPEC: &str = "model m { state x, y; }\nspec s = G[0,3] x >= 0 & F[0,4] y > 1;\n";

/// A log: times in milliseconds (irregular, sometimes on a grid point,
/// sometimes two samples at one time), x with two decimals, y whole.
struct Log {
    ms: Vec<i64>,
    x: Vec<f64>,
    y: Vec<i32>,
}

fn log(seed: u64, rows: usize) -> Log {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move |m: u64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s % m
    };
    let mut t = 1_000 + next(1000) as i64;
    let (mut ms, mut x, mut y) = (vec![], vec![], vec![]);
    for _ in 0..rows {
        ms.push(t);
        x.push((next(800) as f64 - 100.0) / 100.0);
        y.push(next(4) as i32);
        // 0 to 290 ms later, in steps of 10 ms: repeats, grid hits, skipped steps.
        t += 10 * next(30) as i64;
    }
    Log { ms, x, y }
}

/// The zero-order hold onto the 100 ms grid from the first sample: the last
/// sample at or before each grid time, up to the last sample.
fn hold(l: &Log) -> Vec<(f64, f64)> {
    let (t0, last) = (l.ms[0], *l.ms.last().unwrap());
    (0..).map(|k| t0 + 100 * k).take_while(|t| *t <= last).map(|t| l.ms.iter().rposition(|m| *m <= t).unwrap()).map(|i| (l.x[i], l.y[i] as f64)).collect()
}

/// Linear interpolation onto the same grid.
fn linear(l: &Log) -> Vec<(f64, f64)> {
    let (t0, last) = (l.ms[0], *l.ms.last().unwrap());
    (0..)
        .map(|k| t0 + 100 * k)
        .take_while(|t| *t <= last)
        .map(|t| {
            let i = l.ms.iter().rposition(|m| *m <= t).unwrap();
            if l.ms[i] == t || i + 1 == l.ms.len() {
                return (l.x[i], l.y[i] as f64);
            }
            let w = (t - l.ms[i]) as f64 / (l.ms[i + 1] - l.ms[i]) as f64;
            (l.x[i] + w * (l.x[i + 1] - l.x[i]), l.y[i] as f64 + w * (l.y[i + 1] - l.y[i]) as f64)
        })
        .collect()
}

fn write_steps(path: &Path, steps: &[(f64, f64)]) {
    let mut s = String::from("x,y\n");
    for (x, y) in steps {
        s.push_str(&format!("{x},{y}\n"));
    }
    std::fs::write(path, s).unwrap();
}

fn write_csv(path: &Path, l: &Log) {
    let mut s = String::from("stamp,y,x\n");
    for i in 0..l.ms.len() {
        s.push_str(&format!("{},{},{}\n", l.ms[i] as f64 / 1000.0, l.y[i], l.x[i]));
    }
    std::fs::write(path, s).unwrap();
}

fn write_jsonl(path: &Path, l: &Log) {
    let mut s = String::new();
    for i in 0..l.ms.len() {
        s.push_str(&format!("{{\"header\": {{\"stamp\": {}}}, \"pose\": {{\"x\": {}, \"y\": {}}}}}\n", l.ms[i] as f64 / 1000.0, l.x[i], l.y[i]));
    }
    std::fs::write(path, s).unwrap();
}

/// `stlc monitor … --signal --format csv` without its `t` column (present
/// only with --time), so that it compares with the per-step signal.
fn signal(spec: &Path, log: &Path, extra: &[&str]) -> String {
    let mut args = vec!["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--signal", "--format", "csv"];
    args.extend_from_slice(extra);
    let o = stlc(&args);
    assert!(code(&o) <= 1, "{args:?}: {}", text(&o.stderr));
    let out = text(&o.stdout);
    if !extra.contains(&"--time") {
        return out;
    }
    out.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 4, "{l}");
            format!("{},{},{}\n", f[0], f[2], f[3])
        })
        .collect()
}

fn setup(name: &str) -> (PathBuf, PathBuf) {
    let dir = scratch(name);
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    (dir, spec)
}

#[test]
fn timestamped_text_logs_equal_an_independent_zero_order_hold() {
    let (dir, spec) = setup("logs-hold");
    for seed in 1..=6 {
        let l = log(seed, 40 + 7 * seed as usize);
        let steps = dir.join(format!("steps-{seed}.csv"));
        write_steps(&steps, &hold(&l));
        let reference = signal(&spec, &steps, &[]);
        assert!(reference.lines().count() > 20, "{reference}");
        let csv = dir.join(format!("log-{seed}.csv"));
        write_csv(&csv, &l);
        assert_eq!(signal(&spec, &csv, &["--time", "stamp", "--dt", "0.1"]), reference, "seed {seed}, CSV");
        let jsonl = dir.join(format!("log-{seed}.jsonl"));
        write_jsonl(&jsonl, &l);
        assert_eq!(signal(&spec, &jsonl, &["--time", "header.stamp", "--dt", "0.1", "--map", "x=pose.x,y=pose.y"]), reference, "seed {seed}, JSON Lines");
    }
}

#[test]
fn linear_resampling_equals_an_independent_interpolation() {
    let (dir, spec) = setup("logs-linear");
    for seed in 1..=4 {
        let l = log(seed, 50);
        let steps = dir.join(format!("steps-{seed}.csv"));
        write_steps(&steps, &linear(&l));
        let reference = signal(&spec, &steps, &[]);
        let csv = dir.join(format!("log-{seed}.csv"));
        write_csv(&csv, &l);
        let ours = signal(&spec, &csv, &["--time", "stamp", "--dt", "0.1", "--resample", "linear"]);
        assert_eq!(ours.lines().count(), reference.lines().count());
        for (a, b) in ours.lines().zip(reference.lines()).skip(1) {
            let (a, b): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
            assert_eq!((a[0], a[2]), (b[0], b[2]), "seed {seed}");
            if let (Ok(p), Ok(q)) = (a[1].parse::<f64>(), b[1].parse::<f64>()) {
                assert!((p - q).abs() < 1e-9, "seed {seed}: {p} vs {q}");
            } else {
                assert_eq!(a[1], b[1]);
            }
        }
    }
}

#[test]
fn gaps_beyond_the_limit_end_the_monitored_part_and_are_reported() {
    let (dir, spec) = setup("logs-gap");
    // 0.1 s samples for 2 s, then nothing for 3 s (30 steps), then 2 s more.
    let mut s = String::from("t,x,y\n");
    for k in (0..=20).chain(50..=70) {
        s.push_str(&format!("{},{},2\n", k as f64 / 10.0, 1.0 + k as f64));
    }
    let log = dir.join("gap.csv");
    std::fs::write(&log, s).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--time", "t", "--dt", "0.1", "--format", "json"];
        args.extend_from_slice(extra);
        let o = stlc(&args);
        (code(&o), serde_json::from_str::<serde_json::Value>(&text(&o.stdout)).unwrap_or_else(|_| panic!("{}", text(&o.stderr))))
    };
    let (exit, r) = run(&[]);
    assert_eq!(exit, 0);
    assert_eq!(r["samples"], 21, "steps up to the gap only: {r}");
    assert_eq!(r["time"]["rows"], 21);
    let gap = &r["time"]["gap"];
    assert_eq!((gap["from"].as_f64(), gap["to"].as_f64(), gap["after_row"].as_u64()), (Some(2.0), Some(5.0), Some(20)));
    assert!((gap["steps"].as_f64().unwrap() - 30.0).abs() < 1e-9);
    let o = stlc(&["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--time", "t", "--dt", "0.1"]);
    assert!(text(&o.stdout).contains("gap of 30.0 steps between t = 2 s and t = 5 s (after row 21)"), "{}", text(&o.stdout));
    // A larger limit bridges it by hold.
    let (_, r) = run(&["--max-gap", "30"]);
    assert_eq!((r["samples"].as_u64(), r["time"]["gap"].is_null()), (Some(71), true), "{r}");
}

#[test]
fn time_errors_name_the_row() {
    let (dir, spec) = setup("logs-time-errors");
    let log = dir.join("back.csv");
    std::fs::write(&log, "t,x,y\n0.0,1,2\n0.1,1,2\n0.05,1,2\n").unwrap();
    let check = |args: &[&str], exit: i32, wanted: &[&str]| {
        let mut full = vec!["--message-format", "json", "monitor", spec.to_str().unwrap(), log.to_str().unwrap()];
        full.extend_from_slice(args);
        let o = stlc(&full);
        assert_eq!(code(&o), exit, "{args:?}: {}", text(&o.stderr));
        for w in wanted {
            assert!(text(&o.stderr).contains(w), "{args:?}: no {w} in {}", text(&o.stderr));
        }
    };
    check(&["--time", "t", "--dt", "0.1"], 2, &["E0502", "time goes backwards at row 3"]);
    check(&["--time", "stamp", "--dt", "0.1"], 2, &["E0501", "no time column `stamp`"]);
    check(&["--time", "t"], 2, &["E0601", "needs the spec's step in seconds: --dt", "step 0.1;"]);
    check(&["--dt", "0.1"], 2, &["E0601", "--dt needs --time"]);
    check(&["--time", "t", "--dt", "-1"], 2, &["E0601", "positive"]);
    check(&["--time", "t", "--dt", "0.1", "--max-gap", "0"], 2, &["E0601", "--max-gap"]);
}

/// A line longer than 16 MiB is an error with its line number, not a buffer
/// grown without end; the rows before it are monitored (their signal is out).
#[test]
fn an_overlong_line_is_an_error() {
    let (dir, spec) = setup("logs-long-line");
    let log = dir.join("long.csv");
    let mut text_log = b"x,y\n1,2\n3,4\n".to_vec();
    text_log.resize(text_log.len() + (17 << 20), b'5');
    std::fs::write(&log, &text_log).unwrap();
    let o = stlc(&["--message-format", "json", "monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--signal", "--format", "csv"]);
    assert_eq!(code(&o), 2, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("E0501") && text(&o.stderr).contains("line 4 is longer than 16 MiB"), "{}", text(&o.stderr));
    assert!(text(&o.stdout).starts_with("k,robustness,verdict\n"), "{}", text(&o.stdout));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn timestamps_are_shown_in_utc() {
    use stlc::emit::report::log_time;
    use stlc::logs::Clock;
    // Checked against GNU date: `date -u -d @951782400.25 +%FT%T.%3NZ`.
    assert_eq!(log_time(0.0, Clock::Timestamp), "1970-01-01T00:00:00.000Z");
    assert_eq!(log_time(951_782_400.25, Clock::Timestamp), "2000-02-29T00:00:00.250Z");
    assert_eq!(log_time(1_797_235_458.1, Clock::Timestamp), "2026-12-14T08:04:18.100Z");
    assert_eq!(log_time(-1.0, Clock::Timestamp), "1969-12-31T23:59:59.000Z");
    assert_eq!(log_time(4_102_444_800.000_123, Clock::Timestamp), "2100-01-01T00:00:00.000123Z");
    assert_eq!(log_time(12.5, Clock::Seconds), "12.5 s");
}

/// Parquet and Arrow IPC logs written by pyarrow (`tests/data/logs/columnar/make.py`):
/// an independent writer, with every codec, page version, encoding and layout
/// stlc reads.
mod columnar {

    use super::*;

    fn fixture(name: &str) -> PathBuf {
        super::super::common::root().join("tests/data/logs/columnar").join(name)
    }

    #[test]
    fn parquet_and_arrow_logs_equal_an_independent_zero_order_hold() {
        let (dir, spec) = setup("logs-columnar");
        let args = ["--time", "time", "--dt", "0.1", "--map", "x=pose.x,y=pose.y"];
        // Seed 1: Snappy, v1 pages, dictionaries, row groups of 16; 2: zstd, v2
        // pages of a few values, plain; 3: gzip, v2, BYTE_STREAM_SPLIT seconds,
        // INT96 timestamps; 4: LZ4_RAW, DELTA_BINARY_PACKED, columns of other
        // layouts around (strings, lists, a dictionary, views). Arrow: plain,
        // LZ4-frame and zstd buffers.
        for seed in 1..=4 {
            let l = log(seed, 60);
            let steps = dir.join(format!("steps-{seed}.csv"));
            write_steps(&steps, &hold(&l));
            let reference = signal(&spec, &steps, &[]);
            for time in ["ts", "seconds"] {
                for ext in ["parquet", "arrow", "arrows"] {
                    let log = fixture(&format!("log-{seed}-{time}.{ext}"));
                    assert_eq!(signal(&spec, &log, &args), reference, "{}", log.display());
                }
            }
        }
        // Rows as steps, without a time column, read the same as CSV.
        let l = log(1, 60);
        let steps = dir.join("steps.csv");
        write_steps(&steps, &l.x.iter().zip(&l.y).map(|(x, y)| (*x, *y as f64)).collect::<Vec<_>>());
        for ext in ["parquet", "arrows"] {
            assert_eq!(signal(&spec, &fixture(&format!("log-1-seconds.{ext}")), &["--map", "x=pose.x,y=pose.y"]), signal(&spec, &steps, &[]));
        }
    }

    #[test]
    fn every_numeric_type_reads_as_the_same_numbers_in_text() {
        let (_, spec) = setup("logs-columnar-types");
        let csv = fixture("types.csv");
        let header = std::fs::read_to_string(&csv).unwrap();
        let columns: Vec<&str> = header.lines().next().unwrap().split(',').filter(|c| *c != "elapsed").collect();
        assert_eq!(columns.len(), 16);
        for column in columns {
            let map = format!("x={column},y=f64");
            let reference = signal(&spec, &csv, &["--map", &map]);
            for file in ["types.parquet", "types-int-decimals.parquet", "types.arrow"] {
                assert_eq!(signal(&spec, &fixture(file), &["--map", &map]), reference, "{file}, column {column}");
            }
        }
        // A duration is a time column (Parquet knows it from the stored Arrow schema).
        let timed = ["--time", "elapsed", "--dt", "0.5", "--map", "x=f32,y=i16"];
        let reference = signal(&spec, &csv, &timed);
        for file in ["types.parquet", "types.arrow"] {
            assert_eq!(signal(&spec, &fixture(file), &timed), reference, "{file}");
        }
    }

    #[test]
    fn nulls_nan_truncation_and_types_are_errors_with_row_and_column() {
        let (dir, spec) = setup("logs-columnar-bad");
        let check = |path: &Path, map: &str, wanted: &[&str]| {
            let o = stlc(&["--message-format", "json", "monitor", spec.to_str().unwrap(), path.to_str().unwrap(), "--map", map]);
            assert_eq!(code(&o), 2, "{}", text(&o.stderr));
            for w in wanted {
                assert!(text(&o.stderr).contains(w), "no {w} in {}", text(&o.stderr));
            }
        };
        // The null is in the second row group: its row counts from the log's start.
        let null = fixture("null.parquet");
        check(&null, "", &["E0501", "row 12, column `x`: null"]);
        let nan = fixture("nan.parquet");
        check(&nan, "", &["E0501", "row 2, column `x`: NaN is not a finite number"]);
        check(&nan, "x=name", &["E0501", "column `name` has type BYTE_ARRAY (STRING), not a number"]);
        check(&nan, "x=nope", &["E0501", "no column `nope`"]);
        check(&nan, "x=x.inner", &["E0501", "no column `x.inner`: `x` is a DOUBLE, not a struct"]);
        check(&nan, "x=nope", &["(columns: x, y, name)"]);
        // A null struct is a null field, in both formats.
        check(&fixture("null-parent.parquet"), "x=pose.x,y=pose.y", &["E0501", "row 3, column `pose.x`: null"]);
        check(&fixture("null-parent.arrow"), "x=pose.x,y=pose.y", &["E0501", "row 3, column `pose.x`: null"]);
        check(&fixture("log-4-ts.arrow"), "x=name,y=pose.y", &["E0501", "column `name` has type Utf8, not a number"]);
        check(&fixture("log-4-ts.arrow"), "x=label,y=pose.y", &["E0501", "column `label` has type Dictionary(Utf8), not a number"]);
        check(&fixture("log-4-ts.parquet"), "x=pair,y=pose.y", &["E0501", "column `pair` has type a group (LIST), not a number"]);
        check(&fixture("types.parquet"), "x=elapsed,y=f64", &["E0501", "column `elapsed` has type INT64, not a number"]);
        let whole = std::fs::read(&null).unwrap();
        for cut in [whole.len() / 2, whole.len() - 1, 3] {
            let truncated = dir.join("truncated.parquet");
            std::fs::write(&truncated, &whole[..cut]).unwrap();
            check(&truncated, "", &["E0501", "cannot read the Parquet log"]);
        }
        // Every byte of a log flipped in turn: an error or rows, never a panic.
        for name in ["log-2-ts.parquet", "log-4-ts.arrows"] {
            let whole = std::fs::read(fixture(name)).unwrap();
            let corrupt = dir.join(name);
            for at in (0..whole.len()).step_by(whole.len() / 40) {
                let mut bytes = whole.clone();
                bytes[at] ^= 0xA5;
                std::fs::write(&corrupt, &bytes).unwrap();
                let o = stlc(&["monitor", spec.to_str().unwrap(), corrupt.to_str().unwrap(), "--map", "x=pose.x,y=pose.y"]);
                assert!(code(&o) <= 2 && !text(&o.stderr).contains("panicked"), "{name}, byte {at}: {}", text(&o.stderr));
            }
        }
        // Found by fuzzing: a block length of 4 GB in a 2 KB file, which an
        // Arrow reader would allocate before reading.
        let huge = super::super::common::root().join("tests/data/logs/huge-block-length.arrow");
        check(&huge, "x=pose.x,y=pose.y", &["E0501", "a block of 320 + 4294968416 bytes at 336 in a file of 2272"]);
        // Found by fuzzing: a dictionary page claiming 2·10^9 doubles in 320
        // bytes, which a Parquet decoder would allocate (16 GB) before decoding.
        let dictionary = super::super::common::root().join("tests/data/logs/huge-dictionary.parquet");
        check(&dictionary, "x=pose.x,y=pose.y", &["E0501", "cannot read the Parquet log: column `pose.x`"]);
        // Found by fuzzing: a bit-packed run of 2^60 groups of 0-bit values,
        // whose value count overflowed.
        let overflow = super::super::common::root().join("tests/data/logs/rle-run-overflow.parquet");
        let o = stlc(&["monitor", spec.to_str().unwrap(), overflow.to_str().unwrap(), "--time", "time", "--dt", "0.1", "--map", "x=pose.x,y=pose.y"]);
        assert!(code(&o) <= 2 && !text(&o.stderr).contains("panicked") && !text(&o.stderr).contains("E0604"), "{}", text(&o.stderr));
        // Found by fuzzing: a dictionary-encoded page without its dictionary
        // page, on which the parquet crate panics: caught, the file's E0501.
        let no_dictionary = super::super::common::root().join("tests/data/logs/dictionary-page-missing.parquet");
        let o = stlc(&["monitor", spec.to_str().unwrap(), no_dictionary.to_str().unwrap(), "--time", "time", "--dt", "0.1", "--map", "x=pose.x,y=pose.y"]);
        assert_eq!(code(&o), 2);
        assert!(text(&o.stderr).contains("E0501") && text(&o.stderr).contains("malformed") && !text(&o.stderr).contains("panicked"), "{}", text(&o.stderr));
        let malformed = super::super::common::root().join("tests/data/logs/malformed-column-range.parquet");
        check(&malformed, "x=pose.x,y=pose.y", &["E0501", "cannot read the Parquet log"]);
        let o = stlc(&["monitor", spec.to_str().unwrap(), malformed.to_str().unwrap(), nan.to_str().unwrap(), "--format", "json"]);
        assert_eq!(code(&o), 2);
        assert!(text(&o.stderr).is_empty(), "no panic message: {}", text(&o.stderr));
        let r: serde_json::Value = serde_json::from_str(&text(&o.stdout)).unwrap();
        assert_eq!(r["summary"]["unreadable"], 2, "{r}");
        let arrow = dir.join("garbage.arrow");
        std::fs::write(&arrow, b"ARROW1 and then nothing").unwrap();
        check(&arrow, "", &["E0501", "cannot read the Arrow log"]);
    }

    #[test]
    fn parquet_and_arrow_from_every_writer_read_as_pyarrow_reads_them() {
        // tests/data/logs/writers: Parquet from pyarrow, pandas (pyarrow and
        // fastparquet engines), fastparquet, Polars and DuckDB; Arrow IPC files
        // and streams from pyarrow, pandas and Polars. expected/ is pyarrow's
        // read, times and decimals converted exactly (make.py). Bit for bit.
        let dir = super::super::common::root().join("tests/data/logs/writers");
        let mut logs = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let log = entry.unwrap().path();
            let ext = log.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
            let suffix = match ext.as_str() {
                "parquet" => "",
                "arrow" => "-file",
                "arrows" => "-stream",
                _ => continue,
            };
            let name = format!("{}{suffix}", log.file_stem().unwrap().to_string_lossy());
            let expected = std::fs::read_to_string(dir.join("expected").join(format!("{name}.csv"))).unwrap();
            let mut lines = expected.lines();
            let columns: Vec<String> = lines.next().unwrap().split(',').skip(1).map(str::to_string).collect();
            let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').skip(1).map(|v| v.parse().unwrap()).collect()).collect();
            let info = stlc(&["inspect", log.to_str().unwrap(), "--format", "json"]);
            let info: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
            let kind = |c: &str| info["columns"].as_array().unwrap().iter().find(|i| i["name"] == c).unwrap_or_else(|| panic!("{name}: inspect lists no {c}: {info}"))["kind"].as_str().unwrap().to_string();
            let is_time = |c: &str| kind(c).contains("TIMESTAMP") || kind(c) == "INT96" || kind(c).starts_with("Timestamp");
            let states: Vec<usize> = (0..columns.len()).filter(|i| !is_time(&columns[*i])).collect();
            let read = |states: &[usize], time: Option<usize>| {
                let paths: Vec<&str> = states.iter().map(|i| columns[*i].as_str()).collect();
                let mut args = vec!["inspect", log.to_str().unwrap(), "--samples"];
                let joined = paths.join(",");
                args.push(&joined);
                if let Some(t) = time {
                    args.extend(["--time", columns[t].as_str()]);
                }
                let o = stlc(&args);
                assert_eq!(code(&o), 0, "{name}: {}", text(&o.stderr));
                text(&o.stdout).lines().skip(1).map(|l| l.split(',').skip(1).map(|v| v.parse::<f64>().unwrap()).collect::<Vec<f64>>()).collect::<Vec<_>>()
            };
            let got = read(&states, None);
            assert_eq!(got.len(), rows.len(), "{name}");
            for (r, (g, e)) in got.iter().zip(&rows).enumerate() {
                for (k, i) in states.iter().enumerate() {
                    assert_eq!(g[k].to_bits(), e[*i].to_bits(), "{name}, row {r}, column {}: stlc {}, pyarrow {}", columns[*i], g[k], e[*i]);
                }
            }
            for t in (0..columns.len()).filter(|i| is_time(&columns[*i])) {
                let got = read(&states[..1], Some(t));
                for (r, (g, e)) in got.iter().zip(&rows).enumerate() {
                    assert_eq!(g[0].to_bits(), e[t].to_bits(), "{name}, row {r}, time column {}: stlc {}, pyarrow {}", columns[t], g[0], e[t]);
                }
            }
            logs += 1;
        }
        assert!(logs >= 49, "{logs} logs");
        // Arrow: union columns before the states, in metadata V4 (a validity
        // buffer each) and V5 (none), as pyarrow writes them.
        // Arrow: a dictionary-encoded state (file: one dictionary; stream:
        // dictionaries batch by batch) reads as the plain column beside it.
        for f in ["dictionary.arrow", "dictionary-deltas.arrows"] {
            let o = stlc(&["inspect", fixture(f).to_str().unwrap(), "--samples", "x,y"]);
            assert_eq!(code(&o), 0, "{f}: {}", text(&o.stderr));
            for line in text(&o.stdout).lines().skip(1) {
                let cells: Vec<&str> = line.split(',').collect();
                assert_eq!(cells[1], cells[2], "{f}: {line}");
            }
            assert_eq!(text(&o.stdout).lines().count(), 9, "{f}");
        }
        // Arrow: a flattened name with a dot, quoted, beside a struct's field.
        let o = stlc(&["inspect", fixture("dotted.arrow").to_str().unwrap(), "--samples", "\"pose.x\",pose.y"]);
        assert_eq!(text(&o.stdout).lines().skip(1).collect::<Vec<_>>(), ["0,1,3", "1,2,4"], "{}", text(&o.stderr));
        for v in ["v4", "v5"] {
            let log = fixture(&format!("unions-{v}.arrow"));
            let o = stlc(&["inspect", log.to_str().unwrap(), "--samples", "x,y"]);
            assert_eq!(text(&o.stdout), "row,x,y\n0,1,4\n1,2,5\n2,3,6\n", "{v}: {}", text(&o.stderr));
        }
        // A flattened name with a dot reads quoted, and unquoted where no struct has that path.
        let dotted = dir.join("pandas-pyarrow-dotted.parquet");
        let o = stlc(&["inspect", dotted.to_str().unwrap(), "--samples", "pose.x"]);
        let q = stlc(&["inspect", dotted.to_str().unwrap(), "--samples", "\"pose.x\""]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        assert_eq!(text(&o.stdout).lines().skip(1).collect::<Vec<_>>(), text(&q.stdout).lines().skip(1).collect::<Vec<_>>());
        let spec = super::super::common::root().join("tests/data/logs/writers/../../../../specs/robot_monitoring.stl");
        let o = stlc(&["monitor", spec.to_str().unwrap(), dotted.to_str().unwrap(), "--time", "time", "--dt", "0.1", "--map", "x=\"pose.x\",y=pose.y"]);
        assert_ne!(code(&o), 2, "{}", text(&o.stderr));
    }
}

#[test]
fn a_sample_at_a_steps_time_is_its_value_under_linear_resampling_too() {
    // Unix times: a row logged at each step's time t_0 + k·dt (as the report
    // prints it) is that step's value, hold or linear, bit for bit; an
    // interpolation weight taken from times relative to t_0 would be ~1e-6
    // off zero (the 0.2 µs rounding of the absolute times).
    let (dir, spec) = setup("logs-linear-on-grid");
    let log = dir.join("on-grid.csv");
    let rows: String = (0..40).map(|k| format!("{},{},{}\n", 1_700_000_000.0 + k as f64 * 0.1, 1.0 + 0.37 * k as f64, 2.0 - 0.011 * k as f64)).collect();
    std::fs::write(&log, format!("t,x,y\n{rows}")).unwrap();
    let hold = signal(&spec, &log, &["--time", "t", "--dt", "0.1"]);
    assert!(hold.lines().count() > 30, "{hold}");
    assert_eq!(signal(&spec, &log, &["--time", "t", "--dt", "0.1", "--resample", "linear"]), hold);
}

#[test]
fn one_path_grammar_for_nested_and_flattened_fields() {
    // The same samples as nested objects, as flattened `pose.x` keys, and as
    // CSV: `pose.x` finds either JSON layout (a struct path first, then the
    // flattened name, as Parquet and Arrow columns are found); `"pose.x"`,
    // quoted, is the flattened key only.
    let (dir, spec) = setup("logs-path-grammar");
    let samples: Vec<(f64, f64)> = (0..12).map(|k| (0.5 * k as f64 - 1.0, (k % 5) as f64)).collect();
    let csv = dir.join("steps.csv");
    std::fs::write(&csv, std::iter::once("x,y\n".to_string()).chain(samples.iter().map(|(x, y)| format!("{x},{y}\n"))).collect::<String>()).unwrap();
    let nested = dir.join("nested.jsonl");
    std::fs::write(&nested, samples.iter().map(|(x, y)| format!("{{\"pose\":{{\"x\":{x}}},\"y\":{y}}}\n")).collect::<String>()).unwrap();
    let flat = dir.join("flat.jsonl");
    std::fs::write(&flat, samples.iter().map(|(x, y)| format!("{{\"pose.x\":{x},\"y\":{y}}}\n")).collect::<String>()).unwrap();
    let reference = signal(&spec, &csv, &[]);
    assert_eq!(signal(&spec, &nested, &["--map", "x=pose.x"]), reference);
    assert_eq!(signal(&spec, &flat, &["--map", "x=pose.x"]), reference);
    assert_eq!(signal(&spec, &flat, &["--map", "x=\"pose.x\""]), reference);
    let o = stlc(&["monitor", spec.to_str().unwrap(), nested.to_str().unwrap(), "--map", "x=\"pose.x\""]);
    assert_eq!(code(&o), 2, "quoted, the name is one key: the nested layout has none");
    assert!(text(&o.stderr).contains("no field `\"pose.x\"`"), "{}", text(&o.stderr));
}
