//! Control synthesis: trajectories of a model that satisfy a spec.
//!
//! - [`Mode::Monolithic`]: one MILP for the whole formula over the whole horizon
//!   (any STL formula).
//! - [`Mode::Algorithm1`]: the paper's Algorithm 1 over the complete split, literally:
//!   segment by segment from the previous end state, each segment's target piece
//!   attempted until a target is met, the segment alone as fallback. Greedy: it can
//!   end a segment where the next one is infeasible.
//! - [`Mode::Modular`] (default): Algorithm 1 with backtracking. When segment z has
//!   no solution from where segment z−1 ended, segment z−1 is solved again together
//!   with segment z from its own start (once per segment) and only its part is kept,
//!   so it ends in a state from which segment z is feasible — the joint solution is
//!   the witness. When Algorithm 1 works, this costs nothing; sound like it, since
//!   the result satisfies the complete split, hence the spec.
//!
//! Every trajectory is simulated from the model with the solver's inputs and
//! checked against the ORIGINAL formula with the reference semantics before it is
//! reported as satisfying; a trajectory that fails the check is reported as a bug.

pub mod encode;

use crate::check::{Program, Spec, SplitPlan};
use crate::ir::Formula;
use crate::lower::{self, Form, SplitForm};
use crate::milp::solve::{solve, Backend, Status};
use crate::milp::Size;
use crate::semantics;
pub use encode::Objective;

/// Robustness at or above −TOLERANCE counts as satisfied: solvers meet constraints
/// to about 1e-9, and the boundary of a region (ρ = 0) satisfies it.
pub const TOLERANCE: f64 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Modular,
    Algorithm1,
    Monolithic,
}

#[derive(Debug, Clone)]
pub struct Options {
    pub mode: Mode,
    pub objective: Objective,
    /// Seconds per solver call.
    pub time_limit: f64,
    pub backend: Backend,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Satisfied,
    Infeasible,
    Timeout,
    TargetNotMet,
    /// The returned trajectory failed the check against the spec: a bug in stlc.
    CheckFailed,
    Error,
}

/// One solved MILP.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ProblemStats {
    /// What was solved, e.g. `segment 2 with target`, `segments 2+3`, `monolithic`.
    pub label: String,
    pub binaries: usize,
    pub continuous: usize,
    pub constraints: usize,
    pub seconds: f64,
    pub status: Status,
}

#[derive(Debug, Clone)]
pub struct Trajectory {
    /// x_0 … x_L
    pub states: Vec<Vec<f64>>,
    /// u_0 … u_{L−1}
    pub inputs: Vec<Vec<f64>>,
    /// The segment each step belongs to (0 for monolithic).
    pub segment: Vec<usize>,
}

#[derive(Debug, Clone)]
pub struct Result {
    pub mode: Mode,
    pub outcome: Outcome,
    pub message: String,
    pub trajectory: Option<Trajectory>,
    /// ρ of the original formula on the trajectory.
    pub robustness: Option<f64>,
    /// The objective's value on the trajectory (Σ|u| − w ρ, −ρ, or 0).
    pub objective: Option<f64>,
    pub solve_seconds: f64,
    pub problems: Vec<ProblemStats>,
    pub backend: Backend,
    /// Which segment failed, for modular modes.
    pub failed_segment: Option<usize>,
}

/// Progress of a long run, for a caller that wants to show it.
pub struct Progress {
    pub segment: usize,
    pub segments: usize,
    pub label: String,
}

struct Run<'a> {
    program: &'a Program,
    spec: &'a Spec,
    options: &'a Options,
    problems: Vec<ProblemStats>,
    progress: &'a mut dyn FnMut(Progress),
}

enum Attempt {
    Solved { states: Vec<Vec<f64>>, inputs: Vec<Vec<f64>> },
    Infeasible,
    Timeout,
    Error(String),
}

impl Run<'_> {
    fn attempt(&mut self, formulas: &[&Formula], t0: usize, t1: usize, x0: &[f64], label: String) -> Attempt {
        let sys = self.program.model_of(self.spec);
        let enc = encode::encode(sys, formulas, t0, t1, x0, self.options.objective);
        let size: Size = enc.model.size();
        let out = solve(&enc.model, self.options.backend, self.options.time_limit);
        self.problems.push(ProblemStats { label, binaries: size.binaries, continuous: size.continuous, constraints: size.constraints, seconds: out.seconds, status: out.status });
        match (out.status, out.values) {
            (Status::Optimal | Status::Feasible, Some(v)) => {
                let raw: Vec<Vec<f64>> = enc.u.iter().map(|row| row.iter().map(|i| v[*i]).collect()).collect();
                let states = encode::simulate(sys, x0, &raw);
                let inputs = encode::snapped_inputs(sys, &raw);
                Attempt::Solved { states, inputs }
            }
            (Status::Infeasible, _) => Attempt::Infeasible,
            (Status::Timeout, _) | (Status::Feasible, None) | (Status::Optimal, None) => Attempt::Timeout,
            (Status::Error, _) => Attempt::Error(out.message.unwrap_or_default()),
        }
    }
}

fn objective_value(objective: Objective, inputs: &[Vec<f64>], rho: f64) -> f64 {
    match objective {
        Objective::Effort { weight } => inputs.iter().flatten().map(|u| u.abs()).sum::<f64>() - weight * rho.max(0.0),
        Objective::Robustness => -rho,
        Objective::Feasibility => 0.0,
    }
}

/// Synthesise a trajectory for `spec`. `plan` is needed by the modular modes.
pub fn synthesise(program: &Program, spec: &Spec, plan: Option<&SplitPlan>, options: &Options, progress: &mut dyn FnMut(Progress)) -> Result {
    let mut run = Run { program, spec, options, problems: Vec::new(), progress };
    let mut result = match options.mode {
        Mode::Monolithic => monolithic(&mut run),
        Mode::Modular | Mode::Algorithm1 => {
            let plan = plan.expect("modular synthesis needs a split plan");
            match lower::lower(spec, plan, Form::Complete) {
                Ok(split) => modular(&mut run, &split, options.mode == Mode::Modular),
                Err(d) => failure(options, Outcome::Error, d.message, None),
            }
        }
    };
    result.solve_seconds = run.problems.iter().map(|p| p.seconds).sum();
    result.problems = run.problems;
    if let Some(traj) = &result.trajectory {
        let rho = semantics::robustness(&spec.formula, &traj.states, 0);
        // `+ 0.0` turns −0 into 0 for the reports.
        result.robustness = Some(rho + 0.0);
        result.objective = Some(objective_value(options.objective, &traj.inputs, rho) + 0.0);
        if result.outcome == Outcome::Satisfied && rho < -TOLERANCE {
            result.outcome = Outcome::CheckFailed;
            result.message = format!("internal error: the synthesised trajectory violates the spec (robustness {rho:.6}); please report this with the spec");
        }
    }
    result
}

fn failure(options: &Options, outcome: Outcome, message: String, segment: Option<usize>) -> Result {
    Result {
        mode: options.mode,
        outcome,
        message,
        trajectory: None,
        robustness: None,
        objective: None,
        solve_seconds: 0.0,
        problems: Vec::new(),
        backend: options.backend,
        failed_segment: segment,
    }
}

fn hint(backend: Backend) -> &'static str {
    if backend == Backend::Microlp {
        "; the embedded solver (microlp) is slow on large MILPs: a build with `--features highs` solves them far faster"
    } else {
        ""
    }
}

/// microlp has been seen to call feasible MILPs infeasible (specs/thermal_zone.stl,
/// segment 3 from T = 20, which HiGHS solves): say so where it matters.
fn infeasible_hint(backend: Backend) -> &'static str {
    if backend == Backend::Microlp {
        " (infeasibility as reported by microlp, which can be wrong: a build with `--features highs` confirms it)"
    } else {
        ""
    }
}

fn monolithic(run: &mut Run<'_>) -> Result {
    let spec = run.spec;
    let sys = run.program.model_of(spec);
    let x0 = sys.init.clone().expect("checked: synthesis requires init");
    (run.progress)(Progress { segment: 1, segments: 1, label: "monolithic".into() });
    match run.attempt(&[&spec.formula], 0, spec.length as usize, &x0, "monolithic".into()) {
        Attempt::Solved { states, inputs } => success(run.options, Trajectory { segment: vec![0; states.len()], states, inputs }),
        Attempt::Infeasible => failure(
            run.options,
            Outcome::Infeasible,
            format!("no trajectory of model `{}` satisfies spec `{}` from its initial state{}", sys.name, spec.name, infeasible_hint(run.options.backend)),
            None,
        ),
        Attempt::Timeout => failure(run.options, Outcome::Timeout, format!("the solver found no solution within {} s{}", run.options.time_limit, hint(run.options.backend)), None),
        Attempt::Error(e) => failure(run.options, Outcome::Error, format!("solver error: {e}"), None),
    }
}

fn success(options: &Options, trajectory: Trajectory) -> Result {
    Result { outcome: Outcome::Satisfied, message: "satisfied".into(), trajectory: Some(trajectory), ..failure(options, Outcome::Satisfied, String::new(), None) }
}

enum Step {
    Solved(Vec<Vec<f64>>, Vec<Vec<f64>>),
    Failed { timed_out: bool },
    Error(String),
}

/// Solve segment `z` from `x0` (with the next segment too when `joint`), trying the
/// open targets' pieces first. The returned states and inputs may run past the
/// segment (joint solves); the caller keeps the segment's own steps.
fn step(run: &mut Run<'_>, split: &SplitForm, z: usize, x0: &[f64], met: &[Option<usize>], joint: bool) -> Step {
    let segments = split.segments.len();
    let open = |zz: usize| -> Vec<Formula> {
        (0..met.len()).filter(|t| met[*t].is_none()).filter_map(|t| split.segments[zz].targets[t].as_ref().map(|p| p.formula.clone())).collect()
    };
    let here = split.segment_formula(z);
    let t0 = split.segments[z].start as usize;
    let mut attempts: Vec<(Vec<Formula>, usize, String)> = Vec::new();
    if joint && z + 1 < segments {
        let next = split.segment_formula(z + 1);
        let t2 = split.segments[z + 1].end as usize;
        if !open(z).is_empty() {
            attempts.push(([vec![here.clone(), next.clone()], open(z)].concat(), t2, format!("segments {}+{} with target", z + 1, z + 2)));
        }
        // When the next segment is the last one, it is the last chance for open targets.
        let last_chance = if z + 2 == segments { open(z + 1) } else { Vec::new() };
        attempts.push(([vec![here, next], last_chance].concat(), t2, format!("segments {}+{}", z + 1, z + 2)));
    } else {
        let t1 = split.segments[z].end as usize;
        if !open(z).is_empty() {
            attempts.push(([vec![here.clone()], open(z)].concat(), t1, format!("segment {} with target", z + 1)));
        }
        attempts.push((vec![here], t1, format!("segment {}", z + 1)));
    }
    let mut timed_out = false;
    for (formulas, end, label) in attempts {
        (run.progress)(Progress { segment: z + 1, segments, label: label.clone() });
        let refs: Vec<&Formula> = formulas.iter().collect();
        match run.attempt(&refs, t0, end, x0, label) {
            Attempt::Solved { states, inputs } => return Step::Solved(states, inputs),
            Attempt::Infeasible => {}
            Attempt::Timeout => timed_out = true,
            Attempt::Error(e) => return Step::Error(e),
        }
    }
    Step::Failed { timed_out }
}

/// Algorithm 1 over the complete split; with `backtrack`, a segment that cannot be
/// solved from where the previous one ended makes the previous one be solved again
/// together with it (once per segment), keeping only the previous segment's part.
fn modular(run: &mut Run<'_>, split: &SplitForm, backtrack: bool) -> Result {
    let sys = run.program.model_of(run.spec);
    let mut states = vec![sys.init.clone().expect("checked: synthesis requires init")];
    let mut inputs: Vec<Vec<f64>> = Vec::new();
    let mut segment_of = vec![0];
    let segments = split.segments.len();
    // The segment in which each target was met.
    let mut met: Vec<Option<usize>> = vec![None; split.target_conjuncts.len()];
    let mut rescued = vec![false; segments];
    let fmt_state = |x: &[f64]| x.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ");
    let mut z = 0;
    let mut joint = false;
    while z < segments {
        let seg = &split.segments[z];
        let (t0, t1) = (seg.start as usize, seg.end as usize);
        let x0 = states.last().expect("non-empty").clone();
        match step(run, split, z, &x0, &met, joint) {
            Step::Solved(seg_states, seg_inputs) => {
                let steps = t1 - t0;
                states.extend(seg_states.into_iter().skip(1).take(steps));
                inputs.extend(seg_inputs.into_iter().take(steps));
                segment_of.extend(std::iter::repeat_n(z, steps));
                // The state that starts the next segment, without round-off: a state
                // that ended on a region's bound (20 − 4e-15 for 20) would otherwise
                // make the next segment infeasible. The step it introduces into the
                // dynamics is below 1e-9.
                if let Some(last) = states.last_mut() {
                    last.iter_mut().for_each(|v| *v = encode::to_grid(*v));
                }
                for (t, m) in met.iter_mut().enumerate() {
                    if m.is_none() {
                        if let Some(p) = &seg.targets[t] {
                            if semantics::robustness(&p.formula, &states, 0) >= -TOLERANCE {
                                *m = Some(z);
                            }
                        }
                    }
                }
                z += 1;
                joint = false;
            }
            Step::Error(e) => return failure(run.options, Outcome::Error, format!("solver error in segment {}: {e}", z + 1), Some(z + 1)),
            Step::Failed { timed_out } => {
                if backtrack && !joint && z > 0 && !rescued[z - 1] {
                    // Undo the previous segment and solve it again with this one.
                    rescued[z - 1] = true;
                    let k0 = split.segments[z - 1].start as usize;
                    states.truncate(k0 + 1);
                    inputs.truncate(k0);
                    segment_of.truncate(k0 + 1);
                    met.iter_mut().filter(|m| **m == Some(z - 1)).for_each(|m| *m = None);
                    z -= 1;
                    joint = true;
                    continue;
                }
                let why = if timed_out {
                    format!("the solver found no solution within {} s{}", run.options.time_limit, hint(run.options.backend))
                } else if joint {
                    format!("no solution of segments {} and {} together from there either{}", z + 1, z + 2, infeasible_hint(run.options.backend))
                } else {
                    format!("its formula has no solution from there{}", infeasible_hint(run.options.backend))
                };
                let outcome = if timed_out { Outcome::Timeout } else { Outcome::Infeasible };
                return failure(run.options, outcome, format!("segment {} of {segments} (steps {t0}..{t1}) failed from state ({}): {why}", z + 1, fmt_state(&x0)), Some(z + 1));
            }
        }
    }
    let trajectory = Trajectory { states, inputs, segment: segment_of };
    if met.iter().all(Option::is_some) {
        success(run.options, trajectory)
    } else {
        let mut r = failure(run.options, Outcome::TargetNotMet, "every segment was solved, but no segment met the target: the split is too conservative here (try other split points or τ, or --mode monolithic)".into(), None);
        r.trajectory = Some(trajectory);
        r
    }
}
