//! Prophesee DAT reader (`_td.dat`, `_cd.dat`): `%` header, two bytes (event type, event
//! size), then 8-byte little-endian records: u32 t (µs), u32 w with x = w & 0x3FFF,
//! y = (w >> 14) & 0x3FFF, p = w >> 28 (UPSTREAM D6).
//!
//! The 32-bit µs clock wraps after 71.6 minutes: a drop by more than half its range starts
//! a new epoch; smaller drops are real backwards steps and go through the time-order policy.

use super::header::PropheseeHeader;
use crate::check::EventCheck;
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, StreamInfo, TimeUnit};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::Path;

const RECORD: usize = 8;
const WRAP: i64 = 1 << 32;
/// Event types holding CD events: 0x00 (Event2D / TD) and 0x0C (EventCD).
const CD_TYPES: [u8; 2] = [0x00, 0x0C];

/// Streams CD events from a Prophesee DAT file. `t` is in µs.
pub struct DatReader {
    input: BufReader<File>,
    check: EventCheck,
    info: StreamInfo,
    header: PropheseeHeader,
    offset: u64,
    epoch: i64,
    last_raw: Option<i64>,
    done: bool,
}

impl DatReader {
    /// Opens a DAT file.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::Dat);
        let mut file = File::open(path).map_err(|e| ctx.io(e))?;
        let mut head = Vec::new();
        (&mut file)
            .take(1 << 16)
            .read_to_end(&mut head)
            .map_err(|e| ctx.io(e))?;
        if !head.starts_with(b"%") {
            return Err(ctx.corrupt(
                0,
                "a DAT file starts with a `%` text header; this one does not",
            ));
        }
        let header = PropheseeHeader::parse(&head, &ctx)?;
        let at = header.len as usize;
        let Some(&[kind, size]) = head.get(at..at + 2) else {
            return Err(ctx.truncated(header.len, "the event type/size bytes after the header"));
        };
        if !CD_TYPES.contains(&kind) {
            return Err(ctx.unsupported(format!(
                "event type {kind:#04x} at byte offset {at} (only CD events, types 0x00 and 0x0c, are read)"
            )));
        }
        if usize::from(size) != RECORD {
            return Err(ctx.corrupt(
                header.len + 1,
                format!("event size {size}, expected 8 for CD events"),
            ));
        }
        let start = header.len + 2;
        file.seek(SeekFrom::Start(start)).map_err(|e| ctx.io(e))?;
        let sensor = opts.sensor.or(header.sensor);
        Ok(Self {
            input: BufReader::with_capacity(1 << 18, file),
            check: EventCheck::new(ctx, opts.time_order, TimeUnit::Us, sensor),
            info: StreamInfo {
                time_unit: TimeUnit::Us,
                sensor,
                n_events: None,
                t_range: None,
            },
            header,
            offset: start,
            epoch: 0,
            last_raw: None,
            done: false,
        })
    }

    /// The parsed `%` header.
    pub fn header(&self) -> &PropheseeHeader {
        &self.header
    }
}

impl EventSource for DatReader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        let mut rec = [0u8; RECORD];
        while !self.done && out.len() < max {
            let mut got = 0;
            while got < RECORD {
                match self.input.read(&mut rec[got..]) {
                    Ok(0) => break,
                    Ok(k) => got += k,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(self.check.ctx.io(e)),
                }
            }
            if got == 0 {
                self.done = true;
                break;
            }
            if got < RECORD {
                return Err(self.check.ctx.truncated(
                    self.offset,
                    format!("an 8-byte CD record ({got} bytes present)"),
                ));
            }
            let raw_t = i64::from(u32::from_le_bytes([rec[0], rec[1], rec[2], rec[3]]));
            let w = u32::from_le_bytes([rec[4], rec[5], rec[6], rec[7]]);
            if let Some(prev) = self.last_raw {
                if raw_t + WRAP / 2 < prev {
                    self.epoch += WRAP;
                }
            }
            self.last_raw = Some(raw_t);
            let x = (w & 0x3FFF) as u16;
            let y = ((w >> 14) & 0x3FFF) as u16;
            let p = (w >> 28) as u8;
            if p > 1 {
                return Err(self
                    .check
                    .ctx
                    .corrupt(self.offset, format!("polarity {p}, expected 0 or 1")));
            }
            self.check
                .accept(out, self.epoch + raw_t, x, y, p, self.offset)?;
            self.offset += RECORD as u64;
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!(DatReader);
