//! Syntactic timing separation (Definition 1, Theorem 1): every safety and progress
//! G-interval is cut at the split points into pieces inside one segment, and each
//! target's F-interval into a disjunction of pieces. Equivalent to the spec on
//! every trace.

use super::{Piece, Role, Segment, SplitForm};
use crate::check::split::pieces;
use crate::check::{FragmentSpec, Shape, SplitPlan};
use crate::ir;

/// The syntactic separation of `fragment` at `plan`'s points, of the conjuncts
/// `keep` keeps (by index; the others have no pieces).
pub fn separate(fragment: &FragmentSpec<'_>, plan: &SplitPlan, keep: &dyn Fn(usize) -> bool) -> SplitForm {
    let target_conjuncts: Vec<usize> = fragment.targets().map(|c| c.index).collect();
    let mut segments: Vec<Segment> =
        plan.segments().map(|s| Segment { start: s.a, end: s.b, pieces: Vec::new(), targets: vec![None; target_conjuncts.len()], pending: vec![None; target_conjuncts.len()] }).collect();
    // Safety first, then progress, each in conjunct order (the paper's listing).
    for pass in [Role::Safety, Role::Progress, Role::Response] {
        for c in fragment.conjuncts() {
            let role = match c.shape {
                Shape::Safety => Role::Safety,
                Shape::Progress { .. } => Role::Progress,
                Shape::Response { .. } => Role::Response,
                Shape::Target { .. } | Shape::BoundedTarget { .. } | Shape::Until => continue,
            };
            if role != pass || !keep(c.index) {
                continue;
            }
            for (z, piece) in pieces(c.interval, plan.points()) {
                segments[z].pieces.push(Piece { formula: c.over(piece), interval: piece, role, conjunct: c.index });
            }
        }
    }
    for (t, c) in fragment.targets().enumerate().filter(|(_, c)| keep(c.index)) {
        for (z, piece) in pieces(c.interval, plan.points()) {
            let formula = c.until_piece(segments[z].start, piece);
            segments[z].targets[t] = Some(Piece { formula, interval: piece, role: Role::Target, conjunct: c.index });
        }
        // An until asks φ of every segment before its witness's: of each one
        // that starts by b (a later one cannot precede a witness).
        for s in segments.iter_mut().filter(|s| s.start <= c.interval.b) {
            if let Some(formula) = c.until_pending(s.start, s.end) {
                s.pending[t] = Some(Piece { formula, interval: ir::Interval::new(s.start, s.end), role: Role::Pending, conjunct: c.index });
            }
        }
    }
    SplitForm { form: super::Form::Syntactic, plan: plan.clone(), segments, target_conjuncts, span: fragment.spec().span }
}
