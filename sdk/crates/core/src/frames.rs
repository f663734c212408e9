//! Read access to a traverse's frames, as methods see them.
//!
//! Frames are produced by eventlab-frames and stored in a frames HDF5; methods read them
//! one at a time through [`FrameAccess`], so a method never needs a whole traverse of
//! full-resolution frames in memory (the original's sparse_event stacked them all in RAM).
//!
//! Layout of one frame: `channels x height x width` counts, row-major. With two channels,
//! channel 0 counts OFF events (p = 0) and channel 1 counts ON events (p = 1) — one order
//! used everywhere in eventlab (the original used both orders in different code paths).
//! With one channel, the count is the sum of both polarities.

use crate::{Place, SensorSize};

/// An error reading a frame.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct FrameAccessError(pub String);

/// Random access to the frames (places) of one traverse.
pub trait FrameAccess {
    /// Number of frames.
    fn len(&self) -> usize;
    /// Whether there are no frames.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Sensor geometry of each frame.
    fn sensor(&self) -> SensorSize;
    /// 1 (polarity summed) or 2 (channel 0 = OFF, channel 1 = ON).
    fn channels(&self) -> usize;
    /// The place (timestamps, event count) of frame `i`.
    fn place(&self, i: usize) -> Place;
    /// Reads frame `i` into `out` (resized to `channels * height * width`).
    fn read_frame(&mut self, i: usize, out: &mut Vec<u32>) -> Result<(), FrameAccessError>;
    /// Reads frame `i` with polarities summed into `out` (resized to `height * width`).
    fn read_summed(&mut self, i: usize, out: &mut Vec<u32>) -> Result<(), FrameAccessError> {
        let n = self.sensor().pixels();
        if self.channels() == 1 {
            return self.read_frame(i, out);
        }
        let mut buf = Vec::new();
        self.read_frame(i, &mut buf)?;
        out.clear();
        out.extend(buf[..n].iter().zip(&buf[n..2 * n]).map(|(a, b)| a + b));
        Ok(())
    }
}

/// Frames held in memory (tests, small traverses).
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryFrames {
    /// Sensor geometry.
    pub sensor: SensorSize,
    /// 1 or 2.
    pub channels: usize,
    /// One place per frame.
    pub places: Vec<Place>,
    /// Frame data, `len * channels * height * width`.
    pub counts: Vec<u32>,
}

impl FrameAccess for MemoryFrames {
    fn len(&self) -> usize {
        self.places.len()
    }
    fn sensor(&self) -> SensorSize {
        self.sensor
    }
    fn channels(&self) -> usize {
        self.channels
    }
    fn place(&self, i: usize) -> Place {
        self.places[i]
    }
    fn read_frame(&mut self, i: usize, out: &mut Vec<u32>) -> Result<(), FrameAccessError> {
        let n = self.channels * self.sensor.pixels();
        let start = i * n;
        let frame = self.counts.get(start..start + n).ok_or_else(|| {
            FrameAccessError(format!(
                "frame {i} out of range ({} frames)",
                self.places.len()
            ))
        })?;
        out.clear();
        out.extend_from_slice(frame);
        Ok(())
    }
}
