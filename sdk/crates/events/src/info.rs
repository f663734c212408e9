//! `info`: what an event file holds, for `eventlab data info FILE`.
//!
//! It reads every event once (counts and polarity balance need all of them) through the
//! same reader the pipeline uses, so whatever `info` accepts, the pipeline reads the same
//! way. Out-of-order timestamps are counted here instead of refused, so `info` can describe
//! a file the pipeline would reject.

use crate::error::EventsError;
use crate::layout::LayoutMapping;
use crate::reader::EventReader;
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use serde::Serialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// A summary of one event file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventFileInfo {
    /// The file.
    pub path: PathBuf,
    /// File size in bytes.
    pub file_bytes: u64,
    /// The layout it was read with (`standard`, `nsavp`, `dsec`, `e2vid`, `eventlab_v0`, ...).
    pub layout: String,
    /// Compression of the `t` dataset (`shuffle+deflate(4)`, `lzf`, `none`).
    pub compression: String,
    /// Events per HDF5 chunk of `t`, if chunked.
    pub chunk_events: Option<u64>,
    /// Number of events.
    pub n_events: u64,
    /// Unit of the timestamps below.
    pub time_unit: TimeUnit,
    /// First timestamp (file order).
    pub t_first: Option<i64>,
    /// Last timestamp (file order).
    pub t_last: Option<i64>,
    /// Smallest timestamp.
    pub t_min: Option<i64>,
    /// Largest timestamp.
    pub t_max: Option<i64>,
    /// `t_max - t_min` in seconds.
    pub span_s: f64,
    /// Events per second over the span (0 for a zero span).
    pub rate_ev_per_s: f64,
    /// Sensor size as stated by the file or mapping.
    pub sensor: Option<SensorSize>,
    /// One more than the largest x and y seen, for files that do not state a sensor.
    pub observed_extent: Option<SensorSize>,
    /// ON events (p = 1).
    pub n_on: u64,
    /// OFF events (p = 0).
    pub n_off: u64,
    /// Places where a timestamp is smaller than its predecessor.
    pub backwards_steps: u64,
    /// Camera model, if stated.
    pub camera: String,
    /// Source recording, if stated.
    pub source_file: String,
}

/// Describes the event file at `path` (layout detected).
pub fn info(path: &Path) -> Result<EventFileInfo, EventsError> {
    info_with(path, None)
}

/// Describes the event file at `path`, read with `mapping` (`None`: detect).
pub fn info_with(
    path: &Path,
    mapping: Option<&LayoutMapping>,
) -> Result<EventFileInfo, EventsError> {
    let mut reader = EventReader::open_for_info(path, mapping)?;
    summarize(path, &mut reader)
}

fn summarize(path: &Path, reader: &mut EventReader) -> Result<EventFileInfo, EventsError> {
    let file_bytes = std::fs::metadata(path)
        .map_err(|e| EventsError::io(path, e))?
        .len();
    let (mut n_on, mut n) = (0u64, 0u64);
    let (mut t_min, mut t_max) = (i64::MAX, i64::MIN);
    let (mut x_max, mut y_max) = (0u16, 0u16);
    let mut backwards = 0u64;
    let mut prev: Option<i64> = None;
    let len = reader.len();
    let step = 1u64 << 21;
    let mut start = 0u64;
    while start < len {
        let end = (start + step).min(len);
        let chunk: EventChunk = reader.read_range_unchecked(start..end, None)?;
        for &t in &chunk.t {
            if prev.is_some_and(|p| t < p) {
                backwards += 1;
            }
            prev = Some(t);
            t_min = t_min.min(t);
            t_max = t_max.max(t);
        }
        n_on += chunk.p.iter().map(|&p| u64::from(p)).sum::<u64>();
        x_max = x_max.max(chunk.x.iter().copied().max().unwrap_or(0));
        y_max = y_max.max(chunk.y.iter().copied().max().unwrap_or(0));
        n += chunk.len() as u64;
        start = end;
    }
    let unit = reader.info().time_unit;
    let (t_first, t_last) = match reader.t_range() {
        Some((a, b)) => (Some(a), Some(b)),
        None => (None, None),
    };
    let span_s = if n > 0 {
        unit.to_seconds(t_max - t_min)
    } else {
        0.0
    };
    let meta = reader.meta().clone();
    Ok(EventFileInfo {
        path: path.to_path_buf(),
        file_bytes,
        layout: reader.layout_name().to_string(),
        compression: reader.compression().to_string(),
        chunk_events: reader.chunk_events(),
        n_events: n,
        time_unit: unit,
        t_first,
        t_last,
        t_min: (n > 0).then_some(t_min),
        t_max: (n > 0).then_some(t_max),
        span_s,
        rate_ev_per_s: if span_s > 0.0 { n as f64 / span_s } else { 0.0 },
        sensor: reader.sensor(),
        observed_extent: (n > 0)
            .then(|| SensorSize::new(x_max.saturating_add(1), y_max.saturating_add(1))),
        n_on,
        n_off: n - n_on,
        backwards_steps: backwards,
        camera: meta.camera,
        source_file: meta.source_file,
    })
}

/// Describes a recording in another format (a bag, AEDAT, RAW, ...) from its event stream:
/// the same summary as [`info`], with `format` as the layout, no HDF5 compression or
/// chunking, and the sensor the source declares. Out-of-order timestamps are counted, as
/// far as the source delivers them.
pub fn info_from_source<S: EventSource>(
    path: &Path,
    file_bytes: u64,
    format: &str,
    source: &mut S,
) -> Result<EventFileInfo, S::Error> {
    let (mut n_on, mut n) = (0u64, 0u64);
    let (mut t_min, mut t_max) = (i64::MAX, i64::MIN);
    let (mut x_max, mut y_max) = (0u16, 0u16);
    let (mut t_first, mut t_last) = (None, None);
    let mut backwards = 0u64;
    let mut chunk = EventChunk::default();
    while source.next_chunk(&mut chunk, 1 << 20)? {
        for &t in &chunk.t {
            if t_last.is_some_and(|p| t < p) {
                backwards += 1;
            }
            t_first.get_or_insert(t);
            t_last = Some(t);
            t_min = t_min.min(t);
            t_max = t_max.max(t);
        }
        n_on += chunk.p.iter().map(|&p| u64::from(p)).sum::<u64>();
        x_max = x_max.max(chunk.x.iter().copied().max().unwrap_or(0));
        y_max = y_max.max(chunk.y.iter().copied().max().unwrap_or(0));
        n += chunk.len() as u64;
    }
    let info = source.info();
    let span_s = if n > 0 {
        info.time_unit.to_seconds(t_max - t_min)
    } else {
        0.0
    };
    Ok(EventFileInfo {
        path: path.to_path_buf(),
        file_bytes,
        layout: format.to_string(),
        compression: "n/a".into(),
        chunk_events: None,
        n_events: n,
        time_unit: info.time_unit,
        t_first,
        t_last,
        t_min: (n > 0).then_some(t_min),
        t_max: (n > 0).then_some(t_max),
        span_s,
        rate_ev_per_s: if span_s > 0.0 { n as f64 / span_s } else { 0.0 },
        sensor: info.sensor,
        observed_extent: (n > 0)
            .then(|| SensorSize::new(x_max.saturating_add(1), y_max.saturating_add(1))),
        n_on,
        n_off: n - n_on,
        backwards_steps: backwards,
        camera: String::new(),
        source_file: String::new(),
    })
}

impl fmt::Display for EventFileInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let or_unknown = |s: &str| {
            if s.is_empty() {
                "unknown".to_string()
            } else {
                s.to_string()
            }
        };
        writeln!(
            f,
            "file:        {} ({:.1} MB)",
            self.path.display(),
            self.file_bytes as f64 / 1e6
        )?;
        writeln!(
            f,
            "layout:      {} (compression {}{})",
            self.layout,
            self.compression,
            self.chunk_events
                .map(|c| format!(", {c} events per chunk"))
                .unwrap_or_default()
        )?;
        writeln!(f, "events:      {}", self.n_events)?;
        match (self.t_min, self.t_max) {
            (Some(a), Some(b)) => writeln!(
                f,
                "time:        {a} .. {b} {} ({:.6} s)",
                self.time_unit, self.span_s
            )?,
            _ => writeln!(f, "time:        (no events), unit {}", self.time_unit)?,
        }
        writeln!(f, "rate:        {:.0} events/s", self.rate_ev_per_s)?;
        let sensor = match (self.sensor, self.observed_extent) {
            (Some(s), _) => s.to_string(),
            (None, Some(o)) => format!("not stated (events span {o})"),
            (None, None) => "not stated".to_string(),
        };
        writeln!(f, "sensor:      {sensor}")?;
        let pct = |k: u64| {
            if self.n_events > 0 {
                100.0 * k as f64 / self.n_events as f64
            } else {
                0.0
            }
        };
        writeln!(
            f,
            "polarity:    {} ON ({:.1}%), {} OFF ({:.1}%)",
            self.n_on,
            pct(self.n_on),
            self.n_off,
            pct(self.n_off)
        )?;
        if self.backwards_steps > 0 {
            writeln!(f, "time order:  {} backward steps (the pipeline refuses this file unless asked to sort)", self.backwards_steps)?;
        } else {
            writeln!(f, "time order:  non-decreasing")?;
        }
        writeln!(f, "camera:      {}", or_unknown(&self.camera))?;
        write!(f, "source:      {}", or_unknown(&self.source_file))
    }
}
