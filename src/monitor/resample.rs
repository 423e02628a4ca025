//! Timestamped samples onto the spec's step grid. Step k is the time
//! t_k = t_0 + k·dt, from the first sample's time t_0. Its value is, by zero-order
//! hold, the last sample at or before t_k (of several samples at one time, the
//! last); by linear resampling, the straight line between the samples around t_k.
//! Grid points are emitted up to the last sample's time, never past it.
//!
//! A gap between two samples longer than `max_gap` steps is not filled: the log
//! is monitored up to the sample before it, and every step whose windows reach
//! into the gap stays undecided, as at the end of a trace. The gap is reported.
//!
//! Times are compared relative to t_0 with a tolerance of 10⁻⁶·dt plus the
//! rounding of the log's own clock (a few ulps of t_0: Unix times in seconds
//! carry about 0.2 µs), so that a sample logged at 0.30000000000000004 s is the
//! one at step 3 of a 0.1 s grid.

use std::ops::ControlFlow;

use serde::Serialize;

use super::source::{Clock, Row, TraceError};
use crate::diagnostics::{codes, Diagnostic};

/// How samples between grid points give the value at one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The last sample at or before t_k (zero-order hold).
    Hold,
    /// Linear interpolation between the samples before and after t_k.
    Linear,
}

/// The step grid a log is aligned to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The spec's step, in seconds.
    pub dt: f64,
    /// How values between samples are found.
    pub method: Method,
    /// The longest interval between two samples that is bridged, in steps.
    pub max_gap: f64,
}

/// The largest `max_gap` accepted: it also bounds the steps one sample can
/// produce, so a tiny `dt` cannot turn a log into billions of steps.
pub const MAX_GAP_LIMIT: f64 = 1e6;

impl Grid {
    /// A grid, or the reason the numbers make none.
    pub fn new(dt: f64, method: Method, max_gap: f64) -> Result<Grid, Diagnostic> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Diagnostic::unlocated(codes::USAGE, format!("--dt {dt}: the step must be a positive number of seconds")));
        }
        if !(max_gap.is_finite() && max_gap > 0.0 && max_gap <= MAX_GAP_LIMIT) {
            return Err(Diagnostic::unlocated(codes::USAGE, format!("--max-gap {max_gap}: expected a number of steps in (0, {MAX_GAP_LIMIT}]")));
        }
        Ok(Grid { dt, method, max_gap })
    }
}

/// A gap the grid did not bridge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// The 0-based row of the last sample before the gap (in a bag: the
    /// topic's message index).
    pub after_row: usize,
    /// Its time (s).
    pub from: f64,
    /// The next sample's time (s).
    pub to: f64,
    /// The gap's length in steps.
    pub steps: f64,
    /// The topic it is in, for a bag (each topic is its own stream).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
}

/// How a log was put on the grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alignment {
    /// The first sample's time: step 0.
    pub t0: f64,
    /// The step (s).
    pub dt: f64,
    /// Hold or linear.
    pub method: Method,
    /// Rows of the log used (up to the gap, if there is one).
    pub rows: usize,
    /// The gap that ended the monitored part of the log, if any.
    pub gap: Option<Gap>,
    /// What the times count: seconds, or seconds since the Unix epoch.
    pub clock: Clock,
    /// For a bag: where its grid began and from which step on every mapped
    /// topic had a message (steps before are not monitored; the report's step
    /// 0 is the first monitored one, at `t0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub streams: Option<StreamsStart>,
    /// For a bag cut short by a crash: where its recording ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut: Option<super::source::RecordingCut>,
}

/// Where a bag's grid began: the first message of any mapped topic, and the
/// grid steps from there before every mapped topic had a message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StreamsStart {
    /// The first message of any mapped topic (grid step 0 of the bag).
    pub first_message: f64,
    /// Grid steps before every mapped topic had one (not monitored).
    pub skipped: usize,
}

impl Alignment {
    /// The log time of step `k`.
    pub fn time_of(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.dt
    }
}

/// Aligns rows to a [`Grid`] as they stream in.
pub struct Aligner {
    grid: Grid,
    eps: f64,
    t0: Option<f64>,
    /// The last sample: its time and values.
    prev_time: f64,
    prev: Vec<f64>,
    prev_row: usize,
    next_step: usize,
    rows: usize,
    gap: Option<Gap>,
    /// Interpolated values (a buffer reused from step to step).
    mix: Vec<f64>,
}

impl Aligner {
    /// An aligner to `grid`.
    pub fn new(grid: Grid) -> Aligner {
        Aligner { grid, eps: 0.0, t0: None, prev_time: 0.0, prev: Vec::new(), prev_row: 0, next_step: 0, rows: 0, gap: None, mix: Vec::new() }
    }

    /// Step k's time after t_0.
    fn offset_of(&self, k: usize) -> f64 {
        k as f64 * self.grid.dt
    }

    /// Take a row; `emit(k, t_k, values)` for every grid step it completes. Breaks at a
    /// gap beyond the limit (nothing after it is used).
    pub fn push(&mut self, row: Row, emit: &mut dyn FnMut(usize, f64, &[f64])) -> Result<ControlFlow<()>, TraceError> {
        let Some(t) = row.time else {
            return Err(Diagnostic::unlocated(codes::BAD_TIME, format!("row {} has no time", row.index + 1)).into());
        };
        let Some(t0) = self.t0 else {
            self.t0 = Some(t);
            self.eps = self.grid.dt * 1e-6 + 4.0 * f64::EPSILON * t.abs();
            self.keep(t, row);
            return Ok(ControlFlow::Continue(()));
        };
        if t < self.prev_time {
            return Err(Diagnostic::unlocated(codes::BAD_TIME, format!("time goes backwards at row {}: {t} s after {} s", row.index + 1, self.prev_time)).help("sort the log by time").into());
        }
        let steps = (t - self.prev_time) / self.grid.dt;
        if steps > self.grid.max_gap + 1e-6 {
            self.gap = Some(Gap { after_row: self.prev_row, from: self.prev_time, to: t, steps, topic: None });
            return Ok(ControlFlow::Break(()));
        }
        // Grid points before t take their value from the previous sample
        // (hold) or the line from it to this one (linear); a point at t
        // waits, in case more samples share that time.
        let (since, prev) = (t - t0, self.prev_time - t0);
        while self.offset_of(self.next_step) < since - self.eps {
            let tk = self.offset_of(self.next_step);
            match self.grid.method {
                Method::Hold => emit(self.next_step, t0 + tk, &self.prev),
                Method::Linear => {
                    let w = (tk - prev) / (since - prev);
                    self.mix.clear();
                    self.mix.extend(self.prev.iter().zip(row.values).map(|(p, q)| p + w * (q - p)));
                    emit(self.next_step, t0 + tk, &self.mix);
                }
            }
            self.next_step += 1;
        }
        self.keep(t, row);
        Ok(ControlFlow::Continue(()))
    }

    /// `row`, at `t`, is now the last sample.
    fn keep(&mut self, t: f64, row: Row) {
        self.prev_time = t;
        self.prev.clear();
        self.prev.extend_from_slice(row.values);
        self.prev_row = row.index;
        self.rows = row.index + 1;
    }

    /// Emit the grid point at the last sample's time, if one is there; how the
    /// log was aligned (`None` for a log without rows).
    pub fn finish(mut self, emit: &mut dyn FnMut(usize, f64, &[f64])) -> Option<Alignment> {
        let t0 = self.t0?;
        while self.offset_of(self.next_step) <= self.prev_time - t0 + self.eps {
            emit(self.next_step, t0 + self.offset_of(self.next_step), &self.prev);
            self.next_step += 1;
        }
        Some(Alignment { t0, dt: self.grid.dt, method: self.grid.method, rows: self.rows, gap: self.gap, clock: Clock::Seconds, streams: None, cut: None })
    }
}
