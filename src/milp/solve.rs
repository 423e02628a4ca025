//! Solving a [`Model`] in-process through good_lp, with one interface for both
//! backends: microlp (always built) and HiGHS (cargo feature `highs`).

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
}

/// Solve `m` (minimise) with `backend`, stopping after `time_limit` seconds.
pub fn solve(m: &Model, backend: Backend, time_limit: f64) -> Outcome {
    solve_from(m, backend, time_limit, None)
}

/// [`solve`], handing the solver `start` (a value for every variable) as its
/// first incumbent. HiGHS checks the start against the model and keeps it only
/// if it is feasible; microlp takes no start and solves as without one.
pub fn solve_from(m: &Model, backend: Backend, time_limit: f64, start: Option<&[f64]>) -> Outcome {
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
    let unsolved = problem.minimise(objective);
    let result: Result<(SolutionStatus, Vec<f64>), ResolutionError> = match backend {
        Backend::Microlp => unsolved
            .using(good_lp::solvers::microlp::microlp)
            .with_all(constraints)
            .with_time_limit(time_limit)
            .solve()
            .map(|s| (s.status(), vars.iter().map(|v| s.value(*v)).collect())),
        Backend::Highs => solve_highs(unsolved, constraints, time_limit, &vars),
    };
    let seconds = started.elapsed().as_secs_f64();
    match result {
        Ok((status, values)) => Outcome {
            // GapLimit: optimal within the solver's default relative gap (1e-4 for HiGHS).
            status: if matches!(status, SolutionStatus::Optimal | SolutionStatus::GapLimit) { Status::Optimal } else { Status::Feasible },
            values: Some(values),
            seconds,
            backend,
            message: None,
        },
        Err(ResolutionError::Infeasible) => Outcome { status: Status::Infeasible, values: None, seconds, backend, message: None },
        Err(ResolutionError::Other(msg)) if msg.contains("Time limit") => Outcome { status: Status::Timeout, values: None, seconds, backend, message: None },
        Err(e) => {
            // Running out of time shows up as several error kinds across backends.
            let timed_out = seconds >= time_limit * 0.99;
            Outcome { status: if timed_out { Status::Timeout } else { Status::Error }, values: None, seconds, backend, message: Some(e.to_string()) }
        }
    }
}

#[cfg(feature = "highs")]
fn solve_highs(
    unsolved: good_lp::variable::UnsolvedProblem,
    constraints: Vec<good_lp::Constraint>,
    time_limit: f64,
    vars: &[good_lp::Variable],
) -> Result<(SolutionStatus, Vec<f64>), ResolutionError> {
    let s = unsolved
        .using(good_lp::solvers::highs::highs)
        .with_all(constraints)
        .set_option("output_flag", false)
        .set_option("threads", 1)
        .with_time_limit(time_limit)
        .solve()?;
    Ok((s.status(), vars.iter().map(|v| s.value(*v)).collect()))
}

#[cfg(not(feature = "highs"))]
fn solve_highs(
    _: good_lp::variable::UnsolvedProblem,
    _: Vec<good_lp::Constraint>,
    _: f64,
    _: &[good_lp::Variable],
) -> Result<(SolutionStatus, Vec<f64>), ResolutionError> {
    Err(ResolutionError::Str("this stlc was built without HiGHS: rebuild with `cargo build --release --features highs`".into()))
}
