//! A reader on a thread of its own, its samples handed to the consumer on
//! this one: reading and parsing a log and monitoring it then take a core each.

use std::ops::ControlFlow;

use super::contract::{Read, Sample, Sink, TraceError};

/// Samples handed from the reader thread a batch at a time: their values end
/// to end (streams differ in width), and per sample where its values end.
#[derive(Default)]
struct Batch {
    values: Vec<f64>,
    samples: Vec<(usize, usize, Option<f64>, bool, usize)>,
}

/// Samples per batch, at most: a batch also ends where the reader had nothing more at hand.
const BATCH: usize = 1024;

/// `read` (a reader given its sink) run on a thread of its own, its samples
/// handed to `sink` on this one. The samples, their `more` marks and the
/// result are those of `read` alone; a `sink` that breaks stops the reader.
pub fn read_ahead<R>(read: R, sink: &mut Sink<'_>) -> Result<Read, TraceError>
where
    R: FnOnce(&mut Sink<'_>) -> Result<Read, TraceError> + Send,
{
    let (batches, received) = std::sync::mpsc::sync_channel::<Batch>(4);
    std::thread::scope(|scope| {
        let reader = scope.spawn(move || {
            let mut batch = Batch::default();
            let result = read(&mut |s: Sample<'_>| {
                batch.values.extend_from_slice(s.values);
                batch.samples.push((s.stream, s.index, s.time, s.more, batch.values.len()));
                if batch.samples.len() >= BATCH || !s.more {
                    // The consumer stopped listening: stop reading.
                    if batches.send(std::mem::take(&mut batch)).is_err() {
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            });
            if !batch.samples.is_empty() {
                let _ = batches.send(batch);
            }
            result
        });
        'batches: for batch in &received {
            let mut start = 0;
            for &(stream, index, time, more, end) in &batch.samples {
                if sink(Sample { stream, index, time, values: &batch.values[start..end], more }).is_break() {
                    break 'batches;
                }
                start = end;
            }
        }
        drop(received);
        reader.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}
