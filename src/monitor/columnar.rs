//! Parquet and Arrow IPC logs, read in record batches: memory is bounded by a
//! batch (and Parquet's pages), not by the log. Each state is a numeric column
//! of any width (integers, floats, decimals), found by name or by dotted path
//! into struct columns (`pose.x`); the time column may also be a timestamp or
//! duration of any unit. A null (at any level of the path) or a NaN is an error
//! naming the row and the column, never a skipped sample.

use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::*;
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Schema, TimeUnit};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;
use parquet::file::reader::ChunkReader;

use super::source::{unlocated, Clock, Fields, Read as LogRead, Row, TraceError};

/// Rows per record batch: a few hundred kilobytes for a handful of columns.
const BATCH_ROWS: usize = 8192;

/// The decoders' own panics: the parquet and arrow crates assert on some
/// malformed files instead of returning an error (found by fuzzing). Such a
/// panic is this log's E0501, not the end of the run: `decode` runs only their
/// code, never the sink's.
fn guarded<T>(what: &str, decode: impl FnOnce() -> Result<T, TraceError>) -> Result<T, TraceError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(decode)) {
        Ok(result) => result,
        Err(payload) => {
            let why = payload.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| payload.downcast_ref::<String>().cloned()).unwrap_or_default();
            Err(unlocated(format!("cannot read the {what} log: the file is malformed ({why})")))
        }
    }
}

/// Whether a panic at `file` (a source path) is one the readers here turn into an
/// error: a panic hook can leave those silent.
pub fn is_decoder_panic(file: &str) -> bool {
    ["/parquet-", "/arrow-"].iter().any(|c| file.contains(c))
}

/// A Parquet source that can be opened twice: once to check its dictionary
/// pages, once to decode it.
pub trait Reopen: ChunkReader + Sized + 'static {
    /// A second reader of the same bytes.
    fn reopen(&self) -> std::io::Result<Self>;
}

impl Reopen for std::fs::File {
    fn reopen(&self) -> std::io::Result<Self> {
        self.try_clone()
    }
}

impl Reopen for bytes::Bytes {
    fn reopen(&self) -> std::io::Result<Self> {
        Ok(self.clone())
    }
}

/// The Parquet decoder sizes a dictionary by its page header's value count
/// before it decodes it: a corrupt count asks for gigabytes (found by
/// fuzzing). So every dictionary page of the columns read is checked first
/// against the bytes it has: a plain-encoded value takes at least its type's
/// width. Data pages are skipped unread.
fn dictionaries_fit<R: Reopen>(file: &R, metadata: &parquet::file::metadata::ParquetMetaData, leaves: &[usize]) -> Result<(), TraceError> {
    use parquet::basic::Type as Physical;
    use parquet::column::page::{Page, PageReader};
    let cannot = |e: parquet::errors::ParquetError| unlocated(format!("cannot read the Parquet log: {e}"));
    let reader = Arc::new(file.reopen().map_err(|e| unlocated(format!("cannot read the Parquet log: {e}")))?);
    for group in metadata.row_groups() {
        for &leaf in leaves {
            let column = group.column(leaf);
            let bits_per_value: u64 = match column.column_type() {
                Physical::BOOLEAN => 1,
                Physical::INT32 | Physical::FLOAT | Physical::BYTE_ARRAY => 32,
                Physical::INT64 | Physical::DOUBLE => 64,
                Physical::INT96 => 96,
                Physical::FIXED_LEN_BYTE_ARRAY => 8 * column.column_descr().type_length().max(1) as u64,
            };
            let mut pages = parquet::file::serialized_reader::SerializedPageReader::new(reader.clone(), column, group.num_rows().max(0) as usize, None).map_err(cannot)?;
            while let Some(page) = pages.peek_next_page().map_err(cannot)? {
                if !page.is_dict {
                    pages.skip_next_page().map_err(cannot)?;
                    continue;
                }
                if let Some(Page::DictionaryPage { buf, num_values, .. }) = pages.get_next_page().map_err(cannot)? {
                    if num_values as u64 * bits_per_value > 8 * buf.len() as u64 {
                        return Err(unlocated(format!("cannot read the Parquet log: a dictionary page of column `{}` claims {num_values} values in {} bytes", column.column_path().string(), buf.len())));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Read a Parquet log, handing each row to `sink` until it breaks. Only the
/// columns `fields` names are decoded.
pub fn read_parquet<R: Reopen>(file: R, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let cannot = |e: parquet::errors::ParquetError| unlocated(format!("cannot read the Parquet log: {e}"));
    let reader = guarded("Parquet", || {
        let again = file.reopen().map_err(|e| unlocated(format!("cannot read the Parquet log: {e}")))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(cannot)?;
        check_paths(builder.schema(), fields)?;
        let wanted: Vec<&str> = fields.states.iter().chain(&fields.time).map(String::as_str).collect();
        let mask = ProjectionMask::columns(builder.parquet_schema(), wanted.iter().copied());
        let leaves: Vec<usize> = (0..builder.parquet_schema().num_columns()).filter(|i| mask.leaf_included(*i)).collect();
        dictionaries_fit(&again, builder.metadata(), &leaves)?;
        builder.with_batch_size(BATCH_ROWS).with_projection(mask).build().map_err(cannot)
    })?;
    read_batches("Parquet", reader.map(|b| b.map_err(|e| unlocated(format!("cannot read the Parquet log: {e}")))), fields, sink)
}

/// Read an Arrow IPC log, file format (Feather v2) or stream format, whichever
/// it is, handing each row to `sink` until it breaks.
pub fn read_arrow<R: Read + Seek>(mut file: R, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let cannot = |e: ArrowError| unlocated(format!("cannot read the Arrow log: {e}"));
    let io = |e: std::io::Error| unlocated(format!("cannot read the Arrow log: {e}"));
    let mut magic = [0u8; 6];
    let is_file = file.read_exact(&mut magic).is_ok() && &magic == b"ARROW1";
    let len = file.seek(SeekFrom::End(0)).map_err(io)?;
    if is_file { file_within(&mut file, len) } else { stream_within(&mut file, len) }.map_err(|why| unlocated(format!("cannot read the Arrow log: {why}")))?;
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    if is_file {
        let reader = guarded("Arrow", || arrow_ipc::reader::FileReader::try_new(file, None).map_err(cannot))?;
        check_paths(&reader.schema(), fields)?;
        read_batches("Arrow", reader.map(|b| b.map_err(cannot)), fields, sink)
    } else {
        let reader = guarded("Arrow", || arrow_ipc::reader::StreamReader::try_new(std::io::BufReader::new(file), None).map_err(cannot))?;
        check_paths(&reader.schema(), fields)?;
        read_batches("Arrow", reader.map(|b| b.map_err(cannot)), fields, sink)
    }
}

/// The Arrow IPC reader allocates what a length field claims before it reads:
/// a corrupt length would ask for gigabytes (found by fuzzing). So every length
/// is checked against the file's size first, reading headers only.
fn file_within<R: Read + Seek>(file: &mut R, len: u64) -> Result<(), String> {
    // ARROW1, padding, …, footer, footer length (i32), ARROW1.
    if len < 18 {
        return Err("too short for the file format".into());
    }
    let mut tail = [0u8; 10];
    file.seek(SeekFrom::Start(len - 10)).and_then(|_| file.read_exact(&mut tail)).map_err(|e| e.to_string())?;
    if &tail[4..] != b"ARROW1" {
        return Err("the file format's closing magic is missing (a truncated file?)".into());
    }
    let footer_len = i32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    if footer_len <= 0 || footer_len as u64 > len - 18 {
        return Err(format!("a footer of {footer_len} bytes in a file of {len}"));
    }
    let mut footer = vec![0u8; footer_len as usize];
    file.seek(SeekFrom::Start(len - 10 - footer_len as u64)).and_then(|_| file.read_exact(&mut footer)).map_err(|e| e.to_string())?;
    let footer = arrow_ipc::root_as_footer(&footer).map_err(|e| format!("the footer does not parse: {e}"))?;
    let blocks = footer.recordBatches().into_iter().flatten().chain(footer.dictionaries().into_iter().flatten());
    for b in blocks {
        let end = (b.offset() as i128) + (b.metaDataLength() as i128) + (b.bodyLength() as i128);
        if b.offset() < 0 || b.metaDataLength() < 0 || b.bodyLength() < 0 || end > len as i128 {
            return Err(format!("a block of {} + {} bytes at {} in a file of {len}", b.metaDataLength(), b.bodyLength(), b.offset()));
        }
    }
    Ok(())
}

/// [`file_within`] for the stream format: each message's metadata and body fit
/// in what is left of the file.
fn stream_within<R: Read + Seek>(file: &mut R, len: u64) -> Result<(), String> {
    let mut at = file.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
    let mut word = [0u8; 4];
    let mut meta = Vec::new();
    while at + 4 <= len {
        file.read_exact(&mut word).map_err(|e| e.to_string())?;
        at += 4;
        // Since format 0.15 a length follows a 0xFFFFFFFF continuation marker.
        if word == [0xFF; 4] {
            if at + 4 > len {
                break;
            }
            file.read_exact(&mut word).map_err(|e| e.to_string())?;
            at += 4;
        }
        let meta_len = i32::from_le_bytes(word);
        if meta_len == 0 {
            return Ok(());
        }
        if meta_len < 0 || at + meta_len as u64 > len {
            return Err(format!("a message of {meta_len} bytes at {at} in a file of {len}"));
        }
        meta.resize(meta_len as usize, 0);
        file.read_exact(&mut meta).map_err(|e| e.to_string())?;
        at += meta_len as u64;
        let body = arrow_ipc::root_as_message(&meta).map_err(|e| format!("a message header does not parse: {e}"))?.bodyLength();
        if body < 0 || at + body as u64 > len {
            return Err(format!("a message body of {body} bytes at {at} in a file of {len}"));
        }
        at = file.seek(SeekFrom::Current(body)).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Every path of `fields` names a column of `schema`, through struct fields:
/// checked before any row is read, naming the columns there are.
fn check_paths(schema: &Schema, fields: &Fields) -> Result<(), TraceError> {
    let names = |fs: &arrow_schema::Fields| fs.iter().map(|f| f.name().as_str()).collect::<Vec<_>>().join(", ");
    for path in fields.states.iter().chain(&fields.time) {
        let mut parts = path.split('.');
        let top = parts.next().unwrap_or_default();
        let Some((_, mut field)) = schema.fields().find(top) else {
            return Err(unlocated(format!("the log has no column `{path}` (columns: {})", names(schema.fields()))));
        };
        let mut at = top.to_string();
        for part in parts {
            let DataType::Struct(children) = field.data_type() else {
                return Err(unlocated(format!("the log has no column `{path}`: `{at}` is a {}, not a struct", field.data_type())));
            };
            let Some((_, child)) = children.find(part) else {
                return Err(unlocated(format!("the log has no column `{path}`: `{part}` is not a field of `{at}` (fields: {})", names(children))));
            };
            field = child;
            at = format!("{at}.{part}");
        }
    }
    Ok(())
}

fn read_batches(what: &str, mut batches: impl Iterator<Item = Result<RecordBatch, TraceError>>, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); fields.states.len()];
    let mut times: Vec<f64> = Vec::new();
    let mut sample: Vec<f64> = Vec::with_capacity(fields.states.len());
    let mut rows = 0;
    let mut clock = Clock::Seconds;
    while let Some(batch) = guarded(what, || batches.next().transpose())? {
        for (path, out) in fields.states.iter().zip(&mut columns) {
            values(&batch, path, rows, Kind::State, out)?;
        }
        if let Some(path) = &fields.time {
            clock = values(&batch, path, rows, Kind::Time, &mut times)?;
        }
        // A batch is decoded whole: its last row is the one with nothing more at hand.
        let n = batch.num_rows();
        for i in 0..n {
            sample.clear();
            sample.extend(columns.iter().map(|c| c[i]));
            let time = fields.time.as_ref().map(|_| times[i]);
            if sink(Row { index: rows + i, time, values: &sample, more: i + 1 < n }).is_break() {
                return Ok(LogRead { rows: rows + i + 1, clock });
            }
        }
        rows += batch.num_rows();
    }
    if rows == 0 {
        return Err(unlocated("the log has no rows".into()));
    }
    Ok(LogRead { rows, clock })
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    State,
    Time,
}

/// The column at dotted `path` of `batch` as numbers into `out` (seconds for a
/// time); `first_row` is the batch's first row in the log, for messages. What
/// the column counts, if it is a time.
fn values(batch: &RecordBatch, path: &str, first_row: usize, kind: Kind, out: &mut Vec<f64>) -> Result<Clock, TraceError> {
    let mut parts = path.split('.');
    let top = parts.next().unwrap_or_default();
    let Some(mut column) = batch.column_by_name(top).cloned() else {
        let names: Vec<&str> = batch.schema_ref().fields().iter().map(|f| f.name().as_str()).collect();
        return Err(unlocated(format!("the log has no column `{path}` (columns: {})", names.join(", "))));
    };
    // Every level of the path, for nulls: a null struct is a null field.
    let mut levels: Vec<ArrayRef> = vec![column.clone()];
    for part in parts {
        let Some(child) = column.as_struct_opt().and_then(|s| s.column_by_name(part)).cloned() else {
            return Err(unlocated(format!("the log has no column `{path}`: `{part}` is not a field there")));
        };
        column = child;
        levels.push(column.clone());
    }
    if let Some(i) = (0..column.len()).find(|&i| levels.iter().any(|l| l.is_null(i))) {
        return Err(unlocated(format!("row {}, column `{path}`: null (a missing value is not a sample)", first_row + i + 1)));
    }
    out.clear();
    convert(&column, kind, out).map_err(|t| unlocated(format!("column `{path}` has type {t}, not {}", if kind == Kind::Time { "a number of seconds or a timestamp" } else { "a number" })))?;
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(unlocated(format!("row {}, column `{path}`: {} is not a finite number", first_row + i + 1, out[i])));
    }
    Ok(if matches!(column.data_type(), DataType::Timestamp(..)) { Clock::Timestamp } else { Clock::Seconds })
}

/// Append `column`'s values to `out` as f64 (seconds for times), or give the
/// type that has no such reading.
fn convert(column: &ArrayRef, kind: Kind, out: &mut Vec<f64>) -> Result<(), DataType> {
    macro_rules! primitive {
        ($t:ty, $f:expr) => {{
            let f = $f;
            out.extend(column.as_primitive::<$t>().values().iter().map(|v| f(*v)));
            Ok(())
        }};
    }
    let scale = |unit: &TimeUnit| match unit {
        TimeUnit::Second => 1.0,
        TimeUnit::Millisecond => 1e-3,
        TimeUnit::Microsecond => 1e-6,
        TimeUnit::Nanosecond => 1e-9,
    };
    match column.data_type() {
        DataType::Float64 => primitive!(Float64Type, |v: f64| v),
        DataType::Float32 => primitive!(Float32Type, |v: f32| v as f64),
        DataType::Float16 => primitive!(Float16Type, f64::from),
        DataType::Int8 => primitive!(Int8Type, |v: i8| v as f64),
        DataType::Int16 => primitive!(Int16Type, |v: i16| v as f64),
        DataType::Int32 => primitive!(Int32Type, |v: i32| v as f64),
        DataType::Int64 => primitive!(Int64Type, |v: i64| v as f64),
        DataType::UInt8 => primitive!(UInt8Type, |v: u8| v as f64),
        DataType::UInt16 => primitive!(UInt16Type, |v: u16| v as f64),
        DataType::UInt32 => primitive!(UInt32Type, |v: u32| v as f64),
        DataType::UInt64 => primitive!(UInt64Type, |v: u64| v as f64),
        DataType::Decimal32(_, s) => {
            let d = 10f64.powi(*s as i32);
            primitive!(Decimal32Type, move |v: i32| v as f64 / d)
        }
        DataType::Decimal64(_, s) => {
            let d = 10f64.powi(*s as i32);
            primitive!(Decimal64Type, move |v: i64| v as f64 / d)
        }
        DataType::Decimal128(_, s) => {
            let d = 10f64.powi(*s as i32);
            primitive!(Decimal128Type, move |v: i128| v as f64 / d)
        }
        DataType::Timestamp(unit, _) | DataType::Duration(unit) if kind == Kind::Time => {
            let f = scale(unit);
            match (column.data_type(), unit) {
                (DataType::Timestamp(..), TimeUnit::Second) => {
                    primitive!(TimestampSecondType, move |v: i64| v as f64 * f)
                }
                (DataType::Timestamp(..), TimeUnit::Millisecond) => {
                    primitive!(TimestampMillisecondType, move |v: i64| v as f64 * f)
                }
                (DataType::Timestamp(..), TimeUnit::Microsecond) => {
                    primitive!(TimestampMicrosecondType, move |v: i64| v as f64 * f)
                }
                (DataType::Timestamp(..), TimeUnit::Nanosecond) => {
                    primitive!(TimestampNanosecondType, move |v: i64| v as f64 * f)
                }
                (_, TimeUnit::Second) => primitive!(DurationSecondType, move |v: i64| v as f64 * f),
                (_, TimeUnit::Millisecond) => {
                    primitive!(DurationMillisecondType, move |v: i64| v as f64 * f)
                }
                (_, TimeUnit::Microsecond) => {
                    primitive!(DurationMicrosecondType, move |v: i64| v as f64 * f)
                }
                (_, TimeUnit::Nanosecond) => {
                    primitive!(DurationNanosecondType, move |v: i64| v as f64 * f)
                }
            }
        }
        other => Err(other.clone()),
    }
}
