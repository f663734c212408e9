//! The frame builder's input rules, checked per chunk: equal column lengths, every event
//! inside the sensor, polarities 0 or 1, and time order within the chunk and across
//! chunks. A failure names the event's index in the stream: the **first bad event** of the
//! stream, whatever is wrong with it, so every framing path (sequential, prefetching,
//! parallel, whatever its chunking) names the same one. An event that is both out of order
//! and outside the sensor is reported for its values.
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

/// A bad event: its stream index and the error naming it.
#[derive(Debug)]
pub(crate) struct Fault {
    pub(crate) index: u64,
    pub(crate) error: FramesError,
}

impl Fault {
    /// The earlier of a value fault and an order fault (the value fault on a tie).
    pub(crate) fn first(values: Option<Fault>, order: Option<Fault>) -> Option<Fault> {
        match (values, order) {
            (Some(v), Some(o)) if o.index < v.index => Some(o),
            (Some(v), _) => Some(v),
            (None, o) => o,
        }
    }
}

fn mismatched(base: u64) -> Fault {
    Fault {
        index: base,
        error: FramesError::BadEvents(format!(
            "chunk starting at event {base} has columns of different lengths"
        )),
    }
}

/// Every event of `chunk` (whose first event has stream index `base`) inside `sensor`,
/// with polarity 0 or 1, or the first event that is not. Stateless, so the thread that
/// counts the chunk can run it (it reads these columns anyway) while another checks the
/// order.
pub(crate) fn check_values(chunk: &EventChunk, sensor: SensorSize, base: u64) -> Result<(), Fault> {
    if !chunk.is_consistent() {
        return Err(mismatched(base));
    }
    let (w, h) = (sensor.width, sensor.height);
    let (max_x, max_y, max_p) = (
        checks::max_u16(&chunk.x),
        checks::max_u16(&chunk.y),
        checks::max_u8(&chunk.p),
    );
    if max_x < w && max_y < h && max_p <= 1 {
        return Ok(());
    }
    // The slow search for the offending event runs only on failure.
    let i = (0..chunk.len())
        .find(|&i| chunk.x[i] >= w || chunk.y[i] >= h || chunk.p[i] > 1)
        .unwrap_or(0);
    Err(value_fault(
        base + i as u64,
        chunk.t[i],
        (chunk.x[i], chunk.y[i], chunk.p[i]),
        sensor,
    ))
}

/// The error for event `index` (at tick `t`) with coordinates and polarity `(x, y, p)`, of
/// which at least one is out of range (the coordinates are named first).
pub(crate) fn value_fault(
    index: u64,
    t: i64,
    (x, y, p): (u16, u16, u8),
    sensor: SensorSize,
) -> Fault {
    let error = if x >= sensor.width || y >= sensor.height {
        FramesError::BadEvents(format!(
            "event {index} (t = {t}) at ({x}, {y}) lies outside the {sensor} sensor"
        ))
    } else {
        FramesError::BadEvents(format!(
            "event {index} has polarity {p}; polarities are 0 (OFF) or 1 (ON)"
        ))
    };
    Fault { index, error }
}

/// Event `index` (at tick `t`) comes after an event at the later tick `previous`.
pub(crate) fn backwards(index: u64, t: i64, previous: i64) -> Fault {
    Fault {
        index,
        error: FramesError::BadEvents(format!(
            "timestamps go backwards at event {index} (t = {t} after {previous})"
        )),
    }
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

    /// Accepts `chunk` (the stream's next one) or names its first bad event
    /// ([`check_values`] and [`Self::check_order`], the earlier fault).
    pub(crate) fn check(&mut self, chunk: &EventChunk) -> Result<(), FramesError> {
        let values = check_values(chunk, self.sensor, self.events_seen).err();
        let order = self.check_order(chunk).err();
        match Fault::first(values, order) {
            Some(fault) => Err(fault.error),
            None => Ok(()),
        }
    }

    /// Equal column lengths and time order (within `chunk` and after the previous chunk);
    /// records `chunk` as seen.
    pub(crate) fn check_order(&mut self, chunk: &EventChunk) -> Result<(), Fault> {
        let base = self.events_seen;
        if !chunk.is_consistent() {
            return Err(mismatched(base));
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
