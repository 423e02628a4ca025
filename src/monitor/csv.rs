//! Traces as CSV: a header row naming columns, one row per sample. Columns named
//! after the model's states are read (in any order; extra columns are ignored); a
//! `k` column, if present, must count 0, 1, 2, …, and a `t` column must increase.

use crate::diagnostics::{codes, Diagnostic};
use crate::syntax::span::Span;

/// Samples in the model's state order.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub samples: Vec<Vec<f64>>,
}

/// A field of a CSV line with its byte span in the text.
fn fields(line: &str, offset: usize) -> Vec<(&str, Span)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in line.char_indices().chain(std::iter::once((line.len(), ','))) {
        if c == ',' {
            let raw = &line[start..i];
            let trimmed = raw.trim();
            let lead = raw.len() - raw.trim_start().len();
            let s = offset + start + lead;
            out.push((trimmed, Span::new(s, s + trimmed.len())));
            start = i + 1;
        }
    }
    out
}

fn err(span: Span, message: String) -> Diagnostic {
    Diagnostic::new(codes::BAD_TRACE, span, message)
}

/// Parse `text` for a model with `states`.
pub fn parse(text: &str, states: &[String]) -> Result<Trace, Diagnostic> {
    let mut lines = text.split_inclusive('\n').scan(0usize, |pos, l| {
        let start = *pos;
        *pos += l.len();
        Some((start, l.trim_end_matches(['\n', '\r'])))
    });
    let (header_at, header) = loop {
        match lines.next() {
            Some((at, l)) if !l.trim().is_empty() => break (at, l),
            Some(_) => continue,
            None => return Err(err(Span::new(0, 0), "the trace is empty: it needs a header row naming the state variables".into())),
        }
    };
    let header = fields(header, header_at);
    let mut columns = Vec::new();
    for s in states {
        match header.iter().position(|(h, _)| h == s) {
            Some(c) => columns.push(c),
            None => {
                let names: Vec<&str> = header.iter().map(|(h, _)| *h).collect();
                return Err(err(Span::new(header_at, header_at + header.last().map_or(0, |(_, sp)| sp.end - header_at)), format!("the trace has no column `{s}`"))
                    .label(format!("columns: {}", names.join(", ")))
                    .help(format!("the header must name every state of the model: {}", states.join(", "))));
            }
        }
    }
    let k_col = header.iter().position(|(h, _)| *h == "k");
    let t_col = header.iter().position(|(h, _)| *h == "t");
    let mut samples = Vec::new();
    let mut last_t = f64::NEG_INFINITY;
    for (at, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let row = fields(line, at);
        if row.len() != header.len() {
            return Err(err(Span::new(at, at + line.len()), format!("this row has {} fields; the header has {}", row.len(), header.len())).label("ragged row"));
        }
        let number = |c: usize| -> Result<f64, Diagnostic> {
            let (cell, span) = row[c];
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(err(span, format!("`{cell}` in column `{}` is not a finite number", header[c].0)).label("NaN and infinities are not samples")),
                Err(_) => Err(err(span, format!("`{cell}` in column `{}` is not a number", header[c].0)).label("expected a decimal number")),
            }
        };
        if let Some(c) = k_col {
            let k = number(c)?;
            if k != samples.len() as f64 {
                return Err(err(row[c].1, format!("column `k` must count 0, 1, 2, …: expected {}, found {k}", samples.len())).label("discrete time steps, one per row"));
            }
        }
        if let Some(c) = t_col {
            let t = number(c)?;
            if t <= last_t {
                return Err(err(row[c].1, format!("column `t` must increase: {t} follows {last_t}")).label("not after the previous row"));
            }
            last_t = t;
        }
        samples.push(columns.iter().map(|c| number(*c)).collect::<Result<Vec<f64>, Diagnostic>>()?);
    }
    if samples.is_empty() {
        return Err(err(Span::new(text.len(), text.len()), "the trace has a header but no samples".into()));
    }
    Ok(Trace { samples })
}
