//! Syntactic timing separation (Definition 1, Theorem 1): every safety and progress
//! G-interval is cut at the split points into pieces inside one segment, and each
//! target's F-interval into a disjunction of pieces. Equivalent to the spec on
//! every trace.

use super::{rewrap, Piece, Role, Segment, SplitForm};
use crate::check::split::pieces;
use crate::check::{Class, Spec, SplitPlan};

pub fn separate(spec: &Spec, plan: &SplitPlan) -> SplitForm {
    let target_conjuncts: Vec<usize> = (0..spec.conjuncts.len()).filter(|n| matches!(spec.conjuncts[*n].class, Class::Target { .. })).collect();
    let mut segments: Vec<Segment> =
        plan.segments().map(|s| Segment { start: s.a, end: s.b, pieces: Vec::new(), targets: vec![None; target_conjuncts.len()] }).collect();
    // Safety first, then progress, each in conjunct order (the paper's listing).
    for pass in [Role::Safety, Role::Progress] {
        for (n, c) in spec.conjuncts.iter().enumerate() {
            let interval = match (&c.class, pass) {
                (Class::Safety { interval, .. }, Role::Safety) | (Class::Progress { interval, .. }, Role::Progress) => *interval,
                _ => continue,
            };
            for (z, piece) in pieces(interval, &plan.points) {
                segments[z].pieces.push(Piece { formula: rewrap(&c.formula, piece), role: pass, conjunct: n });
            }
        }
    }
    for (t, n) in target_conjuncts.iter().enumerate() {
        let c = &spec.conjuncts[*n];
        let Class::Target { interval, .. } = &c.class else { unreachable!() };
        for (z, piece) in pieces(*interval, &plan.points) {
            segments[z].targets[t] = Some(Piece { formula: rewrap(&c.formula, piece), role: Role::Target, conjunct: *n });
        }
    }
    SplitForm { form: super::Form::Syntactic, plan: plan.clone(), segments, target_conjuncts, span: spec.span }
}
