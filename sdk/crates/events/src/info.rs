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

/// Counts over a stream, chunk by chunk: the part of [`EventFileInfo`] that needs every
/// event.
#[derive(Debug, Default)]
struct Tally {
    n: u64,
    n_on: u64,
    t_min: Option<i64>,
    t_max: Option<i64>,
    t_first: Option<i64>,
    t_last: Option<i64>,
    x_max: u16,
    y_max: u16,
    backwards: u64,
}

impl Tally {
    fn add(&mut self, chunk: &EventChunk) {
        for &t in &chunk.t {
            if self.t_last.is_some_and(|p| t < p) {
                self.backwards += 1;
            }
            self.t_first.get_or_insert(t);
            self.t_last = Some(t);
            self.t_min = Some(self.t_min.map_or(t, |m| m.min(t)));
            self.t_max = Some(self.t_max.map_or(t, |m| m.max(t)));
        }
        self.n_on += chunk.p.iter().map(|&p| u64::from(p)).sum::<u64>();
        self.x_max = self.x_max.max(chunk.x.iter().copied().max().unwrap_or(0));
        self.y_max = self.y_max.max(chunk.y.iter().copied().max().unwrap_or(0));
        self.n += chunk.len() as u64;
    }

    /// The summary, with what the container says about itself.
    fn finish(self, container: Container) -> EventFileInfo {
        let span_s = match (self.t_min, self.t_max) {
            (Some(a), Some(b)) => container.time_unit.to_seconds(b - a),
            _ => 0.0,
        };
        EventFileInfo {
            path: container.path,
            file_bytes: container.file_bytes,
            layout: container.layout,
            compression: container.compression,
            chunk_events: container.chunk_events,
            n_events: self.n,
            time_unit: container.time_unit,
            t_first: self.t_first,
            t_last: self.t_last,
            t_min: self.t_min,
            t_max: self.t_max,
            span_s,
            rate_ev_per_s: if span_s > 0.0 {
                self.n as f64 / span_s
            } else {
                0.0
            },
            sensor: container.sensor,
            observed_extent: (self.n > 0).then(|| {
                SensorSize::new(self.x_max.saturating_add(1), self.y_max.saturating_add(1))
            }),
            n_on: self.n_on,
            n_off: self.n - self.n_on,
            backwards_steps: self.backwards,
            camera: container.camera,
            source_file: container.source_file,
        }
    }
}

/// What a file says about itself, beside its events.
struct Container {
    path: PathBuf,
    file_bytes: u64,
    layout: String,
    compression: String,
    chunk_events: Option<u64>,
    time_unit: TimeUnit,
    sensor: Option<SensorSize>,
    camera: String,
    source_file: String,
}

fn summarize(path: &Path, reader: &mut EventReader) -> Result<EventFileInfo, EventsError> {
    let file_bytes = std::fs::metadata(path)
        .map_err(|e| EventsError::io(path, e))?
        .len();
    let mut tally = Tally::default();
    let len = reader.len();
    let step = 1u64 << 21;
    let mut start = 0u64;
    while start < len {
        let end = (start + step).min(len);
        let chunk: EventChunk = reader.read_range_unchecked(start..end, None)?;
        tally.add(&chunk);
        start = end;
    }
    let meta = reader.meta().clone();
    Ok(tally.finish(Container {
        path: path.to_path_buf(),
        file_bytes,
        layout: reader.layout_name().to_string(),
        compression: reader.compression().to_string(),
        chunk_events: reader.chunk_events(),
        time_unit: reader.info().time_unit,
        sensor: reader.sensor(),
        camera: meta.camera,
        source_file: meta.source_file,
    }))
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
    let mut tally = Tally::default();
    let mut chunk = EventChunk::default();
    while source.next_chunk(&mut chunk, 1 << 20)? {
        tally.add(&chunk);
    }
    let info = source.info();
    Ok(tally.finish(Container {
        path: path.to_path_buf(),
        file_bytes,
        layout: format.to_string(),
        compression: "n/a".into(),
        chunk_events: None,
        time_unit: info.time_unit,
        sensor: info.sensor,
        camera: String::new(),
        source_file: String::new(),
    }))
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
