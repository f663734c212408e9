//! Writing a traverse to disk, cached: the standard event file, the standard position
//! track and a metadata record.
//!
//! Files in the output folder:
//! - `events.h5`: the standard eventlab event file (microseconds, via
//!   `eventlab_events::StandardWriter`), written chunk by chunk while the simulator runs, so
//!   memory stays bounded whatever the traverse length;
//! - `track.csv`: the camera's true position, `t_us,x_m,y_m,z_m` on the event clock in the
//!   route's local metric frame, at the traverse's `track_rate_hz` (eventlab-groundtruth's
//!   standard track format);
//! - `metadata.json`: the cache key, every parameter (seeds included), the event counts by
//!   origin, and the events file's SHA-256.
//!
//! Caching: the key is an [`eventlab_core::cache_key::CacheKey`] over the traverse name,
//! every parameter and [`GENERATOR_VERSION`]. A request whose key matches the metadata, and
//! whose events file still has the recorded checksum, reuses the files. Every file is
//! written atomically and the metadata last, so a killed generation is never mistaken for
//! a finished one.

use crate::params::TraverseParams;
use crate::sim::{EventCounts, Simulator};
use eventlab_core::atomic::{self, AtomicWriteError};
use eventlab_core::cache_key::{sha256_file, CacheKey};
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{EventFileMeta, EventsError, StandardWriter};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version of the simulation: bump it whenever a code change alters the generated events
/// or track, so that cached traverses are regenerated.
pub const GENERATOR_VERSION: u32 = 1;
/// Events handed to the writer per append.
const CHUNK_EVENTS: usize = 1 << 18;
/// Name of the events file in the output folder.
pub const EVENTS_FILE: &str = "events.h5";
/// Name of the track file in the output folder.
pub const TRACK_FILE: &str = "track.csv";
/// Name of the metadata file in the output folder.
pub const METADATA_FILE: &str = "metadata.json";

/// A traverse that could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The parameters are invalid.
    #[error(transparent)]
    Params(#[from] crate::params::ParamsError),
    /// The event file could not be written.
    #[error(transparent)]
    Events(#[from] EventsError),
    /// The track or metadata could not be written.
    #[error(transparent)]
    Write(#[from] AtomicWriteError),
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// The record written to `metadata.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraverseMetadata {
    /// Always `eventlab-dataset-synthetic`.
    pub generator: String,
    /// [`GENERATOR_VERSION`] at generation.
    pub generator_version: u32,
    /// Hex cache key over everything that determines the files.
    pub cache_key: String,
    /// Traverse name.
    pub traverse: String,
    /// Scene/route/sensor seed (also inside `params`).
    pub seed: u64,
    /// Noise seed (also inside `params`).
    pub noise_seed: u64,
    /// Every parameter.
    pub params: TraverseParams,
    /// Sensor size.
    pub sensor: SensorSize,
    /// Unit of the event timestamps (always `us`).
    pub time_unit: TimeUnit,
    /// Events by origin.
    pub counts: EventCounts,
    /// Total number of events in the file.
    pub n_events: u64,
    /// First and last event timestamp, µs.
    pub t_range_us: Option<(i64, i64)>,
    /// Duration of the drive, seconds.
    pub duration_s: f64,
    /// Rows in the track file.
    pub track_samples: usize,
    /// Hex SHA-256 of the events file.
    pub events_sha256: String,
}

/// The files of one generated traverse.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedTraverse {
    /// The standard event file.
    pub events_path: PathBuf,
    /// The standard track CSV.
    pub track_path: PathBuf,
    /// The metadata record.
    pub metadata_path: PathBuf,
    /// What the metadata says.
    pub metadata: TraverseMetadata,
    /// Whether existing files were reused (no simulation ran).
    pub reused: bool,
}

/// The cache key of traverse `name` with `params`.
pub fn cache_key(name: &str, params: &TraverseParams) -> CacheKey {
    CacheKey::new("synthetic-traverse", GENERATOR_VERSION)
        .part("traverse", &name)
        .part("params", params)
}

/// Generates traverse `name` into `out_dir`, or reuses what an earlier call with the same
/// parameters left there.
pub fn generate(
    name: &str,
    params: &TraverseParams,
    out_dir: &Path,
) -> Result<GeneratedTraverse, GenerateError> {
    params.validate(name)?;
    let key = cache_key(name, params).hex();
    let events_path = out_dir.join(EVENTS_FILE);
    let track_path = out_dir.join(TRACK_FILE);
    let metadata_path = out_dir.join(METADATA_FILE);
    if let Some(metadata) = reusable(&key, &events_path, &track_path, &metadata_path) {
        return Ok(GeneratedTraverse {
            events_path,
            track_path,
            metadata_path,
            metadata,
            reused: true,
        });
    }
    std::fs::create_dir_all(out_dir).map_err(|source| GenerateError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;

    let mut sim = Simulator::new(params);
    let sensor = SensorSize::new(params.camera.width, params.camera.height);
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor,
        camera: format!("simulated DVS (eventlab synthetic, traverse {name})"),
        source_file: format!(
            "generated: eventlab-dataset-synthetic v{GENERATOR_VERSION}, key {key}"
        ),
        source_sha256: String::new(),
    };
    let mut writer = StandardWriter::create(&events_path, &meta)?;
    let mut chunk = EventChunk::with_capacity(CHUNK_EVENTS);
    // The simulator's error type is Infallible.
    while sim.next_chunk(&mut chunk, CHUNK_EVENTS).unwrap_or(false) {
        writer.append(&chunk)?;
    }
    let summary = writer.finish()?;

    let track_samples = write_track(&track_path, &sim, params)?;
    let events_sha256 = sha256_file(&events_path).map_err(|source| GenerateError::Io {
        path: events_path.clone(),
        source,
    })?;
    let metadata = TraverseMetadata {
        generator: env!("CARGO_PKG_NAME").to_string(),
        generator_version: GENERATOR_VERSION,
        cache_key: key,
        traverse: name.to_string(),
        seed: params.seed,
        noise_seed: params.noise_seed,
        params: params.clone(),
        sensor,
        time_unit: TimeUnit::Us,
        counts: sim.counts(),
        n_events: summary.n_events,
        t_range_us: summary.t_range,
        duration_s: sim.drive().duration_us() / 1e6,
        track_samples,
        events_sha256,
    };
    let text = serde_json::to_string_pretty(&metadata).map_err(|e| GenerateError::Io {
        path: metadata_path.clone(),
        source: std::io::Error::other(e),
    })?;
    atomic::write_bytes(&metadata_path, text.as_bytes())?;
    Ok(GeneratedTraverse {
        events_path,
        track_path,
        metadata_path,
        metadata,
        reused: false,
    })
}

/// The metadata of a complete earlier generation with key `key`, if there is one.
fn reusable(key: &str, events: &Path, track: &Path, metadata: &Path) -> Option<TraverseMetadata> {
    let text = std::fs::read_to_string(metadata).ok()?;
    let meta: TraverseMetadata = serde_json::from_str(&text).ok()?;
    if meta.cache_key != key || !track.is_file() {
        return None;
    }
    // A replaced or damaged events file is regenerated, not served.
    (sha256_file(events).ok()? == meta.events_sha256).then_some(meta)
}

/// Writes the camera track at the traverse's rate; returns the number of rows.
fn write_track(
    path: &Path,
    sim: &Simulator,
    params: &TraverseParams,
) -> Result<usize, GenerateError> {
    let drive = sim.drive();
    let duration = drive.duration_us();
    let period = 1e6 / params.track_rate_hz;
    let end = duration.floor();
    // Regular samples, plus one at the very end so every event lies within the track.
    let mut times: Vec<f64> = (0..)
        .map(|k| (k as f64 * period).round())
        .take_while(|&t| t <= end)
        .collect();
    if times.last().is_none_or(|&t| t < end) {
        times.push(end);
    }
    let z = params.camera.mount_height_m;
    let mut rows = 0;
    atomic::write_with(path, |w| {
        writeln!(w, "# eventlab position track v1")?;
        writeln!(w, "# frame: local synthetic")?;
        writeln!(w, "t_us,x_m,y_m,z_m")?;
        for &t in &times {
            let p = drive.pose_at_time(t);
            writeln!(w, "{},{},{},{}", t as i64, round_mm(p.x), round_mm(p.y), z)?;
            rows += 1;
        }
        Ok(())
    })?;
    Ok(rows)
}

/// Rounds to 0.1 mm so the text stays short (the track is exact to far better than that).
fn round_mm(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}
