//! `stlc check FILE...`

use super::{io, Context, EXIT_ERROR, EXIT_FINDINGS, EXIT_OK};
use stlc::diagnostics::{codes, render};

pub fn run(ctx: &Context, files: &[String]) -> u8 {
    let mut status = EXIT_OK;
    for path in files {
        let bytes = match io::read_input(path) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("error: {e}");
                status = EXIT_ERROR;
                continue;
            }
        };
        let analysis = stlc::driver::analyse(&bytes, &ctx.limits, false);
        let name = io::report_path(path);
        if !analysis.diagnostics.is_empty() {
            eprint!("{}", render(&analysis.diagnostics, &name, &analysis.source, ctx.color));
        }
        if analysis.diagnostics.iter().any(|d| d.code == codes::FILE_TOO_LARGE) {
            status = EXIT_ERROR;
        } else if analysis.has_errors() {
            status = status.max(EXIT_FINDINGS);
            let n = analysis.diagnostics.iter().filter(|d| d.is_error()).count();
            eprintln!("{name}: {n} error{}", if n == 1 { "" } else { "s" });
        } else if let Some(program) = analysis.program() {
            let _ = io::write_output(None, &format!("{name}: ok\n{}", stlc::emit::summary::check_summary(program)));
        }
    }
    status
}
