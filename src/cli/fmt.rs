//! `stlc fmt FILE… [--check]`: rewrite files in the canonical layout, or with
//! `--check` print what would change (a unified diff) and exit 1.

use stlc::diagnostics::{codes, Diagnostic, Source};

use super::context::{Context, Exit, EXIT_FINDINGS, EXIT_OK};
use super::io;

#[derive(clap::Args)]
pub struct FmtArgs {
    /// `.stl` files; `-` formats standard input to standard output.
    #[arg(required = true)]
    pub files: Vec<String>,
    /// Change nothing: print a unified diff of what would change, exit 1 if any.
    #[arg(long)]
    pub check: bool,
}

/// The formatted text of one file, or the diagnostics that stop it (a file that
/// does not parse is not formatted).
fn formatted(ctx: &Context, path: &str) -> Result<(String, String), u8> {
    let bytes = io::read_input(path).map_err(|d| ctx.fail(&[d], None))?;
    let name = io::report_path(path);
    let text = stlc::syntax::decode(&bytes).map_err(|d| ctx.fail(&[d], Some(&Source::file(&name, &String::from_utf8_lossy(&bytes)))))?;
    let file = stlc::syntax::parse(text).map_err(|d| ctx.fail(&[d], Some(&Source::file(&name, text))))?;
    match stlc::syntax::format::format(text, &file) {
        Some(out) => Ok((text.to_string(), out)),
        None => Err(ctx.fail(&[Diagnostic::unlocated(codes::INTERNAL, format!("`{name}` parses but does not lex again"))], None)),
    }
}

pub fn run(ctx: &Context, a: &FmtArgs) -> Exit {
    let mut status = EXIT_OK;
    for path in &a.files {
        let (before, after) = match formatted(ctx, path) {
            Ok(pair) => pair,
            Err(code) => {
                status = status.max(code);
                continue;
            }
        };
        let name = io::report_path(path);
        let written = if a.check {
            if before != after {
                status = status.max(EXIT_FINDINGS);
                let diff = similar::TextDiff::from_lines(&before, &after);
                io::print(&diff.unified_diff().context_radius(3).header(&name, &format!("{name} (formatted)")).to_string())
            } else {
                Ok(())
            }
        } else if path == "-" {
            io::print(&after)
        } else if before != after {
            io::write_output(Some(path), &after)
        } else {
            Ok(())
        };
        if let Err(d) = written {
            status = status.max(ctx.fail(&[d], None));
        }
    }
    Ok(status)
}
