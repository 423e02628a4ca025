//! Apache Parquet: the footer's metadata (Thrift compact), the schema tree,
//! and the pages of the column chunks the fields name. Each wanted column is a
//! cursor over its chunk that decodes one page at a time (data pages v1 and v2,
//! dictionary pages; PLAIN, dictionary, RLE, DELTA_BINARY_PACKED and
//! BYTE_STREAM_SPLIT encodings), so memory is a page per column. Repeated
//! (list) columns are no states; a null at any level of the path is an error.

use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;

use super::codec::{self, Codec};
use super::thrift::{self, Thrift};
use super::{big_integer, check_finite, half_to_f64, not_a_number, null_at, Kind, Number, Rows, MAX_PAGE};
use crate::monitor::source::{unlocated, Clock, ColumnInfo, Fields, LogInfo, Read as LogRead, Row, TraceError};

/// Rows decoded per column before they are handed on.
const BATCH_ROWS: usize = 8192;

fn bad(why: impl std::fmt::Display) -> TraceError {
    unlocated(format!("cannot read the Parquet log: {why}"))
}

/// Parquet's physical types.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Physical {
    Boolean,
    Int32,
    Int64,
    Int96,
    Float,
    Double,
    ByteArray,
    FixedLenByteArray(usize),
}

impl Physical {
    fn name(self) -> &'static str {
        match self {
            Physical::Boolean => "BOOLEAN",
            Physical::Int32 => "INT32",
            Physical::Int64 => "INT64",
            Physical::Int96 => "INT96",
            Physical::Float => "FLOAT",
            Physical::Double => "DOUBLE",
            Physical::ByteArray => "BYTE_ARRAY",
            Physical::FixedLenByteArray(_) => "FIXED_LEN_BYTE_ARRAY",
        }
    }

    /// Bytes per plain-encoded value (byte arrays: at least their length prefix).
    fn width(self) -> usize {
        match self {
            Physical::Boolean => 0,
            Physical::Int32 | Physical::Float | Physical::ByteArray => 4,
            Physical::Int64 | Physical::Double => 8,
            Physical::Int96 => 12,
            Physical::FixedLenByteArray(n) => n,
        }
    }
}

/// A schema element's logical annotation, as far as numbers need it.
#[derive(Clone, Debug, PartialEq)]
enum Logical {
    None,
    String,
    Decimal { scale: i32 },
    Integer { bits: u8, signed: bool },
    Timestamp { seconds_per_unit: f64 },
    Float16,
    /// Any other annotation, by name (DATE, TIME, JSON, UUID, LIST, MAP, …).
    Other(&'static str),
}

#[derive(Debug)]
struct Element {
    name: String,
    physical: Option<Physical>,
    /// 0 required, 1 optional, 2 repeated.
    repetition: i32,
    num_children: usize,
    logical: Logical,
}

/// The schema as a tree; leaves are numbered in column order.
struct Node {
    element: Element,
    children: Vec<Node>,
    leaf: Option<usize>,
}

/// A column chunk of a row group, as the metadata describes it.
struct Chunk {
    codec: i32,
    num_values: i64,
    start: i64,
    size: i64,
}

struct Metadata {
    schema: Vec<Element>,
    groups: Vec<(i64, Vec<Chunk>)>,
    /// The Arrow schema a writer from the Arrow family stored (`ARROW:schema`),
    /// which alone says that an INT64 column is a duration.
    arrow_schema: Option<Vec<u8>>,
}

fn logical_type(t: &mut Thrift) -> thrift::Result<Logical> {
    let mut out = Logical::Other("an unknown logical type");
    t.read_struct(|t, id, _| {
        out = match id {
            5 => {
                let mut scale = 0;
                t.read_struct(|t, id, ty| match id {
                    1 => t.i32(ty).map(|s| scale = s).map(|_| true),
                    _ => Ok(false),
                })?;
                Logical::Decimal { scale }
            }
            8 => {
                let mut seconds_per_unit = 1e-3;
                t.read_struct(|t, id, _| match id {
                    // TimeUnit: a union of empty structs, 1 millis, 2 micros, 3 nanos.
                    2 => t
                        .read_struct(|_, unit, _| {
                            seconds_per_unit = [1e-3, 1e-6, 1e-9][(unit.clamp(1, 3) - 1) as usize];
                            Ok(false)
                        })
                        .map(|_| true),
                    _ => Ok(false),
                })?;
                Logical::Timestamp { seconds_per_unit }
            }
            10 => {
                let (mut bits, mut signed) = (64, true);
                t.read_struct(|t, id, ty| {
                    match id {
                        1 => bits = t.i32(ty)? as u8,
                        2 => signed = t.bool(ty)?,
                        _ => return Ok(false),
                    }
                    Ok(true)
                })?;
                Logical::Integer { bits, signed }
            }
            // The other annotations are empty structs, skipped.
            other => {
                out = match other {
                    1 => Logical::String,
                    2 => Logical::Other("MAP"),
                    3 => Logical::Other("LIST"),
                    4 => Logical::Other("ENUM"),
                    6 => Logical::Other("DATE"),
                    7 => Logical::Other("TIME"),
                    12 => Logical::Other("JSON"),
                    13 => Logical::Other("BSON"),
                    14 => Logical::Other("UUID"),
                    15 => Logical::Float16,
                    _ => Logical::Other("an unknown logical type"),
                };
                return Ok(false);
            }
        };
        Ok(true)
    })?;
    Ok(out)
}

/// The older `ConvertedType`, for files that carry no logical type.
fn converted_type(id: i32, scale: i32) -> Logical {
    match id {
        0 => Logical::String,
        1 | 2 => Logical::Other("MAP"),
        3 => Logical::Other("LIST"),
        4 => Logical::Other("ENUM"),
        5 => Logical::Decimal { scale },
        6 => Logical::Other("DATE"),
        7 | 8 => Logical::Other("TIME"),
        9 => Logical::Timestamp { seconds_per_unit: 1e-3 },
        10 => Logical::Timestamp { seconds_per_unit: 1e-6 },
        11 => Logical::Integer { bits: 8, signed: false },
        12 => Logical::Integer { bits: 16, signed: false },
        13 => Logical::Integer { bits: 32, signed: false },
        14 => Logical::Integer { bits: 64, signed: false },
        15 => Logical::Integer { bits: 8, signed: true },
        16 => Logical::Integer { bits: 16, signed: true },
        17 => Logical::Integer { bits: 32, signed: true },
        18 => Logical::Integer { bits: 64, signed: true },
        19 => Logical::Other("JSON"),
        20 => Logical::Other("BSON"),
        21 => Logical::Other("INTERVAL"),
        _ => Logical::None,
    }
}

fn schema_element(t: &mut Thrift) -> thrift::Result<Element> {
    let (mut ty, mut length, mut repetition, mut name, mut children) = (None, 0, 0, String::new(), 0);
    let (mut converted, mut scale, mut logical) = (None, 0, None);
    t.read_struct(|t, id, kind| {
        match id {
            1 => ty = Some(t.i32(kind)?),
            2 => length = t.i32(kind)?,
            3 => repetition = t.i32(kind)?,
            4 => name = t.string(kind)?,
            5 => children = t.i32(kind)?,
            6 => converted = Some(t.i32(kind)?),
            7 => scale = t.i32(kind)?,
            10 => logical = Some(logical_type(t)?),
            _ => return Ok(false),
        }
        Ok(true)
    })?;
    let physical = match ty {
        None => None,
        Some(0) => Some(Physical::Boolean),
        Some(1) => Some(Physical::Int32),
        Some(2) => Some(Physical::Int64),
        Some(3) => Some(Physical::Int96),
        Some(4) => Some(Physical::Float),
        Some(5) => Some(Physical::Double),
        Some(6) => Some(Physical::ByteArray),
        Some(7) if length > 0 => Some(Physical::FixedLenByteArray(length as usize)),
        Some(other) => return Err(format!("column `{name}` has an unknown physical type {other} (or length {length})")),
    };
    let logical = match (logical, converted) {
        (Some(l), _) => l,
        (None, Some(c)) => converted_type(c, scale),
        (None, None) => Logical::None,
    };
    Ok(Element { name, physical, repetition, num_children: children.max(0) as usize, logical })
}

fn column_chunk(t: &mut Thrift) -> thrift::Result<Chunk> {
    let mut chunk = Chunk { codec: 0, num_values: 0, start: -1, size: 0 };
    let (mut data, mut dictionary) = (-1i64, 0i64);
    // ColumnChunk's field 3 is its ColumnMetaData; the rest is not needed.
    t.read_struct(|t, id, _| {
        if id != 3 {
            return Ok(false);
        }
        t.read_struct(|t, id, ty| {
            match id {
                4 => chunk.codec = t.i32(ty)?,
                5 => chunk.num_values = t.i64(ty)?,
                7 => chunk.size = t.i64(ty)?,
                9 => data = t.i64(ty)?,
                11 => dictionary = t.i64(ty)?,
                _ => return Ok(false),
            }
            Ok(true)
        })?;
        Ok(true)
    })?;
    // A dictionary page comes first; some writers set its offset to 0 for none.
    chunk.start = if dictionary > 0 && dictionary < data { dictionary } else { data };
    Ok(chunk)
}

fn file_metadata(bytes: &[u8]) -> thrift::Result<Metadata> {
    let mut meta = Metadata { schema: vec![], groups: vec![], arrow_schema: None };
    let mut t = Thrift::new(bytes);
    t.read_struct(|t, id, ty| {
        match id {
            2 => {
                let (_, n) = t.list(ty)?;
                for _ in 0..n {
                    meta.schema.push(schema_element(t)?);
                }
            }
            4 => {
                let (_, n) = t.list(ty)?;
                for _ in 0..n {
                    let (mut rows, mut columns) = (0, vec![]);
                    t.read_struct(|t, id, ty| {
                        match id {
                            1 => {
                                let (_, n) = t.list(ty)?;
                                for _ in 0..n {
                                    columns.push(column_chunk(t)?);
                                }
                            }
                            3 => rows = t.i64(ty)?,
                            _ => return Ok(false),
                        }
                        Ok(true)
                    })?;
                    meta.groups.push((rows, columns));
                }
            }
            5 => {
                let (_, n) = t.list(ty)?;
                for _ in 0..n {
                    let (mut key, mut value) = (String::new(), None);
                    t.read_struct(|t, id, ty| {
                        match id {
                            1 => key = t.string(ty)?,
                            2 => value = Some(t.binary(ty)?.to_vec()),
                            _ => return Ok(false),
                        }
                        Ok(true)
                    })?;
                    if key == "ARROW:schema" {
                        meta.arrow_schema = value;
                    }
                }
            }
            _ => return Ok(false),
        }
        Ok(true)
    })?;
    Ok(meta)
}

/// The flat list of elements as a tree (the root first), leaves numbered.
fn tree(elements: Vec<Element>) -> Result<(Node, usize), String> {
    fn build(it: &mut std::vec::IntoIter<Element>, left: &mut usize, leaves: &mut usize, depth: usize) -> Result<Node, String> {
        let element = it.next().ok_or("the schema has fewer elements than its groups claim")?;
        if depth > 64 {
            return Err("the schema nests too deeply".into());
        }
        *left -= 1;
        if element.num_children > *left {
            return Err(format!("group `{}` claims {} children of {} elements left", element.name, element.num_children, left));
        }
        let mut children = Vec::with_capacity(element.num_children);
        for _ in 0..element.num_children {
            children.push(build(it, left, leaves, depth + 1)?);
        }
        let leaf = (element.num_children == 0 && element.physical.is_some()).then(|| {
            *leaves += 1;
            *leaves - 1
        });
        Ok(Node { element, children, leaf })
    }
    let mut left = elements.len();
    if left == 0 {
        return Err("the schema is empty".into());
    }
    let (mut it, mut leaves) = (elements.into_iter(), 0);
    let root = build(&mut it, &mut left, &mut leaves, 0)?;
    if left > 0 {
        return Err(format!("{left} schema elements outside the root's groups"));
    }
    Ok((root, leaves))
}

/// A type's name in messages: the physical type and its annotation.
fn type_name(e: &Element) -> String {
    let annotation = match &e.logical {
        Logical::None => return e.physical.map_or("a group".into(), |p| p.name().into()),
        Logical::String => "STRING",
        Logical::Decimal { .. } => "DECIMAL",
        Logical::Integer { .. } => "INTEGER",
        Logical::Timestamp { .. } => "TIMESTAMP",
        Logical::Float16 => "FLOAT16",
        Logical::Other(name) => name,
    };
    match e.physical {
        Some(p) => format!("{} ({annotation})", p.name()),
        None => format!("a group ({annotation})"),
    }
}

/// How a leaf's values read as numbers, or the type that has no such reading.
fn reading(e: &Element, duration: Option<f64>, kind: Kind) -> Option<Number> {
    let p = e.physical?;
    let number = match (&e.logical, p, duration) {
        (Logical::None, Physical::Int64, Some(seconds)) => Number::Duration(seconds),
        (Logical::None, Physical::Boolean | Physical::Int32 | Physical::Int64 | Physical::Float | Physical::Double, _) => Number::Plain,
        (Logical::None, Physical::Int96, _) => Number::Timestamp(1e-9),
        (Logical::Integer { signed, .. }, Physical::Int32 | Physical::Int64, _) => {
            if *signed {
                Number::Plain
            } else {
                Number::Unsigned
            }
        }
        (Logical::Decimal { scale }, Physical::Int32 | Physical::Int64 | Physical::ByteArray | Physical::FixedLenByteArray(_), _) => Number::Decimal(*scale),
        (Logical::Timestamp { seconds_per_unit }, Physical::Int64, _) => Number::Timestamp(*seconds_per_unit),
        (Logical::Float16, Physical::FixedLenByteArray(2), _) => Number::Half,
        _ => return None,
    };
    (kind == Kind::Time || !number.is_time_only()).then_some(number)
}

/// A column the fields name: its leaf and how its values read.
struct Wanted {
    path: String,
    leaf: usize,
    physical: Physical,
    number: Number,
    /// The definition level of a present value (the optional levels on the path).
    max_def: u32,
}

/// Find `path` in the schema, through groups.
fn resolve(root: &Node, path: &str, kind: Kind, durations: &[(String, f64)]) -> Result<Wanted, TraceError> {
    let names = |n: &Node| n.children.iter().map(|c| c.element.name.as_str()).collect::<Vec<_>>().join(", ");
    let mut parts = path.split('.');
    let top = parts.next().unwrap_or_default();
    let Some(mut node) = root.children.iter().find(|c| c.element.name == top) else {
        return Err(unlocated(format!("the log has no column `{path}` (columns: {})", names(root))));
    };
    let mut at = top.to_string();
    let mut max_def = 0;
    let mut repeated = false;
    loop {
        repeated |= node.element.repetition == 2;
        max_def += u32::from(node.element.repetition != 0);
        let Some(part) = parts.next() else { break };
        if node.leaf.is_some() {
            return Err(unlocated(format!("the log has no column `{path}`: `{at}` is a {}, not a struct", type_name(&node.element))));
        }
        let Some(child) = node.children.iter().find(|c| c.element.name == part) else {
            return Err(unlocated(format!("the log has no column `{path}`: `{part}` is not a field of `{at}` (fields: {})", names(node))));
        };
        node = child;
        at = format!("{at}.{part}");
    }
    let e = &node.element;
    let Some(leaf) = node.leaf.filter(|_| !repeated) else {
        let what = if repeated { "a list (repeated)".to_string() } else { type_name(e) };
        return Err(not_a_number(path, &what, kind));
    };
    let duration = durations.iter().find(|(p, _)| p == path).map(|d| d.1);
    let number = reading(e, duration, kind).ok_or_else(|| not_a_number(path, &type_name(e), kind))?;
    Ok(Wanted { path: path.to_string(), leaf, physical: e.physical.unwrap_or(Physical::Double), number, max_def })
}

/// The file's metadata, its PAR1 magic at both ends and its footer checked.
fn metadata<R: Read + Seek>(file: &mut R) -> Result<(u64, Metadata), TraceError> {
    let io = |e: std::io::Error| bad(e);
    let len = file.seek(SeekFrom::End(0)).map_err(io)?;
    if len < 12 {
        return Err(bad(format!("{len} bytes are too few for a Parquet file")));
    }
    let mut tail = [0u8; 8];
    file.seek(SeekFrom::Start(len - 8)).and_then(|_| file.read_exact(&mut tail)).map_err(io)?;
    let mut head = [0u8; 4];
    file.seek(SeekFrom::Start(0)).and_then(|_| file.read_exact(&mut head)).map_err(io)?;
    if &head != b"PAR1" {
        return Err(bad("the file does not start with PAR1 (not a Parquet file, or an encrypted one)"));
    }
    if &tail[4..] != b"PAR1" {
        return Err(bad("the file does not end with PAR1 (a truncated file?)"));
    }
    let footer_len = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]) as u64;
    if footer_len > len - 12 || footer_len as usize > MAX_PAGE {
        return Err(bad(format!("a footer of {footer_len} bytes in a file of {len}")));
    }
    let mut footer = vec![0u8; footer_len as usize];
    file.seek(SeekFrom::Start(len - 8 - footer_len)).and_then(|_| file.read_exact(&mut footer)).map_err(io)?;
    let meta = file_metadata(&footer).map_err(|e| bad(format!("the metadata does not parse: {e}")))?;
    Ok((len, meta))
}

/// The columns (leaf paths, with their types) and rows of a Parquet log.
pub fn parquet_columns<R: Read + Seek>(mut file: R) -> Result<LogInfo, TraceError> {
    let (_, meta) = metadata(&mut file)?;
    let durations = meta.arrow_schema.as_deref().map(super::arrow::durations_in_stored_schema).unwrap_or_default();
    let rows = meta.groups.iter().map(|(n, _)| usize::try_from(*n).unwrap_or(0)).sum();
    let (root, _) = tree(meta.schema).map_err(bad)?;
    fn walk(node: &Node, prefix: &str, repeated: bool, durations: &[(String, f64)], out: &mut Vec<ColumnInfo>) {
        for c in &node.children {
            let name = if prefix.is_empty() { c.element.name.clone() } else { format!("{prefix}.{}", c.element.name) };
            let repeated = repeated || c.element.repetition == 2;
            if c.leaf.is_some() {
                let duration = durations.iter().find(|(p, _)| *p == name).map(|d| d.1);
                let numeric = !repeated && (reading(&c.element, duration, Kind::State).is_some() || reading(&c.element, duration, Kind::Time).is_some());
                out.push(ColumnInfo { kind: if repeated { format!("list of {}", type_name(&c.element)) } else { type_name(&c.element) }, name, numeric });
            } else {
                walk(c, &name, repeated, durations, out);
            }
        }
    }
    let mut columns = Vec::new();
    walk(&root, "", false, &durations, &mut columns);
    Ok(LogInfo { format: "parquet", rows, columns })
}

/// Read a Parquet log, handing each row to `sink` until it breaks. Only the
/// columns `fields` names are decoded.
pub fn read_parquet<R: Read + Seek>(mut file: R, fields: &Fields, sink: &mut dyn FnMut(Row) -> ControlFlow<()>) -> Result<LogRead, TraceError> {
    let (len, meta) = metadata(&mut file)?;
    let durations = meta.arrow_schema.as_deref().map(super::arrow::durations_in_stored_schema).unwrap_or_default();
    let (root, leaves) = tree(meta.schema).map_err(bad)?;
    let states = fields.states.iter().map(|p| resolve(&root, p, Kind::State, &durations)).collect::<Result<Vec<_>, _>>()?;
    let time = fields.time.as_ref().map(|p| resolve(&root, p, Kind::Time, &durations)).transpose()?;
    let clock = if time.as_ref().is_some_and(|t| matches!(t.number, Number::Timestamp(_))) { Clock::Timestamp } else { Clock::Seconds };

    let mut rows = Rows::new(sink);
    let mut state_values: Vec<Vec<f64>> = vec![Vec::new(); states.len()];
    let mut time_values = Vec::new();
    let mut first_row = 0usize;
    for (num_rows, chunks) in &meta.groups {
        if chunks.len() != leaves {
            return Err(bad(format!("a row group has {} column chunks for {leaves} columns", chunks.len())));
        }
        let num_rows = usize::try_from(*num_rows).map_err(|_| bad(format!("a row group of {num_rows} rows")))?;
        let mut state_columns = states.iter().map(|w| Column::new(w, &chunks[w.leaf], len, first_row, num_rows)).collect::<Result<Vec<_>, _>>()?;
        let mut time_column = time.as_ref().map(|w| Column::new(w, &chunks[w.leaf], len, first_row, num_rows)).transpose()?;
        let mut done = 0;
        while done < num_rows {
            let n = BATCH_ROWS.min(num_rows - done);
            for (c, out) in state_columns.iter_mut().zip(&mut state_values) {
                c.take(&mut file, n, out)?;
            }
            if let Some(c) = &mut time_column {
                c.take(&mut file, n, &mut time_values)?;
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

/// A cursor over one column chunk: the page at hand, decoded, and where the
/// next one starts.
struct Column<'w> {
    wanted: &'w Wanted,
    codec: Codec,
    /// Where the next page header is, and where the chunk ends.
    at: u64,
    end: u64,
    /// Values of the chunk not yet decoded.
    left: u64,
    dictionary: Option<Vec<f64>>,
    page: Vec<f64>,
    taken: usize,
    /// The row of `page[0]`.
    page_row: usize,
}

impl<'w> Column<'w> {
    fn new(wanted: &'w Wanted, chunk: &Chunk, file_len: u64, first_row: usize, num_rows: usize) -> Result<Self, TraceError> {
        let codec = Codec::parquet(chunk.codec).map_err(|e| bad(format!("column `{}`: {e}", wanted.path)))?;
        let (start, size) = (chunk.start, chunk.size);
        if start < 4 || size < 0 || start as u64 + size as u64 > file_len {
            return Err(bad(format!("column `{}`'s chunk of {size} bytes at {start} is outside the file of {file_len} bytes", wanted.path)));
        }
        if chunk.num_values as u64 != num_rows as u64 {
            return Err(bad(format!("column `{}` has {} values in a row group of {num_rows} rows", wanted.path, chunk.num_values)));
        }
        Ok(Column { wanted, codec, at: start as u64, end: (start + size) as u64, left: chunk.num_values as u64, dictionary: None, page: Vec::new(), taken: 0, page_row: first_row })
    }

    fn fail(&self, why: impl std::fmt::Display) -> TraceError {
        bad(format!("column `{}`: {why}", self.wanted.path))
    }

    /// The next `n` values into `out` (replacing what it held).
    fn take<R: Read + Seek>(&mut self, file: &mut R, n: usize, out: &mut Vec<f64>) -> Result<(), TraceError> {
        out.clear();
        while out.len() < n {
            if self.taken == self.page.len() {
                self.next_page(file)?;
                continue;
            }
            let k = (n - out.len()).min(self.page.len() - self.taken);
            out.extend_from_slice(&self.page[self.taken..self.taken + k]);
            self.taken += k;
        }
        Ok(())
    }

    /// Read page headers until a data page, which is decoded into `page`.
    fn next_page<R: Read + Seek>(&mut self, file: &mut R) -> Result<(), TraceError> {
        loop {
            if self.left == 0 || self.at >= self.end {
                return Err(self.fail(format!("the chunk ends with {} values still to come", self.left)));
            }
            let (header, header_len) = self.page_header(file)?;
            let body_at = self.at + header_len as u64;
            let compressed = usize::try_from(header.compressed).ok().filter(|c| *c as u64 <= self.end - body_at);
            let Some(compressed) = compressed else {
                return Err(self.fail(format!("a page of {} bytes at {body_at} runs past the chunk's end at {}", header.compressed, self.end)));
            };
            let uncompressed = usize::try_from(header.uncompressed).map_err(|_| self.fail(format!("a page of {} bytes", header.uncompressed)))?;
            if uncompressed > MAX_PAGE {
                return Err(self.fail(format!("a page of {uncompressed} bytes is larger than the limit of {MAX_PAGE}")));
            }
            self.at = body_at + compressed as u64;
            let mut body = vec![0u8; compressed];
            file.seek(SeekFrom::Start(body_at)).and_then(|_| file.read_exact(&mut body)).map_err(|e| self.fail(e))?;
            match header.kind {
                PageKind::Dictionary { num_values } => {
                    let body = codec::decompress(self.codec, &body, uncompressed).map_err(|e| self.fail(e))?;
                    self.read_dictionary(&body, num_values)?;
                }
                PageKind::V1 { num_values, encoding } => {
                    let body = codec::decompress(self.codec, &body, uncompressed).map_err(|e| self.fail(e))?;
                    let n = self.values_in_page(num_values)?;
                    let values = self.definitions(&body, n, true)?;
                    return self.decode(values, n, encoding);
                }
                PageKind::V2 { num_values, encoding, rep_len, def_len, compressed: is_compressed } => {
                    let n = self.values_in_page(num_values)?;
                    let levels = rep_len + def_len;
                    if levels > body.len() || levels > uncompressed {
                        return Err(self.fail(format!("levels of {levels} bytes in a page of {}", body.len())));
                    }
                    if rep_len > 0 {
                        return Err(self.fail("a page of a non-repeated column has repetition levels"));
                    }
                    self.definitions(&body[..def_len], n, false)?;
                    let values = if is_compressed && self.codec != Codec::None {
                        codec::decompress(self.codec, &body[levels..], uncompressed - levels).map_err(|e| self.fail(e))?
                    } else {
                        body[levels..].to_vec()
                    };
                    return self.decode(&values, n, encoding);
                }
                PageKind::Other => {}
            }
        }
    }

    fn values_in_page(&mut self, num_values: i32) -> Result<usize, TraceError> {
        let n = u64::try_from(num_values).ok().filter(|n| *n <= self.left && *n > 0);
        let n = n.ok_or_else(|| self.fail(format!("a page of {num_values} values with {} left in the chunk", self.left)))?;
        // Run-length encoding puts any number of values in a few bytes: the
        // decoded page, not the stored one, is what must fit.
        if n > (MAX_PAGE / 8) as u64 {
            return Err(self.fail(format!("a page of {n} values is more than the limit of {}", MAX_PAGE / 8)));
        }
        self.left -= n;
        Ok(n as usize)
    }

    /// Check a page's definition levels (a null is an error naming its row)
    /// and give the bytes after them. Version 1 pages prefix them with their
    /// length.
    fn definitions<'b>(&self, body: &'b [u8], n: usize, prefixed: bool) -> Result<&'b [u8], TraceError> {
        let max = self.wanted.max_def;
        if max == 0 {
            return Ok(body);
        }
        let (levels, rest) = if prefixed {
            if body.len() < 4 {
                return Err(self.fail("a page ends inside its definition levels"));
            }
            let len = u32::from_le_bytes([body[0], body[1], body[2], body[3]]) as usize;
            if len > body.len() - 4 {
                return Err(self.fail("a page ends inside its definition levels"));
            }
            (&body[4..4 + len], &body[4 + len..])
        } else {
            (body, &[][..])
        };
        let width = 32 - max.leading_zeros();
        let mut i = 0;
        let mut null = None;
        rle_hybrid(levels, width, n, |level| {
            if level != max && null.is_none() {
                null = Some(i);
            }
            i += 1;
        })
        .map_err(|e| self.fail(format!("definition levels: {e}")))?;
        match null {
            Some(i) => Err(null_at(&self.wanted.path, self.page_row + self.page.len() + i)),
            None => Ok(rest),
        }
    }

    fn read_dictionary(&mut self, body: &[u8], num_values: i32) -> Result<(), TraceError> {
        if self.dictionary.is_some() {
            return Err(self.fail("a second dictionary page"));
        }
        let n = usize::try_from(num_values).map_err(|_| self.fail(format!("a dictionary of {num_values} values")))?;
        let bits = match self.wanted.physical {
            Physical::Boolean => 1,
            p => 8 * p.width() as u64,
        };
        if n as u128 * bits as u128 > 8 * body.len() as u128 {
            return Err(bad(format!("a dictionary page of column `{}` claims {n} values in {} bytes", self.wanted.path, body.len())));
        }
        let mut values = Vec::with_capacity(n);
        self.plain(body, n, &mut values)?;
        self.dictionary = Some(values);
        Ok(())
    }

    /// Decode a data page's `n` values (every one present) into `page`.
    fn decode(&mut self, body: &[u8], n: usize, encoding: i32) -> Result<(), TraceError> {
        self.page_row += self.page.len();
        let mut page = std::mem::take(&mut self.page);
        page.clear();
        match encoding {
            0 => self.plain(body, n, &mut page)?,
            2 | 8 => {
                let Some(dictionary) = &self.dictionary else {
                    return Err(self.fail("a dictionary-encoded page without a dictionary page"));
                };
                let (&width, indices) = body.split_first().ok_or_else(|| self.fail("an empty dictionary-encoded page"))?;
                if width > 32 {
                    return Err(self.fail(format!("dictionary indices of {width} bits")));
                }
                page.reserve(n);
                let mut out_of_range = None;
                rle_hybrid(indices, u32::from(width), n, |i| match dictionary.get(i as usize) {
                    Some(v) => page.push(*v),
                    None => {
                        out_of_range.get_or_insert(i);
                        page.push(f64::NAN)
                    }
                })
                .map_err(|e| self.fail(format!("dictionary indices: {e}")))?;
                if let Some(i) = out_of_range {
                    return Err(self.fail(format!("dictionary index {i} of a dictionary of {}", dictionary.len())));
                }
            }
            3 if self.wanted.physical == Physical::Boolean => {
                if body.len() < 4 {
                    return Err(self.fail("an RLE page without its length"));
                }
                page.reserve(n);
                rle_hybrid(&body[4..], 1, n, |b| page.push(f64::from(b))).map_err(|e| self.fail(format!("RLE booleans: {e}")))?;
            }
            5 if matches!(self.wanted.physical, Physical::Int32 | Physical::Int64) => {
                let number = self.wanted.number;
                let unsigned = number == Number::Unsigned;
                let narrow = self.wanted.physical == Physical::Int32;
                delta_binary_packed(body, n, |v| {
                    let x = match (narrow, unsigned) {
                        (true, false) => i128::from(v as i32),
                        (true, true) => i128::from(v as u32),
                        (false, false) => i128::from(v),
                        (false, true) => i128::from(v as u64),
                    };
                    page.push(number.integer(x))
                })
                .map_err(|e| self.fail(format!("DELTA_BINARY_PACKED: {e}")))?;
            }
            9 if self.wanted.physical.width() > 0 && self.wanted.physical != Physical::ByteArray => {
                let w = self.wanted.physical.width();
                if body.len() < n * w {
                    return Err(self.fail(format!("{n} values of {w} bytes in {} bytes", body.len())));
                }
                // Byte k of value i is at k·n + i: gathered back into plain order.
                let mut plain = vec![0u8; n * w];
                for (i, value) in plain.chunks_exact_mut(w).enumerate() {
                    for (k, b) in value.iter_mut().enumerate() {
                        *b = body[k * n + i];
                    }
                }
                self.plain(&plain, n, &mut page)?;
            }
            other => {
                let name = match other {
                    3 => "RLE",
                    4 => "BIT_PACKED",
                    5 => "DELTA_BINARY_PACKED",
                    6 => "DELTA_LENGTH_BYTE_ARRAY",
                    7 => "DELTA_BYTE_ARRAY",
                    9 => "BYTE_STREAM_SPLIT",
                    _ => "an unknown encoding",
                };
                return Err(self.fail(format!("{name} is not an encoding of {} values", self.wanted.physical.name())));
            }
        }
        if page.len() != n {
            return Err(self.fail(format!("{} values decoded of {n}", page.len())));
        }
        check_finite(&self.wanted.path, self.page_row, &page)?;
        self.page = page;
        self.taken = 0;
        Ok(())
    }

    /// `n` plain-encoded values as numbers, appended to `out`.
    fn plain(&self, body: &[u8], n: usize, out: &mut Vec<f64>) -> Result<(), TraceError> {
        let p = self.wanted.physical;
        let number = self.wanted.number;
        let short = || self.fail(format!("{n} {} values do not fit in {} bytes", p.name(), body.len()));
        if p == Physical::Boolean {
            if body.len() * 8 < n {
                return Err(short());
            }
            out.extend((0..n).map(|i| f64::from((body[i / 8] >> (i % 8)) & 1)));
            return Ok(());
        }
        if p != Physical::ByteArray && body.len() < n * p.width() {
            return Err(short());
        }
        let body = &body[..if p == Physical::ByteArray { body.len() } else { n * p.width() }];
        match (p, number) {
            (Physical::Int32, Number::Unsigned) => out.extend(body.chunks_exact(4).map(|b| f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))),
            (Physical::Int32, _) => out.extend(body.chunks_exact(4).map(|b| number.integer(i128::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]]))))),
            (Physical::Int64, Number::Unsigned) => out.extend(body.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().unwrap_or_default()) as f64)),
            (Physical::Int64, _) => out.extend(body.chunks_exact(8).map(|b| number.integer(i128::from(i64::from_le_bytes(b.try_into().unwrap_or_default()))))),
            (Physical::Float, _) => out.extend(body.chunks_exact(4).map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))),
            (Physical::Double, _) => out.extend(body.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or_default()))),
            (Physical::Int96, _) => out.extend(body.chunks_exact(12).map(|b| {
                // Nanoseconds of the day, then the Julian day.
                let nanos = i64::from_le_bytes(b[..8].try_into().unwrap_or_default());
                let day = i64::from(u32::from_le_bytes([b[8], b[9], b[10], b[11]]));
                (day - 2_440_588) as f64 * 86_400.0 + nanos as f64 * 1e-9
            })),
            (Physical::FixedLenByteArray(2), Number::Half) => out.extend(body.chunks_exact(2).map(|b| half_to_f64(u16::from_le_bytes([b[0], b[1]])))),
            (Physical::FixedLenByteArray(w), _) => out.extend(body.chunks_exact(w).map(|b| big_integer(b, number))),
            (Physical::ByteArray, _) => {
                let mut rest = body;
                for _ in 0..n {
                    let len = rest.get(..4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
                    match len {
                        Some(len) if len <= rest.len() - 4 => {
                            out.push(big_integer(&rest[4..4 + len], number));
                            rest = &rest[4 + len..];
                        }
                        _ => return Err(short()),
                    }
                }
            }
            (Physical::Boolean, _) => {}
        }
        Ok(())
    }

    /// Parse the page header at `at`, reading more of the chunk while the
    /// header is longer than what was read (statistics can be long).
    fn page_header<R: Read + Seek>(&self, file: &mut R) -> Result<(PageHeader, usize), TraceError> {
        let mut window = 1024u64;
        loop {
            let want = window.min(self.end - self.at) as usize;
            let mut buf = vec![0u8; want];
            file.seek(SeekFrom::Start(self.at)).and_then(|_| file.read_exact(&mut buf)).map_err(|e| self.fail(e))?;
            let mut t = Thrift::new(&buf);
            match page_header(&mut t) {
                Ok(h) => return Ok((h, t.position())),
                // Cut by the window (or corrupt): retry with more, up to 16 MiB.
                Err(_) if (want as u64) < self.end - self.at && window < 16 << 20 => window *= 8,
                Err(e) => return Err(self.fail(format!("a page header does not parse: {e}"))),
            }
        }
    }
}

enum PageKind {
    Dictionary { num_values: i32 },
    V1 { num_values: i32, encoding: i32 },
    V2 { num_values: i32, encoding: i32, rep_len: usize, def_len: usize, compressed: bool },
    Other,
}

struct PageHeader {
    kind: PageKind,
    uncompressed: i32,
    compressed: i32,
}

fn page_header(t: &mut Thrift) -> thrift::Result<PageHeader> {
    let (mut ty, mut uncompressed, mut compressed) = (-1, -1, -1);
    let mut kind = PageKind::Other;
    t.read_struct(|t, id, k| {
        match id {
            1 => ty = t.i32(k)?,
            2 => uncompressed = t.i32(k)?,
            3 => compressed = t.i32(k)?,
            5 => {
                let (mut num_values, mut encoding) = (0, 0);
                t.read_struct(|t, id, k| {
                    match id {
                        1 => num_values = t.i32(k)?,
                        2 => encoding = t.i32(k)?,
                        _ => return Ok(false),
                    }
                    Ok(true)
                })?;
                kind = PageKind::V1 { num_values, encoding };
            }
            7 => {
                let mut num_values = 0;
                t.read_struct(|t, id, k| {
                    if id != 1 {
                        return Ok(false);
                    }
                    num_values = t.i32(k)?;
                    Ok(true)
                })?;
                kind = PageKind::Dictionary { num_values };
            }
            8 => {
                let (mut num_values, mut encoding, mut def, mut rep, mut compressed) = (0, 0, 0, 0, true);
                t.read_struct(|t, id, k| {
                    match id {
                        1 => num_values = t.i32(k)?,
                        4 => encoding = t.i32(k)?,
                        5 => def = t.i32(k)?,
                        6 => rep = t.i32(k)?,
                        7 => compressed = t.bool(k)?,
                        _ => return Ok(false),
                    }
                    Ok(true)
                })?;
                if def < 0 || rep < 0 {
                    return Err("negative level lengths".into());
                }
                kind = PageKind::V2 { num_values, encoding, rep_len: rep as usize, def_len: def as usize, compressed };
            }
            _ => return Ok(false),
        }
        Ok(true)
    })?;
    // The type says which of the headers counts.
    let kind = match (ty, kind) {
        (0, k @ PageKind::V1 { .. }) | (2, k @ PageKind::Dictionary { .. }) | (3, k @ PageKind::V2 { .. }) => k,
        (1, _) => PageKind::Other,
        (ty, _) => return Err(format!("a page of type {ty} without its header")),
    };
    Ok(PageHeader { kind, uncompressed, compressed })
}

/// Parquet's RLE / bit-packed hybrid: `n` values of `width` bits, each handed
/// to `each`. Runs may hold more values than are asked for (padding).
fn rle_hybrid(mut buf: &[u8], width: u32, n: usize, mut each: impl FnMut(u32)) -> Result<(), String> {
    let bytes_per_value = width.div_ceil(8) as usize;
    let mask = if width == 32 { u32::MAX } else { (1u32 << width) - 1 };
    let mut done = 0;
    while done < n {
        let (header, used) = uleb128(buf).ok_or("a run header ends early")?;
        buf = &buf[used..];
        if header & 1 == 1 {
            let groups = (header >> 1) as usize;
            let bytes = groups.checked_mul(width as usize).ok_or("a run too long")?;
            if bytes > buf.len() {
                return Err(format!("a bit-packed run of {bytes} bytes with {} left", buf.len()));
            }
            let count = groups.saturating_mul(8).min(n - done);
            if width == 0 {
                (0..count).for_each(|_| each(0));
            } else {
                for i in 0..count {
                    let bit = i * width as usize;
                    let mut word = 0u64;
                    for k in 0..=(width as usize).div_ceil(8) {
                        if let Some(b) = buf.get(bit / 8 + k) {
                            word |= u64::from(*b) << (8 * k);
                        }
                    }
                    each((word >> (bit % 8)) as u32 & mask);
                }
            }
            done += count;
            buf = &buf[bytes..];
        } else {
            let count = ((header >> 1) as usize).min(n - done);
            if header >> 1 == 0 {
                return Err("an empty run".into());
            }
            if bytes_per_value > buf.len() {
                return Err("a run's value ends early".into());
            }
            let mut value = 0u32;
            for (k, b) in buf[..bytes_per_value].iter().enumerate() {
                value |= u32::from(*b) << (8 * k);
            }
            buf = &buf[bytes_per_value..];
            (0..count).for_each(|_| each(value & mask));
            done += count;
        }
    }
    Ok(())
}

fn uleb128(buf: &[u8]) -> Option<(u64, usize)> {
    let mut value = 0u64;
    for (i, b) in buf.iter().enumerate().take(10) {
        value |= u64::from(b & 0x7F) << (7 * i);
        if b & 0x80 == 0 {
            return Some((value, i + 1));
        }
    }
    None
}

fn zigzag(v: u64) -> i64 {
    (v >> 1) as i64 ^ -((v & 1) as i64)
}

/// DELTA_BINARY_PACKED: `n` integers handed to `each` (wrapping arithmetic, as
/// the writers use; an INT32 column's values are the low 32 bits).
fn delta_binary_packed(mut buf: &[u8], n: usize, mut each: impl FnMut(i64)) -> Result<(), String> {
    let next = |buf: &mut &[u8]| -> Result<u64, String> {
        let (v, used) = uleb128(buf).ok_or("a header ends early")?;
        *buf = &buf[used..];
        Ok(v)
    };
    let block = next(&mut buf)? as usize;
    let minis = next(&mut buf)? as usize;
    let total = next(&mut buf)? as usize;
    let mut value = zigzag(next(&mut buf)?);
    if block == 0 || minis == 0 || block % minis != 0 || (block / minis) % 8 != 0 || block > 1 << 16 {
        return Err(format!("blocks of {block} values in {minis} miniblocks"));
    }
    if total < n {
        return Err(format!("{total} values where the page has {n}"));
    }
    let per_mini = block / minis;
    if n == 0 {
        return Ok(());
    }
    each(value);
    let mut done = 1;
    while done < n {
        let min_delta = zigzag(next(&mut buf)?);
        if buf.len() < minis {
            return Err("a block's bit widths end early".into());
        }
        let (widths, rest) = buf.split_at(minis);
        buf = rest;
        for &width in widths {
            if done >= n {
                break;
            }
            if width > 64 {
                return Err(format!("a miniblock of {width}-bit deltas"));
            }
            let bytes = per_mini * width as usize / 8;
            if bytes > buf.len() {
                return Err(format!("a miniblock of {bytes} bytes with {} left", buf.len()));
            }
            let count = per_mini.min(n - done);
            for i in 0..count {
                let bit = i * width as usize;
                let mut delta = 0u64;
                for k in 0..width as usize {
                    let b = bit + k;
                    delta |= u64::from((buf[b / 8] >> (b % 8)) & 1) << k;
                }
                value = value.wrapping_add(min_delta).wrapping_add(delta as i64);
                each(value);
            }
            done += count;
            buf = &buf[bytes..];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rle_hybrid_runs_decode_both_kinds() {
        // An RLE run of 3 × 5 (width 3), then a bit-packed group of 8 values 0..8.
        let buf = [0x06, 0x05, 0x03, 0x88, 0xC6, 0xFA];
        let mut got = vec![];
        rle_hybrid(&buf, 3, 11, |v| got.push(v)).unwrap();
        assert_eq!(got, [5, 5, 5, 0, 1, 2, 3, 4, 5, 6, 7]);
        assert!(rle_hybrid(&buf[..4], 3, 11, |_| {}).is_err());
    }

    #[test]
    fn delta_binary_packed_decodes_the_specs_example() {
        // 1 2 3 4 5 as in the format's documentation: block 128, 4 miniblocks,
        // 5 values, first 1, min delta 1, all bit widths 0.
        let buf = [0x80, 0x01, 0x04, 0x05, 0x02, 0x02, 0, 0, 0, 0];
        let mut got = vec![];
        delta_binary_packed(&buf, 5, |v| got.push(v)).unwrap();
        assert_eq!(got, [1, 2, 3, 4, 5]);
        // 7 5 3 1 2 3 4 5: min delta -2, deltas 0 0 0 3 3 3 3 packed in 2 bits.
        let buf = [0x80, 0x01, 0x04, 0x08, 0x0E, 0x03, 0x02, 0, 0, 0, 0xC0, 0xFF, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
        let mut got = vec![];
        delta_binary_packed(&buf, 8, |v| got.push(v)).unwrap();
        assert_eq!(got, [7, 5, 3, 1, 2, 3, 4, 5]);
    }
}
