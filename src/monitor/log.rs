//! One log through the monitor: rows from a reader of any format, put on the
//! step grid when they are timestamped, pushed into a [`Session`]; the report
//! gives verdicts in steps and, with a grid, in the log's own time.

use std::ops::ControlFlow;

use super::report::{Report, Session};
use super::resample::{Aligner, Alignment, Grid};
use super::source::{Read, Row, TraceError};
use super::stream::Step;

/// A monitored log: its report, and (for `Tail::Truncate`) the steps the end of
/// the log left open, with their windows cut there.
pub struct Monitored {
    /// The report.
    pub report: Report,
    /// The steps after the last decided one, under `Tail::Truncate`.
    pub tail: Vec<Step>,
}

/// Monitor the rows `read` hands over (it calls its argument once per row, as
/// [`super::source::read_text`] and the columnar readers do). With a `grid`
/// the rows are timestamped samples aligned to it; without one, row k is step
/// k. `on_step` sees every step of the spec as soon as it is decided, with its
/// log time on a grid.
pub fn monitor_log(
    mut session: Session,
    grid: Option<Grid>,
    read: impl FnOnce(&mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<Read, TraceError>,
    on_step: &mut dyn FnMut(Step, Option<f64>),
) -> Result<Monitored, TraceError> {
    let Some(grid) = grid else {
        read(&mut |row| {
            if let Some(s) = session.push(row.values) {
                on_step(s, None);
            }
            ControlFlow::Continue(())
        })?;
        return Ok(Monitored { tail: session.tail_steps(), report: session.finish() });
    };
    let mut aligner = Aligner::new(grid);
    let mut failed: Option<TraceError> = None;
    let mut t0 = 0.0;
    let mut push = |k: usize, t: f64, x: &[f64]| {
        if k == 0 {
            t0 = t;
        }
        // The step decided lags the sample by the formula's windows.
        if let Some(s) = session.push(x) {
            on_step(s, Some(t0 + s.step as f64 * grid.dt));
        }
    };
    let read = read(&mut |row| match aligner.push(row, &mut push) {
        Ok(flow) => flow,
        Err(e) => {
            failed = Some(e);
            ControlFlow::Break(())
        }
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    let alignment = aligner.finish(&mut push).map(|a| Alignment { clock: read.clock, ..a });
    let tail = session.tail_steps();
    let mut report = session.finish();
    report.time = alignment;
    Ok(Monitored { report, tail })
}
