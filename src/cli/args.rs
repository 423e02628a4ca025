//! Flag values the library needs as numbers or plans, parsed into diagnostics.

use stlc::check::FragmentSpec;
use stlc::diagnostics::{codes, Diagnostic};
use stlc::synth::autosplit::{self, Points};
use stlc::synth::Objective;

use super::context::{Context, EXIT_ERROR};
use super::io::Loaded;

/// A comma-separated list of numbers given to `flag`, e.g. `--kappa 0,15,30`.
pub fn number_list(flag: &str, text: &str) -> Result<Vec<f64>, Diagnostic> {
    text.split(',')
        .map(|item| {
            let item = item.trim();
            item.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                Diagnostic::unlocated(codes::USAGE, format!("{flag} {text}: `{item}` is not a number")).help(format!("give {flag} as comma-separated numbers, e.g. {flag} 0,15,30,45"))
            })
        })
        .collect()
}

/// `number_list` for an optional flag.
pub fn optional_list(flag: &str, text: &Option<String>) -> Result<Option<Vec<f64>>, Diagnostic> {
    text.as_deref().map(|t| number_list(flag, t)).transpose()
}

pub use stlc::synth::autosplit::{Missing, Planned};

/// The split plan of `fragment` from `--kappa`/`--tau` over the file's
/// declaration (`--kappa auto`, or `missing` = `Choose` with neither, picks the
/// points); reports why not (exit 2 for a bad flag, 1 for a bad declaration).
/// An automatic choice is announced on standard error.
pub fn split_plan(ctx: &Context, loaded: &Loaded, fragment: &FragmentSpec<'_>, kappa: &Option<String>, tau: &Option<String>, missing: Missing) -> Result<Planned, u8> {
    let tau_values = optional_list("--tau", tau).map_err(|d| ctx.fail(&[d], None))?;
    let kappa_values = match kappa.as_deref().map(str::trim) {
        Some("auto") => None,
        _ => optional_list("--kappa", kappa).map_err(|d| ctx.fail(&[d], None))?,
    };
    let points = match (kappa.as_deref().map(str::trim), &kappa_values) {
        (Some("auto"), _) => Points::Auto,
        (_, Some(k)) => Points::Given(k),
        (_, None) => Points::Declared,
    };
    let model = loaded.program.model_of(fragment.spec());
    let planned = autosplit::plan(fragment, model, points, tau_values.as_deref(), missing, Objective::Effort { weight: 1.0 }, &ctx.limits).map_err(|e| {
        let code = loaded.fail(ctx, &e.diagnostics);
        if e.from_flags {
            EXIT_ERROR
        } else {
            code
        }
    })?;
    if let (Some(chosen), false) = (&planned.auto, ctx.json) {
        let largest = chosen.largest();
        eprintln!("split chosen automatically: {} (largest segment: {} binaries, {} rows)", chosen.describe(), largest.binaries, largest.rows);
    }
    Ok(planned)
}

/// The typed view of a spec in the fragment, or the report of why not (exit 1).
pub fn fragment<'s>(ctx: &Context, loaded: &Loaded, spec: &'s stlc::check::Spec, operation: &str) -> Result<FragmentSpec<'s>, u8> {
    spec.fragment(operation).map_err(|d| loaded.fail(ctx, &[d]))
}
