//! Pseudo ground truth for exactly the given places, from their timestamps and the tracks.
//!
//! Rule: each place's position is its traverse's track interpolated at the middle of the
//! place's time span; a reference place and a query place match when their positions are at
//! most `tolerance_m` apart (horizontal distance by default), or, for route-percent tracks,
//! when their route percentages differ by at most `tolerance_route_pct`. Both tolerances are
//! inclusive.
//!
//! What the original did instead, and why not: it matched route-completion percentages on
//! virtual frames built on the GPS clock, kept one positive per query and then dilated it,
//! and nearest-neighbour resized that matrix to each method's shape — an implicit time warp
//! that ignored offsets, slicing and filtering. Here the matrix is built for the places the
//! method actually scored, from their own times.
//!
//! Places the track cannot locate get no positive, never an extrapolated position: a place
//! whose mid time is before the first or after the last track sample, or inside a gap longer
//! than `max_gap_s` between two samples. They are counted in [`GtReport`].
//!
//! Cost: each place is located once (binary search on the track); the located query
//! places are bucketed in a grid of tolerance-sized cells, so each reference place is
//! compared only with the queries in the 3 x 3 cells around it. The matrix is allocated
//! zeroed and only true cells are written; rows are filled in parallel and the result does
//! not depend on the number of threads.
//!
//! Optional exclusions:
//! - Opposite heading: the heading of a place is the direction of the track's displacement
//!   over `window_s` centred on the place's time (clamped to the track). A pair whose headings
//!   differ by more than `max_difference_deg` is not a match (a car on the other side of the
//!   road, the other way round). If either heading is unknown (displacement under
//!   `min_displacement_m`, for example when stopped), the pair is kept.
//! - Loop closure: on a loop route a traverse that continues past its start re-covers the
//!   beginning, so its last stretch matches the other traverse's first stretch as well. With
//!   `exclude_loop_closure`, for each traverse the track's first sample farther than
//!   `2 * tolerance_m` from the start marks the departure, and the first later sample within
//!   `tolerance_m` of the start marks the closure; places from the closure on get no positive
//!   (counted in the report).

use eventlab_core::{Place, TimeUnit};
use eventlab_metrics::GtMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::GtError;
use crate::ticks::relative_ticks;
use crate::track::{MetricFrame, PositionTrack, Sample, TrackPositions};

/// Excluding pairs travelling in opposite directions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeadingExclusion {
    /// Pairs whose headings differ by more than this (degrees, 0..=180) are not matches.
    pub max_difference_deg: f64,
    /// Time window (seconds) centred on the place over which the heading is measured.
    pub window_s: f64,
    /// Below this displacement over the window (metres) the heading is unknown.
    pub min_displacement_m: f64,
}

impl Default for HeadingExclusion {
    fn default() -> Self {
        Self {
            max_difference_deg: 90.0,
            window_s: 2.0,
            min_displacement_m: 1.0,
        }
    }
}

/// How ground truth is built.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GtParams {
    /// Unit of the places' `t_start`/`t_end` (the tracks' units are converted to it).
    pub place_time_unit: TimeUnit,
    /// Match distance for metric tracks, metres, inclusive.
    pub tolerance_m: f64,
    /// Match distance for route-percent tracks, percentage points, inclusive.
    pub tolerance_route_pct: f64,
    /// Ignore z (GPS height is noisy; places are on the ground).
    pub horizontal_only: bool,
    /// Optional opposite-heading exclusion (metric tracks only).
    pub opposite_heading: Option<HeadingExclusion>,
    /// Optional loop-closure exclusion (metric tracks only).
    pub exclude_loop_closure: bool,
    /// Track gaps longer than this (seconds) locate nothing; `None`: no limit.
    pub max_gap_s: Option<f64>,
}

impl GtParams {
    /// Metric matching within `tolerance_m`, no exclusions.
    pub fn metric(place_time_unit: TimeUnit, tolerance_m: f64) -> Self {
        Self {
            place_time_unit,
            tolerance_m,
            tolerance_route_pct: 0.0,
            horizontal_only: true,
            opposite_heading: None,
            exclude_loop_closure: false,
            max_gap_s: None,
        }
    }

    /// Route-percent matching within `tolerance_route_pct`.
    pub fn route_percent(place_time_unit: TimeUnit, tolerance_route_pct: f64) -> Self {
        Self {
            tolerance_route_pct,
            ..Self::metric(place_time_unit, 0.0)
        }
    }

    fn validate(&self, metric: bool) -> Result<(), GtError> {
        let bad = |m: String| Err(GtError::InvalidParams(m));
        if metric && !(self.tolerance_m.is_finite() && self.tolerance_m >= 0.0) {
            return bad(format!(
                "tolerance_m must be a finite number >= 0, got {}",
                self.tolerance_m
            ));
        }
        let route_ok = self.tolerance_route_pct.is_finite() && self.tolerance_route_pct >= 0.0;
        if !metric && !route_ok {
            return bad(format!(
                "tolerance_route_pct must be a finite number >= 0, got {}",
                self.tolerance_route_pct
            ));
        }
        if let Some(g) = self.max_gap_s {
            if !(g.is_finite() && g > 0.0) {
                return bad(format!("max_gap_s must be > 0, got {g}"));
            }
        }
        if let Some(h) = &self.opposite_heading {
            if !metric {
                return bad("opposite-heading exclusion needs metric tracks; route-percent tracks have no heading".into());
            }
            if !(0.0..=180.0).contains(&h.max_difference_deg) {
                return bad(format!(
                    "max_difference_deg must be within 0..=180, got {}",
                    h.max_difference_deg
                ));
            }
            let window_ok = h.window_s.is_finite() && h.window_s > 0.0;
            let displacement_ok = h.min_displacement_m.is_finite() && h.min_displacement_m >= 0.0;
            if !(window_ok && displacement_ok) {
                return bad("heading window_s must be > 0 and min_displacement_m >= 0".into());
            }
        }
        if self.exclude_loop_closure {
            if !metric {
                return bad("loop-closure exclusion needs metric tracks".into());
            }
            if self.tolerance_m <= 0.0 {
                return bad("loop-closure exclusion needs tolerance_m > 0 (it defines leaving and returning)".into());
            }
        }
        Ok(())
    }
}

/// What the builder did, beside the matrix.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GtReport {
    /// Reference places (rows).
    pub n_ref: usize,
    /// Query places (columns).
    pub n_query: usize,
    /// Reference places before the first or after the last track sample.
    pub ref_outside_track: usize,
    /// Query places before the first or after the last track sample.
    pub query_outside_track: usize,
    /// Reference places inside a track gap longer than `max_gap_s`.
    pub ref_in_gap: usize,
    /// Query places inside a track gap longer than `max_gap_s`.
    pub query_in_gap: usize,
    /// Reference places in the loop-closure stretch.
    pub ref_loop_closure: usize,
    /// Query places in the loop-closure stretch.
    pub query_loop_closure: usize,
    /// Reference places without a known heading (heading exclusion only).
    pub ref_unknown_heading: usize,
    /// Query places without a known heading (heading exclusion only).
    pub query_unknown_heading: usize,
    /// Pairs within tolerance but excluded for opposite heading.
    pub pairs_excluded_by_heading: u64,
    /// True cells.
    pub n_positive: u64,
    /// Query columns with at least one positive.
    pub queries_with_positive: usize,
}

/// Where the track puts a place.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Located {
    At { p: Sample, heading: Option<f64> },
    Outside,
    InGap,
    LoopClosure,
}

/// Builds the [n_ref, n_query] ground truth for exactly these places.
pub fn build_ground_truth(
    ref_places: &[Place],
    ref_track: &PositionTrack,
    query_places: &[Place],
    query_track: &PositionTrack,
    params: &GtParams,
) -> Result<GtMatrix, GtError> {
    build_ground_truth_with_report(ref_places, ref_track, query_places, query_track, params)
        .map(|(gt, _)| gt)
}

/// [`build_ground_truth`] plus the counts of what could not be located or was excluded.
pub fn build_ground_truth_with_report(
    ref_places: &[Place],
    ref_track: &PositionTrack,
    query_places: &[Place],
    query_track: &PositionTrack,
    params: &GtParams,
) -> Result<(GtMatrix, GtReport), GtError> {
    ref_track.validate()?;
    query_track.validate()?;
    let query_track = comparable_query(ref_track, query_track)?;
    let metric = ref_track.frame().is_some();
    params.validate(metric)?;

    let refs = locate_all(ref_places, ref_track, params, "reference")?;
    let queries = locate_all(query_places, &query_track, params, "query")?;

    let (n_ref, n_query) = (ref_places.len(), query_places.len());
    let mut data = vec![false; n_ref * n_query];
    let tol = if metric {
        params.tolerance_m
    } else {
        params.tolerance_route_pct
    };
    let matcher = Matcher {
        tol2: tol * tol,
        max_heading: params
            .opposite_heading
            .as_ref()
            .map(|h| h.max_difference_deg),
        horizontal: params.horizontal_only,
        grid: QueryGrid::new(&queries, tol),
    };
    let query_hit: Vec<AtomicBool> = (0..n_query).map(|_| AtomicBool::new(false)).collect();
    let (heading_excluded, n_positive) = if n_query == 0 {
        (0, 0)
    } else {
        data.par_chunks_mut(n_query)
            .zip(refs.par_iter())
            .map(|(row, r)| matcher.fill_row(row, r, &query_hit))
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    };
    let gt = GtMatrix::new(n_ref, n_query, data)
        .map_err(|e| GtError::InvalidParams(format!("internal: ground truth shape: {e}")))?;

    let count = |v: &[Located], want: fn(&Located) -> bool| v.iter().filter(|l| want(l)).count();
    let unknown_heading = |v: &[Located]| {
        if params.opposite_heading.is_none() {
            0
        } else {
            v.iter()
                .filter(|l| matches!(l, Located::At { heading: None, .. }))
                .count()
        }
    };
    let report = GtReport {
        n_ref,
        n_query,
        ref_outside_track: count(&refs, |l| matches!(l, Located::Outside)),
        query_outside_track: count(&queries, |l| matches!(l, Located::Outside)),
        ref_in_gap: count(&refs, |l| matches!(l, Located::InGap)),
        query_in_gap: count(&queries, |l| matches!(l, Located::InGap)),
        ref_loop_closure: count(&refs, |l| matches!(l, Located::LoopClosure)),
        query_loop_closure: count(&queries, |l| matches!(l, Located::LoopClosure)),
        ref_unknown_heading: unknown_heading(&refs),
        query_unknown_heading: unknown_heading(&queries),
        pairs_excluded_by_heading: heading_excluded,
        n_positive,
        queries_with_positive: query_hit
            .iter()
            .filter(|h| h.load(Ordering::Relaxed))
            .count(),
    };
    Ok((gt, report))
}

/// A place reduced to what matching needs: a point (route percent in `p[0]` for
/// route-percent tracks) and a heading.
#[derive(Debug, Clone, Copy)]
struct Point {
    query: u32,
    p: [f64; 3],
    heading: Option<f64>,
}

fn point_of(sample: Sample) -> [f64; 3] {
    match sample {
        Sample::Metric(p) => p,
        Sample::Percent(v) => [v, 0.0, 0.0],
    }
}

/// The located query places bucketed in a square grid of cell size `tolerance` over (x, y),
/// so each reference place only looks at the 3 x 3 cells around it instead of every query:
/// the fill costs O(R + Q + matches) besides zeroing the matrix. Every query sits in exactly
/// one cell, so each candidate pair is examined once.
struct QueryGrid {
    cell: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<Point>>,
}

impl QueryGrid {
    fn new(queries: &[Located], tolerance: f64) -> Self {
        // A zero tolerance matches only equal points, which share a cell of any size.
        let cell = if tolerance > 0.0 { tolerance } else { 1.0 };
        let mut cells: std::collections::HashMap<(i64, i64), Vec<Point>> =
            std::collections::HashMap::new();
        for (q, l) in queries.iter().enumerate() {
            if let Located::At { p, heading } = *l {
                let p = point_of(p);
                cells.entry(Self::key(cell, p)).or_default().push(Point {
                    query: q as u32,
                    p,
                    heading,
                });
            }
        }
        Self { cell, cells }
    }

    fn key(cell: f64, p: [f64; 3]) -> (i64, i64) {
        // Float-to-int casts saturate, so far-away points cannot overflow.
        ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64)
    }
}

/// Decides matches for one reference row at a time.
struct Matcher {
    tol2: f64,
    max_heading: Option<f64>,
    horizontal: bool,
    grid: QueryGrid,
}

impl Matcher {
    /// Sets the row's true cells and marks their queries in `query_hit`; returns (pairs
    /// dropped for opposite heading, true cells set).
    fn fill_row(
        &self,
        row: &mut [bool],
        reference: &Located,
        query_hit: &[AtomicBool],
    ) -> (u64, u64) {
        let Located::At { p, heading } = *reference else {
            return (0, 0);
        };
        let a = point_of(p);
        let (cx, cy) = QueryGrid::key(self.grid.cell, a);
        let (mut excluded, mut positives) = (0, 0);
        for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                let Some(points) = self
                    .grid
                    .cells
                    .get(&(cx.saturating_add(dx), cy.saturating_add(dy)))
                else {
                    continue;
                };
                for b in points {
                    let (ex, ey) = (a[0] - b.p[0], a[1] - b.p[1]);
                    let ez = if self.horizontal { 0.0 } else { a[2] - b.p[2] };
                    if ex * ex + ey * ey + ez * ez > self.tol2 {
                        continue;
                    }
                    if let (Some(max), Some(ha), Some(hb)) = (self.max_heading, heading, b.heading)
                    {
                        if heading_difference(ha, hb) > max {
                            excluded += 1;
                            continue;
                        }
                    }
                    row[b.query as usize] = true;
                    query_hit[b.query as usize].store(true, Ordering::Relaxed);
                    positives += 1;
                }
            }
        }
        (excluded, positives)
    }
}

/// The query track in a frame comparable with the reference track's.
fn comparable_query(
    reference: &PositionTrack,
    query: &PositionTrack,
) -> Result<PositionTrack, GtError> {
    match (&reference.pos, &query.pos) {
        (TrackPositions::RoutePercent { .. }, TrackPositions::RoutePercent { .. }) => Ok(query.clone()),
        (TrackPositions::Metric { frame: rf, .. }, TrackPositions::Metric { frame: qf, .. }) => match (rf, qf) {
            (MetricFrame::Local { name: a }, MetricFrame::Local { name: b }) if a == b => Ok(query.clone()),
            (MetricFrame::Enu { origin: a }, MetricFrame::Enu { origin: b }) => {
                if a == b {
                    Ok(query.clone())
                } else {
                    query.to_enu(*a)
                }
            }
            _ => Err(GtError::IncompatibleTracks(format!(
                "the reference is in {rf:?} and the query in {qf:?}; both must be ENU, or the same local frame"
            ))),
        },
        _ => Err(GtError::IncompatibleTracks(
            "one track is metric and the other route-percent; both traverses need the same kind of ground truth".into(),
        )),
    }
}

/// Smallest angle between two headings, degrees in 0..=180.
fn heading_difference(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn locate_all(
    places: &[Place],
    track: &PositionTrack,
    params: &GtParams,
    which: &str,
) -> Result<Vec<Located>, GtError> {
    if let Some(p) = places.iter().find(|p| p.t_end < p.t_start) {
        return Err(GtError::InvalidParams(format!(
            "{which} place {} ends ({}) before it starts ({})",
            p.id, p.t_end, p.t_start
        )));
    }
    let tps = track.time_unit.ticks_per_second() as f64;
    let max_gap = params.max_gap_s.map(|s| s * tps);
    let t0 = track.t[0];
    let closure_tau = if params.exclude_loop_closure {
        loop_closure_start(track, params.tolerance_m)
    } else {
        None
    };
    let heading = params.opposite_heading.as_ref();
    Ok(places
        .par_iter()
        .map(|p| {
            let a = relative_ticks(p.t_start, params.place_time_unit, t0, track.time_unit);
            let b = relative_ticks(p.t_end, params.place_time_unit, t0, track.time_unit);
            let tau = a + (b - a) / 2.0;
            let last = (track.t[track.len() - 1] - t0) as f64;
            if !(0.0..=last).contains(&tau) {
                return Located::Outside;
            }
            if closure_tau.is_some_and(|c| tau >= c) {
                return Located::LoopClosure;
            }
            let Some(s) = track.sample(tau, max_gap) else {
                return Located::InGap;
            };
            let h = heading.and_then(|h| heading_at(track, tau, h, tps, max_gap));
            Located::At { p: s, heading: h }
        })
        .collect())
}

/// Heading in degrees (0 = +y / north, 90 = +x / east) of the displacement over the window.
fn heading_at(
    track: &PositionTrack,
    tau: f64,
    h: &HeadingExclusion,
    tps: f64,
    max_gap: Option<f64>,
) -> Option<f64> {
    let last = (track.t[track.len() - 1] - track.t[0]) as f64;
    let half = h.window_s * tps / 2.0;
    let (a, b) = ((tau - half).max(0.0), (tau + half).min(last));
    let (Some(Sample::Metric(pa)), Some(Sample::Metric(pb))) =
        (track.sample(a, max_gap), track.sample(b, max_gap))
    else {
        return None;
    };
    let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
    if dx.hypot(dy) < h.min_displacement_m.max(f64::MIN_POSITIVE) {
        return None;
    }
    Some(dx.atan2(dy).to_degrees().rem_euclid(360.0))
}

/// Track time (ticks after the first sample) from which the traverse re-covers its start.
fn loop_closure_start(track: &PositionTrack, tolerance_m: f64) -> Option<f64> {
    let TrackPositions::Metric { x, y, .. } = &track.pos else {
        return None;
    };
    let dist = |i: usize| (x[i] - x[0]).hypot(y[i] - y[0]);
    let left = (0..track.len()).find(|&i| dist(i) > 2.0 * tolerance_m)?;
    let back = (left..track.len()).find(|&i| dist(i) <= tolerance_m)?;
    Some((track.t[back] - track.t[0]) as f64)
}
