//! Robot recordings: ROS 2 bags (MCAP files, rosbag2's `.db3`, rosbag2
//! directories of either, split or not) and Foxglove's MCAP files, decoded
//! from the schemas they carry, with no ROS installation.
//!
//! The layers, in reading order: storage (`mcap`: records and chunks;
//! `sqlite` + `db3`: pages, b-trees and rosbag2's tables) hands schemas,
//! channels and messages on as `Record`s; a decoder per channel (`cdr` with
//! `ros2msg`, `protobuf`, `json`) reads the mapped fields; `streams` puts each
//! topic on the spec's grid from its own messages.
//!
//! Each state is a Foxglove message path, `/odom.pose.pose.position.x`: the
//! topic up to the first `.` (or quoted, `"/a.b".x`), then fields and array
//! elements (`[0]`, `[-1]`). A message is at its log time, or with
//! [`TimeSource::Header`] at its `header.stamp`.

mod cdr;
mod db3;
mod json;
mod mcap;
mod protobuf;
mod ros2msg;
mod sqlite;
mod streams;

use std::collections::HashMap;
use std::io::{Read, Seek};
use std::ops::ControlFlow;

use super::resample::Grid;
use super::source::{unlocated, Aligned, Clock, Fields, Read as LogRead, Row, TraceError};
use crate::diagnostics::{codes, Diagnostic};
use streams::Streams;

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

/// One storage file of a bag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// MCAP (rosbag2's default since Iron, and Foxglove's).
    Mcap,
    /// rosbag2's SQLite storage (`.db3`).
    Sqlite,
}

impl Storage {
    /// The storage a file's first bytes say it is (MCAP's or SQLite's magic).
    pub fn sniff(head: &[u8]) -> Option<Storage> {
        if head.starts_with(b"\x89MCAP") {
            Some(Storage::Mcap)
        } else if head.starts_with(b"SQLite format 3\0") {
            Some(Storage::Sqlite)
        } else {
            None
        }
    }

    /// The storage a file's extension names.
    pub fn of_path(path: &str) -> Option<Storage> {
        match std::path::Path::new(path).extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "mcap" => Some(Storage::Mcap),
            "db3" => Some(Storage::Sqlite),
            _ => None,
        }
    }
}

/// A file of a bag: a bag is one file, or (a rosbag2 directory) several,
/// read in order as one recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagFile {
    /// Its path (as the caller opens it, and as errors name it).
    pub path: String,
    /// How it is stored.
    pub storage: Storage,
}

/// Something a bag file is read from (a file, or bytes in memory).
pub trait Input: Read + Seek + Send {}
impl<T: Read + Seek + Send> Input for T {}

/// Opens each file of a bag when its turn comes (the caller does the I/O).
pub type Open<'a> = dyn FnMut(&BagFile) -> std::io::Result<Box<dyn Input>> + 'a;

/// What a storage file holds that the monitor reads: schemas, channels
/// (topics) and messages, as MCAP records them; a `.db3` gives the same.
#[derive(Debug)]
pub(crate) enum Record<'a> {
    Schema {
        id: u64,
        name: &'a str,
        encoding: &'a str,
        data: &'a [u8],
    },
    Channel {
        id: u64,
        schema_id: u64,
        topic: &'a str,
        encoding: &'a str,
    },
    Message {
        channel_id: u64,
        log_time: u64,
        data: &'a [u8],
    },
    /// The file has no schemas at all, and why (an old `.db3`).
    NoSchemas {
        why: &'a str,
    },
}

/// Where a record was: the file of the bag (0-based) and the MCAP chunk
/// it is in, if any. Schema and channel ids are per file.
#[derive(Debug, Clone, Copy)]
pub(crate) struct At {
    pub file: usize,
    pub chunk: Option<usize>,
}

/// Who is handed each record (and may stop the read).
pub(crate) type OnRecord<'f> = dyn FnMut(Record<'_>, At) -> Result<ControlFlow<()>, String> + 'f;

/// The files of a rosbag2 directory, from its `metadata.yaml`, in order
/// (`relative_file_paths`, each joined to `dir`).
pub fn rosbag2_files(dir: &str, metadata: &str) -> Result<Vec<BagFile>, String> {
    let yaml: serde_norway::Value = serde_norway::from_str(metadata).map_err(|e| format!("metadata.yaml: {e}"))?;
    let info = &yaml["rosbag2_bagfile_information"];
    if info.is_null() {
        return Err("metadata.yaml has no `rosbag2_bagfile_information`: not a rosbag2 bag".into());
    }
    let storage_id = info["storage_identifier"].as_str().unwrap_or("");
    let compression = info["compression_mode"].as_str().unwrap_or("");
    if !compression.is_empty() && !compression.eq_ignore_ascii_case("none") {
        let format = info["compression_format"].as_str().unwrap_or("?");
        return Err(format!("the bag is compressed by rosbag2 ({compression}, {format}): decompress it first (`ros2 bag decompress`), or record with the storage's own compression (MCAP's zstd/lz4 chunks are read)"));
    }
    let paths = info["relative_file_paths"].as_sequence().ok_or("metadata.yaml lists no `relative_file_paths`")?;
    let mut files = Vec::new();
    for p in paths {
        let rel = p.as_str().ok_or("metadata.yaml: a file path that is not text")?;
        let storage = Storage::of_path(rel)
            .or(match storage_id {
                "mcap" => Some(Storage::Mcap),
                "sqlite3" => Some(Storage::Sqlite),
                _ => None,
            })
            .ok_or_else(|| format!("metadata.yaml: `{rel}` is in storage `{storage_id}`: MCAP and SQLite (.db3) are read"))?;
        let path = std::path::Path::new(dir).join(rel);
        files.push(BagFile { path: path.to_string_lossy().into_owned(), storage });
    }
    if files.is_empty() {
        return Err("metadata.yaml lists no files".into());
    }
    Ok(files)
}

/// Every record of the bag's files, in order, with the file it is in.
fn each_record(files: &[BagFile], open: &mut Open<'_>, on_record: &mut OnRecord<'_>) -> Result<(), TraceError> {
    let mut stopped = false;
    for (i, file) in files.iter().enumerate() {
        if stopped {
            break;
        }
        let input = open(file).map_err(|e| TraceError::from(Diagnostic::unlocated(codes::IO, format!("cannot read `{}`: {e}", file.path))))?;
        let mut track = |r: Record<'_>, at: At| {
            let flow = on_record(r, At { file: i, ..at })?;
            stopped = flow.is_break();
            Ok(flow)
        };
        let result = match file.storage {
            Storage::Mcap => mcap::read(std::io::BufReader::with_capacity(1 << 16, input), &mut track),
            Storage::Sqlite => db3::read(input, &mut track),
        };
        // A bag of several files names the one at fault.
        result.map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, if files.len() > 1 { format!("`{}`: {e}", file.path) } else { e })))?;
    }
    Ok(())
}

/// How a bag's messages become values.
enum Decoder {
    Cdr(cdr::Plan),
    Json(json::Plan),
    Protobuf(protobuf::Plan),
}

impl Decoder {
    /// A decoder of the paths (slot i: `paths[i]`) for a channel of this
    /// message encoding and schema; `Err` says why not (lists the fields for
    /// a path not in the schema).
    fn new(topic: &str, encoding: &str, schema: Option<&(String, String, Vec<u8>)>, paths: &[&str]) -> Result<Decoder, String> {
        let missing = || format!("topic `{topic}`: its schema is missing from the file");
        match encoding {
            "cdr" => {
                let (name, schema_encoding, data) = schema.ok_or_else(missing)?;
                if schema_encoding != "ros2msg" {
                    return Err(format!("topic `{topic}`: schema encoding `{schema_encoding}` is not read for CDR messages (ros2msg is)"));
                }
                let text = std::str::from_utf8(data).map_err(|_| format!("topic `{topic}`: its schema is not UTF-8"))?;
                let schema = ros2msg::parse(name, text).map_err(|e| format!("topic `{topic}` ({name}): {e}"))?;
                let mut resolved = Vec::new();
                for (slot, path) in paths.iter().enumerate() {
                    let steps = cdr::resolve(&schema, path).map_err(|e| format!("topic `{topic}` ({name}): {e}; its numeric fields: {}", schema.numeric_paths().join(", ")))?;
                    resolved.push((steps, slot));
                }
                Ok(Decoder::Cdr(cdr::Plan::new(&schema, resolved).map_err(|e| format!("topic `{topic}` ({name}): {e}"))?))
            }
            "json" => {
                let schema = match schema {
                    Some((_, enc, data)) if enc == "jsonschema" => Some(serde_json::from_slice::<serde_json::Value>(data).map_err(|e| format!("topic `{topic}`: its JSON schema does not parse: {e}"))?),
                    _ => None,
                };
                Ok(Decoder::Json(json::Plan::new(schema.as_ref(), paths).map_err(|e| format!("topic `{topic}`: {e}"))?))
            }
            "protobuf" => {
                let (name, schema_encoding, data) = schema.ok_or_else(missing)?;
                if schema_encoding != "protobuf" {
                    return Err(format!("topic `{topic}`: schema encoding `{schema_encoding}` is not read for protobuf messages (a protobuf FileDescriptorSet is)"));
                }
                let set = protobuf::Descriptors::parse(data).map_err(|e| format!("topic `{topic}` ({name}): its FileDescriptorSet: {e}"))?;
                Ok(Decoder::Protobuf(protobuf::Plan::new(&set, name, paths).map_err(|e| format!("topic `{topic}` ({name}): {e}"))?))
            }
            other => Err(format!("topic `{topic}`: message encoding `{other}` is not read (cdr, json and protobuf are)")),
        }
    }

    fn decode(&self, data: &[u8], out: &mut [f64]) -> Result<(), String> {
        match self {
            Decoder::Cdr(p) => p.decode(data, out),
            Decoder::Json(p) => p.decode(data, out),
            Decoder::Protobuf(p) => p.decode(data, out),
        }
    }
}

/// How a bag is put on the grid.
#[derive(Debug, Clone, Copy)]
pub struct BagOptions {
    /// Which time a message is at.
    pub time: TimeSource,
    /// The spec's grid (step, hold or linear, the longest gap per topic).
    pub grid: Grid,
}

/// A channel of a mapped topic.
struct Channel {
    stream: usize,
    decoder: Decoder,
    /// Its rows are at `header.stamp` (the last slot).
    stamped: bool,
}

/// Read a bag (one file, or the files of a split one in order) as rows on
/// the grid of the states `fields` maps (message paths): each topic a stream
/// of its own (see `streams.rs`). `open` opens each file when its turn comes.
pub fn read_bag(files: &[BagFile], open: &mut Open<'_>, fields: &Fields, options: BagOptions, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let wanted: Vec<TopicPath> = fields
        .states
        .iter()
        .map(|f| topic_path(f))
        .collect::<Result<_, _>>()
        .map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, e).help("map each state to a message path: --map x=/odom.pose.pose.position.x")))?;
    // One stream per mapped topic, with its states in the model's order.
    let mut topics: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, w) in wanted.iter().enumerate() {
        match topics.iter_mut().find(|(t, _)| *t == w.topic) {
            Some((_, states)) => states.push(i),
            None => topics.push((w.topic.clone(), vec![i])),
        }
    }
    let mut streams = Streams::new(options.grid, wanted.len(), topics.clone());
    let mut schemas: HashMap<(usize, u64), (String, String, Vec<u8>)> = HashMap::new();
    let mut channels: HashMap<(usize, u64), Option<Channel>> = HashMap::new();
    let mut no_schemas: Option<String> = None;
    let mut seen_topics: Vec<String> = Vec::new();
    let mut messages = vec![0usize; topics.len()];
    let mut scratch = vec![0.0; wanted.len() + 1];
    let mut failed: Option<TraceError> = None;
    let mut rows = 0usize;
    let mut emit = |_k: usize, t: f64, values: &[f64]| {
        let flow = sink(Row { index: rows, time: Some(t), values, more: true });
        rows += 1;
        flow.is_continue()
    };
    let mut on_record = |record: Record<'_>, at: At| {
        match record {
            Record::NoSchemas { why } => no_schemas = Some(why.to_string()),
            Record::Schema { id, name, encoding, data } => {
                schemas.insert((at.file, id), (name.to_string(), encoding.to_string(), data.to_vec()));
            }
            Record::Channel { id, schema_id, topic, encoding } => {
                if !seen_topics.iter().any(|t| t == topic) {
                    seen_topics.push(topic.to_string());
                }
                let Some(stream) = topics.iter().position(|(t, _)| t == topic) else {
                    channels.entry((at.file, id)).or_insert(None);
                    return Ok(ControlFlow::Continue(()));
                };
                if channels.contains_key(&(at.file, id)) {
                    return Ok(ControlFlow::Continue(()));
                }
                let schema = schemas.get(&(at.file, schema_id));
                if schema.is_none() && encoding != "json" {
                    if let Some(why) = &no_schemas {
                        return Err(format!("topic `{topic}`: no message definition to decode it with: {why}"));
                    }
                }
                let mut paths: Vec<&str> = topics[stream].1.iter().map(|i| wanted[*i].path.as_str()).collect();
                // Messages without a header keep their log time.
                let mut decoder = Decoder::new(topic, encoding, schema, &paths)?;
                let mut stamped = false;
                if options.time == TimeSource::Header {
                    // ROS messages stamp their header; Foxglove's schemas a top-level `timestamp`.
                    let stamp = if encoding == "cdr" { &["header.stamp"][..] } else { &["header.stamp", "timestamp"][..] };
                    for field in stamp {
                        paths.push(field);
                        if let Ok(d) = Decoder::new(topic, encoding, schema, &paths) {
                            (decoder, stamped) = (d, true);
                            break;
                        }
                        paths.pop();
                    }
                }
                channels.insert((at.file, id), Some(Channel { stream, decoder, stamped }));
            }
            Record::Message { channel_id, log_time, data } => {
                let Some(Some(ch)) = channels.get(&(at.file, channel_id)) else {
                    return Ok(ControlFlow::Continue(()));
                };
                let (topic, states) = &topics[ch.stream];
                let index = messages[ch.stream];
                messages[ch.stream] += 1;
                let n = states.len();
                let slots = &mut scratch[..n + usize::from(ch.stamped)];
                let whence = || {
                    let chunk = at.chunk.map_or(String::new(), |c| format!(", chunk {c}"));
                    format!("topic `{topic}`, message {index} (log time {}.{:09} s{chunk})", log_time / 1_000_000_000, log_time % 1_000_000_000)
                };
                ch.decoder.decode(data, slots).map_err(|e| format!("{}: {e}", whence()))?;
                for (slot, i) in states.iter().enumerate() {
                    let v = slots[slot];
                    if !v.is_finite() {
                        let what = if v.is_nan() { "no such element".to_string() } else { format!("{v} is not a finite number") };
                        failed = Some(unlocated(format!("{}: `{}`: {what}", whence(), wanted[*i].path)));
                        return Ok(ControlFlow::Break(()));
                    }
                }
                // (A JSON message without the stamp keeps its log time.)
                let t = if ch.stamped && slots[n].is_finite() { slots[n] } else { seconds(log_time) };
                return match streams.push(ch.stream, t, &slots[..n], &mut emit) {
                    Ok(true) => Ok(ControlFlow::Continue(())),
                    Ok(false) => Ok(ControlFlow::Break(())),
                    Err(e) => Err(format!("{e} (log time {}.{:09} s)", log_time / 1_000_000_000, log_time % 1_000_000_000)),
                };
            }
        }
        Ok(ControlFlow::Continue(()))
    };
    each_record(files, open, &mut on_record)?;
    if let Some(e) = failed {
        return Err(e);
    }
    for w in &wanted {
        if !seen_topics.contains(&w.topic) {
            return Err(Diagnostic::unlocated(codes::BAD_TRACE, format!("no topic `{}` in the bag", w.topic)).help(format!("its topics: {}", seen_topics.join(", "))).into());
        }
    }
    if let Some(topic) = streams.silent().next() {
        let states: Vec<&str> = wanted.iter().zip(&fields.states).filter(|(w, _)| w.topic == topic).map(|(_, f)| f.as_str()).collect();
        return Err(unlocated(format!("topic `{topic}` has no message: {} never given a value", states.join(", "))));
    }
    streams.finish(&mut emit);
    Ok(LogRead { rows, clock: Clock::Timestamp, streams: Some(Aligned { method: options.grid.method, start: streams.start(), gap: streams.gap().cloned() }) })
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

/// Every topic of a bag, with its message count, time span and numeric
/// fields, in the order the bag declares them (a split bag's files as one).
pub fn inspect(files: &[BagFile], open: &mut Open<'_>) -> Result<Vec<TopicInfo>, TraceError> {
    let mut schemas: HashMap<(usize, u64), (String, String, Vec<u8>)> = HashMap::new();
    let mut topics: Vec<TopicInfo> = Vec::new();
    let mut by_channel: HashMap<(usize, u64), usize> = HashMap::new();
    let mut no_schemas: Option<String> = None;
    each_record(files, open, &mut |record, at| {
        match record {
            Record::NoSchemas { why } => no_schemas = Some(why.to_string()),
            Record::Schema { id, name, encoding, data } => {
                schemas.insert((at.file, id), (name.to_string(), encoding.to_string(), data.to_vec()));
            }
            Record::Channel { id, schema_id, topic, encoding } => {
                if by_channel.contains_key(&(at.file, id)) {
                    return Ok(ControlFlow::Continue(()));
                }
                // A topic seen in an earlier file of a split bag is the same topic.
                if let Some(i) = topics.iter().position(|t| t.topic == topic) {
                    by_channel.insert((at.file, id), i);
                    return Ok(ControlFlow::Continue(()));
                }
                let schema = schemas.get(&(at.file, schema_id));
                let (name, schema_encoding) = schema.map(|(n, e, _)| (n.clone(), e.clone())).unwrap_or_default();
                let (fields, note) = match numeric_paths(encoding, schema) {
                    Ok(f) => (f, None),
                    Err(e) => (Vec::new(), Some(if schema.is_none() { no_schemas.clone().unwrap_or(e) } else { e })),
                };
                by_channel.insert((at.file, id), topics.len());
                topics.push(TopicInfo { topic: topic.to_string(), message_type: name, encoding: encoding.to_string(), schema_encoding, messages: 0, first: None, last: None, rate: None, fields, note });
            }
            Record::Message { channel_id, log_time, .. } => {
                if let Some(t) = by_channel.get(&(at.file, channel_id)).map(|i| &mut topics[*i]) {
                    let s = seconds(log_time);
                    t.messages += 1;
                    t.first = Some(t.first.map_or(s, |f| f.min(s)));
                    t.last = Some(t.last.map_or(s, |l| l.max(s)));
                }
            }
        }
        Ok(ControlFlow::Continue(()))
    })?;
    for t in &mut topics {
        if let (Some(a), Some(b)) = (t.first, t.last) {
            t.rate = (t.messages > 1 && b > a).then(|| (t.messages - 1) as f64 / (b - a));
        }
    }
    Ok(topics)
}

/// Every numeric field path of a channel's messages, or why they are not known.
fn numeric_paths(encoding: &str, schema: Option<&(String, String, Vec<u8>)>) -> Result<Vec<String>, String> {
    let Some((name, schema_encoding, data)) = schema else {
        return match encoding {
            "json" => Ok(Vec::new()),
            _ => Err("no schema".to_string()),
        };
    };
    match schema_encoding.as_str() {
        "ros2msg" => {
            let text = std::str::from_utf8(data).map_err(|_| "its schema is not UTF-8".to_string())?;
            ros2msg::parse(name, text).map(|s| s.numeric_paths()).map_err(|e| format!("its schema does not parse: {e}"))
        }
        "jsonschema" => {
            let v: serde_json::Value = serde_json::from_slice(data).map_err(|e| format!("its JSON schema does not parse: {e}"))?;
            Ok(json::numeric_paths(&v))
        }
        "protobuf" => {
            let set = protobuf::Descriptors::parse(data).map_err(|e| format!("its FileDescriptorSet does not parse: {e}"))?;
            set.numeric_paths(name)
        }
        other => Err(format!("schema encoding `{other}` is not read")),
    }
}

/// One step of a field path: a field's name and, for an array, the element
/// (negative from the end).
#[derive(Debug, Clone, PartialEq)]
struct Part {
    name: String,
    index: Option<i64>,
}

/// `pose.position.x`, `ranges[0]`, `points[-1].x` as parts.
fn path_parts(path: &str) -> Result<Vec<Part>, String> {
    path.split('.')
        .map(|part| match part.find('[') {
            Some(i) => {
                let inner = part[i + 1..].strip_suffix(']').ok_or_else(|| format!("`{part}`: expected `]`"))?;
                let k: i64 = inner.trim().parse().map_err(|_| format!("`{part}`: `{inner}` is not an index"))?;
                Ok(Part { name: part[..i].to_string(), index: Some(k) })
            }
            None if part.is_empty() => Err(format!("`{path}`: an empty field name")),
            None => Ok(Part { name: part.to_string(), index: None }),
        })
        .collect()
}

/// Nanoseconds since the epoch as seconds, correctly rounded (as the decimal
/// `s.nnnnnnnnn` parses): the product of the rounded integer and 1e-9 would
/// round twice. Formatted on the stack: this runs once per message.
fn seconds(ns: u64) -> f64 {
    let mut buf = [0u8; 32];
    let mut whole = itoa::Buffer::new();
    let w = whole.format(ns / 1_000_000_000).as_bytes();
    buf[..w.len()].copy_from_slice(w);
    buf[w.len()] = b'.';
    let mut frac = ns % 1_000_000_000;
    for i in (0..9).rev() {
        buf[w.len() + 1 + i] = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    std::str::from_utf8(&buf[..w.len() + 10]).ok().and_then(|s| s.parse().ok()).unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nanoseconds_as_the_decimal_parses() {
        for ns in [0u64, 1, 999_999_999, 1_000_000_000, 1_700_000_000_123_456_789, u64::MAX] {
            let decimal: f64 = format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000).parse().unwrap();
            assert_eq!(seconds(ns), decimal, "{ns}");
        }
    }

    #[test]
    fn message_paths() {
        assert_eq!(topic_path("/odom.pose.pose.position.x").unwrap(), TopicPath { topic: "/odom".into(), path: "pose.pose.position.x".into() });
        assert_eq!(topic_path("\"/a.b\".x[-1]").unwrap(), TopicPath { topic: "/a.b".into(), path: "x[-1]".into() });
        assert!(topic_path("odom.x").is_err());
        assert!(topic_path("/odom").is_err());
    }
}
