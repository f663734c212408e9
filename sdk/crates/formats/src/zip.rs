//! ECD text inside a `.zip` (the Event Camera Dataset publishes `<sequence>.zip` with
//! `events.txt`, `imu.txt`, `images/`, ...), streamed without extracting.
//!
//! Why not the `zip` crate: one member is read front to back, which needs only the central
//! directory (to find it), the local header (to skip to its data) and a deflate decoder
//! (flate2, pure Rust). The member's CRC-32 and size are checked at its end, so a damaged
//! archive is an error, not silently wrong events. Zip64 sizes and offsets are understood.

use crate::ecd_text::{member_label, EcdTextReader};
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

const EOCD_SIG: u32 = 0x0605_4b50;
const EOCD64_LOCATOR_SIG: u32 = 0x0706_4b50;
const EOCD64_SIG: u32 = 0x0606_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const LOCAL_SIG: u32 = 0x0403_4b50;

/// A member of a zip archive, as listed in its central directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZipEntry {
    /// Name (path inside the archive).
    pub name: String,
    /// Compression method (0 stored, 8 deflate).
    pub method: u16,
    /// Whether the member is encrypted.
    pub encrypted: bool,
    /// CRC-32 of the uncompressed data.
    pub crc32: u32,
    /// Compressed size.
    pub compressed_size: u64,
    /// Uncompressed size.
    pub size: u64,
    /// Offset of the local header.
    pub local_header: u64,
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    b.get(at..at + 2).map(|s| u16::from_le_bytes([s[0], s[1]]))
}
fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}
fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    b.get(at..at + 8)
        .map(|s| u64::from_le_bytes([s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]]))
}

/// Lists the members of a zip archive.
pub fn zip_entries(path: &Path) -> Result<Vec<ZipEntry>, FormatError> {
    let ctx = Ctx::new(path, Format::EcdZip);
    let mut file = File::open(path).map_err(|e| ctx.io(e))?;
    read_central_directory(&mut file, &ctx)
}

fn read_at(
    file: &mut File,
    pos: u64,
    len: usize,
    ctx: &Ctx,
    what: &str,
) -> Result<Vec<u8>, FormatError> {
    file.seek(SeekFrom::Start(pos)).map_err(|e| ctx.io(e))?;
    let mut buf = vec![0u8; len];
    file.read_exact(&mut buf)
        .map_err(|e| ctx.read_err(e, pos, what))?;
    Ok(buf)
}

fn read_central_directory(file: &mut File, ctx: &Ctx) -> Result<Vec<ZipEntry>, FormatError> {
    let len = file.metadata().map_err(|e| ctx.io(e))?.len();
    let tail_len = len.min(22 + 65_535) as usize;
    let tail_start = len - tail_len as u64;
    let tail = read_at(file, tail_start, tail_len, ctx, "the end of the archive")?;
    let Some(eocd) = (0..tail_len.saturating_sub(21))
        .rev()
        .find(|&i| u32_at(&tail, i) == Some(EOCD_SIG))
    else {
        return Err(ctx.corrupt(
            tail_start,
            "no end-of-central-directory record in the last 64 KiB: not a zip, or a truncated one",
        ));
    };
    let eocd_pos = tail_start + eocd as u64;
    let bad =
        |what: &str| ctx.corrupt(eocd_pos, format!("end-of-central-directory record: {what}"));
    let mut entries = u64::from(u16_at(&tail, eocd + 10).ok_or_else(|| bad("cut short"))?);
    let mut cd_size = u64::from(u32_at(&tail, eocd + 12).ok_or_else(|| bad("cut short"))?);
    let mut cd_offset = u64::from(u32_at(&tail, eocd + 16).ok_or_else(|| bad("cut short"))?);
    if entries == 0xFFFF || cd_size == 0xFFFF_FFFF || cd_offset == 0xFFFF_FFFF {
        let loc = eocd
            .checked_sub(20)
            .ok_or_else(|| bad("zip64 locator missing"))?;
        if u32_at(&tail, loc) != Some(EOCD64_LOCATOR_SIG) {
            return Err(bad("zip64 values without a zip64 locator"));
        }
        let eocd64 = u64_at(&tail, loc + 8).ok_or_else(|| bad("zip64 locator cut short"))?;
        let rec = read_at(
            file,
            eocd64,
            56,
            ctx,
            "the zip64 end-of-central-directory record",
        )?;
        if u32_at(&rec, 0) != Some(EOCD64_SIG) {
            return Err(ctx.corrupt(eocd64, "zip64 end-of-central-directory signature missing"));
        }
        entries = u64_at(&rec, 32).unwrap_or(0);
        cd_size = u64_at(&rec, 40).unwrap_or(0);
        cd_offset = u64_at(&rec, 48).unwrap_or(0);
    }
    if cd_offset.saturating_add(cd_size) > len || cd_size > 1 << 30 {
        return Err(bad(&format!(
            "central directory at {cd_offset} (+{cd_size} bytes) lies outside the {len}-byte file"
        )));
    }
    let cd = read_at(
        file,
        cd_offset,
        cd_size as usize,
        ctx,
        "the central directory",
    )?;
    let mut out = Vec::new();
    let mut p = 0usize;
    for _ in 0..entries {
        let at = cd_offset + p as u64;
        let cut = || ctx.corrupt(at, "central directory entry cut short");
        if u32_at(&cd, p) != Some(CENTRAL_SIG) {
            return Err(ctx.corrupt(at, "central directory entry signature missing"));
        }
        let flags = u16_at(&cd, p + 8).ok_or_else(cut)?;
        let method = u16_at(&cd, p + 10).ok_or_else(cut)?;
        let crc32 = u32_at(&cd, p + 16).ok_or_else(cut)?;
        let mut compressed_size = u64::from(u32_at(&cd, p + 20).ok_or_else(cut)?);
        let mut size = u64::from(u32_at(&cd, p + 24).ok_or_else(cut)?);
        let name_len = usize::from(u16_at(&cd, p + 28).ok_or_else(cut)?);
        let extra_len = usize::from(u16_at(&cd, p + 30).ok_or_else(cut)?);
        let comment_len = usize::from(u16_at(&cd, p + 32).ok_or_else(cut)?);
        let mut local_header = u64::from(u32_at(&cd, p + 42).ok_or_else(cut)?);
        let name = cd.get(p + 46..p + 46 + name_len).ok_or_else(cut)?;
        let extra = cd
            .get(p + 46 + name_len..p + 46 + name_len + extra_len)
            .ok_or_else(cut)?;
        // Zip64 extended information: only the fields saturated in the fixed part, in order.
        let mut e = 0;
        while e + 4 <= extra.len() {
            let id = u16_at(extra, e).unwrap_or(0);
            let n = usize::from(u16_at(extra, e + 2).unwrap_or(0));
            if id == 0x0001 {
                let mut q = e + 4;
                for field in [&mut size, &mut compressed_size, &mut local_header] {
                    if *field == 0xFFFF_FFFF {
                        *field = u64_at(extra, q).ok_or_else(cut)?;
                        q += 8;
                    }
                }
            }
            e += 4 + n;
        }
        out.push(ZipEntry {
            name: String::from_utf8_lossy(name).into_owned(),
            method,
            encrypted: flags & 1 != 0,
            crc32,
            compressed_size,
            size,
            local_header,
        });
        p += 46 + name_len + extra_len + comment_len;
    }
    Ok(out)
}

/// The member's bytes, decompressed, with its CRC-32 and size checked at the end.
pub struct ZipMember {
    inner: Box<dyn Read + Send>,
    hasher: crc32fast::Hasher,
    read: u64,
    expected_crc: u32,
    expected_size: u64,
    checked: bool,
}

impl Read for ZipMember {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n > 0 {
            self.hasher.update(&buf[..n]);
            self.read += n as u64;
        } else if !buf.is_empty() && !self.checked {
            self.checked = true;
            let crc = std::mem::take(&mut self.hasher).finalize();
            if self.read != self.expected_size || crc != self.expected_crc {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!(
                        "zip member ends after {} bytes with CRC-32 {crc:08x}; the archive says {} bytes, \
                         CRC-32 {:08x}: the archive is damaged or truncated",
                        self.read, self.expected_size, self.expected_crc
                    ),
                ));
            }
        }
        Ok(n)
    }
}

/// An ECD text reader over a zip member.
pub type EcdZipReader = EcdTextReader<BufReader<ZipMember>>;

/// Opens the events member of a zip archive (`opts.zip_member`, else `events.txt` at any
/// depth, else the only `.txt` member) as ECD text.
pub fn open_ecd_zip(path: &Path, opts: &OpenOptions) -> Result<EcdZipReader, FormatError> {
    let ctx = Ctx::new(path, Format::EcdZip);
    let mut file = File::open(path).map_err(|e| ctx.io(e))?;
    let entries = read_central_directory(&mut file, &ctx)?;
    let is_events = |e: &&ZipEntry| e.name == "events.txt" || e.name.ends_with("/events.txt");
    let chosen = match &opts.zip_member {
        Some(m) => entries.iter().find(|e| &e.name == m),
        None => entries.iter().find(is_events).or_else(|| {
            let txt: Vec<&ZipEntry> = entries
                .iter()
                .filter(|e| e.name.ends_with(".txt"))
                .collect();
            (txt.len() == 1).then(|| txt[0])
        }),
    };
    let Some(entry) = chosen else {
        let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).take(20).collect();
        return Err(FormatError::InvalidArgument {
            path: path.to_path_buf(),
            problem: format!(
                "no events member {}; the archive holds [{}{}] (set OpenOptions::zip_member)",
                opts.zip_member
                    .as_deref()
                    .map(|m| format!("{m:?}"))
                    .unwrap_or_else(|| "(events.txt)".into()),
                names.join(", "),
                if entries.len() > 20 { ", ..." } else { "" }
            ),
        });
    };
    if entry.encrypted {
        return Err(ctx.unsupported(format!("encrypted member {}", entry.name)));
    }
    let local = read_at(
        &mut file,
        entry.local_header,
        30,
        &ctx,
        "a local file header",
    )?;
    if u32_at(&local, 0) != Some(LOCAL_SIG) {
        return Err(ctx.corrupt(
            entry.local_header,
            format!("local header of {} missing", entry.name),
        ));
    }
    let skip = 30
        + u64::from(u16_at(&local, 26).unwrap_or(0))
        + u64::from(u16_at(&local, 28).unwrap_or(0));
    let data_at = entry.local_header + skip;
    file.seek(SeekFrom::Start(data_at)).map_err(|e| ctx.io(e))?;
    let raw = BufReader::with_capacity(1 << 16, file).take(entry.compressed_size);
    let inner: Box<dyn Read + Send> = match entry.method {
        0 => Box::new(raw),
        8 => Box::new(flate2::bufread::DeflateDecoder::new(raw)),
        m => {
            return Err(ctx.unsupported(format!(
                "compression method {m} of member {} (stored and deflate are read)",
                entry.name
            )))
        }
    };
    let member = ZipMember {
        inner,
        hasher: crc32fast::Hasher::new(),
        read: 0,
        expected_crc: entry.crc32,
        expected_size: entry.size,
        checked: false,
    };
    let label = member_label(path, &entry.name);
    let reader = BufReader::with_capacity(1 << 16, member);
    EcdTextReader::from_reader(reader, &label, Format::EcdZip, opts)
}
