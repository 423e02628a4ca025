//! `stlc synth` and `stlc compile --emit lp|mps`.

use std::fmt::Write as _;
use std::io::Write;
use std::time::Instant;

use serde_json::json;
use stlc::milp::solve::Backend;
use stlc::synth::{self, Mode, Objective, Outcome};

use super::split::plan_for;
use super::{io, Context, EXIT_ERROR, EXIT_FINDINGS, EXIT_OK};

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
    /// Split points κ (override the file's `split`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub kappa: Option<Vec<f64>>,
    /// τ values (override the file's `split`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tau: Option<Vec<f64>>,
}

#[derive(clap::Args)]
pub struct SynthArgs {
    pub file: String,
    #[arg(long, value_enum, default_value_t = ModeArg::Modular)]
    pub mode: ModeArg,
    #[command(flatten)]
    pub solve: SolveArgs,
    /// Seconds per solver call.
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
    /// Write the trajectory as CSV (`k,<states>,<inputs>`).
    #[arg(long)]
    pub out: Option<String>,
    /// Write an SVG plot of the trajectory and the regions.
    #[arg(long)]
    pub plot: Option<String>,
    /// Write run statistics as JSON.
    #[arg(long)]
    pub stats: Option<String>,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum CompileEmit {
    Lp,
    Mps,
    /// A dependency-free Rust module with a streaming monitor.
    MonitorRust,
    /// A C99 header/source pair (`-o BASE` writes BASE.h and BASE.c).
    MonitorC,
}

#[derive(clap::Args)]
pub struct CompileArgs {
    pub file: String,
    #[arg(long, value_enum)]
    pub emit: CompileEmit,
    #[arg(short, long)]
    pub out: Option<String>,
    /// Emit the model of this segment of the complete split (1-based) instead of the monolithic one.
    #[arg(long)]
    pub segment: Option<usize>,
    /// Start state of the segment (default: the model's `init`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub start: Option<Vec<f64>>,
    #[command(flatten)]
    pub solve: SolveArgs,
}

fn objective(a: &SolveArgs) -> Objective {
    match a.objective {
        ObjectiveArg::Effort => Objective::Effort { weight: a.weight },
        ObjectiveArg::Robustness => Objective::Robustness,
        ObjectiveArg::Feasibility => Objective::Feasibility,
    }
}

fn backend(a: &SolveArgs) -> Result<Backend, u8> {
    let b = match a.solver {
        None => Backend::best_available(),
        Some(SolverArg::Microlp) => Backend::Microlp,
        Some(SolverArg::Highs) => Backend::Highs,
    };
    if !b.is_available() {
        eprintln!("error: this stlc was built without HiGHS; rebuild with `cargo build --release --features highs` (needs cmake and libclang)");
        return Err(EXIT_ERROR);
    }
    Ok(b)
}

pub fn run_synth(ctx: &Context, args: &SynthArgs) -> u8 {
    let loaded = match io::load(ctx, &args.file) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let (program, file) = (loaded.program(), loaded.file());
    let spec = match loaded.spec(args.solve.spec.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    if let Err(d) = program.model_of(spec).require_synthesis() {
        loaded.report(&[d], ctx.color);
        return EXIT_FINDINGS;
    }
    let backend = match backend(&args.solve) {
        Ok(b) => b,
        Err(c) => return c,
    };
    let mode = match args.mode {
        ModeArg::Modular => Mode::Modular,
        ModeArg::Algorithm1 => Mode::Algorithm1,
        ModeArg::Monolithic => Mode::Monolithic,
    };
    let plan = if mode == Mode::Monolithic {
        None
    } else {
        match plan_for(ctx, file, spec, &args.solve.kappa, &args.solve.tau) {
            Ok(p) => Some(p),
            Err((diags, code)) => {
                loaded.report(&diags, ctx.color);
                return code;
            }
        }
    };
    let options = synth::Options { mode, objective: objective(&args.solve), time_limit: args.time_limit, backend };
    let started = Instant::now();
    let mut progress = |p: synth::Progress| {
        let mut e = std::io::stderr();
        let _ = writeln!(e, "[{:>6.1}s] segment {} of {}: solving {}", started.elapsed().as_secs_f64(), p.segment, p.segments, p.label);
    };
    let result = synth::synthesise(program, spec, plan.as_ref(), &options, &mut progress);
    let mode_name = match mode {
        Mode::Modular => "modular",
        Mode::Algorithm1 => "algorithm1",
        Mode::Monolithic => "monolithic",
    };
    let status = serde_json::to_value(result.outcome).unwrap_or_default();
    let mut report = String::new();
    let _ = writeln!(report, "spec {}: {} ({mode_name}, solver {})", spec.name, status.as_str().unwrap_or("?"), backend.name());
    let _ = writeln!(report, "  {}", result.message);
    if let (Some(r), Some(o)) = (result.robustness, result.objective) {
        let _ = writeln!(report, "  robustness of the original spec: {:.6}; objective {:.6}", r + 0.0, o + 0.0);
    }
    let total_bin: usize = result.problems.iter().map(|p| p.binaries).sum();
    let _ = writeln!(report, "  {} MILP{} solved in {:.3} s (wall {:.3} s); {} binaries in all", result.problems.len(), if result.problems.len() == 1 { "" } else { "s" }, result.solve_seconds, started.elapsed().as_secs_f64(), total_bin);
    for p in &result.problems {
        let _ = writeln!(
            report,
            "    {:<28} {:>5} binaries {:>5} continuous {:>6} constraints {:>8.3} s  {}",
            p.label,
            p.binaries,
            p.continuous,
            p.constraints,
            p.seconds,
            serde_json::to_value(p.status).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
        );
    }
    let _ = io::write_output(None, &report);
    let mut code = match result.outcome {
        Outcome::Satisfied => EXIT_OK,
        Outcome::Infeasible | Outcome::Timeout | Outcome::TargetNotMet => EXIT_FINDINGS,
        Outcome::CheckFailed | Outcome::Error => EXIT_ERROR,
    };
    if let Some(path) = &args.stats {
        let stats = json!({
            "spec": spec.name,
            "mode": mode_name,
            "solver": backend.name(),
            "status": result.outcome,
            "message": result.message,
            "failed_segment": result.failed_segment,
            "robustness": result.robustness,
            "objective": result.objective,
            "objective_kind": options.objective,
            "solve_seconds": result.solve_seconds,
            "wall_seconds": started.elapsed().as_secs_f64(),
            "kappa": plan.as_ref().map(|p| p.points.clone()),
            "tau": plan.as_ref().map(|p| p.tau.clone()),
            "problems": result.problems,
        });
        code = code.max(io::write_output(Some(path), &(serde_json::to_string_pretty(&stats).unwrap_or_default() + "\n")));
    }
    if let (Outcome::Satisfied, Some(traj)) = (result.outcome, &result.trajectory) {
        if let Some(path) = &args.out {
            code = code.max(io::write_output(Some(path), &csv(program.model_of(spec), traj)));
        }
        if let Some(path) = &args.plot {
            code = code.max(io::write_output(Some(path), &stlc::emit::plot::svg(program, spec, traj)));
        }
    }
    code
}

fn csv(model: &stlc::check::Model, traj: &synth::Trajectory) -> String {
    let mut out = String::from("k");
    for s in &model.states {
        out.push(',');
        out.push_str(s);
    }
    for u in &model.inputs {
        out.push(',');
        out.push_str(&u.name);
    }
    out.push('\n');
    for (k, x) in traj.states.iter().enumerate() {
        out.push_str(&k.to_string());
        for v in x {
            out.push_str(&format!(",{v}"));
        }
        match traj.inputs.get(k) {
            Some(u) => u.iter().for_each(|v| out.push_str(&format!(",{v}"))),
            None => model.inputs.iter().for_each(|_| out.push(',')),
        }
        out.push('\n');
    }
    out
}

pub fn run_compile(ctx: &Context, args: &CompileArgs) -> u8 {
    let loaded = match io::load(ctx, &args.file) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let (program, file) = (loaded.program(), loaded.file());
    let spec = match loaded.spec(args.solve.spec.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let sys = program.model_of(spec);
    match args.emit {
        CompileEmit::MonitorRust => return io::write_output(args.out.as_deref(), &stlc::emit::monitor_code::rust(&spec.formula, &spec.name, &sys.states)),
        CompileEmit::MonitorC => {
            let Some(base) = &args.out else {
                eprintln!("error: --emit monitor-c writes two files: give their base name with -o BASE (writes BASE.h and BASE.c)");
                return EXIT_ERROR;
            };
            let header = format!("{base}.h");
            let header_name = std::path::Path::new(&header).file_name().map_or(header.clone(), |n| n.to_string_lossy().into_owned());
            let prefix: String = format!("stl_{}", spec.name).chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
            let (h, c) = stlc::emit::monitor_code::c(&spec.formula, &spec.name, &sys.states, &prefix, &header_name);
            return io::write_output(Some(&header), &h).max(io::write_output(Some(&format!("{base}.c")), &c));
        }
        CompileEmit::Lp | CompileEmit::Mps => {}
    }
    if let Err(d) = sys.require_synthesis() {
        loaded.report(&[d], ctx.color);
        return EXIT_FINDINGS;
    }
    let start = match &args.start {
        Some(s) if s.len() != sys.states.len() => {
            eprintln!("error: --start has {} values; model `{}` has {} states ({})", s.len(), sys.name, sys.states.len(), sys.states.join(", "));
            return EXIT_ERROR;
        }
        Some(s) => s.clone(),
        None => sys.init.clone().expect("checked"),
    };
    let objective = objective(&args.solve);
    let encoding = match args.segment {
        None => stlc::synth::encode::encode(sys, &[&spec.formula], 0, spec.length as usize, &start, objective),
        Some(z) => {
            let plan = match plan_for(ctx, file, spec, &args.solve.kappa, &args.solve.tau) {
                Ok(p) => p,
                Err((diags, code)) => {
                    loaded.report(&diags, ctx.color);
                    return code;
                }
            };
            let split = match stlc::lower::lower(spec, &plan, stlc::lower::Form::Complete) {
                Ok(s) => s,
                Err(d) => {
                    loaded.report(&[d], ctx.color);
                    return EXIT_FINDINGS;
                }
            };
            if z == 0 || z > split.segments.len() {
                eprintln!("error: --segment {z}: the split has segments 1..{}", split.segments.len());
                return EXIT_ERROR;
            }
            let seg = &split.segments[z - 1];
            let mut formulas = vec![split.segment_formula(z - 1)];
            formulas.extend(seg.targets.iter().flatten().map(|p| p.formula.clone()));
            let refs: Vec<&stlc::ir::Formula> = formulas.iter().collect();
            stlc::synth::encode::encode(sys, &refs, seg.start as usize, seg.end as usize, &start, objective)
        }
    };
    let size = encoding.model.size();
    eprintln!("{} binaries, {} continuous variables, {} constraints", size.binaries, size.continuous, size.constraints);
    let text = match args.emit {
        CompileEmit::Mps => stlc::milp::write::mps(&encoding.model),
        _ => stlc::milp::write::lp(&encoding.model),
    };
    io::write_output(args.out.as_deref(), &text)
}
