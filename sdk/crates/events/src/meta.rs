//! The standard event file's metadata and the names it is stored under.
//!
//! Layout of a standard file (format version [`FORMAT_VERSION`]):
//!
//! ```text
//! /events            group; ALL metadata attributes live here (not on the root):
//!   @eventlab_format  int64   format version (1)
//!   @time_unit        string  "ns" | "us" | "ms" | "s": the unit of `t`, never implied
//!   @width, @height   int64   sensor size in pixels
//!   @camera           string  camera model, free text ("" if unknown)
//!   @source_file      string  the recording this file was converted from ("" if none)
//!   @source_sha256    string  hex SHA-256 of that recording ("" if none)
//!   t  int64   [N]  timestamps, non-decreasing
//!   x  uint16  [N]  column, 0 <= x < width
//!   y  uint16  [N]  row, 0 <= y < height
//!   p  uint8   [N]  polarity, 0 = OFF, 1 = ON
//! ```
//!
//! Columns are chunked (2^18 events per chunk by default) and compressed with shuffle +
//! deflate level 4 by default; both are standard HDF5 filters that every HDF5 reader
//! (h5py, MATLAB, HDFView) decodes without plugins.

use eventlab_core::{SensorSize, TimeUnit};
use serde::{Deserialize, Serialize};

/// Version of the standard layout written by this crate.
pub const FORMAT_VERSION: i64 = 1;

/// Group of the event columns and of every metadata attribute.
pub const EVENTS_GROUP: &str = "events";

/// Attribute names on `/events`.
pub mod attr {
    /// Format version (int).
    pub const FORMAT: &str = "eventlab_format";
    /// Unit of `t` (string).
    pub const TIME_UNIT: &str = "time_unit";
    /// Sensor width (int).
    pub const WIDTH: &str = "width";
    /// Sensor height (int).
    pub const HEIGHT: &str = "height";
    /// Camera model (string).
    pub const CAMERA: &str = "camera";
    /// Source recording (string).
    pub const SOURCE_FILE: &str = "source_file";
    /// SHA-256 of the source recording (string).
    pub const SOURCE_SHA256: &str = "source_sha256";
}

/// What a standard event file says about its events.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventFileMeta {
    /// Unit of the timestamps.
    pub time_unit: TimeUnit,
    /// Sensor size; every event lies inside it.
    pub sensor: SensorSize,
    /// Camera model, free text (empty if unknown).
    pub camera: String,
    /// The recording this file was converted from (empty if none or unknown).
    pub source_file: String,
    /// Hex SHA-256 of that recording (empty if none or unknown).
    pub source_sha256: String,
}
