//! The fast offline monitor: the robustness signal of any formula at every step of
//! a trace in O(|φ|·n) time, whatever the window lengths.
//!
//! Bottom-up, one signal per node. `G`/`F` windows are sliding minima/maxima with a
//! monotone deque (Lemire 2006). Until uses the decomposition
//! `f U[a,b] g = G[0,a] f ∧ (f U[0,b−a] g shifted by a)` (exact for the paper's
//! inclusive until, for robustness as for truth), and `f U[0,w] g` is computed
//! backwards in time with one deque: moving from k+1 to k caps every candidate by
//! ρ_f(k), which keeps their order, so capping only collapses the deque's largest
//! entries into one.
//!
//! Windows are cut at the end of the trace as in [`crate::semantics`]; [`Signal`]
//! records from which step on a value depends on samples the trace does not have
//! (undecided).
//!
//! Boolean verdicts come from the same computation on ±1 values (a predicate is +1
//! where η ≥ 0), since every operator is a composition of min and max.

pub mod align;
pub mod fleet;
pub mod job;
pub mod log;
pub mod network;
pub mod report;
pub mod stream;

use std::collections::VecDeque;

use crate::ir::{Formula, Interval, Kind};

/// How values whose window reaches past the last sample are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tail {
    /// Not a number: the trace is too short to decide (default).
    Undecided,
    /// Windows cut at the last sample (empty G = +∞, empty F = −∞), as RTAMT's
    /// offline monitor does.
    Truncate,
}

impl Tail {
    /// Both, in the order the front ends list them.
    pub const ALL: [Tail; 2] = [Tail::Undecided, Tail::Truncate];

    /// Its name, as `--tail` and `tail=` take it.
    pub fn name(self) -> &'static str {
        match self {
            Tail::Undecided => "undecided",
            Tail::Truncate => "truncate",
        }
    }
}

impl std::str::FromStr for Tail {
    type Err = String;
    fn from_str(s: &str) -> Result<Tail, String> {
        Tail::ALL.into_iter().find(|t| t.name() == s).ok_or_else(|| format!("`{s}` is not a tail: undecided or truncate"))
    }
}

/// A formula's robustness and verdict at every step of a trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Robustness at every step.
    pub robustness: Vec<f64>,
    /// The boolean verdict at every step.
    pub verdict: Vec<bool>,
    /// Steps `decided..` depend on samples past the end of the trace.
    pub decided: usize,
}

impl Signal {
    /// Robustness at `k` under `tail`: `None` when undecided.
    pub fn at(&self, k: usize, tail: Tail) -> Option<f64> {
        match tail {
            Tail::Truncate => self.robustness.get(k).copied(),
            Tail::Undecided => (k < self.decided).then(|| self.robustness[k]),
        }
    }
}

/// Evaluate `f` on `trace` (samples in the model's state order).
pub fn monitor(f: &Formula, trace: &[Vec<f64>]) -> Signal {
    let n = trace.len();
    let robustness = eval(f, trace, &|eta| eta);
    let verdict = eval(f, trace, &|eta| if eta >= 0.0 { 1.0 } else { -1.0 }).into_iter().map(|v| v > 0.0).collect();
    let l = f.length() as usize;
    Signal { robustness, verdict, decided: n.saturating_sub(l) }
}

/// The signal of every node, bottom-up; `leaf` maps a predicate's η to its value.
fn eval(f: &Formula, x: &[Vec<f64>], leaf: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let n = x.len();
    match &f.kind {
        Kind::True => vec![f64::INFINITY; n],
        Kind::False => vec![f64::NEG_INFINITY; n],
        Kind::Pred(p) => x.iter().map(|s| leaf(p.eval(s))).collect(),
        Kind::Term(t) => x.iter().map(|s| leaf(t.eval(s))).collect(),
        Kind::Not(g) => eval(g, x, leaf).into_iter().map(|v| -v).collect(),
        Kind::And(gs) => gs.iter().map(|g| eval(g, x, leaf)).reduce(|a, b| a.iter().zip(&b).map(|(p, q)| p.min(*q)).collect()).unwrap_or_else(|| vec![f64::INFINITY; n]),
        Kind::Or(gs) => gs.iter().map(|g| eval(g, x, leaf)).reduce(|a, b| a.iter().zip(&b).map(|(p, q)| p.max(*q)).collect()).unwrap_or_else(|| vec![f64::NEG_INFINITY; n]),
        Kind::Always(i, g) => sliding(&eval(g, x, leaf), *i, true),
        Kind::Eventually(i, g) => sliding(&eval(g, x, leaf), *i, false),
        Kind::Until(a, i, b) => until(&eval(a, x, leaf), &eval(b, x, leaf), *i),
        // The past is the future of the reversed trace: windows cut at step 0 as
        // the future's are cut at the last sample.
        Kind::Once(i, g) => reversed(sliding(&reversed(eval(g, x, leaf)), *i, false)),
        Kind::Historically(i, g) => reversed(sliding(&reversed(eval(g, x, leaf)), *i, true)),
        Kind::Since(a, i, b) => reversed(until(&reversed(eval(a, x, leaf)), &reversed(eval(b, x, leaf)), *i)),
    }
}

fn reversed(mut s: Vec<f64>) -> Vec<f64> {
    s.reverse();
    s
}

/// out\[k\] = min (or max) of s over [k+a, min(k+b, n−1)]; an empty window gives
/// +∞ for min and −∞ for max. One pass backwards with a monotone deque.
pub fn sliding(s: &[f64], i: Interval, is_min: bool) -> Vec<f64> {
    let n = s.len();
    let (a, b) = (i.a as usize, i.b as usize);
    let empty = if is_min { f64::INFINITY } else { f64::NEG_INFINITY };
    let better = |p: f64, q: f64| if is_min { p <= q } else { p >= q };
    let mut out = vec![empty; n];
    // Deque of indices t, values monotone (best at the front = largest t side).
    let mut dq: VecDeque<usize> = VecDeque::new();
    let mut next = n; // next index to push (we push t = k + a, going down)
    for k in (0..n).rev() {
        let lo = k + a;
        if lo >= n {
            continue;
        }
        let hi = (k + b).min(n - 1);
        // Push every t in [lo, next) (only new low indices arrive as k decreases).
        while next > lo {
            next -= 1;
            if next > hi {
                continue;
            }
            while let Some(&t) = dq.back() {
                if better(s[next], s[t]) {
                    dq.pop_back();
                } else {
                    break;
                }
            }
            dq.push_back(next);
        }
        while let Some(&t) = dq.front() {
            if t > hi {
                dq.pop_front();
            } else {
                break;
            }
        }
        if let Some(&t) = dq.front() {
            out[k] = s[t];
        }
    }
    out
}

/// ρ of `f U[a,b] g` at every step (the paper's until, inclusive of k').
pub fn until(f: &[f64], g: &[f64], i: Interval) -> Vec<f64> {
    let n = f.len();
    let (a, w) = (i.a as usize, (i.b - i.a) as usize);
    let u0 = until_from_zero(f, g, w);
    if a == 0 {
        return u0;
    }
    let hold = sliding(f, Interval::new(0, i.a), true);
    (0..n).map(|k| if k + a < n { hold[k].min(u0[k + a]) } else { f64::NEG_INFINITY }).collect()
}

/// ρ of `f U[0,w] g`: max over t ∈ \[k, k+w\] of min(g(t), min f over \[k, t\]).
fn until_from_zero(f: &[f64], g: &[f64], w: usize) -> Vec<f64> {
    let n = f.len();
    let mut out = vec![f64::NEG_INFINITY; n];
    // (t, value), values non-increasing from front (oldest = largest t) to back.
    let mut dq: VecDeque<(usize, f64)> = VecDeque::new();
    for k in (0..n).rev() {
        // Cap every candidate by f(k): the largest ones collapse into one entry,
        // kept with the newest (smallest) index among them, which lives longest.
        let cap = f[k];
        let mut collapsed: Option<usize> = None;
        while let Some(&(t, v)) = dq.front() {
            if v >= cap {
                collapsed = Some(t);
                dq.pop_front();
            } else {
                break;
            }
        }
        if let Some(t) = collapsed {
            dq.push_front((t, cap));
        }
        // The new candidate t = k.
        let v = g[k].min(f[k]);
        while let Some(&(_, u)) = dq.back() {
            if u <= v {
                dq.pop_back();
            } else {
                break;
            }
        }
        dq.push_back((k, v));
        while let Some(&(t, _)) = dq.front() {
            if t > k + w {
                dq.pop_front();
            } else {
                break;
            }
        }
        if let Some(&(_, v)) = dq.front() {
            out[k] = v;
        }
    }
    out
}

/// Refuse, before anything is allocated, a monitor of `spec` whose buffers would
/// exceed `limits.max_monitor_values`: the two networks with their block
/// buffers, and the samples of the undecided steps and of a block.
pub fn check_limits(spec: &crate::check::Spec, states: usize, limits: &crate::check::Limits) -> Result<(), crate::diagnostics::Diagnostic> {
    let blocks = 2 * stream::BLOCK_VALUES as u64;
    let values = 2 * network::plan(&spec.formula).buffered_values() + blocks + (spec.length as u64 + spec.formula.history() + stream::BLOCK as u64) * states as u64;
    if values <= limits.max_monitor_values {
        return Ok(());
    }
    Err(crate::diagnostics::Diagnostic::new(
        crate::diagnostics::codes::JOB_LIMIT,
        spec.span,
        format!("monitoring `{}` would buffer {values} values, beyond the limit of {}", spec.name, limits.max_monitor_values),
    )
    .label("the windows of this formula are too long to monitor in bounded memory")
    .help_asking("shorten the windows, or raise the limit", crate::diagnostics::Setting::MaxMonitorValues))
}
