//! Traces as CSV: a header row naming columns, one row per sample. Columns named
//! after the model's states are read (in any order; extra columns are ignored); a
//! `k` column, if present, must count 0, 1, 2, …, and a `t` column must increase.
//! With a named time column ([`Reader::with_time`]) rows are timestamped samples
//! instead, aligned to the step grid by [`crate::monitor::align`].

use crate::diagnostics::{codes, Diagnostic};
use crate::span::Span;

/// Samples in the model's state order.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// One row per step, the model's states in declaration order.
    pub samples: Vec<Vec<f64>>,
}

/// A field of a CSV line with its byte span in the text.
fn fields(line: &str, offset: usize) -> Vec<(&str, Span)> {
    let mut spans = Vec::new();
    field_spans(line, offset, &mut spans);
    spans.into_iter().map(|sp| (&line[sp.start - offset..sp.end - offset], sp)).collect()
}

/// The cells of a CSV line, trimmed, as the reader splits them.
pub fn cells(line: &str) -> Vec<&str> {
    fields(line, 0).into_iter().map(|(cell, _)| cell).collect()
}

/// The spans of the fields of `line` (trimmed; `line` begins at byte `offset`)
/// into `out`, cleared first: the streaming reader reuses one buffer for every
/// row.
fn field_spans(line: &str, offset: usize, out: &mut Vec<Span>) {
    out.clear();
    for (start, end) in field_ranges(line.as_bytes()) {
        if untrimmed(&line.as_bytes()[start..end]) {
            out.push(Span::new(offset + start, offset + end));
        } else {
            let raw = &line[start..end];
            let lead = raw.len() - raw.trim_start().len();
            let len = raw.trim().len();
            out.push(Span::new(offset + start + lead, offset + start + lead + len));
        }
    }
}

/// The byte ranges of a line's comma-separated fields. Commas are ASCII, so
/// splitting bytes is splitting characters; one memchr scan finds them all.
fn field_ranges(bytes: &[u8]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut commas = memchr::memchr_iter(b',', bytes);
    let mut next = Some(0);
    std::iter::from_fn(move || {
        let start = next?;
        let end = commas.next().unwrap_or(bytes.len());
        next = (end < bytes.len()).then_some(end + 1);
        Some((start, end))
    })
}

/// A cell with nothing to trim, as most are: no space and no non-ASCII byte
/// (which might be Unicode whitespace) at either end.
fn untrimmed(cell: &[u8]) -> bool {
    let plain = |b: Option<&u8>| b.is_none_or(|b| !b.is_ascii_whitespace() && b.is_ascii());
    plain(cell.first()) && plain(cell.last())
}

/// `text` as `str::parse::<f64>` reads it, faster for the usual cells: a plain
/// decimal (`-12.345`) of at most 19 digits whose digits make an integer m ≤ 2⁵³
/// with at most 22 after the point is m / 10^f, one correctly rounded division
/// of two exact doubles (Clinger's fast path), so the same double `parse` gives.
/// Anything else is handed to `parse`, at once when the text is too long for
/// the fast path (18 characters and more, as full-precision logs write their
/// numbers: 17 digits make m > 2⁵³ unless they start with zeros).
pub fn decimal(text: &str) -> Result<f64, std::num::ParseFloatError> {
    const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
    let bytes = text.as_bytes();
    let (negative, digits) = match bytes.first() {
        Some(b'-') => (true, &bytes[1..]),
        Some(b'+') => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    if digits.len() > 17 {
        return text.parse();
    }
    // Digits, an optional point, digits; m wraps past 19 digits, which are refused.
    let mut m = 0u64;
    let mut i = 0;
    let mut run = |i: &mut usize| {
        let start = *i;
        while let Some(d) = digits.get(*i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d <= 9) {
            m = m.wrapping_mul(10).wrapping_add(u64::from(d));
            *i += 1;
        }
        *i - start
    };
    let whole = run(&mut i);
    let after_point = match digits.get(i) {
        Some(b'.') => {
            i += 1;
            run(&mut i)
        }
        _ => 0,
    };
    let count = whole + after_point;
    if i != digits.len() || count == 0 || count > 19 || m > 1 << 53 || after_point >= POW10.len() {
        return text.parse();
    }
    let v = m as f64 / POW10[after_point];
    Ok(if negative { -v } else { v })
}

fn err(span: Span, message: String) -> Diagnostic {
    Diagnostic::new(codes::BAD_TRACE, span, message)
}

/// A CSV trace read one line at a time (for streaming); [`parse`] reads a whole text.
pub struct Reader {
    header: Vec<String>,
    columns: Vec<usize>,
    k_col: Option<usize>,
    t_col: Option<usize>,
    last_t: f64,
    /// The named time column (`--time`): its value is the row's time, not checked here.
    time_col: Option<usize>,
    time: Option<f64>,
    rows: usize,
    /// The current row's field spans (a buffer reused from row to row).
    cells: Vec<Span>,
    /// Per header column, what it is read for (the fast path's map).
    slots: Vec<Slot>,
}

/// What a column is read for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Slot {
    Ignored,
    /// Into the sample at `i`: a state (i below the state count), or the time.
    Value(usize),
}

impl Reader {
    /// Start from the header line, which begins at byte `offset` of the text.
    pub fn new(header: &str, offset: usize, states: &[String]) -> Result<Reader, Diagnostic> {
        Reader::with_time(header, offset, states, None)
    }

    /// [`Reader::new`] for a log whose rows carry their time in column `time`
    /// (seconds): [`Reader::time`] gives it for each row.
    pub fn with_time(header: &str, offset: usize, states: &[String], time: Option<&str>) -> Result<Reader, Diagnostic> {
        let cells = fields(header, offset);
        let time_col = match time {
            None => None,
            Some(name) => match cells.iter().position(|(h, _)| *h == name) {
                Some(c) => Some(c),
                None => {
                    let names: Vec<&str> = cells.iter().map(|(h, _)| *h).collect();
                    return Err(err(Span::new(offset, offset + header.len()), format!("the trace has no time column `{name}`")).label(format!("columns: {}", names.join(", "))).help("name the time column as the header row does"));
                }
            },
        };
        let mut columns = Vec::new();
        for s in states {
            match cells.iter().position(|(h, _)| h == s) {
                Some(c) => columns.push(c),
                None => {
                    let names: Vec<&str> = cells.iter().map(|(h, _)| *h).collect();
                    return Err(err(Span::new(offset, offset + header.len()), format!("the trace has no column `{s}`"))
                        .label(format!("columns: {}", names.join(", ")))
                        .help(format!("the header must name every state of the model: {}", states.join(", "))));
                }
            }
        }
        let k_col = cells.iter().position(|(h, _)| *h == "k").filter(|_| time_col.is_none());
        let t_col = cells.iter().position(|(h, _)| *h == "t").filter(|_| time_col.is_none());
        // The fast path reads the states and the time, each from a column of its
        // own; `k` and `t` (checked row by row) and shared columns take the
        // general path.
        let mut slots = vec![Slot::Ignored; cells.len()];
        for (i, c) in columns.iter().chain(&time_col).enumerate() {
            if slots[*c] == Slot::Ignored {
                slots[*c] = Slot::Value(i);
            }
        }
        let fast = k_col.is_none() && t_col.is_none() && columns.iter().chain(&time_col).enumerate().all(|(i, c)| slots[*c] == Slot::Value(i));
        Ok(Reader {
            // With a time column the rows are samples, not steps: `k` and `t`
            // are then ordinary columns.
            k_col,
            t_col,
            time_col,
            time: None,
            header: cells.iter().map(|(h, _)| h.to_string()).collect(),
            columns,
            last_t: f64::NEG_INFINITY,
            rows: 0,
            cells: Vec::new(),
            slots: if fast { slots } else { Vec::new() },
        })
    }

    /// Samples read so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The last row's time, with a time column.
    pub fn time(&self) -> Option<f64> {
        self.time
    }

    /// The sample on `line` (which begins at byte `offset`), or `None` for a blank line.
    pub fn row(&mut self, line: &str, offset: usize) -> Result<Option<Vec<f64>>, Diagnostic> {
        let mut sample = Vec::new();
        Ok(self.row_into(line, offset, &mut sample)?.then_some(sample))
    }

    /// [`Reader::row`] into `sample` (cleared first), without allocating: `false`
    /// for a blank line.
    pub fn row_into(&mut self, line: &str, offset: usize, sample: &mut Vec<f64>) -> Result<bool, Diagnostic> {
        if self.fast_row(line, sample) {
            return Ok(true);
        }
        if line.trim().is_empty() {
            return Ok(false);
        }
        let mut cells = std::mem::take(&mut self.cells);
        field_spans(line, offset, &mut cells);
        let result = self.sample_from(&cells, line, offset, sample);
        self.cells = cells;
        result
    }

    /// The usual row, read without spans: every cell well-formed and the count
    /// right. `false` (nothing taken) sends the row to the general path, which
    /// reads it the same way or says what is wrong.
    fn fast_row(&mut self, line: &str, sample: &mut Vec<f64>) -> bool {
        if self.slots.is_empty() || line.is_empty() {
            return false;
        }
        let states = self.columns.len();
        // States straight into `sample`, then the time.
        sample.clear();
        sample.resize(states + 1, 0.0);
        let mut fields = 0;
        for (start, end) in field_ranges(line.as_bytes()) {
            match self.slots.get(fields) {
                None => return false,
                Some(Slot::Value(i)) => {
                    let cell = &line[start..end];
                    match decimal(cell) {
                        Ok(v) if v.is_finite() && untrimmed(cell.as_bytes()) => sample[*i] = v,
                        _ => return false,
                    }
                }
                Some(Slot::Ignored) => {}
            }
            fields += 1;
        }
        if fields != self.slots.len() {
            return false;
        }
        if self.time_col.is_some() {
            self.time = Some(sample[states]);
        }
        sample.truncate(states);
        self.rows += 1;
        true
    }

    fn sample_from(&mut self, cells: &[Span], line: &str, offset: usize, sample: &mut Vec<f64>) -> Result<bool, Diagnostic> {
        if cells.len() != self.header.len() {
            return Err(err(Span::new(offset, offset + line.len()), format!("this row has {} fields; the header has {}", cells.len(), self.header.len())).label("ragged row"));
        }
        let header = &self.header;
        let number = |c: usize| -> Result<f64, Diagnostic> {
            let span = cells[c];
            let cell = &line[span.start - offset..span.end - offset];
            match decimal(cell) {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(err(span, format!("`{cell}` in column `{}` is not a finite number", header[c])).label("NaN and infinities are not samples")),
                Err(_) => Err(err(span, format!("`{cell}` in column `{}` is not a number", header[c])).label("expected a decimal number")),
            }
        };
        if let Some(c) = self.k_col {
            let k = number(c)?;
            if k != self.rows as f64 {
                return Err(err(cells[c], format!("column `k` must count 0, 1, 2, …: expected {}, found {k}", self.rows)).label("discrete time steps, one per row"));
            }
        }
        if let Some(c) = self.t_col {
            let t = number(c)?;
            if t <= self.last_t {
                return Err(err(cells[c], format!("column `t` must increase: {t} follows {}", self.last_t)).label("not after the previous row"));
            }
            self.last_t = t;
        }
        if let Some(c) = self.time_col {
            self.time = Some(number(c)?);
        }
        sample.clear();
        for c in &self.columns {
            sample.push(number(*c)?);
        }
        self.rows += 1;
        Ok(true)
    }
}

/// Lines of `text` with the byte offset each starts at, line ends removed.
fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split_inclusive('\n').scan(0usize, |pos, l| {
        let start = *pos;
        *pos += l.len();
        Some((start, l.trim_end_matches(['\n', '\r'])))
    })
}

/// Parse a whole trace `text` for a model with `states`.
pub fn parse(text: &str, states: &[String]) -> Result<Trace, Diagnostic> {
    let mut lines = lines(text);
    let mut reader = loop {
        match lines.next() {
            Some((at, l)) if !l.trim().is_empty() => break Reader::new(l, at, states)?,
            Some(_) => continue,
            None => return Err(empty()),
        }
    };
    let mut samples = Vec::new();
    for (at, line) in lines {
        if let Some(s) = reader.row(line, at)? {
            samples.push(s);
        }
    }
    if samples.is_empty() {
        return Err(no_samples(text.len()));
    }
    Ok(Trace { samples })
}

/// The error for a trace with no header.
pub fn empty() -> Diagnostic {
    err(Span::new(0, 0), "the trace is empty: it needs a header row naming the state variables".into())
}

/// The error for a trace with a header and nothing else (`end`: where the text ends).
pub fn no_samples(end: usize) -> Diagnostic {
    err(Span::new(end, end), "the trace has a header but no samples".into())
}
