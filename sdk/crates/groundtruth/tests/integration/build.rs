//! Hand-computed ground-truth cases: tolerance boundary, units, out-of-span places, heading
//! and loop-closure exclusion, frames, cache keys.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::geo::{ecef_to_enu, enu_to_ecef};
use eventlab_groundtruth::{
    build_ground_truth, build_ground_truth_with_report, gt_cache_key, Geodetic, GtError, GtParams,
    HeadingExclusion, MetricFrame, PositionTrack, TrackPositions,
};

use crate::{local_track, places};

/// East along y = 0 at 1 m/s from x = 0 at t = 0 s to x = 100 at t = 100 s, one sample per
/// second (ms ticks), so positions at half seconds are exact binary fractions.
fn eastward() -> PositionTrack {
    let xy: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64, 0.0)).collect();
    local_track(
        TimeUnit::Ms,
        (0..=100).map(|i| i * 1000).collect(),
        &xy,
        "world",
    )
}

/// The same road walked west: x = 100 at t = 0 to x = 0 at t = 100 s.
fn westward() -> PositionTrack {
    let xy: Vec<(f64, f64)> = (0..=100).map(|i| (100.0 - i as f64, 0.0)).collect();
    local_track(
        TimeUnit::Ms,
        (0..=100).map(|i| i * 1000).collect(),
        &xy,
        "world",
    )
}

fn rows(gt: &eventlab_groundtruth::GtMatrix) -> Vec<Vec<u8>> {
    (0..gt.n_ref)
        .map(|r| (0..gt.n_query).map(|q| gt.get(r, q) as u8).collect())
        .collect()
}

#[test]
fn tolerance_is_inclusive_at_the_boundary() {
    // Reference places (1 s long, us) centred at 10.5, 20.5, 30.5 s -> x = 10.5, 20.5, 30.5 m.
    // Query places centred at 15.5 and 25.50001 s -> x = 15.5 and 25.50001 m.
    // Tolerance 5 m: |10.5 - 15.5| = 5 (match, inclusive), |20.5 - 15.5| = 5 (match),
    // |20.5 - 25.50001| = 5.00001 (no), |30.5 - 25.50001| = 4.99999 (match).
    let r = places(&[10_000_000, 20_000_000, 30_000_000], 1_000_000);
    let q = places(&[15_000_000, 25_000_010], 1_000_000);
    let params = GtParams::metric(TimeUnit::Us, 5.0);
    let (gt, report) =
        build_ground_truth_with_report(&r, &eastward(), &q, &eastward(), &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1, 0], vec![1, 0], vec![0, 1]]);
    assert_eq!((report.n_positive, report.queries_with_positive), (3, 2));
    assert_eq!(report.ref_outside_track + report.query_outside_track, 0);
}

#[test]
fn track_unit_is_converted_to_the_place_unit() {
    // The same places in ns against the ms track give the same matrix.
    let r = places(
        &[10_000_000_000, 20_000_000_000, 30_000_000_000],
        1_000_000_000,
    );
    let q = places(&[15_000_000_000, 25_000_010_000], 1_000_000_000);
    let gt = build_ground_truth(
        &r,
        &eastward(),
        &q,
        &eastward(),
        &GtParams::metric(TimeUnit::Ns, 5.0),
    )
    .unwrap();
    assert_eq!(rows(&gt), vec![vec![1, 0], vec![1, 0], vec![0, 1]]);
}

#[test]
fn places_outside_the_track_get_no_positive_and_are_counted() {
    // Track covers 0..100 s. Query places centred at -0.5 s (before), 99.5 s (inside),
    // 100.5 s (after). Reference place at 99.5 s matches only the inside query.
    let r = places(&[99_000], 1_000);
    let q = places(&[-1_000, 99_000, 100_000], 1_000);
    let (gt, report) = build_ground_truth_with_report(
        &r,
        &eastward(),
        &q,
        &eastward(),
        &GtParams::metric(TimeUnit::Ms, 1000.0),
    )
    .unwrap();
    assert_eq!(rows(&gt), vec![vec![0, 1, 0]]);
    assert_eq!(report.query_outside_track, 2);
    assert_eq!(report.ref_outside_track, 0);
}

#[test]
fn long_track_gaps_locate_nothing() {
    // Samples at 0, 1, 11 s: the 10 s gap exceeds max_gap_s = 5.
    let tr = local_track(
        TimeUnit::Ms,
        vec![0, 1_000, 11_000],
        &[(0.0, 0.0), (1.0, 0.0), (11.0, 0.0)],
        "world",
    );
    let q = places(&[0, 5_000], 1_000); // centres 0.5 s (fine), 5.5 s (in the gap)
    let mut params = GtParams::metric(TimeUnit::Ms, 100.0);
    params.max_gap_s = Some(5.0);
    let (gt, report) = build_ground_truth_with_report(&q, &tr, &q, &tr, &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1, 0], vec![0, 0]]);
    assert_eq!((report.ref_in_gap, report.query_in_gap), (1, 1));
}

#[test]
fn opposite_heading_is_excluded_when_asked() {
    // Reference eastward, query westward on the same road. Place centres: ref at 40.5 s
    // (x = 40.5), query at 59.5 s (x = 100 - 59.5 = 40.5): same spot, opposite directions.
    let r = places(&[40_000], 1_000);
    let q = places(&[59_000], 1_000);
    let mut params = GtParams::metric(TimeUnit::Ms, 2.0);
    let gt = build_ground_truth(&r, &eastward(), &q, &westward(), &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1]]);
    params.opposite_heading = Some(HeadingExclusion::default());
    let (gt, report) =
        build_ground_truth_with_report(&r, &eastward(), &q, &westward(), &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![0]]);
    assert_eq!(report.pairs_excluded_by_heading, 1);
    // Same direction is kept (headings 90 and 90).
    let gt = build_ground_truth(&r, &eastward(), &r, &eastward(), &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1]]);
}

#[test]
fn a_stationary_place_has_no_heading_and_is_kept() {
    // The query stands still at x = 40.5 for the whole track: heading unknown -> kept.
    let still = local_track(
        TimeUnit::Ms,
        vec![0, 100_000],
        &[(40.5, 0.0), (40.5, 0.0)],
        "world",
    );
    let r = places(&[40_000], 1_000);
    let q = places(&[10_000], 1_000);
    let mut params = GtParams::metric(TimeUnit::Ms, 2.0);
    params.opposite_heading = Some(HeadingExclusion::default());
    let (gt, report) =
        build_ground_truth_with_report(&r, &eastward(), &q, &still, &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1]]);
    assert_eq!(report.query_unknown_heading, 1);
}

#[test]
fn loop_closure_places_are_excluded_when_asked() {
    // A 100 m square loop at 1 m/s: (0,0) -> (100,0) at 100 s -> (100,100) at 200 s ->
    // (0,100) at 300 s -> (0,0) at 400 s -> continues to (50,0) at 450 s.
    // Tolerance 10 m: departure at the first sample farther than 20 m from the start (t=100 s),
    // closure at the first later sample within 10 m (t=400 s). Places centred at >= 400 s are
    // excluded. A query at 5.5 s (x = 5.5) matches reference places at 5.5 s and at 405.5 s
    // (x = 5.5 again) without the exclusion, only the first with it.
    let t = vec![0, 100_000, 200_000, 300_000, 400_000, 450_000];
    let xy = [
        (0.0, 0.0),
        (100.0, 0.0),
        (100.0, 100.0),
        (0.0, 100.0),
        (0.0, 0.0),
        (50.0, 0.0),
    ];
    let lap = local_track(TimeUnit::Ms, t, &xy, "world");
    let r = places(&[5_000, 405_000], 1_000);
    let q = places(&[5_000], 1_000);
    let mut params = GtParams::metric(TimeUnit::Ms, 10.0);
    let gt = build_ground_truth(&r, &lap, &q, &lap, &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1], vec![1]]);
    params.exclude_loop_closure = true;
    let (gt, report) = build_ground_truth_with_report(&r, &lap, &q, &lap, &params).unwrap();
    assert_eq!(rows(&gt), vec![vec![1], vec![0]]);
    assert_eq!((report.ref_loop_closure, report.query_loop_closure), (1, 0));
}

#[test]
fn horizontal_distance_ignores_height_unless_asked() {
    let r_tr = PositionTrack::new(
        TimeUnit::S,
        vec![0, 10],
        TrackPositions::Metric {
            frame: MetricFrame::Local { name: "w".into() },
            x: vec![0.0, 0.0],
            y: vec![0.0, 0.0],
            z: vec![0.0, 0.0],
        },
    )
    .unwrap();
    let q_tr = PositionTrack::new(
        TimeUnit::S,
        vec![0, 10],
        TrackPositions::Metric {
            frame: MetricFrame::Local { name: "w".into() },
            x: vec![3.0, 3.0],
            y: vec![0.0, 0.0],
            z: vec![4.0, 4.0],
        },
    )
    .unwrap();
    let p = places(&[4], 2);
    // Horizontal 3 m; 3-D 5 m.
    let mut params = GtParams::metric(TimeUnit::S, 4.0);
    assert!(build_ground_truth(&p, &r_tr, &p, &q_tr, &params)
        .unwrap()
        .get(0, 0));
    params.horizontal_only = false;
    assert!(!build_ground_truth(&p, &r_tr, &p, &q_tr, &params)
        .unwrap()
        .get(0, 0));
    params.tolerance_m = 5.0;
    assert!(build_ground_truth(&p, &r_tr, &p, &q_tr, &params)
        .unwrap()
        .get(0, 0));
}

#[test]
fn enu_tracks_around_different_origins_are_reprojected() {
    // The same physical eastward line, expressed around two origins 500 m apart.
    let o1 = Geodetic {
        lat_deg: -27.47,
        lon_deg: 153.02,
        height_m: 10.0,
    };
    let shift = enu_to_ecef([500.0, 0.0, 0.0], o1);
    let o2 = eventlab_groundtruth::geo::ecef_to_geodetic(shift);
    let line = |origin: Geodetic| {
        let pts: Vec<[f64; 3]> = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]]
            .iter()
            .map(|p| ecef_to_enu(enu_to_ecef(*p, o1), origin))
            .collect();
        PositionTrack::new(
            TimeUnit::S,
            vec![0, 100],
            TrackPositions::Metric {
                frame: MetricFrame::Enu { origin },
                x: pts.iter().map(|p| p[0]).collect(),
                y: pts.iter().map(|p| p[1]).collect(),
                z: pts.iter().map(|p| p[2]).collect(),
            },
        )
        .unwrap()
    };
    let p = places(&[10, 50, 90], 1);
    let params = GtParams::metric(TimeUnit::S, 1.0);
    let same = build_ground_truth(&p, &line(o1), &p, &line(o1), &params).unwrap();
    let moved = build_ground_truth(&p, &line(o1), &p, &line(o2), &params).unwrap();
    assert_eq!(
        rows(&same),
        vec![vec![1, 0, 0], vec![0, 1, 0], vec![0, 0, 1]]
    );
    assert_eq!(same, moved);
}

#[test]
fn incompatible_tracks_and_bad_params_are_errors() {
    let p = places(&[10_000], 1_000);
    let other = local_track(
        TimeUnit::Ms,
        vec![0, 100_000],
        &[(0.0, 0.0), (1.0, 0.0)],
        "mocap",
    );
    let err = build_ground_truth(
        &p,
        &eastward(),
        &p,
        &other,
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap_err();
    assert!(matches!(err, GtError::IncompatibleTracks(_)), "{err}");
    let pct = PositionTrack::new(
        TimeUnit::Ms,
        vec![0, 1],
        TrackPositions::RoutePercent {
            pct: vec![0.0, 100.0],
        },
    )
    .unwrap();
    let err = build_ground_truth(
        &p,
        &eastward(),
        &p,
        &pct,
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap_err();
    assert!(err.to_string().contains("route-percent"), "{err}");
    let err = build_ground_truth(
        &p,
        &eastward(),
        &p,
        &eastward(),
        &GtParams::metric(TimeUnit::Ms, -1.0),
    )
    .unwrap_err();
    assert!(err.to_string().contains("tolerance_m"), "{err}");
    let mut params = GtParams::route_percent(TimeUnit::Ms, 2.0);
    params.opposite_heading = Some(HeadingExclusion::default());
    let err = build_ground_truth(&p, &pct, &p, &pct, &params).unwrap_err();
    assert!(err.to_string().contains("heading"), "{err}");
    let mut backwards = places(&[10_000], 1_000);
    backwards[0].t_end = 9_000;
    let err = build_ground_truth(
        &backwards,
        &eastward(),
        &p,
        &eastward(),
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("ends (9000) before it starts"),
        "{err}"
    );
}

#[test]
fn empty_place_lists_give_empty_matrices() {
    let p = places(&[10_000], 1_000);
    let gt = build_ground_truth(
        &[],
        &eastward(),
        &p,
        &eastward(),
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap();
    assert_eq!((gt.n_ref, gt.n_query, gt.data.len()), (0, 1, 0));
    let gt = build_ground_truth(
        &p,
        &eastward(),
        &[],
        &eastward(),
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap();
    assert_eq!((gt.n_ref, gt.n_query), (1, 0));
}

#[test]
fn cache_key_changes_with_every_input() {
    let r = places(&[10_000, 20_000], 1_000);
    let q = places(&[15_000], 1_000);
    let params = GtParams::metric(TimeUnit::Ms, 5.0);
    let base = gt_cache_key(&r, &eastward(), &q, &eastward(), &params).hex();
    assert_eq!(
        base,
        gt_cache_key(&r, &eastward(), &q, &eastward(), &params).hex()
    );
    let mut r2 = r.clone();
    r2[1].t_end += 1;
    assert_ne!(
        base,
        gt_cache_key(&r2, &eastward(), &q, &eastward(), &params).hex()
    );
    let q2 = places(&[15_001], 1_000);
    assert_ne!(
        base,
        gt_cache_key(&r, &eastward(), &q2, &eastward(), &params).hex()
    );
    assert_ne!(
        base,
        gt_cache_key(&r, &westward(), &q, &eastward(), &params).hex()
    );
    assert_ne!(
        base,
        gt_cache_key(
            &r,
            &eastward(),
            &q,
            &eastward().shifted(1).unwrap(),
            &params
        )
        .hex()
    );
    assert_ne!(
        base,
        gt_cache_key(
            &r,
            &eastward(),
            &q,
            &eastward(),
            &GtParams::metric(TimeUnit::Ms, 5.5)
        )
        .hex()
    );
    let mut p2 = params.clone();
    p2.exclude_loop_closure = true;
    assert_ne!(
        base,
        gt_cache_key(&r, &eastward(), &q, &eastward(), &p2).hex()
    );
    // n_events does not change the ground truth, so it does not change the key.
    let mut r3 = r.clone();
    r3[0].n_events = 99;
    assert_eq!(
        base,
        gt_cache_key(&r3, &eastward(), &q, &eastward(), &params).hex()
    );
}
