//! JSON Lines traces: one JSON object per line, one line per time step. Each
//! state is read from a field of the same name, or from the dotted path a
//! mapping gives (`pose.x` is the field `x` of the object `pose`). A missing
//! field, a `null` or a value that is not a number is an error (E0501) naming
//! the row and the path, never a skipped sample.

use crate::diagnostics::{codes, Diagnostic};
use crate::span::Span;

/// Reads samples from JSON Lines, one line at a time (for streaming).
pub struct Reader {
    /// Per state, the ways its path may name a field (see [`crate::logs::path::readings`]).
    paths: Vec<Vec<Vec<String>>>,
    /// Per state, the path as written, for messages.
    names: Vec<String>,
    /// The (dotted) path of the time field, with `--time`.
    time: Option<(Vec<Vec<String>>, String)>,
    last_time: Option<f64>,
    rows: usize,
}

fn err(span: Span, message: String) -> Diagnostic {
    Diagnostic::new(codes::BAD_TRACE, span, message)
}

impl Reader {
    /// A reader of the states' fields: `fields[i]` is the (dotted) path of state `i`.
    pub fn new(fields: &[String]) -> Reader {
        Reader::with_time(fields, None)
    }

    /// [`Reader::new`] for a log whose objects carry their time (seconds) in the
    /// field at path `time`: [`Reader::time`] gives it for each row.
    pub fn with_time(fields: &[String], time: Option<&str>) -> Reader {
        // A path that does not parse is tried as one literal key.
        let split = |f: &str| crate::logs::path::readings(f).unwrap_or_else(|_| vec![vec![f.to_string()]]);
        Reader { paths: fields.iter().map(|f| split(f)).collect(), names: fields.to_vec(), time: time.map(|t| (split(t), t.to_string())), last_time: None, rows: 0 }
    }

    /// The last row's time, with a time field.
    pub fn time(&self) -> Option<f64> {
        self.last_time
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
            sample.push(number(&value, path, name, row, whole)?);
        }
        if let Some((path, name)) = &self.time {
            self.last_time = Some(number(&value, path, name, row, whole)?);
        }
        self.rows += 1;
        Ok(true)
    }
}

/// The finite number at the first of the `readings` of a path that `value`
/// has (row `row`, spanning `whole`).
fn number(value: &serde_json::Value, readings: &[Vec<String>], name: &str, row: usize, whole: Span) -> Result<f64, Diagnostic> {
    let found = readings.iter().find_map(|keys| keys.iter().try_fold(value, |at, key| at.get(key)));
    let Some(at) = found else {
        return Err(err(whole, format!("row {row} has no field `{name}`")).label("missing field").help("map the state to the field that holds it, STATE=PATH, e.g. x=pose.x"));
    };
    match at {
        serde_json::Value::Number(n) => match n.as_f64().filter(|v| v.is_finite()) {
            Some(v) => Ok(v),
            None => Err(err(whole, format!("`{n}` in field `{name}` of row {row} is not a finite number"))),
        },
        serde_json::Value::Null => Err(err(whole, format!("field `{name}` of row {row} is null")).label("a missing value is not a sample")),
        other => Err(err(whole, format!("field `{name}` of row {row} is {other}, not a number"))),
    }
}

/// The error for a JSON Lines trace without a sample (`end`: where the text ends).
pub fn no_samples(end: usize) -> Diagnostic {
    err(Span::new(end, end), "the trace has no samples: it needs one JSON object per line".into())
}
