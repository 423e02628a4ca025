//! What every log reader takes and gives, whatever its format: the fields to
//! read in ([`Fields`]), samples out ([`Sample`], to a [`Sink`]), the streams
//! they come in ([`Stream`]), what a finished read says ([`Read`]), the
//! error ([`TraceError`]), and what the caller's file system gives the
//! readers ([`FileAccess`], [`Input`]). Nothing here knows a format, and nothing here knows
//! the monitor: the engine consumes samples, the readers produce them.

use std::ops::ControlFlow;

use crate::diagnostics::{codes, Diagnostic};

/// Where a log's values are: per state of the model its column or field path
/// (see [`super::path`]), and the time column if the samples are timestamped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fields {
    /// `states[i]` is read from this column or path.
    pub states: Vec<String>,
    /// The time column (seconds, or a Parquet/Arrow timestamp); without one,
    /// row k is step k. A bag's messages carry their own times.
    pub time: Option<String>,
}

/// Why a `STATE=FIELD` mapping is refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MapError {
    /// An entry without `=`.
    NoEquals(String),
    /// `STATE=` with nothing after it.
    EmptyField(String),
    /// The state is not one of the model's.
    NotAState {
        /// The entry as written.
        entry: String,
        /// The name before its `=`.
        state: String,
    },
}

impl MapError {
    /// What is wrong, and how to write it, as a diagnostic; `flag` names how
    /// the front end took the mapping (`--map`, `map=`).
    pub fn diagnostic(&self, flag: &str, states: &[String]) -> Diagnostic {
        match self {
            MapError::NoEquals(entry) => Diagnostic::unlocated(codes::USAGE, format!("{flag} {entry}: expected STATE=FIELD")).help(format!("e.g. {flag} x=pose.x,y=pose.y")),
            MapError::EmptyField(entry) => Diagnostic::unlocated(codes::USAGE, format!("{flag} {entry}: the field is empty")),
            MapError::NotAState { entry, state } => Diagnostic::unlocated(codes::USAGE, format!("{flag} {entry}: `{state}` is not a state of the model")).help(format!("the states are: {}", states.join(", "))),
        }
    }
}

impl Fields {
    /// Each state read from the field `map` gives it (`x=pose_x,y=pose.y`),
    /// else from a field of its own name.
    pub fn mapped(states: &[String], map: Option<&str>, time: Option<String>) -> Result<Fields, MapError> {
        let mut fields = states.to_vec();
        for entry in map.into_iter().flat_map(|m| m.split(',')).map(str::trim).filter(|e| !e.is_empty()) {
            let Some((state, field)) = entry.split_once('=') else {
                return Err(MapError::NoEquals(entry.to_string()));
            };
            let (state, field) = (state.trim(), field.trim());
            match states.iter().position(|s| s == state) {
                Some(i) if !field.is_empty() => fields[i] = field.to_string(),
                Some(_) => return Err(MapError::EmptyField(entry.to_string())),
                None => return Err(MapError::NotAState { entry: entry.to_string(), state: state.to_string() }),
            }
        }
        Ok(Fields { states: fields, time })
    }
}

/// A stream of samples: a log's rows are one (every state in each), a bag's
/// topics one each (the states mapped into that topic). Each stream is put on
/// the step grid from its own samples alone.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stream {
    /// The topic, for a bag; `None` for a log's rows.
    pub topic: Option<String>,
    /// Which states (indices into the model's) a sample's values are, in order.
    pub states: Vec<usize>,
}

impl Stream {
    /// The one stream of a log whose rows carry every one of `width` states.
    pub fn rows(width: usize) -> Vec<Stream> {
        vec![Stream { topic: None, states: (0..width).collect() }]
    }
}

/// One sample of a log: a row, or a bag's message.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Its stream (an index into the reader's [`Stream`]s).
    pub stream: usize,
    /// 0-based, counting the stream's samples (a log's rows, not header or
    /// blank lines; a topic's messages).
    pub index: usize,
    /// Its time in seconds, with a time column (always, for a bag).
    pub time: Option<f64>,
    /// The values of its stream's states, in that order.
    pub values: &'a [f64],
    /// Another sample is already at hand: a consumer that batches work may
    /// wait for it. One without (the last of what the reader has read so far,
    /// as when a live log pauses) is the time to catch up.
    pub more: bool,
}

/// Who a reader hands each sample to, until it breaks.
pub type Sink<'a> = dyn FnMut(Sample<'_>) -> ControlFlow<()> + 'a;

/// What a log's time column counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Clock {
    /// Seconds from any origin (a number column).
    #[default]
    Seconds,
    /// Seconds since the Unix epoch (a Parquet/Arrow timestamp, a bag's
    /// message times), shown in UTC.
    Timestamp,
}

/// A log read to its end (or to where the sink stopped).
#[derive(Debug, Clone, PartialEq)]
pub struct Read {
    /// Samples handed over.
    pub samples: usize,
    /// What its times count.
    pub clock: Clock,
    /// Where the recording was cut short (a recorder that crashed), if it was.
    pub cut: Option<RecordingCut>,
}

/// A recording that ends before its end (a recorder stopped without closing
/// the file): read up to its last complete record.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RecordingCut {
    /// The file that ends early.
    pub file: String,
    /// Its length up to the last complete record.
    pub byte: u64,
    /// The log time of the last message read from it (s since the epoch).
    pub last_message: Option<f64>,
    /// What is cut off (a chunk, a record's header, the footer).
    pub what: String,
}

/// A log that cannot be read, with the line it is on (1-based number, byte
/// offset, text) for the text formats: a log is streamed, not kept, so a report
/// shows that line only.
#[derive(Debug, Clone)]
pub struct TraceError {
    /// What is wrong, and where.
    pub diagnostic: Diagnostic,
    /// The offending line of a text log.
    pub excerpt: Option<(usize, usize, String)>,
}

impl TraceError {
    /// What the diagnostic's spans point into, for rendering: the excerpt of a
    /// text log (`name` is the log's name in reports).
    pub fn source<'a>(&'a self, name: &'a str) -> Option<crate::diagnostics::Source<'a>> {
        self.excerpt.as_ref().map(|(line, offset, text)| crate::diagnostics::Source { name, text, first_line: line - 1, offset: *offset })
    }
}

impl From<Diagnostic> for TraceError {
    fn from(diagnostic: Diagnostic) -> Self {
        TraceError { diagnostic, excerpt: None }
    }
}

/// A log error without a place in a text (binary formats, I/O).
pub fn unlocated(message: String) -> TraceError {
    Diagnostic::unlocated(codes::BAD_TRACE, message).into()
}

/// Something a log file is read from (a file, or bytes in memory).
pub trait Input: std::io::Read + std::io::Seek + Send {}
impl<T: std::io::Read + std::io::Seek + Send> Input for T {}

/// What finding and reading logs needs of a file system.
pub trait FileAccess: Sync {
    /// Open a file for reading.
    fn open(&self, path: &str) -> std::io::Result<Box<dyn Input>>;
    /// Open a text log, which may also be a stream (`-`, standard input).
    fn open_stream(&self, path: &str) -> std::io::Result<Box<dyn std::io::Read + Send>> {
        Ok(Box::new(self.open(path)?))
    }
    /// A whole text file.
    fn read_to_string(&self, path: &str) -> std::io::Result<String>;
    /// Whether `path` is a directory.
    fn is_dir(&self, path: &str) -> bool;
    /// The length of the file at `path`, or `None` if it is no file.
    fn file_len(&self, path: &str) -> Option<u64>;
    /// The paths of a directory's entries.
    fn read_dir(&self, path: &str) -> std::io::Result<Vec<String>>;
    /// Whether `path` is a symbolic link (a directory walk does not follow
    /// one into a directory: a link to a parent would never end).
    fn is_link(&self, _path: &str) -> bool {
        false
    }
}
