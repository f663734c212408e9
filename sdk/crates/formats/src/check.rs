//! Per-event checks shared by every reader: time order, sensor bounds, counts.
//!
//! Why in one place: each decoder would otherwise re-implement the backwards-time policy
//! slightly differently. Every decoded event goes through [`EventCheck::accept`] with the
//! byte offset of its record, so errors point at the bytes.

use crate::error::Ctx;
use crate::{FormatError, TimeOrder};
use eventlab_core::{EventChunk, SensorSize, TimeUnit};

/// Where the first backwards step was seen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BackwardsStep {
    /// Zero-based index of the event whose timestamp is smaller than its predecessor's.
    pub index: u64,
    /// Byte offset of its record.
    pub offset: u64,
    /// The predecessor's timestamp.
    pub previous: i64,
    /// Its timestamp.
    pub t: i64,
}

/// What a reader has seen so far.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DecodeStats {
    /// Events delivered (or decoded and queued for delivery).
    pub events: u64,
    /// Events whose timestamp is smaller than the previous event's (only non-zero under
    /// [`TimeOrder::Count`]; under `Reject` the first one is an error).
    pub backwards: u64,
    /// The first backwards step.
    pub first_backwards: Option<BackwardsStep>,
    /// Non-event records skipped (triggers, IMU, frames, other topics' packets, ...).
    pub skipped_records: u64,
    /// Events dropped because their time was not yet known (EVT 3.0 data before the first
    /// TIME_HIGH word, EVT 2.0 data before the first TIME_HIGH when the file starts mid-stream).
    pub events_without_time: u64,
}

/// The checker every reader feeds its events through.
#[derive(Debug, Clone)]
pub(crate) struct EventCheck {
    pub ctx: Ctx,
    order: TimeOrder,
    unit: TimeUnit,
    sensor: Option<SensorSize>,
    last_t: Option<i64>,
    pub stats: DecodeStats,
}

impl EventCheck {
    pub fn new(ctx: Ctx, order: TimeOrder, unit: TimeUnit, sensor: Option<SensorSize>) -> Self {
        Self {
            ctx,
            order,
            unit,
            sensor,
            last_t: None,
            stats: DecodeStats::default(),
        }
    }

    /// Sets the sensor once a reader learns it (bags: from the first message).
    pub fn set_sensor(&mut self, sensor: Option<SensorSize>) {
        self.sensor = sensor;
    }

    /// Checks one event and pushes it to `out`.
    #[inline(always)]
    pub fn accept(
        &mut self,
        out: &mut EventChunk,
        t: i64,
        x: u16,
        y: u16,
        p: u8,
        offset: u64,
    ) -> Result<(), FormatError> {
        if let Some(prev) = self.last_t {
            if t < prev {
                self.backwards(prev, t, offset)?;
            }
        }
        if let Some(s) = self.sensor {
            if !s.contains(x, y) {
                return Err(self.outside(s, x, y, offset));
            }
        }
        self.last_t = Some(t);
        self.stats.events += 1;
        // Field pushes rather than EventChunk::push, which is not inlined across crates.
        out.t.push(t);
        out.x.push(x);
        out.y.push(y);
        out.p.push(p);
        Ok(())
    }

    #[cold]
    fn outside(&self, s: SensorSize, x: u16, y: u16, offset: u64) -> FormatError {
        FormatError::OutsideSensor {
            path: self.ctx.path.clone(),
            format: self.ctx.format,
            offset,
            index: self.stats.events,
            x,
            y,
            width: s.width,
            height: s.height,
        }
    }

    #[cold]
    fn backwards(&mut self, previous: i64, t: i64, offset: u64) -> Result<(), FormatError> {
        let index = self.stats.events;
        match self.order {
            TimeOrder::Reject => Err(FormatError::BackwardsTime {
                path: self.ctx.path.clone(),
                format: self.ctx.format,
                offset,
                index,
                previous,
                t,
                unit: self.unit,
            }),
            TimeOrder::Count => {
                self.stats.backwards += 1;
                if self.stats.first_backwards.is_none() {
                    self.stats.first_backwards = Some(BackwardsStep {
                        index,
                        offset,
                        previous,
                        t,
                    });
                }
                Ok(())
            }
        }
    }
}

/// Decoded events waiting to be handed out (readers that decode whole packets or messages).
#[derive(Debug, Default)]
pub(crate) struct Pending {
    pub buf: EventChunk,
    pos: usize,
}

impl Pending {
    /// Events not yet handed out.
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }
    /// Drops everything (before decoding the next packet into `buf`).
    pub fn reset(&mut self) {
        self.buf.clear();
        self.pos = 0;
    }
    /// Moves up to `max - out.len()` events into `out`.
    pub fn drain_into(&mut self, out: &mut EventChunk, max: usize) {
        let room = max.saturating_sub(out.len());
        let end = (self.pos + room).min(self.buf.len());
        out.t.extend_from_slice(&self.buf.t[self.pos..end]);
        out.x.extend_from_slice(&self.buf.x[self.pos..end]);
        out.y.extend_from_slice(&self.buf.y[self.pos..end]);
        out.p.extend_from_slice(&self.buf.p[self.pos..end]);
        self.pos = end;
    }
}

/// Implements [`crate::FormatReader`] for a reader that feeds its events through an
/// [`EventCheck`] in a field named `check`: the format, path and counts all come from that
/// checker, so a reader cannot report a format other than the one its errors name.
/// `impl_format_reader!(T)`, or `impl_format_reader!([R: Bound] T<R>)` for generic readers.
macro_rules! impl_format_reader {
    ([$($generics:tt)*] $reader:ty) => {
        impl<$($generics)*> $crate::FormatReader for $reader {
            fn format(&self) -> $crate::Format {
                self.check.ctx.format
            }
            fn path(&self) -> &std::path::Path {
                &self.check.ctx.path
            }
            fn stats(&self) -> &$crate::DecodeStats {
                &self.check.stats
            }
        }
    };
    ($reader:ty) => {
        $crate::check::impl_format_reader!([] $reader);
    };
}
pub(crate) use impl_format_reader;
