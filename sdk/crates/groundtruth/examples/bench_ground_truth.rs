//! Benchmark: ground truth for a Brisbane-sized pair (15,000 x 13,000 places) on an 8 km
//! synthetic route with GPS at 1 Hz.
//!
//! Run: `cargo run --release -p eventlab-groundtruth --example bench_ground_truth`
//!
//! Prints the build time with and without heading exclusion, and the ratio to a dense
//! all-pairs peer (every reference place against every query place, as a dense R x Q
//! distance matrix approach does), measured in the same process on the same positions.

use std::time::Instant;

use eventlab_core::{Place, TimeUnit};
use eventlab_groundtruth::{
    build_ground_truth_with_report, GtParams, HeadingExclusion, MetricFrame, PositionTrack,
    TrackPositions,
};
use rayon::prelude::*;

/// Positions of the places' mid times on a 1 Hz track (the peer's own interpolation).
fn place_positions(track: &PositionTrack, places: &[Place]) -> Vec<(f64, f64)> {
    let TrackPositions::Metric { x, y, .. } = &track.pos else {
        unreachable!("metric track")
    };
    places
        .iter()
        .map(|p| {
            let s = (p.t_start + p.t_end) as f64 / 2.0 / 1e6; // seconds; samples are 1 s apart from 0
            let i = (s.floor() as usize).min(x.len() - 2);
            let f = s - i as f64;
            (x[i] + (x[i + 1] - x[i]) * f, y[i] + (y[i + 1] - y[i]) * f)
        })
        .collect()
}

/// A winding 8 km route driven in `duration_s` seconds, sampled at 1 Hz (ms ticks).
fn route(duration_s: i64, wobble: f64) -> PositionTrack {
    let n = duration_s as usize + 1;
    let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for i in 0..n {
        let s = 8000.0 * i as f64 / (n - 1) as f64; // metres along the route
        x.push(s * 0.7 + 200.0 * (s / 900.0).sin() + wobble * (i as f64 * 0.37).sin());
        y.push(s * 0.7 + 150.0 * (s / 1300.0).cos() + wobble * (i as f64 * 0.53).cos());
    }
    PositionTrack::new(
        TimeUnit::Ms,
        (0..n as i64).map(|i| i * 1000).collect(),
        TrackPositions::Metric {
            frame: MetricFrame::default_local(),
            x,
            y,
            z: vec![0.0; n],
        },
    )
    .expect("valid track")
}

/// `n` places evenly covering `duration_s`.
fn places(n: usize, duration_s: i64) -> Vec<Place> {
    let step = duration_s * 1_000_000 / n as i64;
    (0..n)
        .map(|i| Place {
            id: i as u32,
            t_start: i as i64 * step,
            t_end: (i as i64 + 1) * step,
            n_events: 0,
        })
        .collect()
}

fn main() {
    let (n_ref, n_query) = (15_000, 13_000);
    let reference = route(651, 0.0);
    let query = route(600, 3.0);
    let (rp, qp) = (places(n_ref, 651), places(n_query, 600));
    println!(
        "{n_ref} x {n_query} places, {} threads",
        rayon::current_num_threads()
    );

    let (rpos, qpos) = (
        place_positions(&reference, &rp),
        place_positions(&query, &qp),
    );
    let t = Instant::now();
    let dense_matches: usize = rpos
        .par_iter()
        .map(|a| {
            qpos.iter()
                .filter(|b| (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) <= 25.0 * 25.0)
                .count()
        })
        .sum();
    let dense_s = t.elapsed().as_secs_f64();
    println!("dense all-pairs peer: {dense_s:.3} s, {dense_matches} pairs within 25 m");

    let mut params = GtParams::metric(TimeUnit::Us, 25.0);
    for heading in [false, true] {
        params.opposite_heading = heading.then(HeadingExclusion::default);
        let mut best = f64::INFINITY;
        let mut report = None;
        for _ in 0..3 {
            let t = Instant::now();
            let (gt, rep) = build_ground_truth_with_report(&rp, &reference, &qp, &query, &params)
                .expect("build");
            best = best.min(t.elapsed().as_secs_f64());
            std::hint::black_box(&gt);
            report = Some(rep);
        }
        let rep = report.expect("ran");
        println!(
            "heading exclusion {heading:5}: {best:.3} s (best of 3), {} positives, {} queries with a positive -> {:.1}x faster than the dense peer",
            rep.n_positive,
            rep.queries_with_positive,
            dense_s / best
        );
    }
}
