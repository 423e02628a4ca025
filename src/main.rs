//! The `stlc` command: a thin shell over the library. It reads files, calls the
//! library, prints, and maps outcomes to exit codes: 0 clean, 1 findings,
//! 2 usage, I/O or internal error.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    // A format library's panic on a malformed file is caught and reported as
    // that file's error (E0501): no panic message for it.
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !stlc::logs::columnar::inside_guarded_call() {
            report(info);
        }
    }));
    // The library bounds nesting, so recursion is bounded too; a large stack keeps
    // the bound generous in debug builds.
    let worker = std::thread::Builder::new().stack_size(256 * 1024 * 1024).spawn(cli::run);
    match worker.map(|h| h.join()) {
        Ok(Ok(code)) => ExitCode::from(code),
        Ok(Err(_)) => ExitCode::from(cli::internal_error("stlc stopped on an internal error (a bug: please report it with the input that caused it)")),
        Err(e) => ExitCode::from(cli::internal_error(&format!("cannot start: {e}"))),
    }
}
