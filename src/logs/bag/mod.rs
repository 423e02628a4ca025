//! Robot recordings: ROS 2 bags (MCAP files, rosbag2's `.db3`, rosbag2
//! directories of either, split or not) and Foxglove's MCAP files, decoded
//! from the schemas they carry, with no ROS installation.
//!
//! The layers, in reading order: storage (`mcap`: records and chunks;
//! `sqlite` + `db3`: pages, b-trees and rosbag2's tables) hands schemas,
//! channels and messages on as `Record`s; a decoder per channel (`cdr` with
//! `ros2msg`, `protobuf`, `json`) reads the mapped fields; each mapped topic
//! is a stream of samples of its own, put on the spec's grid by the monitor.
//!
//! Each state is a Foxglove message path, `/odom.pose.pose.position.x`: the
//! topic up to the first `.` (or quoted, `"/a.b".x`), then fields and array
//! elements (`[0]`, `[-1]`). A message is at its log time, or with
//! [`TimeSource::Header`] at its `header.stamp`. Messages come in the order
//! the recorder's own reader gives them: log time (then id in a `.db3`, file
//! order in MCAP), whatever order they are stored in.

mod cdr;
mod db3;
mod definitions;
mod files;
mod json;
mod mcap;
mod protobuf;
mod ros2msg;
mod sqlite;

use std::collections::HashMap;
use std::io::Read;
use std::ops::ControlFlow;

use super::contract::{unlocated, Clock, Fields, Input, Read as LogRead, RecordingCut, Sample, Sink, Stream, TraceError};
use crate::diagnostics::{codes, Diagnostic};

pub use definitions::{Definitions, DISTRIBUTIONS, GIVE_DEFINITIONS, NAME_DISTRIBUTION};
pub use files::{bag_files, is_rosbag2_dir, msg_definitions};
pub use mcap::{crc32, Cut};

/// Which time a message's row is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeSource {
    /// The time the recorder logged it (MCAP's log time).
    #[default]
    Log,
    /// The `header.stamp` of the message (messages without a header are an error).
    Header,
}

impl TimeSource {
    /// Both, in the order the front ends list them.
    pub const ALL: [TimeSource; 2] = [TimeSource::Log, TimeSource::Header];

    /// Its name, as `--time-source` and `time_source=` take it.
    pub fn name(self) -> &'static str {
        match self {
            TimeSource::Log => "log",
            TimeSource::Header => "header",
        }
    }
}

impl std::str::FromStr for TimeSource {
    type Err = String;
    fn from_str(s: &str) -> Result<TimeSource, String> {
        TimeSource::ALL.into_iter().find(|t| t.name() == s).ok_or_else(|| format!("`{s}` is not a time source: log or header"))
    }
}

/// A state's place in a bag: topic and field path.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicPath {
    /// `/odom`.
    pub topic: String,
    /// `pose.pose.position.x`.
    pub path: String,
}

/// Split a message path into topic and field path (see [`crate::logs::path`]).
pub fn topic_path(field: &str) -> Result<TopicPath, String> {
    let (topic, path) = crate::logs::path::topic_path(field).map_err(|e| format!("{e}: expected a message path /topic.field (e.g. /odom.pose.pose.position.x)"))?;
    Ok(TopicPath { topic, path })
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
    /// A `.db3`'s write-ahead log (its `-wal` file, not empty), read with it.
    pub wal: Option<String>,
    /// The ROS 2 distribution that recorded it, if its metadata says.
    pub distro: Option<String>,
}

impl BagFile {
    /// A bag file on its own (no write-ahead log, no metadata).
    pub fn new(path: impl Into<String>, storage: Storage) -> BagFile {
        BagFile { path: path.into(), storage, wal: None, distro: None }
    }
}

/// Opens each file of a bag (by its path) when its turn comes: the caller does the I/O.
pub type Open<'a> = dyn FnMut(&str) -> std::io::Result<Box<dyn Input>> + 'a;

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
        /// The type the storage names beside the schema (a `.db3`'s
        /// `topics.type`; empty in MCAP, where the schema names it).
        message_type: &'a str,
    },
    Message {
        channel_id: u64,
        log_time: u64,
        data: &'a [u8],
    },
    /// The file has no schemas at all, and why (an old `.db3`), and the
    /// distribution that wrote it if it says (empty if not).
    NoSchemas {
        why: &'a str,
        distro: &'a str,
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
    let distro = info["ros_distro"].as_str().filter(|d| !d.is_empty()).map(str::to_string);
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
        files.push(BagFile { path: path.to_string_lossy().into_owned(), storage, wal: None, distro: distro.clone() });
    }
    if files.is_empty() {
        return Err("metadata.yaml lists no files".into());
    }
    Ok(files)
}

/// Every record of the bag's files, in order, with the file it is in; where
/// the last file ends before its footer (a crashed recorder), the cut.
fn each_record(files: &[BagFile], open: &mut Open<'_>, on_record: &mut OnRecord<'_>) -> Result<Option<(String, Cut)>, TraceError> {
    let mut stopped = false;
    let mut cut = None;
    for (i, file) in files.iter().enumerate() {
        if stopped {
            break;
        }
        let opened = |path: &str, open: &mut Open<'_>| open(path).map_err(|e| TraceError::from(Diagnostic::unlocated(codes::IO, format!("cannot read `{path}`: {e}"))));
        let input = opened(&file.path, open)?;
        let mut track = |r: Record<'_>, at: At| {
            let flow = on_record(r, At { file: i, ..at })?;
            stopped = flow.is_break();
            Ok(flow)
        };
        let result = match file.storage {
            Storage::Mcap => mcap::read(input, &mut track),
            Storage::Sqlite => {
                let wal = file.wal.as_deref().map(|w| opened(w, open)).transpose()?;
                db3::read(input, wal, &mut track).map(|()| None)
            }
        };
        // Errors name the file (one bag of a fleet, one file of a split bag).
        match result.map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, format!("`{}`: {e}", file.path))))? {
            // A file cut short ends the recording: a later file is another recording's.
            Some(c) if i + 1 < files.len() => {
                let end = c.log_time.map_or(String::new(), |t| format!(", after the message at log time {}", log_time(t)));
                return Err(unlocated(format!("`{}` ends inside {} at byte {}{end}, yet the bag goes on in `{}`: the file is damaged", file.path, c.what, c.byte, files[i + 1].path)));
            }
            Some(c) => cut = Some((file.path.clone(), c)),
            None => {}
        }
    }
    Ok(cut)
}

/// Read until `buf` is full or the input ends; how much was read.
pub(crate) fn read_full(input: &mut (impl Read + ?Sized), buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match input.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// A log time in nanoseconds as `s.nnnnnnnnn s`.
fn log_time(ns: u64) -> String {
    format!("{}.{:09} s", ns / 1_000_000_000, ns % 1_000_000_000)
}

/// How a bag's messages become values.
enum Decoder {
    Cdr(cdr::Plan),
    Json(json::Plan),
    Protobuf(protobuf::Plan),
}

/// A schema as a storage file gives it: (type name, encoding, data).
type Schema = (String, String, Vec<u8>);

impl Decoder {
    /// A decoder of the paths (slot i: `paths[i]`) for a channel of this
    /// message encoding and schema; `Err` says why not (lists the fields for
    /// a path not in the schema).
    fn new(topic: &str, encoding: &str, schema: Option<&Schema>, paths: &[&str]) -> Result<Decoder, String> {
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

/// The schemas a bag's files carry (by file and id), and what stands in
/// for those a file does not: one registry for reading and inspecting.
#[derive(Default)]
struct Schemas {
    by_id: HashMap<(usize, u64), Schema>,
    /// Why a file has none, and the distribution it names (by file).
    none: HashMap<usize, (String, String)>,
}

impl Schemas {
    fn add(&mut self, record: &Record<'_>, at: At) {
        match *record {
            Record::Schema { id, name, encoding, data } => {
                self.by_id.insert((at.file, id), (name.to_string(), encoding.to_string(), data.to_vec()));
            }
            Record::NoSchemas { why, distro } => {
                self.none.insert(at.file, (why.to_string(), distro.to_string()));
            }
            _ => {}
        }
    }

    /// The schema of a channel: the file's own, or for a file without any, the
    /// definition of the type the storage names (`Err`: none, and why).
    fn of(&self, at: At, schema_id: u64, message_type: &str, encoding: &str, definitions: &Definitions, distro: Option<&str>) -> Result<Option<Schema>, String> {
        if let Some(s) = self.by_id.get(&(at.file, schema_id)) {
            return Ok(Some(s.clone()));
        }
        if encoding != "cdr" || message_type.is_empty() {
            return Ok(None);
        }
        // A file with definitions may still lack one (a type added later).
        let (why, file_distro) = match self.none.get(&at.file) {
            Some((why, distro)) => (why.as_str(), distro.as_str()),
            None => ("the bag has no definition of it", ""),
        };
        // A name no distribution has (rosbags writes `rosbags`) names none.
        let named = |d: &str| DISTRIBUTIONS.contains(&d);
        let distro = if named(file_distro) { file_distro } else { distro.filter(|d| named(d)).unwrap_or("") };
        let text = definitions.schema(message_type, distro).map_err(|e| format!("{why}; {e}"))?;
        Ok(Some((message_type.to_string(), "ros2msg".to_string(), text.into_bytes())))
    }
}

/// A channel of a mapped topic.
struct Channel {
    stream: usize,
    decoder: Decoder,
    /// Its rows are at `header.stamp` (the last slot).
    stamped: bool,
}

/// What decoding a bag's mapped topics found beside their samples.
struct Decoded {
    /// Every topic of the bag, in the order first seen.
    topics: Vec<String>,
    /// Where the recording was cut short, if it was (the file, the cut).
    cut: Option<(String, Cut)>,
}

/// Who is handed each sample: stream, time (s), log time (ns), values.
pub type OnSample<'f> = dyn FnMut(usize, f64, u64, &[f64]) -> Result<ControlFlow<()>, String> + 'f;

/// Decode the mapped fields of the bag's messages in order: stream k is the
/// topic `streams[k].0`, its slots the field paths `streams[k].1`.
fn decode(files: &[BagFile], open: &mut Open<'_>, streams: &[(String, Vec<String>)], time: TimeSource, definitions: &Definitions, on_sample: &mut OnSample<'_>) -> Result<Decoded, TraceError> {
    let mut schemas = Schemas::default();
    let mut channels: HashMap<(usize, u64), Option<Channel>> = HashMap::new();
    let mut seen_topics: Vec<String> = Vec::new();
    let mut messages = vec![0usize; streams.len()];
    let width = streams.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
    let mut scratch = vec![0.0; width + 1];
    let mut on_record = |record: Record<'_>, at: At| {
        schemas.add(&record, at);
        match record {
            Record::NoSchemas { .. } | Record::Schema { .. } => {}
            Record::Channel { id, schema_id, topic, encoding, message_type } => {
                if !seen_topics.iter().any(|t| t == topic) {
                    seen_topics.push(topic.to_string());
                }
                let Some(stream) = streams.iter().position(|(t, _)| t == topic) else {
                    channels.entry((at.file, id)).or_insert(None);
                    return Ok(ControlFlow::Continue(()));
                };
                if channels.contains_key(&(at.file, id)) {
                    return Ok(ControlFlow::Continue(()));
                }
                let schema = schemas.of(at, schema_id, message_type, encoding, definitions, files[at.file].distro.as_deref()).map_err(|e| format!("topic `{topic}` ({message_type}): {e}"))?;
                let mut paths: Vec<&str> = streams[stream].1.iter().map(String::as_str).collect();
                let mut decoder = Decoder::new(topic, encoding, schema.as_ref(), &paths)?;
                let mut stamped = false;
                if time == TimeSource::Header {
                    // ROS messages stamp their header; Foxglove's schemas a top-level
                    // `timestamp`. Messages without either keep their log time.
                    let stamp = if encoding == "cdr" { &["header.stamp"][..] } else { &["header.stamp", "timestamp"][..] };
                    for field in stamp {
                        paths.push(field);
                        if let Ok(d) = Decoder::new(topic, encoding, schema.as_ref(), &paths) {
                            (decoder, stamped) = (d, true);
                            break;
                        }
                        paths.pop();
                    }
                }
                channels.insert((at.file, id), Some(Channel { stream, decoder, stamped }));
            }
            Record::Message { channel_id, log_time: ns, data } => {
                let Some(Some(ch)) = channels.get(&(at.file, channel_id)) else {
                    return Ok(ControlFlow::Continue(()));
                };
                let (topic, paths) = &streams[ch.stream];
                let index = messages[ch.stream];
                messages[ch.stream] += 1;
                let n = paths.len();
                let slots = &mut scratch[..n + usize::from(ch.stamped)];
                let whence = || {
                    let chunk = at.chunk.map_or(String::new(), |c| format!(", chunk {c}"));
                    format!("topic `{topic}`, message {index} (log time {}{chunk})", log_time(ns))
                };
                ch.decoder.decode(data, slots).map_err(|e| format!("{}: {e}", whence()))?;
                for (slot, path) in paths.iter().enumerate() {
                    let v = slots[slot];
                    if !v.is_finite() {
                        let what = if v.is_nan() { "no such element".to_string() } else { format!("{v} is not a finite number") };
                        return Err(format!("{}: `{path}`: {what}", whence()));
                    }
                }
                // (A JSON message without the stamp keeps its log time.)
                let t = if ch.stamped && slots[n].is_finite() { slots[n] } else { seconds(ns) };
                return on_sample(ch.stream, t, ns, &slots[..n]).map_err(|e| format!("{e} (log time {})", log_time(ns)));
            }
        }
        Ok(ControlFlow::Continue(()))
    };
    let cut = each_record(files, open, &mut on_record)?;
    Ok(Decoded { topics: seen_topics, cut })
}

/// A mapped topic the bag does not have (and, if it was cut short, where).
fn no_topic(topic: &str, decoded: &Decoded) -> TraceError {
    let cut = decoded.cut.as_ref().map_or(String::new(), |(file, c)| format!(" (`{file}` ends at byte {}, inside {}: the recording was cut short)", c.byte, c.what));
    let help = if decoded.topics.is_empty() { "it has no topics".to_string() } else { format!("its topics: {}", decoded.topics.join(", ")) };
    Diagnostic::unlocated(codes::BAD_TRACE, format!("no topic `{topic}` in the bag{cut}")).help(help).into()
}

/// The states `fields` maps (message paths) by topic: stream k is the topic
/// `streams[k].topic`, its states in the model's order.
fn by_topic(fields: &Fields) -> Result<(Vec<TopicPath>, Vec<Stream>), TraceError> {
    let wanted: Vec<TopicPath> = fields
        .states
        .iter()
        .map(|f| topic_path(f))
        .collect::<Result<_, _>>()
        .map_err(|e| TraceError::from(Diagnostic::unlocated(codes::BAD_TRACE, e).help("map each state to a message path, e.g. x=/odom.pose.pose.position.x")))?;
    let mut streams: Vec<Stream> = Vec::new();
    for (i, w) in wanted.iter().enumerate() {
        match streams.iter_mut().find(|s| s.topic.as_deref() == Some(w.topic.as_str())) {
            Some(s) => s.states.push(i),
            None => streams.push(Stream { topic: Some(w.topic.clone()), states: vec![i] }),
        }
    }
    Ok((wanted, streams))
}

/// The streams a bag's samples come in for `fields`: one per mapped topic.
pub fn streams(fields: &Fields) -> Result<Vec<Stream>, TraceError> {
    by_topic(fields).map(|(_, streams)| streams)
}

/// Read a bag (one file, or the files of a split one in order): each message
/// of a mapped topic is a sample of that topic's stream ([`streams`]), at its
/// log time or header stamp. `open` opens each file when its turn comes.
pub fn read_bag(files: &[BagFile], open: &mut Open<'_>, fields: &Fields, time: TimeSource, definitions: &Definitions, sink: &mut Sink<'_>) -> Result<LogRead, TraceError> {
    let (wanted, streams) = by_topic(fields)?;
    let paths: Vec<(String, Vec<String>)> = streams.iter().map(|s| (s.topic.clone().unwrap_or_default(), s.states.iter().map(|i| wanted[*i].path.clone()).collect())).collect();
    let mut messages = vec![0usize; streams.len()];
    let decoded = decode(files, open, &paths, time, definitions, &mut |stream, t, _, values| {
        let index = messages[stream];
        messages[stream] += 1;
        Ok(sink(Sample { stream, index, time: Some(t), values, more: true }))
    })?;
    for w in &wanted {
        if !decoded.topics.contains(&w.topic) {
            return Err(no_topic(&w.topic, &decoded));
        }
    }
    // (A sink that stopped early has seen what it needed.)
    if let Some(silent) = streams.iter().zip(&messages).find(|(_, n)| **n == 0).map(|(s, _)| s) {
        let topic = silent.topic.as_deref().unwrap_or_default();
        let states: Vec<&str> = silent.states.iter().map(|i| fields.states[*i].as_str()).collect();
        return Err(unlocated(format!("topic `{topic}` has no message: {} never given a value", states.join(", "))));
    }
    let cut = decoded.cut.map(|(file, c)| RecordingCut { file, byte: c.byte, last_message: c.log_time.map(seconds), what: c.what });
    Ok(LogRead { samples: messages.iter().sum(), clock: Clock::Timestamp, cut })
}

/// The messages of the topics `paths` names (message paths, as `--map`
/// takes them), as stored and decoded, in the order read: for each, the
/// index of its topic among `topics` (the paths' topics in first-named
/// order), its time (header stamp under [`TimeSource::Header`]), its log
/// time (ns) and the values of the paths of its topic.
pub fn samples(files: &[BagFile], open: &mut Open<'_>, paths: &[String], time: TimeSource, definitions: &Definitions, on_sample: &mut OnSample<'_>) -> Result<Vec<(String, Vec<String>)>, TraceError> {
    let mut streams: Vec<(String, Vec<String>)> = Vec::new();
    for p in paths {
        let w = topic_path(p).map_err(unlocated)?;
        match streams.iter_mut().find(|(t, _)| *t == w.topic) {
            Some((_, ps)) => ps.push(w.path),
            None => streams.push((w.topic, vec![w.path])),
        }
    }
    let decoded = decode(files, open, &streams, time, definitions, on_sample)?;
    for (topic, _) in &streams {
        if !decoded.topics.contains(topic) {
            return Err(no_topic(topic, &decoded));
        }
    }
    Ok(streams)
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
/// fields, in the order the bag declares them (a split bag's files as one);
/// for a file without definitions, the fields `definitions` gives its types.
pub fn inspect(files: &[BagFile], open: &mut Open<'_>, definitions: &Definitions) -> Result<(Vec<TopicInfo>, Option<Cut>), TraceError> {
    let mut schemas = Schemas::default();
    let mut topics: Vec<TopicInfo> = Vec::new();
    let mut by_channel: HashMap<(usize, u64), usize> = HashMap::new();
    let cut = each_record(files, open, &mut |record, at| {
        schemas.add(&record, at);
        match record {
            Record::NoSchemas { .. } | Record::Schema { .. } => {}
            Record::Channel { id, schema_id, topic, encoding, message_type } => {
                if by_channel.contains_key(&(at.file, id)) {
                    return Ok(ControlFlow::Continue(()));
                }
                // A topic seen in an earlier file of a split bag is the same topic.
                if let Some(i) = topics.iter().position(|t| t.topic == topic) {
                    by_channel.insert((at.file, id), i);
                    return Ok(ControlFlow::Continue(()));
                }
                let (schema, why) = match schemas.of(at, schema_id, message_type, encoding, definitions, files[at.file].distro.as_deref()) {
                    Ok(s) => (s, None),
                    Err(e) => (None, Some(e)),
                };
                let (name, schema_encoding) = schema.as_ref().map(|(n, e, _)| (n.clone(), e.clone())).unwrap_or_else(|| (message_type.to_string(), String::new()));
                let (fields, note) = match (numeric_paths(encoding, schema.as_ref()), why) {
                    (_, Some(why)) => (Vec::new(), Some(why)),
                    (Ok(f), None) => (f, None),
                    (Err(e), None) => (Vec::new(), Some(e)),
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
    Ok((topics, cut.map(|(_, c)| c)))
}

/// Every numeric field path of a channel's messages, or why they are not known.
fn numeric_paths(encoding: &str, schema: Option<&Schema>) -> Result<Vec<String>, String> {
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

use crate::logs::path::Part;

/// `pose.position.x`, `ranges[0]`, `points[-1].x` as parts.
fn path_parts(path: &str) -> Result<Vec<Part>, String> {
    crate::logs::path::parse(path).map(|(parts, _)| parts)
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
        assert_eq!(topic_path("b_basictypes.uint8_value").unwrap(), TopicPath { topic: "b_basictypes".into(), path: "uint8_value".into() });
        assert!(topic_path("/odom").is_err());
    }
}
