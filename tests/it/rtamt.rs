//! Differential tests against RTAMT (PyPI), an independent STL monitor: its
//! offline discrete-time robustness must equal ours under `--tail truncate` for
//! G, F, boolean operators and predicates. Its until excludes the witness step k'
//! where the paper (and stlc) include it; that difference is tested explicitly.
//!
//! Runs where `python3 -c "import rtamt"` works; `.ci/run` installs RTAMT and sets
//! STLC_REQUIRE_RTAMT=1, which turns a missing RTAMT into a failure.

use std::io::Write;
use std::process::{Command, Stdio};

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::monitor::monitor;

fn rtamt_available() -> bool {
    let ok = Command::new("python3").args(["-c", "import rtamt"]).output().is_ok_and(|o| o.status.success());
    if !ok {
        assert!(std::env::var_os("STLC_REQUIRE_RTAMT").is_none(), "RTAMT is required (STLC_REQUIRE_RTAMT) but python3 cannot import it");
        eprintln!("skipping: RTAMT is not installed (pip install rtamt)");
    }
    ok
}

const DRIVER: &str = r#"
import json, sys, rtamt
jobs = json.load(sys.stdin)
out = []
for job in jobs:
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    spec.declare_var('x', 'float')
    spec.declare_var('y', 'float')
    spec.spec = job['rtamt']
    spec.parse()
    n = len(job['x'])
    res = spec.evaluate({'time': list(range(n)), 'x': job['x'], 'y': job['y']})
    out.append([None if v[1] != v[1] else (str(v[1]) if v[1] in (float('inf'), float('-inf')) else v[1]) for v in res])
print(json.dumps(out))
"#;

/// Run RTAMT on (formula in RTAMT syntax, trace) jobs; one Python process for all.
fn rtamt(jobs: &[(String, Vec<Vec<f64>>)]) -> Vec<Vec<f64>> {
    let input: Vec<serde_json::Value> = jobs
        .iter()
        .map(|(f, x)| serde_json::json!({"rtamt": f, "x": x.iter().map(|s| s[0]).collect::<Vec<_>>(), "y": x.iter().map(|s| s[1]).collect::<Vec<_>>()}))
        .collect();
    let mut child = Command::new("python3").args(["-c", DRIVER]).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    child.stdin.take().unwrap().write_all(serde_json::to_string(&input).unwrap().as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let v: Vec<Vec<serde_json::Value>> = serde_json::from_slice(&out.stdout).unwrap();
    v.into_iter()
        .map(|row| {
            row.into_iter()
                .map(|c| match c {
                    serde_json::Value::String(s) if s == "inf" => f64::INFINITY,
                    serde_json::Value::String(s) if s == "-inf" => f64::NEG_INFINITY,
                    c => c.as_f64().unwrap(),
                })
                .collect()
        })
        .collect()
}

/// A formula in both syntaxes (fully parenthesised).
fn pair() -> impl Strategy<Value = (String, String)> {
    let leaf = prop_oneof![
        (-3i32..4).prop_map(|c| (format!("x >= {c}"), format!("(x >= {c})"))),
        (-3i32..4).prop_map(|c| (format!("y <= {c}"), format!("(y <= {c})"))),
        (-2i32..3).prop_map(|c| (format!("x - y >= {c}"), format!("(x - y >= {c})"))),
    ];
    let interval = (0u32..4, 0u32..5).prop_map(|(a, w)| (a, a + w));
    leaf.prop_recursive(4, 20, 2, move |inner| {
        prop_oneof![
            inner.clone().prop_map(|(s, r)| (format!("!({s})"), format!("(not {r})"))),
            (inner.clone(), inner.clone()).prop_map(|((s1, r1), (s2, r2))| (format!("({s1}) & ({s2})"), format!("({r1} and {r2})"))),
            (inner.clone(), inner.clone()).prop_map(|((s1, r1), (s2, r2))| (format!("({s1}) | ({s2})"), format!("({r1} or {r2})"))),
            (interval.clone(), inner.clone()).prop_map(|((a, b), (s, r))| (format!("G[{a},{b}] ({s})"), format!("(always[{a},{b}] {r})"))),
            (interval.clone(), inner.clone()).prop_map(|((a, b), (s, r))| (format!("F[{a},{b}] ({s})"), format!("(eventually[{a},{b}] {r})"))),
        ]
    })
}

fn traces() -> impl Strategy<Value = Vec<Vec<f64>>> {
    // RTAMT's evaluate fails on one-sample traces: at least two.
    prop::collection::vec(prop::collection::vec((-4i32..5).prop_map(|v| v as f64 / 2.0), 2), 2..25)
}

fn ours(text: &str, x: &[Vec<f64>]) -> Vec<f64> {
    let a = analyse(format!("model m {{ state x, y; }}\nspec s = {text};").as_bytes(), &Limits::default(), false);
    monitor(&a.program().unwrap_or_else(|| panic!("{text}")).specs[0].formula, x).robustness
}

#[test]
fn robustness_agrees_with_rtamt_on_g_f_and_boolean_operators() {
    if !rtamt_available() {
        return;
    }
    let mut runner = TestRunner::deterministic();
    type Case = ((String, String), Vec<Vec<f64>>);
    let cases: Vec<Case> =
        (0..300).map(|_| (pair().new_tree(&mut runner).unwrap().current(), traces().new_tree(&mut runner).unwrap().current())).collect();
    let jobs: Vec<(String, Vec<Vec<f64>>)> = cases.iter().map(|((_, r), x)| (r.clone(), x.clone())).collect();
    let theirs = rtamt(&jobs);
    for (((s, r), x), t) in cases.iter().zip(&theirs) {
        assert_eq!(&ours(s, x), t, "{s}  /  RTAMT: {r}  on {x:?}");
    }
}

/// RTAMT's until: some k' in the window with g there and f on [k, k'), k' excluded.
fn exclusive_until(f: &[f64], g: &[f64], a: usize, b: usize, k: usize) -> f64 {
    let n = f.len();
    (k + a..=(k + b).min(n - 1)).map(|t| g[t].min(f[k..t].iter().copied().fold(f64::INFINITY, f64::min))).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn until_differs_from_rtamt_exactly_by_the_witness_step() {
    if !rtamt_available() {
        return;
    }
    // The paper's until needs f at k' too; RTAMT's does not.
    let x = vec![vec![1.0, 0.0], vec![1.0, 0.0], vec![0.0, 0.0]];
    let t = rtamt(&[("((x >= 1) until[0,2] (x <= 0))".into(), x.clone())]);
    assert_eq!(t[0][0], 0.0, "RTAMT: satisfied, f need not hold at k' = 2");
    assert_eq!(ours("x >= 1 U[0,2] x <= 0", &x)[0], -1.0, "stlc: violated, f fails at k' = 2");
    // On random traces RTAMT equals the exclusive definition, and stlc the inclusive one.
    let mut runner = TestRunner::deterministic();
    let mut jobs = Vec::new();
    let mut params = Vec::new();
    for _ in 0..100 {
        let x = traces().new_tree(&mut runner).unwrap().current();
        let (a, w, c1, c2) = (0usize..3, 0usize..4, -2i32..3, -2i32..3).new_tree(&mut runner).unwrap().current();
        jobs.push((format!("((x >= {c1}) until[{a},{}] (y <= {c2}))", a + w), x.clone()));
        params.push((a, a + w, c1, c2, x));
    }
    let theirs = rtamt(&jobs);
    let mut differ = 0;
    for ((a, b, c1, c2, x), t) in params.iter().zip(&theirs) {
        let f: Vec<f64> = x.iter().map(|s| s[0] - *c1 as f64).collect();
        let g: Vec<f64> = x.iter().map(|s| *c2 as f64 - s[1]).collect();
        let mine = ours(&format!("x >= {c1} U[{a},{b}] y <= {c2}"), x);
        for k in 0..x.len() {
            assert_eq!(t[k], exclusive_until(&f, &g, *a, *b, k), "RTAMT's until is the exclusive one");
            differ += usize::from(t[k] != mine[k]);
        }
    }
    assert!(differ > 0, "the two semantics differ on some random traces");
}
