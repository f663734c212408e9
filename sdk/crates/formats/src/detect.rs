//! Which format a file is: magic bytes first, the extension only to break ties.
//!
//! Why magic first: datasets rename files freely (`.bin`, `.events`), and an extension that
//! lies must not send a bag to the text parser. Text has no magic, so it is recognised by
//! its first line or its `.txt` extension.

use crate::error::Ctx;
use crate::prophesee::header::{PropheseeHeader, RawEncoding};
use crate::FormatError;
use std::fmt;
use std::io::Read;
use std::path::Path;

/// The event formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Format {
    /// Event Camera Dataset / rpg_e2vid text.
    EcdText,
    /// The same text as a member of a `.zip` archive.
    EcdZip,
    /// ROS1 bag v2.0.
    RosBag,
    /// AEDAT 4.0 (iniVation DV).
    Aedat4,
    /// AEDAT 2.0 (jAER).
    Aedat2,
    /// Prophesee RAW, EVT 2.0.
    Evt2,
    /// Prophesee RAW, EVT 3.0.
    Evt3,
    /// Prophesee DAT (CD events).
    Dat,
    /// Parquet with t/x/y/p columns.
    Parquet,
}

impl Format {
    /// A short human name.
    pub const fn name(self) -> &'static str {
        match self {
            Format::EcdText => "ECD text",
            Format::EcdZip => "ECD text in zip",
            Format::RosBag => "ROS1 bag",
            Format::Aedat4 => "AEDAT 4.0",
            Format::Aedat2 => "AEDAT 2.0 (jAER)",
            Format::Evt2 => "Prophesee EVT 2.0",
            Format::Evt3 => "Prophesee EVT 3.0",
            Format::Dat => "Prophesee DAT",
            Format::Parquet => "Parquet",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

const PEEK: usize = 1 << 16;

/// Detects the format of `path` from its first bytes (and its extension for text).
pub fn detect_format(path: &Path) -> Result<Format, FormatError> {
    let ctx = Ctx::new(path, Format::EcdText);
    let mut head = Vec::with_capacity(PEEK);
    std::fs::File::open(path)
        .and_then(|f| f.take(PEEK as u64).read_to_end(&mut head))
        .map_err(|e| ctx.io(e))?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let unknown = |detail: String| FormatError::UnknownFormat {
        path: path.to_path_buf(),
        detail,
    };
    if head.starts_with(b"#ROSBAG V2.0") {
        return Ok(Format::RosBag);
    }
    if head.starts_with(b"#ROSBAG") {
        return Err(Ctx::new(path, Format::RosBag)
            .unsupported("bag versions other than 2.0 (run `rosbag fix` to migrate)"));
    }
    if head.starts_with(b"#!AER-DAT4.0") {
        return Ok(Format::Aedat4);
    }
    if head.starts_with(crate::aedat2::header::MAGIC) {
        return Ok(Format::Aedat2);
    }
    if head.starts_with(b"#!AER-DAT") {
        return Err(Ctx::new(path, Format::Aedat4).unsupported(format!(
            "{} (AEDAT 2.0 and 4.0 are read; convert AEDAT 3.x with dv-processing)",
            String::from_utf8_lossy(&head[..head.len().min(12)])
        )));
    }
    if head.starts_with(b"PAR1") {
        return Ok(Format::Parquet);
    }
    if head.starts_with(b"PK\x03\x04") || head.starts_with(b"PK\x05\x06") {
        return Ok(Format::EcdZip);
    }
    if head.starts_with(b"%") {
        let header = PropheseeHeader::parse(&head, &Ctx::new(path, Format::Evt3))?;
        if header.is_dat() || (ext == "dat" && header.encoding.is_none()) {
            return Ok(Format::Dat);
        }
        return match header.encoding {
            Some(RawEncoding::Evt2) => Ok(Format::Evt2),
            Some(RawEncoding::Evt3) => Ok(Format::Evt3),
            Some(RawEncoding::Other(name)) => Err(Ctx::new(path, Format::Evt3).unsupported(
                format!("Prophesee encoding {name:?} (EVT 2.0 and 3.0 are read)"),
            )),
            None => Err(unknown(
                "a `%` header without `% evt 2.0`/`% evt 3.0`/`% format` line; pass \
                 OpenOptions::format to say which EVT version it is"
                    .into(),
            )),
        };
    }
    if ext == "txt" || looks_like_event_text(&head) {
        return Ok(Format::EcdText);
    }
    let shown: String = head.iter().take(16).map(|b| format!("{b:02x}")).collect();
    Err(unknown(format!(
        "first bytes {shown} match no supported format (ROS bag, AEDAT 2.0/4.0, Prophesee RAW/DAT, \
         Parquet, zip, `t x y p` text)"
    )))
}

/// Whether the first line is `t x y p` or `W H` numbers.
fn looks_like_event_text(head: &[u8]) -> bool {
    let line_end = head.iter().position(|&c| c == b'\n').unwrap_or(head.len());
    let line = &head[..line_end];
    let fields: Vec<&[u8]> = line
        .split(|c| c.is_ascii_whitespace())
        .filter(|f| !f.is_empty())
        .collect();
    (fields.len() == 4 || fields.len() == 2)
        && fields
            .iter()
            .all(|f| f.iter().all(|c| c.is_ascii_digit() || b".-+eE".contains(c)))
}
