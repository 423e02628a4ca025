//! What every subcommand shares: the limits, how diagnostics are reported, and
//! the exit codes (0 clean, 1 findings, 2 usage, I/O or internal error).

use stlc::check::Limits;
use stlc::diagnostics::{self, Diagnostic, Source};

pub const EXIT_OK: u8 = 0;
pub const EXIT_FINDINGS: u8 = 1;
pub const EXIT_ERROR: u8 = 2;

/// What a subcommand returns: `Ok(code)` when it ran to the end, `Err(code)`
/// when it stopped early after reporting why; both carry the exit code, so the
/// bodies can use `?`.
pub type Exit = Result<u8, u8>;

/// The exit code of a subcommand's [`Exit`].
pub fn exit(e: Exit) -> u8 {
    e.unwrap_or_else(|code| code)
}

/// What every subcommand needs: the limits and how to report.
pub struct Context {
    pub limits: Limits,
    pub color: bool,
    pub json: bool,
}

impl Context {
    /// Write diagnostics to standard error, rendered or as JSON Lines.
    pub fn report(&self, diags: &[Diagnostic], source: Option<&Source<'_>>) {
        if diags.is_empty() {
            return;
        }
        let diags: Vec<Diagnostic> = diags.iter().cloned().map(|d| d.naming(flag)).collect();
        let text = if self.json { diagnostics::json_lines(&diags, source) } else { diagnostics::render(&diags, source, self.color) };
        eprint!("{text}");
    }

    /// Report a warning about a log (it does not change the exit code).
    pub fn warn(&self, code: stlc::diagnostics::Code, message: &str) {
        self.report(&[Diagnostic::unlocated(code, message)], None);
    }

    /// Report diagnostics that stop the command; the exit code they mean.
    pub fn fail(&self, diags: &[Diagnostic], source: Option<&Source<'_>>) -> u8 {
        self.report(diags, source);
        exit_code(diags)
    }
}

/// 2 when any diagnostic is about usage, I/O, the solver or stlc itself; else 1
/// when any is an error; else 0.
pub fn exit_code(diags: &[Diagnostic]) -> u8 {
    if diags.iter().any(Diagnostic::is_usage_or_io) {
        EXIT_ERROR
    } else if diags.iter().any(Diagnostic::is_error) {
        EXIT_FINDINGS
    } else {
        EXIT_OK
    }
}

/// How the command line takes a setting a help asks for.
pub fn flag(setting: stlc::diagnostics::Setting) -> String {
    use stlc::diagnostics::Setting;
    match setting {
        Setting::Spec => " with --spec NAME",
        Setting::SplitPoints => " (--kappa)",
        Setting::MaxHorizon => " with --max-horizon",
        Setting::MaxMonitorValues => " with --max-monitor-values N",
        Setting::MaxMilpEntries => " with --max-milp-entries N",
    }
    .to_string()
}
