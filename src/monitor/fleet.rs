//! Many logs against one spec: a row per log (verdict, robustness at step 0,
//! the first violation in steps and log time, samples), a summary, and the
//! parallel map that runs the logs on several threads. Reading the logs is the
//! caller's: a job is any function from a log's index to its outcome.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::Serialize;

use super::report::{Report, Verdict};
use super::align::Gap;
use crate::logs::Clock;
use crate::diagnostics::Diagnostic;

/// What became of one log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The spec holds at step 0.
    Satisfied,
    /// The spec does not hold.
    Violated,
    /// The log ends (or has a gap) before the spec's windows do.
    Undecided,
    /// The log could not be read: missing, truncated, a bad value.
    Unreadable,
}

/// One row of a fleet report.
#[derive(Debug, Clone, Serialize)]
pub struct LogResult {
    /// The log, as named in reports.
    pub log: String,
    /// Its verdict, or why there is none.
    pub status: Status,
    /// Robustness at step 0 (`None` when undecided or unreadable).
    pub robustness: Option<f64>,
    /// The violated conjunct named first (see [`Report::first_violation`]).
    pub conjunct: Option<String>,
    /// The step at which it fails, when known.
    pub first_violation: Option<usize>,
    /// That step in the log's time, for timestamped logs.
    pub first_violation_time: Option<f64>,
    /// What the log's times count, for timestamped logs.
    pub clock: Option<Clock>,
    /// Steps monitored.
    pub samples: usize,
    /// Rows of the log read (with a time column, they differ from steps).
    pub rows: usize,
    /// A gap that cut the log short.
    pub gap: Option<Gap>,
    /// For an unreadable log: the error's code and message.
    pub error: Option<String>,
}

impl LogResult {
    /// The row for a log that was monitored.
    pub fn monitored(log: String, r: &Report) -> LogResult {
        let status = match r.verdict {
            Verdict::Satisfied => Status::Satisfied,
            Verdict::Violated => Status::Violated,
            Verdict::Undecided => Status::Undecided,
        };
        let first = r.first_violation();
        let step = first.and_then(|(_, k)| k);
        LogResult {
            log,
            status,
            robustness: r.robustness,
            conjunct: first.map(|(i, _)| r.conjuncts[i].formula.clone()),
            first_violation: step,
            first_violation_time: step.and_then(|k| r.time_of(k)),
            clock: r.time.as_ref().map(|a| a.clock),
            samples: r.samples,
            rows: r.time.as_ref().map_or(r.samples, |a| a.rows),
            gap: r.time.as_ref().and_then(|a| a.gap.clone()),
            error: None,
        }
    }

    /// The row for a log that could not be read.
    pub fn unreadable(log: String, d: &Diagnostic) -> LogResult {
        LogResult {
            log,
            status: Status::Unreadable,
            robustness: None,
            conjunct: None,
            first_violation: None,
            first_violation_time: None,
            clock: None,
            samples: 0,
            rows: 0,
            gap: None,
            error: Some(format!("{}: {}", d.code.0, d.message)),
        }
    }
}

/// How many logs ended how.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Summary {
    /// Logs in the fleet.
    pub logs: usize,
    /// Logs that satisfy the spec.
    pub satisfied: usize,
    /// Logs that violate it.
    pub violated: usize,
    /// Logs too short (or gapped) to decide.
    pub undecided: usize,
    /// Logs that could not be read.
    pub unreadable: usize,
}

impl Summary {
    /// The counts of `results`.
    pub fn of(results: &[LogResult]) -> Summary {
        let count = |s: Status| results.iter().filter(|r| r.status == s).count();
        Summary { logs: results.len(), satisfied: count(Status::Satisfied), violated: count(Status::Violated), undecided: count(Status::Undecided), unreadable: count(Status::Unreadable) }
    }
}

/// A fleet's report: one row per log, in the order the logs were given.
#[derive(Debug, Clone, Serialize)]
pub struct FleetReport {
    /// The spec's name.
    pub spec: String,
    /// The counts.
    pub summary: Summary,
    /// One per log.
    pub logs: Vec<LogResult>,
}

impl FleetReport {
    /// The report of `logs` for `spec`.
    pub fn new(spec: &str, logs: Vec<LogResult>) -> FleetReport {
        FleetReport { spec: spec.to_string(), summary: Summary::of(&logs), logs }
    }
}

/// The stack of each worker thread.
const THREAD_STACK: usize = 256 * 1024 * 1024;

/// `job(i)` for every i in 0..n on `jobs` threads (at least one), results in
/// index order; `done` is called after each (for a progress bar). Threads take
/// the next index as they finish, so a few long logs do not idle the others.
pub fn parallel_map<T: Send>(jobs: usize, n: usize, job: impl Fn(usize) -> T + Sync, done: impl Fn() + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    let work = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= n {
            break;
        }
        let r = job(i);
        results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(r);
        done();
    };
    std::thread::scope(|scope| {
        for _ in 1..jobs.clamp(1, n.max(1)) {
            // The stack the command's own thread has: recursion over a formula is
            // bounded by the checker's limits, generously in debug builds.
            if std::thread::Builder::new().stack_size(THREAD_STACK).spawn_scoped(scope, work).is_err() {
                break;
            }
        }
        // This thread works too, so the map finishes even if no thread starts.
        work();
    });
    // Every index below n was taken by exactly one thread, which stored its result.
    results.into_inner().unwrap_or_else(|p| p.into_inner()).into_iter().flatten().collect()
}
