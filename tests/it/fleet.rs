//! Fleets: `stlc monitor FILE LOG…` over directories and globs, in parallel,
//! with a report row per log whose verdict is known by construction, counts in
//! the summary, and the exit code of the worst log. The shipped example fleet
//! runs as the README shows it.

use std::path::Path;

use super::common::{code, scratch, stlc, text};

const SPEC: &str = "model m { state x, y; }\nspec s = G[0,5] x >= 0 & F[0,5] y > 1;\n";

/// A log of 12 steps; when `violate`, x goes negative at step 3 only.
fn samples(i: usize, violate: bool) -> Vec<(f64, f64)> {
    (0..12).map(|k| (if violate && k == 3 { -0.5 } else { 1.0 + ((i + k) % 3) as f64 }, if k == 4 { 2.0 } else { 0.5 })).collect()
}

fn write(path: &Path, rows: &[(f64, f64)]) {
    let body: String = match path.extension().and_then(|e| e.to_str()) {
        Some("jsonl") => rows.iter().map(|(x, y)| format!("{{\"x\": {x}, \"y\": {y}}}\n")).collect(),
        _ => std::iter::once("x,y\n".to_string()).chain(rows.iter().map(|(x, y)| format!("{x},{y}\n"))).collect(),
    };
    std::fs::write(path, body).unwrap();
}

/// `n` logs under `dir` (CSV and JSON Lines, some in a subdirectory); every
/// seventh violates. Their expected verdicts by file name.
fn fleet(dir: &Path, n: usize) -> Vec<(String, &'static str)> {
    std::fs::create_dir_all(dir.join("night")).unwrap();
    (0..n)
        .map(|i| {
            let name = if i % 2 == 0 { format!("log-{i:03}.csv") } else { format!("night/log-{i:03}.jsonl") };
            let violate = i % 7 == 3;
            write(&dir.join(&name), &samples(i, violate));
            (name, if violate { "violated" } else { "satisfied" })
        })
        .collect()
}

fn report(args: &[&str]) -> (i32, serde_json::Value, String) {
    let o = stlc(args);
    let v = serde_json::from_str(&text(&o.stdout)).unwrap_or_else(|e| panic!("{e}: {}{}", text(&o.stdout), text(&o.stderr)));
    (code(&o), v, text(&o.stderr))
}

#[test]
fn a_directory_of_logs_gives_a_row_per_log_and_the_worst_exit_code() {
    let dir = scratch("fleet-dir");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let logs = dir.join("logs");
    let expected = fleet(&logs, 240);
    // Not a log: skipped in a directory walk.
    std::fs::write(logs.join("README.txt"), "notes").unwrap();
    let (spec_s, logs_s) = (spec.to_str().unwrap(), logs.to_str().unwrap());
    let (exit, r, stderr) = report(&["monitor", spec_s, logs_s, "--format", "json", "--jobs", "3"]);
    assert_eq!(exit, 1, "violations, nothing unreadable");
    assert_eq!(stderr, "", "no progress bar when stderr is not a terminal");
    let violated = expected.iter().filter(|(_, v)| *v == "violated").count();
    let s = &r["summary"];
    assert_eq!((s["logs"].as_u64(), s["violated"].as_u64(), s["satisfied"].as_u64(), s["unreadable"].as_u64()), (Some(240), Some(violated as u64), Some(240 - violated as u64), Some(0)));
    let rows = r["logs"].as_array().unwrap();
    for (name, verdict) in &expected {
        let row = rows.iter().find(|row| row["log"].as_str().unwrap().ends_with(name.as_str())).unwrap_or_else(|| panic!("no row for {name}"));
        assert_eq!(row["status"], *verdict, "{name}: {row}");
        assert_eq!(row["samples"], 12);
        if *verdict == "violated" {
            assert_eq!((row["first_violation"].as_u64(), row["conjunct"].as_str()), (Some(3), Some("G[0,5] x >= 0")), "{row}");
        }
    }
    // One job or many: the same report, in the same order.
    let (_, one, _) = report(&["monitor", spec_s, logs_s, "--format", "json", "--jobs", "1"]);
    assert_eq!(one, r);

    // An unreadable log is a row of its own and exit code 2; the others go on.
    std::fs::write(logs.join("log-broken.csv"), "x,y\n1,2\n1,zz\n").unwrap();
    let missing = dir.join("gone.csv");
    let (exit, r, _) = report(&["monitor", spec_s, logs_s, missing.to_str().unwrap(), "--format", "json"]);
    assert_eq!(exit, 2);
    assert_eq!((r["summary"]["logs"].as_u64(), r["summary"]["unreadable"].as_u64()), (Some(242), Some(2)));
    let broken = r["logs"].as_array().unwrap().iter().find(|row| row["log"].as_str().unwrap().ends_with("log-broken.csv")).unwrap();
    assert_eq!(broken["status"], "unreadable");
    assert!(broken["error"].as_str().unwrap().starts_with("E0501: `zz` in column `y`"), "{broken}");
    let gone = r["logs"].as_array().unwrap().last().unwrap();
    assert!(gone["error"].as_str().unwrap().starts_with("E0602: cannot read"), "{gone}");

    // A quoted glob is expanded by stlc; the CSV report has a row per log.
    let pattern = format!("{logs_s}/log-0*.csv");
    let o = stlc(&["monitor", spec_s, &pattern, "--format", "csv"]);
    let csv = text(&o.stdout);
    assert!(csv.starts_with("log,verdict,robustness,first_violation,first_violation_time,conjunct,samples,rows,gap_from,gap_to,error\n"), "{csv}");
    assert_eq!(csv.lines().count() - 1, expected.iter().filter(|(n, _)| n.starts_with("log-0")).count());
    let o = stlc(&["monitor", spec_s, &format!("{logs_s}/nothing-*.csv")]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("matches no file"), "{}", text(&o.stderr));
    let empty = dir.join("empty");
    std::fs::create_dir_all(empty.join("sub")).unwrap();
    std::fs::write(empty.join("sub/notes.txt"), "no log").unwrap();
    let o = stlc(&["monitor", spec_s, empty.to_str().unwrap()]);
    assert_eq!(code(&o), 2, "an empty fleet is not a satisfied one");
    assert!(text(&o.stderr).contains("holds no logs"), "{}", text(&o.stderr));
    // A link back to a parent directory is not followed: the walk ends, and
    // each log is in the fleet once.
    #[cfg(unix)]
    {
        let looped = dir.join("looped");
        std::fs::create_dir_all(looped.join("sub")).unwrap();
        write(&looped.join("sub/run.csv"), &samples(1, false));
        std::os::unix::fs::symlink(&looped, looped.join("sub/back")).unwrap();
        let o = stlc(&["monitor", spec_s, looped.to_str().unwrap(), "--format", "csv"]);
        assert_eq!(text(&o.stdout).lines().count(), 2, "{}{}", text(&o.stdout), text(&o.stderr));
    }
    let o = stlc(&["monitor", spec_s, logs_s, "--signal"]);
    assert_eq!(code(&o), 2, "--signal is for one log");
    let o = stlc(&["--message-format", "json", "monitor", spec_s, logs_s, "--jobs", "0"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("E0601") && text(&o.stderr).contains("--jobs 0: at least one job runs"), "{}", text(&o.stderr));
    let o = stlc(&["--message-format", "json", "monitor", spec_s, "-", "--trace-format", "parquet"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("E0601") && text(&o.stderr).contains("read from files, not standard input"), "{}", text(&o.stderr));
}

#[test]
fn a_satisfied_fleet_exits_zero_and_the_text_report_counts() {
    let dir = scratch("fleet-ok");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    for i in 0..4 {
        write(&dir.join(format!("ok-{i}.csv")), &samples(i, false));
    }
    let o = stlc(&["monitor", spec.to_str().unwrap(), dir.join("ok-0.csv").to_str().unwrap(), dir.join("ok-1.csv").to_str().unwrap(), dir.join("ok-2.csv").to_str().unwrap()]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.starts_with("spec s on 3 logs: 3 satisfied, 0 violated, 0 undecided, 0 unreadable\n"), "{out}");
    assert_eq!(out.lines().count(), 2 + 3);
    // --fleet gives the fleet report for one log too.
    let o = stlc(&["monitor", spec.to_str().unwrap(), dir.join("ok-3.csv").to_str().unwrap(), "--fleet"]);
    assert!(text(&o.stdout).starts_with("spec s on 1 log: 1 satisfied"), "{}", text(&o.stdout));
    // A single missing file is an error of its own, not a fleet of one.
    let o = stlc(&["monitor", spec.to_str().unwrap(), dir.join("gone.csv").to_str().unwrap()]);
    assert_eq!((code(&o), text(&o.stdout)), (2, String::new()));
    assert!(text(&o.stderr).contains("E0602"), "{}", text(&o.stderr));
}

#[test]
fn the_shipped_fleet_runs_as_the_readme_shows() {
    let (exit, r, _) = report(&["monitor", "examples/fleet/rover.stl", "examples/fleet/logs", "--time", "time", "--map", "x=pose.x,y=pose.y", "--format", "json"]);
    assert_eq!(exit, 1);
    let s = &r["summary"];
    assert_eq!((s["logs"].as_u64(), s["satisfied"].as_u64(), s["violated"].as_u64()), (Some(5), Some(4), Some(1)));
    let bad = r["logs"].as_array().unwrap().iter().find(|row| row["status"] == "violated").unwrap();
    assert_eq!((bad["log"].as_str(), bad["conjunct"].as_str()), (Some("examples/fleet/logs/rover-04.parquet"), Some("G[0,600] speed <= 2")));
    // Rover 4 speeds from 18 s after its first sample; its log time is step k's.
    let (k, t) = (bad["first_violation"].as_u64().unwrap(), bad["first_violation_time"].as_f64().unwrap());
    assert!((180..=182).contains(&k), "{bad}");
    assert!((t - (1_797_235_440.0 + k as f64 * 0.1)).abs() < 1e-3, "{bad}");
    // Irregular: fewer rows than steps (dropped messages), every log decided.
    for row in r["logs"].as_array().unwrap() {
        assert!(row["rows"].as_u64() < row["samples"].as_u64(), "{row}");
    }
}
