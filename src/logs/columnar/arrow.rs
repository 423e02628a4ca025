//! Arrow IPC, file format (Feather v2) and stream format: the flatbuffer
//! messages (schema, record batches) read by hand, with every offset checked,
//! and of each record batch only the buffers of the wanted columns and their
//! parents' validity read from the file (LZ4-frame or zstd compressed buffers
//! too). The file format is read through its footer's blocks, the stream
//! format message by message. A dictionary-encoded column is read from its
//! dictionary batches (deltas appended) and each batch's indices into them.

use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;

use crate::logs::codec::{self, Codec};
use super::{big_integer, check_finite, half_to_f64, not_a_number, null_at, Kind, Number, Rows};
use crate::logs::MAX_PAGE;
use crate::logs::contract::{unlocated, Clock, Fields, Read as LogRead, Sink, TraceError};
use crate::logs::inspect::{ColumnInfo, LogInfo};

fn bad(why: impl std::fmt::Display) -> TraceError {
    unlocated(format!("cannot read the Arrow log: {why}"))
}

/// A flatbuffer table: every read is checked against the buffer.
#[derive(Clone, Copy)]
struct Table<'a> {
    buf: &'a [u8],
    pos: usize,
    vtable: usize,
    vtable_len: usize,
}

type Fb<T> = Result<T, String>;

fn u16_at(buf: &[u8], at: usize) -> Fb<u16> {
    buf.get(at..at + 2).map(|b| u16::from_le_bytes([b[0], b[1]])).ok_or_else(|| format!("an offset {at} outside the {} bytes of a message", buf.len()))
}

fn u32_at(buf: &[u8], at: usize) -> Fb<u32> {
    buf.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).ok_or_else(|| format!("an offset {at} outside the {} bytes of a message", buf.len()))
}

fn i64_at(buf: &[u8], at: usize) -> Fb<i64> {
    buf.get(at..at + 8).map(|b| i64::from_le_bytes(b.try_into().unwrap_or_default())).ok_or_else(|| format!("an offset {at} outside the {} bytes of a message", buf.len()))
}

impl<'a> Table<'a> {
    /// The root table of a flatbuffer.
    fn root(buf: &'a [u8]) -> Fb<Self> {
        Table::at(buf, u32_at(buf, 0)? as usize)
    }

    fn at(buf: &'a [u8], pos: usize) -> Fb<Self> {
        let back = u32_at(buf, pos)? as i32 as i64;
        let vtable = usize::try_from(pos as i64 - back).map_err(|_| "a vtable before the message".to_string())?;
        let vtable_len = u16_at(buf, vtable)? as usize;
        if vtable_len < 4 || vtable + vtable_len > buf.len() {
            return Err(format!("a vtable of {vtable_len} bytes at {vtable}"));
        }
        Ok(Table { buf, pos, vtable, vtable_len })
    }

    /// Where field `slot`'s value is, if it is present.
    fn field(&self, slot: usize) -> Fb<Option<usize>> {
        let entry = 4 + 2 * slot;
        if entry + 2 > self.vtable_len {
            return Ok(None);
        }
        let off = u16_at(self.buf, self.vtable + entry)? as usize;
        Ok((off != 0).then_some(self.pos + off))
    }

    fn u8(&self, slot: usize, default: u8) -> Fb<u8> {
        match self.field(slot)? {
            Some(at) => self.buf.get(at).copied().ok_or_else(|| "a field outside the message".into()),
            None => Ok(default),
        }
    }

    fn i16(&self, slot: usize, default: i16) -> Fb<i16> {
        Ok(self.field(slot)?.map(|at| u16_at(self.buf, at)).transpose()?.map_or(default, |v| v as i16))
    }

    fn i32(&self, slot: usize, default: i32) -> Fb<i32> {
        Ok(self.field(slot)?.map(|at| u32_at(self.buf, at)).transpose()?.map_or(default, |v| v as i32))
    }

    fn i64(&self, slot: usize, default: i64) -> Fb<i64> {
        Ok(self.field(slot)?.map(|at| i64_at(self.buf, at)).transpose()?.unwrap_or(default))
    }

    /// Where an offset field points.
    fn target(&self, slot: usize) -> Fb<Option<usize>> {
        match self.field(slot)? {
            Some(at) => Ok(Some(at + u32_at(self.buf, at)? as usize)),
            None => Ok(None),
        }
    }

    fn table(&self, slot: usize) -> Fb<Option<Table<'a>>> {
        self.target(slot)?.map(|at| Table::at(self.buf, at)).transpose()
    }

    /// A vector field of elements of `size` bytes: where they start, how many.
    fn vector(&self, slot: usize, size: usize) -> Fb<(usize, usize)> {
        let Some(at) = self.target(slot)? else { return Ok((0, 0)) };
        let len = u32_at(self.buf, at)? as usize;
        if len.checked_mul(size).is_none_or(|bytes| at + 4 + bytes > self.buf.len()) {
            return Err(format!("a vector of {len} elements at {at} in a message of {} bytes", self.buf.len()));
        }
        Ok((at + 4, len))
    }

    fn tables(&self, slot: usize) -> Fb<Vec<Table<'a>>> {
        let (start, len) = self.vector(slot, 4)?;
        (0..len).map(|i| start + 4 * i).map(|at| Table::at(self.buf, at + u32_at(self.buf, at)? as usize)).collect()
    }

    fn string(&self, slot: usize) -> Fb<String> {
        let (start, len) = self.vector(slot, 1)?;
        Ok(String::from_utf8_lossy(&self.buf[start..start + len]).into_owned())
    }
}

/// A field of the schema, as far as reading numbers needs it.
#[derive(Debug)]
struct Field {
    name: String,
    /// The `Type` union's tag.
    type_id: u8,
    /// How its values read as numbers, if they do, and its type's name.
    number: Option<(Number, Repr)>,
    type_name: String,
    /// Union mode (sparse 0, dense 1), for the buffer count.
    union_dense: bool,
    /// For a dictionary-encoded field: its dictionary's id and its indices'
    /// type (its `number` is its values').
    dictionary: Option<(i64, Repr)>,
    children: Vec<Field>,
}

/// How values are stored: booleans as bits, the others little-endian in
/// this many bytes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Repr {
    Bool,
    Signed(usize),
    Unsigned(usize),
    Float(usize),
}

impl Repr {
    fn width(self) -> usize {
        match self {
            Repr::Bool => 0,
            Repr::Signed(w) | Repr::Unsigned(w) | Repr::Float(w) => w,
        }
    }
}

/// `rows` values stored as `repr` in `b` (long enough), as numbers.
fn decode(b: &[u8], rows: usize, repr: Repr, number: Number, out: &mut Vec<f64>) {
    let w = repr.width();
    let b = &b[..if repr == Repr::Bool { rows.div_ceil(8) } else { rows * w }];
    let le = |c: &[u8]| -> [u8; 8] {
        let mut x = [0u8; 8];
        x[..c.len()].copy_from_slice(c);
        x
    };
    match repr {
        Repr::Bool => out.extend((0..rows).map(|i| f64::from((b[i / 8] >> (i % 8)) & 1))),
        Repr::Float(8) => out.extend(b.chunks_exact(8).map(|c| f64::from_le_bytes(le(c)))),
        Repr::Float(4) => out.extend(b.chunks_exact(4).map(|c| f64::from(f32::from_le_bytes([c[0], c[1], c[2], c[3]])))),
        Repr::Float(_) => out.extend(b.chunks_exact(2).map(|c| half_to_f64(u16::from_le_bytes([c[0], c[1]])))),
        Repr::Unsigned(w) => out.extend(b.chunks_exact(w).map(|c| u64::from_le_bytes(le(c)) as f64)),
        Repr::Signed(w) if w <= 8 => {
            let shift = 64 - 8 * w as u32;
            out.extend(b.chunks_exact(w).map(|c| number.integer(i128::from((i64::from_le_bytes(le(c)) << shift) >> shift))))
        }
        Repr::Signed(16) => out.extend(b.chunks_exact(16).map(|c| number.integer(i128::from_le_bytes(c.try_into().unwrap_or_default())))),
        Repr::Signed(_) => out.extend(b.chunks_exact(w).map(|c| {
            let be: Vec<u8> = c.iter().rev().copied().collect();
            big_integer(&be, number)
        })),
    }
}

const STRUCT: u8 = 13;
const BOOL: u8 = 6;

/// The decimal digits of a second a time unit counts (a value is v / 10^digits s).
fn unit_digits(unit: i16) -> i32 {
    [0, 3, 6, 9][unit.clamp(0, 3) as usize]
}

fn unit_name(unit: i16) -> &'static str {
    ["Second", "Millisecond", "Microsecond", "Nanosecond"][unit.clamp(0, 3) as usize]
}

/// More fields than any log has. Flatbuffer offsets may share a table, so a
/// small message can describe a tree of any size: this bounds the work.
const MAX_FIELDS: usize = 100_000;

/// A `Field` table, its children counted against `budget` fields.
fn field(t: Table, depth: usize, budget: &mut usize) -> Fb<Field> {
    if depth > 64 {
        return Err("the schema nests too deeply".into());
    }
    *budget = budget.checked_sub(1).ok_or_else(|| format!("the schema has more than {MAX_FIELDS} fields"))?;
    let name = t.string(0)?;
    let type_id = t.u8(2, 0)?;
    let ty = t.table(3)?;
    let get = |slot: usize, default: i32| -> Fb<i32> { ty.map_or(Ok(default), |ty| ty.i32(slot, default)) };
    let get16 = |slot: usize, default: i16| -> Fb<i16> { ty.map_or(Ok(default), |ty| ty.i16(slot, default)) };
    let (number, type_name) = match type_id {
        2 => {
            let (bits, signed) = (get(0, 0)?, ty.map_or(Ok(0), |ty| ty.u8(1, 0))? != 0);
            let name = format!("{}Int{bits}", if signed { "" } else { "U" });
            match bits {
                8 | 16 | 32 | 64 if signed => (Some((Number::Plain, Repr::Signed(bits as usize / 8))), name),
                8 | 16 | 32 | 64 => (Some((Number::Unsigned, Repr::Unsigned(bits as usize / 8))), name),
                _ => (None, name),
            }
        }
        3 => match get16(0, 0)? {
            0 => (Some((Number::Half, Repr::Float(2))), "Float16".into()),
            1 => (Some((Number::Plain, Repr::Float(4))), "Float32".into()),
            _ => (Some((Number::Plain, Repr::Float(8))), "Float64".into()),
        },
        BOOL => (Some((Number::Plain, Repr::Bool)), "Boolean".into()),
        7 => {
            let (precision, scale, bits) = (get(0, 0)?, get(1, 0)?, get(2, 128)?);
            let name = format!("Decimal{bits}({precision}, {scale})");
            match bits {
                32 | 64 | 128 | 256 => (Some((Number::Decimal(scale), Repr::Signed(bits as usize / 8))), name),
                _ => (None, name),
            }
        }
        10 => {
            let unit = get16(0, 0)?;
            (Some((Number::Timestamp(unit_digits(unit)), Repr::Signed(8))), format!("Timestamp({})", unit_name(unit)))
        }
        18 => {
            // A duration's unit defaults to milliseconds.
            let unit = get16(0, 1)?;
            (Some((Number::Duration(unit_digits(unit)), Repr::Signed(8))), format!("Duration({})", unit_name(unit)))
        }
        other => {
            let names = [
                "NONE", "Null", "Int", "FloatingPoint", "Binary", "Utf8", "Boolean", "Decimal", "Date", "Time", "Timestamp", "Interval", "List", "Struct", "Union",
                "FixedSizeBinary", "FixedSizeList", "Map", "Duration", "LargeBinary", "LargeUtf8", "LargeList", "RunEndEncoded", "BinaryView", "Utf8View", "ListView",
                "LargeListView",
            ];
            (None, names.get(other as usize).map_or_else(|| format!("an unknown type {other}"), |n| n.to_string()))
        }
    };
    let union_dense = type_id == 14 && get16(0, 0)? == 1;
    // DictionaryEncoding: id, indexType (Int: bitWidth, is_signed; Int32 if absent).
    let dictionary = match t.table(4)? {
        None => None,
        Some(d) => {
            let index = match d.table(1)? {
                None => Repr::Signed(4),
                Some(int) => match (int.i32(0, 32)?, int.u8(1, 1)? != 0) {
                    (bits @ (8 | 16 | 32 | 64), true) => Repr::Signed(bits as usize / 8),
                    (bits @ (8 | 16 | 32 | 64), false) => Repr::Unsigned(bits as usize / 8),
                    (bits, _) => return Err(format!("a dictionary index of {bits} bits")),
                },
            };
            Some((d.i64(0, 0)?, index))
        }
    };
    let children = t.tables(5)?.into_iter().map(|c| field(c, depth + 1, budget)).collect::<Fb<Vec<_>>>()?;
    Ok(Field { name, type_id, number, type_name, union_dense, dictionary, children })
}

/// The fields of a `Schema` table.
fn schema(t: Table) -> Result<Vec<Field>, TraceError> {
    if t.i16(0, 0).map_err(bad)? != 0 {
        return Err(bad("the log is big-endian; stlc reads little-endian Arrow (re-write it with a little-endian writer)"));
    }
    let mut budget = MAX_FIELDS;
    t.tables(1).and_then(|fs| fs.into_iter().map(|f| field(f, 0, &mut budget)).collect()).map_err(|e| bad(format!("the schema does not parse: {e}")))
}

/// The time columns a Parquet file's stored Arrow schema (`ARROW:schema`: an
/// IPC schema message, base64) calls durations, with their units in seconds:
/// Parquet itself has no duration type. Anything unreadable is no duration.
pub(super) fn durations_in_stored_schema(stored: &[u8]) -> Vec<(String, i32)> {
    let Some(bytes) = base64(stored) else { return vec![] };
    // A continuation marker and a length may precede the flatbuffer.
    let body = match bytes.get(..4) {
        Some([0xFF, 0xFF, 0xFF, 0xFF]) => bytes.get(8..),
        Some(_) => bytes.get(4..),
        None => None,
    };
    let fields = body.and_then(|b| Table::root(b).ok()).and_then(|m| m.table(2).ok().flatten()).and_then(|s| schema(s).ok());
    let mut out = vec![];
    fn walk(fields: &[Field], prefix: &str, out: &mut Vec<(String, i32)>) {
        for f in fields {
            let path = if prefix.is_empty() { f.name.clone() } else { format!("{prefix}.{}", f.name) };
            if let Some((Number::Duration(s), _)) = f.number {
                out.push((path.clone(), s));
            }
            walk(&f.children, &path, out);
        }
    }
    walk(&fields.unwrap_or_default(), "", &mut out);
    out
}

fn base64(text: &[u8]) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let digits: Vec<u8> = text.iter().copied().filter(|c| !c.is_ascii_whitespace() && *c != b'=').collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut word = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            word |= value(*c)? << (18 - 6 * i);
        }
        let bytes = word.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Some(out)
}

/// A wanted path: the pre-order indices of its fields, outermost first, and
/// how the last one reads.
struct Wanted {
    path: String,
    chain: Vec<usize>,
    number: Number,
    repr: Repr,
    /// A dictionary-encoded column: its dictionary's id and its indices' type.
    dictionary: Option<(i64, Repr)>,
}

/// Every field path of a schema with its type, for `stlc inspect`.
fn listing(fields: &[Field]) -> Vec<ColumnInfo> {
    fn walk(fields: &[Field], prefix: &[String], out: &mut Vec<ColumnInfo>) {
        for f in fields {
            let names: Vec<String> = prefix.iter().cloned().chain([f.name.clone()]).collect();
            // As --map takes it: a name with a dot in quotes.
            let name = crate::logs::path::join(&names);
            if f.type_id == STRUCT && f.dictionary.is_none() {
                walk(&f.children, &names, out);
            } else {
                let kind = if f.dictionary.is_some() { format!("Dictionary({})", f.type_name) } else { f.type_name.clone() };
                out.push(ColumnInfo { name, kind, numeric: f.number.is_some() });
            }
        }
    }
    let mut out = Vec::new();
    walk(fields, &[], &mut out);
    out
}

/// The schema's fields in pre-order: the order of a record batch's nodes.
fn preorder(fields: &[Field]) -> Vec<&Field> {
    fn walk<'f>(fields: &'f [Field], out: &mut Vec<&'f Field>) {
        for f in fields {
            out.push(f);
            // A dictionary-encoded field's children live in its dictionary.
            if f.dictionary.is_none() {
                walk(&f.children, out);
            }
        }
    }
    let mut out = vec![];
    walk(fields, &mut out);
    out
}

/// Find `path` in the schema: a struct path, or a flattened name with dots
/// (see `logs::path`).
fn resolve(fields: &[Field], order: &[&Field], path: &str, kind: Kind) -> Result<Wanted, TraceError> {
    let mut first_error = None;
    for parts in crate::logs::path::readings(path).map_err(unlocated)? {
        match resolve_parts(fields, order, path, &parts, kind) {
            Ok(w) => return Ok(w),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or_else(|| unlocated(format!("the log has no column `{path}`"))))
}

fn resolve_parts(fields: &[Field], order: &[&Field], path: &str, parts: &[String], kind: Kind) -> Result<Wanted, TraceError> {
    let names = |fs: &[Field]| fs.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ");
    let index = |f: &Field| order.iter().position(|g| std::ptr::eq(*g, f)).unwrap_or_default();
    let mut parts = parts.iter().map(String::as_str);
    let top = parts.next().unwrap_or_default();
    let Some(mut field) = fields.iter().find(|f| f.name == top) else {
        return Err(unlocated(format!("the log has no column `{path}` (columns: {})", names(fields))));
    };
    let mut chain = vec![index(field)];
    let mut at = top.to_string();
    for part in parts {
        if field.type_id != STRUCT || field.dictionary.is_some() {
            return Err(unlocated(format!("the log has no column `{path}`: `{at}` is a {}, not a struct", field.type_name)));
        }
        let Some(child) = field.children.iter().find(|f| f.name == part) else {
            return Err(unlocated(format!("the log has no column `{path}`: `{part}` is not a field of `{at}` (fields: {})", names(&field.children))));
        };
        field = child;
        chain.push(index(field));
        at = format!("{at}.{part}");
    }
    match field.number {
        Some((number, repr)) if kind == Kind::Time || !number.is_time_only() => Ok(Wanted { path: path.to_string(), chain, number, repr, dictionary: field.dictionary }),
        _ if field.dictionary.is_some() => Err(not_a_number(path, &format!("Dictionary({})", field.type_name), kind)),
        _ => Err(not_a_number(path, &field.type_name, kind)),
    }
}

/// How many buffers a field has in a record batch (beside its children's).
#[derive(Clone, Copy)]
enum Buffers {
    Fixed(usize),
    /// A view type: two, and as many data buffers as the batch says.
    View,
}

/// The buffers of a field in a record batch; `version` is the metadata
/// version (V5 = 4): unions had a validity buffer before V5.
fn buffers_of(f: &Field, version: i16) -> Buffers {
    if f.dictionary.is_some() {
        return Buffers::Fixed(2);
    }
    Buffers::Fixed(match f.type_id {
        1 | 22 => 0,
        4 | 5 | 19 | 20 | 25 | 26 => 3,
        23 | 24 => return Buffers::View,
        13 | 16 => 1,
        14 => 1 + usize::from(f.union_dense) + usize::from(version < 4),
        _ => 2,
    })
}

/// A message's header table.
fn header(message: &Message) -> Result<Table<'_>, TraceError> {
    Table::root(&message.meta).map_err(|e| bad(format!("a message header does not parse: {e}")))
}

/// How a record batch's buffers are compressed.
fn body_codec(rb: &Table) -> Result<Codec, TraceError> {
    Ok(match rb.table(3).map_err(bad)? {
        None => Codec::None,
        Some(c) => match c.u8(0, 0).map_err(bad)? {
            0 => Codec::Lz4Frame,
            1 => Codec::Zstd,
            other => return Err(bad(format!("an unknown buffer compression {other}"))),
        },
    })
}

/// Read an Arrow IPC log, file format (Feather v2) or stream format, whichever
/// it is, handing each row to `sink` until it breaks.
pub fn read_arrow<R: Read + Seek>(file: R, fields: &Fields, sink: &mut Sink<'_>) -> Result<LogRead, TraceError> {
    read(file, fields, sink).map(|(read, _)| read)
}

/// The columns (field paths, with their types) and rows of an Arrow IPC log:
/// read through with no column decoded.
pub fn arrow_columns<R: Read + Seek>(file: R) -> Result<LogInfo, TraceError> {
    let none = Fields { states: Vec::new(), time: None };
    let (read, columns) = read(file, &none, &mut |_| ControlFlow::Continue(()))?;
    Ok(LogInfo { format: "arrow", rows: read.samples, columns })
}

fn read<R: Read + Seek>(mut file: R, fields: &Fields, sink: &mut Sink<'_>) -> Result<(LogRead, Vec<ColumnInfo>), TraceError> {
    let len = file.seek(SeekFrom::End(0)).map_err(bad)?;
    let mut magic = [0u8; 6];
    let is_file = file.seek(SeekFrom::Start(0)).and_then(|_| file.read_exact(&mut magic)).is_ok() && &magic == b"ARROW1";
    let mut log = Log { file, len, paths: fields, rows: Rows::new(sink), wanted: vec![], columns: vec![], layout: [vec![], vec![]], listing: vec![], dictionaries: Default::default() };
    let clock = if is_file { log.file_format() } else { log.stream_format() }?;
    let listing = std::mem::take(&mut log.listing);
    Ok((log.rows.done(clock)?, listing))
}

/// A message's flatbuffer and where its body starts.
struct Message {
    meta: Vec<u8>,
    body: u64,
}

struct Log<'s, 'f, R> {
    file: R,
    len: u64,
    paths: &'f Fields,
    rows: Rows<'s>,
    /// The states, then the time if there is one.
    wanted: Vec<Wanted>,
    /// A batch's values, as `wanted`.
    columns: Vec<Vec<f64>>,
    /// The buffers of each field, in pre-order.
    /// Each field's buffers (pre-order), in metadata V4 and in V5.
    layout: [Vec<Buffers>; 2],
    /// The schema's field paths, for `stlc inspect`.
    listing: Vec<ColumnInfo>,
    /// The values of the dictionaries wanted columns index (NaN: null).
    dictionaries: std::collections::HashMap<i64, Vec<f64>>,
}

impl<R: Read + Seek> Log<'_, '_, R> {
    fn read_at(&mut self, at: u64, n: usize) -> Result<Vec<u8>, TraceError> {
        if at.checked_add(n as u64).is_none_or(|end| end > self.len) {
            return Err(bad(format!("{n} bytes at {at} run past the end of the file ({} bytes)", self.len)));
        }
        let mut buf = vec![0u8; n];
        self.file.seek(SeekFrom::Start(at)).and_then(|_| self.file.read_exact(&mut buf)).map_err(bad)?;
        Ok(buf)
    }

    /// The message framed at `at`: an optional continuation marker, the
    /// metadata's length, the metadata. `None` at the end-of-stream marker.
    fn message(&mut self, at: u64) -> Result<Option<Message>, TraceError> {
        if at + 4 > self.len {
            // A stream may end without its end marker.
            return Ok(None);
        }
        let word = self.read_at(at, 4)?;
        let (len_at, marker) = if word == [0xFF; 4] { (at + 4, 8) } else { (at, 4) };
        if len_at + 4 > self.len {
            return Ok(None);
        }
        let len = i32::from_le_bytes(self.read_at(len_at, 4)?.try_into().unwrap_or_default());
        if len == 0 {
            return Ok(None);
        }
        if len < 0 || at + marker + len as u64 > self.len || len as usize > MAX_PAGE {
            return Err(bad(format!("a message of {len} bytes at {at} in a file of {}", self.len)));
        }
        let meta = self.read_at(at + marker, len as usize)?;
        Ok(Some(Message { meta, body: at + marker + len as u64 }))
    }

    fn file_format(&mut self) -> Result<Clock, TraceError> {
        // ARROW1, padding, the stream, the footer, its length (i32), ARROW1.
        if self.len < 18 {
            return Err(bad("too short for the file format"));
        }
        let tail = self.read_at(self.len - 10, 10)?;
        if &tail[4..] != b"ARROW1" {
            return Err(bad("the file format's closing magic is missing (a truncated file?)"));
        }
        let footer_len = i32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
        if footer_len <= 0 || footer_len as u64 > self.len - 18 {
            return Err(bad(format!("a footer of {footer_len} bytes in a file of {}", self.len)));
        }
        let footer = self.read_at(self.len - 10 - footer_len as u64, footer_len as usize)?;
        let footer_table = Table::root(&footer).map_err(|e| bad(format!("the footer does not parse: {e}")))?;
        let schema_table = footer_table.table(1).map_err(bad)?.ok_or_else(|| bad("the footer has no schema"))?;
        let fields = schema(schema_table)?;
        // Block: offset (i64), metadata length (i32, padded), body length (i64).
        let (start, n) = footer_table.vector(3, 24).map_err(bad)?;
        let blocks: Vec<(i64, i64, i64)> = (0..n)
            .map(|i| start + 24 * i)
            .map(|at| Ok((i64_at(&footer, at)?, i64::from(u32_at(&footer, at + 8)? as i32), i64_at(&footer, at + 16)?)))
            .collect::<Fb<_>>()
            .map_err(bad)?;
        for &(offset, meta, body) in &blocks {
            let end = offset as i128 + meta as i128 + body as i128;
            if offset < 0 || meta < 0 || body < 0 || end > self.len as i128 {
                return Err(bad(format!("a block of {meta} + {body} bytes at {offset} in a file of {}", self.len)));
            }
        }
        let clock = self.prepare(&fields)?;
        // The dictionary batches (footer slot 2), then the record batches.
        let (dict_start, dict_n) = footer_table.vector(2, 24).map_err(bad)?;
        for i in 0..dict_n {
            let offset = i64_at(&footer, dict_start + 24 * i).map_err(bad)?;
            let message = self.block(offset, 2, "dictionary batch")?;
            self.dictionary_batch(&message, &header(&message)?)?;
        }
        for (offset, _, _) in blocks {
            let message = self.block(offset, 3, "record batch")?;
            if self.record_batch(&message, &header(&message)?)?.is_break() {
                break;
            }
        }
        Ok(clock)
    }

    /// The message of a footer block at `offset`, of header type `kind` (`what`).
    fn block(&mut self, offset: i64, kind: u8, what: &str) -> Result<Message, TraceError> {
        if offset < 0 || offset as u64 >= self.len {
            return Err(bad(format!("a {what} block at {offset} in a file of {}", self.len)));
        }
        let message = self.message(offset as u64)?.ok_or_else(|| bad(format!("no {what} at {offset}")))?;
        let root = header(&message)?;
        body_end(&message, &root, self.len)?;
        if root.u8(1, 0).map_err(bad)? != kind {
            return Err(bad(format!("the block at {offset} is not a {what}")));
        }
        Ok(message)
    }

    fn stream_format(&mut self) -> Result<Clock, TraceError> {
        let first = self.message(0)?.ok_or_else(|| bad("the stream has no schema message"))?;
        let root = Table::root(&first.meta).map_err(|e| bad(format!("a message header does not parse: {e}")))?;
        if root.u8(1, 0).map_err(bad)? != 1 {
            return Err(bad("the stream does not start with a schema message (not an Arrow IPC file or stream)"));
        }
        let schema_table = root.table(2).map_err(bad)?.ok_or_else(|| bad("the schema message is empty"))?;
        let fields = schema(schema_table)?;
        let clock = self.prepare(&fields)?;
        let mut at = body_end(&first, &root, self.len)?;
        while let Some(message) = self.message(at)? {
            let root = Table::root(&message.meta).map_err(|e| bad(format!("a message header does not parse: {e}")))?;
            at = body_end(&message, &root, self.len)?;
            match root.u8(1, 0).map_err(bad)? {
                2 => self.dictionary_batch(&message, &root)?,
                3 if self.record_batch(&message, &root)?.is_break() => break,
                _ => {}
            }
        }
        Ok(clock)
    }

    /// Resolve the paths in the schema; what the time column counts.
    fn prepare(&mut self, fields: &[Field]) -> Result<Clock, TraceError> {
        self.listing = listing(fields);
        let order = preorder(fields);
        for p in &self.paths.states {
            self.wanted.push(resolve(fields, &order, p, Kind::State)?);
        }
        let mut clock = Clock::Seconds;
        if let Some(p) = &self.paths.time {
            let time = resolve(fields, &order, p, Kind::Time)?;
            if matches!(time.number, Number::Timestamp(_)) {
                clock = Clock::Timestamp;
            }
            self.wanted.push(time);
        }
        self.columns = vec![Vec::new(); self.wanted.len()];
        // Per message version: a file's footer may name a later one than its batches.
        self.layout = [3, 4].map(|version| order.iter().map(|f| buffers_of(f, version)).collect());
        Ok(clock)
    }

    /// Decode a record batch's wanted columns and hand its rows on.
    fn record_batch(&mut self, message: &Message, root: &Table) -> Result<ControlFlow<()>, TraceError> {
        let rb = root.table(2).map_err(bad)?.ok_or_else(|| bad("an empty record batch message"))?;
        let rows = usize::try_from(rb.i64(0, 0).map_err(bad)?).map_err(|_| bad("a record batch of negative length"))?;
        let (nodes_at, nodes) = rb.vector(1, 16).map_err(bad)?;
        let (buffers_at, buffers) = rb.vector(2, 16).map_err(bad)?;
        let codec = body_codec(&rb)?;
        let (variadic_at, variadic_n) = rb.vector(4, 8).map_err(bad)?;
        let meta = &message.meta;
        let mut variadic = (0..variadic_n).map(|i| i64_at(meta, variadic_at + 8 * i).unwrap_or(-1));
        // The first buffer of each field in pre-order.
        // Unions lost their validity buffer in V5 (the message says which it is).
        let layout = &self.layout[usize::from(root.i16(0, 4).map_err(bad)? >= 4)];
        let mut first_buffer = Vec::with_capacity(layout.len());
        let mut next = 0usize;
        for b in layout {
            first_buffer.push(next);
            next += match b {
                Buffers::Fixed(n) => *n,
                Buffers::View => {
                    let data = variadic.next().and_then(|n| usize::try_from(n).ok()).filter(|n| *n <= buffers);
                    2 + data.ok_or_else(|| bad("a view column without its buffer count"))?
                }
            };
        }
        if nodes < first_buffer.len() || buffers < next {
            return Err(bad(format!("a record batch of {nodes} nodes and {buffers} buffers for a schema of {} fields and {next} buffers", first_buffer.len())));
        }
        let node = |i: usize| -> Fb<(i64, i64)> { Ok((i64_at(meta, nodes_at + 16 * i)?, i64_at(meta, nodes_at + 16 * i + 8)?)) };
        let buffer = |i: usize| -> Fb<(i64, i64)> { Ok((i64_at(meta, buffers_at + 16 * i)?, i64_at(meta, buffers_at + 16 * i + 8)?)) };
        let body_len = root.i64(3, 0).map_err(bad)?;
        let first_row = self.rows.rows;
        let mut columns = std::mem::take(&mut self.columns);
        let wanted = std::mem::take(&mut self.wanted);
        for (w, out) in wanted.iter().zip(&mut columns) {
            for &field in &w.chain {
                let (length, nulls) = node(field).map_err(bad)?;
                if length != rows as i64 {
                    return Err(bad(format!("column `{}` has {length} values in a batch of {rows} rows", w.path)));
                }
                if nulls > 0 {
                    let bitmap = self.buffer(message.body, body_len, buffer(first_buffer[field]).map_err(bad)?, codec, rows.div_ceil(8))?;
                    if let Some(i) = (0..rows).find(|&i| bitmap[i / 8] >> (i % 8) & 1 == 0) {
                        return Err(null_at(&w.path, first_row + i));
                    }
                }
            }
            let leaf = *w.chain.last().unwrap_or(&0);
            let need = if w.repr == Repr::Bool { Some(rows.div_ceil(8)) } else { rows.checked_mul(w.repr.width()) };
            let need = need.filter(|n| *n <= MAX_PAGE).ok_or_else(|| bad(format!("a batch of {rows} rows of `{}` is larger than the limit of {MAX_PAGE} bytes", w.path)))?;
            out.clear();
            if let Some((id, index)) = w.dictionary {
                let need = rows.checked_mul(index.width()).filter(|n| *n <= MAX_PAGE).ok_or_else(|| bad(format!("a batch of {rows} rows of `{}` is larger than the limit", w.path)))?;
                let indices = self.buffer(message.body, body_len, buffer(first_buffer[leaf] + 1).map_err(bad)?, codec, need)?;
                let dictionary = self.dictionaries.get(&id).ok_or_else(|| bad(format!("column `{}` indexes dictionary {id}, which no dictionary batch before it gives", w.path)))?;
                let mut keys = Vec::with_capacity(rows);
                decode(&indices, rows, index, Number::Plain, &mut keys);
                for (i, k) in keys.iter().enumerate() {
                    let v = (*k >= 0.0 && k.fract() == 0.0).then(|| dictionary.get(*k as usize)).flatten().ok_or_else(|| bad(format!("row {}, column `{}`: index {k} outside its dictionary of {}", first_row + i + 1, w.path, dictionary.len())))?;
                    if v.is_nan() {
                        return Err(null_at(&w.path, first_row + i));
                    }
                    out.push(*v);
                }
            } else {
                let values = self.buffer(message.body, body_len, buffer(first_buffer[leaf] + 1).map_err(bad)?, codec, need)?;
                decode(&values, rows, w.repr, w.number, out);
            }
            check_finite(&w.path, first_row, out)?;
        }
        let n_states = self.paths.states.len();
        let (states, time) = columns.split_at(n_states);
        let flow = self.rows.batch(states, time.first().map(Vec::as_slice), rows);
        self.columns = columns;
        self.wanted = wanted;
        Ok(flow)
    }

    /// A dictionary batch: the values of a dictionary a wanted column indexes
    /// (a delta appended to what it had), nulls as NaN.
    fn dictionary_batch(&mut self, message: &Message, root: &Table) -> Result<(), TraceError> {
        let db = root.table(2).map_err(bad)?.ok_or_else(|| bad("an empty dictionary batch message"))?;
        let id = db.i64(0, 0).map_err(bad)?;
        let Some(w) = self.wanted.iter().find(|w| w.dictionary.is_some_and(|(d, _)| d == id)) else {
            return Ok(());
        };
        let (repr, number, path) = (w.repr, w.number, w.path.clone());
        let rb = db.table(1).map_err(bad)?.ok_or_else(|| bad(format!("dictionary {id} has no values")))?;
        let delta = db.u8(2, 0).map_err(bad)? != 0;
        let rows = usize::try_from(rb.i64(0, 0).map_err(bad)?).map_err(|_| bad("a dictionary of negative length"))?;
        let codec = body_codec(&rb)?;
        let meta = &message.meta;
        let (nodes_at, nodes) = rb.vector(1, 16).map_err(bad)?;
        let (buffers_at, buffers) = rb.vector(2, 16).map_err(bad)?;
        if nodes < 1 || buffers < 2 {
            return Err(bad(format!("dictionary {id} of {nodes} nodes and {buffers} buffers")));
        }
        let nulls = i64_at(meta, nodes_at + 8).map_err(bad)?;
        let buffer = |i: usize| -> Fb<(i64, i64)> { Ok((i64_at(meta, buffers_at + 16 * i)?, i64_at(meta, buffers_at + 16 * i + 8)?)) };
        let (validity, values) = (buffer(0).map_err(bad)?, buffer(1).map_err(bad)?);
        let body_len = root.i64(3, 0).map_err(bad)?;
        let need = if repr == Repr::Bool { Some(rows.div_ceil(8)) } else { rows.checked_mul(repr.width()) };
        let need = need.filter(|n| *n <= MAX_PAGE).ok_or_else(|| bad(format!("dictionary {id} of `{path}` is larger than the limit of {MAX_PAGE} bytes")))?;
        let data = self.buffer(message.body, body_len, values, codec, need)?;
        let mut out = Vec::with_capacity(rows);
        decode(&data, rows, repr, number, &mut out);
        if nulls > 0 {
            let bitmap = self.buffer(message.body, body_len, validity, codec, rows.div_ceil(8))?;
            for (i, v) in out.iter_mut().enumerate() {
                if bitmap[i / 8] >> (i % 8) & 1 == 0 {
                    *v = f64::NAN;
                }
            }
        }
        let entry = self.dictionaries.entry(id).or_default();
        if !delta {
            entry.clear();
        }
        entry.extend(out);
        Ok(())
    }

    /// A buffer of the body at `body`, decompressed, at least `need` bytes.
    fn buffer(&mut self, body: u64, body_len: i64, (offset, length): (i64, i64), codec: Codec, need: usize) -> Result<Vec<u8>, TraceError> {
        if offset < 0 || length < 0 || offset as i128 + length as i128 > body_len as i128 || length as usize > MAX_PAGE {
            return Err(bad(format!("a buffer of {length} bytes at {offset} in a body of {body_len}")));
        }
        let raw = self.read_at(body + offset as u64, length as usize)?;
        let data = if codec == Codec::None || raw.is_empty() {
            raw
        } else {
            let declared = i64_at(&raw, 0).map_err(|_| bad("a compressed buffer without its length"))?;
            match declared {
                -1 => raw[8..].to_vec(),
                n if n >= 0 && n as usize <= MAX_PAGE => codec::decompress(codec, &raw[8..], n as usize).map_err(bad)?,
                n => return Err(bad(format!("a compressed buffer of {n} bytes"))),
            }
        };
        if data.len() < need {
            return Err(bad(format!("a buffer of {} bytes where {need} are needed", data.len())));
        }
        Ok(data)
    }
}

/// Where a message's body ends, checked against the file.
fn body_end(m: &Message, root: &Table, len: u64) -> Result<u64, TraceError> {
    let body = root.i64(3, 0).map_err(bad)?;
    if body < 0 || m.body.checked_add(body as u64).is_none_or(|end| end > len) {
        return Err(bad(format!("a message body of {body} bytes at {} in a file of {len}", m.body)));
    }
    Ok(m.body + body as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A schema message whose fields share their children: 12 levels of 10
    /// children each, all offsets to one table per level, 10^12 fields in
    /// 600 bytes. Reading it must stop at the field budget, not walk the tree.
    #[test]
    fn a_schema_of_shared_children_is_an_error_not_a_hang() {
        let (levels, fanout) = (12u32, 10u32);
        let mut buf: Vec<u8> = Vec::new();
        let put = |buf: &mut Vec<u8>, v: u32| buf.extend(v.to_le_bytes());
        // 0: root offset (patched); 4: Schema's vtable (slot 1: fields); 12: Field's (slot 5: children).
        put(&mut buf, 0);
        buf.extend([8, 0, 8, 0, 0, 0, 4, 0]);
        buf.extend([16, 0, 8, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 4, 0]);
        // The Schema table at 28, its one-field vector right after it (36),
        // whose entry points at level 0 right after the vector.
        let schema = buf.len() as u32;
        buf[..4].copy_from_slice(&schema.to_le_bytes());
        put(&mut buf, schema - 4);
        put(&mut buf, 4);
        put(&mut buf, 1);
        put(&mut buf, 4);
        // Level i: its table (soffset to the Field vtable, offset to its children
        // vector right after it), then the vector of `fanout` offsets to level i + 1.
        for level in 0..=levels {
            let table = buf.len() as u32;
            put(&mut buf, table - 12);
            put(&mut buf, 4);
            let children = if level == levels { 0 } else { fanout };
            put(&mut buf, children);
            let next = buf.len() as u32 + 4 * children;
            for k in 0..children {
                let at = buf.len() as u32;
                assert!(next > at, "{k}");
                put(&mut buf, next - at);
            }
        }
        let started = std::time::Instant::now();
        let schema = Table::root(&buf).unwrap();
        let err = super::schema(schema).unwrap_err();
        assert!(err.diagnostic.message.contains("more than 100000 fields"), "{:?}", err.diagnostic);
        assert!(started.elapsed().as_secs() < 10);
    }
}
