use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn stlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stlc")).args(args).current_dir(root()).output().unwrap()
}

fn stlc_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stlc"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let data = input.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&data);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited, not killed by a signal")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn temp(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stlc-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

#[test]
fn check_case_study_prints_summary() {
    let o = stlc(&["check", "specs/robot_monitoring.stl"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("spec monitoring for robot: L = 45"), "{out}");
    assert!(out.contains("target    F[20,42] G[0,3] CHARGER"), "{out}");
    assert!(out.contains("split at 0, 15, 30, 45; tau 3, 3"), "{out}");
}

/// A model's `step` gives the horizon in seconds too, in the summary and its JSON.
#[test]
fn check_gives_the_horizon_in_seconds_at_the_models_step() {
    let o = stlc(&["check", "examples/fleet/rover.stl"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("spec delivery for rover: L = 620 (62 s at 0.1 s per step), in the fragment"), "{}", text(&o.stdout));
    for (file, step) in [("examples/fleet/rover.stl", serde_json::json!(0.1)), ("specs/robot_monitoring.stl", serde_json::Value::Null)] {
        let o = stlc(&["compile", file, "--emit", "summary-json"]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["step"], step, "{file}");
    }
}

#[test]
fn check_error_exits_1_with_code_and_span() {
    let o = stlc(&["check", "--color", "never", "tests/data/err/E0101_undefined_name.stl"]);
    assert_eq!(code(&o), 1);
    let err = text(&o.stderr);
    assert!(err.contains("[E0101] Error: `GAOL` is not defined"), "{err}");
    assert!(err.contains("E0101_undefined_name.stl:3:17"), "{err}");
    assert!(err.contains("did you mean `GOAL`?"), "{err}");
}

#[test]
fn usage_and_io_errors_exit_2() {
    assert_eq!(code(&stlc(&["check", "no/such/file.stl"])), 2);
    assert_eq!(code(&stlc(&["check"])), 2);
    assert_eq!(code(&stlc(&["lint", "--format", "xml", "specs/robot_monitoring.stl"])), 2);
    assert_eq!(code(&stlc(&["frobnicate"])), 2);
    let o = stlc(&["check", "specs"]);
    assert_eq!(code(&o), 2, "a directory is an I/O error: {}", text(&o.stderr));
}

#[test]
fn lint_exit_codes_follow_deny_warnings() {
    let warn_only = "tests/data/err/W0001_unused_region.stl";
    assert_eq!(code(&stlc(&["lint", warn_only])), 0);
    assert_eq!(code(&stlc(&["lint", "--deny", "warnings", warn_only])), 1);
    assert_eq!(code(&stlc(&["lint", "tests/data/err/E0301_reversed_interval.stl"])), 1);
    assert_eq!(code(&stlc(&["lint", "--deny", "warnings", "specs/robot_monitoring.stl", "specs/thermal_zone.stl"])), 0);
}

#[test]
fn lint_json_is_documented_shape() {
    let o = stlc(&["lint", "--format", "json", "tests/data/err/W0005_non_canonical.stl", "specs/robot_monitoring.stl"]);
    assert_eq!(code(&o), 0);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["version"], 1);
    let diags = v["diagnostics"].as_array().unwrap();
    assert_eq!(v["warnings"].as_u64().unwrap() as usize, diags.len());
    assert_eq!(v["errors"], 0);
    let first = &diags[0];
    assert_eq!(first["file"], "tests/data/err/W0005_non_canonical.stl");
    assert_eq!(first["code"], "W0005");
    assert_eq!(first["severity"], "warning");
    assert_eq!(first["line"], 2);
    assert_eq!(first["column"], 10);
    assert!(first["message"].as_str().unwrap().contains("`always`"));
}

#[test]
fn lint_github_emits_escaped_workflow_commands() {
    let p = temp("a,b.stl", b"model m { state x; }\nregion R = x >= 0;\nspec s = G[0,3] x >= 1;\n");
    let o = stlc(&["lint", "--format", "github", p.to_str().unwrap()]);
    assert_eq!(code(&o), 0);
    let out = text(&o.stdout);
    let line = out.lines().next().unwrap();
    assert!(line.starts_with("::warning file="), "{line}");
    assert!(line.contains("a%2Cb.stl,line=2,col=8,endLine=2,endColumn=9,title=W0001 unused-definition::region `R` is never used%0Ahelp: "), "{line}");
}

#[test]
fn lint_sarif_parses_back_as_sarif_2_1_0() {
    let o = stlc(&["lint", "--format", "sarif", "tests/data/err/E0105_unknown_variable.stl", "tests/data/err/W0001_unused_region.stl"]);
    assert_eq!(code(&o), 1);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["version"], "2.1.0");
    assert!(v["$schema"].as_str().unwrap().contains("sarif-2.1.0"));
    let run = &v["runs"][0];
    assert_eq!(run["tool"]["driver"]["name"], "stlc");
    let rules = run["tool"]["driver"]["rules"].as_array().unwrap();
    let results = run["results"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    for r in results {
        let idx = r["ruleIndex"].as_u64().unwrap() as usize;
        assert_eq!(rules[idx]["id"], r["ruleId"], "ruleIndex points at the rule");
        let loc = &r["locations"][0]["physicalLocation"];
        let uri = loc["artifactLocation"]["uri"].as_str().unwrap();
        assert!(uri.starts_with("tests/data/err/"), "repo-relative: {uri}");
        assert!(loc["region"]["startLine"].as_u64().unwrap() >= 1);
    }
    let e = results.iter().find(|r| r["ruleId"] == "E0105").unwrap();
    assert_eq!(e["level"], "error");
    assert_eq!(e["locations"][0]["physicalLocation"]["region"]["startLine"], 2);
    assert_eq!(e["locations"][0]["physicalLocation"]["region"]["startColumn"], 17);
    let ids: Vec<&str> = rules.iter().map(|r| r["id"].as_str().unwrap()).collect();
    let mut sorted = ids.clone();
    sorted.dedup();
    assert_eq!(ids.len(), sorted.len(), "rule ids unique");
}

#[test]
fn stdin_is_read_with_dash() {
    let o = stlc_stdin(&["check", "-"], b"model m { state x; }\nspec s = G[0,2] x >= 0;\n");
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("<stdin>: ok"));
}

#[test]
fn pathological_inputs_fail_cleanly_and_fast() {
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("not utf-8", b"model m { state x; }\xff\xfe".to_vec()),
        ("50 000 negations", format!("model m {{ state x; }}\nspec s = {}x >= 0;", "!".repeat(50_000)).into_bytes()),
        ("50 000 nested G", format!("model m {{ state x; }}\nspec s = {}x >= 0;", "G[0,1] ".repeat(50_000)).into_bytes()),
        ("50 000 implications", format!("model m {{ state x; }}\nspec s = {}x >= 0;", "x >= 0 -> ".repeat(50_000)).into_bytes()),
        ("unclosed parentheses", format!("model m {{ state x; }}\nspec s = {}", "(".repeat(100_000)).into_bytes()),
        ("50 000 parentheses", format!("model m {{ state x; }}\nspec s = {}x >= 0{};", "(".repeat(50_000), ")".repeat(50_000)).into_bytes()),
        ("10 MB of garbage", (0..10_000_000u32).map(|i| b"#@x( ;"[(i % 6) as usize]).collect()),
    ];
    for (what, input) in cases {
        let start = std::time::Instant::now();
        let o = stlc_stdin(&["check", "--color", "never", "-"], &input);
        let c = code(&o);
        assert!(c == 1 || c == 2, "{what}: exit {c}\n{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(err.contains("Error:") && err.contains("<stdin>:"), "{what}: no diagnostic with a location:\n{err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        // Generous: this guards against quadratic blow-ups, not for speed.
        assert!(start.elapsed().as_secs() < 60, "{what} took {:?}", start.elapsed());
    }
}

#[test]
fn deep_parentheses_are_refused_too() {
    let src = format!("model m {{ state x; }}\nspec s = {}x >= 0{};", "(".repeat(50_000), ")".repeat(50_000));
    let o = stlc_stdin(&["check", "--color", "never", "-"], src.as_bytes());
    assert_eq!(code(&o), 1);
    assert!(text(&o.stderr).contains("[E0006]"), "{}", text(&o.stderr));
    let ok = format!("model m {{ state x; }}\nspec s = {}x >= 0{};", "(".repeat(200), ")".repeat(200));
    assert_eq!(code(&stlc_stdin(&["check", "-"], ok.as_bytes())), 0);
}

#[test]
fn ten_megabyte_valid_file_is_checked() {
    let mut src = String::from("model m { state x; }\n");
    let mut i = 0;
    while src.len() < 10_000_000 {
        src.push_str(&format!("region R{i} = box {{ x in [0, {i}] }};\n"));
        i += 1;
    }
    src.push_str("spec s = G[0,5] R1 & G[0,5] F[0,2] R2;\n");
    let o = stlc_stdin(&["lint", "--format", "json", "-"], src.as_bytes());
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["warnings"].as_u64().unwrap(), i as u64 - 2, "every region but R1 and R2 is unused");
    let o = stlc_stdin(&["lint", "--color", "never", "-"], src.as_bytes());
    assert!(text(&o.stderr).contains("more diagnostics in <stdin>"));
}

#[test]
fn file_over_the_size_limit_is_refused() {
    let big = vec![b' '; stlc::syntax::MAX_SOURCE_BYTES + 10];
    let o = stlc_stdin(&["check", "--color", "never", "-"], &big);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("[E0008]"), "{}", text(&o.stderr));
}

#[test]
fn split_prints_the_case_study() {
    let o = stlc(&["split", "specs/robot_monitoring.stl"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("spec monitoring_2_target for robot = F[20,27] G[0,3] CHARGER;"), "{out}");
    let o = stlc(&["split", "specs/robot_monitoring.stl", "--emit", "json", "--kappa", "0,15,30,45", "--tau", "3"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["segments"][0]["formulas"][1], "G[0,10] F[0,5] TARGET");
    assert_eq!(v["segments"][0]["target"], "false");
    assert_eq!(v["segments"][2]["target"], "F[30,42] G[0,3] CHARGER");
    let o = stlc(&["split", "specs/robot_monitoring.stl", "--emit", "yaml", "--form", "syntactic"]);
    let y: serde_json::Value = serde_norway::from_slice(&o.stdout).unwrap();
    assert_eq!(y["form"], "syntactic");
    assert_eq!(y["segments"][1]["formulas"][1], "G[15,30] F[0,5] TARGET");
}

#[test]
fn split_flags_override_the_declaration() {
    let o = stlc(&["split", "specs/robot_monitoring.stl", "--emit", "json", "--kappa", "0,20,45", "--tau", "5,0"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["kappa"], serde_json::json!([0, 20, 45]));
    assert_eq!(v["tau"], serde_json::json!([5, 0]));
    assert_eq!(v["segments"][0]["formulas"][2], "F[15,20] TARGET");
    assert_eq!(v["segments"][1]["formulas"][1], "F[20,20] TARGET");
}

#[test]
fn split_rejects_bad_kappa_and_tau() {
    for (args, code_expected, needle) in [
        (vec!["--kappa", "0,15,30"], "E0404", "L = 45"),
        (vec!["--kappa", "5,15,45"], "E0402", "start at 0"),
        (vec!["--kappa", "0,30,15,45"], "E0403", "increase strictly"),
        (vec!["--kappa", "0,2,45"], "E0405", "shorter than the window c = 5"),
        (vec!["--kappa", "0,15.5,45"], "E0303", "whole number"),
        (vec!["--kappa", "0,-15,45"], "E0302", "whole number"),
        (vec!["--tau", "6"], "E0406", "outside 0..5"),
        (vec!["--tau", "1,2,3"], "E0406", "3 τ values given for 2 progress conjuncts"),
        (vec!["--kappa", "45"], "E0409", "at least two points"),
    ] {
        let mut all = vec!["split", "--color", "never", "specs/robot_monitoring.stl"];
        all.extend(args.iter());
        let o = stlc(&all);
        assert_eq!(code(&o), 2, "{args:?}");
        let err = text(&o.stderr);
        assert!(err.contains(&format!("[{code_expected}]")) && err.contains(needle), "{args:?}: {err}");
    }
    assert_eq!(code(&stlc(&["split", "specs/robot_monitoring.stl", "--kappa", "0,x,45"])), 2);
}

#[test]
fn split_refuses_spec_outside_fragment() {
    let dir = super::common::scratch("outside-fragment");
    let spec = dir.join("either.stl");
    std::fs::write(&spec, "model m { state x, y; }\nspec s = G[0,10] x >= 0 & (G[0,5] x >= 1 | F[0,5] y >= 1);\n").unwrap();
    let o = stlc(&["split", "--color", "never", spec.to_str().unwrap(), "--kappa", "0,10"]);
    assert_eq!(code(&o), 1);
    let err = text(&o.stderr);
    assert!(err.contains("[E0408]") && err.contains("a disjunction of temporal formulas"), "{err}");
}

#[test]
fn split_without_points_is_a_usage_error() {
    let p = temp("nosplit.stl", b"model m { state x; }\nspec s = G[0,10] x >= 0;\n");
    let o = stlc(&["split", "--color", "never", p.to_str().unwrap()]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("[E0410]"), "{}", text(&o.stderr));
}

#[test]
fn split_needs_spec_choice() {
    let o = stlc(&["split", "tests/data/ok/spellings.stl"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("E0411"));
    let o = stlc(&["split", "tests/data/ok/spellings.stl", "--spec", "nope"]);
    assert_eq!(code(&o), 2);
    assert!(text(&o.stderr).contains("canonical, words, symbols"));
    let o = stlc(&["split", "tests/data/ok/spellings.stl", "--spec", "canonical", "--kappa", "0,6"]);
    assert_eq!(code(&o), 1, "until makes it general");
}

#[test]
fn split_svg_draws_every_piece() {
    let p = temp("t.svg", b"");
    let o = stlc(&["split", "specs/robot_monitoring.stl", "--emit", "svg", "-o", p.to_str().unwrap()]);
    assert_eq!(code(&o), 0);
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    // 4 conjuncts + 3 + 6 + 5 pieces + 2 target pieces, each a syntactic bar.
    assert_eq!(svg.matches("<title>syntactic").count(), 4 + 3 + 6 + 5 + 2);
    for k in ["κ=0", "κ=15", "κ=30", "κ=45"] {
        assert!(svg.contains(k));
    }
}

fn case_study_trace() -> PathBuf {
    // A trajectory of the case study, synthesised once per test process.
    let p = std::env::temp_dir().join(format!("stlc-cs-{}.csv", std::process::id()));
    if !p.exists() {
        let o = stlc(&["synth", "specs/robot_monitoring.stl", "--time-limit", "20", "--out", p.to_str().unwrap()]);
        assert_eq!(code(&o), 0, "{}", text(&o.stdout));
    }
    p
}

#[test]
fn monitor_reports_verdicts_per_conjunct_and_segment() {
    let trace = case_study_trace();
    let o = stlc(&["monitor", "specs/robot_monitoring.stl", trace.to_str().unwrap(), "--format", "json", "--signal"]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["verdict"], "satisfied");
    assert_eq!(v["samples"], 46);
    assert_eq!(v["conjuncts"].as_array().unwrap().len(), 4);
    assert_eq!(v["split_verdict"], "satisfied");
    assert_eq!(v["segments"][2]["targets"][0], "satisfied");
    let signal = v["signal"].as_array().unwrap();
    assert_eq!(signal.len(), 46);
    assert_eq!(signal[1]["verdict"], "undecided", "step 1 needs 47 samples");
    // Cut the trace: step 0 becomes undecided by default, decided with --tail truncate.
    let text_all = std::fs::read_to_string(&trace).unwrap();
    let short: String = text_all.lines().take(21).map(|l| format!("{l}\n")).collect();
    let o = stlc_stdin(&["monitor", "specs/robot_monitoring.stl", "-"], short.as_bytes());
    assert_eq!(code(&o), 1);
    assert!(text(&o.stdout).contains("at step 0: undecided"), "{}", text(&o.stdout));
    let o = stlc_stdin(&["monitor", "specs/robot_monitoring.stl", "-", "--tail", "truncate", "--format", "csv"], short.as_bytes());
    assert_eq!(text(&o.stdout), "k,robustness,verdict\n0,-inf,violated\n");
}

#[test]
fn monitor_names_the_failing_conjunct_and_step() {
    let p = temp("walk.csv", b"k,x,y\n0,0,5\n1,1,5\n2,2,5\n3,9,5\n4,3,5\n5,2,5\n");
    let spec = temp("walk.stl", b"model log { state x, y; }\nregion ROOM = box { x in [0, 8], y in [0, 7] };\nspec s = G[0,5] ROOM & F[0,5] x >= 2;\n");
    let o = stlc(&["monitor", spec.to_str().unwrap(), p.to_str().unwrap()]);
    assert_eq!(code(&o), 1);
    let out = text(&o.stdout);
    assert!(out.contains("at step 0: violated (robustness -1)"), "{out}");
    assert!(out.contains("G[0,5] ROOM") && out.contains("first fails at step 3"), "{out}");
    assert!(out.contains("F[0,5] x >= 2") && out.contains("satisfied robustness 7"), "max of x - 2 is 9 - 2: {out}");
}

#[test]
fn monitor_rejects_bad_traces_with_line_and_column() {
    let spec = "specs/robot_monitoring.stl";
    for (csv, needle) in [
        ("x\n1\n", "no column `y`"),
        ("x,y\n1,2\n1\n", "row has 1 fields"),
        ("x,y\n1,2\n1,nan\n", "not a finite number"),
        ("x,y\n1,2\n1,two\n", "3:3"),
    ] {
        let o = stlc_stdin(&["monitor", "--color", "never", spec, "-"], csv.as_bytes());
        assert_eq!(code(&o), 2, "{csv:?}");
        let err = text(&o.stderr);
        assert!(err.contains("[E0501]") && err.contains(needle), "{csv:?}: {err}");
    }
    assert_eq!(code(&stlc(&["monitor", spec, "no/such.csv"])), 2);
}

#[test]
fn traces_larger_than_the_source_limit_are_read_whole() {
    // 20 MB of samples: more than a source file may have, a normal trace.
    let mut csv = String::from("x,y\n");
    let mut n = 0;
    while csv.len() < stlc::syntax::MAX_SOURCE_BYTES + 4_000_000 {
        csv.push_str("3.25,4.75\n");
        n += 1;
    }
    let spec = temp("big.stl", b"model log { state x, y; }\nspec s = G[0,10] x >= 3;\n");
    let o = stlc_stdin(&["monitor", spec.to_str().unwrap(), "-", "--format", "json"], csv.as_bytes());
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], n);
}
