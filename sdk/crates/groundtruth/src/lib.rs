//! eventlab-groundtruth: where each place was, and which places match.
//!
//! Why a shared crate: the ground truth decides every published number, so every method is
//! scored against the same one, built by the same code from the same inputs: the places'
//! real timestamps (from the frames the method saw) and each traverse's position track.
//!
//! Two halves:
//! - **Tracks**: one [`PositionTrack`] type (integer times with an explicit unit in the
//!   events' clock; metric positions in a named frame, or route percentages), a standard CSV
//!   file for it ([`write_track_csv`] / [`read_track_csv`]), and readers for what datasets
//!   ship: GPS NMEA ([`read_nmea`]), pose CSV with configurable columns ([`read_pose_csv`]),
//!   HDF5 poses ([`read_hdf5_poses`], NSAVP's ECEF Applanix preset), TUM / Event Camera
//!   Dataset motion capture ([`read_tum`]) and hand-timed landmark knots ([`knot_track`]).
//!   Parquet tracks are not read here: `eventlab-formats` owns parquet and can hand the
//!   columns to [`PositionTrack::new`].
//! - **Ground truth**: [`build_ground_truth`] matches places by distance (or route percent)
//!   with optional opposite-heading and loop-closure exclusion, for exactly the given places;
//!   [`gt_cache_key`] keys its cache by every input.
//!
//! The [`GtMatrix`] type itself lives in `eventlab-metrics` (its consumer), re-exported here.

#![deny(missing_docs)]

mod cache;
mod error;
pub mod geo;
mod ground_truth;
mod hdf5_poses;
mod knots;
mod nmea;
mod pose_csv;
mod ticks;
mod track;
mod track_csv;
mod tum;

pub use cache::{gt_cache_key, places_fingerprint, track_fingerprint, GT_ALGORITHM_VERSION};
pub use error::GtError;
pub use eventlab_metrics::GtMatrix;
pub use geo::Geodetic;
pub use ground_truth::{
    build_ground_truth, build_ground_truth_with_report, GtParams, GtReport, HeadingExclusion,
};
pub use hdf5_poses::{read_hdf5_poses, Hdf5Frame, Hdf5PoseSpec};
pub use knots::{knot_percents_from_times, knot_track, uniform_knot_percents};
pub use nmea::{parse_nmea, read_nmea, NmeaOptions, NmeaReport, NmeaTimeBase};
pub use pose_csv::{parse_pose_csv, read_pose_csv, CsvColumn, CsvPoseSpec, CsvPositions};
pub use ticks::parse_ticks;
pub use track::{MetricFrame, PositionTrack, TrackPositions};
pub use track_csv::{parse_track_csv, read_track_csv, write_track_csv};
pub use tum::{parse_tum, read_tum, TumOptions};
