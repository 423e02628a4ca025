//! W0002: a region that no state can be in.
//!
//! Decided by bound propagation: a conjunction of predicates is empty when the
//! bounds it puts on single variables conflict, or one of its predicates is
//! constant-false; a disjunction when every branch is. This finds infeasible boxes
//! and contradictory bounds; a region empty only through several coupled variables
//! is not reported.

use crate::check::Checked;
use crate::diagnostics::{codes, Diagnostic};
use crate::ir::{Formula, Kind};

/// Whether `f` (temporal-free) is certainly empty.
pub fn is_empty_region(f: &Formula) -> bool {
    match &f.kind {
        Kind::False => true,
        Kind::Pred(p) => p.is_constant() && p.constant < 0.0,
        Kind::Or(items) => items.iter().all(is_empty_region),
        Kind::And(items) => {
            if items.iter().any(is_empty_region) {
                return true;
            }
            let conjuncts = flatten_and(f);
            let n = conjuncts.iter().map(|g| if let Kind::Pred(p) = &g.kind { p.coeffs.len() } else { 0 }).max().unwrap_or(0);
            let mut lo = vec![f64::NEG_INFINITY; n];
            let mut hi = vec![f64::INFINITY; n];
            for g in conjuncts {
                let Kind::Pred(p) = &g.kind else { continue };
                let nz: Vec<usize> = (0..p.coeffs.len()).filter(|i| p.coeffs[*i] != 0.0).collect();
                if let [i] = nz[..] {
                    // a x + c >= 0
                    let bound = -p.constant / p.coeffs[i];
                    if p.coeffs[i] > 0.0 {
                        lo[i] = lo[i].max(bound);
                    } else {
                        hi[i] = hi[i].min(bound);
                    }
                }
            }
            lo.iter().zip(&hi).any(|(l, h)| l > h)
        }
        _ => false,
    }
}

fn flatten_and(f: &Formula) -> Vec<&Formula> {
    match &f.kind {
        Kind::And(items) => items.iter().flat_map(flatten_and).collect(),
        _ => vec![f],
    }
}

/// The checker has already lowered every region (for the file's model); with
/// several models, regions are not tied to one and are not judged here.
pub fn check(checked: &Checked) -> Vec<Diagnostic> {
    if checked.program.models.len() != 1 {
        return Vec::new();
    }
    checked
        .program
        .regions
        .iter()
        .filter(|r| is_empty_region(&r.formula))
        .map(|r| {
            Diagnostic::new(codes::EMPTY_REGION, r.formula.span, format!("region `{}` is empty: no state satisfies it", r.name))
                .label("these bounds cannot all hold")
                .help("check the order of each `[lo, hi]` and that the bounds overlap")
        })
        .collect()
}
