//! End to end with eventlab-metrics: ground truth from tracks, a matrix scored against it.
//! Checks that both crates agree on orientation ([n_ref, n_query]) and on what a match is.

use eventlab_core::{MatrixKind, ScoreMatrix, TimeUnit};
use eventlab_groundtruth::{build_ground_truth, GtParams};
use eventlab_metrics::{evaluate, MetricsParams};

use crate::{local_track, places};

#[test]
fn a_matrix_of_true_distances_scores_perfectly() {
    // Reference drives 0 -> 200 m east in 200 s; query the same road twice as fast (100 s).
    let reference = local_track(
        TimeUnit::Ms,
        vec![0, 200_000],
        &[(0.0, 0.0), (200.0, 0.0)],
        "road",
    );
    let query = local_track(
        TimeUnit::Ms,
        vec![0, 100_000],
        &[(0.0, 0.0), (200.0, 0.0)],
        "road",
    );
    // 1 s places: reference place i centred at 2i + 0.5 s -> x = 2i + 0.5 m; query place k
    // centred at k + 0.5 s -> x = 2k + 1 m. Nearest reference to query k is i = k at 0.5 m;
    // the next (i = k + 1) is 1.5 m away, beyond the 1 m tolerance: one positive per query.
    let rp = places(&(0..100).map(|i| i * 2_000).collect::<Vec<_>>(), 1_000);
    let qp = places(&(0..100).map(|i| i * 1_000).collect::<Vec<_>>(), 1_000);
    let gt = build_ground_truth(
        &rp,
        &reference,
        &qp,
        &query,
        &GtParams::metric(TimeUnit::Ms, 1.0),
    )
    .unwrap();
    assert_eq!((gt.n_ref, gt.n_query, gt.count_positive()), (100, 100, 100));
    assert!((0..100).all(|k| gt.get(k, k)));
    // A "method" that knows the true positions: distance = |x_ref - x_query|.
    let xr: Vec<f32> = (0..100).map(|i| 0.5 + 2.0 * i as f32).collect();
    let xq: Vec<f32> = (0..100).map(|k| 1.0 + 2.0 * k as f32).collect();
    let data: Vec<f32> = xr
        .iter()
        .flat_map(|a| xq.iter().map(move |b| (a - b).abs()))
        .collect();
    let m = ScoreMatrix::new(100, 100, data, MatrixKind::Distance);
    let rep = evaluate(&m, &gt, &MetricsParams::default()).unwrap();
    assert_eq!(rep.n_queries_with_positive, 100);
    let r1 = rep.recall(1).unwrap();
    assert_eq!((r1.optimistic, r1.pessimistic), (1.0, 1.0));
    assert_eq!(rep.pr_auc, Some(1.0));
}
