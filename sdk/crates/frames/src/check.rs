//! The frame builder's input rules, checked per chunk: equal column lengths, every event
//! inside the sensor, polarities 0 or 1, and time order within the chunk and across
//! chunks. A failure names the event's index in the stream.
//!
//! Why a type of its own: every event source (not only eventlab's own reader) feeds the
//! builder, so the builder cannot trust its input; and when reading runs on its own thread
//! ([`crate::generate_frames_prefetched`]) the check runs there, on columns that thread just
//! read, instead of pulling every column to the counting thread's core.

use eventlab_core::{EventChunk, SensorSize};
use eventlab_events::checks;

use crate::FramesError;

/// Checks consecutive chunks of one stream.
#[derive(Debug, Clone)]
pub(crate) struct ChunkChecker {
    sensor: SensorSize,
    /// Events accepted so far (the stream index of the next chunk's first event).
    events_seen: u64,
    /// Timestamp of the last accepted event.
    last_t: Option<i64>,
}

impl ChunkChecker {
    /// A checker for a stream on `sensor`, before its first chunk.
    pub(crate) fn new(sensor: SensorSize) -> Self {
        Self {
            sensor,
            events_seen: 0,
            last_t: None,
        }
    }

    /// Accepts `chunk` (the stream's next one) or names its first offending event.
    pub(crate) fn check(&mut self, chunk: &EventChunk) -> Result<(), FramesError> {
        let base = self.events_seen;
        if !chunk.is_consistent() {
            return Err(FramesError::BadEvents(format!(
                "chunk starting at event {base} has columns of different lengths"
            )));
        }
        if chunk.is_empty() {
            return Ok(());
        }
        let (w, h) = (self.sensor.width, self.sensor.height);
        let (max_x, max_y, max_p) = (
            checks::max_u16(&chunk.x),
            checks::max_u16(&chunk.y),
            checks::max_u8(&chunk.p),
        );
        // The slow searches for the offending event run only on failure.
        if max_x >= w || max_y >= h {
            let i = chunk
                .x
                .iter()
                .zip(&chunk.y)
                .position(|(&x, &y)| x >= w || y >= h)
                .unwrap_or(0);
            return Err(FramesError::BadEvents(format!(
                "event {} (t = {}) at ({}, {}) lies outside the {} sensor",
                base + i as u64,
                chunk.t[i],
                chunk.x[i],
                chunk.y[i],
                self.sensor
            )));
        }
        if max_p > 1 {
            let i = chunk.p.iter().position(|&p| p > 1).unwrap_or(0);
            return Err(FramesError::BadEvents(format!(
                "event {} has polarity {}; polarities are 0 (OFF) or 1 (ON)",
                base + i as u64,
                chunk.p[i]
            )));
        }
        let joins_previous = self.last_t.is_none_or(|prev| chunk.t[0] >= prev);
        if !(joins_previous && checks::is_sorted(&chunk.t)) {
            let mut prev = self.last_t.unwrap_or(i64::MIN);
            let i = chunk
                .t
                .iter()
                .position(|&t| {
                    let bad = t < prev;
                    prev = t;
                    bad
                })
                .unwrap_or(0);
            return Err(FramesError::BadEvents(format!(
                "timestamps go backwards at event {} (t = {} after {})",
                base + i as u64,
                chunk.t[i],
                if i > 0 {
                    chunk.t[i - 1]
                } else {
                    self.last_t.unwrap_or(0)
                }
            )));
        }
        self.events_seen += chunk.len() as u64;
        self.last_t = chunk.t.last().copied();
        Ok(())
    }
}
