//! `stlc inspect`'s listing of a bag: each topic with its type, encoding,
//! message count, rate, time span and numeric field paths; of any other log,
//! its rows and columns.

use crate::logs::bag::TopicInfo;
use crate::logs::inspect::LogInfo;

/// The listing as text: a line per topic, then its fields as `--map` paths.
pub fn text(name: &str, topics: &[TopicInfo]) -> String {
    let mut out = format!("{name}: {} topic{}\n", topics.len(), if topics.len() == 1 { "" } else { "s" });
    for t in topics {
        let rate = t.rate.map_or(String::new(), |r| format!(", {r:.3} Hz"));
        let span = match (t.first, t.last) {
            (Some(a), Some(b)) => format!(", {:.3} s from {a}", b - a),
            _ => String::new(),
        };
        out.push_str(&format!("\n{}  {} ({}, {}): {} message{}{rate}{span}\n", t.topic, t.message_type, t.encoding, t.schema_encoding, t.messages, if t.messages == 1 { "" } else { "s" }));
        if let Some(note) = &t.note {
            out.push_str(&format!("  fields not listed: {note}\n"));
        }
        for f in &t.fields {
            out.push_str(&format!("  {}.{f}\n", t.topic));
        }
    }
    out
}

/// The listing as JSON.
pub fn json(name: &str, topics: &[TopicInfo]) -> String {
    serde_json::to_string_pretty(&serde_json::json!({ "log": name, "topics": topics })).unwrap_or_default() + "\n"
}

/// A log's columns as text: the numeric ones first (what `--map` and
/// `--time` may name), then the rest.
pub fn log_text(name: &str, info: &LogInfo) -> String {
    let mut out = format!("{name}: {} log, {} row{}, {} column{}\n", info.format, info.rows, if info.rows == 1 { "" } else { "s" }, info.columns.len(), if info.columns.len() == 1 { "" } else { "s" });
    let (numeric, other): (Vec<_>, Vec<_>) = info.columns.iter().partition(|c| c.numeric);
    if !numeric.is_empty() {
        out.push_str("\nnumeric (a state or the time may be read from these):\n");
        for c in numeric {
            out.push_str(&format!("  {}  {}\n", c.name, c.kind));
        }
    }
    if !other.is_empty() {
        out.push_str("\nnot numeric:\n");
        for c in other {
            out.push_str(&format!("  {}  {}\n", c.name, c.kind));
        }
    }
    out
}

/// A log's columns as JSON.
pub fn log_json(name: &str, info: &LogInfo) -> String {
    serde_json::to_string_pretty(&serde_json::json!({ "log": name, "format": info.format, "rows": info.rows, "columns": info.columns })).unwrap_or_default() + "\n"
}
