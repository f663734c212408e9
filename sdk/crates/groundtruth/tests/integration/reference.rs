//! The builder against a naive all-pairs reference on seeded random tracks and places:
//! every pair checked, positions interpolated by a linear scan written here.

use eventlab_core::{Place, TimeUnit};
use eventlab_groundtruth::{
    build_ground_truth_with_report, GtParams, MetricFrame, PositionTrack, TrackPositions,
};

/// Seed of the random cases (SplitMix64), recorded for replay.
const SEED: u64 = 0x6752_2026;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo) as u64) as i64
    }
}

/// Random-walk track: times in ms with random steps, positions in a local frame.
fn random_track(rng: &mut Rng, percent: bool) -> PositionTrack {
    let n = rng.range(2, 40) as usize;
    let mut t = vec![rng.range(-5_000, 5_000)];
    for _ in 1..n {
        let last = *t.last().unwrap();
        t.push(last + rng.range(1, 3_000));
    }
    if percent {
        let mut p = vec![0.0];
        for _ in 1..n {
            let last = *p.last().unwrap();
            p.push(last + rng.unit() * 10.0);
        }
        return PositionTrack::new(TimeUnit::Ms, t, TrackPositions::RoutePercent { pct: p })
            .unwrap();
    }
    let (mut x, mut y, mut z) = (vec![0.0], vec![0.0], vec![0.0]);
    for _ in 1..n {
        x.push(x.last().unwrap() + rng.unit() * 20.0 - 10.0);
        y.push(y.last().unwrap() + rng.unit() * 20.0 - 10.0);
        z.push(rng.unit());
    }
    PositionTrack::new(
        TimeUnit::Ms,
        t,
        TrackPositions::Metric {
            frame: MetricFrame::default_local(),
            x,
            y,
            z,
        },
    )
    .unwrap()
}

/// Places in us, some outside the track's span.
fn random_places(rng: &mut Rng, track: &PositionTrack) -> Vec<Place> {
    let (a, b) = track.span();
    (0..rng.range(0, 30))
        .map(|i| {
            let start = rng.range(a * 1000 - 3_000_000, b * 1000 + 3_000_000);
            Place {
                id: i as u32,
                t_start: start,
                t_end: start + rng.range(0, 500_000),
                n_events: 0,
            }
        })
        .collect()
}

/// Naive position (x, y, z or pct, 0, 0) at `t_us` microseconds; None outside the span.
fn naive_position(track: &PositionTrack, t_us: f64) -> Option<[f64; 3]> {
    let ms = t_us / 1000.0;
    let vals = |i: usize| match &track.pos {
        TrackPositions::Metric { x, y, z, .. } => [x[i], y[i], z[i]],
        TrackPositions::RoutePercent { pct } => [pct[i], 0.0, 0.0],
    };
    if ms < track.t[0] as f64 || ms > *track.t.last().unwrap() as f64 {
        return None;
    }
    for i in 0..track.len().saturating_sub(1) {
        let (t0, t1) = (track.t[i] as f64, track.t[i + 1] as f64);
        if ms >= t0 && ms <= t1 {
            let f = (ms - t0) / (t1 - t0);
            let (a, b) = (vals(i), vals(i + 1));
            return Some([
                a[0] + (b[0] - a[0]) * f,
                a[1] + (b[1] - a[1]) * f,
                a[2] + (b[2] - a[2]) * f,
            ]);
        }
    }
    Some(vals(0)) // single-sample track at exactly its time
}

#[test]
fn matches_naive_all_pairs_reference() {
    let mut rng = Rng(SEED);
    let (mut total_positive, mut total_outside, mut total_negative) = (0u64, 0usize, 0u64);
    for case in 0..300 {
        let percent = case % 3 == 0;
        let (rt, qt) = (
            random_track(&mut rng, percent),
            random_track(&mut rng, percent),
        );
        let (rp, qp) = (random_places(&mut rng, &rt), random_places(&mut rng, &qt));
        let tol = rng.unit() * 15.0;
        let mut params = if percent {
            GtParams::route_percent(TimeUnit::Us, tol)
        } else {
            GtParams::metric(TimeUnit::Us, tol)
        };
        params.horizontal_only = case % 2 == 0;
        let (gt, report) = build_ground_truth_with_report(&rp, &rt, &qp, &qt, &params).unwrap();
        let mid = |p: &Place| p.t_start as f64 + (p.t_end - p.t_start) as f64 / 2.0;
        let rpos: Vec<_> = rp.iter().map(|p| naive_position(&rt, mid(p))).collect();
        let qpos: Vec<_> = qp.iter().map(|p| naive_position(&qt, mid(p))).collect();
        let mut positives = 0;
        for (r, a) in rpos.iter().enumerate() {
            for (q, b) in qpos.iter().enumerate() {
                let want = match (a, b) {
                    (Some(a), Some(b)) => {
                        let dz = if params.horizontal_only {
                            0.0
                        } else {
                            a[2] - b[2]
                        };
                        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + dz * dz).sqrt() <= tol
                    }
                    _ => false,
                };
                positives += want as u64;
                total_negative += (!want && a.is_some() && b.is_some()) as u64;
                assert_eq!(gt.get(r, q), want, "seed {SEED:#x} case {case} r {r} q {q}");
            }
        }
        assert_eq!(report.n_positive, positives, "case {case}");
        assert_eq!(
            report.query_outside_track,
            qpos.iter().filter(|p| p.is_none()).count(),
            "case {case}"
        );
        assert_eq!(
            report.ref_outside_track,
            rpos.iter().filter(|p| p.is_none()).count(),
            "case {case}"
        );
        total_positive += positives;
        total_outside += report.ref_outside_track + report.query_outside_track;
    }
    // The cases exercise all three outcomes.
    assert!(
        total_positive > 1000 && total_negative > 1000 && total_outside > 100,
        "{total_positive} {total_negative} {total_outside}"
    );
}
