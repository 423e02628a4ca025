//! Flag values the library needs as numbers or plans, parsed into diagnostics.

use stlc::check::{split, FragmentSpec, SplitPlan};
use stlc::diagnostics::{codes, Diagnostic};
use stlc::synth::autosplit::{self, AutoSplit};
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

/// Where split points come from when neither `--kappa` nor a declaration gives them.
#[derive(Clone, Copy, PartialEq)]
pub enum Missing {
    /// Choose them automatically (modular synthesis, `compile`).
    Choose,
    /// Report E0410 (commands where a split is optional or shown).
    Refuse,
}

/// A split plan, and the automatic choice behind it when there was one.
pub struct Planned {
    pub plan: SplitPlan,
    pub auto: Option<AutoSplit>,
}

/// The split plan of `fragment` from `--kappa`/`--tau` over the file's
/// declaration (`--kappa auto`, or `missing` = `Choose` with neither, picks the
/// points); reports why not (exit 2 for a bad flag, 1 for a bad declaration).
/// An automatic choice is announced on standard error.
pub fn split_plan(ctx: &Context, loaded: &Loaded, fragment: &FragmentSpec<'_>, kappa: &Option<String>, tau: &Option<String>, missing: Missing) -> Result<Planned, u8> {
    let tau_values = optional_list("--tau", tau).map_err(|d| ctx.fail(&[d], None))?;
    let declared = fragment.spec().split_request.is_some();
    let auto = match kappa.as_deref() {
        Some(k) => k.trim() == "auto",
        None => !declared && missing == Missing::Choose,
    };
    if auto {
        let model = loaded.program.model_of(fragment.spec());
        let chosen = autosplit::choose(fragment, model, tau_values.as_deref(), Objective::Effort { weight: 1.0 }, &ctx.limits).map_err(|d| {
            let code = loaded.fail(ctx, &d);
            if tau.is_some() {
                EXIT_ERROR
            } else {
                code
            }
        })?;
        if !ctx.json {
            let largest = chosen.largest();
            eprintln!("split chosen automatically: {} (largest segment: {} binaries, {} rows)", chosen.describe(), largest.binaries, largest.rows);
        }
        return Ok(Planned { plan: chosen.plan.clone(), auto: Some(chosen) });
    }
    let kappa = optional_list("--kappa", kappa).map_err(|d| ctx.fail(&[d], None))?;
    split::plan(fragment, kappa.as_deref(), tau_values.as_deref(), &ctx.limits)
        .map(|plan| Planned { plan, auto: None })
        .map_err(|e| {
            let code = loaded.fail(ctx, &e.diagnostics);
            if e.from_flags {
                EXIT_ERROR
            } else {
                code
            }
        })
}

/// The typed view of a spec in the fragment, or the report of why not (exit 1).
pub fn fragment<'s>(ctx: &Context, loaded: &Loaded, spec: &'s stlc::check::Spec, operation: &str) -> Result<FragmentSpec<'s>, u8> {
    spec.fragment(operation).map_err(|d| loaded.fail(ctx, &[d]))
}
