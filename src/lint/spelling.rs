//! W0005: alternative spellings (`and`, `/\`, `always`, `[a:b]`, …) where the
//! canonical one (`&`, `G`, `[a,b]`) is what every printed formula uses.

use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::lexer::{lex, Tok};
use crate::span::Span;

pub fn check(source: &str) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (l, tok, r) in lex(source).flatten() {
        let canonical = match tok {
            Tok::Colon => Some(","),
            t => t.canonical_spelling(),
        };
        if let Some(c) = canonical {
            let written = &source[l..r];
            out.push(
                Diagnostic::new(codes::NON_CANONICAL, Span::new(l, r), format!("`{written}` is an alternative spelling of `{c}`"))
                    .label(format!("write `{c}`"))
                    .help("`stlc` prints formulas in the canonical spelling; writing it too keeps specs and reports alike"),
            );
        }
    }
    out
}
