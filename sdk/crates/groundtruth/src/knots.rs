//! Hand-timed landmark knots to a route-percent track (QCR-Event-VPR).
//!
//! QCR-Event-VPR has no GPS: for each traverse, the times (seconds from the traverse's start)
//! at which the robot passed 11 landmarks were noted by hand. Landmark `i` is the same
//! physical place in every traverse, so each knot gets the same route percentage in every
//! traverse, and positions between knots are interpolated linearly in time.
//!
//! Which percentage a landmark gets is the dataset's choice, made once for all traverses:
//! [`knot_percents_from_times`] places them as a nominal traverse at constant speed would
//! (percent of that traverse's duration), [`uniform_knot_percents`] spaces them evenly. The
//! original computed `interp1d(knots, 100 * knots / knots[-1])`, which equals
//! `100 * t / t_last` for every t: each traverse was mapped proportionally to its own
//! duration and the intermediate landmarks had no effect at all.

use eventlab_core::TimeUnit;

use crate::error::GtError;
use crate::ticks::parse_ticks;
use crate::track::{PositionTrack, TrackPositions};

/// Percentages of a nominal traverse at constant speed: `100 * t_i / t_last` (relative to
/// `t_0`).
pub fn knot_percents_from_times(nominal_knot_times_s: &[f64]) -> Result<Vec<f64>, GtError> {
    check_knot_times(nominal_knot_times_s)?;
    let t0 = nominal_knot_times_s[0];
    let total = nominal_knot_times_s[nominal_knot_times_s.len() - 1] - t0;
    Ok(nominal_knot_times_s
        .iter()
        .map(|t| 100.0 * (t - t0) / total)
        .collect())
}

/// `n` percentages evenly spaced from 0 to 100.
pub fn uniform_knot_percents(n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![0.0],
        _ => (0..n).map(|i| 100.0 * i as f64 / (n - 1) as f64).collect(),
    }
}

fn check_knot_times(times: &[f64]) -> Result<(), GtError> {
    if times.len() < 2 {
        return Err(GtError::InvalidTrack(format!(
            "need at least 2 knot times, got {}",
            times.len()
        )));
    }
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return Err(GtError::InvalidTrack(format!(
            "knot time {i} is {}",
            times[i]
        )));
    }
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(GtError::InvalidTrack(format!(
            "knot times must strictly increase: knot {} ({} s) is not after knot {i} ({} s)",
            i + 1,
            times[i + 1],
            times[i]
        )));
    }
    Ok(())
}

/// The route-percent track of one traverse: knot `i` at `knot_times_s[i]` seconds after the
/// traverse's time origin `origin` (ticks of `time_unit`, in the event clock) is at
/// `knot_percents[i]`.
pub fn knot_track(
    knot_times_s: &[f64],
    knot_percents: &[f64],
    time_unit: TimeUnit,
    origin: i64,
) -> Result<PositionTrack, GtError> {
    check_knot_times(knot_times_s)?;
    if knot_percents.len() != knot_times_s.len() {
        return Err(GtError::InvalidTrack(format!(
            "{} knot times but {} knot percentages",
            knot_times_s.len(),
            knot_percents.len()
        )));
    }
    if let Some(i) = knot_percents.windows(2).position(|w| w[1] < w[0]) {
        return Err(GtError::InvalidTrack(format!(
            "knot percentages must not decrease (knot {})",
            i + 1
        )));
    }
    let mut t = Vec::with_capacity(knot_times_s.len());
    for &s in knot_times_s {
        // Through the decimal text so 101.5 s is exactly 101_500_000 us.
        let ticks = parse_ticks(&format!("{s}"), TimeUnit::S, time_unit)
            .and_then(|v| v.checked_add(origin))
            .ok_or_else(|| {
                GtError::InvalidTrack(format!("knot time {s} s does not fit in {time_unit}"))
            })?;
        t.push(ticks);
    }
    PositionTrack::new(
        time_unit,
        t,
        TrackPositions::RoutePercent {
            pct: knot_percents.to_vec(),
        },
    )
}
