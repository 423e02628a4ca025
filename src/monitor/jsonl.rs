//! JSON Lines traces: one JSON object per line, one line per time step. Each
//! state is read from a field of the same name, or from the dotted path a
//! mapping gives (`pose.x` is the field `x` of the object `pose`). A missing
//! field, a `null` or a value that is not a number is an error (E0501) naming
//! the row and the path, never a skipped sample.

use crate::diagnostics::{codes, Diagnostic};
use crate::span::Span;

/// Reads samples from JSON Lines, one line at a time (for streaming).
pub struct Reader {
    /// Per state, the path of its field, split at the dots.
    paths: Vec<Vec<String>>,
    /// Per state, the path as written, for messages.
    names: Vec<String>,
    rows: usize,
}

fn err(span: Span, message: String) -> Diagnostic {
    Diagnostic::new(codes::BAD_TRACE, span, message)
}

impl Reader {
    /// A reader of the states' fields: `fields[i]` is the (dotted) path of state `i`.
    pub fn new(fields: &[String]) -> Reader {
        Reader { paths: fields.iter().map(|f| f.split('.').map(str::to_string).collect()).collect(), names: fields.to_vec(), rows: 0 }
    }

    /// Samples read so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The sample on `line` (which begins at byte `offset`) into `sample`;
    /// `false` for a blank line.
    pub fn row_into(&mut self, line: &str, offset: usize, sample: &mut Vec<f64>) -> Result<bool, Diagnostic> {
        if line.trim().is_empty() {
            return Ok(false);
        }
        let whole = Span::new(offset, offset + line.len());
        let row = self.rows + 1;
        let value: serde_json::Value = serde_json::from_str(line).map_err(|e| err(whole, format!("row {row} is not JSON: {e}")).label("one JSON object per line"))?;
        if !value.is_object() {
            return Err(err(whole, format!("row {row} is not a JSON object")).label("one object per line, with a field per state"));
        }
        sample.clear();
        for (path, name) in self.paths.iter().zip(&self.names) {
            let mut at = &value;
            for key in path {
                match at.get(key) {
                    Some(v) => at = v,
                    None => return Err(err(whole, format!("row {row} has no field `{name}`")).label("missing field").help("name the field with --map STATE=PATH, e.g. --map x=pose.x")),
                }
            }
            match at {
                serde_json::Value::Number(n) => match n.as_f64().filter(|v| v.is_finite()) {
                    Some(v) => sample.push(v),
                    None => return Err(err(whole, format!("`{n}` in field `{name}` of row {row} is not a finite number"))),
                },
                serde_json::Value::Null => return Err(err(whole, format!("field `{name}` of row {row} is null")).label("a missing value is not a sample")),
                other => return Err(err(whole, format!("field `{name}` of row {row} is {other}, not a number"))),
            }
        }
        self.rows += 1;
        Ok(true)
    }
}

/// The error for a JSON Lines trace without a sample (`end`: where the text ends).
pub fn no_samples(end: usize) -> Diagnostic {
    err(Span::new(end, end), "the trace has no samples: it needs one JSON object per line".into())
}
