//! Reading and decompressing one chunk record (compression `none`, `bz2` or `lz4`).
//!
//! `lz4` in ROS1 is roslz4, which writes the standard LZ4 *frame* format; `bz2` is a plain
//! bzip2 stream. The uncompressed size stored in the chunk header bounds the output, so a
//! corrupt chunk cannot make the reader allocate without limit.

use super::index::read_record_header;
use super::record::op;
use crate::error::Ctx;
use crate::FormatError;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};

/// Largest uncompressed chunk accepted (rosbag's default chunk is 768 KiB).
const MAX_CHUNK: u32 = 1 << 30;

/// Reads the chunk record at `pos` and returns its decompressed data.
pub(crate) fn read_chunk(file: &mut File, pos: u64, ctx: &Ctx) -> Result<Vec<u8>, FormatError> {
    let file_len = file.metadata().map_err(|e| ctx.io(e))?.len();
    file.seek(SeekFrom::Start(pos)).map_err(|e| ctx.io(e))?;
    let (fields, data_len, data_pos) = read_record_header(file, pos, ctx)?;
    if data_pos + u64::from(data_len) > file_len {
        return Err(ctx.truncated(
            pos,
            format!("a chunk of {data_len} bytes (the file ends first)"),
        ));
    }
    if fields.op() != Some(op::CHUNK) {
        return Err(ctx.corrupt(
            pos,
            "expected a chunk record (op 0x05) here, as the index says",
        ));
    }
    let compression = fields.string("compression").unwrap_or_default();
    let size = fields
        .u32("size")
        .ok_or_else(|| ctx.corrupt(pos, "chunk record without size"))?;
    if size > MAX_CHUNK {
        return Err(ctx.corrupt(
            pos,
            format!("chunk claims {size} uncompressed bytes (> 1 GiB)"),
        ));
    }
    let mut packed = vec![0u8; data_len as usize];
    file.read_exact(&mut packed)
        .map_err(|e| ctx.read_err(e, pos, "a chunk"))?;
    // Reserve what the header claims only up to a sane bound; the vector grows if needed.
    let mut out = Vec::with_capacity((size as usize).min(64 << 20));
    let limit = u64::from(size) + 1;
    let result = match compression.as_str() {
        "none" => {
            out = packed;
            Ok(())
        }
        "bz2" => bzip2::read::BzDecoder::new(&packed[..])
            .take(limit)
            .read_to_end(&mut out)
            .map(|_| ()),
        "lz4" => lz4_flex::frame::FrameDecoder::new(&packed[..])
            .take(limit)
            .read_to_end(&mut out)
            .map(|_| ()),
        other => {
            return Err(ctx.unsupported(format!("chunk compression {other:?} at byte offset {pos}")))
        }
    };
    result
        .map_err(|e| ctx.corrupt(pos, format!("{compression} chunk does not decompress: {e}")))?;
    if out.len() != size as usize {
        return Err(ctx.corrupt(
            pos,
            format!(
                "{compression} chunk decompresses to {} bytes, its header says {size}",
                out.len()
            ),
        ));
    }
    Ok(out)
}
