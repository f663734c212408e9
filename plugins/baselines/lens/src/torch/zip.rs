//! The subset of the ZIP format that torch's `torch.save` uses: uncompressed ("stored")
//! entries, a central directory, optional ZIP64 end records.
//!
//! Why our own: a `.pth` file is a ZIP whose entries torch always stores uncompressed
//! (PyTorchStreamWriter aligns every record to 64 bytes so it can be memory-mapped), so a
//! few hundred lines cover it, report the exact byte offset of any defect, and avoid a
//! general archive dependency. Compressed or encrypted entries are refused with a clear
//! message rather than half-supported.
//!
//! Reading goes through the central directory, never the local headers' sizes: torch sets
//! the "data descriptor" flag, so its local headers carry zero sizes and CRCs.

use super::crc32::crc32;

/// A defect in the archive, at a byte offset of the file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {reason}")]
pub struct ZipError {
    /// Byte offset in the archive where the defect was found.
    pub offset: u64,
    /// What is wrong.
    pub reason: String,
}

fn err(offset: usize, reason: impl Into<String>) -> ZipError {
    ZipError {
        offset: offset as u64,
        reason: reason.into(),
    }
}

const LOCAL_SIG: u32 = 0x0403_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const EOCD_SIG: u32 = 0x0605_4b50;
const ZIP64_LOCATOR_SIG: u32 = 0x0706_4b50;
const ZIP64_EOCD_SIG: u32 = 0x0606_4b50;

/// One entry of the central directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZipEntry {
    /// Name as stored (UTF-8; torch names are ASCII).
    pub name: String,
    /// Byte range of the entry's data in the archive.
    pub data_start: usize,
    /// Length of the data.
    pub len: usize,
    /// CRC-32 recorded in the central directory.
    pub crc: u32,
}

/// A parsed archive over borrowed bytes.
#[derive(Debug)]
pub struct ZipArchive<'a> {
    bytes: &'a [u8],
    entries: Vec<ZipEntry>,
}

fn u16_at(b: &[u8], at: usize) -> Result<u16, ZipError> {
    b.get(at..at + 2)
        .map(|s| u16::from_le_bytes([s[0], s[1]]))
        .ok_or_else(|| err(at, "unexpected end of file"))
}

fn u32_at(b: &[u8], at: usize) -> Result<u32, ZipError> {
    b.get(at..at + 4)
        .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
        .ok_or_else(|| err(at, "unexpected end of file"))
}

fn u64_at(b: &[u8], at: usize) -> Result<u64, ZipError> {
    b.get(at..at + 8)
        .map(|s| u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
        .ok_or_else(|| err(at, "unexpected end of file"))
}

fn to_usize(v: u64, at: usize, what: &str) -> Result<usize, ZipError> {
    usize::try_from(v).map_err(|_| err(at, format!("{what} {v} does not fit in memory")))
}

impl<'a> ZipArchive<'a> {
    /// Parses the central directory of `bytes`.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, ZipError> {
        let eocd = find_eocd(bytes)?;
        let mut n_entries = u64::from(u16_at(bytes, eocd + 10)?);
        let mut cd_size = u64::from(u32_at(bytes, eocd + 12)?);
        let mut cd_offset = u64::from(u32_at(bytes, eocd + 16)?);
        if n_entries == 0xFFFF || cd_size == 0xFFFF_FFFF || cd_offset == 0xFFFF_FFFF {
            // ZIP64: the real values are in the ZIP64 end record found through its locator.
            let loc = eocd
                .checked_sub(20)
                .ok_or_else(|| err(eocd, "ZIP64 values announced but no ZIP64 locator"))?;
            if u32_at(bytes, loc)? != ZIP64_LOCATOR_SIG {
                return Err(err(loc, "ZIP64 values announced but no ZIP64 locator"));
            }
            let rec = to_usize(u64_at(bytes, loc + 8)?, loc + 8, "ZIP64 end record offset")?;
            if u32_at(bytes, rec)? != ZIP64_EOCD_SIG {
                return Err(err(rec, "bad ZIP64 end-of-central-directory signature"));
            }
            n_entries = u64_at(bytes, rec + 32)?;
            cd_size = u64_at(bytes, rec + 40)?;
            cd_offset = u64_at(bytes, rec + 48)?;
        }
        let cd_start = to_usize(cd_offset, eocd, "central directory offset")?;
        let cd_len = to_usize(cd_size, eocd, "central directory size")?;
        if cd_start
            .checked_add(cd_len)
            .is_none_or(|end| end > bytes.len())
        {
            return Err(err(
                eocd,
                format!("central directory ({cd_len} bytes at {cd_start}) lies outside the file"),
            ));
        }
        // Each entry needs at least 46 bytes: bound the count before allocating.
        if n_entries > (cd_len / 46) as u64 + 1 {
            return Err(err(
                eocd,
                format!("{n_entries} entries cannot fit in a {cd_len}-byte central directory"),
            ));
        }
        let mut entries = Vec::with_capacity(n_entries as usize);
        let mut at = cd_start;
        for _ in 0..n_entries {
            let (entry, next) = parse_central_entry(bytes, at)?;
            entries.push(entry);
            at = next;
        }
        Ok(Self { bytes, entries })
    }

    /// All entries, in central-directory order.
    pub fn entries(&self) -> &[ZipEntry] {
        &self.entries
    }

    /// The entry named exactly `name`.
    pub fn find(&self, name: &str) -> Option<&ZipEntry> {
        self.entries.iter().find(|e| e.name == name)
    }

    /// The data of `entry`, after checking its CRC-32.
    pub fn data(&self, entry: &ZipEntry) -> Result<&'a [u8], ZipError> {
        let data = &self.bytes[entry.data_start..entry.data_start + entry.len];
        let actual = crc32(data);
        if actual != entry.crc {
            return Err(err(
                entry.data_start,
                format!(
                    "entry {:?} is corrupt: CRC-32 {actual:08x}, central directory says {:08x}",
                    entry.name, entry.crc
                ),
            ));
        }
        Ok(data)
    }
}

fn find_eocd(bytes: &[u8]) -> Result<usize, ZipError> {
    if bytes.len() < 22 {
        return Err(err(
            0,
            format!("file is {} bytes, too short for a ZIP archive", bytes.len()),
        ));
    }
    // The record is 22 bytes plus a comment of at most 65535 bytes, at the very end.
    let lowest = bytes.len().saturating_sub(22 + 65_535);
    let mut at = bytes.len() - 22;
    loop {
        if u32_at(bytes, at)? == EOCD_SIG {
            let comment = usize::from(u16_at(bytes, at + 20)?);
            if at + 22 + comment == bytes.len() {
                return Ok(at);
            }
        }
        if at == lowest {
            return Err(err(
                bytes.len(),
                "no end-of-central-directory record: not a ZIP archive, or truncated",
            ));
        }
        at -= 1;
    }
}

fn parse_central_entry(bytes: &[u8], at: usize) -> Result<(ZipEntry, usize), ZipError> {
    if u32_at(bytes, at)? != CENTRAL_SIG {
        return Err(err(at, "bad central directory entry signature"));
    }
    let flags = u16_at(bytes, at + 8)?;
    let method = u16_at(bytes, at + 10)?;
    let crc = u32_at(bytes, at + 16)?;
    let mut csize = u64::from(u32_at(bytes, at + 20)?);
    let mut usize_ = u64::from(u32_at(bytes, at + 24)?);
    let name_len = usize::from(u16_at(bytes, at + 28)?);
    let extra_len = usize::from(u16_at(bytes, at + 30)?);
    let comment_len = usize::from(u16_at(bytes, at + 32)?);
    let mut local = u64::from(u32_at(bytes, at + 42)?);
    let name_at = at + 46;
    let name_bytes = bytes
        .get(name_at..name_at + name_len)
        .ok_or_else(|| err(name_at, "entry name runs past the end of the file"))?;
    let name = String::from_utf8(name_bytes.to_vec())
        .map_err(|_| err(name_at, "entry name is not UTF-8"))?;
    let extra_at = name_at + name_len;
    let extra = bytes
        .get(extra_at..extra_at + extra_len)
        .ok_or_else(|| err(extra_at, "extra field runs past the end of the file"))?;
    apply_zip64_extra(extra, extra_at, &mut usize_, &mut csize, &mut local)?;
    if flags & 1 != 0 {
        return Err(err(at, format!("entry {name:?} is encrypted")));
    }
    if method != 0 {
        return Err(err(
            at,
            format!(
                "entry {name:?} is compressed (method {method}); torch.save writes stored \
                 entries only: re-save the file with torch.save"
            ),
        ));
    }
    if csize != usize_ {
        return Err(err(
            at,
            format!("stored entry {name:?} has compressed size {csize} != size {usize_}"),
        ));
    }
    let local = to_usize(local, at + 42, "local header offset")?;
    if u32_at(bytes, local)? != LOCAL_SIG {
        return Err(err(
            local,
            format!("bad local header signature for entry {name:?}"),
        ));
    }
    let l_name = usize::from(u16_at(bytes, local + 26)?);
    let l_extra = usize::from(u16_at(bytes, local + 28)?);
    let data_start = local + 30 + l_name + l_extra;
    let len = to_usize(usize_, at + 24, "entry size")?;
    if data_start
        .checked_add(len)
        .is_none_or(|end| end > bytes.len())
    {
        return Err(err(
            data_start,
            format!("data of entry {name:?} ({len} bytes) runs past the end of the file"),
        ));
    }
    let next = extra_at + extra_len + comment_len;
    Ok((
        ZipEntry {
            name,
            data_start,
            len,
            crc,
        },
        next,
    ))
}

/// Replaces the 0xFFFFFFFF placeholders with the values of the ZIP64 extra field (id 1),
/// which lists only the replaced values, in the order size, compressed size, offset.
fn apply_zip64_extra(
    extra: &[u8],
    extra_at: usize,
    size: &mut u64,
    csize: &mut u64,
    offset: &mut u64,
) -> Result<(), ZipError> {
    let mut i = 0;
    while i + 4 <= extra.len() {
        let id = u16_at(extra, i)?;
        let len = usize::from(u16_at(extra, i + 2)?);
        let body = extra
            .get(i + 4..i + 4 + len)
            .ok_or_else(|| err(extra_at + i, "extra field record runs past its end"))?;
        if id == 1 {
            let mut j = 0;
            for v in [&mut *size, &mut *csize, &mut *offset] {
                if *v == 0xFFFF_FFFF {
                    *v = u64_at(body, j)
                        .map_err(|_| err(extra_at + i, "ZIP64 extra field too short"))?;
                    j += 8;
                }
            }
        }
        i += 4 + len;
    }
    Ok(())
}

/// Writes a ZIP archive of stored entries the way torch does: every entry's data starts on a
/// 64-byte boundary (padding in an extra field with id `0x4246`, "FB"), sizes and CRCs in
/// the local headers, no ZIP64 (entries and archive must stay under 4 GiB).
#[derive(Debug, Default)]
pub struct ZipWriter {
    out: Vec<u8>,
    central: Vec<u8>,
    count: u16,
}

/// Data alignment torch uses for its records.
const ALIGN: usize = 64;

impl ZipWriter {
    /// An empty archive.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a stored entry.
    pub fn add(&mut self, name: &str, data: &[u8]) -> Result<(), String> {
        let too_big = |what: &str| format!("{what} too large for a non-ZIP64 archive");
        let len = u32::try_from(data.len()).map_err(|_| too_big("entry"))?;
        let offset = u32::try_from(self.out.len()).map_err(|_| too_big("archive"))?;
        let name_len = u16::try_from(name.len()).map_err(|_| too_big("entry name"))?;
        self.count = self
            .count
            .checked_add(1)
            .ok_or_else(|| too_big("entry count"))?;
        let crc = crc32(data);
        let header_end = self.out.len() + 30 + name.len() + 4;
        let pad = (ALIGN - header_end % ALIGN) % ALIGN;
        let extra_len = (4 + pad) as u16;
        let put16 = |v: &mut Vec<u8>, x: u16| v.extend_from_slice(&x.to_le_bytes());
        let put32 = |v: &mut Vec<u8>, x: u32| v.extend_from_slice(&x.to_le_bytes());
        // Local header.
        let o = &mut self.out;
        put32(o, LOCAL_SIG);
        put16(o, 20); // version needed: 2.0
        put16(o, 0x0800); // UTF-8 names
        put16(o, 0); // stored
        put16(o, 0); // time 00:00
        put16(o, 0x0021); // date 1980-01-01
        put32(o, crc);
        put32(o, len);
        put32(o, len);
        put16(o, name_len);
        put16(o, extra_len);
        o.extend_from_slice(name.as_bytes());
        put16(o, 0x4246);
        put16(o, pad as u16);
        o.extend(std::iter::repeat_n(b'Z', pad));
        o.extend_from_slice(data);
        // Central directory entry.
        let c = &mut self.central;
        put32(c, CENTRAL_SIG);
        put16(c, 20); // made by 2.0
        put16(c, 20);
        put16(c, 0x0800);
        put16(c, 0);
        put16(c, 0);
        put16(c, 0x0021);
        put32(c, crc);
        put32(c, len);
        put32(c, len);
        put16(c, name_len);
        put16(c, 0); // extra
        put16(c, 0); // comment
        put16(c, 0); // disk
        put16(c, 0); // internal attributes
        put32(c, 0); // external attributes
        put32(c, offset);
        c.extend_from_slice(name.as_bytes());
        Ok(())
    }

    /// Finishes the archive and returns its bytes.
    pub fn finish(mut self) -> Result<Vec<u8>, String> {
        let cd_offset =
            u32::try_from(self.out.len()).map_err(|_| "archive too large".to_string())?;
        let cd_size =
            u32::try_from(self.central.len()).map_err(|_| "archive too large".to_string())?;
        self.out.extend_from_slice(&self.central);
        let o = &mut self.out;
        o.extend_from_slice(&EOCD_SIG.to_le_bytes());
        o.extend_from_slice(&0u16.to_le_bytes());
        o.extend_from_slice(&0u16.to_le_bytes());
        o.extend_from_slice(&self.count.to_le_bytes());
        o.extend_from_slice(&self.count.to_le_bytes());
        o.extend_from_slice(&cd_size.to_le_bytes());
        o.extend_from_slice(&cd_offset.to_le_bytes());
        o.extend_from_slice(&0u16.to_le_bytes());
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_alignment() {
        let mut w = ZipWriter::new();
        w.add("a/data.pkl", b"hello").unwrap();
        w.add("a/data/0", &[1, 2, 3, 4]).unwrap();
        let bytes = w.finish().unwrap();
        let z = ZipArchive::parse(&bytes).unwrap();
        assert_eq!(z.entries().len(), 2);
        let e = z.find("a/data/0").unwrap();
        assert_eq!(e.data_start % ALIGN, 0);
        assert_eq!(z.data(e).unwrap(), &[1, 2, 3, 4]);
        assert_eq!(z.data(z.find("a/data.pkl").unwrap()).unwrap(), b"hello");
    }

    #[test]
    fn corrupt_data_is_reported_with_offset() {
        let mut w = ZipWriter::new();
        w.add("x", b"abcdef").unwrap();
        let mut bytes = w.finish().unwrap();
        let z = ZipArchive::parse(&bytes).unwrap();
        let at = z.find("x").unwrap().data_start;
        bytes[at] ^= 0xFF;
        let z = ZipArchive::parse(&bytes).unwrap();
        let e = z.data(z.find("x").unwrap()).unwrap_err();
        assert_eq!(e.offset, at as u64);
        assert!(e.reason.contains("CRC-32"), "{e}");
    }

    #[test]
    fn truncated_and_foreign_files_are_refused() {
        assert!(ZipArchive::parse(b"short")
            .unwrap_err()
            .reason
            .contains("too short"));
        let junk = vec![7u8; 100];
        assert!(ZipArchive::parse(&junk)
            .unwrap_err()
            .reason
            .contains("end-of-central-directory"));
        let mut w = ZipWriter::new();
        w.add("x", &[0u8; 100]).unwrap();
        let bytes = w.finish().unwrap();
        // Cut inside the data: the directory is gone.
        assert!(ZipArchive::parse(&bytes[..120]).is_err());
    }
}
