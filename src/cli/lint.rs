//! `stlc lint FILE... [--format human|json|github|sarif] [--deny warnings]`

use super::context::{exit_code, Context, EXIT_FINDINGS, EXIT_OK};
use super::io;
use stlc::diagnostics::format::{self, FileReport};
use stlc::diagnostics::Source;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum LintFormat {
    Human,
    Json,
    Github,
    Sarif,
}

pub fn run(ctx: &Context, files: &[String], fmt: LintFormat, deny_warnings: bool) -> u8 {
    let mut status = EXIT_OK;
    let mut analyses = Vec::new();
    for path in files {
        match io::read_input(path) {
            Ok(bytes) => {
                let mut analysis = stlc::driver::analyse(&bytes, &ctx.limits, true);
                // Helps that ask for a setting name its flag, in every format.
                analysis.diagnostics = std::mem::take(&mut analysis.diagnostics).into_iter().map(|d| d.naming(super::context::flag)).collect();
                analyses.push((io::report_path(path), analysis));
            }
            Err(d) => status = status.max(ctx.fail(&[d], None)),
        }
    }
    let (mut errors, mut warnings) = (0, 0);
    for (_, a) in &analyses {
        errors += a.diagnostics.iter().filter(|d| d.is_error()).count();
        warnings += a.diagnostics.iter().filter(|d| !d.is_error()).count();
        status = status.max(exit_code(&a.diagnostics));
    }
    let reports: Vec<FileReport<'_>> =
        analyses.iter().map(|(name, a)| FileReport { path: name, source: &a.source, diagnostics: &a.diagnostics }).collect();
    let printed = match fmt {
        LintFormat::Human => {
            for r in &reports {
                ctx.report(r.diagnostics, Some(&Source::file(r.path, r.source)));
            }
            if !ctx.json {
                eprintln!("{} file{} linted: {errors} error{}, {warnings} warning{}", reports.len(), plural(reports.len()), plural(errors), plural(warnings));
            }
            Ok(())
        }
        LintFormat::Json => io::print(&format::json(&reports)),
        LintFormat::Github => io::print(&format::github(&reports)),
        LintFormat::Sarif => io::print(&format::sarif(&reports)),
    };
    if let Err(d) = printed {
        status = status.max(ctx.fail(&[d], None));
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
