//! Decompression of Parquet pages and Arrow IPC buffers, all pure Rust: Snappy
//! (`snap`), gzip (`flate2` on miniz_oxide), LZ4 raw blocks, Hadoop-framed
//! blocks and frames (`lz4_flex`), and zstd (`ruzstd`). Output never exceeds the
//! size the page or buffer declares, which the caller has checked against its
//! limit first, so a corrupt stream cannot make it allocate more.

use std::io::Read;

/// A compression method, as the two formats name theirs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codec {
    None,
    Snappy,
    Gzip,
    /// Parquet's deprecated LZ4: Hadoop's framing of raw blocks (some writers
    /// wrote a bare block instead; both are accepted).
    Lz4Hadoop,
    /// A raw LZ4 block (Parquet's LZ4_RAW).
    Lz4Raw,
    /// An LZ4 frame (Arrow IPC's LZ4_FRAME).
    Lz4Frame,
    Zstd,
}

impl Codec {
    /// Parquet's `CompressionCodec` enum, or the name of one not read here.
    pub fn parquet(id: i32) -> Result<Codec, String> {
        Ok(match id {
            0 => Codec::None,
            1 => Codec::Snappy,
            2 => Codec::Gzip,
            5 => Codec::Lz4Hadoop,
            6 => Codec::Zstd,
            7 => Codec::Lz4Raw,
            3 => return Err("LZO compression is not supported (re-write the file with Snappy, zstd, LZ4 or gzip)".into()),
            4 => return Err("Brotli compression is not supported (re-write the file with Snappy, zstd, LZ4 or gzip)".into()),
            other => return Err(format!("unknown compression codec {other}")),
        })
    }
}

/// Decompress `input` into exactly `size` bytes.
pub fn decompress(codec: Codec, input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let out = match codec {
        Codec::None => input.to_vec(),
        Codec::Snappy => {
            let n = snap::raw::decompress_len(input).map_err(|e| format!("Snappy: {e}"))?;
            if n != size {
                return Err(format!("Snappy: {n} bytes where the header says {size}"));
            }
            snap::raw::Decoder::new().decompress_vec(input).map_err(|e| format!("Snappy: {e}"))?
        }
        Codec::Gzip => bounded(flate2::read::MultiGzDecoder::new(input), size, "gzip")?,
        Codec::Lz4Raw => lz4_block(input, size)?,
        Codec::Lz4Hadoop => hadoop_lz4(input, size).or_else(|_| lz4_block(input, size))?,
        Codec::Lz4Frame => bounded(lz4_flex::frame::FrameDecoder::new(input), size, "LZ4")?,
        Codec::Zstd => {
            let decoder = ruzstd::decoding::StreamingDecoder::new(input).map_err(|e| format!("zstd: {e}"))?;
            bounded(decoder, size, "zstd")?
        }
    };
    if out.len() != size {
        return Err(format!("{} bytes decompressed where {size} were declared", out.len()));
    }
    Ok(out)
}

/// Decompression into a buffer that is kept from call to call, and (for
/// zstd) a decoder whose tables and window are kept too: a bag's reader
/// decompresses hundreds of chunks, and fresh buffers for each were a quarter
/// of its time in page faults.
pub struct Decompressor {
    zstd: ruzstd::decoding::FrameDecoder,
    out: Vec<u8>,
}

impl Default for Decompressor {
    fn default() -> Decompressor {
        Decompressor { zstd: ruzstd::decoding::FrameDecoder::new(), out: Vec::new() }
    }
}

impl Decompressor {
    /// Decompress `input` into exactly `size` bytes, in the kept buffer.
    pub fn decompress(&mut self, codec: Codec, input: &[u8], size: usize) -> Result<&[u8], String> {
        match codec {
            // Grown as the bytes come (a corrupt size claims memory it never fills).
            Codec::Zstd => {
                let decoder = ruzstd::decoding::StreamingDecoder::new_with_decoder(input, &mut self.zstd).map_err(|e| format!("zstd: {e}"))?;
                fill(decoder, size, "zstd", &mut self.out)?;
            }
            Codec::Lz4Frame => fill(lz4_flex::frame::FrameDecoder::new(input), size, "LZ4", &mut self.out)?,
            other => self.out = decompress(other, input, size)?,
        }
        if self.out.len() != size {
            return Err(format!("{} bytes decompressed where {size} were declared", self.out.len()));
        }
        Ok(&self.out)
    }
}

/// Read at most `size + 1` bytes (one more tells an overlong stream).
fn bounded(reader: impl Read, size: usize, what: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(size);
    fill(reader, size, what, &mut out)?;
    Ok(out)
}

/// `out` (cleared, its capacity kept) filled from `reader`, at most `size + 1` bytes.
fn fill(reader: impl Read, size: usize, what: &str, out: &mut Vec<u8>) -> Result<(), String> {
    out.clear();
    reader.take(size as u64 + 1).read_to_end(out).map_err(|e| format!("{what}: {e}"))?;
    Ok(())
}

fn lz4_block(input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    lz4_flex::block::decompress(input, size).map_err(|e| format!("LZ4: {e}"))
}

/// Hadoop's framing: blocks of (u32 BE decompressed size, u32 BE compressed
/// size, raw LZ4 block).
fn hadoop_lz4(mut input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(size);
    while !input.is_empty() {
        if input.len() < 8 {
            return Err("a Hadoop LZ4 frame header ends early".into());
        }
        let raw = u32::from_be_bytes([input[0], input[1], input[2], input[3]]) as usize;
        let packed = u32::from_be_bytes([input[4], input[5], input[6], input[7]]) as usize;
        input = &input[8..];
        if packed > input.len() || raw > size - out.len() {
            return Err("a Hadoop LZ4 frame does not fit".into());
        }
        out.extend(lz4_block(&input[..packed], raw)?);
        input = &input[packed..];
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_codec_round_trips_and_a_wrong_size_is_an_error() {
        let data: Vec<u8> = (0..5000u32).flat_map(|i| (i % 97).to_le_bytes()).collect();
        let snappy = snap::raw::Encoder::new().compress_vec(&data).unwrap();
        assert_eq!(decompress(Codec::Snappy, &snappy, data.len()).unwrap(), data);
        assert!(decompress(Codec::Snappy, &snappy, data.len() - 1).is_err());
        let raw = lz4_flex::block::compress(&data);
        assert_eq!(decompress(Codec::Lz4Raw, &raw, data.len()).unwrap(), data);
        // A bare block under the Hadoop codec, as some writers wrote it.
        assert_eq!(decompress(Codec::Lz4Hadoop, &raw, data.len()).unwrap(), data);
        let mut framed = (data.len() as u32).to_be_bytes().to_vec();
        framed.extend((raw.len() as u32).to_be_bytes());
        framed.extend(&raw);
        assert_eq!(decompress(Codec::Lz4Hadoop, &framed, data.len()).unwrap(), data);
        assert!(decompress(Codec::Lz4Raw, &raw, data.len() + 10).is_err());
        assert!(decompress(Codec::None, &data, data.len() + 1).is_err());
        assert!(decompress(Codec::Zstd, &data, data.len()).is_err());
        assert!(Codec::parquet(4).unwrap_err().contains("Brotli"));
    }
}
