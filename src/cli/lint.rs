//! `stlc lint FILE... [--format human|json|github|sarif] [--deny warnings]`

use super::{io, Context, LintFormat, EXIT_ERROR, EXIT_FINDINGS, EXIT_OK};
use stlc::diagnostics::format::{self, FileReport};
use stlc::diagnostics::{codes, render};

pub fn run(ctx: &Context, files: &[String], fmt: LintFormat, deny_warnings: bool) -> u8 {
    let mut status = EXIT_OK;
    let mut analyses = Vec::new();
    for path in files {
        match io::read_input(path) {
            Ok(bytes) => analyses.push((io::report_path(path), stlc::driver::analyse(&bytes, &ctx.limits, true))),
            Err(e) => {
                eprintln!("error: {e}");
                status = EXIT_ERROR;
            }
        }
    }
    let (mut errors, mut warnings) = (0, 0);
    for (_, a) in &analyses {
        errors += a.diagnostics.iter().filter(|d| d.is_error()).count();
        warnings += a.diagnostics.iter().filter(|d| !d.is_error()).count();
        if a.diagnostics.iter().any(|d| d.code == codes::FILE_TOO_LARGE) {
            status = EXIT_ERROR;
        }
    }
    let reports: Vec<FileReport<'_>> =
        analyses.iter().map(|(name, a)| FileReport { path: name, source: &a.source, diagnostics: &a.diagnostics }).collect();
    match fmt {
        LintFormat::Human => {
            for r in &reports {
                if !r.diagnostics.is_empty() {
                    eprint!("{}", render(r.diagnostics, r.path, r.source, ctx.color));
                }
            }
            eprintln!("{} file{} linted: {errors} error{}, {warnings} warning{}", reports.len(), plural(reports.len()), plural(errors), plural(warnings));
        }
        LintFormat::Json => status = status.max(io::write_output(None, &format::json(&reports))),
        LintFormat::Github => status = status.max(io::write_output(None, &format::github(&reports))),
        LintFormat::Sarif => status = status.max(io::write_output(None, &format::sarif(&reports))),
    }
    if errors > 0 || (deny_warnings && warnings > 0) {
        status = status.max(EXIT_FINDINGS);
    }
    status
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}
