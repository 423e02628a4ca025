//! The streaming monitor: samples in one at a time, each step's verdict out as soon
//! as it is decidable, memory bounded by the formula's windows (not the trace).
//!
//! It interprets the same node network as the generated monitors
//! ([`super::network`]), with O(1) amortised work per node and sample whatever the
//! windows: `G`/`F` by monotone deques, until by sliding-window aggregation of
//! `Stretch` summaries. For the truncate convention, [`Stream::finish`] evaluates the steps the
//! trace end left undecided on the last L(φ) samples it keeps, with the offline
//! monitor: a step's value depends only on samples from that step on.

use std::collections::VecDeque;

use super::network::{plan, Op, Plan};
use crate::ir::Formula;

/// The verdict for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The step decided.
    pub step: usize,
    /// Its robustness.
    pub robustness: f64,
    /// Its exact boolean verdict.
    pub satisfied: bool,
}

/// A delay line: the last `len` values written.
#[derive(Debug, Clone)]
struct Line {
    buf: Vec<f64>,
    pos: usize,
}

impl Line {
    fn new(delay: usize) -> Self {
        Line { buf: vec![0.0; delay + 1], pos: 0 }
    }
    fn push(&mut self, v: f64) {
        self.pos = (self.pos + 1) % self.buf.len();
        self.buf[self.pos] = v;
    }
    /// The value written `delay` pushes ago.
    fn oldest(&self) -> f64 {
        self.buf[(self.pos + 1) % self.buf.len()]
    }

    /// A child's value `delay` steps late: recorded when the child emitted one.
    fn delayed(&mut self, value: f64, emitted: bool, delay: usize) -> f64 {
        if delay == 0 {
            return value;
        }
        if emitted {
            self.push(value);
        }
        self.oldest()
    }
}

#[derive(Debug, Clone)]
enum State {
    None,
    Nary(Vec<Line>),
    Window(VecDeque<(usize, f64)>),
    Until { lines: [Line; 2], window: UntilWindow, before: VecDeque<(usize, f64)> },
}

/// Summary of `f U g` over a stretch of steps i..j: m = min f on it, u = the
/// until's value at i with witnesses in the stretch. Stretches compose (earlier
/// first) by (m₁, u₁) ⊕ (m₂, u₂) = (min(m₁, m₂), max(u₁, min(m₁, u₂))), an
/// associative operation, so a sliding window of them is a two-stack queue with
/// O(1) amortised work per step (sliding-window aggregation).
#[derive(Debug, Clone, Copy)]
struct Stretch {
    m: f64,
    u: f64,
}

impl Stretch {
    const EMPTY: Stretch = Stretch { m: f64::INFINITY, u: f64::NEG_INFINITY };

    fn step(f: f64, g: f64) -> Stretch {
        Stretch { m: f, u: g.min(f) }
    }

    fn then(self, later: Stretch) -> Stretch {
        Stretch { m: self.m.min(later.m), u: self.u.max(self.m.min(later.u)) }
    }
}

/// The window \[k+a, k+b\] of (f, g) steps as a two-stack queue of stretches.
#[derive(Debug, Clone, Default)]
struct UntilWindow {
    /// Oldest on top; each with the summary of itself and everything newer in `front`.
    front: Vec<(usize, f64, Stretch)>,
    /// Newest last; `back_sum` summarises all of it.
    back: Vec<(usize, f64, f64)>,
    back_sum: Option<Stretch>,
}

impl UntilWindow {
    fn len(&self) -> usize {
        self.front.len() + self.back.len()
    }

    fn push(&mut self, s: usize, f: f64, g: f64) {
        self.back.push((s, f, g));
        self.back_sum = Some(self.back_sum.unwrap_or(Stretch::EMPTY).then(Stretch::step(f, g)));
    }

    /// Remove the oldest step; its index and f value.
    fn pop(&mut self) -> Option<(usize, f64)> {
        if self.front.is_empty() {
            let mut acc = Stretch::EMPTY;
            while let Some((s, f, g)) = self.back.pop() {
                acc = Stretch::step(f, g).then(acc);
                self.front.push((s, f, acc));
            }
            self.back_sum = None;
        }
        self.front.pop().map(|(s, f, _)| (s, f))
    }

    fn value(&self) -> f64 {
        let front = self.front.last().map_or(Stretch::EMPTY, |e| e.2);
        front.then(self.back_sum.unwrap_or(Stretch::EMPTY)).u
    }
}

#[derive(Debug, Clone)]
struct Net {
    v: Vec<f64>,
    ok: Vec<bool>,
    state: Vec<State>,
}

impl Net {
    fn new(p: &Plan) -> Self {
        let state = p
            .nodes
            .iter()
            .map(|n| match &n.op {
                Op::Nary { children, .. } => State::Nary(children.iter().map(|(_, d)| Line::new(*d)).collect()),
                Op::Window { a, b, .. } => State::Window(VecDeque::with_capacity((b - a + 1) as usize)),
                Op::Until { f, g, .. } => State::Until { lines: [Line::new(f.1), Line::new(g.1)], window: UntilWindow::default(), before: VecDeque::new() },
                _ => State::None,
            })
            .collect();
        Net { v: vec![0.0; p.nodes.len()], ok: vec![false; p.nodes.len()], state }
    }

    fn step(&mut self, p: &Plan, t: usize, x: &[f64], boolean: bool) -> Option<f64> {
        for (i, node) in p.nodes.iter().enumerate() {
            let (v, ok) = match (&node.op, &mut self.state[i]) {
                (Op::Const(c), _) => (if boolean { c.signum() } else { *c }, true),
                (Op::Pred { coeffs, constant }, _) => {
                    let eta = constant + coeffs.iter().zip(x).map(|(c, v)| c * v).sum::<f64>();
                    (if boolean { if eta >= 0.0 { 1.0 } else { -1.0 } } else { eta }, true)
                }
                (Op::Not(c), _) => (-self.v[*c], self.ok[*c]),
                (Op::Nary { is_min, children }, State::Nary(lines)) => {
                    let mut acc = if *is_min { f64::INFINITY } else { f64::NEG_INFINITY };
                    for ((c, d), line) in children.iter().zip(lines.iter_mut()) {
                        let val = line.delayed(self.v[*c], self.ok[*c], *d);
                        acc = if *is_min { acc.min(val) } else { acc.max(val) };
                    }
                    (acc, t >= node.delay)
                }
                (Op::Window { is_min, child, a, b }, State::Window(dq)) => {
                    if self.ok[*child] {
                        let s = t - p.nodes[*child].delay;
                        let w = (b - a) as usize;
                        let val = self.v[*child];
                        while dq.front().is_some_and(|(idx, _)| s >= w && *idx < s - w) {
                            dq.pop_front();
                        }
                        while dq.back().is_some_and(|(_, u)| if *is_min { *u >= val } else { *u <= val }) {
                            dq.pop_back();
                        }
                        dq.push_back((s, val));
                        (dq.front().map_or(val, |(_, u)| *u), s >= *b as usize)
                    } else {
                        (0.0, false)
                    }
                }
                (Op::Until { f, g, a, b }, State::Until { lines, window, before }) => {
                    let mut aligned = [0.0; 2];
                    for (k, ((c, d), line)) in [f, g].into_iter().zip(lines.iter_mut()).enumerate() {
                        aligned[k] = line.delayed(self.v[*c], self.ok[*c], *d);
                    }
                    let (a, b) = (*a as usize, *b as usize);
                    let dd = node.delay - b;
                    if t >= dd {
                        // Output k = s − b: f U[0,b−a] g over [k+a, s] in `window`,
                        // and f on [k, k+a−1] (the steps that left it) as a sliding min.
                        let s = t - dd;
                        window.push(s, aligned[0], aligned[1]);
                        if window.len() > b - a + 1 {
                            let (idx, fv) = window.pop().expect("non-empty");
                            while before.back().is_some_and(|(_, u)| *u >= fv) {
                                before.pop_back();
                            }
                            before.push_back((idx, fv));
                        }
                        if s >= b {
                            while before.front().is_some_and(|(idx, _)| *idx < s - b) {
                                before.pop_front();
                            }
                            let hold = if a == 0 { f64::INFINITY } else { before.front().map_or(f64::INFINITY, |(_, u)| *u) };
                            (hold.min(window.value()), true)
                        } else {
                            (0.0, false)
                        }
                    } else {
                        (0.0, false)
                    }
                }
                _ => unreachable!("state matches its op"),
            };
            self.v[i] = v;
            self.ok[i] = ok;
        }
        let root = p.nodes.len() - 1;
        self.ok[root].then_some(self.v[root])
    }
}

/// The streaming monitor of one formula.
///
/// The verdict of a min/max network is the sign of its robustness wherever that
/// is not zero (the ±1 leaves are monotone images of the predicates' η, and
/// min/max commute with monotone maps), so the ±1 network runs only once a
/// robustness of exactly 0 has been met: it is started then on the last L(φ)+1
/// samples (a step's value depends on samples from that step on only) and runs
/// alongside from there. Logs without exact ties cost one network, not two.
#[derive(Debug, Clone)]
pub struct Stream {
    formula: Formula,
    plan: Plan,
    robustness: Net,
    /// The ±1 network, once needed, and the global step its own step 0 is.
    truth: Option<(Net, usize)>,
    t: usize,
    /// The last L(φ)+1 samples: for the ±1 network's start and [`Stream::finish`].
    recent: VecDeque<Vec<f64>>,
    length: usize,
}

impl Stream {
    /// A streaming monitor of `f`.
    pub fn new(f: &Formula) -> Self {
        let plan = plan(f);
        let length = f.length() as usize;
        Stream { formula: f.clone(), robustness: Net::new(&plan), truth: None, plan, t: 0, recent: VecDeque::with_capacity(length + 1), length }
    }

    /// Take the next sample; the verdict of the step it decided, if any.
    pub fn push(&mut self, x: &[f64]) -> Option<Step> {
        let t = self.t;
        self.t += 1;
        // A full window gives its oldest buffer to the newest sample.
        let mut slot = if self.recent.len() == self.length + 1 { self.recent.pop_front().unwrap_or_default() } else { Vec::with_capacity(x.len()) };
        slot.clear();
        slot.extend_from_slice(x);
        self.recent.push_back(slot);
        let r = self.robustness.step(&self.plan, t, x, false);
        let b = match &mut self.truth {
            Some((net, base)) => net.step(&self.plan, t - *base, x, true),
            None => None,
        };
        let robustness = r?;
        let step = t - self.length;
        let satisfied = match b {
            Some(truth) => truth > 0.0,
            None if robustness != 0.0 => robustness > 0.0,
            None => self.start_truth(step),
        };
        Some(Step { step, robustness, satisfied })
    }

    /// Start the ±1 network at global step `step` on the samples since then
    /// (the last L(φ)+1), and give its verdict for `step`.
    fn start_truth(&mut self, step: usize) -> bool {
        let mut net = Net::new(&self.plan);
        let mut verdict = None;
        for (i, x) in self.recent.iter().enumerate() {
            verdict = net.step(&self.plan, i, x, true);
        }
        self.truth = Some((net, step));
        // The last sample decides step 0 of the new network: `step`.
        verdict.is_some_and(|v| v > 0.0)
    }

    /// The steps the trace end left undecided, with windows cut at the last sample.
    pub fn finish(&self) -> Vec<Step> {
        let n = self.t;
        let first = n.saturating_sub(self.length);
        let suffix: Vec<Vec<f64>> = self.recent.iter().skip(self.recent.len() - (n - first)).cloned().collect();
        let sig = super::monitor(&self.formula, &suffix);
        (0..suffix.len()).map(|i| Step { step: first + i, robustness: sig.robustness[i], satisfied: sig.verdict[i] }).collect()
    }
}
