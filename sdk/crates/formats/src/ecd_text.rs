//! Event Camera Dataset text: one `t x y p` line per event, t in seconds.
//!
//! Used by the Event Camera Dataset (Mueggler et al. 2017, `events.txt`) and by rpg_e2vid
//! (same lines after a `W H` first line giving the sensor size). Timestamps become integer
//! nanoseconds through an exact decimal parse ([`crate::decimal`]), never through a float.
//! Blank lines and lines starting with `#` are skipped. Polarity is `0`/`1`, or `-1`/`1`.
//!
//! Streaming: one line buffer, whatever `max` events fit per call; memory does not grow
//! with the file.

use crate::check::EventCheck;
use crate::decimal::seconds_to_ns;
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, SensorSize, StreamInfo, TimeUnit};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Streams events from ECD / rpg_e2vid text. `t` is in nanoseconds.
pub struct EcdTextReader<R: BufRead + Send = BufReader<File>> {
    input: R,
    check: EventCheck,
    info: StreamInfo,
    line: Vec<u8>,
    /// Byte offset of the next unread line.
    offset: u64,
    /// A line read ahead at open time (the first non-header line), not yet parsed.
    held: Option<(Vec<u8>, u64)>,
    done: bool,
}

impl EcdTextReader<BufReader<File>> {
    /// Opens a text file.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::EcdText);
        let file = File::open(path).map_err(|e| ctx.io(e))?;
        Self::from_reader(
            BufReader::with_capacity(1 << 16, file),
            path,
            Format::EcdText,
            opts,
        )
    }
}

impl<R: BufRead + Send> EcdTextReader<R> {
    /// Reads text from `input`; `label` names it in errors (a path, or `archive.zip!member`).
    pub fn from_reader(
        input: R,
        label: &Path,
        format: Format,
        opts: &OpenOptions,
    ) -> Result<Self, FormatError> {
        let ctx = Ctx::new(label, format);
        let check = EventCheck::new(ctx, opts.time_order, TimeUnit::Ns, opts.sensor);
        let info = StreamInfo {
            time_unit: TimeUnit::Ns,
            sensor: opts.sensor,
            n_events: None,
            t_range: None,
        };
        let mut reader = Self {
            input,
            check,
            info,
            line: Vec::new(),
            offset: 0,
            held: None,
            done: false,
        };
        reader.read_optional_size_line(opts.sensor)?;
        Ok(reader)
    }

    /// Reads lines up to the first one with content; a `W H` line sets the sensor size
    /// (unless the caller declared one) and is consumed, any other line is kept for parsing.
    fn read_optional_size_line(&mut self, declared: Option<SensorSize>) -> Result<(), FormatError> {
        while let Some(start) = self.next_line()? {
            let fields: Vec<&[u8]> = fields_of(&self.line).collect();
            if fields.is_empty() || fields[0].starts_with(b"#") {
                continue;
            }
            if fields.len() == 2 {
                let size = parse_u16(fields[0]).zip(parse_u16(fields[1]));
                let Some((w, h)) = size.filter(|(w, h)| *w > 0 && *h > 0) else {
                    return Err(self.check.ctx.corrupt(
                        start,
                        format!(
                            "first line {:?} has two fields but is not a `width height` size line",
                            String::from_utf8_lossy(trim_eol(&self.line))
                        ),
                    ));
                };
                let size = declared.unwrap_or(SensorSize::new(w, h));
                self.info.sensor = Some(size);
                self.check.set_sensor(Some(size));
            } else {
                self.held = Some((std::mem::take(&mut self.line), start));
            }
            return Ok(());
        }
        Ok(())
    }

    /// Reads the next line into `self.line`; returns its start offset, `None` at the end.
    fn next_line(&mut self) -> Result<Option<u64>, FormatError> {
        self.line.clear();
        let start = self.offset;
        let n = self
            .input
            .read_until(b'\n', &mut self.line)
            .map_err(|e| self.map_io(e, start))?;
        if n == 0 {
            return Ok(None);
        }
        self.offset += n as u64;
        Ok(Some(start))
    }

    fn map_io(&self, e: std::io::Error, offset: u64) -> FormatError {
        if e.kind() == std::io::ErrorKind::InvalidData {
            self.check.ctx.corrupt(offset, e.to_string())
        } else {
            self.check.ctx.io(e)
        }
    }

    fn parse_line(
        &mut self,
        line: &[u8],
        start: u64,
        out: &mut EventChunk,
    ) -> Result<(), FormatError> {
        let mut it = Fields { line, pos: 0 };
        let first = match it.next() {
            None => return Ok(()),
            Some(f) if f.starts_with(b"#") => return Ok(()),
            Some(f) => f,
        };
        let (Some(xf), Some(yf), Some(pf), None) = (it.next(), it.next(), it.next(), it.next())
        else {
            return Err(self.bad_line(line, start, "expected 4 fields `t x y p`"));
        };
        let Some(t) = seconds_to_ns(first) else {
            return Err(self.bad_line(line, start, "t is not a decimal number of seconds"));
        };
        let (Some(x), Some(y)) = (parse_u16(xf), parse_u16(yf)) else {
            return Err(self.bad_line(line, start, "x and y must be integers 0..=65535"));
        };
        let p = match pf {
            b"1" | b"+1" => 1,
            b"0" | b"-1" => 0,
            _ => return Err(self.bad_line(line, start, "p must be 0, 1 or -1")),
        };
        self.check.accept(out, t, x, y, p, start)
    }

    fn bad_line(&self, line: &[u8], start: u64, why: &str) -> FormatError {
        let shown: String = String::from_utf8_lossy(trim_eol(line))
            .chars()
            .take(80)
            .collect();
        let incomplete = !line.ends_with(b"\n");
        let why = if incomplete {
            format!("{why} (last line has no newline: truncated?)")
        } else {
            why.to_string()
        };
        self.check
            .ctx
            .corrupt(start, format!("line {shown:?}: {why}"))
    }
}

impl<R: BufRead + Send> EventSource for EcdTextReader<R> {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        if let Some((line, start)) = self.held.take() {
            self.parse_line(&line, start, out)?;
        }
        while !self.done && out.len() < max {
            match self.next_line()? {
                None => self.done = true,
                Some(start) => {
                    let line = std::mem::take(&mut self.line);
                    let r = self.parse_line(&line, start, out);
                    self.line = line;
                    r?;
                }
            }
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!([R: BufRead + Send] EcdTextReader<R>);

/// The label used in errors for a member of an archive.
pub(crate) fn member_label(archive: &Path, member: &str) -> PathBuf {
    PathBuf::from(format!("{}!{member}", archive.display()))
}

/// Whitespace-separated fields of a line, scanned byte by byte (the hot loop of this
/// reader; `split().filter()` was twice as slow).
struct Fields<'a> {
    line: &'a [u8],
    pos: usize,
}

impl<'a> Iterator for Fields<'a> {
    type Item = &'a [u8];
    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let l = self.line;
        let mut i = self.pos;
        while i < l.len() && l[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == l.len() {
            self.pos = i;
            return None;
        }
        let start = i;
        while i < l.len() && !l[i].is_ascii_whitespace() {
            i += 1;
        }
        self.pos = i;
        Some(&l[start..i])
    }
}

fn fields_of(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|c| c.is_ascii_whitespace())
        .filter(|f| !f.is_empty())
}

fn trim_eol(line: &[u8]) -> &[u8] {
    let mut end = line.len();
    while end > 0 && (line[end - 1] == b'\n' || line[end - 1] == b'\r') {
        end -= 1;
    }
    &line[..end]
}

fn parse_u16(f: &[u8]) -> Option<u16> {
    if f.is_empty() || f.len() > 5 {
        return None;
    }
    let mut v: u32 = 0;
    for &c in f {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + u32::from(c - b'0');
    }
    u16::try_from(v).ok()
}
