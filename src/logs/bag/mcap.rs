//! MCAP files, their messages in log-time order as the MCAP readers return
//! them. An indexed file (a footer pointing at a summary with chunk indexes)
//! is read through its index: schemas and channels from the summary, then the
//! chunks by their first log time, merged where their times overlap (a chunk
//! is held only while one of its messages is next), each chunk's messages in
//! log-time order. A file without an index (a recording cut off by a crash,
//! or written without one) is read front to back: the magic, then records (an
//! opcode, a u64 length, the body), and where it ends inside a record, the
//! messages before are read and the cut is reported. Chunks are decompressed
//! (none, zstd, lz4) and checked against their CRC one at a time, so memory
//! is bounded by the chunks that overlap in time.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io::{Read, Seek, SeekFrom};
use std::ops::ControlFlow;

use super::{read_full, At, OnRecord, Record};
use crate::logs::codec::{self, Codec};
use crate::logs::MAX_PAGE;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Where a recording without its end was cut: the byte at which its last
/// complete record ends and the log time of its last message read.
#[derive(Debug, Clone, PartialEq)]
pub struct Cut {
    /// The file's length up to the last complete record.
    pub byte: u64,
    /// The last message's log time (ns), if any was read.
    pub log_time: Option<u64>,
    /// What was cut (a record's header, a chunk, the footer).
    pub what: String,
}

/// Read the messages of `input` in log-time order, with its schemas and
/// channels before them, into `on_record` (which may stop the read). A file
/// that ends before its footer is read up to its last complete record: the
/// `Cut` says where.
pub fn read(mut input: impl Read + Seek, on_record: &mut OnRecord<'_>) -> Result<Option<Cut>, String> {
    let mut magic = [0u8; 8];
    input.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
    if read_full(&mut input, &mut magic).map_err(|e| e.to_string())? < 8 {
        return Err("not an MCAP file: shorter than its magic".to_string());
    }
    if &magic != MAGIC {
        return Err("not an MCAP file (no `\\x89MCAP0\\r\\n` magic)".into());
    }
    let mut unpack = codec::Decompressor::default();
    if let Some(chunks) = summary(&mut input, on_record)? {
        if !chunks.is_empty() {
            return merged(&mut input, chunks, &mut unpack, on_record).map(|()| None);
        }
    }
    input.seek(SeekFrom::Start(8)).map_err(|e| e.to_string())?;
    sequential(std::io::BufReader::with_capacity(1 << 16, input), &mut unpack, on_record)
}

/// A chunk as the summary indexes it.
#[derive(Debug, Clone, Copy)]
struct ChunkIndex {
    start: u64,
    offset: u64,
    length: u64,
}

/// The summary's chunk indexes, its schemas and channels handed on first;
/// `None` when the file has no usable summary (no footer, or none written).
fn summary(input: &mut (impl Read + Seek), on_record: &mut OnRecord<'_>) -> Result<Option<Vec<ChunkIndex>>, String> {
    let length = input.seek(SeekFrom::End(0)).map_err(|e| e.to_string())?;
    // Footer record (opcode, length 20, three fields) and the closing magic.
    const TAIL: u64 = 9 + 20 + 8;
    if length < 8 + TAIL {
        return Ok(None);
    }
    let mut tail = [0u8; TAIL as usize];
    input.seek(SeekFrom::Start(length - TAIL)).map_err(|e| e.to_string())?;
    input.read_exact(&mut tail).map_err(|e| e.to_string())?;
    if &tail[29..] != MAGIC || tail[0] != 0x02 || u64::from_le_bytes(tail[1..9].try_into().unwrap_or_default()) != 20 {
        return Ok(None);
    }
    let summary_start = u64::from_le_bytes(tail[9..17].try_into().unwrap_or_default());
    let offsets_start = u64::from_le_bytes(tail[17..25].try_into().unwrap_or_default());
    let footer = length - TAIL;
    let end = if offsets_start != 0 { offsets_start } else { footer };
    if summary_start == 0 || summary_start < 8 || end > footer || summary_start > end {
        return Ok(None);
    }
    let size = end - summary_start;
    if size > MAX_PAGE as u64 {
        return Err(format!("a summary section of {size} bytes, more than the {MAX_PAGE} read"));
    }
    let mut section = Vec::new();
    input.seek(SeekFrom::Start(summary_start)).map_err(|e| e.to_string())?;
    input.take(size).read_to_end(&mut section).map_err(|e| e.to_string())?;
    let mut c = Cursor { b: &section, at: 0 };
    let mut chunks = Vec::new();
    let at = At { file: 0, chunk: None };
    while c.at < section.len() {
        let bad = |e: String| format!("the summary section (byte {summary_start}) is corrupt: {e}");
        let opcode = c.u8().map_err(bad)?;
        let len = c.u64().map_err(bad)?;
        let body = c.bytes(len).map_err(bad)?;
        if opcode == 0x08 {
            let mut r = Cursor { b: body, at: 0 };
            let index = (|| -> Result<ChunkIndex, String> { let start = r.u64()?;
                let _end = r.u64()?;
                Ok(ChunkIndex { start, offset: r.u64()?, length: r.u64()? }) })().map_err(bad)?;
            if index.offset < 8 || index.offset.checked_add(index.length).is_none_or(|e| e > footer) {
                return Err(bad(format!("a chunk index points at bytes {}+{} of a {length}-byte file", index.offset, index.length)));
            }
            chunks.push(index);
        } else if record(opcode, body, at, on_record)?.is_break() {
            return Ok(Some(Vec::new()));
        }
    }
    Ok(Some(chunks))
}

/// A chunk being merged: its records, and its messages' (log time, offset,
/// length) in log-time order from `next`.
struct Open {
    data: Vec<u8>,
    messages: Positions,
    next: usize,
    index: usize,
}

/// The chunks' messages merged by log time (ties: the earlier chunk in the
/// file, then the earlier message in it).
fn merged(input: &mut (impl Read + Seek), chunks: Vec<ChunkIndex>, unpack: &mut codec::Decompressor, on_record: &mut OnRecord<'_>) -> Result<(), String> {
    // Chunk numbers as the file orders them (for errors), then by start time.
    let mut order: Vec<usize> = (0..chunks.len()).collect();
    order.sort_by_key(|i| chunks[*i].offset);
    let numbers: Vec<usize> = {
        let mut n = vec![0; chunks.len()];
        for (k, i) in order.iter().enumerate() {
            n[*i] = k;
        }
        n
    };
    let mut by_start: Vec<usize> = (0..chunks.len()).collect();
    by_start.sort_by_key(|i| (chunks[*i].start, chunks[*i].offset));
    let mut open: Vec<Option<Open>> = (0..chunks.len()).map(|_| None).collect();
    // (log time, file offset of the chunk, message position, chunk)
    let mut heap: BinaryHeap<Reverse<(u64, u64, usize, usize)>> = BinaryHeap::new();
    let mut next = 0;
    let mut body = Vec::new();
    loop {
        // Open every chunk that may hold a message before the next one due.
        while next < by_start.len() && heap.peek().is_none_or(|Reverse((t, ..))| chunks[by_start[next]].start <= *t) {
            let i = by_start[next];
            next += 1;
            let ChunkIndex { offset, length, .. } = chunks[i];
            if length > MAX_PAGE as u64 + 64 {
                return Err(format!("chunk {} (byte {offset}) claims {length} bytes, more than the {MAX_PAGE} read", numbers[i]));
            }
            input.seek(SeekFrom::Start(offset)).map_err(|e| e.to_string())?;
            body.clear();
            input.take(length).read_to_end(&mut body).map_err(|e| e.to_string())?;
            if body.len() as u64 != length || body.first() != Some(&0x06) || length < 9 {
                return Err(format!("chunk {} (byte {offset}): the summary's index points at no chunk: the file is corrupt", numbers[i]));
            }
            let Some((data, messages)) = chunk_messages(&body[9..], numbers[i], offset, unpack, on_record)? else { return Ok(()) };
            if let Some(first) = messages.first() {
                heap.push(Reverse((first.0, offset, 0, i)));
            }
            open[i] = Some(Open { data: data.to_vec(), messages, next: 0, index: numbers[i] });
        }
        let Some(Reverse((_, offset, _, i))) = heap.pop() else { return Ok(()) };
        let chunk = open[i].as_mut().ok_or("a merged chunk is not open")?;
        let (_, at, len) = chunk.messages[chunk.next];
        chunk.next += 1;
        let body = &chunk.data[at..at + len];
        if record(0x05, body, At { file: 0, chunk: Some(chunk.index) }, on_record)?.is_break() {
            return Ok(());
        }
        match chunk.messages.get(chunk.next) {
            Some(m) => heap.push(Reverse((m.0, offset, chunk.next, i))),
            None => open[i] = None,
        }
    }
}

/// Records front to back, for files without an index.
fn sequential(mut input: impl Read, unpack: &mut codec::Decompressor, on_record: &mut OnRecord<'_>) -> Result<Option<Cut>, String> {
    let mut offset = 8u64;
    let mut chunks = 0usize;
    let mut body = Vec::new();
    let mut last_time: Option<u64> = None;
    loop {
        let cut = |what: String| Ok(Some(Cut { byte: offset, log_time: last_time, what }));
        let mut head = [0u8; 9];
        match read_full(&mut input, &mut head) {
            Ok(0) => return cut("the footer".into()),
            Ok(9) => {}
            Ok(_) => return cut("a record's header".into()),
            Err(e) => return Err(format!("cannot read at byte {offset}: {e}")),
        }
        let opcode = head[0];
        let length = u64::from_le_bytes(head[1..9].try_into().map_err(|_| "short header")?);
        if length > MAX_PAGE as u64 + 64 {
            return Err(format!("record at byte {offset} claims {length} bytes, more than the {MAX_PAGE} read"));
        }
        body.clear();
        // Read as the bytes come, not allocated from the claimed length: a
        // corrupt length costs what the file holds, not a gigabyte.
        (&mut input).take(length).read_to_end(&mut body).map_err(|e| format!("cannot read at byte {offset}: {e}"))?;
        if body.len() as u64 != length {
            let what = if opcode == 0x06 { format!("chunk {chunks}") } else { format!("a record (opcode {opcode:#04x})") };
            return cut(what);
        }
        match opcode {
            0x02 => return Ok(None), // Footer
            0x06 => {
                let Some((data, messages)) = chunk_messages(&body, chunks, offset, unpack, on_record)? else { return Ok(None) };
                for (t, at, len) in &messages {
                    last_time = Some(*t);
                    if record(0x05, &data[*at..*at + *len], At { file: 0, chunk: Some(chunks) }, on_record)?.is_break() {
                        return Ok(None);
                    }
                }
                chunks += 1;
            }
            _ => {
                if opcode == 0x05 {
                    last_time = Some(message_time(&body));
                }
                if record(opcode, &body, At { file: 0, chunk: None }, on_record)?.is_break() {
                    return Ok(None);
                }
            }
        }
        offset += 9 + length;
    }
}

/// A message record's log time: after its channel id (u16) and sequence
/// (u32), before its publish time.
fn message_time(body: &[u8]) -> u64 {
    body.get(6..14).map_or(0, |t| u64::from_le_bytes(t.try_into().unwrap_or_default()))
}

/// A chunk's messages: (log time, offset, length) in its records.
type Positions = Vec<(u64, usize, usize)>;

/// A chunk's records, decompressed, and where its messages are in them.
type Unpacked<'u> = (std::borrow::Cow<'u, [u8]>, Positions);

/// A chunk decompressed, its schemas and channels handed on, and its
/// messages' (log time, offset, length) in log-time order, as its message
/// index would give them; `None` if `on_record` stopped.
fn chunk_messages<'u>(body: &[u8], index: usize, offset: u64, unpack: &'u mut codec::Decompressor, on_record: &mut OnRecord<'_>) -> Result<Option<Unpacked<'u>>, String> {
    let mut messages = Vec::new();
    let data = chunk(body, index, offset, unpack, &mut |opcode, b, at| {
        if opcode == 0x05 {
            messages.push((message_time(b), at, b.len()));
            return Ok(ControlFlow::Continue(()));
        }
        record(opcode, b, At { file: 0, chunk: Some(index) }, on_record)
    })?;
    messages.sort_by_key(|m| m.0);
    Ok(data.map(|d| (d, messages)))
}

/// Who is handed each record of a chunk: opcode, body, and the body's offset
/// in the decompressed records.
type OnChunkRecord<'f> = dyn FnMut(u8, &[u8], usize) -> Result<ControlFlow<()>, String> + 'f;

/// A chunk (its body after the opcode and length): its records decompressed,
/// CRC-checked and handed to `each` in the order stored; the records, or
/// `None` if `each` stopped.
fn chunk<'u>(body: &[u8], index: usize, offset: u64, unpack: &'u mut codec::Decompressor, each: &mut OnChunkRecord<'_>) -> Result<Option<std::borrow::Cow<'u, [u8]>>, String> {
    let bad = |what: &str| format!("chunk {index} (byte {offset}): {what}");
    let mut c = Cursor { b: body, at: 0 };
    let _start = c.u64().map_err(|e| bad(&e))?;
    let _end = c.u64().map_err(|e| bad(&e))?;
    let size = c.u64().map_err(|e| bad(&e))?;
    let crc = c.u32().map_err(|e| bad(&e))?;
    let compression = c.string().map_err(|e| bad(&e))?;
    let records_len = c.u64().map_err(|e| bad(&e))?;
    let records = c.bytes(records_len).map_err(|e| bad(&e))?;
    if size > MAX_PAGE as u64 {
        return Err(bad(&format!("{size} bytes uncompressed, more than the {MAX_PAGE} read")));
    }
    let data: std::borrow::Cow<'u, [u8]> = match compression {
        "" if records.len() as u64 == size => std::borrow::Cow::Owned(records.to_vec()),
        "" => return Err(bad(&format!("{} bytes of uncompressed records where the chunk says {size}", records.len()))),
        "zstd" => std::borrow::Cow::Borrowed(unpack.decompress(Codec::Zstd, records, size as usize).map_err(|e| bad(&format!("corrupt: {e}")))?),
        "lz4" => std::borrow::Cow::Borrowed(unpack.decompress(Codec::Lz4Frame, records, size as usize).map_err(|e| bad(&format!("corrupt: {e}")))?),
        other => return Err(bad(&format!("compression `{other}` is not supported (zstd, lz4 or none)"))),
    };
    if crc != 0 && crc32(&data) != crc {
        return Err(bad(&format!("CRC mismatch (computed {:#010x}, stored {crc:#010x}): the chunk is corrupt", crc32(&data))));
    }
    let mut c = Cursor { b: &data, at: 0 };
    while c.at < data.len() {
        let opcode = c.u8().map_err(|e| bad(&e))?;
        let len = c.u64().map_err(|e| bad(&e))?;
        let at = c.at;
        let body = c.bytes(len).map_err(|e| bad(&format!("a record is cut short: {e}")))?;
        if opcode == 0x05 && body.len() < 22 {
            return Err(bad("a message record shorter than its header"));
        }
        if each(opcode, body, at).map_err(|e| bad(&e))?.is_break() {
            return Ok(None);
        }
    }
    Ok(Some(data))
}

fn record(opcode: u8, body: &[u8], at: At, on_record: &mut OnRecord<'_>) -> Result<ControlFlow<()>, String> {
    let mut c = Cursor { b: body, at: 0 };
    let r = match opcode {
        0x03 => {
            let id = u64::from(c.u16()?);
            let name = c.string()?;
            let encoding = c.string()?;
            let n = c.u32()? as u64;
            Record::Schema { id, name, encoding, data: c.bytes(n)? }
        }
        0x04 => Record::Channel { id: u64::from(c.u16()?), schema_id: u64::from(c.u16()?), topic: c.string()?, encoding: c.string()?, message_type: "" },
        0x05 => {
            let channel_id = u64::from(c.u16()?);
            let _sequence = c.u32()?;
            let log_time = c.u64()?;
            let _publish_time = c.u64()?;
            Record::Message { channel_id, log_time, data: &body[c.at..] }
        }
        _ => return Ok(ControlFlow::Continue(())),
    };
    on_record(r, at)
}

struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn bytes(&mut self, n: u64) -> Result<&'a [u8], String> {
        let end = usize::try_from(n).ok().and_then(|n| self.at.checked_add(n)).filter(|e| *e <= self.b.len()).ok_or_else(|| format!("{n} bytes claimed, {} left", self.b.len() - self.at))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.bytes(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.bytes(2)?.try_into().map_err(|_| "short")?))
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.bytes(4)?.try_into().map_err(|_| "short")?))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.bytes(8)?.try_into().map_err(|_| "short")?))
    }
    fn string(&mut self) -> Result<&'a str, String> {
        let n = self.u32()? as u64;
        std::str::from_utf8(self.bytes(n)?).map_err(|_| "a string that is not UTF-8".to_string())
    }
}

/// CRC-32 (IEEE 802.3, zlib's), as MCAP checksums chunks: `crc32fast`'s
/// carry-less multiplication where the processor has it (a table-driven
/// byte loop was half of a bag's read time).
pub fn crc32(data: &[u8]) -> u32 {
    crc32fast::hash(data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_check_string() {
        assert_eq!(super::crc32(b"123456789"), 0xCBF4_3926);
    }

    /// What a read hands on: schemas, channels, messages (channel, log time, data).
    #[derive(Default, Debug, PartialEq)]
    struct Read {
        schemas: Vec<(u64, String, String, Vec<u8>)>,
        channels: Vec<(u64, u64, String, String)>,
        messages: Vec<(u64, u64, Vec<u8>)>,
    }

    fn read_all(bytes: &[u8]) -> (Result<Option<Cut>, String>, Read) {
        let mut out = Read::default();
        let result = read(std::io::Cursor::new(bytes), &mut |r, _| {
            match r {
                Record::Schema { id, name, encoding, data } => out.schemas.push((id, name.into(), encoding.into(), data.to_vec())),
                Record::Channel { id, schema_id, topic, encoding, .. } => out.channels.push((id, schema_id, topic.into(), encoding.into())),
                Record::Message { channel_id, log_time, data } => out.messages.push((channel_id, log_time, data.to_vec())),
                Record::NoSchemas { .. } => {}
            }
            Ok(ControlFlow::Continue(()))
        });
        out.schemas.sort();
        out.schemas.dedup();
        out.channels.sort();
        out.channels.dedup();
        (result, out)
    }

    /// The records the suite's JSON lists, as a reader of log-time order gives
    /// them: messages stably sorted by log time where they are in a chunk
    /// (each variant has one), in file order where they are not.
    fn expected(json: &serde_json::Value, chunked: bool) -> Read {
        let mut out = Read::default();
        for r in json["records"].as_array().unwrap() {
            let f: std::collections::HashMap<&str, &serde_json::Value> = r["fields"].as_array().unwrap().iter().map(|kv| (kv[0].as_str().unwrap(), &kv[1])).collect();
            let int = |k: &str| f[k].as_str().unwrap().parse::<u64>().unwrap();
            let text = |k: &str| f[k].as_str().unwrap().to_string();
            let bytes = |k: &str| f[k].as_array().unwrap().iter().map(|b| b.as_str().unwrap().parse::<u8>().unwrap()).collect::<Vec<u8>>();
            match r["type"].as_str().unwrap() {
                "Schema" => out.schemas.push((int("id"), text("name"), text("encoding"), bytes("data"))),
                "Channel" => out.channels.push((int("id"), int("schema_id"), text("topic"), text("message_encoding"))),
                "Message" => out.messages.push((int("channel_id"), int("log_time"), bytes("data"))),
                _ => {}
            }
        }
        if chunked {
            out.messages.sort_by_key(|m| m.1);
        }
        out.schemas.sort();
        out.schemas.dedup();
        out.channels.sort();
        out.channels.dedup();
        out
    }

    /// A record: opcode, u64 length, body.
    fn rec(opcode: u8, body: &[u8]) -> Vec<u8> {
        let mut r = vec![opcode];
        r.extend((body.len() as u64).to_le_bytes());
        r.extend(body);
        r
    }

    #[test]
    fn a_chunk_s_messages_come_by_log_time_not_publish_time() {
        // One uncompressed chunk (no CRC, no index): messages at log times
        // 2 then 1, published at 1 then 2.
        let message = |log: u64, publish: u64, data: u8| {
            let mut b = 1u16.to_le_bytes().to_vec();
            b.extend(0u32.to_le_bytes());
            b.extend(log.to_le_bytes());
            b.extend(publish.to_le_bytes());
            b.push(data);
            rec(0x05, &b)
        };
        let mut channel = 1u16.to_le_bytes().to_vec();
        channel.extend(0u16.to_le_bytes());
        for s in ["/t", "json"] {
            channel.extend((s.len() as u32).to_le_bytes());
            channel.extend(s.as_bytes());
        }
        channel.extend(0u32.to_le_bytes());
        let records: Vec<u8> = [rec(0x04, &channel), message(2, 1, b'a'), message(1, 2, b'b')].concat();
        let mut chunk_body = 1u64.to_le_bytes().to_vec();
        chunk_body.extend(2u64.to_le_bytes());
        chunk_body.extend((records.len() as u64).to_le_bytes());
        chunk_body.extend(0u32.to_le_bytes());
        chunk_body.extend(0u32.to_le_bytes());
        chunk_body.extend((records.len() as u64).to_le_bytes());
        chunk_body.extend(&records);
        let mut file = MAGIC.to_vec();
        file.extend(rec(0x06, &chunk_body));
        file.extend(rec(0x02, &[0u8; 20]));
        file.extend(MAGIC);
        let (result, got) = read_all(&file);
        assert_eq!(result, Ok(None));
        assert_eq!(got.messages, [(1, 1, b"b".to_vec()), (1, 2, b"a".to_vec())]);
    }

    #[test]
    fn the_mcap_conformance_suite_reads_as_its_json_says() {
        // tests/data/mcap-conformance: every variant of foxglove/mcap's suite.
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap-conformance");
        let mut variants = 0;
        for dir in std::fs::read_dir(&root).unwrap() {
            let dir = dir.unwrap().path();
            if !dir.is_dir() {
                continue;
            }
            for file in std::fs::read_dir(&dir).unwrap() {
                let path = file.unwrap().path();
                if path.extension().is_none_or(|e| e != "mcap") {
                    continue;
                }
                let name = path.file_stem().unwrap().to_string_lossy().into_owned();
                let bytes = std::fs::read(&path).unwrap();
                let json: serde_json::Value = serde_json::from_slice(&std::fs::read(path.with_extension("json")).unwrap()).unwrap();
                let chunked = name.split('-').any(|f| f == "ch");
                let (result, got) = read_all(&bytes);
                assert_eq!(result, Ok(None), "{name}");
                assert_eq!(got, expected(&json, chunked), "{name}");
                variants += 1;
                // Cut anywhere: what is read is what the records up to the cut
                // hold, never an error (the suite's chunks are whole or absent).
                if name.starts_with("TenMessages") {
                    for end in (8..bytes.len()).step_by(7) {
                        let (result, part) = read_all(&bytes[..end]);
                        let cut = result.unwrap_or_else(|e| panic!("{name} cut at {end}: {e}"));
                        // (Only the closing magic missing: every record is there.)
                        assert!(cut.is_some_and(|c| c.byte <= end as u64) || end >= bytes.len() - 8, "{name} cut at {end}");
                        assert!(got.messages.starts_with(&part.messages) || !chunked, "{name} cut at {end}");
                    }
                }
            }
        }
        assert_eq!(variants, 416);
    }
}
