//! The Thrift compact protocol, as far as Parquet's metadata needs it: a reader
//! over a byte slice that hands each field of a struct to the caller and skips
//! the fields it does not want. Every length is checked against the bytes left
//! before anything is allocated, and nesting is bounded, so hostile metadata
//! is an error, never an allocation of what it claims or a stack overflow.

/// Compact-protocol type ids.
pub const BOOL_TRUE: u8 = 1;
pub const BOOL_FALSE: u8 = 2;
pub const BYTE: u8 = 3;
pub const I16: u8 = 4;
pub const I32: u8 = 5;
pub const I64: u8 = 6;
pub const DOUBLE: u8 = 7;
pub const BINARY: u8 = 8;
pub const LIST: u8 = 9;
pub const SET: u8 = 10;
pub const MAP: u8 = 11;
pub const STRUCT: u8 = 12;

/// The error of bytes that end inside a value.
const ENDS_EARLY: &str = "the metadata ends early";

/// Deeper nesting than any Parquet metadata has.
const MAX_DEPTH: usize = 64;

/// A position in compact-protocol bytes.
pub struct Thrift<'a> {
    buf: &'a [u8],
    at: usize,
    depth: usize,
}

/// What went wrong, for the caller's message.
pub type Result<T> = std::result::Result<T, String>;

impl<'a> Thrift<'a> {
    /// A reader at the start of `buf`.
    pub fn new(buf: &'a [u8]) -> Self {
        Thrift { buf, at: 0, depth: 0 }
    }

    /// Bytes consumed so far.
    pub fn position(&self) -> usize {
        self.at
    }

    fn byte(&mut self) -> Result<u8> {
        let b = *self.buf.get(self.at).ok_or_else(|| ENDS_EARLY.to_string())?;
        self.at += 1;
        Ok(b)
    }

    fn varint(&mut self) -> Result<u64> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7F) << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a varint longer than 10 bytes".into())
    }

    fn zigzag(&mut self) -> Result<i64> {
        let v = self.varint()?;
        Ok((v >> 1) as i64 ^ -((v & 1) as i64))
    }

    /// Read a struct, calling `field(reader, id, type)` for each field; it reads
    /// the value and returns true, or returns false to have it skipped.
    pub fn read_struct(&mut self, mut field: impl FnMut(&mut Self, i16, u8) -> Result<bool>) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err("the metadata nests too deeply".into());
        }
        let mut last = 0i16;
        loop {
            let header = self.byte()?;
            let ty = header & 0x0F;
            if ty == 0 {
                break;
            }
            let delta = header >> 4;
            let id = if delta == 0 { i16::try_from(self.zigzag()?).map_err(|_| "a field id out of range".to_string())? } else { last.wrapping_add(i16::from(delta)) };
            last = id;
            if !field(self, id, ty)? {
                self.skip(ty)?;
            }
        }
        self.depth -= 1;
        Ok(())
    }

    fn expect(&self, ty: u8, wanted: u8, what: &str) -> Result<()> {
        if ty == wanted {
            Ok(())
        } else {
            Err(format!("field {what} has compact type {ty}, not {wanted}"))
        }
    }

    /// An i32 field's value (i8/i16 widths are accepted too).
    pub fn i32(&mut self, ty: u8) -> Result<i32> {
        match ty {
            BYTE => Ok(self.byte()? as i8 as i32),
            // Truncated, as Thrift's own readers do with an overlong varint.
            I16 | I32 => Ok(self.zigzag()? as i32),
            _ => Err(format!("an integer field has compact type {ty}")),
        }
    }

    /// An i64 field's value.
    pub fn i64(&mut self, ty: u8) -> Result<i64> {
        match ty {
            I64 => self.zigzag(),
            _ => self.i32(ty).map(i64::from),
        }
    }

    /// A boolean field's value: in the compact protocol it is the type.
    pub fn bool(&mut self, ty: u8) -> Result<bool> {
        match ty {
            BOOL_TRUE => Ok(true),
            BOOL_FALSE => Ok(false),
            _ => Err(format!("a boolean field has compact type {ty}")),
        }
    }

    /// A binary or string field's bytes.
    pub fn binary(&mut self, ty: u8) -> Result<&'a [u8]> {
        self.expect(ty, BINARY, "binary")?;
        self.bytes()
    }

    fn bytes(&mut self) -> Result<&'a [u8]> {
        let len = self.varint()?;
        let left = (self.buf.len() - self.at) as u64;
        if len > left {
            return Err(format!("a string of {len} bytes with {left} left"));
        }
        let s = &self.buf[self.at..self.at + len as usize];
        self.at += len as usize;
        Ok(s)
    }

    /// A string field, lossily decoded.
    pub fn string(&mut self, ty: u8) -> Result<String> {
        self.binary(ty).map(|b| String::from_utf8_lossy(b).into_owned())
    }

    /// A list field: its element type and length, the length checked against
    /// the bytes left (every element takes at least one byte, but booleans
    /// inside a list, which take one byte too).
    pub fn list(&mut self, ty: u8) -> Result<(u8, usize)> {
        if ty != LIST && ty != SET {
            return Err(format!("a list field has compact type {ty}"));
        }
        let header = self.byte()?;
        let short = (header >> 4) as u64;
        let len = if short == 15 { self.varint()? } else { short };
        let left = (self.buf.len() - self.at) as u64;
        if len > left {
            return Err(format!("a list of {len} elements with {left} bytes left"));
        }
        Ok((header & 0x0F, len as usize))
    }

    /// Skip a value of type `ty`.
    pub fn skip(&mut self, ty: u8) -> Result<()> {
        match ty {
            BOOL_TRUE | BOOL_FALSE => Ok(()),
            BYTE => self.byte().map(drop),
            I16 | I32 | I64 => self.varint().map(drop),
            DOUBLE => {
                if self.buf.len() - self.at < 8 {
                    return Err(ENDS_EARLY.into());
                }
                self.at += 8;
                Ok(())
            }
            BINARY => self.bytes().map(drop),
            LIST | SET => {
                let (elem, len) = self.list(ty)?;
                self.nested(|t| {
                    for _ in 0..len {
                        t.skip_element(elem)?;
                    }
                    Ok(())
                })
            }
            MAP => {
                let len = self.varint()?;
                if len == 0 {
                    return Ok(());
                }
                if len > (self.buf.len() - self.at) as u64 {
                    return Err(format!("a map of {len} entries"));
                }
                let kinds = self.byte()?;
                self.nested(|t| {
                    for _ in 0..len {
                        t.skip_element(kinds >> 4)?;
                        t.skip_element(kinds & 0x0F)?;
                    }
                    Ok(())
                })
            }
            STRUCT => self.read_struct(|_, _, _| Ok(false)),
            _ => Err(format!("an unknown compact type {ty}")),
        }
    }

    /// An element of a list or map: booleans take a byte there.
    fn skip_element(&mut self, ty: u8) -> Result<()> {
        match ty {
            BOOL_TRUE | BOOL_FALSE => self.byte().map(drop),
            _ => self.skip(ty),
        }
    }

    fn nested(&mut self, f: impl FnOnce(&mut Self) -> Result<()>) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err("the metadata nests too deeply".into());
        }
        f(self)?;
        self.depth -= 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// struct { 1: i32 = -3, 2: string = "ab", 4: list<i64> = [1, 300], 20: bool = true }
    const SAMPLE: &[u8] = &[0x15, 0x05, 0x18, 0x02, b'a', b'b', 0x29, 0x26, 0x02, 0xD8, 0x04, 0x01, 0x28, 0x00];

    #[test]
    fn fields_are_read_in_order_and_unwanted_ones_skipped() {
        let mut t = Thrift::new(SAMPLE);
        let mut seen = vec![];
        t.read_struct(|t, id, ty| {
            match id {
                1 => seen.push(format!("1={}", t.i32(ty)?)),
                2 => seen.push(format!("2={}", t.string(ty)?)),
                20 => seen.push(format!("20={}", t.bool(ty)?)),
                _ => return Ok(false),
            }
            Ok(true)
        })
        .unwrap();
        assert_eq!(seen, ["1=-3", "2=ab", "20=true"]);
        assert_eq!(t.position(), SAMPLE.len());
        let mut t = Thrift::new(SAMPLE);
        let mut list = vec![];
        t.read_struct(|t, id, ty| {
            if id != 4 {
                return Ok(false);
            }
            let (elem, n) = t.list(ty)?;
            for _ in 0..n {
                list.push(t.i64(elem)?);
            }
            Ok(true)
        })
        .unwrap();
        assert_eq!(list, [1, 300]);
    }

    #[test]
    fn truncated_and_hostile_bytes_are_errors() {
        for cut in 0..SAMPLE.len() {
            assert!(Thrift::new(&SAMPLE[..cut]).read_struct(|_, _, _| Ok(false)).is_err(), "cut at {cut}");
        }
        // A list claiming 2^32 elements in 3 bytes.
        assert!(Thrift::new(&[0x19, 0xF5, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F]).read_struct(|_, _, _| Ok(false)).unwrap_err().contains("list of 4294967295"));
        // Structs nested past the limit.
        let deep: Vec<u8> = std::iter::repeat_n(0x1C, 100).collect();
        assert!(Thrift::new(&deep).read_struct(|_, _, _| Ok(false)).unwrap_err().contains("nests too deeply"));
    }
}
