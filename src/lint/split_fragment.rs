//! W0006: a `split` declared for a spec outside the fragment, where it cannot apply.

use crate::check::{Checked, Class};
use crate::diagnostics::{codes, Diagnostic};

pub fn check(checked: &Checked) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for spec in &checked.program.specs {
        let Some(at) = spec.split_span() else { continue };
        if let Some((c, reason)) = spec.conjuncts.iter().find_map(|c| match &c.class {
            Class::General { reason } => Some((c, reason)),
            _ => None,
        }) {
            out.push(
                Diagnostic::new(codes::SPLIT_ON_GENERAL, at, format!("split declared for `{}`, which is outside the safety/progress/target fragment", spec.name))
                    .label("this split cannot be applied")
                    .with_secondary(c.formula.span, format!("outside the fragment: {reason}"))
                    .help("remove the split (monolithic synthesis and monitoring need none), or rewrite the spec into the fragment"),
            );
        }
    }
    out
}
