//! `stl_robustness` and `stl_satisfied` over a partitioned Parquet dataset
//! equal, row for row and bit for bit, what stlc's streaming monitor (the
//! engine of `stlc monitor`) gives for each log read as CSV; undecided steps
//! are NULL; bad arguments are plan errors.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use datafusion::arrow::array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
use datafusion::arrow::datatypes::{DataType, Field, Schema};
use datafusion::parquet::arrow::ArrowWriter;
use datafusion::prelude::SessionContext;

// Every kind of predicate: affine, a product of states, `abs`, a term as a formula.
const SPEC: &str = "model m { state x, y; }\nspec s = G[0,3] x >= 0 & F[0,4] y > 1 & (x > 0.5 U[1,3] y >= 2) & G[0,2] (x * y - 0.25 | abs(x - y) <= 1.5);\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stlc-datafusion-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Log `i`: `n` steps of (x, y), pseudo-random with two decimals.
fn samples(i: u64, n: usize) -> Vec<(f64, f64)> {
    let mut s = i.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 400) as f64 / 100.0 - 0.5
    };
    (0..n).map(|_| (next(), next())).collect()
}

/// Two logs per file, rows shuffled (ORDER BY must put them in time order).
fn write_dataset(dir: &Path, logs: &[(String, Vec<(f64, f64)>)]) {
    let schema = Arc::new(Schema::new(vec![Field::new("log", DataType::Utf8, false), Field::new("t", DataType::Int64, false), Field::new("x", DataType::Float64, false), Field::new("y", DataType::Float64, false)]));
    for (f, pair) in logs.chunks(2).enumerate() {
        let mut rows: Vec<(&str, i64, f64, f64)> = pair.iter().flat_map(|(name, s)| s.iter().enumerate().map(move |(k, (x, y))| (name.as_str(), k as i64, *x, *y))).collect();
        rows.reverse();
        let batch = RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(StringArray::from(rows.iter().map(|r| r.0).collect::<Vec<_>>())),
                Arc::new(Int64Array::from(rows.iter().map(|r| r.1).collect::<Vec<_>>())),
                Arc::new(Float64Array::from(rows.iter().map(|r| r.2).collect::<Vec<_>>())),
                Arc::new(Float64Array::from(rows.iter().map(|r| r.3).collect::<Vec<_>>())),
            ],
        )
        .unwrap();
        let mut w = ArrowWriter::try_new(std::fs::File::create(dir.join(format!("part-{f}.parquet"))).unwrap(), schema.clone(), None).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
    }
}

/// stlc's streaming monitor on the log as a CSV text: robustness and verdict
/// per decided step.
fn reference(spec: &str, samples: &[(f64, f64)]) -> Vec<Option<(f64, bool)>> {
    use stlc::monitor::report::Session;
    use stlc::logs::text::read_text;
    use stlc::logs::{Fields, Stream};
    let analysis = stlc::driver::analyse(spec.as_bytes(), &stlc::check::Limits::default(), false);
    let program = analysis.program().unwrap();
    let s = program.spec("s").unwrap();
    let csv: String = std::iter::once("x,y\n".to_string()).chain(samples.iter().map(|(x, y)| format!("{x},{y}\n"))).collect();
    let fields = Fields { states: vec!["x".into(), "y".into()], time: None };
    let mut out = vec![None; samples.len()];
    let session = Session::new(program, s, stlc::monitor::Tail::Undecided, None);
    stlc::monitor::log::monitor_log(session, None, &Stream::rows(2), |sink| read_text(csv.as_bytes(), false, &fields, sink), &mut |step: stlc::monitor::stream::Step, _: Option<f64>| out[step.step] = Some((step.robustness, step.satisfied))).unwrap();
    out
}

#[tokio::test]
async fn the_window_functions_equal_stlcs_monitor_on_every_log() {
    let dir = scratch("window");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let data = dir.join("logs");
    std::fs::create_dir_all(&data).unwrap();
    let logs: Vec<(String, Vec<(f64, f64)>)> = (0..6).map(|i| (format!("robot-{i}"), samples(i + 1, 20 + 9 * i as usize))).collect();
    write_dataset(&data, &logs);

    let ctx = SessionContext::new().enable_url_table();
    stlc_datafusion::register(&ctx);
    let sql = format!(
        "SELECT log, t, stl_robustness('{spec}', 's', x, y) OVER (PARTITION BY log ORDER BY t) AS rho, \
         stl_satisfied('{spec}', 's', x, y) OVER (PARTITION BY log ORDER BY t) AS ok \
         FROM '{data}/*.parquet' ORDER BY log, t",
        spec = spec.display(),
        data = data.display()
    );
    let batches = ctx.sql(&sql).await.unwrap().collect().await.unwrap();
    let mut got: Vec<(String, i64, Option<f64>, Option<bool>)> = vec![];
    for b in &batches {
        let log = b.column(0).as_any().downcast_ref::<StringArray>().map(|a| (0..a.len()).map(|i| a.value(i).to_string()).collect::<Vec<_>>());
        // The log column may come back as a string view.
        let log = log.unwrap_or_else(|| {
            let a = datafusion::arrow::compute::cast(b.column(0), &DataType::Utf8).unwrap();
            let a = a.as_any().downcast_ref::<StringArray>().unwrap();
            (0..a.len()).map(|i| a.value(i).to_string()).collect()
        });
        let t = b.column(1).as_any().downcast_ref::<Int64Array>().unwrap();
        let rho = b.column(2).as_any().downcast_ref::<Float64Array>().unwrap();
        let ok = b.column(3).as_any().downcast_ref::<BooleanArray>().unwrap();
        for (i, name) in log.into_iter().enumerate() {
            got.push((name, t.value(i), (!rho.is_null(i)).then(|| rho.value(i)), (!ok.is_null(i)).then(|| ok.value(i))));
        }
    }
    assert_eq!(got.len(), logs.iter().map(|(_, s)| s.len()).sum::<usize>());
    let (mut decided, mut undecided) = (0, 0);
    for (name, s) in &logs {
        let want = reference(SPEC, s);
        let rows: Vec<_> = got.iter().filter(|r| &r.0 == name).collect();
        assert_eq!(rows.len(), s.len(), "{name}");
        for (k, (row, w)) in rows.iter().zip(&want).enumerate() {
            assert_eq!(row.1, k as i64);
            match w {
                Some((r, sat)) => {
                    assert_eq!(row.2.map(f64::to_bits), Some(r.to_bits()), "{name} step {k}");
                    assert_eq!(row.3, Some(*sat), "{name} step {k}");
                    decided += 1;
                }
                None => {
                    assert_eq!((row.2, row.3), (None, None), "{name} step {k}: undecided");
                    undecided += 1;
                }
            }
        }
    }
    // L = 4 (F[0,4]): the last four steps of each log are undecided.
    assert_eq!(undecided, 6 * 4);
    assert!(decided > 100);
}

#[tokio::test]
async fn bad_arguments_are_plan_errors() {
    let dir = scratch("errors");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    write_dataset(&dir, &[("a".into(), samples(1, 10)), ("b".into(), samples(2, 10))]);
    let ctx = SessionContext::new().enable_url_table();
    stlc_datafusion::register(&ctx);
    let run = |call: String| {
        let ctx = ctx.clone();
        let table = dir.join("part-0.parquet");
        async move {
            let sql = format!("SELECT {call} OVER (PARTITION BY log ORDER BY t) FROM '{}'", table.display());
            match ctx.sql(&sql).await {
                Ok(df) => df.collect().await.map(|_| ()).map_err(|e| e.to_string()),
                Err(e) => Err(e.to_string()),
            }
        }
    };
    let spec = spec.display();
    let cases = [
        (format!("stl_robustness('{spec}', 'nope', x, y)"), "has no spec `nope` (specs: s)"),
        (format!("stl_robustness('{spec}', 's', x)"), "spec `s` has 2 states (x, y), given 1 columns"),
        (format!("stl_robustness('{spec}', 's', x, log)"), "not a number"),
        (format!("stl_robustness('{}/missing.stl', 's', x, y)", dir.display()), "cannot read"),
        ("stl_robustness(log, 's', x, y)".to_string(), "must be a string literal"),
    ];
    for (call, wanted) in cases {
        let e = run(call.clone()).await.expect_err(&call);
        assert!(e.contains(wanted), "{call}: {e}");
    }
    std::fs::write(dir.join("bad.stl"), "model m { state x; }\nspec s = G[0,3] z >= 0;\n").unwrap();
    let e = run(format!("stl_robustness('{}/bad.stl', 's', x)", dir.display())).await.unwrap_err();
    assert!(e.contains("has errors: [E0") && e.contains("run `stlc check"), "{e}");
}

/// The `stlc-sql` command: the same query from the shell, CSV out; an error
/// is exit code 2 with DataFusion's message.
#[test]
fn the_command_runs_queries_over_files() {
    let dir = scratch("command");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let logs: Vec<(String, Vec<(f64, f64)>)> = (0..2).map(|i| (format!("r{i}"), samples(i + 10, 15))).collect();
    write_dataset(&dir, &logs);
    let run = |query: String| std::process::Command::new(env!("CARGO_BIN_EXE_stlc-sql")).arg("--csv").arg(query).output().unwrap();
    let o = run(format!("SELECT log, t, stl_satisfied('{}', 's', x, y) OVER (PARTITION BY log ORDER BY t) AS ok FROM '{}/*.parquet' ORDER BY log, t", spec.display(), dir.display()));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "log,t,ok");
    assert_eq!(lines.len(), 1 + 30);
    for (name, s) in &logs {
        let want = reference(SPEC, s);
        for (k, w) in want.iter().enumerate() {
            let cell = match w {
                Some((_, sat)) => sat.to_string(),
                None => String::new(),
            };
            assert!(lines.contains(&format!("{name},{k},{cell}").as_str()), "{name} step {k}: {out}");
        }
    }
    let o = run(format!("SELECT stl_robustness('{}', 'nope', x, y) OVER (PARTITION BY log ORDER BY t) FROM '{}/*.parquet'", spec.display(), dir.display()));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no spec `nope`"));
}
