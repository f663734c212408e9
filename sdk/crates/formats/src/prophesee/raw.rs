//! Prophesee RAW reader: the `%` header, then EVT 2.0 or EVT 3.0 words.
//!
//! Reads the file in fixed blocks (256 KiB), decodes a block into a queue and hands it out;
//! memory stays bounded whatever the file size. Timestamps are µs from sensor start.

use super::evt2::Evt2Decoder;
use super::evt3::Evt3Decoder;
use super::header::{PropheseeHeader, RawEncoding};
use crate::check::{EventCheck, Pending};
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, StreamInfo, TimeUnit};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

const BLOCK: usize = 1 << 18;

enum Decoder {
    Evt2(Evt2Decoder),
    Evt3(Evt3Decoder),
}

/// Streams CD events from a Prophesee RAW file (EVT 2.0 or 3.0). `t` is in µs.
pub struct RawReader {
    file: File,
    decoder: Decoder,
    check: EventCheck,
    info: StreamInfo,
    header: PropheseeHeader,
    block: Vec<u8>,
    /// File offset of the next unread byte.
    offset: u64,
    pending: Pending,
    eof: bool,
}

impl RawReader {
    /// Opens a RAW file; the header must name EVT 2.0 or 3.0 unless `opts.format` does.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let probe = Ctx::new(path, opts.format.unwrap_or(Format::Evt3));
        let mut file = File::open(path).map_err(|e| probe.io(e))?;
        let mut head = Vec::new();
        (&mut file)
            .take(1 << 16)
            .read_to_end(&mut head)
            .map_err(|e| probe.io(e))?;
        let header = PropheseeHeader::parse(&head, &probe)?;
        let format =
            match (opts.format, &header.encoding) {
                (Some(f @ (Format::Evt2 | Format::Evt3)), _) => f,
                (_, Some(RawEncoding::Evt2)) => Format::Evt2,
                (_, Some(RawEncoding::Evt3)) => Format::Evt3,
                (_, Some(RawEncoding::Other(name))) => {
                    return Err(
                        probe.unsupported(format!("encoding {name:?} (EVT 2.0 and 3.0 are read)"))
                    )
                }
                (_, None) => return Err(probe.corrupt(
                    0,
                    "the header names no encoding (`% evt 2.0`, `% evt 3.0` or `% format EVT3`); \
                     pass OpenOptions::format to say which",
                )),
            };
        let ctx = Ctx::new(path, format);
        file.seek(SeekFrom::Start(header.len))
            .map_err(|e| ctx.io(e))?;
        let sensor = opts.sensor.or(header.sensor);
        let decoder = match format {
            Format::Evt2 => Decoder::Evt2(Evt2Decoder::default()),
            _ => Decoder::Evt3(Evt3Decoder::default()),
        };
        Ok(Self {
            file,
            decoder,
            check: EventCheck::new(ctx, opts.time_order, TimeUnit::Us, sensor),
            info: StreamInfo {
                time_unit: TimeUnit::Us,
                sensor,
                n_events: None,
                t_range: None,
            },
            offset: header.len,
            header,
            block: vec![0; BLOCK],
            pending: Pending::default(),
            eof: false,
        })
    }

    /// The parsed `%` header.
    pub fn header(&self) -> &PropheseeHeader {
        &self.header
    }

    /// Reads and decodes the next block into the queue.
    fn fill(&mut self) -> Result<(), FormatError> {
        let mut n = 0;
        while n < BLOCK {
            match self.file.read(&mut self.block[n..]) {
                Ok(0) => break,
                Ok(k) => n += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.check.ctx.io(e)),
            }
        }
        if n < BLOCK {
            self.eof = true;
        }
        let word = if matches!(self.decoder, Decoder::Evt2(_)) {
            4
        } else {
            2
        };
        let whole = n - n % word;
        if whole < n {
            return Err(self.check.ctx.truncated(
                self.offset + whole as u64,
                format!(
                    "a {}-byte event word ({} of {word} bytes present)",
                    word,
                    n - whole
                ),
            ));
        }
        self.pending.reset();
        let bytes = &self.block[..n];
        match &mut self.decoder {
            Decoder::Evt2(d) => {
                d.decode(bytes, self.offset, &mut self.check, &mut self.pending.buf)?
            }
            Decoder::Evt3(d) => d.decode(
                bytes,
                self.offset,
                1,
                false,
                &mut self.check,
                &mut self.pending.buf,
            )?,
        }
        self.offset += n as u64;
        Ok(())
    }
}

impl EventSource for RawReader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        while out.len() < max {
            if self.pending.remaining() == 0 {
                if self.eof {
                    break;
                }
                self.fill()?;
            }
            self.pending.drain_into(out, max);
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!(RawReader);
