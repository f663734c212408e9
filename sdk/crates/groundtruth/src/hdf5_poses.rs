//! Pose tracks stored in HDF5, by declared dataset paths.
//!
//! Why declared paths instead of the original's dataset-scoring heuristics: a track read from
//! the wrong dataset, or with a guessed unit, yields plausible but wrong ground truth. The
//! dataset plugin names the time dataset and its unit and the position dataset and its
//! frame; NSAVP's Applanix file, for example, is
//! `/pose_base_link/timestamps` (u64, TAI ns, the events' clock) and
//! `/pose_base_link/positions` (N x 3 f64, ECEF metres), which [`Hdf5PoseSpec::nsavp`]
//! spells out. ECEF and geodetic positions become ENU around the first sample (or a given
//! origin).

use std::path::Path;

use eventlab_core::TimeUnit;
use hdf5::types::TypeDescriptor;
use serde::{Deserialize, Serialize};

use crate::error::GtError;
use crate::geo::{ecef_to_enu, ecef_to_geodetic, geodetic_to_enu, Geodetic};
use crate::pose_csv::enu_positions;
use crate::track::{MetricFrame, PositionTrack, TrackPositions};

/// The frame of the position dataset's columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Hdf5Frame {
    /// Columns x, y (and z if N x 3) in metres of a local frame.
    Local {
        /// The frame's name.
        name: String,
    },
    /// Columns ECEF x, y, z in metres.
    Ecef,
    /// Columns latitude, longitude (degrees) and optionally height (m).
    Geodetic,
}

/// Where the track lives inside an HDF5 file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hdf5PoseSpec {
    /// 1-D time dataset (integer or float).
    pub time_dataset: String,
    /// Unit of the stored times.
    pub time_unit_in_file: TimeUnit,
    /// Unit of the track's times.
    pub time_unit: TimeUnit,
    /// Added to every time (ticks of `time_unit`) to reach the event clock.
    pub time_offset: i64,
    /// N x 2 or N x 3 float position dataset.
    pub position_dataset: String,
    /// Frame of the position columns.
    pub frame: Hdf5Frame,
    /// ENU origin for ECEF/geodetic positions; `None` uses the first sample.
    pub origin: Option<Geodetic>,
}

impl Hdf5PoseSpec {
    /// NSAVP's `<seq>_applanix.h5`: TAI nanoseconds (the events' clock), ECEF positions.
    pub fn nsavp(time_unit: TimeUnit) -> Self {
        Self {
            time_dataset: "/pose_base_link/timestamps".into(),
            time_unit_in_file: TimeUnit::Ns,
            time_unit,
            time_offset: 0,
            position_dataset: "/pose_base_link/positions".into(),
            frame: Hdf5Frame::Ecef,
            origin: None,
        }
    }
}

/// Reads a pose track from an HDF5 file.
pub fn read_hdf5_poses(path: &Path, spec: &Hdf5PoseSpec) -> Result<PositionTrack, GtError> {
    let h5err = |what: &str, e: hdf5::Error| GtError::Hdf5 {
        path: path.to_path_buf(),
        what: what.to_string(),
        reason: e.to_string(),
    };
    let bad = |reason: String| GtError::BadFile {
        path: path.to_path_buf(),
        reason,
    };
    let file = hdf5::File::open(path).map_err(|e| h5err("open", e))?;

    let tds = file
        .dataset(&spec.time_dataset)
        .map_err(|e| h5err(&format!("dataset {}", spec.time_dataset), e))?;
    let n = tds.size();
    if tds.ndim() != 1 {
        return Err(bad(format!(
            "{} must be 1-D, its shape is {:?}",
            spec.time_dataset,
            tds.shape()
        )));
    }
    let tdesc = tds
        .dtype()
        .and_then(|d| d.to_descriptor())
        .map_err(|e| h5err(&format!("dtype of {}", spec.time_dataset), e))?;
    let per_tick_to = spec.time_unit.ticks_per_second() as i128;
    let per_tick_from = spec.time_unit_in_file.ticks_per_second() as i128;
    let scale_int = |v: i128| -> Option<i64> {
        // Round half away from zero, exact.
        let num = v * per_tick_to;
        let q = if num >= 0 {
            (num + per_tick_from / 2) / per_tick_from
        } else {
            (num - per_tick_from / 2) / per_tick_from
        };
        i64::try_from(q).ok()?.checked_add(spec.time_offset)
    };
    let times: Vec<Option<i64>> = match tdesc {
        TypeDescriptor::Unsigned(_) => tds
            .read_raw::<u64>()
            .map_err(|e| h5err("read times", e))?
            .into_iter()
            .map(|v| scale_int(v as i128))
            .collect(),
        TypeDescriptor::Integer(_) => tds
            .read_raw::<i64>()
            .map_err(|e| h5err("read times", e))?
            .into_iter()
            .map(|v| scale_int(v as i128))
            .collect(),
        TypeDescriptor::Float(_) => tds
            .read_raw::<f64>()
            .map_err(|e| h5err("read times", e))?
            .into_iter()
            .map(|v| {
                let ticks = v * per_tick_to as f64 / per_tick_from as f64;
                (ticks.is_finite() && ticks.abs() < 9.0e18)
                    .then(|| ticks.round() as i64)
                    .and_then(|t| t.checked_add(spec.time_offset))
            })
            .collect(),
        other => {
            return Err(bad(format!(
                "{} has type {other:?}, expected integers or floats",
                spec.time_dataset
            )))
        }
    };
    let mut t = Vec::with_capacity(n);
    for (i, v) in times.into_iter().enumerate() {
        t.push(v.ok_or_else(|| {
            bad(format!(
                "time {i} of {} is not representable in {}",
                spec.time_dataset, spec.time_unit
            ))
        })?);
    }

    let pds = file
        .dataset(&spec.position_dataset)
        .map_err(|e| h5err(&format!("dataset {}", spec.position_dataset), e))?;
    let shape = pds.shape();
    if shape.len() != 2 || !(shape[1] == 2 || shape[1] == 3) || shape[0] != n {
        return Err(bad(format!(
            "{} must be {n} x 2 or {n} x 3 to match {}, its shape is {shape:?}",
            spec.position_dataset, spec.time_dataset
        )));
    }
    let cols = shape[1];
    let flat = pds
        .read_raw::<f64>()
        .map_err(|e| h5err(&format!("read {}", spec.position_dataset), e))?;
    if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!(
            "{} row {} holds a non-finite value",
            spec.position_dataset,
            i / cols
        )));
    }
    let col = |k: usize| -> Vec<f64> {
        (0..n)
            .map(|i| if k < cols { flat[i * cols + k] } else { 0.0 })
            .collect()
    };
    let (a, b, c) = (col(0), col(1), col(2));
    if n == 0 {
        return Err(bad(format!("{} is empty", spec.time_dataset)));
    }
    let pos = match &spec.frame {
        Hdf5Frame::Local { name } => TrackPositions::Metric {
            frame: MetricFrame::Local { name: name.clone() },
            x: a,
            y: b,
            z: c,
        },
        Hdf5Frame::Ecef => {
            if cols != 3 {
                return Err(bad(format!(
                    "ECEF positions need 3 columns, {} has {cols}",
                    spec.position_dataset
                )));
            }
            let origin = spec
                .origin
                .unwrap_or_else(|| ecef_to_geodetic([a[0], b[0], c[0]]));
            enu_positions(
                (0..n).map(|i| ecef_to_enu([a[i], b[i], c[i]], origin)),
                origin,
            )
        }
        Hdf5Frame::Geodetic => {
            let geo = |i: usize| Geodetic {
                lat_deg: a[i],
                lon_deg: b[i],
                height_m: c[i],
            };
            let origin = spec.origin.unwrap_or_else(|| geo(0));
            enu_positions((0..n).map(|i| geodetic_to_enu(geo(i), origin)), origin)
        }
    };
    PositionTrack::new(spec.time_unit, t, pos).map_err(|e| bad(e.to_string()))
}
