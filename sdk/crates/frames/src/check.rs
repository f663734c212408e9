//! The frame builder's input rules, checked per chunk: equal column lengths, every event
//! inside the sensor, polarities 0 or 1, and time order within the chunk and across
//! chunks. A failure names the event's index in the stream.
//!
//! Why a module of its own: every event source (not only eventlab's own reader) feeds the
//! builder, so the builder cannot trust its input; and when reading runs on its own thread
//! ([`crate::generate_frames_prefetched`]) the checks are split between the threads by the
//! columns each one touches anyway: the reader thread checks time order on the `t` it just
//! read, the counting thread checks `x`, `y`, `p`, which it reads to count. Pulling `t` to
//! the counting thread's core as well cost that thread ~40% more time on the 50M-event
//! plain benchmark.

use eventlab_core::{EventChunk, SensorSize};
use eventlab_events::checks;

use crate::FramesError;

/// Every event of `chunk` (whose first event has stream index `base`, columns of equal
/// length) inside `sensor`, with polarity 0 or 1. Stateless, so the thread that counts the
/// chunk can run it (it reads these columns anyway) while another checks the order.
pub(crate) fn check_values(
    chunk: &EventChunk,
    sensor: SensorSize,
    base: u64,
) -> Result<(), FramesError> {
    if !chunk.is_consistent() {
        return Err(FramesError::BadEvents(format!(
            "chunk starting at event {base} has columns of different lengths"
        )));
    }
    let (w, h) = (sensor.width, sensor.height);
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
        return Err(outside_sensor(
            base + i as u64,
            chunk.t[i],
            (chunk.x[i], chunk.y[i]),
            sensor,
        ));
    }
    if max_p > 1 {
        let i = chunk.p.iter().position(|&p| p > 1).unwrap_or(0);
        return Err(bad_polarity(base + i as u64, chunk.p[i]));
    }
    Ok(())
}

/// Event `index` (at tick `t`) lies outside `sensor`.
pub(crate) fn outside_sensor(
    index: u64,
    t: i64,
    (x, y): (u16, u16),
    sensor: SensorSize,
) -> FramesError {
    FramesError::BadEvents(format!(
        "event {index} (t = {t}) at ({x}, {y}) lies outside the {sensor} sensor"
    ))
}

/// Event `index` has polarity `p` (neither 0 nor 1).
pub(crate) fn bad_polarity(index: u64, p: u8) -> FramesError {
    FramesError::BadEvents(format!(
        "event {index} has polarity {p}; polarities are 0 (OFF) or 1 (ON)"
    ))
}

/// Event `index` (at tick `t`) comes after an event at the later tick `previous`.
pub(crate) fn backwards(index: u64, t: i64, previous: i64) -> FramesError {
    FramesError::BadEvents(format!(
        "timestamps go backwards at event {index} (t = {t} after {previous})"
    ))
}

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

    /// Timestamp of the last accepted event.
    pub(crate) fn last_t(&self) -> Option<i64> {
        self.last_t
    }

    /// Accepts `chunk` (the stream's next one) or names its first offending event:
    /// [`check_values`], then [`Self::check_order`].
    pub(crate) fn check(&mut self, chunk: &EventChunk) -> Result<(), FramesError> {
        check_values(chunk, self.sensor, self.events_seen)?;
        self.check_order(chunk)
    }

    /// Equal column lengths and time order (within `chunk` and after the previous chunk);
    /// records `chunk` as seen.
    pub(crate) fn check_order(&mut self, chunk: &EventChunk) -> Result<(), FramesError> {
        let base = self.events_seen;
        if !chunk.is_consistent() {
            return Err(FramesError::BadEvents(format!(
                "chunk starting at event {base} has columns of different lengths"
            )));
        }
        if chunk.is_empty() {
            return Ok(());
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
            let previous = if i > 0 {
                chunk.t[i - 1]
            } else {
                self.last_t.unwrap_or(0)
            };
            return Err(backwards(base + i as u64, chunk.t[i], previous));
        }
        self.events_seen += chunk.len() as u64;
        self.last_t = chunk.t.last().copied();
        Ok(())
    }
}
