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

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum TimeSourceArg {
    /// When the recorder logged the message.
    Log,
    /// The message's own `header.stamp`.
    Header,
}

impl From<TimeSourceArg> for stlc::logs::bag::TimeSource {
    fn from(t: TimeSourceArg) -> Self {
        match t {
            TimeSourceArg::Log => stlc::logs::bag::TimeSource::Log,
            TimeSourceArg::Header => stlc::logs::bag::TimeSource::Header,
        }
    }
}

/// Where a bag's message definitions come from when it carries none.
#[derive(clap::Args, Clone, Default)]
pub struct DefinitionArgs {
    /// A directory of `.msg` files (`<package>/msg/<Type>.msg`, searched
    /// recursively) for message types a bag does not define (rosbag2 `.db3`
    /// bags before ROS 2 Iron carry no definitions); repeatable.
    #[arg(long, value_name = "DIR")]
    pub msg_path: Vec<String>,
    /// The ROS 2 distribution that recorded a bag without definitions, for
    /// the standard packages' definitions (default: what the bag says, else
    /// any distribution before Iron that defines the type alike).
    #[arg(long, value_name = "NAME")]
    pub ros_distro: Option<String>,
}

impl DefinitionArgs {
    /// The definitions the flags give.
    pub fn definitions(&self) -> Result<stlc::logs::bag::Definitions, Diagnostic> {
        let files = super::io::msg_definitions(&self.msg_path)?;
        stlc::logs::bag::Definitions::new(files, self.ros_distro.clone()).map_err(|e| Diagnostic::unlocated(codes::USAGE, format!("--ros-distro: {e}")))
    }
}

/// A bag's error that asks for message definitions, with how this command
/// line gives them.
pub fn with_definitions_help(d: Diagnostic) -> Diagnostic {
    use stlc::logs::bag::{GIVE_DEFINITIONS, NAME_DISTRIBUTION};
    match (d.message.contains(GIVE_DEFINITIONS), d.message.contains(NAME_DISTRIBUTION)) {
        (true, true) => d.help("--ros-distro NAME names the distribution; --msg-path DIR reads .msg files"),
        (true, false) => d.help("--msg-path DIR reads the .msg files under DIR"),
        _ => d,
    }
}
