//! Lint: warnings a spec author wants in CI, on top of every check error. One rule
//! per file, each with its stable code (see `diagnostics::codes`).

mod empty_region;
mod split_fragment;
mod spelling;
mod unused;
mod vacuous;

use crate::check::Checked;
use crate::diagnostics::{self, Diagnostic};
use crate::syntax::ast;

pub use empty_region::is_empty_region;
pub use vacuous::constant_truth;

/// Every warning for a file that parsed; `checked` holds the check's result.
pub fn lint(source: &str, file: &ast::File, checked: &Checked) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    out.extend(unused::check(file));
    out.extend(spelling::check(source));
    out.extend(empty_region::check(checked));
    out.extend(vacuous::check(checked));
    out.extend(split_fragment::check(checked));
    diagnostics::sort(&mut out);
    out
}
