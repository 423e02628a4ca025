//! One log through the monitor: samples from a reader of any format, put on
//! the step grid when they are timestamped, pushed into a [`Session`]; the report
//! gives verdicts in steps and, with a grid, in the log's own time.

use std::ops::ControlFlow;

use super::align::{Aligner, Alignment, Grid};
use super::report::{Report, Session};
use super::stream::Step;
use crate::diagnostics::{codes, Diagnostic};
use crate::logs::{Read, Sink, Stream, TraceError};

/// A monitored log: its report, and (for `Tail::Truncate`) the steps the end of
/// the log left open, with their windows cut there.
pub struct Monitored {
    /// The report.
    pub report: Report,
    /// The steps after the last decided one, under `Tail::Truncate`.
    pub tail: Vec<Step>,
}

/// Where a monitored log's decided steps go. A closure is one:
/// `&mut |step: Step, time: Option<f64>| …` (with its argument types written
/// out, as a `dyn` parameter does not give them to it).
pub trait Steps {
    /// A step decided, with its log time on a grid.
    fn step(&mut self, step: Step, time: Option<f64>);
    /// The reader had nothing more at hand and every step its rows decide has
    /// been given: the moment to pass them on (a live log's output is flushed
    /// here, not held back until a buffer fills).
    fn caught_up(&mut self) {}
}

impl<F: FnMut(Step, Option<f64>)> Steps for F {
    fn step(&mut self, step: Step, time: Option<f64>) {
        self(step, time)
    }
}

/// Monitor the samples `read` hands over (it calls its argument once per
/// sample, as every reader of [`crate::logs`] does), which come in `streams`.
/// With a `grid` the samples are timestamped and put on it (each stream from
/// its own samples); without one, row k is step k. `on_step` sees every step
/// of the spec once decided, with its log time on a grid: the session takes
/// rows a block at a time and catches up at every sample after which the
/// reader has nothing more at hand ([`crate::logs::Sample::more`]), then tells `on_step` so
/// ([`Steps::caught_up`]): a live log's verdicts come as soon as its samples do.
pub fn monitor_log(
    mut session: Session,
    grid: Option<Grid>,
    streams: &[Stream],
    read: impl FnOnce(&mut Sink<'_>) -> Result<Read, TraceError>,
    on_step: &mut dyn Steps,
) -> Result<Monitored, TraceError> {
    let Some(grid) = grid else {
        if streams.len() != 1 || streams[0].topic.is_some() {
            return Err(Diagnostic::unlocated(codes::USAGE, "a bag's messages are put on the spec's time grid: it needs the step in seconds").help("give the step (dt), or declare it in the model: `step 0.1;`").into());
        }
        read(&mut |row| {
            session.push(row.values, &mut |s| on_step.step(s, None));
            if !row.more {
                session.flush(&mut |s| on_step.step(s, None));
                on_step.caught_up();
            }
            ControlFlow::Continue(())
        })?;
        session.flush(&mut |s| on_step.step(s, None));
        return Ok(Monitored { tail: session.tail_steps(), report: session.finish() });
    };
    let width = streams.iter().map(|s| s.states.len()).sum();
    let mut aligner = Aligner::new(grid, width, streams);
    let mut failed: Option<TraceError> = None;
    // Monitored step k is at t0 + k·dt; the step decided lags the sample by the windows.
    let mut t0 = 0.0;
    let dt = grid.dt;
    fn at(t0: f64, dt: f64, s: &Step) -> Option<f64> {
        Some(t0 + s.step as f64 * dt)
    }
    // Monitored step k's sample into the session; step 0's time is t0.
    fn take(session: &mut Session, t0: &mut f64, dt: f64, on_step: &mut dyn Steps, k: usize, t: f64, x: &[f64]) {
        if k == 0 {
            *t0 = t;
        }
        let t0 = *t0;
        session.push(x, &mut |s| on_step.step(s, at(t0, dt, &s)));
    }
    let read = read(&mut |sample| {
        let more = sample.more;
        let flow = aligner.push(sample, &mut |k, t, x| take(&mut session, &mut t0, dt, on_step, k, t, x));
        if !more {
            session.flush(&mut |s| on_step.step(s, at(t0, dt, &s)));
            on_step.caught_up();
        }
        match flow {
            Ok(flow) => flow,
            Err(e) => {
                failed = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    let alignment = aligner.finish(&mut |k, t, x| take(&mut session, &mut t0, dt, on_step, k, t, x)).map(|a| Alignment { clock: read.clock, cut: read.cut, ..a });
    session.flush(&mut |s| on_step.step(s, at(t0, dt, &s)));
    let tail = session.tail_steps();
    let mut report = session.finish();
    report.time = alignment;
    Ok(Monitored { report, tail })
}
