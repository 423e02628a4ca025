//! Infeasibility proofs before branching: bound propagation over the rows
//! (activity-based tightening, integers rounded) and probing on the binaries
//! (fix one to 0 or 1, propagate; a side that cannot hold fixes it the other
//! way). Solver-independent and cheap — milliseconds where branch and bound can
//! take seconds to exhaust a segment that cannot meet its target.
//!
//! Only a proof is used: a model is reported infeasible when propagation
//! empties a variable's domain or a row's reachable activity misses its
//! right-hand side by more than 10⁻⁷·(1 + |rhs|), and every tightened bound is
//! relaxed by a rounding allowance, so floating-point error can only weaken a
//! proof, never invent one.

use super::{Model, Sense};

/// How much a row or a domain must be violated to count as a proof.
const GAP: f64 = 1e-7;

/// Relative allowance for rounding on every tightened bound.
const SLACK: f64 = 1e-9;

/// Rounds of propagation per call, at most (each round visits every row).
const ROUNDS: usize = 60;

/// Passes of probing over all binaries, at most.
const PASSES: usize = 4;

/// What presolving found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// No row can be met: proven infeasible.
    Infeasible,
    /// Not refuted (the solver decides).
    Open,
}

/// Variable domains being tightened.
#[derive(Debug, Clone)]
struct Domains {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// Bound propagation, then probing on every binary; `Infeasible` only with a proof.
pub fn refute(m: &Model) -> Verdict {
    let mut d = Domains { lo: m.vars.iter().map(|v| v.lo).collect(), hi: m.vars.iter().map(|v| v.hi).collect() };
    if !propagate(m, &mut d) {
        return Verdict::Infeasible;
    }
    let binaries: Vec<usize> = (0..m.vars.len()).filter(|&v| m.vars[v].integer && m.vars[v].lo == 0.0 && m.vars[v].hi == 1.0).collect();
    for _ in 0..PASSES {
        let mut fixed_any = false;
        for &b in &binaries {
            if d.lo[b] == d.hi[b] {
                continue;
            }
            for value in [1.0, 0.0] {
                let mut trial = d.clone();
                trial.lo[b] = value;
                trial.hi[b] = value;
                if !propagate(m, &mut trial) {
                    // b cannot take `value`: it takes the other one.
                    let other = 1.0 - value;
                    d.lo[b] = other;
                    d.hi[b] = other;
                    if !propagate(m, &mut d) {
                        return Verdict::Infeasible;
                    }
                    fixed_any = true;
                    break;
                }
            }
        }
        if !fixed_any {
            break;
        }
    }
    Verdict::Open
}

/// Tighten `d` by every row until nothing changes (or [`ROUNDS`]); `false`
/// when a row or a domain is proven empty.
fn propagate(m: &Model, d: &mut Domains) -> bool {
    for _ in 0..ROUNDS {
        let mut changed = false;
        for row in &m.rows {
            let ok = match row.sense {
                Sense::Ge => tighten(m, d, &row.terms, 1.0, row.rhs, &mut changed),
                Sense::Le => tighten(m, d, &row.terms, -1.0, -row.rhs, &mut changed),
                Sense::Eq => tighten(m, d, &row.terms, 1.0, row.rhs, &mut changed) && tighten(m, d, &row.terms, -1.0, -row.rhs, &mut changed),
            };
            if !ok {
                return false;
            }
        }
        if !changed {
            break;
        }
    }
    true
}

/// The row `sign · Σ terms ≥ rhs`: `false` if its largest activity misses rhs;
/// otherwise each variable's bound implied by the others' largest activity.
fn tighten(m: &Model, d: &mut Domains, terms: &[(usize, f64)], sign: f64, rhs: f64, changed: &mut bool) -> bool {
    // The largest activity, its finite part and how many terms are unbounded.
    let best = |d: &Domains, v: usize, c: f64| if c > 0.0 { c * d.hi[v] } else { c * d.lo[v] };
    let (mut finite, mut unbounded, mut last_unbounded) = (0.0, 0, usize::MAX);
    for &(v, c) in terms {
        let b = best(d, v, sign * c);
        if b.is_finite() {
            finite += b;
        } else {
            unbounded += 1;
            last_unbounded = v;
        }
    }
    if unbounded == 0 && finite < rhs - GAP * (1.0 + rhs.abs()) {
        return false;
    }
    if unbounded > 1 {
        return true;
    }
    for &(v, c) in terms {
        let c = sign * c;
        let b = best(d, v, c);
        // The others' largest activity: all finite, or v is the one unbounded term.
        let others = match (unbounded, b.is_finite()) {
            (0, _) => finite - b,
            (_, false) if v == last_unbounded => finite,
            _ => continue,
        };
        // c·x_v ≥ rhs − others
        let bound = (rhs - others) / c;
        let allowance = SLACK * (1.0 + bound.abs() + others.abs() / c.abs());
        if c > 0.0 {
            let mut lo = bound - allowance;
            if m.vars[v].integer {
                lo = (lo - 1e-9).ceil();
            }
            if lo > d.lo[v] {
                if lo > d.hi[v] + GAP * (1.0 + d.hi[v].abs()) {
                    return false;
                }
                *changed |= moved(d.lo[v], lo);
                d.lo[v] = lo.min(d.hi[v]);
            }
        } else {
            let mut hi = bound + allowance;
            if m.vars[v].integer {
                hi = (hi + 1e-9).floor();
            }
            if hi < d.hi[v] {
                if hi < d.lo[v] - GAP * (1.0 + d.lo[v].abs()) {
                    return false;
                }
                *changed |= moved(d.hi[v], hi);
                d.hi[v] = hi.max(d.lo[v]);
            }
        }
    }
    true
}

/// A bound moved enough to be worth another round (not a crawl of
/// rounding-sized steps; from an infinite bound, any move).
fn moved(old: f64, new: f64) -> bool {
    !old.is_finite() || (new - old).abs() > 1e-9 * (1.0 + old.abs())
}
