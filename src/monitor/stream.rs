//! The streaming monitor: samples in, each step's verdict out as soon as it is
//! decidable, memory bounded by the formula's windows (not the trace).
//!
//! It evaluates the node network of [`super::network`] (the one the generated
//! monitors compile) a block of samples at a time: each node extends its output
//! signal over every step the block made computable, in one tight loop per
//! node, so dispatch costs once per node and block instead of once per node and
//! sample (blocks are shorter for formulas of many nodes: [`BLOCK_VALUES`]).
//! `G`/`F` windows are van Herk / Gil-Werman sliding extrema (`Sliding`) and
//! until is a sliding-window aggregation of `Stretch` summaries, O(1) per node
//! and step whatever the windows; a node keeps only the values its parent has yet to read (the
//! delay lines). A block ends when it is full or when the reader has no more
//! input at hand ([`Stream::flush`]), so a live log's verdicts are not held back.
//! For the truncate convention, [`Stream::finish`] evaluates the steps the trace
//! end left undecided on the last L(φ) samples it keeps, with the offline
//! monitor: a step's value depends only on samples from that step on.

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

/// Samples taken before the network runs on them, at most.
pub const BLOCK: usize = 1024;

/// Values one network's block buffers may hold: a formula of many nodes runs
/// shorter blocks, so the buffers stay within this whatever its size.
pub const BLOCK_VALUES: usize = 1 << 18;

/// The block length for a network of `nodes` nodes.
fn block_len(nodes: usize) -> usize {
    (BLOCK_VALUES / nodes.max(1)).clamp(1, BLOCK)
}

/// A monotone deque of (step, value) in a ring: values increasing from the
/// front for a sliding minimum, decreasing for a maximum (until's sliding min
/// of f over the steps that left its window).
#[derive(Debug, Clone)]
struct Deque {
    ring: Vec<(usize, f64)>,
    head: usize,
    len: usize,
    mask: usize,
}

impl Deque {
    /// Room for `n` entries (it grows if need be).
    fn new(n: usize) -> Self {
        let cap = n.max(1).next_power_of_two();
        Deque { ring: vec![(0, 0.0); cap], head: 0, len: 0, mask: cap - 1 }
    }

    #[inline]
    fn front(&self) -> Option<(usize, f64)> {
        (self.len > 0).then(|| self.ring[self.head])
    }

    #[cold]
    fn grow(&mut self) {
        let mut bigger = Deque::new(2 * self.ring.len());
        for i in 0..self.len {
            bigger.ring[i] = self.ring[(self.head + i) & self.mask];
        }
        bigger.len = self.len;
        *self = bigger;
    }

    /// Drop entries older than `first`.
    #[inline]
    fn evict_before(&mut self, first: usize) {
        while self.len > 0 && self.ring[self.head].0 < first {
            self.head = (self.head + 1) & self.mask;
            self.len -= 1;
        }
    }

    /// Enter `(step, value)`, dropping the entries it dominates (`MIN`: those
    /// not below it; else those not above it). With `EARLIER`, an equal entry
    /// stays (ties go to the earlier step, as the past's reference evaluator,
    /// which runs the future's backwards, has them).
    #[inline]
    fn enter<const MIN: bool, const EARLIER: bool>(&mut self, step: usize, value: f64) {
        while self.len > 0 {
            let back = self.ring[(self.head + self.len - 1) & self.mask].1;
            let dominated = match (MIN, EARLIER) {
                (true, false) => back >= value,
                (false, false) => back <= value,
                (true, true) => back > value,
                (false, true) => back < value,
            };
            if dominated {
                self.len -= 1;
            } else {
                break;
            }
        }
        if self.len == self.ring.len() {
            self.grow();
        }
        self.ring[(self.head + self.len) & self.mask] = (step, value);
        self.len += 1;
    }

}

/// Sliding extrema by van Herk / Gil-Werman: the child's values (the last w
/// before a run, then the run's) cut into blocks of w + 1; the window \[s − w, s\]
/// is the suffix extremum of its first block from s − w on and the prefix
/// extremum of its second up to s. Three comparisons per value and no branch on
/// the data, where a monotone deque's loops mispredict on signals that turn
/// often (a random walk through a region's edges). Ties go to the latest
/// value, as in a deque that drops the entries a new one does not beat.
#[derive(Debug, Clone, Default)]
struct Sliding {
    /// The child's last values before the next step (at most w of them).
    tail: Vec<f64>,
    /// Scratch of a run: the tail and the new values, their blocks' prefix and
    /// suffix extrema.
    all: Vec<f64>,
    prefix: Vec<f64>,
    suffix: Vec<f64>,
}

impl Sliding {
    /// Slide the window \[s − w, s\] over the child's steps `s = from, from + 1,
    /// …` with `values`; from step `emit_from` on, each window's extremum is the
    /// output for step s − b.
    fn slide<const MIN: bool>(&mut self, values: &[f64], from: usize, w: usize, emit_from: usize, out: &mut Vec<f64>) {
        // `a` strictly beats `b`.
        let beats = |a: f64, b: f64| if MIN { a < b } else { a > b };
        let base = from - self.tail.len();
        self.all.clear();
        self.all.extend_from_slice(&self.tail);
        self.all.extend_from_slice(values);
        let n = self.all.len();
        self.prefix.resize(n, 0.0);
        self.suffix.resize(n, 0.0);
        for start in (0..n).step_by(w + 1) {
            let block = &self.all[start..(start + w + 1).min(n)];
            let (prefix, suffix) = (&mut self.prefix[start..start + block.len()], &mut self.suffix[start..start + block.len()]);
            let mut acc = block[0];
            for (p, &v) in prefix.iter_mut().zip(block) {
                acc = if beats(acc, v) { acc } else { v };
                *p = acc;
            }
            let mut acc = block[block.len() - 1];
            for (s, &v) in suffix.iter_mut().zip(block).rev() {
                acc = if beats(v, acc) { v } else { acc };
                *s = acc;
            }
        }
        let first = self.tail.len().max(w).max(emit_from.saturating_sub(base));
        if first < n {
            let (older, newer) = (&self.suffix[first - w..n - w], &self.prefix[first..n]);
            out.extend(older.iter().zip(newer).map(|(&o, &p)| if beats(o, p) { o } else { p }));
        }
        let keep = n.min(w);
        self.tail.clear();
        self.tail.extend_from_slice(&self.all[n - keep..]);
    }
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

    /// `self` then `later`: for until the value is read at the earliest step
    /// (f must hold from there to a witness); for since (`PAST`) at the latest
    /// (f must hold from a witness to there).
    fn then<const PAST: bool>(self, later: Stretch) -> Stretch {
        let u = if PAST { later.u.max(self.u.min(later.m)) } else { self.u.max(self.m.min(later.u)) };
        Stretch { m: self.m.min(later.m), u }
    }
}

/// The window \[k+a, k+b\] of (f, g) steps as a two-stack queue of stretches
/// (for since, `PAST`, the window \[k−b, k−a\]).
#[derive(Debug, Clone, Default)]
struct UntilWindow<const PAST: bool> {
    /// Oldest on top; each with the summary of itself and everything newer in `front`.
    front: Vec<(usize, f64, Stretch)>,
    /// Newest last; `back_sum` summarises all of it.
    back: Vec<(usize, f64, f64)>,
    back_sum: Option<Stretch>,
}

impl<const PAST: bool> UntilWindow<PAST> {
    fn len(&self) -> usize {
        self.front.len() + self.back.len()
    }

    fn push(&mut self, s: usize, f: f64, g: f64) {
        self.back.push((s, f, g));
        self.back_sum = Some(self.back_sum.unwrap_or(Stretch::EMPTY).then::<PAST>(Stretch::step(f, g)));
    }

    /// Remove the oldest step; its index and f value.
    fn pop(&mut self) -> Option<(usize, f64)> {
        if self.front.is_empty() {
            let mut acc = Stretch::EMPTY;
            while let Some((s, f, g)) = self.back.pop() {
                acc = Stretch::step(f, g).then::<PAST>(acc);
                self.front.push((s, f, acc));
            }
            self.back_sum = None;
        }
        self.front.pop().map(|(s, f, _)| (s, f))
    }

    fn value(&self) -> f64 {
        let front = self.front.last().map_or(Stretch::EMPTY, |e| e.2);
        front.then::<PAST>(self.back_sum.unwrap_or(Stretch::EMPTY)).u
    }
}

/// What a node keeps between blocks besides its output.
#[derive(Debug, Clone)]
enum State {
    None,
    /// A window's sliding extrema and the next child step it takes.
    Window { sliding: Sliding, next: usize },
    /// An until's window, the f values that left it (a sliding min), the next step taken.
    Until { window: UntilWindow<false>, before: Deque, next: usize },
    /// A past window's monotone deque.
    Past { deque: Deque },
    /// A since's window and the f values of the steps after it (a sliding min).
    Since { window: UntilWindow<true>, after: Deque },
}

/// A node's output signal: values for steps `base..base + values.len()`, kept
/// until its parent has read them.
#[derive(Debug, Clone)]
struct Output {
    values: Vec<f64>,
    base: usize,
}

impl Output {
    fn next(&self) -> usize {
        self.base + self.values.len()
    }

    fn at(&self, step: usize) -> f64 {
        self.values[step - self.base]
    }

    /// The values for steps `from..to`.
    fn range(&self, from: usize, to: usize) -> &[f64] {
        &self.values[from - self.base..to - self.base]
    }

    /// Forget the steps before `step`: the parent has read them.
    fn release_before(&mut self, step: usize) {
        self.values.drain(..step - self.base);
        self.base = step;
    }
}

/// One evaluation of the network: robustness, or (`boolean`) the ±1 truth
/// values, from step `origin` on.
#[derive(Debug, Clone)]
struct Net {
    outputs: Vec<Output>,
    state: Vec<State>,
    origin: usize,
    boolean: bool,
}

impl Net {
    fn new(p: &Plan, origin: usize, boolean: bool) -> Self {
        let state = p
            .nodes
            .iter()
            .map(|n| match &n.op {
                Op::Window { .. } => State::Window { sliding: Sliding::default(), next: origin },
                Op::Until { a, .. } => State::Until { window: UntilWindow::default(), before: Deque::new(*a as usize + 1), next: origin },
                Op::Past { a, b, .. } => State::Past { deque: Deque::new((b - a) as usize + 1) },
                Op::Since { a, .. } => State::Since { window: UntilWindow::default(), after: Deque::new(*a as usize + 1) },
                _ => State::None,
            })
            .collect();
        let outputs = p.nodes.iter().map(|_| Output { values: Vec::new(), base: origin }).collect();
        Net { outputs, state, origin, boolean }
    }

    /// Extend every node's output over the steps `samples` (row-major, `dim`
    /// values each, the first being step `first`; `n` samples in all) make
    /// computable. The root's new values are then in its output.
    fn run(&mut self, p: &Plan, samples: &[f64], first: usize, dim: usize, n: usize) {
        for (i, node) in p.nodes.iter().enumerate() {
            let (children, rest) = self.outputs.split_at_mut(i);
            let out = &mut rest[0];
            // Steps below `end` have all their samples.
            let end = n.saturating_sub(node.delay).max(out.base);
            let from = out.next();
            match (&node.op, &mut self.state[i]) {
                (Op::Const(c), _) => {
                    let c = if self.boolean { c.signum() } else { *c };
                    out.values.resize(end - out.base, c);
                }
                (Op::Pred { coeffs, constant }, _) => {
                    let rows = &samples[(from - first) * dim..(end - first) * dim];
                    let start = out.values.len();
                    eta(coeffs, *constant, rows, dim, end - from, &mut out.values);
                    if self.boolean {
                        out.values[start..].iter_mut().for_each(|v| *v = if *v >= 0.0 { 1.0 } else { -1.0 });
                    }
                }
                (Op::Term(t), _) => {
                    let rows = &samples[(from - first) * dim..(end - first) * dim];
                    let boolean = self.boolean;
                    out.values.extend((0..end - from).map(|r| {
                        let v = t.eval(&rows[r * dim..(r + 1) * dim]);
                        if boolean { if v >= 0.0 { 1.0 } else { -1.0 } } else { v }
                    }));
                }
                (Op::Not(c), _) => {
                    out.values.extend(children[*c].range(from, end).iter().map(|v| -v));
                    children[*c].release_before(end);
                }
                (Op::Nary { is_min, children: cs }, _) => {
                    // Child by child over the whole range (vectorisable), in the
                    // order a per-step fold would combine them.
                    let start = out.values.len();
                    out.values.resize(end - out.base, if *is_min { f64::INFINITY } else { f64::NEG_INFINITY });
                    let acc = &mut out.values[start..];
                    for (c, _) in cs {
                        let vals = children[*c].range(from, end);
                        if *is_min {
                            acc.iter_mut().zip(vals).for_each(|(a, v)| *a = a.min(*v));
                        } else {
                            acc.iter_mut().zip(vals).for_each(|(a, v)| *a = a.max(*v));
                        }
                        children[*c].release_before(end);
                    }
                }
                (Op::Window { is_min, child, a, b }, State::Window { sliding, next }) => {
                    let (w, b) = ((b - a) as usize, *b as usize);
                    let input = &children[*child];
                    let values = input.range(*next, input.next());
                    // Window [s − w, s] of the child: the output for step s − b.
                    if *is_min {
                        sliding.slide::<true>(values, *next, w, self.origin + b, &mut out.values);
                    } else {
                        sliding.slide::<false>(values, *next, w, self.origin + b, &mut out.values);
                    }
                    *next = input.next();
                    children[*child].release_before(*next);
                }
                (Op::Until { f, g, a, b }, State::Until { window, before, next }) => {
                    let (a, b) = (*a as usize, *b as usize);
                    let (fo, go) = (&children[f.0], &children[g.0]);
                    let last = fo.next().min(go.next());
                    for s in *next..last {
                        // Output k = s − b: f U[0,b−a] g over [k+a, s] in `window`,
                        // and f on [k, k+a−1] (the steps that left it) as a sliding min.
                        window.push(s, fo.at(s), go.at(s));
                        if window.len() > b - a + 1 {
                            let (idx, fv) = window.pop().expect("non-empty");
                            before.enter::<true, false>(idx, fv);
                        }
                        if s >= self.origin + b {
                            before.evict_before(s - b);
                            let hold = if a == 0 { f64::INFINITY } else { before.front().map_or(f64::INFINITY, |(_, u)| u) };
                            out.values.push(hold.min(window.value()));
                        }
                    }
                    *next = last.max(*next);
                    children[f.0].release_before(*next);
                    children[g.0].release_before(*next);
                }
                (Op::Past { is_min, child, a, b }, State::Past { deque }) => {
                    // Step s takes the child at s − a in and lets s − b − 1 go.
                    let (a, b) = (*a as usize, *b as usize);
                    let input = &children[*child];
                    let empty = if *is_min { f64::INFINITY } else { f64::NEG_INFINITY };
                    for s in from..end {
                        if s >= self.origin + a {
                            if *is_min {
                                deque.enter::<true, true>(s - a, input.at(s - a));
                            } else {
                                deque.enter::<false, true>(s - a, input.at(s - a));
                            }
                        }
                        deque.evict_before(s.saturating_sub(b));
                        out.values.push(deque.front().map_or(empty, |(_, v)| v));
                    }
                    let keep = end.saturating_sub(a).max(input.base);
                    children[*child].release_before(keep);
                }
                (Op::Since { f, g, a, b }, State::Since { window, after }) => {
                    // Output s: f S[0,b−a] g over [s−b, s−a] in `window`, and f on
                    // [s−a+1, s] (the steps after it) as a sliding min.
                    let (a, b) = (*a as usize, *b as usize);
                    let (fo, go) = (&children[f.0], &children[g.0]);
                    for s in from..end {
                        if a > 0 {
                            after.enter::<true, true>(s, fo.at(s));
                            after.evict_before((s + 1).saturating_sub(a));
                        }
                        if s >= self.origin + a {
                            window.push(s - a, fo.at(s - a), go.at(s - a));
                            if window.len() > b - a + 1 {
                                window.pop();
                            }
                        }
                        let hold = if a == 0 { f64::INFINITY } else { after.front().map_or(f64::INFINITY, |(_, u)| u) };
                        out.values.push(hold.min(window.value()));
                    }
                    let keep = end.saturating_sub(a);
                    let (fb, gb) = (fo.base, go.base);
                    children[f.0].release_before(keep.max(fb));
                    children[g.0].release_before(keep.max(gb));
                }
                _ => unreachable!("state matches its op"),
            }
            debug_assert_eq!(out.next(), end.max(from), "node {i} covers the computable steps");
        }
    }

    fn root(&mut self) -> &mut Output {
        self.outputs.last_mut().expect("a network has a root")
    }
}

/// η = coeffs · x + constant for each of the `count` samples of `rows`
/// (row-major, `dim` values each) into `out`, with the fold order of
/// [`crate::ir::Affine::eval`] (a sum from −0, then the constant), specialised
/// for the usual small dimensions.
fn eta(coeffs: &[f64], constant: f64, rows: &[f64], dim: usize, count: usize, out: &mut Vec<f64>) {
    // Into slots made first: a loop of stores without a capacity check each,
    // which the compiler vectorises.
    let start = out.len();
    out.resize(start + count, 0.0);
    let out = &mut out[start..];
    match (dim, coeffs) {
        (1, &[c0]) => out.iter_mut().zip(rows).for_each(|(o, x)| *o = (c0 * x) + constant),
        (2, &[c0, c1]) => out.iter_mut().zip(rows.chunks_exact(2)).for_each(|(o, x)| *o = (c0 * x[0] + c1 * x[1]) + constant),
        (3, &[c0, c1, c2]) => out.iter_mut().zip(rows.chunks_exact(3)).for_each(|(o, x)| *o = (c0 * x[0] + c1 * x[1] + c2 * x[2]) + constant),
        // By index, not `chunks_exact`: a model may have no states (dim 0).
        _ => out.iter_mut().enumerate().for_each(|(r, o)| *o = coeffs.iter().zip(&rows[r * dim..(r + 1) * dim]).map(|(c, v)| c * v).sum::<f64>() + constant),
    }
}

/// The streaming monitor of one formula.
///
/// The verdict of a min/max network is the sign of its robustness wherever that
/// is not zero (the ±1 leaves are monotone images of the predicates' η, and
/// min/max commute with monotone maps), so the ±1 network runs only once a
/// robustness of exactly 0 has been met: it is started at that step (a step's
/// value depends on samples from that step on only) and runs alongside until
/// L + 1 steps pass without another tie. Logs without exact ties cost one
/// network, logs with a few pay for the second near them only.
#[derive(Debug, Clone)]
pub struct Stream {
    formula: Formula,
    plan: Plan,
    robustness: Net,
    truth: Option<Net>,
    /// Samples from step `first` on, row-major: the steps not yet decided (at
    /// most L(φ) after a block) and the block being taken.
    samples: Vec<f64>,
    first: usize,
    /// Values per sample, from the first one.
    dim: Option<usize>,
    /// Samples taken.
    n: usize,
    /// Samples the network has run on.
    run: usize,
    /// Samples per block.
    block: usize,
    /// The last step whose robustness was exactly 0.
    last_tie: usize,
    /// The first step not yet decided (`first` is earlier by the formula's
    /// history when it has past operators: [`Formula::history`]).
    undecided: usize,
    /// Samples kept before `undecided` for the past operators.
    history: usize,
    /// The formula has past operators: the ±1 network runs throughout.
    past: bool,
}

impl Stream {
    /// A streaming monitor of `f`.
    pub fn new(f: &Formula) -> Self {
        let plan = plan(f);
        let block = block_len(plan.nodes.len());
        // A past operator reads the steps before the one decided, so the ±1
        // network cannot start at a tie: it runs from the first sample on.
        let past = f.has_past();
        let truth = past.then(|| Net::new(&plan, 0, true));
        let history = f.history() as usize;
        Stream { formula: f.clone(), robustness: Net::new(&plan, 0, false), truth, plan, samples: Vec::new(), first: 0, dim: None, n: 0, run: 0, block, last_tie: 0, undecided: 0, history, past }
    }

    /// Take the next sample. A full block runs the network: `out` sees every
    /// step then decided, in order.
    pub fn push(&mut self, x: &[f64], out: &mut impl FnMut(Step)) {
        let dim = *self.dim.get_or_insert(x.len());
        debug_assert_eq!(x.len(), dim, "every sample has the model's states");
        // Value by value: a sample is a few numbers, too few for a memcpy call.
        self.samples.extend(x.iter().copied());
        self.n += 1;
        if self.n - self.run >= self.block {
            self.flush(out);
        }
    }

    /// Run the network on the samples taken so far: `out` sees every step they
    /// decided, in order.
    pub fn flush(&mut self, out: &mut impl FnMut(Step)) {
        if self.run == self.n {
            return;
        }
        let dim = self.dim.unwrap_or(0);
        self.robustness.run(&self.plan, &self.samples, self.first, dim, self.n);
        let from = self.robustness.root().base;
        let to = self.robustness.root().next();
        // One scan of the block for ties: the last is looked for only if there is a first.
        let values = &self.robustness.root().values;
        if let Some(first_tie) = values.iter().position(|r| *r == 0.0) {
            self.last_tie = from + values.iter().rposition(|r| *r == 0.0).unwrap_or(first_tie);
            if self.truth.is_none() {
                self.truth = Some(Net::new(&self.plan, from + first_tie, true));
            }
        }
        if let Some(truth) = &mut self.truth {
            truth.run(&self.plan, &self.samples, self.first, dim, self.n);
        }
        let robustness = self.robustness.root();
        let truth = self.truth.as_mut().map(Net::root);
        for (k, &r) in (from..to).zip(&robustness.values) {
            let satisfied = match &truth {
                Some(t) if k >= t.base => t.at(k) > 0.0,
                _ => r > 0.0,
            };
            out(Step { step: k, robustness: r, satisfied });
        }
        robustness.release_before(to);
        if let Some(t) = truth {
            t.release_before(to);
        }
        // Long after the last tie the ±1 network is not needed: a later tie
        // starts a new one at its step (on the samples kept from there on).
        let length = self.plan.nodes.last().map_or(0, |root| root.delay);
        if self.truth.is_some() && !self.past && to > self.last_tie + length + 1 {
            self.truth = None;
        }
        self.run = self.n;
        // Keep the samples of the undecided steps only, and the history before them.
        let keep = to.saturating_sub(self.history).max(self.first);
        self.samples.drain(..(keep - self.first) * dim);
        self.first = keep;
        self.undecided = to;
    }

    /// The steps not yet decided, with windows cut at the last sample. (Steps a
    /// [`Stream::flush`] would decide get the same values: their windows are
    /// whole.)
    pub fn finish(&self) -> Vec<Step> {
        let dim = self.dim.unwrap_or(0);
        let suffix: Vec<Vec<f64>> = (0..self.n - self.first).map(|r| self.samples[r * dim..(r + 1) * dim].to_vec()).collect();
        let sig = super::monitor(&self.formula, &suffix);
        let skip = self.undecided - self.first;
        (skip..suffix.len()).map(|i| Step { step: self.first + i, robustness: sig.robustness[i], satisfied: sig.verdict[i] }).collect()
    }
}
