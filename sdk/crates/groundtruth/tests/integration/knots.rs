//! QCR-Event-VPR landmark knots: route percent by linear interpolation, and ground truth
//! between a normal and a fast traverse.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{
    build_ground_truth, knot_percents_from_times, knot_track, uniform_knot_percents, GtParams,
    TrackPositions,
};

use crate::places;

/// UPSTREAM D2 gt_times (s).
const NORMAL1: [f64; 11] = [
    0.0, 6.0, 13.0, 31.0, 58.0, 77.0, 101.5, 124.0, 148.0, 157.7, 163.0,
];
const FAST1: [f64; 11] = [
    0.0, 2.9, 5.8, 12.9, 23.5, 32.0, 41.5, 50.0, 59.3, 62.0, 64.5,
];

#[test]
fn knot_tracks_interpolate_between_landmarks() {
    let pct = uniform_knot_percents(11);
    assert_eq!(pct[5], 50.0);
    let tr = knot_track(&NORMAL1, &pct, TimeUnit::Us, 2_000_000).unwrap();
    assert_eq!(tr.t[6], 2_000_000 + 101_500_000);
    let TrackPositions::RoutePercent { pct: p } = &tr.pos else {
        panic!()
    };
    assert_eq!(p, &pct);
    let nominal = knot_percents_from_times(&NORMAL1).unwrap();
    assert_eq!((nominal[0], nominal[10]), (0.0, 100.0));
    assert!((nominal[4] - 100.0 * 58.0 / 163.0).abs() < 1e-12);
    assert!(
        knot_track(&[0.0, 5.0, 5.0], &[0.0, 50.0, 100.0], TimeUnit::Us, 0)
            .unwrap_err()
            .to_string()
            .contains("strictly increase")
    );
    assert!(knot_track(&NORMAL1, &pct[..10], TimeUnit::Us, 0).is_err());
}

#[test]
fn same_landmark_matches_across_speeds() {
    // Percentages from normal1 at constant speed; tolerance 2 % of the route (UPSTREAM D2).
    let pct = knot_percents_from_times(&NORMAL1).unwrap();
    let reference = knot_track(&NORMAL1, &pct, TimeUnit::Ms, 0).unwrap();
    let query = knot_track(&FAST1, &pct, TimeUnit::Ms, 0).unwrap();
    // Reference places every second (0.5 s centres); one query place centred exactly at
    // fast1's landmark 5 (32.0 s): its route percent equals normal1's at 77.0 s, which is
    // 100 * 77 / 163 = 47.24 %. With these percentages the reference's percent is exactly
    // 100 t / 163 at every t, so 2 % of the route is 3.26 s of normal1: centres within
    // 77 +- 3.26 = 73.74 .. 80.26 s match -> 74.5 .. 79.5 s, six places.
    let r = places(&(0..163).map(|s| s * 1000).collect::<Vec<_>>(), 1000);
    let q = places(&[31_500], 1000);
    let gt = build_ground_truth(
        &r,
        &reference,
        &q,
        &query,
        &GtParams::route_percent(TimeUnit::Ms, 2.0),
    )
    .unwrap();
    let matched: Vec<usize> = (0..gt.n_ref).filter(|&i| gt.get(i, 0)).collect();
    assert_eq!(matched, vec![74, 75, 76, 77, 78, 79]);
}
