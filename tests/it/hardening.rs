//! What issue-level hardening promises: typed stages (a bare conjunct splits),
//! split points checked whatever the spec's class, one diagnostic path with JSON
//! on every command, outputs never half-written, synth and monitor agreeing, and
//! jobs over a limit refused before they are built.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn stlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stlc")).args(args).current_dir(root()).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited, not killed by a signal")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stlc-hardening-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, contents: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, contents).unwrap();
    p.to_string_lossy().into_owned()
}

const BARE: &str = "model m { state x; input u in [-1,1]; x' = x + u; init x = 0; }
spec s for m = x >= 0 & G[0,10] x <= 5;
split s at 0, 5, 10;
";

#[test]
fn a_bare_conjunct_with_a_split_goes_through_every_command() {
    let d = dir("bare");
    let f = write(&d, "bare.stl", BARE);
    let split = stlc(&["split", &f]);
    assert_eq!(code(&split), 0, "{}", text(&split.stderr));
    // The bare γ is the safety G[0,0] γ, in the first segment only.
    assert!(text(&split.stdout).contains("G[0,0] x >= 0"), "{}", text(&split.stdout));
    let traj = d.join("t.csv").to_string_lossy().into_owned();
    let synth = stlc(&["synth", &f, "--out", &traj]);
    assert_eq!(code(&synth), 0, "{}{}", text(&synth.stdout), text(&synth.stderr));
    let monitor = stlc(&["monitor", &f, &traj]);
    assert_eq!(code(&monitor), 0, "{}{}", text(&monitor.stdout), text(&monitor.stderr));
    assert!(text(&monitor.stdout).contains("split: holds"), "{}", text(&monitor.stdout));
}

#[test]
fn split_points_are_checked_for_specs_outside_the_fragment() {
    let d = dir("general");
    let f = write(&d, "g.stl", "model m { state x; }\nspec s = (x >= 0) U[0,20] (x >= 1);\nsplit s at 0, 10, 22;\n");
    let o = stlc(&["check", "--color", "never", &f]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("E0404"), "{}", text(&o.stderr));
    let f = write(&d, "h.stl", "model m { state x; }\nspec s = (x >= 0) U[0,20] (x >= 1);\nsplit s at 3, 2, 20;\n");
    let e = text(&stlc(&["check", "--color", "never", &f]).stderr);
    assert!(e.contains("E0402") && e.contains("E0403"), "{e}");
}

#[test]
fn every_error_is_a_diagnostic_with_a_code_in_json() {
    let d = dir("json");
    let bad_trace = write(&d, "bad.csv", "x,y\n1,2\n1,two\n");
    let cases: Vec<(Vec<&str>, &str, i32)> = vec![
        (vec!["split", "specs/robot_monitoring.stl", "--kappa", "0,x"], "E0601", 2),
        (vec!["synth", "specs/robot_monitoring.stl", "--tau", "a"], "E0601", 2),
        (vec!["check", "no/such/file.stl"], "E0602", 2),
        (vec!["monitor", "specs/robot_monitoring.stl", &bad_trace], "E0501", 2),
        (vec!["split", "--bogus"], "E0601", 2),
        (vec!["split", "specs/robot_monitoring.stl", "--kappa", "0,3,45"], "E0405", 2),
        (vec!["check", "tests/data/err/E0101_undefined_name.stl"], "E0101", 1),
    ];
    for (args, expected, exit) in cases {
        let mut all = vec!["--message-format", "json"];
        all.extend(&args);
        let o = stlc(&all);
        assert_eq!(code(&o), exit, "{args:?}: {}", text(&o.stderr));
        let lines: Vec<serde_json::Value> = text(&o.stderr).lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{args:?}: {e}: {l}"))).collect();
        assert!(lines.iter().any(|v| v["code"] == expected), "{args:?}: {lines:?}");
        assert!(lines.iter().all(|v| v["code"].as_str().is_some_and(|c| c.len() == 5)), "{lines:?}");
    }
    // The trace error points into the trace: line 3, column 3.
    let o = stlc(&["--message-format", "json", "monitor", "specs/robot_monitoring.stl", &bad_trace]);
    let v: serde_json::Value = serde_json::from_str(text(&o.stderr).lines().next().unwrap()).unwrap();
    assert_eq!((v["line"].as_u64(), v["column"].as_u64()), (Some(3), Some(3)), "{v}");
    assert_eq!(v["start"].as_u64(), Some(10), "{v}");
}

#[test]
fn human_rendering_of_an_unlocated_error_has_its_code_and_help() {
    let o = stlc(&["--color", "never", "split", "specs/robot_monitoring.stl", "--kappa", "0,x"]);
    let e = text(&o.stderr);
    assert!(e.contains("[E0601] Error: --kappa 0,x: `x` is not a number"), "{e}");
    assert!(e.contains("help: give --kappa as comma-separated numbers"), "{e}");
}

#[test]
fn a_failed_write_leaves_no_partial_file_and_existing_files_untouched() {
    let d = dir("atomic");
    // -o into a directory that does not exist: an I/O error, nothing written.
    let missing = d.join("nope/out.lp").to_string_lossy().into_owned();
    let o = stlc(&["compile", "specs/robot_monitoring.stl", "--emit", "lp", "-o", &missing]);
    assert_eq!(code(&o), 2, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("E0602"), "{}", text(&o.stderr));
    assert!(!d.join("nope").exists());
    // The C pair: BASE.c is a directory, so it cannot be replaced; BASE.h keeps
    // its old content and no temporary file is left.
    let base = d.join("mon").to_string_lossy().into_owned();
    std::fs::write(format!("{base}.h"), "old header").unwrap();
    std::fs::create_dir(format!("{base}.c")).unwrap();
    std::fs::write(d.join("mon.c/keep"), "x").unwrap();
    let o = stlc(&["compile", "specs/recorded_log.stl", "--emit", "monitor-c", "-o", &base]);
    assert_eq!(code(&o), 2, "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(format!("{base}.h")).unwrap(), "old header");
    let left: Vec<String> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{left:?}");
    // And a successful write replaces the file whole.
    std::fs::remove_dir_all(format!("{base}.c")).unwrap();
    let o = stlc(&["compile", "specs/recorded_log.stl", "--emit", "monitor-c", "-o", &base]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(std::fs::read_to_string(format!("{base}.h")).unwrap().contains("#ifndef"));
    assert!(std::fs::read_to_string(format!("{base}.c")).unwrap().contains("#include"));
}

#[test]
fn jobs_over_a_limit_are_refused_before_they_are_built() {
    let d = dir("limits");
    let f = write(&d, "big.stl", "model m { state x; input u in [-1, 1]; x' = x + u; init x = 0; }\nspec s = G[0,50000] F[0,49000] x >= 0;\n");
    let started = std::time::Instant::now();
    let o = stlc(&["--color", "never", "synth", &f, "--mode", "monolithic"]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(e.contains("E0306") && e.contains("--max-milp-entries"), "{e}");
    let o = stlc(&["--color", "never", "compile", &f, "--emit", "lp"]);
    assert!(text(&o.stderr).contains("E0306"), "{}", text(&o.stderr));
    let o = stlc(&["--color", "never", "--max-monitor-values", "1000", "monitor", &f, "-"]);
    assert_eq!(code(&o), 1, "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("--max-monitor-values"), "{}", text(&o.stderr));
    // The library's help asks for the setting; the command line names its
    // flag, in text as in JSON (the golden rendering is the library's words).
    let o = stlc(&["--color", "never", "check", "tests/data/err/E0304_horizon_limit.stl"]);
    assert!(text(&o.stderr).contains("or raise the limit with --max-horizon"), "{}", text(&o.stderr));
    let o = stlc(&["--message-format", "json", "check", "tests/data/err/E0304_horizon_limit.stl"]);
    assert!(text(&o.stderr).contains("or raise the limit with --max-horizon"), "{}", text(&o.stderr));
    let multi = write(&d, "two.stl", "model m { state x; }\nspec a for m = G[0,2] x >= 0;\nspec b for m = F[0,2] x >= 0;\n");
    let o = stlc(&["--color", "never", "monitor", &multi, "-"]);
    assert!(text(&o.stderr).contains("choose one with --spec NAME"), "{}", text(&o.stderr));
    // Refused up front, not after building: well under the time a build would take.
    assert!(started.elapsed().as_secs() < 30);
}

/// What synth reports as satisfying, monitor confirms, for every shipped mission
/// that synthesises.
#[test]
fn synth_and_monitor_agree_on_every_shipped_mission() {
    let d = dir("agree");
    let mut confirmed = 0;
    for entry in std::fs::read_dir(root().join("specs")).unwrap() {
        let path = entry.unwrap().path();
        let f = path.to_string_lossy().into_owned();
        let traj = d.join(format!("{}.csv", path.file_stem().unwrap().to_string_lossy())).to_string_lossy().into_owned();
        let o = stlc(&["synth", &f, "--out", &traj, "--time-limit", "20"]);
        if code(&o) != 0 {
            continue;
        }
        assert!(text(&o.stdout).contains("satisfied"), "{}", text(&o.stdout));
        let m = stlc(&["monitor", &f, &traj]);
        assert_eq!(code(&m), 0, "{f}: synth said satisfied, monitor says:\n{}{}", text(&m.stdout), text(&m.stderr));
        confirmed += 1;
    }
    // With the embedded solver the warehouse patrol times out and microlp calls one
    // segment of the thermal zone infeasible (README, Solvers); HiGHS builds do more.
    assert!(confirmed >= 2, "only {confirmed} shipped missions synthesised");
}

/// E0604 cannot be triggered on purpose (it reports a bug); its rendering is
/// the one every unlocated diagnostic takes, code and help included.
#[test]
fn internal_errors_render_with_their_code() {
    use stlc::diagnostics::{codes, json_lines, render, Diagnostic};
    let d = Diagnostic::unlocated(codes::INTERNAL, "something broke").help("report it");
    let text = render(std::slice::from_ref(&d), None, false);
    assert!(text.contains("[E0604] Error: something broke") && text.contains("help: report it"), "{text}");
    let v: serde_json::Value = serde_json::from_str(json_lines(&[d], None).trim()).unwrap();
    assert_eq!((v["code"].as_str(), v["rule"].as_str(), v["file"].is_null()), (Some("E0604"), Some("internal"), true));
}

/// Found from outside: a log whose header is not UTF-8 (a UTF-16 byte order
/// mark) made the diagnostic renderer panic on a span inside a replacement
/// character (internal error E0604). Any bytes give E0501 with a readable
/// excerpt, in text and in JSON, on the header or on a later line.
#[test]
fn a_log_that_is_not_utf8_is_e0501_with_a_readable_excerpt() {
    let d = dir("not-utf8");
    let spec = write(&d, "m.stl", "model m { state x, y; }\nspec s = G[0,1] x >= 0;\n");
    let cases: [(&[u8], &str, &str); 3] = [
        (b"\xFF\xFE\x2C\x00\x0A\x31\x2C\x32\x0A", "line 1 is not UTF-8 text: byte 0xFF at column 1", "\\xFF\\xFE,\\x00"),
        (b"x,y\n1,2\n3,\xE2\x82\n", "line 3 is not UTF-8 text: byte 0xE2 at column 3", "3,\\xE2\\x82"),
        (b"x,y\n1,\xC3\xA9\xFF9\n", "line 2 is not UTF-8 text: byte 0xFF at column 4", "1,é\\xFF9"),
    ];
    for (bytes, message, excerpt) in cases {
        let log = d.join("log.csv");
        std::fs::write(&log, bytes).unwrap();
        let o = stlc(&["monitor", &spec, log.to_str().unwrap()]);
        let err = text(&o.stderr);
        assert_eq!(code(&o), 2, "{err}");
        assert!(err.contains("E0501") && err.contains(message) && err.contains(excerpt), "{err}");
        assert!(!err.contains("E0604") && !err.contains("panicked"), "{err}");
        let o = stlc(&["--message-format", "json", "monitor", &spec, log.to_str().unwrap()]);
        let j: serde_json::Value = serde_json::from_str(text(&o.stderr).lines().next().unwrap()).unwrap();
        assert_eq!((j["code"].as_str(), j["message"].as_str()), (Some("E0501"), Some(message)));
    }
}

/// Found by fuzzing the trace reader: a log whose last line has no line break
/// made the reader slice past its text (internal error E0604). It reads as the
/// same log with the break, in both text formats.
#[test]
fn a_last_line_without_a_line_break_is_read_like_one_with_it() {
    let d = dir("no-final-newline");
    let spec = write(&d, "m.stl", "model m { state x, y; }\nspec s = G[0,1] x >= 0;\n");
    for (name, body) in [("log.csv", "x,y\n1,2\n3,4\n-1,0"), ("log.jsonl", "{\"x\": 1, \"y\": 2}\n{\"x\": -1, \"y\": 0}")] {
        let signal = |contents: &str| {
            let log = d.join(name);
            std::fs::write(&log, contents).unwrap();
            let o = stlc(&["monitor", &spec, log.to_str().unwrap(), "--signal", "--format", "csv"]);
            assert!(code(&o) <= 1, "{name}: {}", text(&o.stderr));
            text(&o.stdout)
        };
        let without = signal(body);
        assert_eq!(without, signal(&format!("{body}\n")), "{name}");
        assert_eq!(without.lines().count(), 1 + body.lines().count() - usize::from(name.ends_with("csv")), "{name}: {without}");
    }
}

/// A log's error shows the line it is on: ariadne numbered an excerpt's gutter
/// from 1 (line 12 346 showed as line 1), with colour and without.
#[test]
fn an_excerpt_of_a_long_log_is_numbered_with_its_own_line() {
    let d = dir("excerpt-line");
    let spec = write(&d, "m.stl", "model m { state x, y; }\nspec s = G[0,1] x >= 0;\n");
    let mut log = String::from("x,y\n");
    log.push_str(&"1,2\n".repeat(12_344));
    log.push_str("3,abc\n");
    let path = write(&d, "log.csv", &log);
    let o = stlc(&["monitor", &spec, &path]);
    let err = text(&o.stderr);
    assert_eq!(code(&o), 2, "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert!(lines[0].starts_with("[E0501] Error: `abc` in column `y`"), "{err}");
    assert!(lines[1].starts_with("       ╭─[ ") && lines[1].ends_with("log.csv:12346:3 ]"), "{err}");
    assert_eq!(lines[3], " 12346 │ 3,abc", "{err}");
    assert!(lines[4].starts_with("       │   ─┬─"), "{err}");
    assert_eq!(*lines.last().unwrap(), "───────╯", "{err}");
    // The third line, in a short log: the width does not change.
    let path = write(&d, "short.csv", "x,y\n1,2\n3,abc\n");
    let err = text(&stlc(&["monitor", &spec, &path]).stderr);
    assert!(err.contains("\n 3 │ 3,abc\n") && err.ends_with("───╯\n"), "{err}");
}

/// Found by fuzzing the rendering: a header of vertical tabs (a line break to
/// ariadne, not to the reader) made the gutter renumbering subtract past zero.
#[test]
fn a_header_of_vertical_tabs_renders_its_error() {
    let d = dir("vertical-tabs");
    let spec = write(&d, "m.stl", "model m { state x, y; }\nspec s = G[0,1] x >= 0;\n");
    let path = d.join("log.csv");
    std::fs::write(&path, b"\n\n\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b\x0b0").unwrap();
    for extra in [&[][..], &["--time", "t", "--dt", "0.1"]] {
        let mut args = vec!["monitor", spec.as_str(), path.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = stlc(&args);
        let err = text(&o.stderr);
        assert_eq!(code(&o), 2, "{err}");
        assert!(err.contains("E0501") && !err.contains("E0604") && !err.contains("panicked"), "{err}");
        assert!(err.contains("log.csv:3:1"), "{err}");
    }
}
