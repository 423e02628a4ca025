//! Apache Parquet through the `parquet` crate's typed column readers (no
//! Arrow layer): the schema tree for names and struct paths, then the column
//! chunks the fields name, a batch of rows at a time, row group after row
//! group. Every encoding, codec and page version the crate reads is read
//! (dictionaries, DELTA_*, BYTE_STREAM_SPLIT, Snappy, gzip, LZ4, zstd,
//! Brotli). Repeated (list) columns are no states; a null at any level of the
//! path is an error naming its row.


use parquet::basic::{ConvertedType, LogicalType, Repetition, TimeUnit, Type as Physical};
use parquet::column::reader::{ColumnReader, ColumnReaderImpl};
use parquet::data_type::DataType;
use parquet::file::reader::{ChunkReader, FileReader, SerializedFileReader};
use parquet::schema::types::Type as SchemaType;

use super::{big_integer, check_finite, decimal, guarded, half_to_f64, not_a_number, null_at, Kind, Number, Rows};
use crate::logs::path;
use crate::logs::contract::{unlocated, Clock, Fields, Read as LogRead, Sink, TraceError};
use crate::logs::inspect::{ColumnInfo, LogInfo};

/// Rows decoded per column before they are handed on.
const BATCH_ROWS: usize = 8192;

/// The Julian day of 1970-01-01 (INT96 timestamps count Julian days).
const JULIAN_DAY_OF_EPOCH: i128 = 2_440_588;

fn bad(why: impl std::fmt::Display) -> TraceError {
    unlocated(format!("cannot read the Parquet log: {why}"))
}

/// A type's name in messages: the physical type and its annotation
/// (`INT64 (TIMESTAMP)`, `a group (LIST)`).
fn type_name(t: &SchemaType) -> String {
    let info = t.get_basic_info();
    let annotation = match info.logical_type_ref() {
        Some(LogicalType::String) => Some("STRING".to_string()),
        Some(LogicalType::Decimal(_)) => Some("DECIMAL".to_string()),
        Some(LogicalType::Integer(_)) => Some("INTEGER".to_string()),
        Some(LogicalType::Timestamp(_)) => Some("TIMESTAMP".to_string()),
        Some(LogicalType::Float16) => Some("FLOAT16".to_string()),
        Some(other) => Some(format!("{other:?}").split(['(', ' ', '{']).next().unwrap_or("").to_ascii_uppercase()),
        None if info.converted_type() != ConvertedType::NONE => Some(info.converted_type().to_string()),
        None => None,
    };
    let base = if t.is_primitive() { t.get_physical_type().to_string() } else { "a group".to_string() };
    match annotation {
        Some(a) => format!("{base} ({a})"),
        None => base,
    }
}

/// How a leaf's values read as numbers (`digits`: a plain INT64 the stored
/// Arrow schema calls a duration, of that unit), or `None`.
fn reading(t: &SchemaType, duration: Option<i32>, kind: Kind) -> Option<Number> {
    let SchemaType::PrimitiveType { type_length: length, scale, .. } = *t else {
        return None;
    };
    let info = t.get_basic_info();
    let physical = t.get_physical_type();
    let unit = |u: &TimeUnit| match u {
        TimeUnit::MILLIS => 3,
        TimeUnit::MICROS => 6,
        TimeUnit::NANOS => 9,
    };
    let number = match (info.logical_type_ref(), physical) {
        (Some(LogicalType::Integer(int)), Physical::INT32 | Physical::INT64) => {
            if int.is_signed {
                Number::Plain
            } else {
                Number::Unsigned
            }
        }
        (Some(LogicalType::Decimal(d)), Physical::INT32 | Physical::INT64 | Physical::BYTE_ARRAY | Physical::FIXED_LEN_BYTE_ARRAY) => Number::Decimal(d.scale),
        (Some(LogicalType::Timestamp(ts)), Physical::INT64) => Number::Timestamp(unit(&ts.unit)),
        (Some(LogicalType::Float16), Physical::FIXED_LEN_BYTE_ARRAY) if length == 2 => Number::Half,
        (Some(_), _) => return None,
        (None, p) => match (info.converted_type(), p) {
            (ConvertedType::NONE, Physical::INT64) if duration.is_some() => Number::Duration(duration.unwrap_or(0)),
            (ConvertedType::NONE, Physical::BOOLEAN | Physical::INT32 | Physical::INT64 | Physical::FLOAT | Physical::DOUBLE) => Number::Plain,
            (ConvertedType::NONE, Physical::INT96) => Number::Timestamp(9),
            (ConvertedType::INT_8 | ConvertedType::INT_16 | ConvertedType::INT_32 | ConvertedType::INT_64, Physical::INT32 | Physical::INT64) => Number::Plain,
            (ConvertedType::UINT_8 | ConvertedType::UINT_16 | ConvertedType::UINT_32 | ConvertedType::UINT_64, Physical::INT32 | Physical::INT64) => Number::Unsigned,
            (ConvertedType::DECIMAL, Physical::INT32 | Physical::INT64 | Physical::BYTE_ARRAY | Physical::FIXED_LEN_BYTE_ARRAY) => Number::Decimal(scale),
            (ConvertedType::TIMESTAMP_MILLIS, Physical::INT64) => Number::Timestamp(3),
            (ConvertedType::TIMESTAMP_MICROS, Physical::INT64) => Number::Timestamp(6),
            _ => return None,
        },
    };
    (kind == Kind::Time || !number.is_time_only()).then_some(number)
}

/// A column the fields name: its leaf and how its values read.
struct Wanted {
    /// As the fields name it (for messages).
    path: String,
    leaf: usize,
    number: Number,
    /// The definition level of a present value (the optional levels on the path).
    max_def: i16,
}

/// Find `field` in the schema: a struct path, or a flattened name with dots.
fn resolve(root: &SchemaType, leaves: &[Vec<String>], field: &str, kind: Kind, durations: &[(String, i32)]) -> Result<Wanted, TraceError> {
    let readings = path::readings(field).map_err(unlocated)?;
    let mut first_error = None;
    for parts in &readings {
        match resolve_parts(root, leaves, field, parts, kind, durations) {
            Ok(w) => return Ok(w),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or_else(|| unlocated(format!("the log has no column `{field}`"))))
}

fn resolve_parts(root: &SchemaType, leaves: &[Vec<String>], field: &str, parts: &[String], kind: Kind, durations: &[(String, i32)]) -> Result<Wanted, TraceError> {
    let names = |t: &SchemaType| t.get_fields().iter().map(|c| c.name().to_string()).collect::<Vec<_>>().join(", ");
    let mut node = root;
    let mut at = String::new();
    let mut max_def = 0i16;
    let mut repeated = false;
    for (i, part) in parts.iter().enumerate() {
        if node.is_primitive() {
            return Err(unlocated(format!("the log has no column `{field}`: `{at}` is a {}, not a struct", type_name(node))));
        }
        let Some(child) = node.get_fields().iter().find(|c| c.name() == part) else {
            return Err(unlocated(if i == 0 {
                format!("the log has no column `{field}` (columns: {})", names(root))
            } else {
                format!("the log has no column `{field}`: `{part}` is not a field of `{at}` (fields: {})", names(node))
            }));
        };
        node = child;
        let repetition = node.get_basic_info().has_repetition().then(|| node.get_basic_info().repetition());
        repeated |= repetition == Some(Repetition::REPEATED);
        max_def += i16::from(matches!(repetition, Some(Repetition::OPTIONAL | Repetition::REPEATED)));
        at = if at.is_empty() { part.clone() } else { format!("{at}.{part}") };
    }
    if repeated || !node.is_primitive() {
        let what = if repeated { "a list (repeated)".to_string() } else { type_name(node) };
        return Err(not_a_number(field, &what, kind));
    }
    let leaf = leaves.iter().position(|l| l.as_slice() == parts).ok_or_else(|| bad(format!("column `{field}` is not a leaf of the schema")))?;
    let duration = durations.iter().find(|(p, _)| *p == parts.join(".")).map(|d| d.1);
    let number = reading(node, duration, kind).ok_or_else(|| not_a_number(field, &type_name(node), kind))?;
    Ok(Wanted { path: field.to_string(), leaf, number, max_def })
}

/// Columns the stored Arrow schema calls durations, with their units' digits.
type Durations = Vec<(String, i32)>;

/// The file opened: its reader, and the durations its stored Arrow schema names.
fn open<R: ChunkReader + 'static>(file: R) -> Result<(SerializedFileReader<R>, Durations), TraceError> {
    let reader = guarded(|| SerializedFileReader::new(file)).map_err(bad)?.map_err(bad)?;
    let durations = reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == "ARROW:schema"))
        .and_then(|k| k.value.as_deref())
        .map(|v| super::arrow::durations_in_stored_schema(v.as_bytes()))
        .unwrap_or_default();
    Ok((reader, durations))
}

/// Every leaf's path, in column order.
fn leaf_paths<R: ChunkReader + 'static>(reader: &SerializedFileReader<R>) -> Vec<Vec<String>> {
    reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.path().parts().to_vec()).collect()
}

/// The columns (leaf paths, with their types) and rows of a Parquet log.
pub fn parquet_columns<R: ChunkReader + 'static>(file: R) -> Result<LogInfo, TraceError> {
    let (reader, durations) = open(file)?;
    let meta = reader.metadata().file_metadata();
    let rows = usize::try_from(meta.num_rows()).unwrap_or(0);
    fn walk(node: &SchemaType, prefix: &[String], repeated: bool, durations: &[(String, i32)], out: &mut Vec<ColumnInfo>) {
        for c in node.get_fields() {
            let names: Vec<String> = prefix.iter().cloned().chain([c.name().to_string()]).collect();
            // As --map takes it: a name with a dot in quotes.
            let name = path::join(&names);
            let dotted = names.join(".");
            let info = c.get_basic_info();
            let repeated = repeated || (info.has_repetition() && info.repetition() == Repetition::REPEATED);
            if c.is_primitive() {
                let duration = durations.iter().find(|(p, _)| *p == dotted).map(|d| d.1);
                let numeric = !repeated && (reading(c, duration, Kind::State).is_some() || reading(c, duration, Kind::Time).is_some());
                let kind = if repeated { format!("list of {}", type_name(c)) } else { type_name(c) };
                out.push(ColumnInfo { kind, name, numeric });
            } else {
                walk(c, &names, repeated, durations, out);
            }
        }
    }
    let mut columns = Vec::new();
    walk(meta.schema(), &[], false, &durations, &mut columns);
    Ok(LogInfo { format: "parquet", rows, columns })
}

/// Read a Parquet log, handing each row to `sink` until it breaks. Only the
/// columns `fields` names are decoded.
pub fn read_parquet<R: ChunkReader + 'static>(file: R, fields: &Fields, sink: &mut Sink<'_>) -> Result<LogRead, TraceError> {
    let len = file.len();
    let (reader, durations) = open(file)?;
    let root = reader.metadata().file_metadata().schema();
    let leaves = leaf_paths(&reader);
    let states = fields.states.iter().map(|p| resolve(root, &leaves, p, Kind::State, &durations)).collect::<Result<Vec<_>, _>>()?;
    let time = fields.time.as_ref().map(|p| resolve(root, &leaves, p, Kind::Time, &durations)).transpose()?;
    let clock = if time.as_ref().is_some_and(|t| matches!(t.number, Number::Timestamp(_))) { Clock::Timestamp } else { Clock::Seconds };

    let mut rows = Rows::new(sink);
    let mut state_values: Vec<Vec<f64>> = vec![Vec::new(); states.len()];
    let mut time_values = Vec::new();
    let mut first_row = 0usize;
    for g in 0..reader.num_row_groups() {
        let group = guarded(|| reader.get_row_group(g)).map_err(bad)?.map_err(bad)?;
        let num_rows = usize::try_from(group.metadata().num_rows()).map_err(|_| bad(format!("row group {g} of {} rows", group.metadata().num_rows())))?;
        // An empty row group (pyarrow writes one for an empty batch) has nothing to read.
        if num_rows == 0 {
            continue;
        }
        let open = |w: &Wanted| {
            chunk_in_file(group.metadata().column(w.leaf), len).map_err(|e| bad(format!("column `{}`, row group {g}: {e}", w.path)))?;
            let reader = guarded(|| group.get_column_reader(w.leaf)).and_then(|r| r.map_err(|e| e.to_string())).map_err(|e| bad(format!("column `{}`: {e}", w.path)))?;
            Ok::<_, TraceError>(Column { reader, defs: Vec::new(), buffers: Buffers::default() })
        };
        let mut state_columns = states.iter().map(open).collect::<Result<Vec<_>, _>>()?;
        let mut time_column = time.as_ref().map(open).transpose()?;
        let mut done = 0;
        while done < num_rows {
            let n = BATCH_ROWS.min(num_rows - done);
            for ((c, w), out) in state_columns.iter_mut().zip(&states).zip(&mut state_values) {
                c.take(w, first_row + done, n, out)?;
            }
            if let (Some(c), Some(w)) = (&mut time_column, &time) {
                c.take(w, first_row + done, n, &mut time_values)?;
            }
            if rows.batch(&state_values, time_column.as_ref().map(|_| time_values.as_slice()), n).is_break() {
                return rows.done(clock);
            }
            done += n;
        }
        first_row += num_rows;
    }
    rows.done(clock)
}

/// A column chunk's pages lie in the file (the crate asserts what a corrupt
/// footer can break: offsets and sizes that are not negative).
fn chunk_in_file(c: &parquet::file::metadata::ColumnChunkMetaData, file_len: u64) -> Result<(), String> {
    let start = c.dictionary_page_offset().unwrap_or_else(|| c.data_page_offset());
    let size = c.compressed_size();
    let end = u64::try_from(start).ok().zip(u64::try_from(size).ok()).and_then(|(s, n)| s.checked_add(n));
    match end {
        Some(end) if end <= file_len && c.data_page_offset() >= 0 => Ok(()),
        _ => Err(format!("its chunk of {size} bytes at {start} is outside the file of {file_len} bytes")),
    }
}

/// One wanted column's reader in a row group, and its buffers kept from batch to batch.
struct Column {
    reader: ColumnReader,
    defs: Vec<i16>,
    buffers: Buffers,
}

#[derive(Default)]
struct Buffers {
    bools: Vec<bool>,
    i32s: Vec<i32>,
    i64s: Vec<i64>,
    i96s: Vec<parquet::data_type::Int96>,
    f32s: Vec<f32>,
    f64s: Vec<f64>,
    bytes: Vec<parquet::data_type::ByteArray>,
    fixed: Vec<parquet::data_type::FixedLenByteArray>,
}

/// Read `n` records (rows) of a flat column: the values of the present ones,
/// and their definition levels; `Err` if the chunk ends first.
fn records<T: DataType>(r: &mut ColumnReaderImpl<T>, n: usize, defs: &mut Vec<i16>, values: &mut Vec<T::T>, path: &str) -> Result<(), TraceError> {
    defs.clear();
    values.clear();
    let mut got = 0;
    while got < n {
        let (records, _, _) = guarded(|| r.read_records(n - got, Some(&mut *defs), None, values)).and_then(|r| r.map_err(|e| e.to_string())).map_err(|e| bad(format!("column `{path}`: {e}")))?;
        if records == 0 {
            return Err(bad(format!("column `{path}` ends {} rows before its row group", n - got)));
        }
        got += records;
    }
    Ok(())
}

impl Column {
    /// The next `n` rows (from row `first`, 0-based in the log) as numbers.
    fn take(&mut self, w: &Wanted, first: usize, n: usize, out: &mut Vec<f64>) -> Result<(), TraceError> {
        let Column { reader, defs, buffers: b } = self;
        out.clear();
        let p = w.path.as_str();
        let number = w.number;
        match reader {
            ColumnReader::BoolColumnReader(r) => {
                records(r, n, defs, &mut b.bools, p)?;
                out.extend(b.bools.iter().map(|v| f64::from(u8::from(*v))));
            }
            ColumnReader::Int32ColumnReader(r) => {
                records(r, n, defs, &mut b.i32s, p)?;
                out.extend(b.i32s.iter().map(|v| match number {
                    Number::Unsigned => f64::from(*v as u32),
                    other => other.integer(i128::from(*v)),
                }));
            }
            ColumnReader::Int64ColumnReader(r) => {
                records(r, n, defs, &mut b.i64s, p)?;
                out.extend(b.i64s.iter().map(|v| match number {
                    Number::Unsigned => *v as u64 as f64,
                    Number::Plain => *v as f64,
                    other => other.integer(i128::from(*v)),
                }));
            }
            ColumnReader::Int96ColumnReader(r) => {
                records(r, n, defs, &mut b.i96s, p)?;
                out.extend(b.i96s.iter().map(|v| {
                    // Nanoseconds of the day (low 8 bytes), then the Julian day.
                    let d = v.data();
                    let nanos = (i128::from(d[1]) << 32) | i128::from(d[0]);
                    let ns = (i128::from(d[2]) - JULIAN_DAY_OF_EPOCH) * 86_400_000_000_000 + nanos;
                    decimal(ns < 0, ns.unsigned_abs(), 9, || ns.to_string())
                }));
            }
            ColumnReader::FloatColumnReader(r) => {
                records(r, n, defs, &mut b.f32s, p)?;
                out.extend(b.f32s.iter().map(|v| f64::from(*v)));
            }
            ColumnReader::DoubleColumnReader(r) => {
                records(r, n, defs, &mut b.f64s, p)?;
                out.extend_from_slice(&b.f64s);
            }
            ColumnReader::ByteArrayColumnReader(r) => {
                records(r, n, defs, &mut b.bytes, p)?;
                out.extend(b.bytes.iter().map(|v| big_integer(v.data(), number)));
            }
            ColumnReader::FixedLenByteArrayColumnReader(r) => {
                records(r, n, defs, &mut b.fixed, p)?;
                out.extend(b.fixed.iter().map(|v| match (number, v.data()) {
                    (Number::Half, [lo, hi]) => half_to_f64(u16::from_le_bytes([*lo, *hi])),
                    (_, bytes) => big_integer(bytes, number),
                }));
            }
        }
        if w.max_def > 0 {
            if let Some(i) = defs.iter().position(|d| *d < w.max_def) {
                return Err(null_at(p, first + i));
            }
        }
        if out.len() != n {
            return Err(bad(format!("column `{p}`: {} values for {n} rows", out.len())));
        }
        check_finite(p, first, out)
    }
}
