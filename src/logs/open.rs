//! Which format a log is and how it is read: by extension, a rosbag2
//! directory's `metadata.yaml`, or a bag file's magic bytes; the logs under
//! a directory (a fleet); then one [`Log`] handle that reads any of them
//! into samples. Every file is opened through [`FileAccess`] (the contract's), the caller's
//! file system: the library does no I/O of its own, so the CLI and the
//! Python package find, open and read the same files the same way.

use std::io::Seek;

use super::bag::{self, BagFile, Definitions, TimeSource};
use super::contract::{FileAccess, Fields, Input, Read, Sink, Stream, TraceError};
use super::{columnar, inspect, text};
use crate::diagnostics::{codes, Diagnostic};

/// A log's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A header row naming the columns, then one row per sample.
    Csv,
    /// One JSON object per line.
    Jsonl,
    /// Apache Parquet, read in record batches.
    Parquet,
    /// Arrow IPC, file (`.arrow`, Feather v2) or stream (`.arrows`) format.
    Arrow,
    /// A ROS 2 bag (an MCAP file, a `.db3`, or a rosbag2 directory), read by topic.
    Bag,
}

/// The extensions logs are found by in a directory, and the format of each.
pub const EXTENSIONS: [(&str, Format); 11] = [
    ("csv", Format::Csv),
    ("jsonl", Format::Jsonl),
    ("ndjson", Format::Jsonl),
    ("parquet", Format::Parquet),
    ("pq", Format::Parquet),
    ("arrow", Format::Arrow),
    ("arrows", Format::Arrow),
    ("ipc", Format::Arrow),
    ("feather", Format::Arrow),
    ("mcap", Format::Bag),
    ("db3", Format::Bag),
];

impl Format {
    /// The format a path's extension names, if it names one.
    pub fn of_path(path: &str) -> Option<Format> {
        let ext = std::path::Path::new(path).extension()?.to_str()?.to_ascii_lowercase();
        EXTENSIONS.iter().find(|(e, _)| *e == ext).map(|(_, f)| *f)
    }

    /// Its name, as `--trace-format` and `format=` take it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Jsonl => "jsonl",
            Format::Parquet => "parquet",
            Format::Arrow => "arrow",
            Format::Bag => "bag",
        }
    }

    /// The format of the log at `path`: `given`, else the extension's, a
    /// rosbag2 directory's, else CSV (what a pipe or an unnamed file most
    /// likely is).
    pub fn detect(given: Option<Format>, path: &str, fs: &dyn FileAccess) -> Format {
        given.or_else(|| Format::of_path(path)).unwrap_or_else(|| if bag::is_rosbag2_dir(path, fs) { Format::Bag } else { Format::Csv })
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        match s.to_ascii_lowercase().as_str() {
            "mcap" | "db3" => Ok(Format::Bag),
            other => [Format::Csv, Format::Jsonl, Format::Parquet, Format::Arrow, Format::Bag].into_iter().find(|f| f.name() == other).ok_or_else(|| format!("`{s}` is not a log format: csv, jsonl, parquet, arrow, mcap, db3 or bag")),
        }
    }
}

/// Whether `path` names one log, not a fleet: a file, or a rosbag2
/// directory (one bag, however many files it has).
pub fn is_one_log(path: &str, fs: &dyn FileAccess) -> bool {
    !fs.is_dir(path) || bag::is_rosbag2_dir(path, fs)
}

/// The logs under the directory `dir`, searched recursively by extension
/// (rosbag2 directories each one log; links to directories not followed), sorted.
pub fn logs_under(dir: &str, fs: &dyn FileAccess) -> Vec<String> {
    fn walk(dir: &str, fs: &dyn FileAccess, logs: &mut Vec<String>) {
        let Ok(entries) = fs.read_dir(dir) else {
            return;
        };
        for path in entries {
            if bag::is_rosbag2_dir(&path, fs) {
                logs.push(path);
            } else if fs.is_dir(&path) {
                if !fs.is_link(&path) {
                    walk(&path, fs, logs);
                }
            } else if Format::of_path(&path).is_some() {
                logs.push(path);
            }
        }
    }
    let mut logs = Vec::new();
    walk(dir, fs, &mut logs);
    logs.sort();
    logs
}

/// How a log is read beyond the fields: what only bags need.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// Which time a bag's message is at.
    pub time_source: TimeSource,
    /// Definitions of message types a bag does not carry.
    pub definitions: Definitions,
}

/// A log to read: its path, its format and, for a bag, its files.
#[derive(Debug, Clone)]
pub struct Log {
    /// The path it was opened by.
    pub path: String,
    /// Its format.
    pub format: Format,
    /// A bag's files, in reading order.
    files: Vec<BagFile>,
}

impl Log {
    /// The log at `path` (`-`: standard input, CSV or JSON Lines), of the
    /// `given` format or the one [`Format::detect`] finds. A bag's files are
    /// found here; every other file is opened when it is read.
    pub fn open(path: &str, given: Option<Format>, fs: &dyn FileAccess) -> Result<Log, TraceError> {
        let format = Format::detect(given, path, fs);
        let files = match format {
            Format::Bag => bag::bag_files(path, fs)?,
            Format::Parquet | Format::Arrow if path == "-" => {
                return Err(Diagnostic::unlocated(codes::USAGE, "Parquet and Arrow logs are read from files, not standard input").into());
            }
            _ => Vec::new(),
        };
        Ok(Log { path: path.to_string(), format, files })
    }

    /// The streams its samples come in for these fields: a bag's topics (the
    /// states mapped into each, in the model's order), else the rows.
    pub fn streams(&self, fields: &Fields) -> Result<Vec<Stream>, TraceError> {
        match self.format {
            Format::Bag => bag::streams(fields),
            _ => Ok(Stream::rows(fields.states.len())),
        }
    }

    /// Whether its samples carry times without a time column (a bag's do).
    pub fn timed(&self) -> bool {
        self.format == Format::Bag
    }

    /// Read the fields' values, handing each sample to `sink` until it breaks.
    pub fn read(&self, fields: &Fields, options: &ReadOptions, fs: &dyn FileAccess, sink: &mut Sink<'_>) -> Result<Read, TraceError> {
        let unreadable = |e: std::io::Error| TraceError::from(Diagnostic::unlocated(codes::IO, format!("cannot read `{}`: {e}", self.path)));
        match self.format {
            Format::Csv | Format::Jsonl => text::read_text(fs.open_stream(&self.path).map_err(unreadable)?, self.format == Format::Jsonl, fields, sink),
            Format::Parquet => columnar::read_parquet(Chunks::new(fs.open(&self.path).map_err(unreadable)?).map_err(unreadable)?, fields, sink),
            Format::Arrow => columnar::read_arrow(fs.open(&self.path).map_err(unreadable)?, fields, sink),
            Format::Bag => bag::read_bag(&self.files, &mut |p| fs.open(p), fields, options.time_source, &options.definitions, sink),
        }
    }

    /// What it holds: a bag's topics, or a log's rows and columns.
    pub fn inspect(&self, definitions: &Definitions, fs: &dyn FileAccess) -> Result<Contents, TraceError> {
        let unreadable = |e: std::io::Error| TraceError::from(Diagnostic::unlocated(codes::IO, format!("cannot read `{}`: {e}", self.path)));
        Ok(match self.format {
            Format::Bag => {
                let (topics, cut) = bag::inspect(&self.files, &mut |p| fs.open(p), definitions)?;
                Contents::Bag { topics, cut }
            }
            Format::Csv | Format::Jsonl => Contents::Log(inspect::inspect_text(fs.open_stream(&self.path).map_err(unreadable)?, self.format == Format::Jsonl)?),
            Format::Parquet => Contents::Log(columnar::parquet_columns(Chunks::new(fs.open(&self.path).map_err(unreadable)?).map_err(unreadable)?)?),
            Format::Arrow => Contents::Log(columnar::arrow_columns(fs.open(&self.path).map_err(unreadable)?)?),
        })
    }

    /// Every message of the topics `paths` name, as decoded (a bag only):
    /// see [`bag::samples`].
    pub fn bag_samples(&self, paths: &[String], time: TimeSource, definitions: &Definitions, fs: &dyn FileAccess, on_sample: &mut bag::OnSample<'_>) -> Result<Vec<(String, Vec<String>)>, TraceError> {
        bag::samples(&self.files, &mut |p| fs.open(p), paths, time, definitions, on_sample)
    }
}

/// What a log holds, as `stlc inspect` lists it.
#[derive(Debug, Clone)]
pub enum Contents {
    /// A bag's topics, and where its recording was cut short, if it was.
    Bag {
        /// Its topics, in the order it declares them.
        topics: Vec<bag::TopicInfo>,
        /// Where it ends early.
        cut: Option<bag::Cut>,
    },
    /// A text or columnar log's rows and columns.
    Log(inspect::LogInfo),
}

/// A file opened through [`FileAccess`], read by the `parquet` crate at the
/// offsets it asks for (it reads the footer first, then each column chunk).
pub struct Chunks {
    input: std::sync::Arc<std::sync::Mutex<Box<dyn Input>>>,
    len: u64,
}

impl Chunks {
    fn new(mut input: Box<dyn Input>) -> std::io::Result<Chunks> {
        let len = input.seek(std::io::SeekFrom::End(0))?;
        Ok(Chunks { input: std::sync::Arc::new(std::sync::Mutex::new(input)), len })
    }

    fn read_at(&self, start: u64, buf: &mut [u8]) -> std::io::Result<usize> {
        let mut input = self.input.lock().map_err(|_| std::io::Error::other("a reader of this file panicked"))?;
        input.seek(std::io::SeekFrom::Start(start))?;
        bag::read_full(&mut *input, buf)
    }
}

/// A reader from one offset of a [`Chunks`] file on.
pub struct ChunkRead {
    chunks: Chunks,
    at: u64,
}

impl std::io::Read for ChunkRead {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.chunks.read_at(self.at, buf)?;
        self.at += n as u64;
        Ok(n)
    }
}

impl parquet::file::reader::Length for Chunks {
    fn len(&self) -> u64 {
        self.len
    }
}

impl parquet::file::reader::ChunkReader for Chunks {
    type T = std::io::BufReader<ChunkRead>;

    fn get_read(&self, start: u64) -> parquet::errors::Result<Self::T> {
        Ok(std::io::BufReader::new(ChunkRead { chunks: Chunks { input: self.input.clone(), len: self.len }, at: start }))
    }

    fn get_bytes(&self, start: u64, length: usize) -> parquet::errors::Result<bytes::Bytes> {
        let mut buf = vec![0u8; length];
        let n = self.read_at(start, &mut buf)?;
        if n < length {
            return Err(parquet::errors::ParquetError::EOF(format!("expected {length} bytes at {start}, found {n}")));
        }
        Ok(buf.into())
    }
}
