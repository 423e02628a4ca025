//! Timestamped samples onto the spec's step grid, one stream at a time: a
//! log's rows are one stream, a bag's topics one each, and a state's value at
//! a grid time comes from its own stream's samples alone, never from another
//! stream's timing.
//!
//! Grid step k is the time t_0 + k·dt, t_0 the first sample of any stream.
//! A stream's value at step k is, by zero-order hold, its last sample at or
//! before it (of several at one time, the last); by linear resampling, the
//! straight line between its samples around it. The monitored part starts at
//! the first step at which every stream has had a sample and ends at the last
//! step every stream reaches; it is handed on as steps 0, 1, … from there.
//!
//! A gap longer than `max_gap` steps between two samples of one stream is not
//! filled: the log is monitored up to that stream's sample before it, and
//! every step whose windows reach into the gap stays undecided, as at the end
//! of a trace. The gap is reported. Streams need only be in time order each on
//! its own: a stream whose times lag another's is waited for (its steps are
//! queued), so a bag whose header stamps interleave differently from its log
//! order is put on the grid exactly.
//!
//! Times are compared relative to t_0 with a tolerance of 10⁻⁶·dt plus the
//! rounding of the log's own clock (a few ulps of t_0: Unix times in seconds
//! carry about 0.2 µs), so that a sample logged at 0.30000000000000004 s is the
//! one at step 3 of a 0.1 s grid.

use std::collections::VecDeque;
use std::ops::ControlFlow;

use serde::Serialize;

use crate::diagnostics::{codes, Diagnostic};
use crate::logs::{Clock, RecordingCut, Sample, Stream, TraceError};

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

/// Why numbers make no grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GridError {
    /// The step is not a positive number of seconds.
    Step(f64),
    /// The longest gap is not a number of steps in (0, [`MAX_GAP_LIMIT`]].
    MaxGap(f64),
}

impl GridError {
    /// What is wrong, as a usage error; `step` and `max_gap` name the two
    /// numbers as the front end takes them (`--dt`, `dt =`).
    pub fn diagnostic(self, step: &str, max_gap: &str) -> Diagnostic {
        match self {
            GridError::Step(dt) => Diagnostic::unlocated(codes::USAGE, format!("{step} {dt}: the step must be a positive number of seconds")),
            GridError::MaxGap(g) => Diagnostic::unlocated(codes::USAGE, format!("{max_gap} {g}: expected a number of steps in (0, {MAX_GAP_LIMIT}]")),
        }
    }
}

impl Grid {
    /// A grid, or the reason the numbers make none.
    pub fn new(dt: f64, method: Method, max_gap: f64) -> Result<Grid, GridError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(GridError::Step(dt));
        }
        if !(max_gap.is_finite() && max_gap > 0.0 && max_gap <= MAX_GAP_LIMIT) {
            return Err(GridError::MaxGap(max_gap));
        }
        Ok(Grid { dt, method, max_gap })
    }
}

impl Method {
    /// Both, in the order the front ends list them.
    pub const ALL: [Method; 2] = [Method::Hold, Method::Linear];

    /// Its name, as `--resample` and `resample=` take it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Hold => "hold",
            Method::Linear => "linear",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Method, String> {
        Method::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| format!("`{s}` is not a resampling method: hold or linear"))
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
    pub cut: Option<RecordingCut>,
}

/// Where a bag's grid began: the first message of any mapped topic, and the
/// grid steps from there before every mapped topic had one.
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


/// The longest a stream may run ahead of the slowest one, in steps: the
/// queued values are bounded (a topic that stops publishing while the longest
/// gap allowed is huge must not fill the memory).
pub const MAX_QUEUED_STEPS: usize = 1 << 22;

/// One stream on its way onto the grid.
struct Track {
    topic: Option<String>,
    /// Which states (indices into a grid row) its values are.
    states: Vec<usize>,
    /// Its last sample: time, index and values (`None` before its first).
    prev: Option<(f64, usize)>,
    prev_values: Vec<f64>,
    /// The next grid step its samples have not decided yet.
    next: usize,
    /// The first step it decides (at or after its first sample).
    first: Option<usize>,
    /// Values of decided steps not yet emitted, `states.len()` per step, from
    /// step `queued_from` on (with several streams only).
    queue: VecDeque<f64>,
    queued_from: usize,
}

/// Puts the samples of a log's streams on a [`Grid`] as they come.
pub struct Aligner {
    grid: Grid,
    tracks: Vec<Track>,
    t0: Option<f64>,
    eps: f64,
    /// The next grid step to emit, once every stream has decided it.
    next: usize,
    /// The first grid step not monitored, once a gap has set it.
    end: Option<usize>,
    /// The first grid step monitored, once every stream has had a sample.
    first: Option<usize>,
    gap: Option<Gap>,
    emitted: usize,
    /// A grid row's values, and a buffer for interpolated ones.
    row: Vec<f64>,
    mix: Vec<f64>,
}

/// Who is handed each monitored step: its index from the first monitored
/// one, its time, the states' values.
pub type Emit<'a> = dyn FnMut(usize, f64, &[f64]) + 'a;

impl Aligner {
    /// An aligner of `streams` (of a log of `width` states) to `grid`.
    pub fn new(grid: Grid, width: usize, streams: &[Stream]) -> Aligner {
        let tracks = streams
            .iter()
            .map(|s| Track { topic: s.topic.clone(), states: s.states.clone(), prev: None, prev_values: Vec::new(), next: 0, first: None, queue: VecDeque::new(), queued_from: 0 })
            .collect();
        Aligner { grid, tracks, t0: None, eps: 0.0, next: 0, end: None, first: None, gap: None, emitted: 0, row: vec![0.0; width], mix: Vec::new() }
    }

    /// Take a sample; emit every monitored step it completes. Breaks once a
    /// gap has ended the monitored part and every step up to it is out (read
    /// no further).
    pub fn push(&mut self, sample: Sample<'_>, emit: &mut Emit<'_>) -> Result<ControlFlow<()>, TraceError> {
        let Some(t) = sample.time else {
            return Err(Diagnostic::unlocated(codes::BAD_TIME, format!("row {} has no time", sample.index + 1)).into());
        };
        let t0 = *self.t0.get_or_insert(t);
        if self.eps == 0.0 {
            self.eps = self.grid.dt * 1e-6 + 4.0 * f64::EPSILON * t0.abs();
        }
        let (dt, eps, method, max_gap, end) = (self.grid.dt, self.eps, self.grid.method, self.grid.max_gap, self.end);
        let single = self.tracks.len() == 1;
        let s = sample.stream;
        let Some((prev_t, prev_index)) = self.tracks[s].prev else {
            // Steps before a stream's first sample are not monitored.
            let k = ((t - t0 - eps) / dt).ceil().max(0.0) as usize;
            let track = &mut self.tracks[s];
            (track.next, track.first, track.queued_from) = (k, Some(k), k);
            self.keep(s, t, sample);
            return Ok(self.drain(emit));
        };
        if t < prev_t - eps {
            let track = &self.tracks[s];
            let d = match &track.topic {
                Some(topic) => Diagnostic::unlocated(codes::BAD_TIME, format!("topic `{topic}`: time goes backwards at its message {}: {t} s after {prev_t} s", sample.index)),
                None => Diagnostic::unlocated(codes::BAD_TIME, format!("time goes backwards at row {}: {t} s after {prev_t} s", sample.index + 1)).help("sort the log by time"),
            };
            return Err(d.into());
        }
        let steps = (t - prev_t) / dt;
        if steps > max_gap + 1e-6 && end.is_none() {
            // Monitored up to this stream's sample before the gap.
            self.gap = Some(Gap { after_row: prev_index, from: prev_t, to: t, steps, topic: self.tracks[s].topic.clone() });
            self.hold_until(s, prev_t - t0 + eps, emit);
            self.end = Some(self.tracks[s].next);
            return Ok(match self.drain(emit) {
                ControlFlow::Continue(()) if single => ControlFlow::Break(()),
                flow => flow,
            });
        }
        // Steps before t take the previous sample's values (hold) or the line
        // to this one (linear); a step at t waits, in case another sample has
        // the same time.
        let since = t - t0;
        let (first, start) = (self.first.unwrap_or(0), self.start_time());
        let Aligner { tracks, mix, emitted, .. } = self;
        let track = &mut tracks[s];
        while track.next as f64 * dt < since - eps && end.is_none_or(|e| track.next < e) {
            let k = track.next;
            let values: &[f64] = match method {
                Method::Hold => &track.prev_values,
                Method::Linear => {
                    // The step's time as the report gives it, t_0 + k·dt: a
                    // sample logged at a step's time then has exactly its value.
                    let w = ((t0 + k as f64 * dt) - prev_t) / (t - prev_t);
                    mix.clear();
                    mix.extend(track.prev_values.iter().zip(sample.values).map(|(p, q)| p + w * (q - p)));
                    mix
                }
            };
            if single {
                // One stream decides each step alone: straight out.
                emit(k - first, start + (k - first) as f64 * dt, values);
                *emitted += 1;
            } else {
                track.queue.extend(values.iter().copied());
            }
            track.next += 1;
        }
        let track = &self.tracks[s];
        if track.queue.len() / track.states.len().max(1) > MAX_QUEUED_STEPS {
            let topic = track.topic.as_deref().unwrap_or_default();
            return Err(Diagnostic::unlocated(codes::BAD_TIME, format!("topic `{topic}` runs more than {MAX_QUEUED_STEPS} steps ahead of the others (a topic stopped publishing?)")).help("allow a shorter gap: a gap that long ends the monitored part there").into());
        }
        self.keep(s, t, sample);
        Ok(self.drain(emit))
    }

    /// The time of the first monitored step.
    fn start_time(&self) -> f64 {
        self.t0.unwrap_or(0.0) + self.first.unwrap_or(0) as f64 * self.grid.dt
    }

    /// Stream `s`'s sample at `t` is now its last.
    fn keep(&mut self, s: usize, t: f64, sample: Sample<'_>) {
        let track = &mut self.tracks[s];
        track.prev = Some((t, sample.index));
        track.prev_values.clear();
        track.prev_values.extend_from_slice(sample.values);
    }

    /// Stream `s` holds its last sample for every step at or before `until`
    /// (after t_0), up to the end of the monitored part.
    fn hold_until(&mut self, s: usize, until: f64, emit: &mut Emit<'_>) {
        let single = self.tracks.len() == 1;
        let (first, start, dt) = (self.first.unwrap_or(0), self.start_time(), self.grid.dt);
        let end = self.end;
        let track = &mut self.tracks[s];
        while track.next as f64 * dt <= until && end.is_none_or(|e| track.next < e) {
            if single {
                let m = track.next - first;
                emit(m, start + m as f64 * dt, &track.prev_values);
                self.emitted += 1;
            } else {
                track.queue.extend(track.prev_values.iter().copied());
            }
            track.next += 1;
        }
    }

    /// Emit every step all streams have decided; breaks once past the end.
    fn drain(&mut self, emit: &mut Emit<'_>) -> ControlFlow<()> {
        if self.first.is_none() {
            let Some(first) = self.tracks.iter().map(|s| s.first).collect::<Option<Vec<_>>>() else {
                return if self.end.is_none() { ControlFlow::Continue(()) } else { ControlFlow::Break(()) };
            };
            self.next = first.into_iter().max().unwrap_or(0);
            self.first = Some(self.next);
        }
        if self.tracks.len() == 1 {
            return if self.end.is_some() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) };
        }
        let (first, start, dt) = (self.first.unwrap_or(0), self.start_time(), self.grid.dt);
        loop {
            if self.end.is_some_and(|e| self.next >= e) {
                return ControlFlow::Break(());
            }
            let k = self.next;
            // Each stream drops what is before the monitored part, then gives step k.
            for track in &mut self.tracks {
                let w = track.states.len();
                while track.queued_from < k && track.queued_from < track.next {
                    track.queue.drain(..w);
                    track.queued_from += 1;
                }
            }
            if self.tracks.iter().any(|s| s.queued_from != k || s.next <= k) {
                return ControlFlow::Continue(());
            }
            for track in &mut self.tracks {
                for (i, v) in track.states.iter().zip(track.queue.drain(..track.states.len())) {
                    self.row[*i] = v;
                }
                track.queued_from += 1;
            }
            self.next += 1;
            let m = k - first;
            emit(m, start + m as f64 * dt, &self.row);
            self.emitted += 1;
        }
    }

    /// The end of the log: each stream holds its last sample up to its own
    /// time, and every step all streams reach is emitted. How the log was put
    /// on the grid (`None` for a log without samples, or one whose streams
    /// never all had one).
    pub fn finish(mut self, emit: &mut Emit<'_>) -> Option<Alignment> {
        let t0 = self.t0?;
        for s in 0..self.tracks.len() {
            if let Some((t, _)) = self.tracks[s].prev {
                self.hold_until(s, t - t0 + self.eps, emit);
            }
        }
        let _ = self.drain(emit);
        let first = self.first?;
        let named = self.tracks.iter().any(|t| t.topic.is_some());
        // A log's rows used; a bag's grid rows.
        let rows = if named { self.emitted } else { self.tracks[0].prev.map_or(0, |(_, i)| i + 1) };
        Some(Alignment {
            t0: self.start_time(),
            dt: self.grid.dt,
            method: self.grid.method,
            rows,
            gap: self.gap,
            clock: Clock::Seconds,
            streams: named.then_some(StreamsStart { first_message: t0, skipped: first }),
            cut: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `messages` (stream, time, value) through an aligner of two one-state
    /// streams, `/a` then `/b`: the emitted rows, and how it aligned them.
    /// The rows emitted: monitored step, time, values.
    type Rows = Vec<(usize, f64, Vec<f64>)>;

    fn run(method: Method, max_gap: f64, messages: &[(usize, f64, f64)]) -> (Rows, Option<Alignment>) {
        let grid = Grid::new(1.0, method, max_gap).unwrap();
        let streams = [Stream { topic: Some("/a".into()), states: vec![0] }, Stream { topic: Some("/b".into()), states: vec![1] }];
        let mut a = Aligner::new(grid, 2, &streams);
        let mut out = Vec::new();
        let mut emit = |k: usize, t: f64, v: &[f64]| out.push((k, t, v.to_vec()));
        let mut index = [0, 0];
        for &(s, t, v) in messages {
            index[s] += 1;
            if a.push(Sample { stream: s, index: index[s] - 1, time: Some(t), values: &[v], more: true }, &mut emit).unwrap().is_break() {
                break;
            }
        }
        let alignment = a.finish(&mut emit);
        (out, alignment)
    }

    #[test]
    fn each_stream_is_held_from_its_own_samples() {
        // /a at 0, 1, 2, 3 (values 0..3); /b at 1.5 and 3.2 (10, 20).
        let m = [(0, 0.0, 0.0), (0, 1.0, 1.0), (1, 1.5, 10.0), (0, 2.0, 2.0), (0, 3.0, 3.0), (1, 3.2, 20.0)];
        let (rows, a) = run(Method::Hold, 10.0, &m);
        // Grid step 0 at t = 0; /b's first message is at 1.5: monitored from grid step 2.
        assert_eq!(rows, vec![(0, 2.0, vec![2.0, 10.0]), (1, 3.0, vec![3.0, 10.0])]);
        let a = a.unwrap();
        assert_eq!((a.t0, a.rows, a.streams), (2.0, 2, Some(StreamsStart { first_message: 0.0, skipped: 2 })));
        let (rows, _) = run(Method::Linear, 10.0, &m);
        // /b between (1.5, 10) and (3.2, 20): at 2, 10 + 0.5/1.7·10; step 3 too.
        let b = |t: f64| 10.0 + (t - 1.5) / (3.2 - 1.5) * (20.0 - 10.0);
        for (got, want) in rows.iter().zip([(0, 2.0, [2.0, b(2.0)]), (1, 3.0, [3.0, b(3.0)])]) {
            assert_eq!((got.0, got.1, got.2[0]), (want.0, want.1, want.2[0]));
            assert!((got.2[1] - want.2[1]).abs() < 1e-12, "{got:?}");
        }
    }

    #[test]
    fn a_stream_that_lags_is_waited_for() {
        // /b's stamps come late in the log order: the same rows as in time order.
        let late = [(0, 0.0, 0.0), (0, 1.0, 1.0), (0, 2.0, 2.0), (1, 0.5, 10.0), (0, 3.0, 3.0), (1, 2.5, 20.0)];
        let sorted = [(0, 0.0, 0.0), (1, 0.5, 10.0), (0, 1.0, 1.0), (0, 2.0, 2.0), (1, 2.5, 20.0), (0, 3.0, 3.0)];
        assert_eq!(run(Method::Hold, 10.0, &late).0, run(Method::Hold, 10.0, &sorted).0);
        assert_eq!(run(Method::Hold, 10.0, &late).0.len(), 2, "grid steps 1 and 2: /b's last message at 2.5 ends it");
    }

    #[test]
    fn a_gap_in_one_stream_ends_the_monitored_part_there() {
        // /b pauses from 1 to 7 (6 steps > 3): monitored up to t = 1.
        let m = [(0, 0.0, 0.0), (1, 0.0, 10.0), (0, 1.0, 1.0), (1, 1.0, 11.0), (0, 2.0, 2.0), (0, 3.0, 3.0), (1, 7.0, 17.0), (0, 4.0, 4.0)];
        let (rows, a) = run(Method::Hold, 3.0, &m);
        assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1]);
        let gap = a.unwrap().gap.unwrap();
        assert_eq!((gap.topic.as_deref(), gap.from, gap.to, gap.after_row), (Some("/b"), 1.0, 7.0, 1));
    }

    #[test]
    fn one_stream_of_rows_is_aligned_alone() {
        let grid = Grid::new(0.5, Method::Linear, 3.0).unwrap();
        let mut a = Aligner::new(grid, 1, &Stream::rows(1));
        let mut out = Vec::new();
        let mut emit = |k: usize, t: f64, v: &[f64]| out.push((k, t, v[0]));
        // Rows at 10, 11 (values 0, 2), then a gap of 4 steps (> 3) to 13.
        for (i, (t, v)) in [(10.0, 0.0), (11.0, 2.0), (13.0, 9.0), (13.5, 9.0)].into_iter().enumerate() {
            if a.push(Sample { stream: 0, index: i, time: Some(t), values: &[v], more: true }, &mut emit).unwrap().is_break() {
                break;
            }
        }
        let alignment = a.finish(&mut emit).unwrap();
        assert_eq!(out, [(0, 10.0, 0.0), (1, 10.5, 1.0), (2, 11.0, 2.0)]);
        assert_eq!((alignment.t0, alignment.rows, alignment.streams), (10.0, 2, None));
        assert_eq!(alignment.gap.map(|g| (g.after_row, g.from, g.to)), Some((1, 11.0, 13.0)));
    }
}
