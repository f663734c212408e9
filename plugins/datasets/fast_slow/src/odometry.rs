//! The odometry parquet (`t` ROS seconds, `x`, `y` metres) to a position track.
//!
//! eventlab-groundtruth reads pose tables from CSV; this dataset publishes them as parquet,
//! so the three columns are read here with parquet's record API (no arrow). Rows whose time
//! does not increase (the robot logs a pose per /tf message; repeated stamps occur) are
//! dropped and counted, since a track's times must strictly increase.

use std::path::Path;

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{MetricFrame, PositionTrack, TrackPositions};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

use crate::params::OdometryColumns;

/// What was read.
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    /// The track, µs on the event clock.
    pub track: PositionTrack,
    /// Rows dropped for a non-increasing time.
    pub dropped: usize,
}

fn number(field: &Field) -> Option<f64> {
    match field {
        Field::Double(v) => Some(*v),
        Field::Float(v) => Some(f64::from(*v)),
        Field::Long(v) => Some(*v as f64),
        Field::Int(v) => Some(f64::from(*v)),
        _ => None,
    }
}

/// Reads `path`; times become `round(t * 1e6) + offset_us`.
pub fn read_odometry(
    path: &Path,
    cols: &OdometryColumns,
    offset_us: f64,
) -> Result<Odometry, String> {
    let at = |what: String| format!("{}: {what}", path.display());
    let file = std::fs::File::open(path).map_err(|e| at(e.to_string()))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| at(format!("not a parquet file: {e}")))?;
    let rows = reader.get_row_iter(None).map_err(|e| at(e.to_string()))?;
    let (mut t, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
    let mut dropped = 0;
    for (i, row) in rows.enumerate() {
        let row = row.map_err(|e| at(format!("row {i}: {e}")))?;
        let (mut rt, mut rx, mut ry) = (None, None, None);
        for (name, field) in row.get_column_iter() {
            if *name == cols.t {
                rt = number(field);
            } else if *name == cols.x {
                rx = number(field);
            } else if *name == cols.y {
                ry = number(field);
            }
        }
        let (Some(rt), Some(rx), Some(ry)) = (rt, rx, ry) else {
            let names: Vec<String> = row.get_column_iter().map(|(n, _)| n.clone()).collect();
            return Err(at(format!(
                "row {i} lacks a numeric {:?}, {:?} or {:?} column (it has: {})",
                cols.t,
                cols.x,
                cols.y,
                names.join(", ")
            )));
        };
        let us = rt * 1e6 + offset_us;
        if !(us.is_finite() && us.abs() < 9e18 && rx.is_finite() && ry.is_finite()) {
            return Err(at(format!("row {i} has a non-finite or too large value")));
        }
        let us = us.round() as i64;
        if t.last().is_some_and(|&last| us <= last) {
            dropped += 1;
            continue;
        }
        t.push(us);
        x.push(rx);
        y.push(ry);
    }
    if t.is_empty() {
        return Err(at("no odometry rows".into()));
    }
    let z = vec![0.0; x.len()];
    let pos = TrackPositions::Metric {
        frame: MetricFrame::Local { name: "map".into() },
        x,
        y,
        z,
    };
    let track = PositionTrack::new(TimeUnit::Us, t, pos).map_err(|e| at(e.to_string()))?;
    Ok(Odometry { track, dropped })
}
