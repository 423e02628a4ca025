//! W0003 / W0004: a conjunct that always holds (constrains nothing) or never holds
//! (makes the spec unsatisfiable), decided by constant folding.

use super::empty_region::is_empty_region;
use crate::check::Checked;
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{Formula, Kind};

/// `Some(v)` when `f` has truth value `v` on every trace.
pub fn constant_truth(f: &Formula) -> Option<bool> {
    match &f.kind {
        Kind::True => Some(true),
        Kind::False => Some(false),
        Kind::Pred(p) if p.is_constant() => Some(p.constant >= 0.0),
        Kind::Pred(_) | Kind::Term(_) => None,
        Kind::Not(g) => constant_truth(g).map(|v| !v),
        Kind::And(items) => {
            let vals: Vec<Option<bool>> = items.iter().map(constant_truth).collect();
            if vals.contains(&Some(false)) || (f.is_boolean() && is_empty_region(f)) {
                Some(false)
            } else if vals.iter().all(|v| *v == Some(true)) {
                Some(true)
            } else {
                None
            }
        }
        Kind::Or(items) => {
            let vals: Vec<Option<bool>> = items.iter().map(constant_truth).collect();
            if vals.contains(&Some(true)) {
                Some(true)
            } else if vals.iter().all(|v| *v == Some(false)) || (f.is_boolean() && is_empty_region(f)) {
                Some(false)
            } else {
                None
            }
        }
        // Windows are never empty (a ≤ b), so G and F of a constant are that constant.
        Kind::Always(_, g) | Kind::Eventually(_, g) => constant_truth(g),
        // A past window is empty before step a: H of anything holds there, O fails.
        Kind::Historically(_, g) => constant_truth(g).filter(|v| *v),
        Kind::Once(_, g) => constant_truth(g).filter(|v| !*v),
        Kind::Since(a, _, b) => match (constant_truth(a), constant_truth(b)) {
            (_, Some(false)) | (Some(false), _) => Some(false),
            _ => None,
        },
        Kind::Until(a, _, b) => match (constant_truth(a), constant_truth(b)) {
            (_, Some(false)) | (Some(false), _) => Some(false),
            (Some(true), Some(true)) => Some(true),
            _ => None,
        },
    }
}

pub fn check(checked: &Checked) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for spec in &checked.program.specs {
        for c in &spec.conjuncts {
            match constant_truth(&c.formula) {
                Some(true) => out.push(
                    Diagnostic::new(codes::VACUOUS, c.formula.span, format!("this conjunct of `{}` always holds", spec.name))
                        .label("constrains nothing")
                        .help("remove it, or check its bounds"),
                ),
                Some(false) => out.push(
                    Diagnostic::new(codes::TRIVIALLY_FALSE, c.formula.span, format!("this conjunct of `{}` can never hold", spec.name))
                        .label("no trace satisfies this, so none satisfies the spec")
                        .help("check the regions and bounds it uses"),
                ),
                None => {}
            }
        }
    }
    out
}
