//! One integration-test binary for eventlab-groundtruth.

mod build;
mod hdf5_poses;
mod knots;
mod nmea;
mod pose_csv;
mod reference;
mod robustness;
mod track_csv;
mod tum;
mod with_metrics;

use eventlab_core::{Place, TimeUnit};
use eventlab_groundtruth::{MetricFrame, PositionTrack, TrackPositions};

/// Places `[start, start + len)` for each start (ids 0..).
pub fn places(starts: &[i64], len: i64) -> Vec<Place> {
    starts
        .iter()
        .enumerate()
        .map(|(i, &s)| Place {
            id: i as u32,
            t_start: s,
            t_end: s + len,
            n_events: 0,
        })
        .collect()
}

/// A metric track in the local frame `frame`, z = 0.
pub fn local_track(unit: TimeUnit, t: Vec<i64>, xy: &[(f64, f64)], frame: &str) -> PositionTrack {
    PositionTrack::new(
        unit,
        t,
        TrackPositions::Metric {
            frame: MetricFrame::Local { name: frame.into() },
            x: xy.iter().map(|p| p.0).collect(),
            y: xy.iter().map(|p| p.1).collect(),
            z: vec![0.0; xy.len()],
        },
    )
    .unwrap()
}
