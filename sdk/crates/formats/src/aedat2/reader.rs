//! AEDAT 2.0 reader: header, then 8-byte big-endian records `i32 address, i32 t (µs)`.
//!
//! Records are read in blocks of 64 KiB, so memory stays bounded whatever the file size.
//! DAVIS APS/IMU sample words and external-input (special) events are skipped and counted
//! ([`Aedat2Reader::skipped_aps_imu`], [`Aedat2Reader::skipped_special`], and
//! [`crate::DecodeStats::skipped_records`] for both).
//!
//! Time: the stamp is a 32-bit µs counter, and writers wrap it in one of two ways:
//! - jAER keeps a Java `int`: it passes 2^31−1, continues at −2^31 (after 35.8 min) and,
//!   after 71.6 min, passes −1 back to 0. Read as unsigned, the first step is continuous and
//!   only the second is a wrap: a drop of more than 2^31 from the previous stamp adds 2^32.
//! - libcaer-style writers keep 31 bits: 2^31−1 is followed by 0. A drop from the last
//!   2^26 µs (67 s) below 2^31 to the first 2^26 µs adds 2^31.
//!
//! Both are counted in [`Aedat2Reader::wraps`]. Any other drop is a genuine backwards step
//! (a jAER timestamp reset, a glitch) and goes through the time-order policy like every
//! other reader's. The result is µs on the camera's clock since its last timestamp reset —
//! NOT wall-clock or ROS time. Only DVS events drive the unwrapping: APS/IMU words do not
//! carry the same guarantees and could otherwise fake a wrap.
//!
//! Pixels: see [`super::address`]; eventlab image coordinates (top-left origin). A raw
//! pixel outside the sensor is reported as [`FormatError::OutsideSensor`] with its RAW
//! (jAER) coordinates, since its mirrored position does not exist.

use super::address::{to_image, Address, Aedat2Layout};
use super::header::{known_chip, read_header, Aedat2Header, KNOWN_CHIP_NAMES};
use crate::check::EventCheck;
use crate::error::Ctx;
use crate::{Format, FormatError, OpenOptions};
use eventlab_core::{EventChunk, EventSource, SensorSize, StreamInfo, TimeUnit};
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

const RECORD: usize = 8;
const BLOCK: usize = RECORD * 8192;
/// A 32-bit counter's range (jAER's signed int read as unsigned).
const WRAP_32: i64 = 1 << 32;
/// A 31-bit counter's range (libcaer-style writers).
const WRAP_31: i64 = 1 << 31;
/// How close to the ends of the 31-bit range two stamps must be to read as its wrap.
const WRAP_31_WINDOW: i64 = 1 << 26;

/// Streams the DVS events of a jAER AEDAT 2.0 file. `t` is in µs on the camera clock.
pub struct Aedat2Reader {
    input: File,
    check: EventCheck,
    info: StreamInfo,
    header: Aedat2Header,
    layout: Aedat2Layout,
    sensor: SensorSize,
    /// File offset of `block[0]`.
    block_offset: u64,
    block: Vec<u8>,
    /// Valid bytes in `block`.
    filled: usize,
    /// Next record in `block`.
    pos: usize,
    eof: bool,
    epoch: i64,
    last_raw: Option<i64>,
    wraps: u64,
    aps_imu: u64,
    special: u64,
}

impl Aedat2Reader {
    /// Opens an AEDAT 2.0 file.
    ///
    /// The address layout and sensor come from the header's `# AEChip:` line. A file whose
    /// header names no chip, or a chip this reader does not know, is refused unless
    /// [`OpenOptions::aedat2_layout`] says how to decode it (and [`OpenOptions::sensor`]
    /// its size, for DAVIS layouts). [`OpenOptions::sensor`] also replaces a known chip's
    /// size; a layout that contradicts the chip the header names is an error.
    pub fn open(path: &Path, opts: &OpenOptions) -> Result<Self, FormatError> {
        let ctx = Ctx::new(path, Format::Aedat2);
        let file = File::open(path).map_err(|e| ctx.io(e))?;
        let mut buffered = BufReader::with_capacity(1 << 16, file);
        let header = read_header(&mut buffered, &ctx)?;
        let known = header.chip_class.as_deref().and_then(known_chip);
        let layout = match (opts.aedat2_layout, known) {
            (Some(asked), Some(k)) if asked != k.layout => {
                return Err(FormatError::InvalidArgument {
                    path: path.to_path_buf(),
                    problem: format!(
                        "the header names AEChip {} ({} address layout), but the {asked} layout \
                         was asked for",
                        header.chip_class.as_deref().unwrap_or_default(),
                        k.layout
                    ),
                })
            }
            (Some(asked), _) => asked,
            (None, Some(k)) => k.layout,
            (None, None) => {
                let what = match &header.chip_class {
                    Some(c) => format!("the unknown AEChip `{c}` (known: {KNOWN_CHIP_NAMES})"),
                    None => "a file whose header names no chip (no `# AEChip:` line; the \
                             address layout depends on it)"
                        .to_string(),
                };
                return Err(ctx.unsupported(format!(
                    "decoding {what} without OpenOptions::aedat2_layout (and \
                     OpenOptions::sensor)"
                )));
            }
        };
        let sensor = opts
            .sensor
            .or(known.map(|k| k.sensor))
            .or(layout.implied_sensor())
            .ok_or_else(|| {
                ctx.unsupported(format!(
                    "the {layout} layout without OpenOptions::sensor (the header names {}, \
                     whose size is unknown)",
                    header.chip_class.as_deref().unwrap_or("no chip")
                ))
            })?;
        let block_offset = buffered.stream_position().map_err(|e| ctx.io(e))?;
        // Drop the header buffer: records are read in blocks straight from the file.
        let mut input = buffered.into_inner();
        input
            .seek(std::io::SeekFrom::Start(block_offset))
            .map_err(|e| ctx.io(e))?;
        Ok(Self {
            input,
            check: EventCheck::new(ctx, opts.time_order, TimeUnit::Us, Some(sensor)),
            info: StreamInfo {
                time_unit: TimeUnit::Us,
                sensor: Some(sensor),
                n_events: None,
                t_range: None,
            },
            header,
            layout,
            sensor,
            block_offset,
            block: vec![0; BLOCK],
            filled: 0,
            pos: 0,
            eof: false,
            epoch: 0,
            last_raw: None,
            wraps: 0,
            aps_imu: 0,
            special: 0,
        })
    }

    /// The parsed header.
    pub fn header(&self) -> &Aedat2Header {
        &self.header
    }
    /// The address layout in use.
    pub fn layout(&self) -> Aedat2Layout {
        self.layout
    }
    /// APS (frame ADC) and IMU sample words skipped so far.
    pub fn skipped_aps_imu(&self) -> u64 {
        self.aps_imu
    }
    /// External-input / sync events skipped so far.
    pub fn skipped_special(&self) -> u64 {
        self.special
    }
    /// 32-bit clock wraps unwrapped so far.
    pub fn wraps(&self) -> u64 {
        self.wraps
    }

    /// Moves the unread tail to the front and reads more; sets `eof` at the end.
    fn refill(&mut self) -> Result<(), FormatError> {
        let tail = self.filled - self.pos;
        self.block.copy_within(self.pos..self.filled, 0);
        self.block_offset += self.pos as u64;
        self.pos = 0;
        self.filled = tail;
        while self.filled < BLOCK {
            match self.input.read(&mut self.block[self.filled..]) {
                Ok(0) => {
                    self.eof = true;
                    break;
                }
                Ok(k) => self.filled += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.check.ctx.io(e)),
            }
        }
        Ok(())
    }

    #[cold]
    fn outside(&self, raw_x: u16, raw_y: u16, offset: u64) -> FormatError {
        FormatError::OutsideSensor {
            path: self.check.ctx.path.clone(),
            format: Format::Aedat2,
            offset,
            index: self.check.stats.events,
            x: raw_x,
            y: raw_y,
            width: self.sensor.width,
            height: self.sensor.height,
        }
    }
}

impl EventSource for Aedat2Reader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        out.clear();
        let max = max.max(1);
        while out.len() < max {
            if self.pos + RECORD > self.filled {
                if !self.eof {
                    self.refill()?;
                    continue;
                }
                if self.pos < self.filled {
                    let present = self.filled - self.pos;
                    return Err(self.check.ctx.truncated(
                        self.block_offset + self.pos as u64,
                        format!("an 8-byte address/timestamp record ({present} bytes present)"),
                    ));
                }
                break;
            }
            let r = &self.block[self.pos..self.pos + RECORD];
            let a = u32::from_be_bytes([r[0], r[1], r[2], r[3]]);
            let raw_t = i64::from(u32::from_be_bytes([r[4], r[5], r[6], r[7]]));
            let offset = self.block_offset + self.pos as u64;
            self.pos += RECORD;
            let (raw_x, raw_y, p) = match self.layout.decode(a) {
                Address::Pixel { raw_x, raw_y, p } => (raw_x, raw_y, p),
                Address::ApsImu => {
                    self.aps_imu += 1;
                    self.check.stats.skipped_records += 1;
                    continue;
                }
                Address::Special => {
                    self.special += 1;
                    self.check.stats.skipped_records += 1;
                    continue;
                }
            };
            if let Some(prev) = self.last_raw {
                if raw_t < prev {
                    if prev - raw_t > WRAP_32 / 2 {
                        self.epoch += WRAP_32;
                        self.wraps += 1;
                    } else if prev >= WRAP_31 - WRAP_31_WINDOW && raw_t < WRAP_31_WINDOW {
                        self.epoch += WRAP_31;
                        self.wraps += 1;
                    }
                }
            }
            self.last_raw = Some(raw_t);
            let Some((x, y)) = to_image(raw_x, raw_y, self.sensor) else {
                return Err(self.outside(raw_x, raw_y, offset));
            };
            self.check
                .accept(out, self.epoch + raw_t, x, y, p, offset)?;
        }
        Ok(!out.is_empty())
    }
}

crate::check::impl_format_reader!(Aedat2Reader);
