//! The `%` text header shared by Prophesee RAW and DAT files.
//!
//! Lines start with `%` up to the first line that does not (or up to `% end`). The sensor
//! size comes from `% geometry WxH`, `% format EVT3;height=H;width=W`, or DAT's
//! `% Width`/`% Height`; older Gen3 files give none, and their plugin name is the only
//! clue (UPSTREAM D6: gen3 ⇒ 640x480, gen4.1/IMX636 ⇒ 1280x720; faery gets gen3 wrong).

use crate::error::Ctx;
use crate::FormatError;
use eventlab_core::SensorSize;

/// The event encoding named by a RAW header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RawEncoding {
    /// EVT 2.0.
    Evt2,
    /// EVT 3.0.
    Evt3,
    /// Anything else (EVT 2.1, EVT 4, ...), by name.
    Other(String),
}

/// What a `%` header says.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PropheseeHeader {
    /// Bytes of header; binary data starts here.
    pub len: u64,
    /// The encoding, for RAW files.
    pub encoding: Option<RawEncoding>,
    /// The sensor size, from geometry keys or the plugin name.
    pub sensor: Option<SensorSize>,
    /// `% plugin_name`, if present.
    pub plugin: Option<String>,
    /// Whether this is a DAT header (`% Data file containing ...` or `% Version`).
    pub dat_marker: bool,
}

impl PropheseeHeader {
    /// Whether the header is a DAT header.
    pub fn is_dat(&self) -> bool {
        self.dat_marker
    }

    /// Parses the header at the start of `head` (the first bytes of the file).
    pub(crate) fn parse(head: &[u8], ctx: &Ctx) -> Result<Self, FormatError> {
        let mut h = PropheseeHeader::default();
        let mut pos = 0usize;
        let (mut geometry, mut format_size, mut dat_w, mut dat_h) = (None, None, None, None);
        while pos < head.len() && head[pos] == b'%' {
            let Some(rel_end) = head[pos..].iter().position(|&c| c == b'\n') else {
                return Err(ctx.truncated(pos as u64, "a `%` header line (no newline)"));
            };
            let line_bytes = &head[pos + 1..pos + rel_end];
            pos += rel_end + 1;
            let line = String::from_utf8_lossy(line_bytes);
            let line = line.trim();
            let (key, value) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
            let value = value.trim();
            match key {
                "end" => break,
                "evt" => {
                    h.encoding = Some(match value {
                        "2.0" => RawEncoding::Evt2,
                        "3.0" => RawEncoding::Evt3,
                        other => RawEncoding::Other(format!("evt {other}")),
                    })
                }
                "format" => {
                    let mut parts = value.split(';');
                    let name = parts.next().unwrap_or("").trim();
                    h.encoding = Some(match name {
                        "EVT2" => RawEncoding::Evt2,
                        "EVT3" => RawEncoding::Evt3,
                        other => RawEncoding::Other(other.to_string()),
                    });
                    let (mut w, mut hh) = (None, None);
                    for kv in parts {
                        match kv.split_once('=') {
                            Some(("width", v)) => w = v.trim().parse::<u16>().ok(),
                            Some(("height", v)) => hh = v.trim().parse::<u16>().ok(),
                            _ => {}
                        }
                    }
                    format_size = w.zip(hh).map(|(w, hh)| SensorSize::new(w, hh));
                }
                "geometry" => {
                    geometry = value.split_once('x').and_then(|(w, hh)| {
                        Some(SensorSize::new(
                            w.trim().parse().ok()?,
                            hh.trim().parse().ok()?,
                        ))
                    });
                    if geometry.is_none() {
                        return Err(ctx.corrupt(
                            (pos - rel_end - 1) as u64,
                            format!("`% geometry {value}` is not WIDTHxHEIGHT"),
                        ));
                    }
                }
                "plugin_name" => h.plugin = Some(value.to_string()),
                "Width" => dat_w = value.parse::<u16>().ok(),
                "Height" => dat_h = value.parse::<u16>().ok(),
                "Data" | "Version" => h.dat_marker = true,
                _ => {}
            }
        }
        if pos >= head.len() && head.len() >= (1 << 16) {
            return Err(ctx.corrupt(0, "the `%` header is longer than 64 KiB"));
        }
        h.len = pos as u64;
        let from_plugin = h.plugin.as_deref().and_then(sensor_of_plugin);
        h.sensor = geometry
            .or(format_size)
            .or(dat_w.zip(dat_h).map(|(w, hh)| SensorSize::new(w, hh)))
            .or(from_plugin);
        Ok(h)
    }
}

/// The sensor size implied by a HAL plugin name, for headers without geometry.
fn sensor_of_plugin(plugin: &str) -> Option<SensorSize> {
    let p = plugin.to_ascii_lowercase();
    if p.contains("gen41") || p.contains("imx636") || p.contains("gen4") {
        Some(SensorSize::new(1280, 720))
    } else if p.contains("genx320") {
        Some(SensorSize::new(320, 320))
    } else if p.contains("gen3") {
        Some(SensorSize::new(640, 480))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Format;
    use std::path::Path;

    fn parse(text: &[u8]) -> PropheseeHeader {
        PropheseeHeader::parse(text, &Ctx::new(Path::new("x.raw"), Format::Evt3)).unwrap()
    }

    #[test]
    fn geometry_sources_in_priority_order() {
        let h =
            parse(b"% evt 3.0\n% geometry 1280x720\n% plugin_name hal_plugin_gen3_fx3\n\x00\x01");
        assert_eq!(h.encoding, Some(RawEncoding::Evt3));
        assert_eq!(h.sensor, Some(SensorSize::new(1280, 720)));
        assert_eq!(h.len, 64);
        let h = parse(b"% format EVT3;height=720;width=1280\n% end\n%\x00");
        assert_eq!(h.sensor, Some(SensorSize::new(1280, 720)));
        assert_eq!(
            h.len, 42,
            "`% end` stops the header even if data starts with '%'"
        );
        let h = parse(b"% evt 2.0\n% plugin_name hal_plugin_gen3_fx3\n\x01");
        assert_eq!(
            (h.encoding, h.sensor),
            (Some(RawEncoding::Evt2), Some(SensorSize::new(640, 480)))
        );
        let h = parse(b"% Data file containing N9Chronocam7Event2dE events.\n% Version 2\n% Height 720\n% Width 1280\n\x00\x08");
        assert!(h.is_dat());
        assert_eq!(h.sensor, Some(SensorSize::new(1280, 720)));
    }

    #[test]
    fn bad_geometry_is_an_error() {
        let e = PropheseeHeader::parse(
            b"% geometry big\n",
            &Ctx::new(Path::new("x.raw"), Format::Evt3),
        );
        assert!(e.unwrap_err().to_string().contains("geometry"));
    }
}
