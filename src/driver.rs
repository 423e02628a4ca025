//! The front end as one call: source bytes → parsed, checked and (optionally)
//! linted program with every diagnostic. No I/O: callers hand in the bytes.

use crate::check::{self, Checked, Limits};
use crate::diagnostics::Diagnostic;
use crate::syntax::{self, ast};
use crate::{diagnostics, lint};

/// The result of running the front end on one file.
pub struct Analysis {
    /// The text, when the bytes were readable.
    pub source: String,
    /// The AST, when the text parsed.
    pub file: Option<ast::File>,
    /// The checker's result, when it ran.
    pub checked: Option<Checked>,
    /// Errors (and, with lint, warnings) in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Analysis {
    /// Any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The checked program, when there were no errors at all.
    pub fn program(&self) -> Option<&check::Program> {
        if self.has_errors() {
            None
        } else {
            self.checked.as_ref().map(|c| &c.program)
        }
    }
}

/// Parse and check `bytes`; with `with_lint`, add the lint warnings.
pub fn analyse(bytes: &[u8], limits: &Limits, with_lint: bool) -> Analysis {
    let source = match syntax::decode(bytes) {
        Ok(s) => s.to_string(),
        Err(d) => return Analysis { source: String::from_utf8_lossy(&bytes[..bytes.len().min(syntax::MAX_SOURCE_BYTES)]).into_owned(), file: None, checked: None, diagnostics: vec![d] },
    };
    let file = match syntax::parse(&source) {
        Ok(f) => f,
        Err(d) => return Analysis { source, file: None, checked: None, diagnostics: vec![d] },
    };
    let checked = check::check(&file, limits);
    let mut diags = checked.diagnostics.clone();
    if with_lint {
        diags.extend(lint::lint(&source, &file, &checked));
        diagnostics::sort(&mut diags);
    }
    Analysis { source, file: Some(file), checked: Some(checked), diagnostics: diags }
}
