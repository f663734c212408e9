//! The `#` text header of an AEDAT 2.0 file and the chip it names.
//!
//! jAER writes `#!AER-DAT2.0`, then comment lines (`# This is a raw AE data file ...`,
//! `# AEChip: eu.seebetter.ini.chips.davis.Davis346red`, often the whole bias preferences
//! as XML, tens of KiB), each ending in `\r\n`; newer writers end with `#!END-HEADER`.
//!
//! Why the header is not simply "every line starting with `#`": without `#!END-HEADER`
//! the first record may itself start with the byte `#` (0x23) — for a DAVIS346 that is any
//! DVS event at raw y 140–143 — and jAER-style readers then swallow data as a comment.
//! A header line here must also be text: a `#` line holding a NUL or other control byte is
//! the first record, not a comment (a DAVIS DVS address word always has a zero low byte).

use super::address::Aedat2Layout;
use crate::error::Ctx;
use crate::FormatError;
use eventlab_core::SensorSize;
use std::io::{BufRead, Read, Seek, SeekFrom};

/// The magic first line.
pub(crate) const MAGIC: &[u8] = b"#!AER-DAT2.0";
/// Longest header line accepted.
const MAX_LINE: u64 = 1 << 20;
/// Longest header accepted.
const MAX_HEADER: u64 = 64 << 20;

/// What an AEDAT 2.0 header says.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Aedat2Header {
    /// Bytes of header; the first record starts here.
    pub len: u64,
    /// Number of header lines, the magic line included.
    pub lines: u64,
    /// The `# AEChip:` value (a jAER Java class name), if the header has one.
    pub chip_class: Option<String>,
    /// Whether the header ended with an explicit `#!END-HEADER` line.
    pub explicit_end: bool,
}

/// A chip class jAER records with, as eventlab knows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KnownChip {
    /// Address-word layout.
    pub layout: Aedat2Layout,
    /// Pixel array size.
    pub sensor: SensorSize,
}

/// The chip classes this reader knows, by the simple class name's (lower-case) prefix.
const KNOWN_CHIPS: [(&str, Aedat2Layout, SensorSize); 3] = [
    // Davis346red, Davis346B, Davis346blue, Davis346cBSI, Davis346mini, ...Color.
    ("davis346", Aedat2Layout::Davis, SensorSize::new(346, 260)),
    // DAVIS240A, DAVIS240B, DAVIS240C.
    ("davis240", Aedat2Layout::Davis, SensorSize::new(240, 180)),
    // ch.unizh.ini.jaer.chip.retina.DVS128.
    ("dvs128", Aedat2Layout::Dvs128, SensorSize::new(128, 128)),
];

/// The class names [`known_chip`] recognises, for error messages.
pub(crate) const KNOWN_CHIP_NAMES: &str = "Davis346* (346x260), DAVIS240* (240x180), DVS128";

/// The layout and size of the jAER chip class `class` (e.g.
/// `eu.seebetter.ini.chips.davis.Davis346red`), if known.
pub fn known_chip(class: &str) -> Option<KnownChip> {
    let simple = class
        .rsplit('.')
        .next()
        .unwrap_or(class)
        .to_ascii_lowercase();
    KNOWN_CHIPS
        .iter()
        .find(|(prefix, _, _)| simple.starts_with(prefix))
        .map(|&(_, layout, sensor)| KnownChip { layout, sensor })
}

/// Whether a header line (without its line end) is text.
fn is_text(line: &[u8]) -> bool {
    line.iter().all(|&c| c == b'\t' || (c >= 0x20 && c != 0x7F))
}

/// Reads the header at the start of `input`, leaving it positioned at the first record.
pub(crate) fn read_header<R: BufRead + Seek>(
    input: &mut R,
    ctx: &Ctx,
) -> Result<Aedat2Header, FormatError> {
    let mut h = Aedat2Header::default();
    let mut line = Vec::new();
    loop {
        let at = h.len;
        let next = input.fill_buf().map_err(|e| ctx.io(e))?;
        if next.first() != Some(&b'#') {
            if h.lines == 0 {
                let shown = String::from_utf8_lossy(&next[..next.len().min(12)]).into_owned();
                return Err(ctx.corrupt(
                    0,
                    format!("expected the magic line `#!AER-DAT2.0`, found {shown:?}"),
                ));
            }
            break;
        }
        line.clear();
        input
            .by_ref()
            .take(MAX_LINE)
            .read_until(b'\n', &mut line)
            .map_err(|e| ctx.io(e))?;
        let ended = line.last() == Some(&b'\n');
        let mut text = &line[..line.len() - usize::from(ended)];
        if text.last() == Some(&b'\r') {
            text = &text[..text.len() - 1];
        }
        if h.lines == 0 {
            let magic = text.trim_ascii_end();
            if magic != MAGIC {
                let shown = String::from_utf8_lossy(&magic[..magic.len().min(40)]).into_owned();
                return Err(if magic.starts_with(b"#!AER-DAT") {
                    ctx.unsupported(format!(
                        "{shown:?} (this reader decodes AEDAT 2.0; AEDAT 4.0 has its own reader)"
                    ))
                } else {
                    ctx.corrupt(
                        0,
                        format!("expected the magic line `#!AER-DAT2.0`, found {shown:?}"),
                    )
                });
            }
            if !ended {
                return Err(ctx.truncated(0, "the header (no line end after the magic)"));
            }
        } else if !is_text(text) {
            // The first record happens to start with `#`: rewind to it.
            input.seek(SeekFrom::Start(at)).map_err(|e| ctx.io(e))?;
            break;
        } else if !ended {
            if line.len() as u64 >= MAX_LINE {
                return Err(ctx.corrupt(at, "a header line longer than 1 MiB"));
            }
            return Err(ctx.truncated(at, "a header line (no line end)"));
        }
        h.lines += 1;
        h.len += line.len() as u64;
        if h.len > MAX_HEADER {
            return Err(ctx.corrupt(0, "the `#` header is longer than 64 MiB"));
        }
        if text.starts_with(b"#!END-HEADER") {
            h.explicit_end = true;
            break;
        }
        let comment = String::from_utf8_lossy(&text[1..]);
        if let Some(chip) = comment.trim().strip_prefix("AEChip:") {
            h.chip_class = Some(chip.trim().to_string());
        }
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Format;
    use std::io::Cursor;
    use std::path::Path;

    fn parse(bytes: &[u8]) -> Result<(Aedat2Header, u64), FormatError> {
        let mut c = Cursor::new(bytes.to_vec());
        let h = read_header(&mut c, &Ctx::new(Path::new("x.aedat"), Format::Aedat2))?;
        Ok((h, c.position()))
    }

    #[test]
    fn chip_line_and_end() {
        let text = b"#!AER-DAT2.0\r\n# This is a raw AE data file\r\n# AEChip: eu.seebetter.ini.chips.davis.Davis346red\r\n";
        let mut bytes = text.to_vec();
        bytes.extend_from_slice(&[0, 1, 2, 3, 0, 0, 0, 9]);
        let (h, pos) = parse(&bytes).unwrap();
        assert_eq!(h.len, text.len() as u64);
        assert_eq!(pos, h.len);
        assert_eq!(h.lines, 3);
        assert_eq!(
            h.chip_class.as_deref(),
            Some("eu.seebetter.ini.chips.davis.Davis346red")
        );
        assert_eq!(
            known_chip("eu.seebetter.ini.chips.davis.Davis346red").map(|k| k.sensor),
            Some(SensorSize::new(346, 260))
        );
        assert_eq!(
            known_chip("ch.unizh.ini.jaer.chip.retina.DVS128").map(|k| k.layout),
            Some(Aedat2Layout::Dvs128)
        );
        assert_eq!(
            known_chip("ch.unizh.ini.jaer.chip.cochlea.CochleaAMS1c"),
            None
        );
    }

    #[test]
    fn a_record_starting_with_hash_is_data() {
        // A DAVIS346 word for raw y=141 starts with 0x23 = '#', and its low byte is 0.
        let head = b"#!AER-DAT2.0\r\n# AEChip: Davis346B\r\n";
        let mut bytes = head.to_vec();
        bytes.extend_from_slice(&[0x23, 0x41, 0x20, 0x00, 0, 0, 0, 5]);
        bytes.extend_from_slice(b"\n\0\0\0\0\0\0\0");
        let (h, pos) = parse(&bytes).unwrap();
        assert_eq!((h.len, pos), (head.len() as u64, head.len() as u64));
        // With an explicit end line, nothing after it is read as header.
        let head = b"#!AER-DAT2.0\n#!END-HEADER\n";
        let mut bytes = head.to_vec();
        bytes.extend_from_slice(b"# looks like text\n");
        let (h, _) = parse(&bytes).unwrap();
        assert!(h.explicit_end);
        assert_eq!(h.len, head.len() as u64);
    }
}
