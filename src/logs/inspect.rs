//! What a log holds, for `stlc inspect` and `stlc.inspect`: a text or
//! columnar log's rows and columns; a bag's topics are listed by
//! [`super::bag::inspect`].

use super::contract::{unlocated, TraceError};
use super::text::csv;
use crate::diagnostics::{codes, Diagnostic};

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
