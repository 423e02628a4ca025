//! The text formats, CSV and JSON Lines, read row by row as they stream in:
//! the input is read in chunks, split into lines, and each line parsed into
//! the mapped states' values. The caller opens the file: the readers take
//! anything that reads.

pub mod csv;
pub mod jsonl;

use std::ops::ControlFlow;

use super::contract::{Clock, Fields, Read, Sample, Sink, TraceError};
use crate::diagnostics::{codes, Diagnostic};
use crate::span::Span;

/// Read a CSV or (`jsonl`) JSON Lines log, handing each row to `sink` until it
/// breaks. The input is read in chunks of 64 KiB (or what a pipe has), split
/// into lines with `memchr`; a row is marked `more` while another of the same
/// chunk follows it.
pub fn read_text(mut input: impl std::io::Read, jsonl: bool, fields: &Fields, sink: &mut Sink<'_>) -> Result<Read, TraceError> {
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
    fn line(&mut self, text: &str, start: usize, sink: &mut Sink<'_>) -> Result<ControlFlow<()>, TraceError> {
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
    fn deliver_held(&mut self, more: bool, sink: &mut Sink<'_>) -> ControlFlow<()> {
        match self.held.take() {
            Some(time) => {
                self.rows += 1;
                sink(Sample { stream: 0, index: self.rows - 1, time, values: &self.sample, more })
            }
            None => ControlFlow::Continue(()),
        }
    }

    fn read(&self) -> Read {
        Read { samples: self.rows, clock: Clock::Seconds, cut: None }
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

