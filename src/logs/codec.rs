//! Decompression of Arrow IPC buffers and MCAP chunks: LZ4 frames
//! (`lz4_flex`) and zstd (the C library, through `zstd`, which the Parquet
//! reader links too). Output never exceeds the size the buffer or chunk
//! declares, which the caller has checked against its limit first, and grows
//! as the bytes come, so a corrupt stream or size cannot make it allocate
//! more than the data holds.

use std::io::Read;

/// A compression method, as the two formats name theirs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codec {
    None,
    /// An LZ4 frame (Arrow IPC's LZ4_FRAME, MCAP's `lz4`).
    Lz4Frame,
    Zstd,
}

/// Decompress `input` into exactly `size` bytes.
pub fn decompress(codec: Codec, input: &[u8], size: usize) -> Result<Vec<u8>, String> {
    let mut d = Decompressor::default();
    d.decompress(codec, input, size)?;
    Ok(std::mem::take(&mut d.out))
}

/// Decompression into a buffer that is kept from call to call, and (for
/// zstd) a decoding context that is kept too: a bag's reader decompresses
/// hundreds of chunks, and fresh buffers for each were a quarter of its time
/// in page faults.
#[derive(Default)]
pub struct Decompressor {
    zstd: Option<zstd::zstd_safe::DCtx<'static>>,
    out: Vec<u8>,
}

impl Decompressor {
    /// Decompress `input` into exactly `size` bytes, in the kept buffer.
    pub fn decompress(&mut self, codec: Codec, input: &[u8], size: usize) -> Result<&[u8], String> {
        match codec {
            Codec::None => {
                self.out.clear();
                self.out.extend_from_slice(input);
            }
            Codec::Zstd => {
                let context = self.zstd.get_or_insert_with(zstd::zstd_safe::DCtx::create);
                let decoder = zstd::stream::read::Decoder::with_context(input, context);
                fill(decoder, size, "zstd", &mut self.out)?;
            }
            Codec::Lz4Frame => fill(lz4_flex::frame::FrameDecoder::new(input), size, "LZ4", &mut self.out)?,
        }
        if self.out.len() != size {
            return Err(format!("{} bytes decompressed where {size} were declared", self.out.len()));
        }
        Ok(&self.out)
    }
}

/// `out` (cleared, its capacity kept) filled from `reader`, at most `size + 1` bytes.
fn fill(reader: impl Read, size: usize, what: &str, out: &mut Vec<u8>) -> Result<(), String> {
    out.clear();
    reader.take(size as u64 + 1).read_to_end(out).map_err(|e| format!("{what}: {e}"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_codec_round_trips_and_a_wrong_size_is_an_error() {
        let data: Vec<u8> = (0..5000u32).flat_map(|i| (i % 97).to_le_bytes()).collect();
        let zstd = zstd::bulk::compress(&data, 3).unwrap();
        assert_eq!(decompress(Codec::Zstd, &zstd, data.len()).unwrap(), data);
        assert!(decompress(Codec::Zstd, &zstd, data.len() - 1).is_err());
        assert!(decompress(Codec::Zstd, &data, data.len()).is_err());
        let mut lz4 = lz4_flex::frame::FrameEncoder::new(Vec::new());
        std::io::Write::write_all(&mut lz4, &data).unwrap();
        let lz4 = lz4.finish().unwrap();
        assert_eq!(decompress(Codec::Lz4Frame, &lz4, data.len()).unwrap(), data);
        assert!(decompress(Codec::Lz4Frame, &lz4, data.len() + 10).is_err());
        assert!(decompress(Codec::None, &data, data.len() + 1).is_err());
        // One decompressor, chunk after chunk.
        let mut d = Decompressor::default();
        for _ in 0..3 {
            assert_eq!(d.decompress(Codec::Zstd, &zstd, data.len()).unwrap(), data.as_slice());
        }
    }
}
