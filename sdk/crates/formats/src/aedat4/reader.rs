//! AEDAT 4.0 reader (iniVation DV): `#!AER-DAT4.0\r\n`, an i32 length and the IOHeader
//! flatbuffer (compression, dataTablePosition, infoNode XML), then packets of
//! `i32 stream id, i32 size, compressed body` up to the data table (UPSTREAM D6).
//!
//! Only packets of the first `EVTS` stream are decompressed (LZ4 frame or zstd frame) and
//! decoded; frames, IMU and triggers are skipped by their size without decompression. A
//! decompressed body is a size-prefixed flatbuffer whose root table's field 0 is a vector
//! of 16-byte events: i64 t (µs, absolute), i16 x, i16 y, bool on, 3 bytes padding.

use super::flatbuf::{u32_at, Table};
use super::xml::{parse_streams, StreamDescription};
use crate::check::{EventCheck, Pending};
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, SensorSize, StreamInfo, TimeUnit};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

const MAGIC: &[u8] = b"#!AER-DAT4.0\r\n";
/// Largest packet accepted (compressed or not); DV writes packets of a few MiB at most.
const MAX_PACKET: usize = 1 << 28;
const EVENT_SIZE: usize = 16;

/// Packet compression (IOHeader field 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aedat4Compression {
    /// Stored as is.
    None,
    /// LZ4 frame (LZ4 and LZ4_HIGH).
    Lz4,
    /// zstd frame (ZSTD and ZSTD_HIGH).
    Zstd,
}

/// Streams the events of an AEDAT 4.0 file. `t` is in µs (absolute, as DV records it).
pub struct Aedat4Reader {
    input: BufReader<File>,
    check: EventCheck,
    info: StreamInfo,
    compression: Aedat4Compression,
    streams: BTreeMap<i32, StreamDescription>,
    event_stream: i32,
    offset: u64,
    /// Packets end here (the data table, or the end of the file).
    end: u64,
    packed: Vec<u8>,
    body: Vec<u8>,
    pending: Pending,
    done: bool,
}

impl Aedat4Reader {
    /// Opens an AEDAT 4.0 file.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::Aedat4);
        let file = File::open(path).map_err(|e| ctx.io(e))?;
        let file_len = file.metadata().map_err(|e| ctx.io(e))?.len();
        let mut input = BufReader::with_capacity(1 << 18, file);
        let mut magic = [0u8; 14];
        input
            .read_exact(&mut magic)
            .map_err(|e| ctx.read_err(e, 0, "the AEDAT magic"))?;
        if magic != MAGIC {
            return Err(ctx.corrupt(
                0,
                format!(
                    "expected magic `#!AER-DAT4.0\\r\\n`, found {:?}",
                    String::from_utf8_lossy(&magic)
                ),
            ));
        }
        let mut len = [0u8; 4];
        input
            .read_exact(&mut len)
            .map_err(|e| ctx.read_err(e, 14, "the IOHeader length"))?;
        let header_len = i32::from_le_bytes(len);
        if header_len <= 0
            || header_len as u64 > file_len.saturating_sub(18)
            || header_len as usize > MAX_PACKET
        {
            return Err(
                if header_len > 0 && header_len as u64 > file_len.saturating_sub(18) {
                    ctx.truncated(18, format!("the {header_len}-byte IOHeader"))
                } else {
                    ctx.corrupt(14, format!("IOHeader length {header_len} is not plausible"))
                },
            );
        }
        let mut header = vec![0u8; header_len as usize];
        input
            .read_exact(&mut header)
            .map_err(|e| ctx.read_err(e, 18, "the IOHeader"))?;
        let fb =
            |(at, why): (usize, String)| ctx.corrupt(18 + at as u64, format!("IOHeader: {why}"));
        let root = Table::root(&header).map_err(fb)?;
        let compression = match root.i32(0, 0).map_err(fb)? {
            0 => Aedat4Compression::None,
            1 | 2 => Aedat4Compression::Lz4,
            3 | 4 => Aedat4Compression::Zstd,
            other => return Err(ctx.unsupported(format!("IOHeader compression code {other}"))),
        };
        let table_pos = root.i64(1, -1).map_err(fb)?;
        let xml = root.string(2).map_err(fb)?.unwrap_or("");
        let streams = parse_streams(xml);
        let packets_start = 18 + header_len as u64;
        let end = if table_pos > packets_start as i64 && (table_pos as u64) <= file_len {
            table_pos as u64
        } else {
            file_len
        };
        let Some(events) = streams.values().find(|s| s.type_identifier == "EVTS") else {
            let kinds: Vec<String> = streams
                .values()
                .map(|s| format!("{}:{}", s.id, s.type_identifier))
                .collect();
            return Err(ctx.unsupported(format!(
                "a file without an event (EVTS) stream; its streams are [{}]",
                kinds.join(", ")
            )));
        };
        let event_stream = events.id;
        let file_sensor = events
            .size_x
            .zip(events.size_y)
            .map(|(w, h)| SensorSize::new(w, h));
        let sensor = opts.sensor.or(file_sensor);
        Ok(Self {
            input,
            check: EventCheck::new(ctx, opts.time_order, TimeUnit::Us, sensor),
            info: StreamInfo {
                time_unit: TimeUnit::Us,
                sensor,
                n_events: None,
                t_range: None,
            },
            compression,
            streams,
            event_stream,
            offset: packets_start,
            end,
            packed: Vec::new(),
            body: Vec::new(),
            pending: Pending::default(),
            done: false,
        })
    }

    /// The streams the info node describes, by id.
    pub fn streams(&self) -> &BTreeMap<i32, StreamDescription> {
        &self.streams
    }
    /// The packet compression.
    pub fn compression(&self) -> Aedat4Compression {
        self.compression
    }

    /// Reads packets until one of the event stream is decoded; `false` at the end.
    fn next_packet(&mut self) -> Result<bool, FormatError> {
        while self.offset < self.end {
            let at = self.offset;
            if self.end - at < 8 {
                return Err(self.check.ctx.truncated(at, "a packet header"));
            }
            let mut head = [0u8; 8];
            self.input
                .read_exact(&mut head)
                .map_err(|e| self.check.ctx.read_err(e, at, "a packet header"))?;
            let stream = i32::from_le_bytes([head[0], head[1], head[2], head[3]]);
            let size = i32::from_le_bytes([head[4], head[5], head[6], head[7]]);
            if size < 0 || size as usize > MAX_PACKET {
                return Err(self
                    .check
                    .ctx
                    .corrupt(at, format!("packet size {size} is not plausible")));
            }
            if !self.streams.contains_key(&stream) {
                return Err(self.check.ctx.corrupt(
                    at,
                    format!("packet of stream {stream}, which the info node does not describe"),
                ));
            }
            let body_at = at + 8;
            let next = body_at + size as u64;
            if next > self.end {
                return Err(self
                    .check
                    .ctx
                    .truncated(at, format!("a {size}-byte packet of stream {stream}")));
            }
            self.offset = next;
            if stream != self.event_stream {
                self.check.stats.skipped_records += 1;
                self.input
                    .seek_relative(i64::from(size))
                    .map_err(|e| self.check.ctx.io(e))?;
                continue;
            }
            self.packed.resize(size as usize, 0);
            self.input
                .read_exact(&mut self.packed)
                .map_err(|e| self.check.ctx.read_err(e, at, "an event packet"))?;
            self.decompress(at)?;
            self.decode_events(at)?;
            return Ok(true);
        }
        Ok(false)
    }

    fn decompress(&mut self, at: u64) -> Result<(), FormatError> {
        self.body.clear();
        let limit = MAX_PACKET as u64;
        let result = match self.compression {
            Aedat4Compression::None => {
                std::mem::swap(&mut self.body, &mut self.packed);
                Ok(())
            }
            Aedat4Compression::Lz4 => lz4_flex::frame::FrameDecoder::new(&self.packed[..])
                .take(limit)
                .read_to_end(&mut self.body)
                .map(|_| ()),
            Aedat4Compression::Zstd => {
                match ruzstd::decoding::StreamingDecoder::new(&self.packed[..]) {
                    Ok(d) => d.take(limit).read_to_end(&mut self.body).map(|_| ()),
                    Err(e) => Err(std::io::Error::other(e.to_string())),
                }
            }
        };
        result.map_err(|e| {
            self.check.ctx.corrupt(
                at,
                format!(
                    "event packet does not decompress ({:?}): {e}",
                    self.compression
                ),
            )
        })
    }

    fn decode_events(&mut self, at: u64) -> Result<(), FormatError> {
        let ctx = &self.check.ctx;
        let fb = |(p, why): (usize, String)| {
            ctx.corrupt(
                at,
                format!("event packet, byte {p} of its decompressed flatbuffer: {why}"),
            )
        };
        let body = &self.body;
        let size = u32_at(body, 0).map_err(fb)? as usize;
        if size + 4 != body.len() {
            return Err(fb((
                0,
                format!("size prefix {size} but {} bytes follow", body.len() - 4),
            )));
        }
        let buf = &body[4..];
        let root = Table::root(buf).map_err(fb)?;
        self.pending.reset();
        let Some((first, n)) = root.vector(0, EVENT_SIZE).map_err(fb)? else {
            return Ok(());
        };
        let events = &buf[first..first + n * EVENT_SIZE];
        for (i, e) in events.chunks_exact(EVENT_SIZE).enumerate() {
            let t = i64::from_le_bytes([e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7]]);
            let x = i16::from_le_bytes([e[8], e[9]]);
            let y = i16::from_le_bytes([e[10], e[11]]);
            if x < 0 || y < 0 || e[12] > 1 {
                let p = 4 + first + i * EVENT_SIZE;
                return Err(self.check.ctx.corrupt(
                    at,
                    format!("event packet, byte {p} of its decompressed flatbuffer: event ({x}, {y}, on={}) is invalid", e[12]),
                ));
            }
            self.check
                .accept(&mut self.pending.buf, t, x as u16, y as u16, e[12], at)?;
        }
        Ok(())
    }
}

impl EventSource for Aedat4Reader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        while out.len() < max {
            if self.pending.remaining() == 0 && (self.done || !self.next_packet()?) {
                self.done = true;
                break;
            }
            self.pending.drain_into(out, max);
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!(Aedat4Reader);
