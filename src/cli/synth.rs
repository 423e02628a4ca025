//! `stlc synth`, and the solver flags `stlc compile` shares.

use std::io::Write;
use std::time::Instant;

use stlc::diagnostics::{codes, Diagnostic};
use stlc::emit::report;
use stlc::milp::solve::Backend;
use stlc::synth::{self, autosplit, Objective, Outcome};

use super::args;
use super::context::{Exit, Context, EXIT_ERROR, EXIT_FINDINGS, EXIT_OK};
use super::io;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum ModeArg {
    /// Algorithm 1 with a one-segment look-ahead (default).
    Modular,
    /// The paper's Algorithm 1, literally.
    Algorithm1,
    /// One MILP over the whole horizon.
    Monolithic,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum ObjectiveArg {
    /// Σ|u| − weight·ρ
    Effort,
    /// maximise ρ
    Robustness,
    /// any satisfying trajectory
    Feasibility,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum SolverArg {
    Microlp,
    Highs,
}

#[derive(clap::Args)]
pub struct SolveArgs {
    /// Which spec (needed when the file has several).
    #[arg(long)]
    pub spec: Option<String>,
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Effort)]
    pub objective: ObjectiveArg,
    /// Weight of the robustness margin ρ in the effort objective.
    #[arg(long, default_value_t = 1.0)]
    pub weight: f64,
    /// MILP solver (default: HiGHS when built with `--features highs`, else microlp).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,
    /// Split points κ, comma-separated, or `auto` (override the file's `split`;
    /// without either, modular synthesis chooses them).
    #[arg(long, allow_hyphen_values = true, value_name = "K0,K1,…")]
    pub kappa: Option<String>,
    /// τ values (override the file's `split`).
    #[arg(long, allow_hyphen_values = true, value_name = "T,…")]
    pub tau: Option<String>,
}

#[derive(clap::Args)]
pub struct SynthArgs {
    pub file: String,
    #[arg(long, value_enum, default_value_t = ModeArg::Modular)]
    pub mode: ModeArg,
    #[command(flatten)]
    pub solve: SolveArgs,
    /// With `--mode monolithic`: run modular synthesis first (over the file's split,
    /// --kappa, or an automatic one) and start the solver from its trajectory.
    #[arg(long)]
    pub warm_start: bool,
    /// Seconds per MILP solved; a run that hits it says so.
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
    /// Write the trajectory as CSV (`k,<states>,<inputs>`; values read back exactly).
    #[arg(long)]
    pub out: Option<String>,
    /// Write an SVG plot of the trajectory and the regions.
    #[arg(long)]
    pub plot: Option<String>,
    /// Write run statistics as JSON.
    #[arg(long)]
    pub stats: Option<String>,
}

pub fn objective(a: &SolveArgs) -> Objective {
    match a.objective {
        ObjectiveArg::Effort => Objective::Effort { weight: a.weight },
        ObjectiveArg::Robustness => Objective::Robustness,
        ObjectiveArg::Feasibility => Objective::Feasibility,
    }
}

fn backend(a: &SolveArgs) -> Result<Backend, Diagnostic> {
    Backend::choose(a.solver.map(|s| match s {
        SolverArg::Microlp => Backend::Microlp,
        SolverArg::Highs => Backend::Highs,
    }))
    .map_err(|d| d.help("rebuild with `cargo build --release --features highs` (needs cmake and libclang), or use --solver microlp"))
}

pub fn run(ctx: &Context, a: &SynthArgs) -> Exit {
    let loaded = io::load(ctx, &a.file)?;
    let program = &loaded.program;
    let spec = loaded.spec(ctx, a.solve.spec.as_deref())?;
    let plant = program.model_of(spec).plant().map_err(|d| loaded.fail(ctx, &[d]))?;
    let backend = backend(&a.solve).map_err(|d| ctx.fail(&[d], None))?;
    if !(a.time_limit > 0.0 && a.time_limit.is_finite()) {
        return Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, format!("--time-limit {}: must be a positive number of seconds", a.time_limit))], None));
    }
    let options = synth::Options { objective: objective(&a.solve), time_limit: a.time_limit, backend, reuse_repeats: true, interrupt: None };
    let started = Instant::now();
    let quiet = ctx.json;
    let mut progress = |p: synth::Progress| {
        if !quiet {
            let _ = writeln!(std::io::stderr(), "[{:>6.1}s] segment {} of {}: solving {}", started.elapsed().as_secs_f64(), p.segment, p.segments, p.label);
        }
    };
    // Modular modes (and a warm start) need the typed fragment and a plan;
    // monolithic takes any spec.
    if a.warm_start && a.mode != ModeArg::Monolithic {
        return Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, "--warm-start starts the monolithic MILP: use it with --mode monolithic")], None));
    }
    let mode = match a.mode {
        ModeArg::Modular => synth::Mode::Modular,
        ModeArg::Algorithm1 => synth::Mode::Algorithm1,
        ModeArg::Monolithic => synth::Mode::Monolithic,
    };
    let mut announce = |c: &synth::Coarsening| {
        if !quiet {
            eprintln!("split {} failed ({}); merging segments into [{},{}] and trying again", autosplit::describe(&c.plan), c.why(), c.merged.0, c.merged.1);
        }
    };
    // Outside the fragment, a spec whose top-level disjunctions make specs in
    // it is solved through them, each over an automatic split.
    let names = &program.model_of(spec).states;
    let mut tell = |i: usize, alt: &stlc::check::Spec| {
        if !quiet {
            eprintln!("alternative {}: {}", i + 1, stlc::ir::print::formula(&alt.formula, names));
        }
    };
    let alternatives = if a.warm_start || a.solve.kappa.is_some() || a.solve.tau.is_some() || spec.in_fragment() {
        None
    } else {
        synth::synthesise_alternatives(&plant, spec, mode, &options, &ctx.limits, &mut progress, &mut announce, &mut tell)
    };
    let solved = match alternatives {
        Some(Ok((i, _, planned))) => {
            if !quiet {
                eprintln!("alternative {} {}", i + 1, if planned.synthesis.outcome == Outcome::Satisfied { "answered" } else { "was tried last" });
            }
            Ok(planned)
        }
        Some(Err(d)) => Err(d),
        None => solve(ctx, &loaded, spec, a, mode, &plant, &options, &mut progress, &mut announce)?,
    };
    report_run(ctx, &loaded, spec, a, &plant, &options, solved, started)
}

/// The run of one spec in `mode` (a modular one over its split).
// run's context, spread out: the CLI's own arguments and what it has loaded.
#[allow(clippy::too_many_arguments)]
fn solve(
    ctx: &Context,
    loaded: &io::Loaded,
    spec: &stlc::check::Spec,
    a: &SynthArgs,
    mode: synth::Mode,
    plant: &stlc::check::Plant<'_>,
    options: &synth::Options,
    progress: &mut dyn FnMut(synth::Progress),
    announce: &mut dyn FnMut(&synth::Coarsening),
) -> Result<Result<synth::Planned, Diagnostic>, u8> {
    let (fragment, planned) = if a.mode == ModeArg::Monolithic && !a.warm_start {
        (None, None)
    } else {
        let what = if a.warm_start { "a warm start from modular synthesis" } else { "modular synthesis" };
        let fragment = args::fragment(ctx, loaded, spec, what)?;
        let planned = args::split_plan(ctx, loaded, &fragment, &a.solve.kappa, &a.solve.tau, args::Missing::Choose)?;
        (Some(fragment), Some(planned))
    };
    Ok(synth::synthesise_mode(plant, spec, fragment.as_ref(), mode, planned, options, &ctx.limits, progress, announce))
}

/// Print and write what a run produced; its exit code.
// run's context, spread out, and the run.
#[allow(clippy::too_many_arguments)]
fn report_run(ctx: &Context, loaded: &io::Loaded, spec: &stlc::check::Spec, a: &SynthArgs, plant: &stlc::check::Plant<'_>, options: &synth::Options, solved: Result<synth::Planned, Diagnostic>, started: Instant) -> Exit {
    let program = &loaded.program;
    let synth::Planned { synthesis: result, plan, coarsenings } = match solved {
        Ok(r) => r,
        Err(d) => return Err(loaded.fail(ctx, &[d])),
    };
    let wall = started.elapsed().as_secs_f64();
    let mut code = match result.outcome {
        Outcome::Satisfied => EXIT_OK,
        Outcome::Infeasible | Outcome::Timeout | Outcome::TargetNotMet | Outcome::RoundOff => EXIT_FINDINGS,
        Outcome::CheckFailed | Outcome::Error => EXIT_ERROR,
    };
    let mut failures = Vec::new();
    let mut text = String::new();
    if let (Some(plan), false) = (&plan, coarsenings.is_empty()) {
        let verb = if result.outcome == Outcome::Satisfied { "worked" } else { "was tried last" };
        text = format!("split that {verb}: {} (the automatic split made coarser {} time(s))\n", autosplit::describe(plan), coarsenings.len());
    }
    text.push_str(&report::synth_text(&spec.name, &result, wall));
    if let Err(d) = io::print(&text) {
        failures.push(d);
    }
    if result.outcome == Outcome::Error {
        failures.push(Diagnostic::unlocated(codes::SOLVER, result.message.clone()));
    } else if result.outcome == Outcome::CheckFailed {
        failures.push(Diagnostic::unlocated(codes::INTERNAL, result.message.clone()));
    }
    if let Some(path) = &a.stats {
        if let Err(d) = io::write_output(Some(path), &report::synth_stats(&spec.name, options.objective, plan.as_ref(), &coarsenings, &result, wall)) {
            failures.push(d);
        }
    }
    if let (Outcome::Satisfied, Some(traj)) = (result.outcome, &result.trajectory) {
        if let Some(path) = &a.out {
            if let Err(d) = io::write_output(Some(path), &report::trajectory_csv(plant.model, traj)) {
                failures.push(d);
            }
        }
        if let Some(path) = &a.plot {
            if let Err(d) = io::write_output(Some(path), &stlc::emit::plot::svg(program, spec, traj)) {
                failures.push(d);
            }
        }
    }
    if !failures.is_empty() {
        code = code.max(ctx.fail(&failures, None));
    }
    Ok(code)
}

