//! The streaming monitor: samples in one at a time, each step's verdict out as soon
//! as it is decidable, memory bounded by the formula's windows (not the trace).
//!
//! It interprets the same node network as the generated monitors
//! ([`super::network`]): `G`/`F` windows cost O(1) amortised per sample, an until
//! O(b). For the truncate convention, [`Stream::finish`] evaluates the steps the
//! trace end left undecided on the last L(φ) samples it keeps, with the offline
//! monitor: a step's value depends only on samples from that step on.

use std::collections::VecDeque;

use super::network::{plan, Op, Plan};
use crate::ir::Formula;

/// The verdict for one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    pub step: usize,
    pub robustness: f64,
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
}

#[derive(Debug, Clone)]
enum State {
    None,
    Nary(Vec<Line>),
    Window(VecDeque<(usize, f64)>),
    Until { lines: [Line; 2], f: Vec<f64>, g: Vec<f64> },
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
                Op::Until { f, g, b, .. } => State::Until { lines: [Line::new(f.1), Line::new(g.1)], f: vec![0.0; *b as usize + 1], g: vec![0.0; *b as usize + 1] },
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
                        let val = if *d == 0 {
                            self.v[*c]
                        } else {
                            if self.ok[*c] {
                                line.push(self.v[*c]);
                            }
                            line.oldest()
                        };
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
                (Op::Until { f, g, a, b }, State::Until { lines, f: fb, g: gb }) => {
                    let mut aligned = [0.0; 2];
                    for (k, ((c, d), line)) in [f, g].into_iter().zip(lines.iter_mut()).enumerate() {
                        aligned[k] = if *d == 0 {
                            self.v[*c]
                        } else {
                            if self.ok[*c] {
                                line.push(self.v[*c]);
                            }
                            line.oldest()
                        };
                    }
                    let dd = node.delay - *b as usize;
                    if t >= dd {
                        let s = t - dd;
                        let len = *b as usize + 1;
                        fb[s % len] = aligned[0];
                        gb[s % len] = aligned[1];
                        if s >= *b as usize {
                            let k = s - *b as usize;
                            let (mut best, mut run) = (f64::NEG_INFINITY, f64::INFINITY);
                            for j in 0..len {
                                let at = (k + j) % len;
                                run = run.min(fb[at]);
                                if j >= *a as usize {
                                    best = best.max(gb[at].min(run));
                                }
                            }
                            (best, true)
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
#[derive(Debug, Clone)]
pub struct Stream {
    formula: Formula,
    plan: Plan,
    robustness: Net,
    truth: Net,
    t: usize,
    /// The last L(φ) samples, for [`Stream::finish`].
    recent: VecDeque<Vec<f64>>,
    length: usize,
}

impl Stream {
    pub fn new(f: &Formula) -> Self {
        let plan = plan(f);
        let length = f.length() as usize;
        Stream { formula: f.clone(), robustness: Net::new(&plan), truth: Net::new(&plan), plan, t: 0, recent: VecDeque::with_capacity(length + 1), length }
    }

    /// L(φ): step k is decided by sample k + L.
    pub fn length(&self) -> usize {
        self.length
    }

    /// Take the next sample; the verdict of the step it decided, if any.
    pub fn push(&mut self, x: &[f64]) -> Option<Step> {
        let t = self.t;
        self.t += 1;
        if self.length > 0 {
            if self.recent.len() == self.length {
                self.recent.pop_front();
            }
            self.recent.push_back(x.to_vec());
        }
        // Both networks see every sample, decided or not.
        let r = self.robustness.step(&self.plan, t, x, false);
        let b = self.truth.step(&self.plan, t, x, true);
        let (robustness, truth) = (r?, b?);
        Some(Step { step: t - self.length, robustness, satisfied: truth > 0.0 })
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
