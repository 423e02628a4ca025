//! Trace formats of `stlc monitor`: JSON Lines with nested fields and `--map`
//! read the same samples as the CSV of the same trace; a null, a missing field
//! or a bad `--map` is an error with its code, never a skipped sample.

use super::common::{code, scratch, stlc, text};

const SPEC: &str = "model m { state x, y; }\nspec s = G[0,3] x >= 0 & F[0,4] y > 1;\n";

fn samples() -> Vec<(f64, f64)> {
    (0..12).map(|k| (k as f64 * 0.5 - 1.0, (k % 5) as f64 * 0.75)).collect()
}

#[test]
fn json_lines_and_mapped_columns_read_the_same_samples_as_csv() {
    let dir = scratch("traces");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let csv = dir.join("t.csv");
    let mut c = String::from("x,y\n");
    let mut renamed = String::from("pos_x,pos_y\n");
    let mut jsonl = String::new();
    for (k, (x, y)) in samples().into_iter().enumerate() {
        c.push_str(&format!("{x},{y}\n"));
        renamed.push_str(&format!("{x},{y}\n"));
        jsonl.push_str(&format!("{{\"t\": {k}, \"pose\": {{\"x\": {x}, \"y\": {y}}}, \"note\": \"ok\"}}\n"));
    }
    std::fs::write(&csv, c).unwrap();
    let renamed_path = dir.join("renamed.csv");
    std::fs::write(&renamed_path, renamed).unwrap();
    let jsonl_path = dir.join("t.jsonl");
    std::fs::write(&jsonl_path, jsonl).unwrap();
    let run = |trace: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["monitor", spec.to_str().unwrap(), trace.to_str().unwrap(), "--signal", "--format", "csv"];
        args.extend_from_slice(extra);
        let o = stlc(&args);
        assert!(code(&o) <= 1, "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let reference = run(&csv, &[]);
    assert!(reference.lines().count() > 10, "{reference}");
    assert_eq!(run(&jsonl_path, &["--map", "x=pose.x,y=pose.y"]), reference);
    assert_eq!(run(&renamed_path, &["--map", "x=pos_x, y=pos_y"]), reference);
    // The format flag wins over the extension.
    let as_txt = dir.join("t.txt");
    std::fs::copy(&jsonl_path, &as_txt).unwrap();
    assert_eq!(run(&as_txt, &["--trace-format", "jsonl", "--map", "x=pose.x,y=pose.y"]), reference);
}

#[test]
fn nulls_missing_fields_and_bad_maps_are_errors() {
    let dir = scratch("traces-bad");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let check = |lines: &str, map: &str, exit: i32, wanted: &[&str]| {
        let trace = dir.join("bad.jsonl");
        std::fs::write(&trace, lines).unwrap();
        let o = stlc(&["--message-format", "json", "monitor", spec.to_str().unwrap(), trace.to_str().unwrap(), "--map", map]);
        assert_eq!(code(&o), exit, "{}", text(&o.stderr));
        let err = text(&o.stderr);
        for w in wanted {
            assert!(err.contains(w), "{w:?} not in {err}");
        }
    };
    check("{\"x\": 1, \"y\": 2}\n{\"x\": null, \"y\": 2}\n", "x=x", 2, &["E0501", "field `x` of row 2 is null", "\"line\":2"]);
    check("{\"pose\": {\"x\": 1}, \"y\": 2}\n", "x=pose.z", 2, &["E0501", "row 1 has no field `pose.z`"]);
    check("{\"x\": \"1\", \"y\": 2}\n", "x=x", 2, &["E0501", "not a number"]);
    check("[1, 2]\n", "x=x", 2, &["E0501", "not a JSON object"]);
    check("\n\n", "x=x", 2, &["E0501", "no samples"]);
    check("{\"x\": 1, \"y\": 2}\n", "z=x", 2, &["E0601", "`z` is not a state of the model"]);
    check("{\"x\": 1, \"y\": 2}\n", "x", 2, &["E0601", "expected STATE=FIELD"]);
}

/// Each `--signal` line of the three layouts, as (k, t, robustness, verdict);
/// an undecided step's robustness is `None`.
type SignalRow = (u64, Option<f64>, Option<f64>, String);

fn parse_rows(out: &str, sep: char, timed: bool) -> Vec<SignalRow> {
    let mut lines = out.lines();
    lines.next(); // the header
    lines
        .take_while(|l| l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .map(|l| {
            let f: Vec<&str> = l.split(sep).collect();
            let (t, rest) = if timed { (Some(f[1].parse().unwrap()), &f[2..]) } else { (None, &f[1..]) };
            let r = match rest[0] {
                "" | "undecided" => None,
                "inf" => Some(f64::INFINITY),
                "-inf" => Some(f64::NEG_INFINITY),
                x => Some(x.parse().unwrap()),
            };
            (f[0].parse().unwrap(), t, r, rest[1].to_string())
        })
        .collect()
}

fn json_rows(v: &serde_json::Value) -> Vec<SignalRow> {
    v["signal"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            // JSON has no infinity: the largest double stands in for it.
            let r = s["robustness"].as_f64().map(|r| if r.abs() == f64::MAX { r.signum() * f64::INFINITY } else { r });
            (s["k"].as_u64().unwrap(), s["t"].as_f64(), r, s["verdict"].as_str().unwrap().to_string())
        })
        .collect()
}

#[test]
fn the_signal_is_the_same_in_text_csv_and_json_and_json_streams_a_whole_document() {
    let dir = scratch("signal-layouts");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    let trace = dir.join("t.csv");
    let mut c = String::from("t,x,y\n");
    for (k, (x, y)) in samples().into_iter().enumerate() {
        c.push_str(&format!("{},{x},{y}\n", k as f64 * 0.25));
    }
    std::fs::write(&trace, &c).unwrap();
    let run = |format: &str, extra: &[&str]| {
        let mut args = vec!["monitor", spec.to_str().unwrap(), trace.to_str().unwrap(), "--format", format];
        args.extend_from_slice(extra);
        let o = stlc(&args);
        assert!(code(&o) <= 1, "{}", text(&o.stderr));
        text(&o.stdout)
    };
    for (extra, timed) in [(&["--signal"][..], false), (&["--signal", "--tail", "truncate"][..], false), (&["--signal", "--time", "t", "--dt", "0.25"][..], true)] {
        let csv = parse_rows(&run("csv", extra), ',', timed);
        assert_eq!(csv.len(), 12, "{extra:?}");
        let truncated = extra.contains(&"truncate");
        assert!(csv.iter().any(|r| r.2.is_some()) && csv.iter().any(|r| r.2.is_none()) != truncated, "decided and open steps: {csv:?}");
        assert_eq!(parse_rows(&run("text", extra), ' ', timed), csv, "{extra:?}");
        let json: serde_json::Value = serde_json::from_str(&run("json", extra)).unwrap();
        assert_eq!(json_rows(&json), csv, "{extra:?}");
        // The report's fields follow the signal, the same as without it.
        let mut report: serde_json::Value = serde_json::from_str(&run("json", &extra[1..])).unwrap();
        report["signal"] = json["signal"].clone();
        assert_eq!(json, report, "{extra:?}");
    }
    // An error mid-log: the document still parses, with the signal so far.
    std::fs::write(&trace, format!("{c}3.0,oops,1\n")).unwrap();
    let o = stlc(&["monitor", spec.to_str().unwrap(), trace.to_str().unwrap(), "--format", "json", "--signal"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("E0501"), "{}", text(&o.stderr));
    let partial: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = json_rows(&partial);
    assert!(!rows.is_empty() && rows.iter().all(|r| r.2.is_some()), "{rows:?}");
    assert!(partial.get("verdict").is_none(), "no verdict for a log that was not read to its end");
}

/// A live log (a pipe still open): each step's line comes out as soon as its
/// samples are in, not when an output buffer fills or the log ends. (In JSON a
/// step's line is ended by the comma of the next, so it is left out here.)
#[test]
fn a_live_logs_signal_lines_come_while_it_is_still_being_written() {
    use std::io::{BufRead, Write};
    use std::process::{Command, Stdio};
    let dir = scratch("live");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, SPEC).unwrap();
    for format in ["csv", "text"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_stlc"))
            .args(["monitor", spec.to_str().unwrap(), "-", "--signal", "--format", format])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut input = child.stdin.take().unwrap();
        let output = std::io::BufReader::new(child.stdout.take().unwrap());
        let (lines, got) = std::sync::mpsc::channel();
        let reader = std::thread::spawn(move || output.lines().map_while(Result::ok).for_each(|l| drop(lines.send(l))));
        // L = 4: ten samples decide steps 0 to 5.
        input.write_all(b"x,y\n").unwrap();
        for (x, y) in samples().into_iter().take(10) {
            input.write_all(format!("{x},{y}\n").as_bytes()).unwrap();
        }
        input.flush().unwrap();
        let mut seen = Vec::new();
        while !seen.iter().any(|l: &String| l.starts_with("5,") || l.starts_with("5 ")) {
            match got.recv_timeout(std::time::Duration::from_secs(20)) {
                Ok(l) => seen.push(l),
                Err(_) => panic!("{format}: step 5's line did not come while the log was open; got {seen:?}"),
            }
        }
        assert!(!seen.iter().any(|l| l.starts_with("6,") || l.starts_with("6 ")), "{format}: step 6 needs an 11th sample: {seen:?}");
        drop(input);
        assert!(child.wait().unwrap().code().is_some_and(|c| c <= 1));
        reader.join().unwrap();
    }
}

/// A model without states (constant predicates only) is monitored like any
/// other: its samples are empty rows.
#[test]
fn a_model_without_states_is_monitored() {
    let dir = scratch("stateless");
    let spec = dir.join("m.stl");
    std::fs::write(&spec, "model m { }\nspec s = G[0,2] (1 >= 0);\n").unwrap();
    let log = dir.join("t.jsonl");
    std::fs::write(&log, "{\"a\": 1}\n".repeat(4)).unwrap();
    let o = stlc(&["monitor", spec.to_str().unwrap(), log.to_str().unwrap(), "--signal", "--format", "csv"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout), "k,robustness,verdict\n0,1,satisfied\n1,1,satisfied\n2,,undecided\n3,,undecided\n");
}
