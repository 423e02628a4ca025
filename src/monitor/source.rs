//! Logs of any format as one stream of rows: which format a path is, where each
//! state (and the time) is read from, and the row-by-row reading of the text
//! formats. The binary formats are in [`super::columnar`]. The caller opens the
//! file: the readers take anything that reads.

use std::ops::ControlFlow;

use super::resample::{Gap, Method, StreamsStart};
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
    /// A ROS 2 bag (an MCAP file, a `.db3`, or a rosbag2 directory), read by topic.
    Bag,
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
            "mcap" | "db3" => Format::Bag,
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

impl Fields {
    /// Each state read from the field `map` gives it (`x=pose_x,y=pose.y`, the
    /// command line's `--map`), else from a field of its own name.
    pub fn mapped(states: &[String], map: Option<&str>, time: Option<String>) -> Result<Fields, Diagnostic> {
        let mut fields = states.to_vec();
        for entry in map.into_iter().flat_map(|m| m.split(',')).map(str::trim).filter(|e| !e.is_empty()) {
            let Some((state, field)) = entry.split_once('=') else {
                return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: expected STATE=FIELD")).help("e.g. --map x=pose.x,y=pose.y"));
            };
            let (state, field) = (state.trim(), field.trim());
            match states.iter().position(|s| s == state) {
                Some(i) if !field.is_empty() => fields[i] = field.to_string(),
                Some(_) => return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: the field is empty"))),
                None => return Err(Diagnostic::unlocated(codes::USAGE, format!("--map {entry}: `{state}` is not a state of the model")).help(format!("the states are: {}", states.join(", ")))),
            }
        }
        Ok(Fields { states: fields, time })
    }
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
    /// Another row is already at hand: a consumer that batches work may wait
    /// for it. A row without (the last of what the reader has read so far, as
    /// when a live log pauses) is the time to catch up.
    pub more: bool,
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
#[derive(Debug, Clone, PartialEq)]
pub struct Read {
    /// Rows read.
    pub rows: usize,
    /// What its time column counts.
    pub clock: Clock,
    /// A reader that put its rows on the grid itself (a bag, topic by topic).
    pub streams: Option<Aligned>,
}

/// A column (or field path) of a log, as `stlc inspect` lists it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ColumnInfo {
    /// Its name, or dotted path, as `--map` and `--time` take it.
    pub name: String,
    /// Its type (Parquet's, Arrow's), or for text logs what its values are.
    pub kind: String,
    /// Every value reads as a number (a state or a time may be mapped to it).
    pub numeric: bool,
}

/// What `stlc inspect` says of a log that is not a bag: its rows and columns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogInfo {
    /// The log's format.
    pub format: &'static str,
    /// Rows (samples) in it.
    pub rows: usize,
    /// Its columns, in order (for JSON Lines: every field path any row has).
    pub columns: Vec<ColumnInfo>,
}

/// The columns and rows of a CSV or JSON Lines log (read to the end: a
/// column is numeric when every row's value is a number).
pub fn inspect_text(input: impl std::io::Read, jsonl: bool) -> Result<LogInfo, TraceError> {
    use std::io::BufRead;
    let mut lines = std::io::BufReader::new(input).lines();
    let mut rows = 0usize;
    let mut columns: Vec<ColumnInfo> = Vec::new();
    let io = |e: std::io::Error| TraceError::from(Diagnostic::unlocated(codes::IO, format!("cannot read the log: {e}")));
    if jsonl {
        fn walk(v: &serde_json::Value, prefix: &str, out: &mut Vec<(String, bool)>) {
            match v {
                serde_json::Value::Object(o) => {
                    for (k, v) in o {
                        walk(v, &if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, out);
                    }
                }
                other => out.push((prefix.to_string(), matches!(other, serde_json::Value::Number(_) | serde_json::Value::Bool(_)))),
            }
        }
        let mut leaves = Vec::new();
        for (n, line) in lines.enumerate() {
            let line = line.map_err(io)?;
            if line.trim().is_empty() {
                continue;
            }
            let v: serde_json::Value = serde_json::from_str(&line).map_err(|e| unlocated(format!("line {}: not JSON: {e}", n + 1)))?;
            leaves.clear();
            walk(&v, "", &mut leaves);
            for (name, numeric) in leaves.drain(..) {
                match columns.iter_mut().find(|c| c.name == name) {
                    Some(c) => c.numeric &= numeric,
                    None => columns.push(ColumnInfo { name, kind: String::new(), numeric: numeric && rows == 0 }),
                }
            }
            rows += 1;
        }
    } else {
        let Some(header) = lines.next().transpose().map_err(io)? else {
            return Err(unlocated("the log is empty: no header row".into()));
        };
        columns = csv::cells(&header).into_iter().map(|c| ColumnInfo { name: c.to_string(), kind: String::new(), numeric: true }).collect();
        for line in lines {
            let line = line.map_err(io)?;
            if line.trim().is_empty() {
                continue;
            }
            for (c, v) in columns.iter_mut().zip(csv::cells(&line)) {
                c.numeric &= csv::decimal(v).is_ok();
            }
            rows += 1;
        }
    }
    for c in &mut columns {
        c.kind = if c.numeric { "number" } else { "text" }.to_string();
    }
    Ok(LogInfo { format: if jsonl { "jsonl" } else { "csv" }, rows, columns })
}

/// How a reader that aligns its rows itself did it.
#[derive(Debug, Clone, PartialEq)]
pub struct Aligned {
    /// Hold or linear.
    pub method: Method,
    /// Where its grid began (`None`: it never did).
    pub start: Option<StreamsStart>,
    /// The gap that ended the monitored part, if one did.
    pub gap: Option<Gap>,
    /// Where the recording was cut short (a recorder that crashed), if it was.
    pub cut: Option<RecordingCut>,
}

/// A recording that ends before its end (a recorder stopped without closing
/// the file): read up to its last complete record.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RecordingCut {
    /// The file that ends early.
    pub file: String,
    /// Its length up to the last complete record.
    pub byte: u64,
    /// The log time of the last message read from it (s since the epoch).
    pub last_message: Option<f64>,
    /// What is cut off (a chunk, a record's header, the footer).
    pub what: String,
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

impl TraceError {
    /// What the diagnostic's spans point into, for rendering: the excerpt of a
    /// text log (`name` is the log's name in reports).
    pub fn source<'a>(&'a self, name: &'a str) -> Option<crate::diagnostics::Source<'a>> {
        self.excerpt.as_ref().map(|(line, offset, text)| crate::diagnostics::Source { name, text, first_line: line - 1, offset: *offset })
    }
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

/// Read a CSV or (`jsonl`) JSON Lines log, handing each row to `sink` until it
/// breaks. The input is read in chunks of 64 KiB (or what a pipe has), split
/// into lines with `memchr`; a row is marked `more` while another of the same
/// chunk follows it.
pub fn read_text(mut input: impl std::io::Read, jsonl: bool, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<Read, TraceError> {
    let unreadable = |e: std::io::Error| TraceError { diagnostic: Diagnostic::unlocated(codes::IO, format!("cannot read the log: {e}")), excerpt: None };
    let mut lines = Lines::new(jsonl, fields);
    let mut buf = vec![0u8; 1 << 16];
    // buf[..filled] is read; it starts at byte `offset` of the log.
    let (mut filled, mut offset) = (0, 0);
    loop {
        if filled == buf.len() {
            // A line longer than the buffer.
            if buf.len() >= MAX_LINE {
                let d = Diagnostic::new(codes::BAD_TRACE, Span::new(offset, offset + filled), format!("line {} is longer than {} MiB", lines.line_no + 1, MAX_LINE >> 20));
                return Err(d.label("no line break here").into());
            }
            buf.resize(2 * buf.len(), 0);
        }
        let got = match input.read(&mut buf[filled..]) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(unreadable(e)),
        };
        filled += got;
        // Whole lines only (up to the last line break), but all of it at the end.
        let end = if got == 0 { filled } else { memchr::memrchr(b'\n', &buf[..filled]).map_or(0, |i| i + 1) };
        // One UTF-8 check for all of them; a bad byte ends the log at its line.
        let (text, bad) = match std::str::from_utf8(&buf[..end]) {
            Ok(text) => (text, false),
            Err(e) => (std::str::from_utf8(&buf[..e.valid_up_to()]).unwrap_or_default(), true),
        };
        let mut start = 0;
        // Past the end only after a last line without a line break.
        while start <= text.len() {
            let stop = memchr::memchr(b'\n', &text.as_bytes()[start..]).map_or(text.len(), |i| start + i);
            if bad && stop == text.len() {
                let _ = lines.deliver_held(false, sink);
                let line = &buf[start..memchr::memchr(b'\n', &buf[start..end]).map_or(end, |i| start + i)];
                return Err(not_utf8(line, text.len() - start, offset + start, lines.line_no + 1));
            }
            if start >= text.len() {
                break;
            }
            match lines.line(&text[start..stop], offset + start, sink) {
                Ok(flow) if flow.is_break() => return Ok(lines.read()),
                Ok(_) => {}
                Err(e) => {
                    // The rows before the bad line are monitored all the same.
                    let _ = lines.deliver_held(false, sink);
                    return Err(e);
                }
            }
            start = stop + 1;
        }
        if lines.deliver_held(false, sink).is_break() || got == 0 {
            // A last line without a line break ends where its break would be.
            return lines.end(offset + filled + usize::from(got == 0 && filled > 0));
        }
        buf.copy_within(end..filled, 0);
        filled -= end;
        offset += end;
    }
}

/// Line `line_no` (starting at byte `at` of the log), whose first `valid`
/// bytes are UTF-8 and the next are not, as an error: the span is the first
/// bad byte, and the excerpt is the line as text, the valid part as it is and
/// the rest with bad bytes and control characters written `\xNN`, so that
/// the excerpt is readable and the span's offsets mean the same in both.
fn not_utf8(line: &[u8], valid: usize, at: usize, line_no: usize) -> TraceError {
    use std::fmt::Write;
    let (good, rest) = line.split_at(valid.min(line.len()));
    let mut excerpt = String::from_utf8_lossy(good).into_owned();
    for chunk in rest.utf8_chunks() {
        for c in chunk.valid().chars() {
            if c.is_control() && c != '\t' {
                let _ = write!(excerpt, "\\x{:02X}", c as u32);
            } else {
                excerpt.push(c);
            }
        }
        for b in chunk.invalid() {
            let _ = write!(excerpt, "\\x{b:02X}");
        }
    }
    let first = rest.first().copied().unwrap_or_default();
    let column = String::from_utf8_lossy(good).chars().count() + 1;
    let span = Span::new(at + valid, at + valid + 1);
    let d = Diagnostic::new(codes::BAD_TRACE, span, format!("line {line_no} is not UTF-8 text: byte 0x{first:02X} at column {column}"))
        .label("not UTF-8")
        .help("logs are UTF-8 text (CSV, JSON Lines) or Parquet and Arrow files; re-encode the file, e.g. `iconv -f UTF-16 -t UTF-8`");
    TraceError { diagnostic: d, excerpt: Some((line_no, at, excerpt)) }
}

/// The longest line of a text log.
const MAX_LINE: usize = 16 << 20;

/// The line-by-line state of [`read_text`]: the reader (made from the CSV
/// header), and the last row read, held back until the next one shows whether
/// another is at hand.
struct Lines<'f> {
    fields: &'f Fields,
    csv: Option<csv::Reader>,
    objects: Option<jsonl::Reader>,
    line_no: usize,
    rows: usize,
    /// The held row's values and time, and the buffer the next row is read into.
    held: Option<Option<f64>>,
    sample: Vec<f64>,
    next: Vec<f64>,
}

impl<'f> Lines<'f> {
    fn new(jsonl: bool, fields: &'f Fields) -> Self {
        let objects = jsonl.then(|| jsonl::Reader::with_time(&fields.states, fields.time.as_deref()));
        Lines { fields, csv: None, objects, line_no: 0, rows: 0, held: None, sample: Vec::new(), next: Vec::new() }
    }

    /// One line (without its `\n`) starting at byte `start` of the log.
    fn line(&mut self, text: &str, start: usize, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<ControlFlow<()>, TraceError> {
        self.line_no += 1;
        let line_no = self.line_no;
        let text = text.trim_end_matches('\r');
        let at = |d: Diagnostic| TraceError { diagnostic: d, excerpt: Some((line_no, start, text.to_string())) };
        let (read, time) = match (&mut self.objects, &mut self.csv) {
            (Some(r), _) => (r.row_into(text, start, &mut self.next).map_err(at)?, r.time()),
            (None, None) if text.trim().is_empty() => (false, None),
            (None, None) => {
                self.csv = Some(csv::Reader::with_time(text, start, &self.fields.states, self.fields.time.as_deref()).map_err(at)?);
                (false, None)
            }
            (None, Some(r)) => (r.row_into(text, start, &mut self.next).map_err(at)?, r.time()),
        };
        if !read {
            return Ok(ControlFlow::Continue(()));
        }
        // This row follows the held one: that one had more at hand.
        let flow = self.deliver_held(true, sink);
        std::mem::swap(&mut self.sample, &mut self.next);
        self.held = Some(time);
        Ok(flow)
    }

    /// Hand the held row (if any) to `sink`.
    fn deliver_held(&mut self, more: bool, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> ControlFlow<()> {
        match self.held.take() {
            Some(time) => {
                self.rows += 1;
                sink(Row { index: self.rows - 1, time, values: &self.sample, more })
            }
            None => ControlFlow::Continue(()),
        }
    }

    fn read(&self) -> Read {
        Read { rows: self.rows, clock: Clock::Seconds, streams: None }
    }

    /// The log ended at byte `end`.
    fn end(&self, end: usize) -> Result<Read, TraceError> {
        match (self.objects.is_some(), self.csv.is_some(), self.rows) {
            (true, _, 0) => Err(jsonl::no_samples(end.saturating_sub(1)).into()),
            (false, false, _) => Err(csv::empty().into()),
            (false, true, 0) => Err(csv::no_samples(end.saturating_sub(1)).into()),
            _ => Ok(self.read()),
        }
    }
}

/// Rows handed from a reader thread to the monitor a batch at a time.
#[derive(Default)]
struct Batch {
    first: usize,
    values: Vec<f64>,
    times: Vec<Option<f64>>,
    more: Vec<bool>,
}

/// Rows per batch, at most: a batch also ends where the reader had nothing more at hand.
const BATCH: usize = 1024;

/// [`read_text`] or a columnar reader run on a thread of its own, its rows handed
/// to `sink` on this one: reading and parsing a log and monitoring it then take
/// a core each. The rows, their `more` marks and the result are those of `read`
/// alone; a `sink` that breaks stops the reader.
pub fn read_ahead<R>(read: R, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<Read, TraceError>
where
    R: FnOnce(&mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<Read, TraceError> + Send,
{
    let (batches, received) = std::sync::mpsc::sync_channel::<Batch>(4);
    std::thread::scope(|scope| {
        let reader = scope.spawn(move || {
            let mut batch = Batch::default();
            let result = read(&mut |row| {
                if batch.more.is_empty() {
                    batch.first = row.index;
                }
                batch.values.extend_from_slice(row.values);
                batch.times.push(row.time);
                batch.more.push(row.more);
                if batch.more.len() >= BATCH || !row.more {
                    // The monitor stopped listening: stop reading.
                    if batches.send(std::mem::take(&mut batch)).is_err() {
                        return ControlFlow::Break(());
                    }
                }
                ControlFlow::Continue(())
            });
            if !batch.more.is_empty() {
                let _ = batches.send(batch);
            }
            result
        });
        'batches: for batch in &received {
            let dim = batch.values.len() / batch.more.len().max(1);
            for (i, (time, more)) in batch.times.iter().zip(&batch.more).enumerate() {
                if sink(Row { index: batch.first + i, time: *time, values: &batch.values[i * dim..(i + 1) * dim], more: *more }).is_break() {
                    break 'batches;
                }
            }
        }
        drop(received);
        reader.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}
