//! Typed values that cross the boundary as JSON.
//!
//! Why JSON for these: they grow (a new optional field per minor version) and the binary
//! layout of the root modules must not. Every struct here tolerates unknown fields from a
//! newer peer (no `deny_unknown_fields`) and gives new fields `#[serde(default)]`.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

pub use crate::places::{MethodPlace, MethodPlaces};

/// A number with its time unit (`ns`, `us`, `ms`, `s`): offsets and durations always carry
/// their unit (the original mixed seconds and microseconds under one key).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeValue {
    /// The number.
    pub value: f64,
    /// `ns`, `us`, `ms` or `s`.
    pub unit: TimeUnitName,
}

/// A time unit name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnitName {
    /// Nanoseconds.
    Ns,
    /// Microseconds.
    Us,
    /// Milliseconds.
    Ms,
    /// Seconds.
    S,
}

// ---------------------------------------------------------------------------------------
// Baselines
// ---------------------------------------------------------------------------------------

/// One traverse as the host hands it to a baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraverseInput {
    /// Sequence name within the dataset (for example `sunset2`).
    pub sequence: String,
    /// The events in the standard HDF5 layout (or a foreign layout readable in place).
    pub events_path: PathBuf,
    /// Frames HDF5 built by the host with the run's frame parameters (`eventlab-frames`).
    /// Every method is fed these same frames.
    pub frames_path: PathBuf,
    /// Unit of the event and frame timestamps.
    pub time_unit: TimeUnitName,
    /// Sensor width and height in pixels.
    pub sensor: [u16; 2],
}

/// Everything a baseline needs for one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunContext {
    /// Stable key of this run (a hash over every input).
    pub run_key: String,
    /// Dataset name.
    pub dataset: String,
    /// The reference traverse (the database).
    pub reference: TraverseInput,
    /// The query traverse.
    pub query: TraverseInput,
    /// The frame parameters both frames files were built with (eventlab-frames'
    /// `FrameParams` as JSON), so a method can check it supports them.
    pub frame_params: serde_json::Value,
    /// Scratch space owned by the plugin for this run; removed by the host afterwards
    /// unless the user asks to keep it.
    pub work_dir: PathBuf,
    /// Where the method writes its outputs (matrices with sidecars, trajectories).
    pub output_dir: PathBuf,
    /// A persistent cache folder for this plugin (trained models, converted weights), shared
    /// between runs; entries must be keyed by everything that changes them.
    pub cache_dir: PathBuf,
    /// Seed for every random choice the method makes; recorded in the results.
    pub seed: u64,
    /// Number of worker threads the method may use.
    pub threads: usize,
    /// Fields added by newer hosts (ignored by older plugins).
    #[serde(default, flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// How a method runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Execution {
    /// The host calls the plugin's `run` in its own process.
    InProcess,
    /// The host spawns this process (never through a shell), with a timeout, capturing its
    /// output into the run's log, in its own process group.
    Process(ExecSpec),
}

/// A process to run: an argv vector, never a shell string.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExecSpec {
    /// The program (a path or a name looked up in PATH).
    pub program: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// Extra environment variables.
    #[serde(default)]
    pub env: Vec<(String, String)>,
    /// Working directory.
    pub cwd: PathBuf,
    /// Seconds after which the host kills the process group.
    #[serde(default)]
    pub timeout_s: Option<u64>,
}

/// Whether lower or higher scores are better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MatrixKind {
    /// Lower is better.
    Distance,
    /// Higher is better.
    Similarity,
}

/// One score matrix a method produced.
///
/// `#[non_exhaustive]`: build it with [`MatrixOutput::new`] and the `with_*` methods, so a
/// field added in a later minor version is not a source break for plugin authors.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct MatrixOutput {
    /// A `.npy` float32/float64 [n_ref, n_query] file with an eventlab sidecar
    /// (`<name>.json`: orientation, kind, ref/query place ids; eventlab-core's
    /// `ScoreMatrix::write` writes both).
    pub path: PathBuf,
    /// Short name (`raw`, `seq`, ...).
    pub name: String,
    /// Distance or similarity (must agree with the sidecar).
    pub kind: MatrixKind,
    /// Whether this is the method's headline result (exactly one should be).
    #[serde(default)]
    pub primary: bool,
    /// Places the method defined itself (since plugin-api 1.1). `None`: the sidecar's place
    /// ids are frame indices of the host's frames files (the usual case). `Some`: the ids
    /// name entries of these lists instead, and the host builds the ground truth from their
    /// time spans; for methods that slice the events themselves (Sparse-Event-VPR's
    /// constant-event-count frames). Older hosts never see it: they refuse 1.1 plugins.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub places: Option<MethodPlaces>,
}

impl MatrixOutput {
    /// A matrix at `path`, not primary, whose place ids are the host's frame indices.
    pub fn new(path: impl Into<PathBuf>, name: impl Into<String>, kind: MatrixKind) -> Self {
        Self {
            path: path.into(),
            name: name.into(),
            kind,
            primary: false,
            places: None,
        }
    }

    /// Marks (or unmarks) this matrix as the method's headline result.
    pub fn with_primary(mut self, primary: bool) -> Self {
        self.primary = primary;
        self
    }

    /// Declares the method's own places (see [`MatrixOutput::places`]).
    pub fn with_places(mut self, places: MethodPlaces) -> Self {
        self.places = Some(places);
        self
    }
}

/// A trajectory a SLAM method produced.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrajectoryOutput {
    /// The file.
    pub path: PathBuf,
    /// Its format: `tum` (`t x y z qx qy qz qw`, t seconds), `uslam_csv`, `plevio_csv`.
    pub format: String,
}

/// A method's output in standard form, from `parse_results`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum MethodOutput {
    /// Place recognition: one or more score matrices.
    Matrices {
        /// The matrices.
        matrices: Vec<MatrixOutput>,
    },
    /// Localisation: a trajectory.
    Trajectory(TrajectoryOutput),
}

// ---------------------------------------------------------------------------------------
// Datasets
// ---------------------------------------------------------------------------------------

/// A file the host fetches for a sequence before `prepare`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RemoteFile {
    /// What it is: `events`, `positions`, `hot_pixels`, `calibration`, `imu`, ...
    pub role: String,
    /// Where to get it (http(s) or a Zenodo record URL).
    pub url: String,
    /// File name under the sequence's raw folder.
    pub filename: String,
    /// Size in bytes, if known.
    #[serde(default)]
    pub size: Option<u64>,
    /// Hex SHA-256, if known.
    #[serde(default)]
    pub sha256: Option<String>,
    /// Hex MD5, if known (Zenodo publishes MD5).
    #[serde(default)]
    pub md5: Option<String>,
}

/// Static facts about one sequence (traverse).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequenceFacts {
    /// Name users type.
    pub name: String,
    /// One line.
    #[serde(default)]
    pub description: String,
    /// Files to fetch (empty for generated data).
    #[serde(default)]
    pub files: Vec<RemoteFile>,
    /// Duration in seconds, if known.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// What the position track is (`nmea`, `odometry`, `knots`, `mocap`, `ecef`, `none`).
    #[serde(default)]
    pub position_source: String,
    /// Anything not known or known to be wrong upstream, stated plainly.
    #[serde(default)]
    pub notes: Vec<String>,
}

/// What a dataset plugin says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetDescription {
    /// Camera model (for example `DAVIS346`).
    pub camera: String,
    /// Sensor width and height.
    pub sensor: [u16; 2],
    /// Licence of the data.
    #[serde(default)]
    pub licence: String,
    /// Every sequence.
    pub sequences: Vec<SequenceFacts>,
}

/// A request to make one sequence available locally.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PrepareRequest {
    /// The sequence.
    pub sequence: String,
    /// Where the host put the fetched [`RemoteFile`]s (by `filename`).
    pub raw_dir: PathBuf,
    /// Where the plugin writes converted files (standard events, standard track).
    pub out_dir: PathBuf,
    /// A persistent cache folder for this plugin.
    pub cache_dir: PathBuf,
    /// Worker threads the plugin may use.
    pub threads: usize,
}

/// Where a sequence's position track is and how to read it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackRef {
    /// The file.
    pub path: PathBuf,
    /// `standard_csv` (eventlab-groundtruth's `t_<unit>,x_m,y_m,z_m` or `t_<unit>,route_pct`),
    /// `nmea`, `tum`, `odometry_csv`, `odometry_parquet`, `ecef_hdf5`, `knots`.
    pub format: String,
    /// Added to the track's timestamps to bring them onto the event clock.
    #[serde(default)]
    pub time_offset: Option<TimeValue>,
    /// Format-specific options (column names, knot times, ...).
    #[serde(default)]
    pub options: serde_json::Value,
}

/// A sequence ready for the pipeline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreparedSequence {
    /// Events file (standard HDF5, or foreign HDF5 read in place with `layout`).
    pub events_path: PathBuf,
    /// A foreign-layout mapping (eventlab-events' `LayoutMapping` as JSON) when the file is
    /// read in place; `None` for the standard layout.
    #[serde(default)]
    pub layout: Option<serde_json::Value>,
    /// Unit of the event timestamps.
    pub time_unit: TimeUnitName,
    /// Sensor width and height.
    pub sensor: [u16; 2],
    /// Where frame generation starts, relative to the first event (the datasets' published
    /// offsets; always with a unit).
    #[serde(default)]
    pub start_offset: Option<TimeValue>,
    /// A hot-pixel list (`x, y` per line), if the dataset publishes one.
    #[serde(default)]
    pub hot_pixels_path: Option<PathBuf>,
    /// The position track, if any.
    #[serde(default)]
    pub track: Option<TrackRef>,
    /// Hex SHA-256 of the events file's content, if the plugin knows it (the host computes
    /// it otherwise).
    #[serde(default)]
    pub events_sha256: Option<String>,
}
