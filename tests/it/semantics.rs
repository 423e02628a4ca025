//! The reference semantics on hand-computed cases.

use stlc::check::Limits;
use stlc::driver::analyse;
use stlc::ir::Formula;
use stlc::semantics::{robustness, satisfies, support};

fn spec(src: &str) -> Formula {
    let a = analyse(format!("model m {{ state x, y; }}\nspec s = {src};").as_bytes(), &Limits::default(), false);
    a.program().unwrap_or_else(|| panic!("{:?}", a.diagnostics)).specs[0].formula.clone()
}

fn trace(xs: &[f64]) -> Vec<Vec<f64>> {
    xs.iter().map(|x| vec![*x, 0.0]).collect()
}

#[test]
fn predicates_and_boolean_operators() {
    let x = trace(&[2.0]);
    assert_eq!(robustness(&spec("x >= 1"), &x, 0), 1.0);
    assert_eq!(robustness(&spec("x <= 1"), &x, 0), -1.0);
    assert_eq!(robustness(&spec("!(x >= 1)"), &x, 0), -1.0);
    assert_eq!(robustness(&spec("x >= 1 & x <= 5"), &x, 0), 1.0);
    assert_eq!(robustness(&spec("x >= 3 | x <= 2.5"), &x, 0), 0.5);
    assert_eq!(robustness(&spec("x >= 3 -> y >= 1"), &x, 0), 1.0);
    assert_eq!(robustness(&spec("2*x - 0.5*y + 1 >= 4"), &x, 0), 1.0);
    // η = 0 satisfies a (non-strict) predicate, and its negation does not.
    let zero = trace(&[1.0]);
    assert!(satisfies(&spec("x >= 1"), &zero, 0));
    assert!(!satisfies(&spec("!(x >= 1)"), &zero, 0));
    assert!(satisfies(&spec("x > 1"), &zero, 0), "strict comparisons are non-strict");
}

#[test]
fn temporal_windows() {
    let x = trace(&[0.0, 1.0, 2.0, 3.0]);
    assert_eq!(robustness(&spec("G[0,2] x >= 1"), &x, 0), -1.0);
    assert_eq!(robustness(&spec("G[1,3] x >= 1"), &x, 0), 0.0);
    assert_eq!(robustness(&spec("F[1,3] x >= 3"), &x, 0), 0.0);
    assert_eq!(robustness(&spec("F[0,1] x >= 3"), &x, 0), -2.0);
    // min(max(-2,-1,0), max(-1,0,1))
    assert_eq!(robustness(&spec("G[0,1] F[0,2] x >= 2"), &x, 0), 0.0);
    assert_eq!(robustness(&spec("G[0,2] x >= 1"), &x, 1), 0.0);
    assert!(satisfies(&spec("F[2,2] x >= 2"), &x, 0));
}

#[test]
fn until_includes_the_witness_step() {
    // f at every step of [k, k'] including k' (the paper's semantics).
    let f_fails_at_witness = trace(&[1.0, 1.0, 0.0]);
    let u = spec("x >= 1 U[0,2] x <= 0");
    assert!(!satisfies(&u, &f_fails_at_witness, 0));
    assert_eq!(robustness(&u, &f_fails_at_witness, 0), -1.0);
    let both_at_witness = trace(&[1.0, 1.0, 2.0]);
    let u2 = spec("x >= 1 U[0,2] x >= 2");
    assert!(satisfies(&u2, &both_at_witness, 0));
    assert_eq!(robustness(&u2, &both_at_witness, 0), 0.0);
    // The witness must lie in [k+a, k+b].
    assert!(!satisfies(&spec("x >= 1 U[0,1] x >= 2"), &both_at_witness, 0));
}

#[test]
fn windows_past_the_trace_end_are_cut() {
    let x = trace(&[5.0, 5.0]);
    assert_eq!(robustness(&spec("G[0,10] x >= 1"), &x, 0), 4.0);
    assert_eq!(robustness(&spec("G[3,10] x >= 1"), &x, 0), f64::INFINITY);
    assert_eq!(robustness(&spec("F[3,10] x >= 1"), &x, 0), f64::NEG_INFINITY);
}

#[test]
fn support_is_the_complete_interval() {
    let s = support(&spec("G[2,7] F[0,5] x >= 1"));
    assert_eq!((s.a, s.b), (2, 12));
    let s = support(&spec("F[20,42] G[0,3] x >= 1 & G[1,2] y >= 0"));
    assert_eq!((s.a, s.b), (1, 45));
    let s = support(&spec("x >= 0 U[3,4] y >= 0"));
    assert_eq!((s.a, s.b), (0, 4));
}
