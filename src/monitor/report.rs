//! What `stlc monitor` reports, computed while the trace streams in: the verdict at
//! step 0, per conjunct (with the first failing step where the conjunct is a
//! `G[a,b] φ`), and per segment of a split (Theorem 2: every segment's φ̄_z and one
//! target piece hold ⇒ the spec holds; each segment's verdict is known once its
//! samples are in).

use serde::Serialize;

use super::align::Alignment;
use super::stream::{Step, Stream};
use super::Tail;
use crate::check::{Program, Spec};
use crate::ir::{print, Kind};
use crate::lower::CompleteSplit;

/// A verdict at one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The formula holds.
    Satisfied,
    /// The formula does not hold.
    Violated,
    /// The trace ends before the formula's windows do.
    Undecided,
}

impl Verdict {
    fn of(step: Option<Step>) -> Verdict {
        match step {
            None => Verdict::Undecided,
            Some(s) if s.satisfied => Verdict::Satisfied,
            Some(_) => Verdict::Violated,
        }
    }

    /// Conjunction of verdicts: violated wins, then undecided.
    fn and(self, other: Verdict) -> Verdict {
        match (self, other) {
            (Verdict::Violated, _) | (_, Verdict::Violated) => Verdict::Violated,
            (Verdict::Undecided, _) | (_, Verdict::Undecided) => Verdict::Undecided,
            _ => Verdict::Satisfied,
        }
    }

    /// Disjunction: satisfied wins, then undecided.
    fn or(self, other: Verdict) -> Verdict {
        match (self, other) {
            (Verdict::Satisfied, _) | (_, Verdict::Satisfied) => Verdict::Satisfied,
            (Verdict::Undecided, _) | (_, Verdict::Undecided) => Verdict::Undecided,
            _ => Verdict::Violated,
        }
    }
}

/// ±∞ (a G over no samples, say) as ±f64::MAX, which JSON can carry.
fn finite(step: Option<Step>) -> Option<f64> {
    step.map(|s| s.robustness.clamp(f64::MIN, f64::MAX) + 0.0)
}

/// One conjunct's verdict at step 0.
#[derive(Debug, Clone, Serialize)]
pub struct ConjunctReport {
    /// `safety`, `progress`, `target` or `general`.
    pub class: &'static str,
    /// The conjunct as canonical text.
    pub formula: String,
    /// `null` when undecided; ±∞ are reported as ±1.7976931348623157e308.
    pub robustness: Option<f64>,
    /// Its verdict.
    pub verdict: Verdict,
    /// For a violated `G[a,b] φ`: the first step in the window where φ fails.
    pub first_violation: Option<usize>,
}

/// One segment's verdict under the complete split (Theorem 2).
#[derive(Debug, Clone, Serialize)]
pub struct SegmentReport {
    /// 1-based.
    pub index: usize,
    /// κ_{z−1}.
    pub start: u32,
    /// κ_z.
    pub end: u32,
    /// The verdict of the segment's φ̄_z.
    pub verdict: Verdict,
    /// One per target conjunct: whether this segment's piece holds (`violated`
    /// for a piece that is `false`).
    pub targets: Vec<Verdict>,
}

/// What `stlc monitor` reports for a trace.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The spec's name.
    pub spec: String,
    /// Samples read.
    pub samples: usize,
    /// L(φ).
    pub length: u32,
    /// Robustness at step 0 (`None` when undecided).
    pub robustness: Option<f64>,
    /// Verdict at step 0.
    pub verdict: Verdict,
    /// Per conjunct.
    pub conjuncts: Vec<ConjunctReport>,
    /// Per segment of the split (empty without one).
    pub segments: Vec<SegmentReport>,
    /// With a split: `satisfied` when every segment and, per target, one piece hold
    /// (then the spec holds); `violated` when the split fails (the spec may still
    /// hold: the split is conservative).
    pub split_verdict: Option<Verdict>,
    /// For a timestamped log: how its samples were put on the step grid (step k
    /// is at `t0 + k·dt` in the log's time).
    pub time: Option<Alignment>,
}

impl Report {
    /// The log time of step `k`, for a timestamped log.
    pub fn time_of(&self, k: usize) -> Option<f64> {
        self.time.as_ref().map(|a| a.time_of(k))
    }

    /// The violated conjunct to name first, by index, with the step where it
    /// fails when it is a `G[a,b] φ` (the earliest such step of all), else the
    /// first violated conjunct without one.
    pub fn first_violation(&self) -> Option<(usize, Option<usize>)> {
        let failing = self.conjuncts.iter().enumerate().filter(|(_, c)| c.verdict == Verdict::Violated);
        let earliest = failing.clone().filter_map(|(i, c)| c.first_violation.map(|k| (k, i))).min();
        earliest.map(|(k, i)| (i, Some(k))).or_else(|| failing.map(|(i, _)| (i, None)).next())
    }
}

/// A formula watched for its value at step 0.
struct Watch {
    stream: Stream,
    at0: Option<Step>,
}

impl Watch {
    fn new(f: &crate::ir::Formula) -> Self {
        Watch { stream: Stream::new(f), at0: None }
    }

    fn push(&mut self, x: &[f64]) {
        // Only step 0 is reported: once it is decided the stream has nothing
        // more to say, and running it would cost as much as the spec's own.
        if self.at0.is_none() {
            let at0 = &mut self.at0;
            self.stream.push(x, &mut |s| Watch::see(at0, s));
        }
    }

    fn flush(&mut self) {
        if self.at0.is_none() {
            let at0 = &mut self.at0;
            self.stream.flush(&mut |s| Watch::see(at0, s));
        }
    }

    fn see(at0: &mut Option<Step>, s: Step) {
        if s.step == 0 {
            *at0 = Some(s);
        }
    }

    fn finish(&mut self, tail: Tail) -> Option<Step> {
        if self.at0.is_none() && tail == Tail::Truncate {
            self.at0 = self.stream.finish().into_iter().find(|s| s.step == 0);
        }
        self.at0
    }
}

struct ConjunctWatch {
    class: &'static str,
    formula: String,
    watch: Watch,
    /// For `G[a,b] φ`: φ's stream, the window, and the first failing step seen.
    inner: Option<(Stream, u32, u32, Option<usize>)>,
    /// φ's stream has not yet decided step b.
    inner_open: bool,
}

impl ConjunctWatch {
    fn push(&mut self, x: &[f64]) {
        self.watch.push(x);
        // φ of `G[a,b] φ` matters until its first failure in [a,b], or until
        // the window is past.
        if let Some((stream, a, b, first)) = &mut self.inner {
            if first.is_none() && self.inner_open {
                let open = &mut self.inner_open;
                stream.push(x, &mut |s| ConjunctWatch::see(s, *a, *b, first, open));
            }
        }
    }

    fn flush(&mut self) {
        self.watch.flush();
        if let Some((stream, a, b, first)) = &mut self.inner {
            if first.is_none() && self.inner_open {
                let open = &mut self.inner_open;
                stream.flush(&mut |s| ConjunctWatch::see(s, *a, *b, first, open));
            }
        }
    }

    /// Its verdict and first failure are known: nothing more to watch.
    fn settled(&self) -> bool {
        self.watch.at0.is_some() && self.inner.as_ref().is_none_or(|(_, _, _, first)| first.is_some() || !self.inner_open)
    }

    /// Step `s` of φ in `G[a,b] φ`: the first failure in [a,b] is kept.
    fn see(s: Step, a: u32, b: u32, first: &mut Option<usize>, open: &mut bool) {
        if first.is_none() && !s.satisfied && s.step >= a as usize && s.step <= b as usize {
            *first = Some(s.step);
        }
        *open &= s.step < b as usize;
    }
}

struct SegmentWatch {
    index: usize,
    start: u32,
    end: u32,
    watch: Watch,
    targets: Vec<Option<Watch>>,
    /// An until's pending piece per target (`None`: nothing pending).
    pending: Vec<Option<Watch>>,
}

impl SegmentWatch {
    /// Its verdict and its target pieces' are known.
    fn settled(&self) -> bool {
        self.watch.at0.is_some() && self.targets.iter().chain(&self.pending).flatten().all(|t| t.at0.is_some())
    }
}

/// Monitoring in progress: push samples, then [`Session::finish`].
pub struct Session {
    spec: String,
    length: u32,
    tail: Tail,
    samples: usize,
    whole: Stream,
    first: Option<Step>,
    conjuncts: Vec<ConjunctWatch>,
    segments: Vec<SegmentWatch>,
    split: bool,
    /// Some conjunct or segment is still to be decided.
    watching: bool,
}

impl Session {
    /// A session for `spec` over traces with `tail`; with `split`, modular verdicts too.
    pub fn new(program: &Program, spec: &Spec, tail: Tail, split: Option<&CompleteSplit>) -> Self {
        let names = &program.model_of(spec).states;
        let conjuncts = spec
            .conjuncts
            .iter()
            .map(|c| ConjunctWatch {
                class: c.kind_name(),
                formula: print::body(&c.formula, names),
                watch: Watch::new(&c.formula),
                inner: match &c.formula.kind {
                    Kind::Always(i, g) => Some((Stream::new(g), i.a, i.b, None)),
                    _ => None,
                },
                inner_open: true,
            })
            .collect();
        let segments = split
            .map(|sp| {
                sp.segments
                    .iter()
                    .enumerate()
                    .map(|(z, s)| SegmentWatch {
                        index: z + 1,
                        start: s.start,
                        end: s.end,
                        watch: Watch::new(&sp.segment_formula(z)),
                        targets: s.targets.iter().map(|t| t.as_ref().map(|p| Watch::new(&p.formula))).collect(),
                        pending: s.pending.iter().map(|t| t.as_ref().map(|p| Watch::new(&p.formula))).collect(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        Session { spec: spec.name.clone(), length: spec.length, tail, samples: 0, whole: Stream::new(&spec.formula), first: None, conjuncts, segments, split: split.is_some(), watching: true }
    }

    /// Take the next sample; `on_step` sees the spec's verdict for every step
    /// then decided. Samples are taken a block at a time: [`Session::flush`]
    /// decides what they can (a live reader flushes when it has no more input
    /// at hand).
    pub fn push(&mut self, x: &[f64], on_step: &mut dyn FnMut(Step)) {
        self.samples += 1;
        if self.watching {
            for c in &mut self.conjuncts {
                c.push(x);
            }
            for s in &mut self.segments {
                s.watch.push(x);
                s.targets.iter_mut().chain(s.pending.iter_mut()).flatten().for_each(|t| t.push(x));
            }
        }
        let first = &mut self.first;
        self.whole.push(x, &mut |s| Session::see(first, s, on_step));
    }

    /// Decide every step the samples taken so far decide.
    pub fn flush(&mut self, on_step: &mut dyn FnMut(Step)) {
        for c in &mut self.conjuncts {
            c.flush();
        }
        for s in &mut self.segments {
            s.watch.flush();
            s.targets.iter_mut().chain(s.pending.iter_mut()).flatten().for_each(Watch::flush);
        }
        // Once every conjunct and segment has its verdict, only the spec runs.
        self.watching = !(self.conjuncts.iter().all(ConjunctWatch::settled) && self.segments.iter().all(SegmentWatch::settled));
        let first = &mut self.first;
        self.whole.flush(&mut |s| Session::see(first, s, on_step));
    }

    fn see(first: &mut Option<Step>, s: Step, on_step: &mut dyn FnMut(Step)) {
        if s.step == 0 {
            *first = Some(s);
        }
        on_step(s);
    }

    /// The steps the trace end left undecided (after a [`Session::flush`]):
    /// with `Tail::Truncate` their values with windows cut at the last sample,
    /// with `Tail::Undecided` none.
    pub fn tail_steps(&self) -> Vec<Step> {
        match self.tail {
            Tail::Truncate => self.whole.finish(),
            Tail::Undecided => Vec::new(),
        }
    }

    /// The report, once every sample has been pushed.
    pub fn finish(mut self) -> Report {
        self.flush(&mut |_| {});
        let tail = self.tail;
        if self.first.is_none() && tail == Tail::Truncate {
            self.first = self.whole.finish().into_iter().find(|s| s.step == 0);
        }
        let conjuncts = self
            .conjuncts
            .iter_mut()
            .map(|c| {
                let at0 = c.watch.finish(tail);
                let verdict = Verdict::of(at0);
                let first_violation = match &mut c.inner {
                    Some((stream, a, b, first)) if verdict == Verdict::Violated => {
                        if first.is_none() && tail == Tail::Truncate {
                            *first = stream.finish().into_iter().find(|s| !s.satisfied && s.step >= *a as usize && s.step <= *b as usize).map(|s| s.step);
                        }
                        *first
                    }
                    _ => None,
                };
                ConjunctReport { class: c.class, formula: c.formula.clone(), robustness: finite(at0), verdict, first_violation }
            })
            .collect();
        let mut segments = Vec::new();
        let mut split_verdict = self.split.then_some(Verdict::Satisfied);
        let ntargets = self.segments.first().map_or(0, |s| s.targets.len());
        let mut met = vec![Verdict::Violated; ntargets];
        // Per target: every earlier segment held its pending piece (an until's φ).
        let mut held = vec![Verdict::Satisfied; ntargets];
        for s in &mut self.segments {
            let verdict = Verdict::of(s.watch.finish(tail));
            let targets: Vec<Verdict> = s.targets.iter_mut().map(|t| t.as_mut().map_or(Verdict::Violated, |w| Verdict::of(w.finish(tail)))).collect();
            for ((m, t), h) in met.iter_mut().zip(&targets).zip(&held) {
                *m = m.or(h.and(*t));
            }
            for (h, p) in held.iter_mut().zip(s.pending.iter_mut()) {
                if let Some(w) = p {
                    *h = h.and(Verdict::of(w.finish(tail)));
                }
            }
            split_verdict = split_verdict.map(|v| v.and(verdict));
            segments.push(SegmentReport { index: s.index, start: s.start, end: s.end, verdict, targets });
        }
        for m in met {
            split_verdict = split_verdict.map(|v| v.and(m));
        }
        Report {
            spec: self.spec,
            samples: self.samples,
            length: self.length,
            robustness: finite(self.first),
            verdict: Verdict::of(self.first),
            conjuncts,
            segments,
            split_verdict,
            time: None,
        }
    }
}

/// Monitor a whole trace at once.
pub fn report(program: &Program, spec: &Spec, trace: &[Vec<f64>], tail: Tail, split: Option<&CompleteSplit>) -> Report {
    let mut session = Session::new(program, spec, tail, split);
    for x in trace {
        session.push(x, &mut |_| {});
    }
    session.finish()
}
