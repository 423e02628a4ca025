//! Topics at their own rates onto one step grid. Every topic is a stream of
//! its own: a state's value at grid time t_k comes from its topic's messages
//! alone (the last one at or before t_k, or the line between the two around
//! it), never from another topic's timing. The grid starts at the first
//! message of any mapped topic, t_0; the monitored part starts at the first
//! grid step at which every mapped topic has had a message, and ends at the
//! last step every topic reaches. A gap longer than `max_gap` steps in one
//! topic ends the monitored part at that topic's message before the gap.
//!
//! Topics need only be in time order each on its own: a topic whose stamps
//! lag another's is waited for (its steps are queued), so header stamps that
//! interleave differently from the log order are put on the grid exactly.
//! Times are compared as in [`crate::monitor::resample`]: with a tolerance of
//! 10⁻⁶·dt plus a few ulps of t_0.

use std::collections::VecDeque;

use crate::monitor::resample::{Gap, Grid, Method, StreamsStart as Start};

/// The longest a topic may run ahead of the slowest one, in steps: the
/// queued values are bounded (a topic that stops publishing with a huge
/// `--max-gap` must not fill the memory).
pub const MAX_QUEUED_STEPS: usize = 1 << 22;

/// One topic's stream.
struct Stream {
    topic: String,
    /// Which states (indices into a row) its values are.
    states: Vec<usize>,
    /// Its last message: time and values.
    prev: Option<(f64, Vec<f64>)>,
    /// Messages taken.
    messages: usize,
    /// The next grid step its messages have not decided yet.
    next: usize,
    /// The first step it decides (at or after its first message).
    first: Option<usize>,
    /// Values of decided steps not yet emitted, `states.len()` per step,
    /// from step `queued_from` on.
    queue: VecDeque<f64>,
    queued_from: usize,
}

/// Streams of several topics put on one grid.
pub struct Streams {
    grid: Grid,
    streams: Vec<Stream>,
    t0: Option<f64>,
    eps: f64,
    /// The next step to emit (once every stream has decided it).
    next: usize,
    /// The first step not monitored, once a gap has set it.
    end: Option<usize>,
    /// The first step monitored, once every topic has had a message.
    first_step: Option<usize>,
    gap: Option<Gap>,
    row: Vec<f64>,
}

impl Streams {
    /// Streams for `topics[i]` = (topic, the row indices of its states), rows of `width` states.
    pub fn new(grid: Grid, width: usize, topics: Vec<(String, Vec<usize>)>) -> Streams {
        let streams = topics.into_iter().map(|(topic, states)| Stream { topic, states, prev: None, messages: 0, next: 0, first: None, queue: VecDeque::new(), queued_from: 0 }).collect();
        Streams { grid, streams, t0: None, eps: 0.0, next: 0, end: None, first_step: None, gap: None, row: vec![0.0; width] }
    }

    fn time_of(&self, k: usize) -> f64 {
        self.t0.unwrap_or(0.0) + k as f64 * self.grid.dt
    }

    /// Topic `s`'s message at time `t` with `values` (its states, in order).
    /// Emits each grid row it completes; `Ok(false)` once a gap has ended the
    /// monitored part and every step up to it is out (read no further).
    pub fn push(&mut self, s: usize, t: f64, values: &[f64], emit: &mut dyn FnMut(usize, f64, &[f64]) -> bool) -> Result<bool, String> {
        let t0 = *self.t0.get_or_insert(t);
        if self.eps == 0.0 {
            self.eps = self.grid.dt * 1e-6 + 4.0 * f64::EPSILON * t0.abs();
        }
        let (dt, eps, method, max_gap) = (self.grid.dt, self.eps, self.grid.method, self.grid.max_gap);
        let stream = &mut self.streams[s];
        stream.messages += 1;
        match &stream.prev {
            None => {
                // Steps before a topic's first message are not monitored.
                let k = ((t - t0 - eps) / dt).ceil().max(0.0) as usize;
                stream.next = k;
                stream.first = Some(k);
                stream.queued_from = k;
            }
            Some((prev_t, _)) if t < prev_t - eps => {
                return Err(format!("topic `{}`: time goes backwards at its message {}: {t} s after {prev_t} s", stream.topic, stream.messages - 1));
            }
            Some((prev_t, prev)) => {
                let (prev_t, steps) = (*prev_t, (t - prev_t) / dt);
                if steps > max_gap + 1e-6 && self.end.is_none() {
                    // Monitored up to this topic's message before the gap.
                    let last = ((prev_t - t0 + eps) / dt).floor();
                    self.gap = Some(Gap { after_row: stream.messages - 2, from: prev_t, to: t, steps, topic: Some(stream.topic.clone()) });
                    let prev = prev.clone();
                    while stream.next as f64 <= last {
                        stream.queue.extend(prev.iter().copied());
                        stream.next += 1;
                    }
                    self.end = Some(stream.next);
                    return Ok(self.drain(emit));
                }
                // Steps before t take the previous message's values (hold) or
                // the line to this one (linear); a step at t waits, in case
                // another message has the same time.
                while (stream.next as f64) * dt < t - t0 - eps && self.end.is_none_or(|e| stream.next < e) {
                    let tk = stream.next as f64 * dt + t0;
                    match method {
                        Method::Hold => stream.queue.extend(prev.iter().copied()),
                        Method::Linear => {
                            let w = (tk - prev_t) / (t - prev_t);
                            stream.queue.extend(prev.iter().zip(values).map(|(p, q)| p + w * (q - p)));
                        }
                    }
                    stream.next += 1;
                }
                if stream.queue.len() / stream.states.len().max(1) > MAX_QUEUED_STEPS {
                    return Err(format!("topic `{}` runs more than {MAX_QUEUED_STEPS} steps ahead of the others (a topic stopped publishing?): lower --max-gap", stream.topic));
                }
            }
        }
        match &mut stream.prev {
            Some((pt, pv)) => {
                *pt = t;
                pv.clear();
                pv.extend_from_slice(values);
            }
            None => stream.prev = Some((t, values.to_vec())),
        }
        Ok(self.drain(emit))
    }

    /// Emit every step all streams have decided; false once past the end.
    fn drain(&mut self, emit: &mut dyn FnMut(usize, f64, &[f64]) -> bool) -> bool {
        if self.first_step.is_none() {
            let Some(first) = self.streams.iter().map(|s| s.first).collect::<Option<Vec<_>>>() else {
                return self.end.is_none();
            };
            self.next = first.into_iter().max().unwrap_or(0);
            self.first_step = Some(self.next);
        }
        loop {
            if self.end.is_some_and(|e| self.next >= e) {
                return false;
            }
            let k = self.next;
            // Each stream drops what is before the monitored part, then gives step k.
            for stream in &mut self.streams {
                let w = stream.states.len();
                while stream.queued_from < k && stream.queued_from < stream.next {
                    stream.queue.drain(..w);
                    stream.queued_from += 1;
                }
            }
            if self.streams.iter().any(|s| s.queued_from != k || s.next <= k) {
                return true;
            }
            for stream in &mut self.streams {
                for (i, v) in stream.states.iter().zip(stream.queue.drain(..stream.states.len())) {
                    self.row[*i] = v;
                }
                stream.queued_from += 1;
            }
            self.next += 1;
            let t = self.time_of(k);
            if !emit(k, t, &self.row) {
                return false;
            }
        }
    }

    /// The end of the bag: each topic holds its last message up to its own
    /// time; every step all topics reach is emitted.
    pub fn finish(&mut self, emit: &mut dyn FnMut(usize, f64, &[f64]) -> bool) {
        let (Some(t0), eps, dt) = (self.t0, self.eps, self.grid.dt) else {
            return;
        };
        for stream in &mut self.streams {
            let Some((t, prev)) = &stream.prev else {
                continue;
            };
            while (stream.next as f64) * dt <= t - t0 + eps && self.end.is_none_or(|e| stream.next < e) {
                stream.queue.extend(prev.iter().copied());
                stream.next += 1;
            }
        }
        self.drain(emit);
    }

    /// The gap that ended the monitored part, if one did.
    pub fn gap(&self) -> Option<&Gap> {
        self.gap.as_ref()
    }

    /// Where the monitored part began (`None` before every topic had a message).
    pub fn start(&self) -> Option<Start> {
        Some(Start { first_message: self.t0?, skipped: self.first_step? })
    }

    /// Topics that never had a message.
    pub fn silent(&self) -> impl Iterator<Item = &str> {
        self.streams.iter().filter(|s| s.prev.is_none()).map(|s| s.topic.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(method: Method, max_gap: f64, messages: &[(usize, f64, f64)]) -> (Vec<(usize, f64, Vec<f64>)>, Streams) {
        let grid = Grid::new(1.0, method, max_gap).unwrap();
        let mut s = Streams::new(grid, 2, vec![("/a".into(), vec![0]), ("/b".into(), vec![1])]);
        let mut out = Vec::new();
        let mut emit = |k: usize, t: f64, v: &[f64]| {
            out.push((k, t, v.to_vec()));
            true
        };
        for (topic, t, v) in messages {
            if !s.push(*topic, *t, &[*v], &mut emit).unwrap() {
                break;
            }
        }
        s.finish(&mut emit);
        (out, s)
    }

    #[test]
    fn each_topic_is_held_from_its_own_messages() {
        // /a at 0, 1, 2, 3 (values 0..3); /b at 1.5 and 3.2 (10, 20).
        let m = [(0, 0.0, 0.0), (0, 1.0, 1.0), (1, 1.5, 10.0), (0, 2.0, 2.0), (0, 3.0, 3.0), (1, 3.2, 20.0)];
        let (rows, s) = run(Method::Hold, 10.0, &m);
        // Step 0 at t = 0; /b's first message is at 1.5: monitored from step 2.
        assert_eq!(rows, vec![(2, 2.0, vec![2.0, 10.0]), (3, 3.0, vec![3.0, 10.0])]);
        assert_eq!(s.start(), Some(Start { first_message: 0.0, skipped: 2 }));
        let (rows, _) = run(Method::Linear, 10.0, &m);
        // /b between (1.5, 10) and (3.2, 20): at 2, 10 + 0.5/1.7·10; step 3 too.
        let b = |t: f64| 10.0 + (t - 1.5) / (3.2 - 1.5) * (20.0 - 10.0);
        assert_eq!(rows, vec![(2, 2.0, vec![2.0, b(2.0)]), (3, 3.0, vec![3.0, b(3.0)])]);
    }

    #[test]
    fn a_topic_that_lags_is_waited_for() {
        // /b's stamps come late in the log order: the same rows as in time order.
        let late = [(0, 0.0, 0.0), (0, 1.0, 1.0), (0, 2.0, 2.0), (1, 0.5, 10.0), (0, 3.0, 3.0), (1, 2.5, 20.0)];
        let sorted = [(0, 0.0, 0.0), (1, 0.5, 10.0), (0, 1.0, 1.0), (0, 2.0, 2.0), (1, 2.5, 20.0), (0, 3.0, 3.0)];
        assert_eq!(run(Method::Hold, 10.0, &late).0, run(Method::Hold, 10.0, &sorted).0);
        assert_eq!(run(Method::Hold, 10.0, &late).0.len(), 2, "steps 1 and 2: /b's last message at 2.5 ends it");
    }

    #[test]
    fn a_gap_in_one_topic_ends_the_monitored_part_there() {
        // /b pauses from 1 to 7 (6 steps > 3): monitored up to t = 1.
        let m = [(0, 0.0, 0.0), (1, 0.0, 10.0), (0, 1.0, 1.0), (1, 1.0, 11.0), (0, 2.0, 2.0), (0, 3.0, 3.0), (1, 7.0, 17.0), (0, 4.0, 4.0)];
        let (rows, s) = run(Method::Hold, 3.0, &m);
        assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), [0, 1]);
        let gap = s.gap().unwrap();
        assert_eq!((gap.topic.as_deref(), gap.from, gap.to), (Some("/b"), 1.0, 7.0));
    }
}
