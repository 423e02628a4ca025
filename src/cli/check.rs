//! `stlc check FILE...`

use super::context::{exit_code, Context, EXIT_OK};
use super::io;
use stlc::diagnostics::Source;

pub fn run(ctx: &Context, files: &[String]) -> u8 {
    let mut status = EXIT_OK;
    for path in files {
        let bytes = match io::read_input(path) {
            Ok(b) => b,
            Err(d) => {
                status = status.max(ctx.fail(&[d], None));
                continue;
            }
        };
        let analysis = stlc::driver::analyse(&bytes, &ctx.limits, false);
        let name = io::report_path(path);
        ctx.report(&analysis.diagnostics, Some(&Source::file(&name, &analysis.source)));
        status = status.max(exit_code(&analysis.diagnostics));
        if analysis.has_errors() {
            if !ctx.json {
                let n = analysis.diagnostics.iter().filter(|d| d.is_error()).count();
                eprintln!("{name}: {n} error{}", if n == 1 { "" } else { "s" });
            }
        } else if let Some(program) = analysis.program() {
            if let Err(d) = io::print(&format!("{name}: ok\n{}", stlc::emit::summary::check_summary(program))) {
                status = status.max(ctx.fail(&[d], None));
            }
        }
    }
    status
}
