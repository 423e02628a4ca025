//! The reference semantics: boolean satisfaction and quantitative robustness of an
//! IR formula at a time step of a finite discrete trace, written as the paper
//! defines them, for clarity rather than speed. Everything else in stlc (the split,
//! synthesis, the fast monitor) is tested against these two functions.
//!
//! A trace is a slice of samples, each a state vector in the model's state order.
//! Windows are cut at the end of the trace: a `G` over no samples holds (+∞), an
//! `F` or `U` over no samples fails (−∞). With at least `k + L(φ) + 1` samples no
//! window is ever cut, and the result is exactly the paper's. Past windows (`O`,
//! `H`, `S`) are cut at the start the same way: steps before 0 do not exist.

use crate::ir::{Formula, Interval, Kind};

/// The steps `k + a ..= k + b` that exist in a trace of `n` samples.
fn window(k: usize, i: Interval, n: usize) -> std::ops::Range<usize> {
    let lo = k + i.a as usize;
    let hi = (k + i.b as usize + 1).min(n);
    lo..hi.max(lo)
}

/// The steps `k − b ..= k − a` that exist (none below 0).
fn past(k: usize, i: Interval) -> std::ops::Range<usize> {
    let hi = (k + 1).saturating_sub(i.a as usize);
    k.saturating_sub(i.b as usize)..hi
}

/// `(x, k) ⊨ f`.
pub fn satisfies(f: &Formula, x: &[Vec<f64>], k: usize) -> bool {
    match &f.kind {
        Kind::True => true,
        Kind::False => false,
        Kind::Pred(p) => k < x.len() && p.eval(&x[k]) >= 0.0,
        Kind::Term(t) => k < x.len() && t.eval(&x[k]) >= 0.0,
        Kind::Not(g) => !satisfies(g, x, k),
        Kind::And(gs) => gs.iter().all(|g| satisfies(g, x, k)),
        Kind::Or(gs) => gs.iter().any(|g| satisfies(g, x, k)),
        Kind::Always(i, g) => window(k, *i, x.len()).all(|t| satisfies(g, x, t)),
        Kind::Eventually(i, g) => window(k, *i, x.len()).any(|t| satisfies(g, x, t)),
        // some k' in [k+a, k+b] with g at k' and f at every k'' in [k, k'] (k' included)
        Kind::Until(a, i, b) => window(k, *i, x.len()).any(|t| satisfies(b, x, t) && (k..=t).all(|s| satisfies(a, x, s))),
        Kind::Once(i, g) => past(k, *i).any(|t| satisfies(g, x, t)),
        Kind::Historically(i, g) => past(k, *i).all(|t| satisfies(g, x, t)),
        // some k' in [k−b, k−a] with g at k' and f at every k'' in [k', k] (k' included)
        Kind::Since(a, i, b) => past(k, *i).any(|t| satisfies(b, x, t) && (t..=k).all(|s| satisfies(a, x, s))),
    }
}

/// ρ(x, f, k).
pub fn robustness(f: &Formula, x: &[Vec<f64>], k: usize) -> f64 {
    match &f.kind {
        Kind::True => f64::INFINITY,
        Kind::False => f64::NEG_INFINITY,
        Kind::Pred(p) => {
            if k < x.len() {
                p.eval(&x[k])
            } else {
                f64::NEG_INFINITY
            }
        }
        Kind::Term(t) => {
            if k < x.len() {
                t.eval(&x[k])
            } else {
                f64::NEG_INFINITY
            }
        }
        Kind::Not(g) => -robustness(g, x, k),
        Kind::And(gs) => gs.iter().map(|g| robustness(g, x, k)).fold(f64::INFINITY, f64::min),
        Kind::Or(gs) => gs.iter().map(|g| robustness(g, x, k)).fold(f64::NEG_INFINITY, f64::max),
        Kind::Always(i, g) => window(k, *i, x.len()).map(|t| robustness(g, x, t)).fold(f64::INFINITY, f64::min),
        Kind::Eventually(i, g) => window(k, *i, x.len()).map(|t| robustness(g, x, t)).fold(f64::NEG_INFINITY, f64::max),
        Kind::Until(a, i, b) => window(k, *i, x.len())
            .map(|t| {
                let hold = (k..=t).map(|s| robustness(a, x, s)).fold(f64::INFINITY, f64::min);
                robustness(b, x, t).min(hold)
            })
            .fold(f64::NEG_INFINITY, f64::max),
        Kind::Once(i, g) => past(k, *i).map(|t| robustness(g, x, t)).fold(f64::NEG_INFINITY, f64::max),
        Kind::Historically(i, g) => past(k, *i).map(|t| robustness(g, x, t)).fold(f64::INFINITY, f64::min),
        Kind::Since(a, i, b) => past(k, *i)
            .map(|t| {
                let hold = (t..=k).map(|s| robustness(a, x, s)).fold(f64::INFINITY, f64::min);
                robustness(b, x, t).min(hold)
            })
            .fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The range of sample indices `f` reads when evaluated at time 0: its complete
/// interval. For `G[a,b] F[0,c] γ` this is `[a, b+c]`. A past operator's reach
/// before its step is cut at 0 (no sample precedes the first).
pub fn support(f: &Formula) -> Interval {
    match &f.kind {
        Kind::True | Kind::False | Kind::Pred(_) | Kind::Term(_) => Interval::new(0, 0),
        Kind::Not(g) => support(g),
        Kind::And(gs) | Kind::Or(gs) => {
            let s: Vec<Interval> = gs.iter().map(support).collect();
            Interval::new(s.iter().map(|i| i.a).min().unwrap_or(0), s.iter().map(|i| i.b).max().unwrap_or(0))
        }
        Kind::Always(i, g) | Kind::Eventually(i, g) => {
            let s = support(g);
            Interval::new(i.a + s.a, i.b + s.b)
        }
        Kind::Until(a, i, b) => {
            let (sa, sb) = (support(a), support(b));
            Interval::new(sa.a.min(i.a + sb.a), (i.b + sa.b).max(i.b + sb.b))
        }
        Kind::Once(i, g) | Kind::Historically(i, g) => {
            let s = support(g);
            Interval::new(s.a.saturating_sub(i.b), s.b.saturating_sub(i.a).max(s.a.saturating_sub(i.b)))
        }
        Kind::Since(a, i, b) => {
            let (sa, sb) = (support(a), support(b));
            Interval::new(sa.a.min(sb.a).saturating_sub(i.b), sa.b.max(sb.b))
        }
    }
}
