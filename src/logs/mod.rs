//! Logs and recordings, read into samples: the monitor's input, whatever
//! wrote it. [`contract`] is what every reader takes and gives (fields in,
//! `(stream, time, values)` samples out, the error); [`open`] finds a log's
//! format and files through the caller's file system and reads it through
//! one [`open::Log`] handle; [`path`] is the one field-path grammar of every
//! format. Under them, one folder per family:
//!
//! - [`text`]: CSV and JSON Lines, streamed line by line;
//! - [`columnar`]: Parquet (through the `parquet` crate) and Arrow IPC;
//! - [`bag`]: ROS 2 bags and Foxglove recordings (MCAP, rosbag2's SQLite).
//!
//! Nothing here knows the monitor: [`crate::monitor`] puts the samples on the
//! spec's step grid and evaluates the formula.

pub mod ahead;
pub mod bag;
pub(crate) mod codec;
pub mod columnar;
pub mod contract;
pub mod inspect;
pub mod open;
pub mod path;
pub mod text;

pub use contract::{unlocated, Clock, FileAccess, Fields, Input, Read, RecordingCut, Sample, Sink, Stream, TraceError};
pub use open::{Format, Log, ReadOptions};

/// The largest page, buffer, chunk or metadata block decoded (uncompressed):
/// larger ones are an error, not an allocation.
pub const MAX_PAGE: usize = 1 << 30;
