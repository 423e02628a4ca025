//! Solving a [`Model`] in-process, with one interface for both backends: microlp
//! (always built, through good_lp) and HiGHS (cargo feature `highs`, through the
//! `highs` crate directly, for its MIP start and its gap at the time limit).

use std::time::Instant;

use good_lp::{variable, Expression, ProblemVariables, ResolutionError, Solution, SolutionStatus, SolverModel, WithTimeLimit};

use super::{Model, Sense};

/// An in-process MILP solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// microlp: embedded, pure Rust, the default.
    Microlp,
    /// HiGHS: built with the `highs` feature.
    Highs,
}

impl Backend {
    /// Both, in the order the front ends list them.
    pub const ALL: [Backend; 2] = [Backend::Highs, Backend::Microlp];

    /// HiGHS when this build has it, microlp otherwise.
    pub fn best_available() -> Backend {
        if cfg!(feature = "highs") {
            Backend::Highs
        } else {
            Backend::Microlp
        }
    }

    /// Compiled into this build.
    pub fn is_available(self) -> bool {
        match self {
            Backend::Microlp => true,
            Backend::Highs => cfg!(feature = "highs"),
        }
    }

    /// `microlp` or `highs`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Microlp => "microlp",
            Backend::Highs => "highs",
        }
    }

    /// The solver a run uses: `wanted`, else the best this build has; an
    /// error for one this build lacks.
    pub fn choose(wanted: Option<Backend>) -> Result<Backend, crate::diagnostics::Diagnostic> {
        let b = wanted.unwrap_or_else(Backend::best_available);
        if !b.is_available() {
            let d = crate::diagnostics::Diagnostic::unlocated(crate::diagnostics::codes::SOLVER, "this stlc was built without HiGHS");
            return Err(d.help("rebuild it with the `highs` feature (needs cmake and libclang), or choose the microlp solver"));
        }
        Ok(b)
    }
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Backend, String> {
        Backend::ALL.into_iter().find(|b| b.name() == s).ok_or_else(|| format!("`{s}` is not a solver: microlp or highs"))
    }
}

/// How much a solver searches besides branching and cuts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Search {
    /// The solver's defaults: what a large MILP needs to find a good solution at all.
    Full,
    /// For small MILPs (a modular segment is two segments at most): no sub-MIP
    /// heuristics (RINS, RENS), no restart after the root, and pseudo-costs
    /// trusted from the first branching on instead of strong branching. On the
    /// segment MILPs of the tiled L = 720 mission this takes 0.39× the time with
    /// the same optima; on a large MILP it can leave HiGHS without any solution by
    /// its time limit, hence not the default. HiGHS only (microlp has none of these).
    Light,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Proven optimal.
    Optimal,
    /// A feasible solution, not proven optimal within the time limit.
    Feasible,
    /// Proven infeasible.
    Infeasible,
    /// The time limit passed before any feasible solution was found.
    Timeout,
    /// The solver failed for another reason.
    Error,
}

/// What a solve returned.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it ended.
    pub status: Status,
    /// Variable values, when a solution was found.
    pub values: Option<Vec<f64>>,
    /// Wall time of the solve.
    pub seconds: f64,
    /// The solver used.
    pub backend: Backend,
    /// The solver's message, for `Status::Error`.
    pub message: Option<String>,
    /// The relative gap between the solution and the proven bound, when a solve
    /// stopped at the time limit with a solution (HiGHS reports it; microlp does not).
    pub gap: Option<f64>,
}

/// Solve `m` (minimise) with `backend`, stopping after `time_limit` seconds.
pub fn solve(m: &Model, backend: Backend, time_limit: f64) -> Outcome {
    solve_from(m, backend, time_limit, None, Search::Full)
}

/// [`solve`], handing the solver `start` (a value for every variable) as its
/// first incumbent. Both solvers check the start against the model and keep it
/// only if it is feasible.
pub fn solve_from(m: &Model, backend: Backend, time_limit: f64, start: Option<&[f64]>, search: Search) -> Outcome {
    let started = Instant::now();
    let mut out = match backend {
        Backend::Highs => solve_highs(m, time_limit, start, search),
        Backend::Microlp => solve_microlp(m, time_limit, start),
    };
    out.seconds = started.elapsed().as_secs_f64();
    out
}

fn solve_microlp(m: &Model, time_limit: f64, start: Option<&[f64]>) -> Outcome {
    let started = Instant::now();
    let mut problem = ProblemVariables::new();
    let vars: Vec<good_lp::Variable> = m
        .vars
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut def = variable().min(v.lo).max(v.hi);
            if v.integer {
                def = def.integer();
            }
            if let Some(value) = start.and_then(|s| s.get(i)) {
                def = def.initial(*value);
            }
            problem.add(def)
        })
        .collect();
    let expr = |terms: &[(usize, f64)]| -> Expression { terms.iter().map(|(v, c)| *c * vars[*v]).sum() };
    let objective = expr(&m.objective);
    let constraints: Vec<good_lp::Constraint> = m
        .rows
        .iter()
        .map(|r| {
            let lhs = expr(&r.terms);
            match r.sense {
                Sense::Le => lhs.leq(r.rhs),
                Sense::Ge => lhs.geq(r.rhs),
                Sense::Eq => lhs.eq(r.rhs),
            }
        })
        .collect();
    let result: Result<(SolutionStatus, Vec<f64>), ResolutionError> = problem
        .minimise(objective)
        .using(good_lp::solvers::microlp::microlp)
        .with_all(constraints)
        .with_time_limit(time_limit)
        .solve()
        .map(|s| (s.status(), vars.iter().map(|v| s.value(*v)).collect()));
    let seconds = started.elapsed().as_secs_f64();
    let ended = |status, values, message| Outcome { status, values, seconds, backend: Backend::Microlp, message, gap: None };
    match result {
        Ok((status, values)) => ended(if matches!(status, SolutionStatus::Optimal | SolutionStatus::GapLimit) { Status::Optimal } else { Status::Feasible }, Some(values), None),
        Err(ResolutionError::Infeasible) => ended(Status::Infeasible, None, None),
        Err(ResolutionError::Other(msg)) if msg.contains("Time limit") => ended(Status::Timeout, None, None),
        Err(e) => {
            // Running out of time shows up as several error kinds.
            let timed_out = seconds >= time_limit * 0.99;
            ended(if timed_out { Status::Timeout } else { Status::Error }, None, Some(e.to_string()))
        }
    }
}

#[cfg(feature = "highs")]
fn solve_highs(m: &Model, time_limit: f64, start: Option<&[f64]>, search: Search) -> Outcome {
    use highs::{HighsModelStatus as H, HighsSolutionStatus, RowProblem, Sense as Direction};
    let fail = |status, message: String| Outcome { status, values: None, seconds: 0.0, backend: Backend::Highs, message: Some(message), gap: None };
    let mut cost = vec![0.0; m.vars.len()];
    for (v, c) in &m.objective {
        cost[*v] += c;
    }
    let mut problem = RowProblem::default();
    let cols: Vec<highs::Col> = m.vars.iter().zip(&cost).map(|(v, c)| problem.add_column_with_integrality(*c, v.lo..=v.hi, v.integer)).collect();
    for r in &m.rows {
        let terms = r.terms.iter().map(|(v, c)| (cols[*v], *c));
        match r.sense {
            Sense::Le => problem.add_row(..=r.rhs, terms),
            Sense::Ge => problem.add_row(r.rhs.., terms),
            Sense::Eq => problem.add_row(r.rhs..=r.rhs, terms),
        };
    }
    let mut model = match problem.try_optimise(Direction::Minimise) {
        Ok(model) => model,
        Err(e) => return fail(Status::Error, format!("HiGHS could not load the model: {e:?}")),
    };
    // Quiet, one thread (the machines this runs on have few cores and the
    // benchmarks compare single solves), and the caller's time limit.
    let mut options = model.try_set_option("output_flag", false).and(model.try_set_option("threads", 1)).and(model.try_set_option("time_limit", time_limit));
    if search == Search::Light {
        options = options
            .and(model.try_set_option("mip_heuristic_run_rins", false))
            .and(model.try_set_option("mip_heuristic_run_rens", false))
            .and(model.try_set_option("mip_allow_restart", false))
            .and(model.try_set_option("mip_pscost_minreliable", 0));
    }
    if let Err(e) = options {
        return fail(Status::Error, format!("HiGHS refused an option: {e:?}"));
    }
    if let Some(start) = start.filter(|s| s.len() == m.vars.len()) {
        if let Err(e) = model.try_set_solution(Some(start), None, None, None) {
            return fail(Status::Error, format!("HiGHS refused the start: {e:?}"));
        }
    }
    let solved = match model.try_solve() {
        Ok(solved) => solved,
        Err(e) => return fail(Status::Error, format!("HiGHS error while solving: {e:?}")),
    };
    let has_solution = solved.primal_solution_status() == HighsSolutionStatus::Feasible;
    let values = has_solution.then(|| solved.get_solution().columns().to_vec());
    let ended = |status, values, gap| Outcome { status, values, seconds: 0.0, backend: Backend::Highs, message: None, gap };
    match solved.status() {
        // Optimal within HiGHS' relative gap tolerance (1e-4).
        H::Optimal | H::ObjectiveBound | H::ObjectiveTarget if has_solution => ended(Status::Optimal, values, None),
        H::Infeasible | H::UnboundedOrInfeasible => ended(Status::Infeasible, None, None),
        H::ReachedTimeLimit | H::ReachedInterrupt | H::ReachedIterationLimit | H::ReachedSolutionLimit | H::ReachedMemoryLimit => {
            if has_solution {
                ended(Status::Feasible, values, Some(solved.mip_gap()).filter(|g| g.is_finite()))
            } else {
                ended(Status::Timeout, None, None)
            }
        }
        other => fail(Status::Error, format!("HiGHS ended with status {other:?}")),
    }
}

#[cfg(not(feature = "highs"))]
fn solve_highs(_: &Model, _: f64, _: Option<&[f64]>, _: Search) -> Outcome {
    Outcome {
        status: Status::Error,
        values: None,
        seconds: 0.0,
        backend: Backend::Highs,
        message: Some("this stlc was built without HiGHS: rebuild with `cargo build --release --features highs`".into()),
        gap: None,
    }
}
