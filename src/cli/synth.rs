//! `stlc synth`, and the solver flags `stlc compile` shares.

use std::io::Write;
use std::time::Instant;

use stlc::diagnostics::{codes, Diagnostic};
use stlc::emit::report;
use stlc::milp::solve::Backend;
use stlc::synth::{self, autosplit, Method, Objective, Outcome};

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
    let b = match a.solver {
        None => Backend::best_available(),
        Some(SolverArg::Microlp) => Backend::Microlp,
        Some(SolverArg::Highs) => Backend::Highs,
    };
    if !b.is_available() {
        return Err(Diagnostic::unlocated(codes::SOLVER, "this stlc was built without HiGHS").help("rebuild with `cargo build --release --features highs` (needs cmake and libclang), or use --solver microlp"));
    }
    Ok(b)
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
    let options = synth::Options { objective: objective(&a.solve), time_limit: a.time_limit, backend, reuse_repeats: true };
    let started = Instant::now();
    let quiet = ctx.json;
    let mut progress = |p: synth::Progress| {
        if !quiet {
            let _ = writeln!(std::io::stderr(), "[{:>6.1}s] segment {} of {}: solving {}", started.elapsed().as_secs_f64(), p.segment, p.segments, p.label);
        }
    };
    // Modular modes need the typed fragment and a plan; monolithic takes any spec.
    // An automatic split is made coarser when it fails; a given one is kept.
    if a.warm_start && a.mode != ModeArg::Monolithic {
        return Err(ctx.fail(&[Diagnostic::unlocated(codes::USAGE, "--warm-start starts the monolithic MILP: use it with --mode monolithic")], None));
    }
    let solved = if a.mode == ModeArg::Monolithic && a.warm_start {
        let fragment = args::fragment(ctx, &loaded, spec, "a warm start from modular synthesis")?;
        let planned = args::split_plan(ctx, &loaded, &fragment, &a.solve.kappa, &a.solve.tau, args::Missing::Choose)?;
        let split = stlc::lower::complete(&fragment, &planned.plan);
        synth::synthesise(&plant, spec, Method::WarmMonolithic(&split), &options, &ctx.limits, &mut progress).map(|r| (r, Some(planned.plan), Vec::new()))
    } else if a.mode == ModeArg::Monolithic {
        synth::synthesise(&plant, spec, Method::Monolithic, &options, &ctx.limits, &mut progress).map(|r| (r, None, Vec::new()))
    } else {
        let fragment = args::fragment(ctx, &loaded, spec, "modular synthesis")?;
        let planned = args::split_plan(ctx, &loaded, &fragment, &a.solve.kappa, &a.solve.tau, args::Missing::Choose)?;
        let backtrack = a.mode == ModeArg::Modular;
        if planned.auto.is_some() {
            let mut announce = |c: &synth::Coarsening| {
                if !quiet {
                    let why = if c.outcome == Outcome::TargetNotMet { "a target was not met" } else { "a segment has no solution" };
                    eprintln!("split {} failed ({why}); merging segments into [{},{}] and trying again", autosplit::describe(&c.plan), c.merged.0, c.merged.1);
                }
            };
            synth::synthesise_coarsening(&plant, &fragment, planned.plan, backtrack, &options, &ctx.limits, &mut progress, &mut announce).map(|(r, p, h)| (r, Some(p), h))
        } else {
            let split = stlc::lower::complete(&fragment, &planned.plan);
            let method = if backtrack { Method::Modular(&split) } else { Method::Algorithm1(&split) };
            synth::synthesise(&plant, spec, method, &options, &ctx.limits, &mut progress).map(|r| (r, Some(planned.plan), Vec::new()))
        }
    };
    let (result, plan, coarsenings) = match solved {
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

