//! What `stlc monitor` reports: the verdict at time 0, per conjunct (with the first
//! failing step where the conjunct is a G or an F), and per segment of a split
//! (Theorem 2: every segment's φ̄_z and one target piece hold ⇒ the spec holds).

use serde::Serialize;

use super::{monitor, Signal, Tail};
use crate::check::{Program, Spec};
use crate::ir::{print, Kind};
use crate::lower::SplitForm;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Satisfied,
    Violated,
    Undecided,
}

fn verdict(sig: &Signal, k: usize, tail: Tail) -> Verdict {
    match sig.at(k, tail) {
        None => Verdict::Undecided,
        Some(_) if sig.verdict[k] => Verdict::Satisfied,
        Some(_) => Verdict::Violated,
    }
}

/// ±∞ (a G over no samples, say) as ±f64::MAX, which JSON can carry.
fn finite(v: Option<f64>) -> Option<f64> {
    v.map(|r| r.clamp(f64::MIN, f64::MAX) + 0.0)
}

#[derive(Debug, Clone, Serialize)]
pub struct ConjunctReport {
    pub class: &'static str,
    pub formula: String,
    /// `null` when undecided; ±∞ are reported as ±1.0e308 in JSON.
    pub robustness: Option<f64>,
    pub verdict: Verdict,
    /// For a violated `G[a,b] φ`: the first step in the window where φ fails.
    /// For a violated `F[a,b] φ`: `null` (no step in the window satisfies φ).
    pub first_violation: Option<usize>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SegmentReport {
    pub index: usize,
    pub start: u32,
    pub end: u32,
    pub verdict: Verdict,
    /// One per target conjunct: whether this segment's piece holds.
    pub targets: Vec<Verdict>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub spec: String,
    pub samples: usize,
    pub length: u32,
    pub robustness: Option<f64>,
    pub verdict: Verdict,
    pub conjuncts: Vec<ConjunctReport>,
    pub segments: Vec<SegmentReport>,
    /// With a split: `satisfied` when every segment and, per target, one piece hold
    /// (then the spec holds); `violated` when the split fails (the spec may still
    /// hold: the split is conservative).
    pub split_verdict: Option<Verdict>,
    #[serde(skip)]
    pub signal: Signal,
}

pub fn report(program: &Program, spec: &Spec, trace: &[Vec<f64>], tail: Tail, split: Option<&SplitForm>) -> Report {
    let names = &program.model_of(spec).states;
    let signal = monitor(&spec.formula, trace);
    let conjuncts = spec
        .conjuncts
        .iter()
        .map(|c| {
            let sig = monitor(&c.formula, trace);
            let v = verdict(&sig, 0, tail);
            let first_violation = match (&c.formula.kind, v) {
                (Kind::Always(i, g), Verdict::Violated) => {
                    let inner = monitor(g, trace);
                    (i.a as usize..=(i.b as usize).min(trace.len().saturating_sub(1))).find(|t| !inner.verdict[*t])
                }
                _ => None,
            };
            ConjunctReport { class: c.kind_name(), formula: print::body(&c.formula, names), robustness: finite(sig.at(0, tail)), verdict: v, first_violation }
        })
        .collect();
    let mut segments = Vec::new();
    let mut split_verdict = None;
    if let Some(split) = split {
        let mut all = Verdict::Satisfied;
        let mut target_met = vec![Verdict::Violated; split.target_conjuncts.len()];
        for (z, s) in split.segments.iter().enumerate() {
            let sig = monitor(&split.segment_formula(z), trace);
            let v = verdict(&sig, 0, tail);
            let targets: Vec<Verdict> = s
                .targets
                .iter()
                .map(|t| match t {
                    None => Verdict::Violated,
                    Some(p) => verdict(&monitor(&p.formula, trace), 0, tail),
                })
                .collect();
            for (m, t) in target_met.iter_mut().zip(&targets) {
                if *t == Verdict::Satisfied || (*t == Verdict::Undecided && *m == Verdict::Violated) {
                    *m = *t;
                }
            }
            all = match (all, v) {
                (Verdict::Violated, _) | (_, Verdict::Violated) => Verdict::Violated,
                (Verdict::Undecided, _) | (_, Verdict::Undecided) => Verdict::Undecided,
                _ => Verdict::Satisfied,
            };
            segments.push(SegmentReport { index: z + 1, start: s.start, end: s.end, verdict: v, targets });
        }
        for m in target_met {
            all = match (all, m) {
                (Verdict::Violated, _) | (_, Verdict::Violated) => Verdict::Violated,
                (Verdict::Undecided, _) | (_, Verdict::Undecided) => Verdict::Undecided,
                _ => Verdict::Satisfied,
            };
        }
        split_verdict = Some(all);
    }
    Report {
        spec: spec.name.clone(),
        samples: trace.len(),
        length: spec.length,
        robustness: finite(signal.at(0, tail)),
        verdict: verdict(&signal, 0, tail),
        conjuncts,
        segments,
        split_verdict,
        signal,
    }
}
