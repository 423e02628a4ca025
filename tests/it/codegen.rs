//! Generated monitors, compiled with rustc and cc and run on traces: every verdict
//! equals the reference semantics, in order, one per decidable step.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::emit::monitor_code;
use stlc::ir::Formula;
use stlc::semantics::{robustness, satisfies};

use super::gen::{formula_text, trace};

fn formulas(count: usize) -> Vec<(String, Formula)> {
    let mut runner = TestRunner::deterministic();
    let mut out = vec![
        // The case-study mission itself, and long windows.
        ("G[0,35] F[0,5] (x >= 1 & y <= 2) & F[20,42] G[0,3] x >= 2".to_string(), None),
        ("G[2,30] (x >= 0 U[3,12] y <= 1) | F[0,25] !(x - y >= 1)".to_string(), None),
        // Fractional coefficients on several states: the sums round, so the
        // generated code must add in the interpreter's order to give its values.
        ("F[0,4] (0.1*x + 0.7*y >= 0.3) & G[0,3] (0.3*x - 0.2*y <= 0.05 | 1.3*x + 0.9*y >= 2.2)".to_string(), None),
        // Terms that round: products, `abs`, a term as a formula.
        ("G[0,3] (0.3*x*y - abs(0.7*y - x) >= 0.1) | F[1,4] (x / 3 - 0.1 * (y * y - abs(x)))".to_string(), None),
    ];
    while out.len() < count {
        out.push((formula_text().new_tree(&mut runner).unwrap().current(), None));
    }
    out.into_iter()
        .map(|(text, _): (String, Option<()>)| {
            let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
            let f = a.program().unwrap_or_else(|| panic!("{text}")).specs[0].formula.clone();
            (text, f)
        })
        .collect()
}

fn traces(count: usize) -> Vec<Vec<Vec<f64>>> {
    let mut runner = TestRunner::deterministic();
    let long = (0..80).map(|k| vec![((k * 7) % 9) as f64 / 2.0 - 2.0, ((k * 5) % 7) as f64 / 2.0 - 1.5]).collect();
    // Values that are not dyadic, as real logs have them.
    let real = (0..80).map(|k| vec![(k as f64 * 0.37).sin() * 2.3, (k as f64 * 0.11).cos() * 1.7 - 0.1]).collect();
    [long, real].into_iter().chain((2..count).map(|_| trace().new_tree(&mut runner).unwrap().current())).collect()
}

fn parse_f64(s: &str) -> f64 {
    match s {
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        s => s.parse().unwrap(),
    }
}

/// Check one program's output for formula `f` on trace `x`.
fn compare(label: &str, text: &str, f: &Formula, x: &[Vec<f64>], output: &str) {
    let l = f.length() as usize;
    let lines: Vec<&str> = output.lines().collect();
    assert_eq!(lines.len(), x.len().saturating_sub(l), "{label} {text}: one verdict per decidable step");
    for (k, line) in lines.iter().enumerate() {
        let parts: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(parts[0].parse::<usize>().unwrap(), k, "{label} {text}: in order");
        assert_eq!(parse_f64(parts[1]), robustness(f, x, k), "{label} {text}: robustness at {k}");
        assert_eq!(parts[2] == "1" || parts[2] == "true", satisfies(f, x, k), "{label} {text}: verdict at {k}");
    }
}

fn run(program: &Path, which: usize, x: &[Vec<f64>]) -> String {
    let mut child = Command::new(program).arg(which.to_string()).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    let input: String = x.iter().map(|s| format!("{} {}\n", s[0], s[1])).collect();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn workdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("stlc-codegen-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const COUNT: usize = 24;

#[test]
fn generated_rust_monitors_match_the_reference() {
    let fs = formulas(COUNT);
    let dir = workdir("rust");
    let states = vec!["x".to_string(), "y".to_string()];
    let mut main = String::from("#![allow(dead_code)]\nuse std::io::BufRead;\n");
    for (i, (_, f)) in fs.iter().enumerate() {
        std::fs::write(dir.join(format!("m{i}.rs")), monitor_code::rust(f, "s", &states)).unwrap();
        main.push_str(&format!("mod m{i};\n"));
    }
    main.push_str("macro_rules! run { ($m:ident, $x:expr) => {{ let mut mon = $m::Monitor::new(); for s in $x { if let Some(v) = mon.push(&[s[0], s[1]]) { println!(\"{} {:?} {}\", v.step, v.robustness, v.satisfied); } } }} }\n");
    main.push_str("fn main() {\n    let which: usize = std::env::args().nth(1).unwrap().parse().unwrap();\n    let x: Vec<Vec<f64>> = std::io::stdin().lock().lines().map(|l| l.unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect()).collect();\n    match which {\n");
    for i in 0..fs.len() {
        main.push_str(&format!("        {i} => run!(m{i}, &x),\n"));
    }
    main.push_str("        _ => unreachable!(),\n    }\n}\n");
    std::fs::write(dir.join("main.rs"), main).unwrap();
    let exe = dir.join("monitors");
    let o = Command::new("rustc").args(["--edition", "2021", "-O", "-D", "warnings"]).arg(dir.join("main.rs")).arg("-o").arg(&exe).output().unwrap();
    assert!(o.status.success(), "rustc:\n{}", String::from_utf8_lossy(&o.stderr));
    for x in traces(6) {
        for (i, (text, f)) in fs.iter().enumerate() {
            compare("rust", text, f, &x, &run(&exe, i, &x));
        }
    }
}

#[test]
fn generated_c_monitors_match_the_reference() {
    let fs = formulas(COUNT);
    let dir = workdir("c");
    let states = vec!["x".to_string(), "y".to_string()];
    let mut main = String::from("#include <stdio.h>\n#include <stdlib.h>\n");
    let mut sources = Vec::new();
    for (i, (_, f)) in fs.iter().enumerate() {
        let (h, c) = monitor_code::c(f, "s", &states, &format!("m{i}"), &format!("m{i}.h"));
        std::fs::write(dir.join(format!("m{i}.h")), h).unwrap();
        std::fs::write(dir.join(format!("m{i}.c")), c).unwrap();
        sources.push(dir.join(format!("m{i}.c")));
        main.push_str(&format!("#include \"m{i}.h\"\n"));
    }
    main.push_str("static double xs[4096][2]; static int n;\n");
    for i in 0..fs.len() {
        main.push_str(&format!(
            "static void run{i}(void) {{ m{i}_monitor m; m{i}_verdict v; int k; m{i}_init(&m); for (k = 0; k < n; k++) if (m{i}_push(&m, xs[k], &v)) printf(\"%llu %s %d\\n\", (unsigned long long)v.step, fmt(v.robustness), v.satisfied); }}\n"
        ));
    }
    let fmt = "static const char *fmt(double r) { static char buf[64]; if (r == 1.0/0.0) return \"inf\"; if (r == -1.0/0.0) return \"-inf\"; snprintf(buf, sizeof buf, \"%.17g\", r); return buf; }\n";
    main = main.replacen("static double xs", &format!("{fmt}static double xs"), 1);
    main.push_str("int main(int argc, char **argv) {\n    int which = atoi(argv[1]);\n    (void)argc;\n    while (n < 4096 && scanf(\"%lf %lf\", &xs[n][0], &xs[n][1]) == 2) n++;\n    switch (which) {\n");
    for i in 0..fs.len() {
        main.push_str(&format!("    case {i}: run{i}(); break;\n"));
    }
    main.push_str("    }\n    return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    let exe = dir.join("monitors");
    let o = Command::new("cc").args(["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", "-Wno-overlength-strings"]).arg(dir.join("main.c")).args(&sources).arg("-lm").arg("-o").arg(&exe).output().unwrap();
    assert!(o.status.success(), "cc:\n{}", String::from_utf8_lossy(&o.stderr));
    for x in traces(6) {
        for (i, (text, f)) in fs.iter().enumerate() {
            compare("c", text, f, &x, &run(&exe, i, &x));
        }
    }
}

#[test]
fn compile_emits_monitor_files() {
    let dir = workdir("cli");
    let base = dir.join("mon");
    let o = Command::new(env!("CARGO_BIN_EXE_stlc"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["compile", "specs/recorded_log.stl", "--emit", "monitor-c", "-o", base.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let h = std::fs::read_to_string(dir.join("mon.h")).unwrap();
    assert!(h.contains("stl_healthy_push") && h.contains("#define STL_HEALTHY_LENGTH 200u") && h.contains("STL_HEALTHY_STATES 3"));
    assert!(std::fs::read_to_string(dir.join("mon.c")).unwrap().contains("#include \"mon.h\""));
    let o = Command::new(env!("CARGO_BIN_EXE_stlc")).current_dir(env!("CARGO_MANIFEST_DIR")).args(["compile", "specs/recorded_log.stl", "--emit", "monitor-rust"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("pub fn push(&mut self, x: &[f64; STATES]) -> Option<Verdict>"));
    let o = Command::new(env!("CARGO_BIN_EXE_stlc")).current_dir(env!("CARGO_MANIFEST_DIR")).args(["compile", "specs/recorded_log.stl", "--emit", "monitor-c"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "monitor-c needs -o");
}
