//! Logs of any format as one stream of rows: which format a path is, where each
//! state (and the time) is read from, and the row-by-row reading of the text
//! formats. The binary formats are in [`super::columnar`]. The caller opens the
//! file: the readers take anything that reads.

use std::ops::ControlFlow;

use super::{csv, jsonl};
use crate::diagnostics::{codes, Diagnostic};
use crate::span::Span;

/// A log's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A header row naming the columns, then one row per sample.
    Csv,
    /// One JSON object per line.
    Jsonl,
    /// Apache Parquet, read in record batches.
    Parquet,
    /// Arrow IPC, file (`.arrow`, Feather v2) or stream (`.arrows`) format.
    Arrow,
}

impl Format {
    /// The format a path's extension names, if it names one.
    pub fn of_path(path: &str) -> Option<Format> {
        let ext = std::path::Path::new(path).extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "csv" => Format::Csv,
            "jsonl" | "ndjson" => Format::Jsonl,
            "parquet" | "pq" => Format::Parquet,
            "arrow" | "arrows" | "ipc" | "feather" => Format::Arrow,
            _ => return None,
        })
    }
}

/// Where a log's values are: per state of the model its column or (dotted)
/// field path, and the time column if the rows are timestamped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fields {
    /// `states[i]` is read from this column or path.
    pub states: Vec<String>,
    /// The time column (seconds, or a Parquet/Arrow timestamp); without one,
    /// row k is step k.
    pub time: Option<String>,
}

/// One row of a log.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// 0-based, counting samples (not header or blank lines).
    pub index: usize,
    /// The row's time in seconds, with a time column.
    pub time: Option<f64>,
    /// The states' values, in the model's order.
    pub values: &'a [f64],
}

/// What a log's time column counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Clock {
    /// Seconds from any origin (a number column).
    #[default]
    Seconds,
    /// Seconds since the Unix epoch (a Parquet/Arrow timestamp), shown in UTC.
    Timestamp,
}

/// A log read to its end (or to where the sink stopped).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Read {
    /// Rows read.
    pub rows: usize,
    /// What its time column counts.
    pub clock: Clock,
}

/// A log that cannot be read, with the line it is on (1-based number, byte
/// offset, text) for the text formats: a log is streamed, not kept, so a report
/// shows that line only.
#[derive(Debug, Clone)]
pub struct TraceError {
    /// What is wrong, and where.
    pub diagnostic: Diagnostic,
    /// The offending line of a text log.
    pub excerpt: Option<(usize, usize, String)>,
}

impl From<Diagnostic> for TraceError {
    fn from(diagnostic: Diagnostic) -> Self {
        TraceError { diagnostic, excerpt: None }
    }
}

/// A log error without a place in a text (binary formats, I/O).
pub fn unlocated(message: String) -> TraceError {
    Diagnostic::unlocated(codes::BAD_TRACE, message).into()
}

/// Read a CSV or (`jsonl`) JSON Lines log line by line, handing each row to
/// `sink` until it breaks.
pub fn read_text(mut input: impl std::io::BufRead, jsonl: bool, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<Read, TraceError> {
    let unreadable = |e: std::io::Error| TraceError { diagnostic: Diagnostic::unlocated(codes::IO, format!("cannot read the log: {e}")), excerpt: None };
    let time = fields.time.as_deref();
    let mut reader: Option<csv::Reader> = None;
    let mut objects = jsonl.then(|| jsonl::Reader::with_time(&fields.states, time));
    let (mut line_no, mut offset) = (0, 0);
    // One line buffer and one sample buffer for the whole log.
    let mut line: Vec<u8> = Vec::new();
    let mut sample: Vec<f64> = Vec::new();
    let mut rows = 0;
    loop {
        line.clear();
        if input.read_until(b'\n', &mut line).map_err(unreadable)? == 0 {
            break;
        }
        if line.last() == Some(&b'\n') {
            line.pop();
        }
        line_no += 1;
        let start = offset;
        offset += line.len() + 1;
        let Ok(text) = std::str::from_utf8(&line) else {
            let d = Diagnostic::new(codes::BAD_TRACE, Span::new(start, start + line.len()), "this line is not UTF-8 text");
            return Err(TraceError { diagnostic: d, excerpt: Some((line_no, start, String::from_utf8_lossy(&line).into_owned())) });
        };
        let text = text.trim_end_matches('\r');
        let at = |d: Diagnostic| TraceError { diagnostic: d, excerpt: Some((line_no, start, text.to_string())) };
        let (read, row_time) = match (&mut objects, &mut reader) {
            (Some(r), _) => (r.row_into(text, start, &mut sample).map_err(at)?, r.time()),
            (None, None) if text.trim().is_empty() => (false, None),
            (None, None) => {
                reader = Some(csv::Reader::with_time(text, start, &fields.states, time).map_err(at)?);
                (false, None)
            }
            (None, Some(r)) => (r.row_into(text, start, &mut sample).map_err(at)?, r.time()),
        };
        if read {
            rows += 1;
            if sink(Row { index: rows - 1, time: row_time, values: &sample }).is_break() {
                return Ok(Read { rows, clock: Clock::Seconds });
            }
        }
    }
    match (objects.is_some(), reader.is_some(), rows) {
        (true, _, 0) => Err(jsonl::no_samples(offset.saturating_sub(1)).into()),
        (false, false, _) => Err(csv::empty().into()),
        (false, true, 0) => Err(csv::no_samples(offset.saturating_sub(1)).into()),
        _ => Ok(Read { rows, clock: Clock::Seconds }),
    }
}
