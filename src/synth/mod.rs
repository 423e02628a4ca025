//! Control synthesis: trajectories of a model that satisfy a spec.
//!
//! - [`Mode::Monolithic`]: one MILP for the whole formula over the whole horizon
//!   (any STL formula).
//!   [`Method::WarmMonolithic`] first runs modular synthesis over a split and
//!   hands its trajectory to the solver as the first incumbent, so a solve stopped
//!   by its time limit returns at least the modular objective.
//! - [`Mode::Algorithm1`]: the paper's Algorithm 1 over the complete split, literally:
//!   segment by segment from the previous end state, each segment's target piece
//!   attempted until a target is met, the segment alone as fallback. With several
//!   targets open, one MILP meets as many as the segment can (each piece behind a
//!   binary of its own, their count maximised first); the last segment must meet
//!   all. Greedy: it can end a segment where the next one is infeasible.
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

pub mod autosplit;
pub mod encode;

use crate::check::{FragmentSpec, Limits, Plant, Spec, SplitPlan};
use crate::diagnostics::Diagnostic;
use crate::ir::Formula;
use crate::lower::CompleteSplit;
use crate::milp::solve::{solve_from, Backend, Search, Status};
use crate::milp::Size;
use crate::semantics;
pub use encode::{Encoding, Objective};

/// Solvers meet constraints to about 1e-7 (HiGHS' default feasibility tolerance),
/// so a solved segment whose robustness is at or above −SOLVER_TOLERANCE has met
/// its target as far as the solver can tell.
pub const SOLVER_TOLERANCE: f64 = 1e-6;

/// The margin demanded of every predicate after the start state when the plain
/// solution satisfies the spec only up to round-off: large enough to cover the
/// solver's tolerance and the simulation's round-off, small enough to cost nothing
/// where the spec leaves room.
pub const ROUND_OFF_MARGIN: f64 = 1e-6;

/// Which synthesis method a run used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Algorithm 1 with backtracking.
    Modular,
    /// The paper's Algorithm 1, greedy.
    Algorithm1,
    /// One MILP over the whole horizon.
    Monolithic,
}

impl Mode {
    /// Every mode, in the order the front ends list them.
    pub const ALL: [Mode; 3] = [Mode::Modular, Mode::Algorithm1, Mode::Monolithic];

    /// Its name on the command line, in Python and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Modular => "modular",
            Mode::Algorithm1 => "algorithm1",
            Mode::Monolithic => "monolithic",
        }
    }
}

impl std::str::FromStr for Mode {
    type Err = String;

    /// A mode by its name; the error lists the names.
    fn from_str(s: &str) -> Result<Mode, String> {
        Mode::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| format!("`{s}` is not a synthesis mode: one of {}", Mode::ALL.map(Mode::name).join(", ")))
    }
}

/// How to synthesise: one MILP, or segment by segment over a complete split.
#[derive(Debug, Clone, Copy)]
pub enum Method<'a> {
    /// One MILP of the whole formula over the whole horizon.
    Monolithic,
    /// [`Method::Monolithic`], its solver started from the trajectory modular
    /// synthesis finds over this split (when it finds one).
    WarmMonolithic(&'a CompleteSplit),
    /// The paper's Algorithm 1, greedy.
    Algorithm1(&'a CompleteSplit),
    /// Algorithm 1 with backtracking.
    Modular(&'a CompleteSplit),
}

impl Method<'_> {
    /// The mode this method runs.
    pub fn mode(&self) -> Mode {
        match self {
            Method::Monolithic | Method::WarmMonolithic(_) => Mode::Monolithic,
            Method::Algorithm1(_) => Mode::Algorithm1,
            Method::Modular(_) => Mode::Modular,
        }
    }
}

/// What the solver is asked for and how long it may take.
#[derive(Debug, Clone)]
pub struct Options {
    /// What the MILPs minimise.
    pub objective: Objective,
    /// Seconds per solver call.
    pub time_limit: f64,
    /// The MILP solver.
    pub backend: Backend,
    /// Answer a MILP that repeats one solved earlier in the run (the same numbers,
    /// e.g. a periodic mission's segment from the same state) with that answer
    /// instead of solving it again. On by default; off to time every solve.
    pub reuse_repeats: bool,
    /// Set by another thread to stop the run before its next MILP (a Python
    /// caller's Ctrl-C); the run then ends in [`Outcome::Error`].
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// How a synthesis run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// A trajectory that satisfies the spec exactly.
    Satisfied,
    /// The solver proved a MILP infeasible (the spec, or a segment from where the run stood).
    Infeasible,
    /// A MILP hit the time limit without a solution.
    Timeout,
    /// Every segment was solved but some target was met by none.
    TargetNotMet,
    /// The trajectory satisfies the spec only up to round-off (robustness just
    /// below 0), and no trajectory with a margin of [`ROUND_OFF_MARGIN`] exists.
    RoundOff,
    /// The returned trajectory failed the check against the spec: a bug in stlc.
    CheckFailed,
    /// The solver failed (not infeasibility: an error it reported).
    Error,
}

/// One solved MILP.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ProblemStats {
    /// What was solved, e.g. `segment 2 with target`, `segments 2+3`, `monolithic`.
    pub label: String,
    /// Binary variables.
    pub binaries: usize,
    /// Continuous variables.
    pub continuous: usize,
    /// Rows.
    pub constraints: usize,
    /// Solver time.
    pub seconds: f64,
    /// How the solve ended.
    pub status: Status,
    /// Proven infeasible before the solver ran ([`crate::milp::presolve`]).
    pub refuted: bool,
    /// The objective of the feasible start the solver was handed, if any.
    pub started_from: Option<f64>,
    /// For a solve stopped at the time limit with a solution: the relative gap to
    /// the bound the solver had proven (HiGHS reports it).
    pub gap: Option<f64>,
    /// Not solved: the same MILP (numbers equal, names aside) was solved earlier
    /// in the run, as the problem with this label, and its answer is reused.
    pub reused_from: Option<String>,
}

/// A trajectory of the plant, as simulated from its inputs.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// x_0 … x_L
    pub states: Vec<Vec<f64>>,
    /// u_0 … u_{L−1}
    pub inputs: Vec<Vec<f64>>,
    /// The segment each step belongs to (0 for monolithic).
    pub segment: Vec<usize>,
}

/// What a synthesis run produced.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The method run.
    pub mode: Mode,
    /// How it ended.
    pub outcome: Outcome,
    /// What to tell the user about the outcome.
    pub message: String,
    /// The trajectory, when one was found (also for `TargetNotMet`, for inspection).
    pub trajectory: Option<Trajectory>,
    /// ρ of the original formula on the trajectory.
    pub robustness: Option<f64>,
    /// The objective's value on the trajectory (Σ|u| − w ρ, −ρ, or 0).
    pub objective: Option<f64>,
    /// Total solver time over every MILP.
    pub solve_seconds: f64,
    /// Every MILP solved, in order.
    pub problems: Vec<ProblemStats>,
    /// The solver used.
    pub backend: Backend,
    /// Which segment failed (1-based), for modular modes.
    pub failed_segment: Option<usize>,
    /// The spec conjunct (index) of a target no segment met, for `TargetNotMet`.
    pub unmet_target: Option<usize>,
}

/// Progress of a long run, for a caller that wants to show it.
pub struct Progress {
    /// The segment being solved (1-based).
    pub segment: usize,
    /// How many segments there are.
    pub segments: usize,
    /// What is being solved, e.g. `segment 2 with target`.
    pub label: String,
}

struct Run<'a> {
    plant: &'a Plant<'a>,
    spec: &'a Spec,
    options: &'a Options,
    mode: Mode,
    margin: f64,
    problems: Vec<ProblemStats>,
    progress: &'a mut dyn FnMut(Progress),
    /// Every MILP solved in this run, by [`crate::milp::Model::fingerprint`]:
    /// a periodic mission repeats its segments' MILPs exactly.
    solved: std::collections::HashMap<Vec<u64>, Solved>,
}

/// A MILP's answer, kept for a repeat of the same MILP.
struct Solved {
    /// The problem that solved it (its stats' index).
    problem: usize,
    values: Option<Vec<f64>>,
    message: Option<String>,
}

enum Attempt {
    Solved { states: Vec<Vec<f64>>, inputs: Vec<Vec<f64>> },
    Infeasible,
    Timeout,
    Error(String),
}

impl Run<'_> {
    /// Solve `formulas` over t0..=t1 from x0; `warm`, inputs for the same steps,
    /// start the solver when their trajectory satisfies the formulas.
    // The problem, its label, its start and how hard to search.
    #[allow(clippy::too_many_arguments)]
    fn attempt(&mut self, formulas: &[&Formula], soft: &[&Formula], t0: usize, t1: usize, x0: &[f64], label: String, warm: Option<&[Vec<f64>]>, search: Search) -> Attempt {
        if self.options.interrupt.as_ref().is_some_and(|i| i.load(std::sync::atomic::Ordering::Relaxed)) {
            return Attempt::Error("interrupted".into());
        }
        let enc = match warm {
            Some(inputs) => encode::encode_with_start(self.plant, formulas, t0, t1, x0, self.options.objective, self.margin, inputs),
            None if soft.is_empty() => encode::encode(self.plant, formulas, t0, t1, x0, self.options.objective, self.margin),
            None => encode::encode_soft(self.plant, formulas, soft, t0, t1, x0, self.options.objective, self.margin),
        };
        let started_from = enc.start.as_ref().map(|start| enc.model.objective_value(start) + 0.0);
        let size: Size = enc.model.size();
        let started = std::time::Instant::now();
        let key = enc.model.fingerprint();
        let stats = |seconds, status, refuted, gap, reused_from| ProblemStats {
            label,
            binaries: size.binaries,
            continuous: size.continuous,
            constraints: size.constraints,
            seconds,
            status,
            refuted,
            started_from,
            gap,
            reused_from,
        };
        let (status, values, message) = if let Some(done) = self.solved.get(&key).filter(|_| self.options.reuse_repeats) {
            let first = &self.problems[done.problem];
            let (status, refuted, gap, from) = (first.status, first.refuted, first.gap, first.label.clone());
            let (values, message) = (done.values.clone(), done.message.clone());
            self.problems.push(stats(started.elapsed().as_secs_f64(), status, refuted, gap, Some(from)));
            (status, values, message)
        } else if crate::milp::presolve::refute(&enc.model) == crate::milp::presolve::Verdict::Infeasible {
            // A segment that cannot meet its target is refuted in milliseconds by
            // propagation and probing, where branch and bound may take seconds.
            self.problems.push(stats(started.elapsed().as_secs_f64(), Status::Infeasible, true, None, None));
            self.solved.insert(key, Solved { problem: self.problems.len() - 1, values: None, message: None });
            (Status::Infeasible, None, None)
        } else {
            let out = solve_from(&enc.model, self.options.backend, self.options.time_limit, enc.start.as_deref(), search);
            self.problems.push(stats(started.elapsed().as_secs_f64(), out.status, false, out.gap, None));
            // A timeout or an error is not an answer to reuse.
            if matches!(out.status, Status::Optimal | Status::Feasible | Status::Infeasible) {
                self.solved.insert(key, Solved { problem: self.problems.len() - 1, values: out.values.clone(), message: out.message.clone() });
            }
            (out.status, out.values, out.message)
        };
        match (status, values) {
            (Status::Optimal | Status::Feasible, Some(v)) => {
                // The soft formulas the answer meets as far as the solver can
                // tell are held to the same exact standard as the hard ones.
                let raw_inputs = |v: &[f64]| -> Vec<Vec<f64>> { enc.u.iter().map(|row| row.iter().map(|i| v[*i]).collect()).collect() };
                let met: Vec<&Formula> = if soft.is_empty() {
                    formulas.to_vec()
                } else {
                    let states = encode::simulate(self.plant, x0, &raw_inputs(&v));
                    let mut trace = vec![states[0].clone(); t0];
                    trace.extend(states);
                    formulas.iter().copied().chain(soft.iter().copied().filter(|f| semantics::robustness(f, &trace, 0) >= -SOLVER_TOLERANCE)).collect()
                };
                let exact = |states: &[Vec<f64>]| exact_margin(self.plant.model, &met, t0, states);
                // The trajectory of the solver's inputs, simulated as it is, else
                // with each state put back on the 1e-9 grid where the simulation's
                // own round-off took it off (a state the dynamics pin to a bound of
                // 4 arrives as 3.9999999999999876 from inputs like 0.4930562361):
                // whichever meets the formulas better, `(states, inputs, margin)`.
                let trajectory = |v: &[f64]| {
                    let raw = raw_inputs(v);
                    let inputs = encode::snapped_inputs(self.plant, &raw);
                    let states = encode::simulate(self.plant, x0, &raw);
                    let missed = exact(&states);
                    if missed >= 0.0 {
                        return (states, inputs, missed);
                    }
                    let gridded = encode::simulate_on_grid(self.plant, x0, &raw);
                    match exact(&gridded) {
                        m if m > missed => (gridded, inputs, m),
                        _ => (states, inputs, missed),
                    }
                };
                // The solver's answer as it is, unless its trajectory misses the
                // formulas by round-off: then the same choices with margins.
                let (mut states, mut inputs, missed) = trajectory(&v);
                if missed < 0.0 {
                    let began = std::time::Instant::now();
                    if let Some(polished) = polish(&enc, &v, self.options.backend, self.options.time_limit) {
                        let (s, u, m) = trajectory(&polished);
                        if m > missed {
                            (states, inputs) = (s, u);
                        }
                    }
                    if let Some(last) = self.problems.last_mut() {
                        last.seconds += began.elapsed().as_secs_f64();
                    }
                }
                Attempt::Solved { states, inputs }
            }
            (Status::Infeasible, _) => Attempt::Infeasible,
            (Status::Timeout, _) | (Status::Feasible, None) | (Status::Optimal, None) => Attempt::Timeout,
            (Status::Error, _) => Attempt::Error(message.unwrap_or_default()),
        }
    }
}

/// How well `states` (x_{t0}, x_{t0+1}, …) meet `formulas` (absolute time) and
/// the model's state bounds, exactly: ≥ 0 when they do, else the robustness
/// (or the distance outside a bound), whichever is worse. Formulas of a segment
/// read only its own steps, so the steps before t0 are filled with x_{t0}.
fn exact_margin(model: &crate::check::Model, formulas: &[&Formula], t0: usize, states: &[Vec<f64>]) -> f64 {
    let mut trace = vec![states[0].clone(); t0];
    trace.extend_from_slice(states);
    let mut worst = f64::INFINITY;
    for f in formulas {
        if !semantics::satisfies(f, &trace, 0) {
            worst = worst.min(semantics::robustness(f, &trace, 0).min(-f64::MIN_POSITIVE));
        }
    }
    if let Some((_, i, v)) = outside_bounds(model, states) {
        let (lo, hi) = model.state_bounds[i];
        worst = worst.min(-(lo - v).max(v - hi));
    }
    worst
}

/// The solver's answer with its choices kept and its margins made: with every
/// binary fixed at its rounded value the MILP is an LP, solved twice — first
/// for the largest margin, up to [`ROUND_OFF_MARGIN`], each predicate row and
/// declared state bound after the start can have ([`encode::Keep`]), then for
/// the objective with each keeping at least half of it. A predicate the
/// dynamics pin to its boundary keeps none, and needs none: its value comes
/// from constants and is exact. The solver's own answer meets its rows only
/// to its tolerances — 10⁻⁶ on a binary moves a big-M row by M · 10⁻⁶ — and the
/// trajectory, simulated from its inputs, would miss the spec by that much.
/// `None` when either LP fails (the answer is then used as it is).
fn polish(enc: &encode::Encoding, values: &[f64], backend: Backend, time_limit: f64) -> Option<Vec<f64>> {
    use crate::milp::Sense;
    if enc.keeps.is_empty() {
        return None;
    }
    let mut m = enc.model.clone();
    for (v, value) in m.vars.iter_mut().zip(values) {
        if v.integer {
            let fixed = value.round().clamp(v.lo, v.hi);
            (v.lo, v.hi, v.integer) = (fixed, fixed, false);
        }
    }
    let objective = std::mem::take(&mut m.objective);
    let slack: Vec<usize> = enc
        .keeps
        .iter()
        .map(|keep| {
            let s = m.var("margin", 0.0, ROUND_OFF_MARGIN);
            match *keep {
                encode::Keep::Row(r) => m.rows[r].terms.push((s, -1.0)),
                encode::Keep::AtLeast(x, lo) => m.row("margin_lo", vec![(x, 1.0), (s, -1.0)], Sense::Ge, lo),
                encode::Keep::AtMost(x, hi) => m.row("margin_hi", vec![(x, 1.0), (s, 1.0)], Sense::Le, hi),
            }
            s
        })
        .collect();
    m.objective = slack.iter().map(|s| (*s, -1.0)).collect();
    let widest = solve_from(&m, backend, time_limit, None, Search::Full).values?;
    for s in &slack {
        m.vars[*s].lo = 0.5 * widest[*s];
    }
    m.objective = objective;
    let mut best = solve_from(&m, backend, time_limit, None, Search::Full).values?;
    best.truncate(values.len());
    Some(best)
}

fn objective_value(objective: Objective, inputs: &[Vec<f64>], rho: f64) -> f64 {
    match objective {
        Objective::Effort { weight } => inputs.iter().flatten().map(|u| u.abs()).sum::<f64>() - weight * rho.max(0.0),
        Objective::Robustness => -rho,
        Objective::Feasibility => 0.0,
    }
}

/// Synthesise a trajectory of `plant` for `spec` with `method`.
///
/// A trajectory is reported satisfying only when it satisfies the spec exactly
/// (the reference boolean semantics on the states as simulated, which is what
/// `stlc monitor` reads back) and keeps the model's state bounds. A MILP answer
/// whose trajectory misses its formulas by round-off is polished (its choices
/// kept, margins made where the dynamics leave room); when the run's trajectory
/// still misses the spec, the run is repeated with every predicate after the
/// start demanded to hold by [`ROUND_OFF_MARGIN`].
///
/// Fails before solving anything when a MILP it would build exceeds
/// `limits.max_milp_entries`.
pub fn synthesise(plant: &Plant<'_>, spec: &Spec, method: Method<'_>, options: &Options, limits: &Limits, progress: &mut dyn FnMut(Progress)) -> Result<Synthesis, Diagnostic> {
    preflight(plant, spec, method, limits)?;
    let first = run_once(plant, spec, method, options, 0.0, progress);
    if first.outcome != Outcome::RoundOff {
        return Ok(first);
    }
    let mut second = run_once(plant, spec, method, options, ROUND_OFF_MARGIN, progress);
    let mut problems = first.problems;
    problems.append(&mut second.problems);
    second.solve_seconds += first.solve_seconds;
    second.problems = problems;
    if second.outcome != Outcome::Satisfied {
        return Ok(Synthesis { problems: second.problems, solve_seconds: second.solve_seconds, ..first });
    }
    second.message = format!("satisfied (solved again with a margin of {ROUND_OFF_MARGIN:e} on every predicate: the first solution met the spec only up to round-off)");
    Ok(second)
}

/// A run of [`synthesise_mode`]: the synthesis, the split it ran over, and the
/// merges an automatic split went through.
#[derive(Debug, Clone)]
pub struct Planned {
    /// What the run produced.
    pub synthesis: Synthesis,
    /// The split the run ended with (modular modes and warm starts).
    pub plan: Option<SplitPlan>,
    /// Every failed split an automatic one went through, with its merge.
    pub coarsenings: Vec<Coarsening>,
}

/// Synthesis as a user asks for it: `mode`, over `split` for the modular modes
/// (and for a warm-started monolithic run: `split` given with
/// [`Mode::Monolithic`]). An automatic split ([`autosplit::Planned::auto`]) is
/// made coarser when it fails ([`synthesise_coarsening`]); a given one is kept.
/// `fragment` is the spec's typed view, needed with a split.
// synthesise's arguments, plus the split and who hears of each merge.
#[allow(clippy::too_many_arguments)]
pub fn synthesise_mode(
    plant: &Plant<'_>,
    spec: &Spec,
    fragment: Option<&FragmentSpec<'_>>,
    mode: Mode,
    split: Option<autosplit::Planned>,
    options: &Options,
    limits: &Limits,
    progress: &mut dyn FnMut(Progress),
    on_coarsen: &mut dyn FnMut(&Coarsening),
) -> Result<Planned, Diagnostic> {
    let plain = |synthesis, plan| Planned { synthesis, plan, coarsenings: Vec::new() };
    let (split, fragment) = match (split, fragment) {
        (None, _) if mode == Mode::Monolithic => return synthesise(plant, spec, Method::Monolithic, options, limits, progress).map(|r| plain(r, None)),
        (Some(split), Some(fragment)) => (split, fragment),
        _ => return Err(Diagnostic::unlocated(crate::diagnostics::codes::INTERNAL, format!("{} synthesis needs the spec's split", mode.name()))),
    };
    if mode != Mode::Monolithic && split.auto.is_some() {
        let (synthesis, plan, coarsenings) = synthesise_coarsening(plant, fragment, split.plan, mode == Mode::Modular, options, limits, progress, on_coarsen)?;
        return Ok(Planned { synthesis, plan: Some(plan), coarsenings });
    }
    let complete = crate::lower::complete(fragment, &split.plan);
    let method = match mode {
        Mode::Monolithic => Method::WarmMonolithic(&complete),
        Mode::Modular => Method::Modular(&complete),
        Mode::Algorithm1 => Method::Algorithm1(&complete),
    };
    synthesise(plant, spec, method, options, limits, progress).map(|r| plain(r, Some(split.plan)))
}

/// Modular synthesis of a spec outside the fragment through its alternatives
/// ([`Spec::alternatives`]: its top-level disjunctions distributed), in the
/// order written, each over an automatic split (made coarser when it fails):
/// the first satisfied one is the answer, checked against `spec`'s own formula
/// as well as the alternative's. `None` when the spec has no alternatives in
/// the fragment; otherwise the index of the alternative that answered (or was
/// tried last) with its run. `on_alternative` hears of each one tried.
// synthesise_mode's arguments, plus who hears of each alternative.
#[allow(clippy::too_many_arguments)]
pub fn synthesise_alternatives(
    plant: &Plant<'_>,
    spec: &Spec,
    mode: Mode,
    options: &Options,
    limits: &Limits,
    progress: &mut dyn FnMut(Progress),
    on_coarsen: &mut dyn FnMut(&Coarsening),
    on_alternative: &mut dyn FnMut(usize, &Spec),
) -> Option<Result<(usize, Spec, Planned), Diagnostic>> {
    let alternatives = spec.alternatives();
    if alternatives.is_empty() || mode == Mode::Monolithic {
        return None;
    }
    let mut last = None;
    for (i, alt) in alternatives.into_iter().enumerate() {
        on_alternative(i, &alt);
        let run = (|| {
            let fragment = alt.fragment("modular synthesis")?;
            let planned = autosplit::plan(&fragment, plant.model, autosplit::Points::Auto, None, autosplit::Missing::Choose, options.objective, limits).map_err(|e| e.diagnostics.into_iter().next().unwrap_or_else(|| Diagnostic::unlocated(crate::diagnostics::codes::INTERNAL, "no split")))?;
            let mut planned = synthesise_mode(plant, &alt, Some(&fragment), mode, Some(planned), options, limits, progress, on_coarsen)?;
            // The alternative implies the spec; the check says so for this trajectory.
            if let (Outcome::Satisfied, Some(t)) = (planned.synthesis.outcome, &planned.synthesis.trajectory) {
                if !semantics::satisfies(&spec.formula, &t.states, 0) {
                    planned.synthesis.outcome = Outcome::CheckFailed;
                    planned.synthesis.message = format!("internal error: the trajectory of alternative {} violates the spec; please report this with the spec", i + 1);
                }
            }
            Ok(planned)
        })();
        match run {
            Ok(p) if p.synthesis.outcome == Outcome::Satisfied => return Some(Ok((i, alt, p))),
            Ok(p) => last = Some(Ok((i, alt, p))),
            Err(d) => return Some(Err(d)),
        }
    }
    last
}

/// A split that failed in [`synthesise_coarsening`], and the merge that followed.
#[derive(Debug, Clone)]
pub struct Coarsening {
    /// The split tried.
    pub plan: SplitPlan,
    /// How it failed (infeasible or target not met) and the run's message.
    pub outcome: Outcome,
    /// The failed run's message.
    pub message: String,
    /// The two segments merged for the next try, as the merged segment \[start, end\].
    pub merged: (u32, u32),
}

impl Coarsening {
    /// Why the split failed, in a few words.
    pub fn why(&self) -> &'static str {
        match self.outcome {
            Outcome::TargetNotMet => "a target was not met",
            Outcome::RoundOff => "its trajectory met the split only up to round-off",
            _ => "a segment has no solution",
        }
    }
}

/// Modular synthesis over an automatically chosen split (`backtrack` false runs
/// Algorithm 1 literally). A split that fails — a segment infeasible even after
/// backtracking, a target no segment met, or a trajectory that meets the split
/// only up to round-off (where it misses it: [`round_off_failure`]) — is made
/// coarser by merging two
/// neighbouring segments ([`autosplit::coarser`]) and the run is repeated, until
/// it succeeds, fails otherwise (a timeout), or one segment is left (the spec
/// itself). Every split tried is sound (validated by the same checks as a
/// declared one) and every trajectory is checked against the original formula.
/// `on_coarsen` is told of each merge; the result holds every MILP solved.
// synthesise's arguments, plus the split to coarsen and who hears of each merge.
#[allow(clippy::too_many_arguments)]
pub fn synthesise_coarsening(
    plant: &Plant<'_>,
    fragment: &FragmentSpec<'_>,
    plan: SplitPlan,
    backtrack: bool,
    options: &Options,
    limits: &Limits,
    progress: &mut dyn FnMut(Progress),
    on_coarsen: &mut dyn FnMut(&Coarsening),
) -> Result<(Synthesis, SplitPlan, Vec<Coarsening>), Diagnostic> {
    let spec = fragment.spec();
    let mut plan = plan;
    let mut history: Vec<Coarsening> = Vec::new();
    let mut problems = Vec::new();
    let mut seconds = 0.0;
    let mut split = crate::lower::complete(fragment, &plan);
    let mut result = loop {
        let method = if backtrack { Method::Modular(&split) } else { Method::Algorithm1(&split) };
        let mut result = synthesise(plant, spec, method, options, limits, progress)?;
        problems.append(&mut result.problems);
        seconds += result.solve_seconds;
        let failure = match result.outcome {
            Outcome::Infeasible => result.failed_segment.map(|z| autosplit::Failure::Segment(z - 1)),
            Outcome::TargetNotMet => result.unmet_target.map(autosplit::Failure::Target),
            // Smaller segments leave the solver less room: merge where the
            // trajectory missed the split exactly.
            Outcome::RoundOff => result.trajectory.as_ref().and_then(|t| round_off_failure(&split, &t.states)),
            _ => None,
        };
        let Some((next, merged)) = failure.and_then(|f| autosplit::coarser(fragment, plant.model, &plan, f, options.objective, limits)) else { break result };
        let next_split = crate::lower::complete(fragment, &next);
        // A coarser split whose MILPs exceed the limit is not tried: the failure stands.
        let method = if backtrack { Method::Modular(&next_split) } else { Method::Algorithm1(&next_split) };
        if preflight(plant, spec, method, limits).is_err() {
            break result;
        }
        let c = Coarsening { plan: std::mem::replace(&mut plan, next), outcome: result.outcome, message: result.message, merged };
        on_coarsen(&c);
        history.push(c);
        split = next_split;
    };
    result.problems = problems;
    result.solve_seconds = seconds;
    Ok((result, plan, history))
}

/// Where `states`, a trajectory that met the spec only up to round-off, misses
/// the complete split in the exact semantics: the first segment whose formula
/// it does not satisfy, else the first target (by conjunct) none of whose
/// pieces it satisfies. `None` when it satisfies the split (then it satisfies
/// the spec: the split is sound).
pub fn round_off_failure(split: &CompleteSplit, states: &[Vec<f64>]) -> Option<autosplit::Failure> {
    if let Some(z) = (0..split.segments.len()).find(|z| !semantics::satisfies(&split.segment_formula(*z), states, 0)) {
        return Some(autosplit::Failure::Segment(z));
    }
    let unmet = (0..split.target_conjuncts.len()).find(|t| split.segments.iter().all(|s| s.targets[*t].as_ref().is_none_or(|p| !semantics::satisfies(&p.formula, states, 0))));
    unmet.map(|t| autosplit::Failure::Target(split.target_conjuncts[t]))
}

/// Synthesis encodes affine predicates only: the first predicate of `spec` whose
/// term is not affine (a product of states, an `abs`), as an E0201 error naming it.
pub fn refuse_non_affine(spec: &Spec) -> Result<(), Diagnostic> {
    let Some((what, span)) = spec.formula.first_non_affine() else { return Ok(()) };
    Err(Diagnostic::new(crate::diagnostics::codes::MODEL_NOT_AFFINE, span, format!("synthesis encodes affine predicates only, and this is {what}"))
        .label("not affine")
        .help("monitoring takes any term; to synthesise, write the predicate affinely (`abs(x - 5) <= 1` is `x - 5 <= 1 & x - 5 >= -1`)"))
}

/// The largest MILPs `method` builds, checked against the limit: the non-affine
/// refusal first ([`refuse_non_affine`]), then the whole
/// formula (monolithic), or each pair of neighbouring segments with their targets
/// (the joint solves of backtracking are the largest modular ones).
pub fn preflight(plant: &Plant<'_>, spec: &Spec, method: Method<'_>, limits: &Limits) -> Result<(), Diagnostic> {
    refuse_non_affine(spec)?;
    let split = match method {
        Method::Monolithic => return encode::check_limits(plant, &[&spec.formula], spec.length as usize, limits, spec.span),
        Method::WarmMonolithic(split) => {
            encode::check_limits(plant, &[&spec.formula], spec.length as usize, limits, spec.span)?;
            split
        }
        Method::Algorithm1(split) | Method::Modular(split) => split,
    };
    let targets: Vec<&Formula> = split.segments.iter().flat_map(|s| s.targets.iter().chain(&s.pending).flatten().map(|p| &p.formula)).collect();
    let formulas: Vec<Formula> = (0..split.segments.len()).map(|z| split.segment_formula(z)).collect();
    for z in 0..formulas.len() {
        let pair: Vec<&Formula> = formulas[z..(z + 2).min(formulas.len())].iter().chain(targets.iter().copied()).collect();
        let steps = split.segments[(z + 1).min(formulas.len() - 1)].end - split.segments[z].start;
        encode::check_limits(plant, &pair, steps as usize, limits, spec.span)?;
    }
    Ok(())
}

fn run_once(plant: &Plant<'_>, spec: &Spec, method: Method<'_>, options: &Options, margin: f64, progress: &mut dyn FnMut(Progress)) -> Synthesis {
    let mode = method.mode();
    let mut run = Run { plant, spec, options, mode, margin, problems: Vec::new(), progress, solved: std::collections::HashMap::new() };
    let mut result = match method {
        Method::Monolithic => monolithic(&mut run, None),
        Method::WarmMonolithic(split) => {
            let modular = modular(&mut run, split, true);
            let start = modular.trajectory.filter(|_| modular.outcome == Outcome::Satisfied);
            let mut result = monolithic(&mut run, start.as_ref().map(|t| &t.inputs[..]));
            if run.problems.last().is_some_and(|p| p.started_from.is_none()) {
                let why = if start.is_some() { "its trajectory was not a feasible start" } else { "it found no trajectory" };
                result.message = format!("{} (started cold: modular synthesis ran first, but {why})", result.message);
            } else if let (Some(start), Some(found)) = (start, &result.trajectory) {
                // The start is a feasible point of the monolithic MILP, and the
                // solver's answer is no worse than it: when that answer meets the
                // spec only within the solver's tolerance, the start is the answer.
                if !semantics::satisfies(&spec.formula, &found.states, 0) && semantics::satisfies(&spec.formula, &start.states, 0) {
                    result.message = "satisfied (the solver's answer met the spec only up to round-off; the start it was given, the modular trajectory, is returned)".into();
                    result.trajectory = Some(Trajectory { segment: vec![0; start.states.len()], ..start });
                }
            }
            result
        }
        Method::Modular(split) => modular(&mut run, split, true),
        Method::Algorithm1(split) => modular(&mut run, split, false),
    };
    result.solve_seconds = run.problems.iter().map(|p| p.seconds).sum();
    result.problems = run.problems;
    if let Some(traj) = &result.trajectory {
        let rho = semantics::robustness(&spec.formula, &traj.states, 0);
        // `+ 0.0` turns −0 into 0 for the reports.
        result.robustness = Some(rho + 0.0);
        result.objective = Some(objective_value(options.objective, &traj.inputs, rho) + 0.0);
        if let Some((k, i, v)) = outside_bounds(plant.model, &traj.states).filter(|_| result.outcome == Outcome::Satisfied) {
            let (lo, hi) = plant.model.state_bounds[i];
            let by = (lo - v).max(v - hi);
            let name = &plant.model.states[i];
            if by <= SOLVER_TOLERANCE {
                result.outcome = Outcome::RoundOff;
                result.message = format!("the trajectory keeps the bounds of `{name}` only up to round-off ({v:e} at step {k}, outside [{lo}, {hi}] by {by:e})");
            } else {
                result.outcome = Outcome::CheckFailed;
                result.message = format!("internal error: the synthesised trajectory leaves the bounds of `{name}` ({v} at step {k}, outside [{lo}, {hi}]); please report this with the spec");
            }
        } else if result.outcome == Outcome::Satisfied && !semantics::satisfies(&spec.formula, &traj.states, 0) {
            if rho >= -SOLVER_TOLERANCE {
                result.outcome = Outcome::RoundOff;
                result.message = format!(
                    "the trajectory meets the spec only up to round-off (robustness {rho:e}), and none meets it with a margin of {ROUND_OFF_MARGIN:e}"
                );
            } else {
                result.outcome = Outcome::CheckFailed;
                result.message = format!("internal error: the synthesised trajectory violates the spec (robustness {rho:.6}); please report this with the spec");
            }
        }
    }
    result
}

/// The first (step, state, value) of `states` outside the model's declared
/// state bounds.
pub fn outside_bounds(model: &crate::check::Model, states: &[Vec<f64>]) -> Option<(usize, usize, f64)> {
    states.iter().enumerate().find_map(|(k, x)| {
        x.iter().zip(&model.state_bounds).position(|(v, (lo, hi))| !(lo..=hi).contains(&v)).map(|i| (k, i, x[i]))
    })
}

/// The MILP of the whole formula over the whole horizon from `start`.
pub fn monolithic_encoding(plant: &Plant<'_>, spec: &Spec, start: &[f64], objective: Objective) -> Encoding {
    encode::encode(plant, &[&spec.formula], 0, spec.length as usize, start, objective, 0.0)
}

/// Which MILP a front end writes for another solver (`stlc compile --emit
/// lp`, `Spec.milp()`).
#[derive(Debug, Clone, Copy)]
pub enum MilpOf<'a> {
    /// The monolithic one, of the whole horizon.
    Monolithic,
    /// That of segment `number` (1-based) of a complete split.
    Segment {
        /// The split.
        split: &'a CompleteSplit,
        /// The segment, 1-based as reports number them.
        number: usize,
    },
}

/// Why a MILP cannot be written; [`MilpError::diagnostic`] words it with the
/// front end's option names.
#[derive(Debug, Clone)]
pub enum MilpError {
    /// A start state of the wrong length.
    StartLength {
        /// Values given.
        given: usize,
    },
    /// A segment number the split does not have.
    NoSegment {
        /// The number given.
        number: usize,
        /// The split's segments.
        segments: usize,
    },
    /// The spec or model refuses it (limits, a plant that is not one).
    Refused(Diagnostic),
}

impl MilpError {
    /// The error as a diagnostic; `start` and `segment` name the options as
    /// the front end takes them (`--start`, `start =`).
    pub fn diagnostic(self, plant: &Plant<'_>, start: &str, segment: &str) -> Diagnostic {
        use crate::diagnostics::codes;
        match self {
            MilpError::StartLength { given } => {
                let sys = plant.model;
                Diagnostic::unlocated(codes::USAGE, format!("{start} has {given} values; model `{}` has {} states ({})", sys.name, sys.states.len(), sys.states.join(", ")))
            }
            MilpError::NoSegment { number, segments } => Diagnostic::unlocated(codes::USAGE, format!("{segment} {number}: the split has segments 1..{segments}")),
            MilpError::Refused(d) => d,
        }
    }
}

/// The MILP `which` names, from `start` (default: the model's `init`),
/// checked against `limits` before it is built.
pub fn milp_of(plant: &Plant<'_>, spec: &Spec, which: MilpOf<'_>, start: Option<&[f64]>, objective: Objective, limits: &Limits) -> Result<Encoding, MilpError> {
    let start = match start {
        Some(s) if s.len() != plant.states() => return Err(MilpError::StartLength { given: s.len() }),
        Some(s) => s,
        None => plant.init,
    };
    match which {
        MilpOf::Monolithic => {
            preflight(plant, spec, Method::Monolithic, limits).map_err(MilpError::Refused)?;
            Ok(monolithic_encoding(plant, spec, start, objective))
        }
        MilpOf::Segment { split, number } => {
            if number == 0 || number > split.segments.len() {
                return Err(MilpError::NoSegment { number, segments: split.segments.len() });
            }
            preflight(plant, spec, Method::Modular(split), limits).map_err(MilpError::Refused)?;
            Ok(segment_encoding(plant, split, number - 1, start, objective))
        }
    }
}

/// The MILP of segment `z` (0-based) of a complete split from `start`, with the
/// segment's target pieces: what modular synthesis solves first in that segment.
pub fn segment_encoding(plant: &Plant<'_>, split: &CompleteSplit, z: usize, start: &[f64], objective: Objective) -> Encoding {
    let seg = &split.segments[z];
    let mut formulas = vec![split.segment_formula(z)];
    formulas.extend(seg.targets.iter().flatten().map(|p| p.formula.clone()));
    let refs: Vec<&Formula> = formulas.iter().collect();
    encode::encode(plant, &refs, seg.start as usize, seg.end as usize, start, objective, 0.0)
}

/// [`segment_encoding`] with the start state free within the interval bounds of
/// the states reachable at the segment's start from the model's initial state:
/// the segment's MILP before the segments ahead of it have fixed its start.
pub fn segment_encoding_from_reachable(plant: &Plant<'_>, split: &CompleteSplit, z: usize, objective: Objective) -> Encoding {
    let seg = &split.segments[z];
    let init: Vec<(f64, f64)> = plant.init.iter().map(|v| (*v, *v)).collect();
    let reachable = encode::reachable_box(plant, &init, seg.start as usize);
    let mut formulas = vec![split.segment_formula(z)];
    formulas.extend(seg.targets.iter().flatten().map(|p| p.formula.clone()));
    let refs: Vec<&Formula> = formulas.iter().collect();
    encode::encode_from_box(plant, &refs, seg.start as usize, seg.end as usize, &reachable[seg.start as usize], objective, 0.0)
}

fn failure(run: &Run<'_>, outcome: Outcome, message: String, segment: Option<usize>) -> Synthesis {
    Synthesis {
        mode: run.mode,
        outcome,
        message,
        trajectory: None,
        robustness: None,
        objective: None,
        solve_seconds: 0.0,
        problems: Vec::new(),
        backend: run.options.backend,
        failed_segment: segment,
        unmet_target: None,
    }
}

fn hint(backend: Backend) -> &'static str {
    if backend == Backend::Microlp {
        "; the embedded solver (microlp) is slow on large MILPs: a build with `--features highs` solves them far faster"
    } else {
        ""
    }
}

/// How the last MILP's infeasibility is known. microlp has been seen to call
/// feasible MILPs infeasible (specs/thermal_zone.stl, segment 3 from T = 20,
/// which HiGHS solves): say so where it matters; a refutation is a proof.
fn infeasible_hint(run: &Run<'_>) -> &'static str {
    if run.problems.last().is_some_and(|p| p.refuted) {
        " (proven by bound propagation and probing, before branching)"
    } else if run.options.backend == Backend::Microlp {
        " (infeasibility as reported by microlp, which can be wrong: a build with `--features highs` confirms it)"
    } else {
        ""
    }
}

fn monolithic(run: &mut Run<'_>, warm: Option<&[Vec<f64>]>) -> Synthesis {
    let (spec, sys) = (run.spec, run.plant.model);
    let x0 = run.plant.init.to_vec();
    (run.progress)(Progress { segment: 1, segments: 1, label: "monolithic".into() });
    match run.attempt(&[&spec.formula], &[], 0, spec.length as usize, &x0, "monolithic".into(), warm, Search::Full) {
        Attempt::Solved { states, inputs } => success(run, Trajectory { segment: vec![0; states.len()], states, inputs }),
        Attempt::Infeasible => failure(
            run,
            Outcome::Infeasible,
            format!("no trajectory of model `{}` satisfies spec `{}` from its initial state{}", sys.name, spec.name, infeasible_hint(run)),
            None,
        ),
        Attempt::Timeout => failure(run, Outcome::Timeout, format!("the solver found no solution within {} s{}", run.options.time_limit, hint(run.options.backend)), None),
        Attempt::Error(e) => failure(run, Outcome::Error, format!("solver error: {e}"), None),
    }
}

fn success(run: &Run<'_>, trajectory: Trajectory) -> Synthesis {
    Synthesis { outcome: Outcome::Satisfied, message: "satisfied".into(), trajectory: Some(trajectory), ..failure(run, Outcome::Satisfied, String::new(), None) }
}

enum Step {
    Solved(Vec<Vec<f64>>, Vec<Vec<f64>>),
    Failed { timed_out: bool },
    Error(String),
}

/// Solve segment `z` from `x0` (with the next segment too when `joint`), trying the
/// open targets' pieces first (as many of them as it can, when several are open). The returned states and inputs may run past the
/// segment (joint solves); the caller keeps the segment's own steps.
fn step(run: &mut Run<'_>, split: &CompleteSplit, z: usize, x0: &[f64], met: &[Option<usize>], joint: bool) -> Step {
    let segments = split.segments.len();
    let open = |zz: usize| -> Vec<Formula> {
        (0..met.len()).filter(|t| met[*t].is_none()).filter_map(|t| split.segments[zz].targets[t].as_ref().map(|p| p.formula.clone())).collect()
    };
    // What the open untils ask of segment zz: φ throughout (the pending
    // pieces), but for those whose witness piece segment `tried` is held to.
    let pending = |zz: usize, tried: Option<usize>| -> Vec<Formula> {
        (0..met.len())
            .filter(|t| met[*t].is_none() && tried.is_none_or(|s| split.segments[s].targets[*t].is_none()))
            .filter_map(|t| split.segments[zz].pending[t].as_ref().map(|p| p.formula.clone()))
            .collect()
    };
    // A target piece, or where it is not met the pending piece: the hard
    // constraint of a segment that tries its open targets softly.
    let either = |zz: usize| -> Vec<Formula> {
        (0..met.len())
            .filter(|t| met[*t].is_none())
            .filter_map(|t| match (&split.segments[zz].targets[t], &split.segments[zz].pending[t]) {
                (Some(w), Some(p)) => Some(Formula::or(vec![w.formula.clone(), p.formula.clone()], p.formula.span)),
                _ => None,
            })
            .collect()
    };
    let alone = split.segment_formula(z);
    let here = Formula::and([vec![alone.clone()], pending(z, None)].concat(), alone.span);
    let trying = Formula::and([vec![alone.clone()], pending(z, Some(z))].concat(), alone.span);
    let t0 = split.segments[z].start as usize;
    // (hard formulas, soft ones, end, label)
    let mut attempts: Vec<(Vec<Formula>, Vec<Formula>, usize, String)> = Vec::new();
    if joint && z + 1 < segments {
        let next = split.segment_formula(z + 1);
        let t2 = split.segments[z + 1].end as usize;
        if !open(z).is_empty() {
            // Segment z meets its targets; the next one holds no pending piece
            // of those, and the pending pieces of the others.
            attempts.push(([vec![trying.clone(), next.clone()], open(z), pending(z + 1, Some(z))].concat(), Vec::new(), t2, format!("segments {}+{} with target", z + 1, z + 2)));
        }
        // When the next segment is the last one, it is the last chance for open targets.
        let last_chance = if z + 2 == segments { open(z + 1) } else { Vec::new() };
        let next_pending = if z + 2 == segments { pending(z + 1, Some(z + 1)) } else { pending(z + 1, None) };
        attempts.push(([vec![here, next], last_chance, next_pending].concat(), Vec::new(), t2, format!("segments {}+{}", z + 1, z + 2)));
    } else {
        let t1 = split.segments[z].end as usize;
        let targets = open(z);
        if targets.len() > 1 && z + 1 < segments {
            // Several open targets: as many as the segment can meet, in one MILP
            // (all or none would leave every target to a later, coarser split).
            // The last segment is their last chance: there all must be met.
            attempts.push(([vec![trying.clone()], either(z)].concat(), targets, t1, format!("segment {} with targets", z + 1)));
        } else if !targets.is_empty() {
            attempts.push(([vec![trying.clone()], targets].concat(), Vec::new(), t1, format!("segment {} with target", z + 1)));
        }
        attempts.push((vec![here], Vec::new(), t1, format!("segment {}", z + 1)));
    }
    let mut timed_out = false;
    for (formulas, soft, end, label) in attempts {
        (run.progress)(Progress { segment: z + 1, segments, label: label.clone() });
        let refs: Vec<&Formula> = formulas.iter().collect();
        let soft_refs: Vec<&Formula> = soft.iter().collect();
        let any_soft = !soft.is_empty();
        // Segments are small MILPs (two segments at most).
        match run.attempt(&refs, &soft_refs, t0, end, x0, label, None, Search::Light) {
            Attempt::Solved { states, inputs } => return Step::Solved(states, inputs),
            // With soft targets, infeasible means the segment alone is.
            Attempt::Infeasible if any_soft => return Step::Failed { timed_out },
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
fn modular(run: &mut Run<'_>, split: &CompleteSplit, backtrack: bool) -> Synthesis {
    let mut states = vec![run.plant.init.to_vec()];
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
        // `states` starts with the initial state and only ever grows past it.
        let x0 = states[states.len() - 1].clone();
        match step(run, split, z, &x0, &met, joint) {
            Step::Solved(seg_states, seg_inputs) => {
                let steps = t1 - t0;
                states.extend(seg_states.into_iter().skip(1).take(steps));
                inputs.extend(seg_inputs.into_iter().take(steps));
                segment_of.extend(std::iter::repeat_n(z, steps));
                // The state that starts the next segment, without round-off: a state
                // that ended on a region's bound (20 − 4e-15 for 20) would otherwise
                // make the next segment infeasible. The step it introduces into the
                // dynamics is below 1e-12.
                if let Some(last) = states.last_mut() {
                    last.iter_mut().for_each(|v| *v = encode::to_grid(*v));
                }
                for (t, m) in met.iter_mut().enumerate() {
                    if m.is_none() {
                        if let Some(p) = &seg.targets[t] {
                            if semantics::robustness(&p.formula, &states, 0) >= -SOLVER_TOLERANCE {
                                *m = Some(z);
                            }
                        }
                    }
                }
                z += 1;
                joint = false;
            }
            Step::Error(e) => return failure(run, Outcome::Error, format!("solver error in segment {}: {e}", z + 1), Some(z + 1)),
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
                    format!("no solution of segments {} and {} together from there either{}", z + 1, z + 2, infeasible_hint(run))
                } else {
                    format!("its formula has no solution from there{}", infeasible_hint(run))
                };
                let outcome = if timed_out { Outcome::Timeout } else { Outcome::Infeasible };
                return failure(run, outcome, format!("segment {} of {segments} (steps {t0}..{t1}) failed from state ({}): {why}", z + 1, fmt_state(&x0)), Some(z + 1));
            }
        }
    }
    let trajectory = Trajectory { states, inputs, segment: segment_of };
    if met.iter().all(Option::is_some) {
        success(run, trajectory)
    } else {
        let mut r = failure(run, Outcome::TargetNotMet, "every segment was solved, but no segment met the target: the split is too conservative here (try other split points or τ, or the monolithic mode)".into(), None);
        r.unmet_target = met.iter().position(Option::is_none).map(|t| split.target_conjuncts[t]);
        r.trajectory = Some(trajectory);
        r
    }
}
