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

#[test]
fn terms_by_hand() {
    let at = |src: &str, x: f64, y: f64| robustness(&spec(src), &[vec![x, y]], 0);
    assert_eq!(at("x * y >= 2", 3.0, 1.5), 2.5);
    assert_eq!(at("abs(x - 5) <= 1", 4.5, 0.0), 0.5);
    assert_eq!(at("abs(x - 5) <= 1", 7.0, 0.0), -1.0);
    // A term as a formula is `term >= 0`; a state as a formula is `state >= 0`.
    assert_eq!(at("x - 2 * y", 1.0, 2.0), -3.0);
    assert_eq!(at("y", 1.0, -0.5), -0.5);
    assert_eq!(at("x & y", 1.0, -0.5), -0.5);
    assert_eq!(at("!(x * x)", 3.0, 0.0), -9.0);
    assert_eq!(at("-abs(y) * 2 + x / 4 >= 0", 2.0, 0.25), 0.0);
    assert!(satisfies(&spec("-abs(y) * 2 + x / 4 >= 0"), &[vec![2.0, 0.25]], 0));
}

/// An arithmetic expression, its text and its value computed here from the
/// text's own tree (an evaluator independent of stlc's lowering).
#[derive(Debug, Clone)]
enum E {
    Num(f64),
    X,
    Y,
    Neg(Box<E>),
    Abs(Box<E>),
    Bin(Box<E>, char, Box<E>),
}

impl E {
    fn text(&self) -> String {
        match self {
            E::Num(v) => format!("{v}"),
            E::X => "x".into(),
            E::Y => "y".into(),
            E::Neg(e) => format!("-({})", e.text()),
            E::Abs(e) => format!("abs({})", e.text()),
            E::Bin(a, op, b) => format!("({} {op} {})", a.text(), b.text()),
        }
    }
    fn eval(&self, x: f64, y: f64) -> f64 {
        match self {
            E::Num(v) => *v,
            E::X => x,
            E::Y => y,
            E::Neg(e) => -e.eval(x, y),
            E::Abs(e) => e.eval(x, y).abs(),
            E::Bin(a, '+', b) => a.eval(x, y) + b.eval(x, y),
            E::Bin(a, '-', b) => a.eval(x, y) - b.eval(x, y),
            E::Bin(a, '*', b) => a.eval(x, y) * b.eval(x, y),
            E::Bin(a, _, b) => a.eval(x, y) / b.eval(x, y),
        }
    }
}

fn expr() -> impl proptest::strategy::Strategy<Value = E> {
    use proptest::prelude::*;
    let leaf = prop_oneof![(-4i32..5).prop_map(|v| E::Num(v as f64 / 2.0)), Just(E::X), Just(E::Y)];
    leaf.prop_recursive(4, 24, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|e| E::Neg(Box::new(e))),
            inner.clone().prop_map(|e| E::Abs(Box::new(e))),
            (inner.clone(), prop_oneof![Just('+'), Just('-'), Just('*')], inner.clone()).prop_map(|(a, op, b)| E::Bin(Box::new(a), op, Box::new(b))),
            // Division by a non-zero constant only: by a state it is E0201.
            (inner, prop_oneof![Just(0.5), Just(2.0), Just(-4.0)]).prop_map(|(a, k)| E::Bin(Box::new(a), '/', Box::new(E::Num(k)))),
        ]
    })
}

proptest::proptest! {
    /// Lowering a term (constant folding, affine parts merged into one form,
    /// products and `abs` kept) keeps its value: as a formula and compared with
    /// a constant, its robustness is the expression's value. The samples and
    /// constants are small multiples of 1/2, so every sum and product here is
    /// exact in binary, whatever the order.
    #[test]
    fn a_term_lowers_to_its_value(e in expr(), x in -6i32..7, y in -6i32..7, c in -4i32..5) {
        let (x, y, c) = (x as f64 / 2.0, y as f64 / 2.0, c as f64);
        let want = e.eval(x, y);
        proptest::prop_assert_eq!(robustness(&spec(&e.text()), &[vec![x, y]], 0), want, "{}", e.text());
        proptest::prop_assert_eq!(robustness(&spec(&format!("{} <= {c}", e.text())), &[vec![x, y]], 0), c - want, "{}", e.text());
    }
}
