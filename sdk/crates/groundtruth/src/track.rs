//! The one position-track type every reader produces and the ground truth consumes.
//!
//! Why one type: datasets locate their traverses in many ways (GPS NMEA, odometry, ECEF
//! poses, motion capture, hand-timed landmarks). Each reader converts to [`PositionTrack`]:
//! integer timestamps with an explicit unit, in the same clock as the traverse's events (the
//! reader applies the dataset's offset), and either metric positions in a named frame or
//! route-completion percentages. The ground-truth builder then needs to know nothing about
//! where a track came from.

use eventlab_core::TimeUnit;
use serde::{Deserialize, Serialize};

use crate::error::GtError;
use crate::geo::{ecef_to_enu, enu_to_ecef, Geodetic};

/// The frame metric positions are expressed in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum MetricFrame {
    /// A local frame known only by name (odometry `map`, motion-capture room, synthetic
    /// world). Two tracks are comparable only if the names are equal.
    Local {
        /// The frame's name.
        name: String,
    },
    /// East-North-Up metres around a WGS84 origin. Tracks around different origins are
    /// re-projected before comparison.
    Enu {
        /// The origin of the frame.
        origin: Geodetic,
    },
}

impl MetricFrame {
    /// The default local frame name of files that do not declare one.
    pub const DEFAULT_LOCAL: &'static str = "local";

    /// `Local { name: "local" }`.
    pub fn default_local() -> Self {
        MetricFrame::Local {
            name: Self::DEFAULT_LOCAL.into(),
        }
    }
}

/// Positions of a track, one per timestamp.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TrackPositions {
    /// Metric positions (metres). In ENU frames x = east, y = north, z = up.
    Metric {
        /// Their frame.
        frame: MetricFrame,
        /// x per sample.
        x: Vec<f64>,
        /// y per sample.
        y: Vec<f64>,
        /// z per sample.
        z: Vec<f64>,
    },
    /// Route completion in percent (0 at the route's start, 100 at its end), for datasets
    /// whose only ground truth is hand-timed landmarks.
    RoutePercent {
        /// Percent per sample.
        pct: Vec<f64>,
    },
}

/// A traverse's position over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionTrack {
    /// Unit of `t`.
    pub time_unit: TimeUnit,
    /// Strictly increasing sample times, in the traverse's event clock.
    pub t: Vec<i64>,
    /// Positions, one per entry of `t`.
    pub pos: TrackPositions,
}

/// A position read off a track at some time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Sample {
    Metric([f64; 3]),
    Percent(f64),
}

impl PositionTrack {
    /// Builds and validates a track.
    pub fn new(time_unit: TimeUnit, t: Vec<i64>, pos: TrackPositions) -> Result<Self, GtError> {
        let track = Self { time_unit, t, pos };
        track.validate()?;
        Ok(track)
    }

    /// Checks: at least one sample, equal lengths, strictly increasing times, finite values.
    pub fn validate(&self) -> Result<(), GtError> {
        let n = self.t.len();
        if n == 0 {
            return Err(GtError::InvalidTrack("the track has no samples".into()));
        }
        if let Some(i) = self.t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(GtError::InvalidTrack(format!(
                "times must strictly increase: sample {} ({} {}) is not after sample {} ({} {})",
                i + 1,
                self.t[i + 1],
                self.time_unit,
                i,
                self.t[i],
                self.time_unit
            )));
        }
        let columns: Vec<(&str, &Vec<f64>)> = match &self.pos {
            TrackPositions::Metric { x, y, z, .. } => vec![("x", x), ("y", y), ("z", z)],
            TrackPositions::RoutePercent { pct } => vec![("route_pct", pct)],
        };
        for (name, col) in columns {
            if col.len() != n {
                return Err(GtError::InvalidTrack(format!(
                    "{} times but {} {name} values",
                    n,
                    col.len()
                )));
            }
            if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                return Err(GtError::InvalidTrack(format!(
                    "{name} of sample {i} is {}",
                    col[i]
                )));
            }
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples (never true for a validated track).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// First and last sample time.
    pub fn span(&self) -> (i64, i64) {
        (
            self.t.first().copied().unwrap_or(0),
            self.t.last().copied().unwrap_or(0),
        )
    }

    /// The metric frame, if the positions are metric.
    pub fn frame(&self) -> Option<&MetricFrame> {
        match &self.pos {
            TrackPositions::Metric { frame, .. } => Some(frame),
            TrackPositions::RoutePercent { .. } => None,
        }
    }

    /// The same track with its times shifted by `offset` ticks (the dataset's clock
    /// alignment).
    pub fn shifted(mut self, offset: i64) -> Result<Self, GtError> {
        for t in &mut self.t {
            *t = t.checked_add(offset).ok_or_else(|| {
                GtError::InvalidTrack(format!("time {t} + offset {offset} overflows i64"))
            })?;
        }
        Ok(self)
    }

    /// The same track expressed in ENU around `origin` (re-projection through ECEF). Only
    /// ENU tracks can be re-projected; a local frame has no known relation to the Earth.
    pub fn to_enu(&self, origin: Geodetic) -> Result<Self, GtError> {
        let TrackPositions::Metric { frame, x, y, z } = &self.pos else {
            return Err(GtError::IncompatibleTracks(
                "a route-percent track has no metric frame".into(),
            ));
        };
        let MetricFrame::Enu { origin: from } = frame else {
            return Err(GtError::IncompatibleTracks(format!(
                "a track in {frame:?} cannot be re-projected to ENU"
            )));
        };
        let (mut nx, mut ny, mut nz) = (
            Vec::with_capacity(x.len()),
            Vec::with_capacity(x.len()),
            Vec::with_capacity(x.len()),
        );
        for i in 0..x.len() {
            let p = ecef_to_enu(enu_to_ecef([x[i], y[i], z[i]], *from), origin);
            nx.push(p[0]);
            ny.push(p[1]);
            nz.push(p[2]);
        }
        Ok(Self {
            time_unit: self.time_unit,
            t: self.t.clone(),
            pos: TrackPositions::Metric {
                frame: MetricFrame::Enu { origin },
                x: nx,
                y: ny,
                z: nz,
            },
        })
    }

    /// Position at `tau` track ticks after the first sample, linearly interpolated. `None`
    /// outside `[first, last]` (never extrapolated) or strictly inside a gap longer than
    /// `max_gap` ticks between two samples.
    pub(crate) fn sample(&self, tau: f64, max_gap: Option<f64>) -> Option<Sample> {
        let t0 = self.t[0];
        let rel = |i: usize| (self.t[i] - t0) as f64;
        let last = self.t.len() - 1;
        if !(tau >= 0.0 && tau <= rel(last)) {
            return None;
        }
        // First sample strictly after tau, clamped so (i - 1, i) is a segment.
        let i = self
            .t
            .partition_point(|&t| ((t - t0) as f64) <= tau)
            .clamp(1, last.max(1));
        let (a, b) = if last == 0 { (0, 0) } else { (i - 1, i) };
        let span = rel(b) - rel(a);
        // Exactly on a sample the position is known, whatever the gap next to it.
        let on_sample = tau == rel(a) || tau == rel(b);
        if let Some(gap) = max_gap {
            if span > gap && !on_sample {
                return None;
            }
        }
        let f = if span > 0.0 {
            ((tau - rel(a)) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |v: &[f64]| v[a] + (v[b] - v[a]) * f;
        Some(match &self.pos {
            TrackPositions::Metric { x, y, z, .. } => Sample::Metric([lerp(x), lerp(y), lerp(z)]),
            TrackPositions::RoutePercent { pct } => Sample::Percent(lerp(pct)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metric(t: Vec<i64>, x: Vec<f64>) -> PositionTrack {
        let n = x.len();
        PositionTrack::new(
            TimeUnit::Ms,
            t,
            TrackPositions::Metric {
                frame: MetricFrame::default_local(),
                x,
                y: vec![0.0; n],
                z: vec![0.0; n],
            },
        )
        .unwrap()
    }

    #[test]
    fn validation_names_the_problem() {
        let pos = |n| TrackPositions::RoutePercent { pct: vec![0.0; n] };
        let err = PositionTrack::new(TimeUnit::Us, vec![0, 5, 5], pos(3))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("sample 2 (5 us) is not after sample 1"),
            "{err}"
        );
        let err = PositionTrack::new(TimeUnit::Us, vec![0, 5], pos(3))
            .unwrap_err()
            .to_string();
        assert!(err.contains("2 times but 3 route_pct"), "{err}");
        assert!(PositionTrack::new(TimeUnit::Us, vec![], pos(0)).is_err());
        let bad = TrackPositions::RoutePercent {
            pct: vec![0.0, f64::NAN],
        };
        assert!(PositionTrack::new(TimeUnit::Us, vec![0, 1], bad)
            .unwrap_err()
            .to_string()
            .contains("NaN"));
    }

    #[test]
    fn sampling_interpolates_and_never_extrapolates() {
        let tr = metric(vec![100, 200, 400], vec![0.0, 10.0, 30.0]);
        assert_eq!(tr.sample(0.0, None), Some(Sample::Metric([0.0, 0.0, 0.0])));
        assert_eq!(tr.sample(50.0, None), Some(Sample::Metric([5.0, 0.0, 0.0])));
        assert_eq!(
            tr.sample(100.0, None),
            Some(Sample::Metric([10.0, 0.0, 0.0]))
        );
        assert_eq!(
            tr.sample(200.0, None),
            Some(Sample::Metric([20.0, 0.0, 0.0]))
        );
        assert_eq!(
            tr.sample(300.0, None),
            Some(Sample::Metric([30.0, 0.0, 0.0]))
        );
        assert_eq!(tr.sample(-0.5, None), None);
        assert_eq!(tr.sample(300.5, None), None);
        // The second segment is 200 ticks long: a 150-tick gap limit refuses it, except at
        // its end samples.
        assert_eq!(tr.sample(250.0, Some(150.0)), None);
        assert_eq!(
            tr.sample(100.0, Some(150.0)),
            Some(Sample::Metric([10.0, 0.0, 0.0]))
        );
        assert_eq!(
            tr.sample(300.0, Some(150.0)),
            Some(Sample::Metric([30.0, 0.0, 0.0]))
        );
        assert!(tr.sample(50.0, Some(150.0)).is_some());
        let single = metric(vec![7], vec![3.0]);
        assert_eq!(
            single.sample(0.0, None),
            Some(Sample::Metric([3.0, 0.0, 0.0]))
        );
        assert_eq!(single.sample(1.0, None), None);
    }
}
