//! Reading one whole member (groundtruth.txt) out of a sequence zip.
//!
//! eventlab-formats streams the events member and lists the central directory
//! ([`eventlab_formats::zip_entries`]) but exposes no reader for other members, so the
//! small ground-truth member is inflated here, its CRC-32 and size checked.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use eventlab_formats::ZipEntry;

/// Largest member read into memory (ground truth is kilobytes to a few megabytes).
const MAX_MEMBER: u64 = 256 << 20;

/// The bytes of `entry` in the archive at `path`.
pub fn read_member(path: &Path, entry: &ZipEntry) -> Result<Vec<u8>, String> {
    let at = |what: &str| format!("{}: member {}: {what}", path.display(), entry.name);
    if entry.encrypted {
        return Err(at("encrypted members are not supported"));
    }
    if entry.size > MAX_MEMBER {
        return Err(at(&format!(
            "{} bytes is too large to read into memory",
            entry.size
        )));
    }
    let mut file = File::open(path).map_err(|e| at(&e.to_string()))?;
    let mut local = [0u8; 30];
    file.seek(SeekFrom::Start(entry.local_header))
        .and_then(|_| file.read_exact(&mut local))
        .map_err(|e| at(&format!("local header at byte {}: {e}", entry.local_header)))?;
    if local[..4] != [0x50, 0x4b, 0x03, 0x04] {
        return Err(at(&format!(
            "no local header at byte {}",
            entry.local_header
        )));
    }
    let name_len = u64::from(u16::from_le_bytes([local[26], local[27]]));
    let extra_len = u64::from(u16::from_le_bytes([local[28], local[29]]));
    let data_at = entry.local_header + 30 + name_len + extra_len;
    file.seek(SeekFrom::Start(data_at))
        .map_err(|e| at(&format!("seek to byte {data_at}: {e}")))?;
    let raw = file.take(entry.compressed_size);
    let mut out = Vec::with_capacity(entry.size as usize);
    let read = match entry.method {
        0 => { raw }.read_to_end(&mut out),
        8 => flate2::read::DeflateDecoder::new(raw).read_to_end(&mut out),
        m => {
            return Err(at(&format!(
                "compression method {m} (stored and deflate are read)"
            )))
        }
    };
    read.map_err(|e| at(&format!("data at byte {data_at}: {e}")))?;
    let crc = crc32fast::hash(&out);
    if out.len() as u64 != entry.size || crc != entry.crc32 {
        return Err(at(&format!(
            "{} bytes with CRC-32 {crc:08x}, but the archive says {} bytes, CRC-32 {:08x}: \
             the archive is damaged or truncated",
            out.len(),
            entry.size,
            entry.crc32
        )));
    }
    Ok(out)
}
