//! Robot recordings: ROS 2 bags in MCAP files, decoded from the schemas they
//! carry (`ros2msg` definitions, CDR messages), with no ROS installation.
//!
//! Each state is a Foxglove message path, `/odom.pose.pose.position.x`: the
//! topic up to the first `.` (or quoted, `"/a.b".x`), then fields and array
//! elements (`[0]`, `[-1]`). Every topic is its own stream at its own rate: a
//! state holds the value of its topic's latest message, and from the first
//! moment every mapped topic has had one, each message of a mapped topic is a
//! row at its time (log time, or with [`TimeSource::Header`] the message's
//! `header.stamp`), which the time grid then samples (zero-order hold).

mod cdr;
mod mcap;
mod ros2msg;

use std::collections::HashMap;
use std::io::Read;
use std::ops::ControlFlow;

use super::source::{unlocated, Clock, Fields, Read as LogRead, Row, TraceError};
use crate::diagnostics::{codes, Diagnostic};

pub use mcap::crc32;

/// Which time a message's row is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeSource {
    /// The time the recorder logged it (MCAP's log time).
    #[default]
    Log,
    /// The `header.stamp` of the message (messages without a header are an error).
    Header,
}

/// A state's place in a bag: topic and field path.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicPath {
    /// `/odom`.
    pub topic: String,
    /// `pose.pose.position.x`.
    pub path: String,
}

/// Split a message path into topic and field path.
pub fn topic_path(field: &str) -> Result<TopicPath, String> {
    let (topic, rest) = if let Some(quoted) = field.strip_prefix('"') {
        let end = quoted.find('"').ok_or_else(|| format!("`{field}`: the quoted topic has no closing `\"`"))?;
        (&quoted[..end], quoted[end + 1..].strip_prefix('.').unwrap_or(""))
    } else {
        match field.split_once('.') {
            Some((t, p)) => (t, p),
            None => (field, ""),
        }
    };
    if !topic.starts_with('/') {
        return Err(format!("`{field}` is not a message path: expected /topic.field (e.g. /odom.pose.pose.position.x)"));
    }
    if rest.is_empty() {
        return Err(format!("`{field}` names the topic `{topic}` but no field of its messages"));
    }
    Ok(TopicPath { topic: topic.to_string(), path: rest.to_string() })
}

struct Channel {
    topic: String,
    schema: ros2msg::Schema,
    plan: cdr::Plan,
    /// slot of the plan → state index (the last slot is the header stamp with TimeSource::Header)
    states: Vec<usize>,
    /// Its rows are at `header.stamp` (the plan's last slot).
    stamped: bool,
    messages: usize,
}

/// Read an MCAP bag as rows of the states `fields` maps (message paths).
pub fn read_mcap(input: impl Read, fields: &Fields, time: TimeSource, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let wanted: Vec<TopicPath> = fields.states.iter().map(|f| topic_path(f)).collect::<Result<_, _>>().map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, e).help("map each state to a message path: --map x=/odom.pose.pose.position.x")))?;
    let mut schemas: HashMap<u16, (String, String, Vec<u8>)> = HashMap::new();
    let mut channels: HashMap<u16, Option<Channel>> = HashMap::new();
    let mut topics: Vec<String> = Vec::new();
    let n = wanted.len();
    let mut values = vec![0.0; n];
    let mut seen = vec![false; n];
    let mut rows = 0usize;
    let mut failed: Option<TraceError> = None;
    let mut scratch: Vec<f64> = Vec::new();
    let result = mcap::read(input, &mut |record, at| {
        match record {
            mcap::Record::Schema { id, name, encoding, data } => {
                schemas.insert(id, (name.to_string(), encoding.to_string(), data.to_vec()));
            }
            mcap::Record::Channel { id, schema_id, topic, encoding } => {
                if !topics.iter().any(|t| t == topic) {
                    topics.push(topic.to_string());
                }
                let mapped: Vec<usize> = (0..n).filter(|i| wanted[*i].topic == topic).collect();
                if mapped.is_empty() || channels.contains_key(&id) {
                    channels.entry(id).or_insert(None);
                    return Ok(ControlFlow::Continue(()));
                }
                if encoding != "cdr" {
                    return Err(format!("topic `{topic}`: message encoding `{encoding}` is not read (ROS 2 CDR is)"));
                }
                let (name, schema_encoding, data) = schemas.get(&schema_id).ok_or_else(|| format!("topic `{topic}`: its schema (id {schema_id}) is missing from the file"))?;
                if schema_encoding != "ros2msg" {
                    return Err(format!("topic `{topic}`: schema encoding `{schema_encoding}` is not read (ros2msg is)"));
                }
                let text = std::str::from_utf8(data).map_err(|_| format!("topic `{topic}`: its schema is not UTF-8"))?;
                let schema = ros2msg::parse(name, text).map_err(|e| format!("topic `{topic}` ({name}): {e}"))?;
                let mut paths = Vec::new();
                for (slot, i) in mapped.iter().enumerate() {
                    let steps = cdr::resolve(&schema, &wanted[*i].path).map_err(|e| format!("topic `{topic}` ({name}): {e}; its numeric fields: {}", schema.numeric_paths().join(", ")))?;
                    paths.push((steps, slot));
                }
                // Messages without a header keep their log time.
                let stamped = time == TimeSource::Header && cdr::resolve(&schema, "header.stamp").map(|steps| paths.push((steps, mapped.len()))).is_ok();
                channels.insert(id, Some(Channel { topic: topic.to_string(), schema, plan: cdr::Plan::new(paths), states: mapped, stamped, messages: 0 }));
            }
            mcap::Record::Message { channel_id, log_time, data, .. } => {
                let Some(Some(ch)) = channels.get_mut(&channel_id) else { return Ok(ControlFlow::Continue(())) };
                let index = ch.messages;
                ch.messages += 1;
                let slots = ch.states.len() + usize::from(ch.stamped);
                scratch.clear();
                scratch.resize(slots, f64::NAN);
                let chunk = at.chunk.map_or(String::new(), |c| format!(", chunk {c}"));
                let stamp = format!("{}.{:09} s{chunk}", log_time / 1_000_000_000, log_time % 1_000_000_000);
                ch.plan.decode(&ch.schema, data, &mut scratch).map_err(|e| format!("topic `{}`, message {index} (log time {stamp}): {e}", ch.topic))?;
                for (slot, i) in ch.states.iter().enumerate() {
                    let v = scratch[slot];
                    if !v.is_finite() {
                        let what = if v.is_nan() { "no such element".to_string() } else { format!("{v} is not a finite number") };
                        failed = Some(unlocated(format!("topic `{}`, message {index} (log time {stamp}): `{}`: {what}", ch.topic, wanted[*i].path)));
                        return Ok(ControlFlow::Break(()));
                    }
                    values[*i] = v;
                    seen[*i] = true;
                }
                let t = if ch.stamped { scratch[slots - 1] } else { seconds(log_time) };
                if seen.iter().all(|s| *s) {
                    let flow = sink(Row { index: rows, time: Some(t), values: &values, more: true });
                    rows += 1;
                    return Ok(flow);
                }
            }
        }
        Ok(ControlFlow::Continue(()))
    });
    if let Some(e) = failed {
        return Err(e);
    }
    result.map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, e)))?;
    for w in &wanted {
        if !topics.contains(&w.topic) {
            return Err(Diagnostic::unlocated(codes::BAD_TRACE, format!("no topic `{}` in the bag", w.topic)).help(format!("its topics: {}", topics.join(", "))).into());
        }
    }
    if let Some((i, _)) = seen.iter().enumerate().find(|(_, s)| !**s) {
        return Err(unlocated(format!("topic `{}` has no message: state {} is never given a value", wanted[i].topic, fields.states[i])));
    }
    Ok(LogRead { rows, clock: Clock::Timestamp })
}

/// One topic of a bag, as `stlc inspect` lists it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TopicInfo {
    /// The topic's name.
    pub topic: String,
    /// The message type its schema names (`nav_msgs/msg/Odometry`).
    pub message_type: String,
    /// The message encoding (`cdr`) and the schema's (`ros2msg`).
    pub encoding: String,
    /// The schema's encoding.
    pub schema_encoding: String,
    /// Messages of the topic.
    pub messages: usize,
    /// Log time of the first and the last message, in seconds.
    pub first: Option<f64>,
    /// See `first`.
    pub last: Option<f64>,
    /// Messages per second over that span.
    pub rate: Option<f64>,
    /// Every numeric field path, ready for `--map` (`[i]`: any element).
    pub fields: Vec<String>,
    /// Why the fields are not listed, when they are not (a schema stlc does not read).
    pub note: Option<String>,
}

/// Every topic of an MCAP bag, with its message count, time span and numeric
/// fields, in the order the bag declares them.
pub fn inspect(input: impl Read) -> Result<Vec<TopicInfo>, TraceError> {
    let mut schemas: HashMap<u16, (String, String, Vec<u8>)> = HashMap::new();
    let mut topics: Vec<TopicInfo> = Vec::new();
    let mut by_channel: HashMap<u16, usize> = HashMap::new();
    mcap::read(input, &mut |record, _| {
        match record {
            mcap::Record::Schema { id, name, encoding, data } => {
                schemas.insert(id, (name.to_string(), encoding.to_string(), data.to_vec()));
            }
            mcap::Record::Channel { id, schema_id, topic, encoding } => {
                if by_channel.contains_key(&id) {
                    return Ok(ControlFlow::Continue(()));
                }
                let (name, schema_encoding, data) = schemas.get(&schema_id).cloned().unwrap_or_default();
                let (fields, note) = match (schema_encoding.as_str(), std::str::from_utf8(&data)) {
                    ("ros2msg", Ok(text)) => match ros2msg::parse(&name, text) {
                        Ok(schema) => (schema.numeric_paths(), None),
                        Err(e) => (Vec::new(), Some(format!("its schema does not parse: {e}"))),
                    },
                    ("", _) => (Vec::new(), Some("no schema".to_string())),
                    (other, _) => (Vec::new(), Some(format!("schema encoding `{other}` is not read"))),
                };
                by_channel.insert(id, topics.len());
                topics.push(TopicInfo { topic: topic.to_string(), message_type: name, encoding: encoding.to_string(), schema_encoding, messages: 0, first: None, last: None, rate: None, fields, note });
            }
            mcap::Record::Message { channel_id, log_time, .. } => {
                if let Some(t) = by_channel.get(&channel_id).map(|i| &mut topics[*i]) {
                    let s = seconds(log_time);
                    t.messages += 1;
                    t.first = Some(t.first.map_or(s, |f| f.min(s)));
                    t.last = Some(t.last.map_or(s, |l| l.max(s)));
                }
            }
        }
        Ok(ControlFlow::Continue(()))
    })
    .map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, e)))?;
    for t in &mut topics {
        if let (Some(a), Some(b)) = (t.first, t.last) {
            t.rate = (t.messages > 1 && b > a).then(|| (t.messages - 1) as f64 / (b - a));
        }
    }
    Ok(topics)
}

/// Nanoseconds since the epoch as seconds, correctly rounded (as the decimal
/// `s.nnnnnnnnn` would parse): the product of the rounded integer and 1e-9
/// would round twice.
fn seconds(ns: u64) -> f64 {
    let mut buf = itoa::Buffer::new();
    let secs = buf.format(ns / 1_000_000_000).to_string();
    format!("{secs}.{:09}", ns % 1_000_000_000).parse().unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_paths() {
        assert_eq!(topic_path("/odom.pose.pose.position.x").unwrap(), TopicPath { topic: "/odom".into(), path: "pose.pose.position.x".into() });
        assert_eq!(topic_path("\"/a.b\".x[-1]").unwrap(), TopicPath { topic: "/a.b".into(), path: "x[-1]".into() });
        assert!(topic_path("odom.x").is_err());
        assert!(topic_path("/odom").is_err());
    }
}
