//! Hot pixels: pixels that fire far more than the scene explains, removed before counting.
//!
//! Two sources, combined by union:
//! - **A list file**, as Brisbane-Event-VPR publishes (`dvs_vpr_<stamp>_hot_pixels.txt`):
//!   one pixel per line, `x, y` (a comma and/or spaces between the two integers). Blank
//!   lines and lines starting with `#` are ignored. A pixel outside the sensor is an error
//!   (it means the list belongs to another sensor), reported with its line number.
//! - **Detection** ([`HotPixelDetection`]): one pass over the whole recording counts the
//!   events of every pixel (both polarities, before any start offset). Let `m` be the lower
//!   median of the counts of the pixels with at least one event (element `(n-1)/2` of the
//!   sorted counts). A pixel is hot when its count is strictly greater than
//!   `max_count_over_median * m`. The median of firing pixels is robust to the hot pixels
//!   themselves (they are a few out of tens of thousands) and, unlike a mean-plus-sigma
//!   rule, is not inflated by them. EventCV's internal `hot_pixel_filter` (used by the
//!   latest original) is not documented, so eventlab states its own rule and records the
//!   resulting list in every frames file.
//!
//! Removing a pixel means its events are not counted anywhere: not in the frame, not in
//! `n_events`, and not towards `events_per_frame` in event-count mode.

use eventlab_core::{EventChunk, EventSource, SensorSize};
use std::path::Path;

use crate::params::{HotPixelDetection, HotPixelParams};
use crate::FramesError;

/// A resolved set of hot pixels for one sensor.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HotPixelSet {
    sensor: SensorSize,
    mask: Vec<bool>,
    pixels: Vec<(u16, u16)>,
}

impl HotPixelSet {
    /// No hot pixels.
    pub fn empty(sensor: SensorSize) -> Self {
        Self {
            sensor,
            mask: vec![false; sensor.pixels()],
            pixels: Vec::new(),
        }
    }

    /// The set of `pixels` (each must lie on `sensor`; duplicates are merged).
    pub fn from_pixels(sensor: SensorSize, pixels: &[(u16, u16)]) -> Result<Self, FramesError> {
        let mut set = Self::empty(sensor);
        for &(x, y) in pixels {
            if !sensor.contains(x, y) {
                return Err(FramesError::InvalidParams(format!(
                    "hot pixel ({x}, {y}) lies outside the {sensor} sensor"
                )));
            }
            set.insert(x, y);
        }
        Ok(set)
    }

    fn insert(&mut self, x: u16, y: u16) {
        let i = y as usize * self.sensor.width as usize + x as usize;
        if !self.mask[i] {
            self.mask[i] = true;
            self.pixels.push((x, y));
        }
    }

    /// Adds every pixel of `other` (same sensor).
    pub fn union_with(&mut self, other: &HotPixelSet) {
        for &(x, y) in &other.pixels {
            self.insert(x, y);
        }
    }

    /// The sensor the set is for.
    pub fn sensor(&self) -> SensorSize {
        self.sensor
    }

    /// Whether there are no hot pixels.
    pub fn is_empty(&self) -> bool {
        self.pixels.is_empty()
    }

    /// Number of hot pixels.
    pub fn len(&self) -> usize {
        self.pixels.len()
    }

    /// The hot pixels as `(x, y)`, sorted by row then column.
    pub fn pixels(&self) -> Vec<(u16, u16)> {
        let mut v = self.pixels.clone();
        v.sort_by_key(|&(x, y)| (y, x));
        v
    }

    /// One flag per pixel, row-major (`y * width + x`).
    pub fn mask(&self) -> &[bool] {
        &self.mask
    }

    /// Row-major indices of the hot pixels, sorted.
    pub fn linear_indices(&self) -> Vec<usize> {
        let w = self.sensor.width as usize;
        let mut v: Vec<usize> = self
            .pixels
            .iter()
            .map(|&(x, y)| y as usize * w + x as usize)
            .collect();
        v.sort_unstable();
        v
    }
}

/// Reads a hot-pixel list file (`x, y` per line) for `sensor`.
pub fn read_hot_pixel_list(path: &Path, sensor: SensorSize) -> Result<HotPixelSet, FramesError> {
    let text = std::fs::read_to_string(path).map_err(|e| FramesError::io(path, e))?;
    let err = |line: usize, reason: String| FramesError::HotPixelList {
        path: path.to_path_buf(),
        reason: format!("line {line}: {reason}"),
    };
    let mut set = HotPixelSet::empty(sensor);
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        if fields.len() != 2 {
            return Err(err(i + 1, format!("expected `x, y`, found {raw:?}")));
        }
        let parse = |f: &str| {
            f.parse::<u16>()
                .map_err(|_| err(i + 1, format!("{f:?} is not a pixel coordinate")))
        };
        let (x, y) = (parse(fields[0])?, parse(fields[1])?);
        if !sensor.contains(x, y) {
            return Err(err(
                i + 1,
                format!("pixel ({x}, {y}) lies outside the {sensor} sensor"),
            ));
        }
        set.insert(x, y);
    }
    Ok(set)
}

/// Counts the events of every pixel of `source` (row-major, both polarities).
pub fn pixel_event_counts<S: EventSource>(
    source: &mut S,
    sensor: SensorSize,
) -> Result<Vec<u64>, FramesError> {
    let mut counts = vec![0u64; sensor.pixels()];
    let w = sensor.width as usize;
    let mut chunk = EventChunk::default();
    let mut seen: u64 = 0;
    while source
        .next_chunk(&mut chunk, crate::generate::DEFAULT_CHUNK_EVENTS)
        .map_err(FramesError::source)?
    {
        for (i, (&x, &y)) in chunk.x.iter().zip(&chunk.y).enumerate() {
            if !sensor.contains(x, y) {
                return Err(FramesError::BadEvents(format!(
                    "event {} at ({x}, {y}) lies outside the {sensor} sensor",
                    seen + i as u64
                )));
            }
            counts[y as usize * w + x as usize] += 1;
        }
        seen += chunk.len() as u64;
    }
    Ok(counts)
}

/// Applies the detection rule of the module doc to per-pixel counts.
pub fn detect_from_counts(
    counts: &[u64],
    sensor: SensorSize,
    rule: HotPixelDetection,
) -> HotPixelSet {
    let mut firing: Vec<u64> = counts.iter().copied().filter(|&c| c > 0).collect();
    let mut set = HotPixelSet::empty(sensor);
    if firing.is_empty() {
        return set;
    }
    firing.sort_unstable();
    let median = firing[(firing.len() - 1) / 2] as f64;
    let threshold = rule.max_count_over_median * median;
    let w = sensor.width as usize;
    for (i, &c) in counts.iter().enumerate() {
        if c as f64 > threshold {
            set.insert((i % w) as u16, (i / w) as u16);
        }
    }
    set
}

/// Resolves the hot pixels that `params` asks for. `open_source` is called only when
/// detection is configured (it needs its own pass over the recording).
pub fn resolve_hot_pixels<S: EventSource>(
    params: &HotPixelParams,
    sensor: SensorSize,
    open_source: &mut dyn FnMut() -> Result<S, FramesError>,
) -> Result<HotPixelSet, FramesError> {
    let mut set = match &params.list_file {
        Some(path) => read_hot_pixel_list(path, sensor)?,
        None => HotPixelSet::empty(sensor),
    };
    if let Some(rule) = params.detect {
        let mut source = open_source()?;
        let counts = pixel_event_counts(&mut source, sensor)?;
        set.union_with(&detect_from_counts(&counts, sensor, rule));
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_brisbane_style_lists_and_names_bad_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("hot.txt");
        std::fs::write(&p, "# hot pixels\n12, 7\n3,4\n\n 5 6 \n12, 7\n").unwrap();
        let s = read_hot_pixel_list(&p, SensorSize::new(20, 10)).unwrap();
        assert_eq!(s.pixels(), vec![(3, 4), (5, 6), (12, 7)]);
        std::fs::write(&p, "1, 2\n1; 2\n").unwrap();
        let e = read_hot_pixel_list(&p, SensorSize::new(20, 10))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("hot.txt"), "{e}");
        std::fs::write(&p, "25, 2\n").unwrap();
        let e = read_hot_pixel_list(&p, SensorSize::new(20, 10))
            .unwrap_err()
            .to_string();
        assert!(e.contains("outside"), "{e}");
    }

    #[test]
    fn detection_uses_the_median_of_firing_pixels() {
        let sensor = SensorSize::new(4, 1);
        // firing counts 1, 2, 30 -> lower median 2; threshold 10*2 = 20 -> only pixel 3.
        let s = detect_from_counts(
            &[0, 1, 2, 30],
            sensor,
            HotPixelDetection {
                max_count_over_median: 10.0,
            },
        );
        assert_eq!(s.pixels(), vec![(3, 0)]);
        // exactly at the threshold is not hot
        let s = detect_from_counts(
            &[0, 1, 2, 20],
            sensor,
            HotPixelDetection {
                max_count_over_median: 10.0,
            },
        );
        assert!(s.is_empty());
    }
}
