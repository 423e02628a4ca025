//! The fleet report of `stlc monitor` over many logs: a text table for people,
//! CSV and JSON for tools (formats in `docs/cli.md`).

use std::fmt::Write as _;

use super::report::{log_time, number};
use crate::monitor::fleet::{FleetReport, LogResult, Status};

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Satisfied => "satisfied",
        Status::Violated => "violated",
        Status::Undecided => "undecided",
        Status::Unreadable => "unreadable",
    }
}

/// Where a log first fails, in steps and (timestamped logs) in its own time.
fn violation(r: &LogResult) -> String {
    match (r.first_violation, r.first_violation_time, &r.conjunct) {
        (Some(k), Some(t), Some(c)) => format!("step {k} (t = {}): {c}", log_time(t, r.clock.unwrap_or_default())),
        (Some(k), None, Some(c)) => format!("step {k}: {c}"),
        (None, _, Some(c)) => c.clone(),
        _ => String::new(),
    }
}

/// The table people read.
pub fn fleet_text(f: &FleetReport) -> String {
    let s = &f.summary;
    let mut out = String::new();
    let logs = if s.logs == 1 { "log" } else { "logs" };
    let _ = writeln!(out, "spec {} on {} {logs}: {} satisfied, {} violated, {} undecided, {} unreadable", f.spec, s.logs, s.satisfied, s.violated, s.undecided, s.unreadable);
    let robustness = |r: &LogResult| {
        if r.status == Status::Unreadable {
            String::new()
        } else {
            number(r.robustness)
        }
    };
    let width = f.logs.iter().map(|r| r.log.chars().count()).max().unwrap_or(0).max(3);
    let rwidth = f.logs.iter().map(|r| robustness(r).len()).max().unwrap_or(0).max(10);
    let _ = writeln!(out, "  {:<width$}  {:<10}  {:>rwidth$}  {:>7}  first violation", "log", "verdict", "robustness", "samples");
    for r in &f.logs {
        let robustness = robustness(r);
        let mut last = match &r.error {
            Some(e) => e.clone(),
            None => violation(r),
        };
        if let Some(g) = &r.gap {
            let topic = g.topic.as_ref().map_or(String::new(), |t| format!(" in {t}"));
            let _ = write!(last, "{}gap of {:.1} steps{topic} after t = {}: monitored up to there", if last.is_empty() { "" } else { "; " }, g.steps, log_time(g.from, r.clock.unwrap_or_default()));
        }
        let _ = writeln!(out, "  {:<width$}  {:<10}  {:>rwidth$}  {:>7}  {}", r.log, status_word(r.status), robustness, r.samples, last);
    }
    out
}

/// One CSV field, quoted when it must be (RFC 4180).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns of the fleet table, one row per log (the CSV report's, and
/// the table Python's `monitor_fleet` returns).
pub const COLUMNS: [&str; 11] = ["log", "verdict", "robustness", "first_violation", "first_violation_time", "conjunct", "samples", "rows", "gap_from", "gap_to", "error"];

/// One row per log, for spreadsheets and scripts.
pub fn fleet_csv(f: &FleetReport) -> String {
    let mut out = COLUMNS.join(",") + "\n";
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in &f.logs {
        let row = [
            field(&r.log),
            status_word(r.status).to_string(),
            opt(r.robustness.map(|v| number(Some(v)))),
            opt(r.first_violation.map(|k| k.to_string())),
            opt(r.first_violation_time.map(|t| t.to_string())),
            field(r.conjunct.as_deref().unwrap_or_default()),
            r.samples.to_string(),
            r.rows.to_string(),
            opt(r.gap.as_ref().map(|g| g.from.to_string())),
            opt(r.gap.as_ref().map(|g| g.to.to_string())),
            field(r.error.as_deref().unwrap_or_default()),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The whole report, summary first.
pub fn fleet_json(f: &FleetReport) -> String {
    serde_json::to_string_pretty(f).unwrap_or_default() + "\n"
}
