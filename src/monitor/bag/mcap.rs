//! MCAP files, read front to back: the magic, then records (an opcode, a u64
//! length, the body), chunks decompressed (none, zstd, lz4) and checked against
//! their CRC one at a time, so memory is bounded by the largest chunk. Only
//! schemas, channels and messages are handed on; indexes and the summary are
//! skipped.

use std::io::Read;
use std::ops::ControlFlow;

use super::{At, OnRecord, Record};
use crate::monitor::columnar::codec::{self, Codec};
use crate::monitor::columnar::MAX_PAGE;

const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Read every record of `input`, handing schemas, channels and messages to
/// `on_record` (which may stop the read).
pub fn read(mut input: impl Read, on_record: &mut OnRecord<'_>) -> Result<(), String> {
    let mut magic = [0u8; 8];
    input.read_exact(&mut magic).map_err(|_| "not an MCAP file: shorter than its magic".to_string())?;
    if &magic != MAGIC {
        return Err("not an MCAP file (no `\\x89MCAP0\\r\\n` magic)".into());
    }
    let mut offset = 8u64;
    let mut chunks = 0usize;
    let mut body = Vec::new();
    let mut unpack = codec::Decompressor::default();
    loop {
        let mut head = [0u8; 9];
        match read_full(&mut input, &mut head) {
            Ok(0) => return Err(format!("truncated at byte {offset}: the file ends without its footer")),
            Ok(9) => {}
            Ok(_) => return Err(format!("truncated at byte {offset}: a record header is cut short")),
            Err(e) => return Err(format!("cannot read at byte {offset}: {e}")),
        }
        let opcode = head[0];
        let length = u64::from_le_bytes(head[1..9].try_into().map_err(|_| "short header")?);
        if length > MAX_PAGE as u64 {
            return Err(format!("record at byte {offset} claims {length} bytes, more than the {MAX_PAGE} read"));
        }
        body.clear();
        // Read as the bytes come, not allocated from the claimed length: a
        // corrupt length costs what the file holds, not a gigabyte.
        (&mut input).take(length).read_to_end(&mut body).map_err(|e| format!("cannot read at byte {offset}: {e}"))?;
        if body.len() as u64 != length {
            return Err(format!("truncated: the record at byte {offset} (opcode {opcode:#04x}) needs {length} bytes, the file has {}", body.len()));
        }
        let at = At { file: 0, chunk: None };
        match opcode {
            0x02 => return Ok(()), // Footer
            0x06 => {
                let flow = chunk(&body, chunks, offset, &mut unpack, on_record)?;
                chunks += 1;
                if flow.is_break() {
                    return Ok(());
                }
            }
            _ => {
                if record(opcode, &body, at, on_record)?.is_break() {
                    return Ok(());
                }
            }
        }
        offset += 9 + length;
    }
}

fn read_full(input: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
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

/// A chunk: its records, decompressed and CRC-checked.
fn chunk(body: &[u8], index: usize, offset: u64, unpack: &mut codec::Decompressor, on_record: &mut OnRecord<'_>) -> Result<ControlFlow<()>, String> {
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
    let data = match compression {
        // Uncompressed records are read where they are.
        "" if records.len() as u64 == size => records,
        "" => return Err(bad(&format!("{} bytes of uncompressed records where the chunk says {size}", records.len()))),
        "zstd" => unpack.decompress(Codec::Zstd, records, size as usize).map_err(|e| bad(&format!("corrupt: {e}")))?,
        "lz4" => unpack.decompress(Codec::Lz4Frame, records, size as usize).map_err(|e| bad(&format!("corrupt: {e}")))?,
        other => return Err(bad(&format!("compression `{other}` is not supported (zstd, lz4 or none)"))),
    };
    if crc != 0 && crc32(data) != crc {
        return Err(bad(&format!("CRC mismatch (computed {:#010x}, stored {crc:#010x}): the chunk is corrupt", crc32(data))));
    }
    let mut c = Cursor { b: data, at: 0 };
    while c.at < data.len() {
        let opcode = c.u8().map_err(|e| bad(&e))?;
        let len = c.u64().map_err(|e| bad(&e))?;
        let body = c.bytes(len).map_err(|e| bad(&format!("a record is cut short: {e}")))?;
        if record(opcode, body, At { file: 0, chunk: Some(index) }, on_record).map_err(|e| bad(&e))?.is_break() {
            return Ok(ControlFlow::Break(()));
        }
    }
    Ok(ControlFlow::Continue(()))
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
        0x04 => Record::Channel { id: u64::from(c.u16()?), schema_id: u64::from(c.u16()?), topic: c.string()?, encoding: c.string()? },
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
    #[test]
    fn crc32_of_the_check_string() {
        assert_eq!(super::crc32(b"123456789"), 0xCBF4_3926);
    }
}
