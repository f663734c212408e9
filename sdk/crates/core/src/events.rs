//! Events in memory: struct-of-arrays chunks and the streaming source trait.
//!
//! Recordings are tens of millions of events; every consumer (frame builders, exporters,
//! converters, the synthetic generator) works chunk by chunk through [`EventSource`], so
//! nothing needs the whole recording in memory. Columns are separate vectors because the
//! hot loops (binning by time, by pixel) touch one or two columns at a time.
//!
//! Conventions used everywhere in eventlab:
//! - `t` is an integer tick count in the unit the source declares ([`EventSource::time_unit`]);
//! - `p` is 0 for OFF (brightness decrease) and 1 for ON (increase);
//! - `x` grows to the right and `y` downwards, both zero-based.

use crate::{SensorSize, TimeUnit};

/// A run of events stored column by column. All four columns have the same length.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct EventChunk {
    /// Timestamps in the source's unit.
    pub t: Vec<i64>,
    /// Column (x) of each event.
    pub x: Vec<u16>,
    /// Row (y) of each event.
    pub y: Vec<u16>,
    /// Polarity: 0 = OFF, 1 = ON.
    pub p: Vec<u8>,
}

impl EventChunk {
    /// An empty chunk with room for `n` events.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            p: Vec::with_capacity(n),
        }
    }
    /// Number of events.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no events.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Appends one event.
    #[inline]
    pub fn push(&mut self, t: i64, x: u16, y: u16, p: u8) {
        self.t.push(t);
        self.x.push(x);
        self.y.push(y);
        self.p.push(p);
    }
    /// Appends all events of `other`.
    pub fn extend_from(&mut self, other: &EventChunk) {
        self.t.extend_from_slice(&other.t);
        self.x.extend_from_slice(&other.x);
        self.y.extend_from_slice(&other.y);
        self.p.extend_from_slice(&other.p);
    }
    /// Removes all events, keeping the allocations.
    pub fn clear(&mut self) {
        self.t.clear();
        self.x.clear();
        self.y.clear();
        self.p.clear();
    }
    /// The events in `range` as a new chunk.
    pub fn slice(&self, range: std::ops::Range<usize>) -> EventChunk {
        EventChunk {
            t: self.t[range.clone()].to_vec(),
            x: self.x[range.clone()].to_vec(),
            y: self.y[range.clone()].to_vec(),
            p: self.p[range].to_vec(),
        }
    }
    /// Whether the columns have equal lengths (an invariant every producer keeps).
    pub fn is_consistent(&self) -> bool {
        let n = self.t.len();
        self.x.len() == n && self.y.len() == n && self.p.len() == n
    }
}

/// Facts about a stream that a consumer needs before the first chunk.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamInfo {
    /// Unit of `t`.
    pub time_unit: TimeUnit,
    /// Sensor size, where known.
    pub sensor: Option<SensorSize>,
    /// Total number of events, where known without reading them all.
    pub n_events: Option<u64>,
    /// First and last timestamp, where known without reading them all.
    pub t_range: Option<(i64, i64)>,
}

/// A source of events in time order, read chunk by chunk.
///
/// Implementations: the standard HDF5 reader and the foreign-layout readers (eventlab-events),
/// converters from other formats, the synthetic generator, and in-memory vectors in tests.
pub trait EventSource {
    /// The error type of this source.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Facts known up front.
    fn info(&self) -> &StreamInfo;
    /// Fills `out` (after clearing it) with the next events, at most `max` of them.
    /// Returns `Ok(false)` once the stream is exhausted and `out` is empty.
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, Self::Error>;
}

/// An [`EventSource`] over an in-memory chunk (tests, small generated recordings).
#[derive(Debug, Clone)]
pub struct MemorySource {
    events: EventChunk,
    info: StreamInfo,
    pos: usize,
}

impl MemorySource {
    /// Streams `events` (which must be in time order) with the given unit and sensor.
    pub fn new(events: EventChunk, time_unit: TimeUnit, sensor: Option<SensorSize>) -> Self {
        let t_range = match (events.t.first(), events.t.last()) {
            (Some(a), Some(b)) => Some((*a, *b)),
            _ => None,
        };
        let info = StreamInfo {
            time_unit,
            sensor,
            n_events: Some(events.len() as u64),
            t_range,
        };
        Self {
            events,
            info,
            pos: 0,
        }
    }
}

impl EventSource for MemorySource {
    type Error = std::convert::Infallible;
    fn info(&self) -> &StreamInfo {
        &self.info
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, Self::Error> {
        out.clear();
        let end = (self.pos + max.max(1)).min(self.events.len());
        if self.pos >= end {
            return Ok(false);
        }
        out.t.extend_from_slice(&self.events.t[self.pos..end]);
        out.x.extend_from_slice(&self.events.x[self.pos..end]);
        out.y.extend_from_slice(&self.events.y[self.pos..end]);
        out.p.extend_from_slice(&self.events.p[self.pos..end]);
        self.pos = end;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_source_streams_everything_once() {
        let mut c = EventChunk::default();
        for i in 0..10 {
            c.push(i, i as u16, 0, (i % 2) as u8);
        }
        let mut src = MemorySource::new(c.clone(), TimeUnit::Us, None);
        let mut got = EventChunk::default();
        let mut buf = EventChunk::default();
        while src.next_chunk(&mut buf, 3).unwrap() {
            got.extend_from(&buf);
        }
        assert_eq!(got, c);
        assert_eq!(src.info().t_range, Some((0, 9)));
    }
}
