//! The crate against the naive references on seeded random matrices: continuous scores,
//! tie-heavy scores drawn from {0, 1, 2}, with and without NaN, both kinds, both tie
//! policies; plus distance == negated similarity and thread-count invariance.

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::{evaluate, GtMatrix, MetricsParams, MetricsReport};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::naive;

/// Seed of every random case here (recorded so a failure can be replayed).
const SEED: u64 = 0x5EED_2026_1214;
const KS: [usize; 7] = [1, 2, 3, 5, 10, 25, 1000];

#[derive(Clone, Copy, Debug)]
enum Values {
    Continuous,
    Ties,
    TiesWithNan,
}

fn random_case(rng: &mut ChaCha8Rng, values: Values, kind: MatrixKind) -> (ScoreMatrix, GtMatrix) {
    let n_ref = rng.gen_range(1..60);
    let n_query = rng.gen_range(1..150);
    let density = [0.0, 0.02, 0.1, 0.5][rng.gen_range(0..4)];
    let data: Vec<f32> = (0..n_ref * n_query)
        .map(|_| match values {
            Values::Continuous => rng.gen::<f32>() * 4.0 - 2.0,
            Values::Ties => rng.gen_range(0..3) as f32,
            Values::TiesWithNan => {
                if rng.gen_bool(0.1) {
                    f32::NAN
                } else {
                    rng.gen_range(0..3) as f32
                }
            }
        })
        .collect();
    let gt: Vec<bool> = (0..n_ref * n_query)
        .map(|_| rng.gen_bool(density))
        .collect();
    (
        ScoreMatrix::new(n_ref, n_query, data, kind),
        GtMatrix::new(n_ref, n_query, gt).unwrap(),
    )
}

fn params() -> MetricsParams {
    MetricsParams {
        ks: KS.to_vec(),
        n_thresholds: 100,
        threads: None,
    }
}

fn check_against_naive(m: &ScoreMatrix, gt: &GtMatrix, rep: &MetricsReport, label: &str) {
    match &rep.recall_at_k {
        None => assert_eq!(naive::recall_hits(m, gt, 1, false).1, 0, "{label}"),
        Some(recalls) => {
            for r in recalls {
                let (opt, n) = naive::recall_hits(m, gt, r.k, false);
                let (pes, _) = naive::recall_hits(m, gt, r.k, true);
                assert_eq!(
                    (r.hits_optimistic, r.hits_pessimistic, r.n_queries),
                    (opt, pes, n),
                    "{label} K={}",
                    r.k
                );
                assert!(r.pessimistic <= r.optimistic, "{label}");
            }
        }
    }
    let expected = naive::create_pr(m, gt, 100);
    match (&rep.pr_curve, expected) {
        (None, None) => assert!(rep.pr_auc.is_none(), "{label}"),
        (Some(curve), Some((p, r))) => {
            assert_eq!(curve.precision, p, "{label}");
            assert_eq!(curve.recall, r, "{label}");
            let auc = rep.pr_auc.unwrap();
            assert!(
                (auc - naive::auc_sequential(&p, &r)).abs() < 1e-12,
                "{label}"
            );
            // Every grid point with P = 1 is reachable, so the exact R@100P is at least the
            // grid's best; every grid point is at most the exact optimum.
            let grid_best = p
                .iter()
                .zip(&r)
                .filter(|(&p, _)| p == 1.0)
                .map(|(_, &r)| r)
                .fold(0.0, f64::max);
            assert!(rep.recall_at_100_precision.unwrap() >= grid_best, "{label}");
        }
        (got, want) => panic!("{label}: PR presence differs: got {got:?}, naive {want:?}"),
    }
}

#[test]
fn matches_naive_reference_on_random_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    for values in [Values::Continuous, Values::Ties, Values::TiesWithNan] {
        for kind in [MatrixKind::Similarity, MatrixKind::Distance] {
            for case in 0..60 {
                let (m, gt) = random_case(&mut rng, values, kind);
                let rep = evaluate(&m, &gt, &params()).unwrap();
                let label = format!(
                    "seed {SEED:#x} {values:?} {kind:?} case {case} ({}x{})",
                    m.n_ref, m.n_query
                );
                check_against_naive(&m, &gt, &rep, &label);
            }
        }
    }
}

#[test]
fn distance_equals_negated_similarity_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED ^ 1);
    for values in [Values::Continuous, Values::Ties, Values::TiesWithNan] {
        for case in 0..40 {
            let (d, gt) = random_case(&mut rng, values, MatrixKind::Distance);
            let s = ScoreMatrix::new(
                d.n_ref,
                d.n_query,
                d.data.iter().map(|v| -v).collect(),
                MatrixKind::Similarity,
            );
            let a = evaluate(&s, &gt, &params()).unwrap();
            let mut b = evaluate(&d, &gt, &params()).unwrap();
            b.kind = MatrixKind::Similarity;
            if let Some(c) = b.pr_curve.as_mut() {
                c.thresholds.iter_mut().for_each(|t| *t = -*t);
            }
            assert_eq!(a, b, "{values:?} case {case}");
        }
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED ^ 2);
    let n_ref = 300;
    let n_query = 517; // 8 full column blocks and a partial one
    let data: Vec<f32> = (0..n_ref * n_query)
        .map(|_| rng.gen_range(0..50) as f32)
        .collect();
    let gt: Vec<bool> = (0..n_ref * n_query).map(|_| rng.gen_bool(0.01)).collect();
    let m = ScoreMatrix::new(n_ref, n_query, data, MatrixKind::Distance);
    let gt = GtMatrix::new(n_ref, n_query, gt).unwrap();
    let run = |threads| {
        evaluate(
            &m,
            &gt,
            &MetricsParams {
                threads: Some(threads),
                ..params()
            },
        )
        .unwrap()
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(5));
    check_against_naive(&m, &gt, &one, "thread case");
}
