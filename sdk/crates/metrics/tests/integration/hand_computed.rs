//! Small matrices whose metrics were worked out by hand (the working is in the comments).

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::{evaluate, GtMatrix, MetricsError, MetricsParams};

fn params(ks: &[usize], n_thresholds: usize) -> MetricsParams {
    MetricsParams {
        ks: ks.to_vec(),
        n_thresholds,
        threads: None,
    }
}

/// Builds a matrix from columns (easier to read than row-major).
fn from_columns(cols: &[&[f32]], kind: MatrixKind) -> ScoreMatrix {
    let n_ref = cols[0].len();
    let mut data = vec![0.0; n_ref * cols.len()];
    for (q, col) in cols.iter().enumerate() {
        for (r, &v) in col.iter().enumerate() {
            data[r * cols.len() + q] = v;
        }
    }
    ScoreMatrix::new(n_ref, cols.len(), data, kind)
}

fn gt_from_columns(n_ref: usize, positives: &[&[usize]]) -> GtMatrix {
    let mut gt = GtMatrix::empty(n_ref, positives.len());
    for (q, rows) in positives.iter().enumerate() {
        for &r in rows.iter() {
            gt.set(r, q, true);
        }
    }
    gt
}

#[test]
fn recall_with_ties_and_a_column_without_positive() {
    // q0: scores [0.9, 0.5, 0.7, 0.1], positive r2 (0.7): n_better = 1 (0.9), n_tied = 0.
    // q1: scores [0.3, 0.3, 0.3, 0.2], positive r1 (0.3): n_better = 0, n_tied = 2 (r0, r2).
    // q2: no positive: not counted, so the denominator is 2.
    // K=1: optimistic hits q1 only (0 < 1) -> 0.5; pessimistic none (1, 2 >= 1) -> 0.
    // K=2: optimistic q0 (1 < 2), q1 -> 1.0; pessimistic q0 (1 + 0 < 2) only -> 0.5.
    // K=3: optimistic 1.0; pessimistic q0, q1 (0 + 2 < 3) -> 1.0.
    let m = from_columns(
        &[
            &[0.9, 0.5, 0.7, 0.1],
            &[0.3, 0.3, 0.3, 0.2],
            &[0.1, 0.2, 0.3, 0.4],
        ],
        MatrixKind::Similarity,
    );
    let gt = gt_from_columns(4, &[&[2], &[1], &[]]);
    let rep = evaluate(&m, &gt, &params(&[1, 2, 3], 100)).unwrap();
    assert_eq!(rep.n_queries_with_positive, 2);
    let got: Vec<(usize, f64, f64)> = rep
        .recall_at_k
        .as_ref()
        .unwrap()
        .iter()
        .map(|r| (r.k, r.optimistic, r.pessimistic))
        .collect();
    assert_eq!(got, vec![(1, 0.5, 0.0), (2, 1.0, 0.5), (3, 1.0, 1.0)]);
    // PR: best matches q0 -> r0 (wrong), q1 -> r0 (first of the tied rows; wrong), q2 -> r3
    // (no positive: wrong). TP is 0 everywhere: P = 0 once anything is selected, R = 0, AUC 0.
    let curve = rep.pr_curve.as_ref().unwrap();
    assert!(curve.recall.iter().all(|&r| r == 0.0));
    assert_eq!(curve.precision[0], 1.0);
    assert_eq!(curve.precision[1], 0.0);
    assert_eq!(rep.pr_auc, Some(0.0));
    assert_eq!(rep.recall_at_100_precision, Some(0.0));
    assert_eq!(rep.precision_at_100_recall, None);
}

/// The PR case: 3 references x 4 queries, similarity.
fn pr_case(kind: MatrixKind) -> (ScoreMatrix, GtMatrix) {
    let sign = if kind == MatrixKind::Similarity {
        1.0
    } else {
        -1.0
    };
    let cols: [&[f32]; 4] = [
        &[0.8, 0.1, 0.0],
        &[0.2, 0.6, 0.1],
        &[0.4, 0.3, 0.2],
        &[0.1, 0.2, 0.5],
    ];
    let neg: Vec<Vec<f32>> = cols
        .iter()
        .map(|c| c.iter().map(|v| sign * v).collect())
        .collect();
    let refs: Vec<&[f32]> = neg.iter().map(|c| c.as_slice()).collect();
    (
        from_columns(&refs, kind),
        gt_from_columns(3, &[&[0], &[1], &[2], &[]]),
    )
}

#[test]
fn pr_curve_auc_and_operating_points_by_hand() {
    // Best matches: q0 r0 (0.8, right), q1 r1 (0.6, right), q2 r0 (0.4, wrong: positive is
    // r2), q3 r2 (0.5, no positive: wrong). GTP = 3.
    // 5 thresholds = linspace(0.8f32, 0.4f32) in f64: 0.8, ~0.7, 0.6000000089 (below
    // 0.6f32 = 0.6000000238), 0.5000000075 (above 0.5f32 = 0.5 exactly), 0.4.
    //   t0 0.8: {q0}        P 1,   R 1/3
    //   t1 0.7: {q0}        P 1,   R 1/3
    //   t2 0.6: {q0,q1}     P 1,   R 2/3
    //   t3 0.5: {q0,q1}     P 1,   R 2/3   (q3's 0.5 is just below the threshold)
    //   t4 0.4: all four    P 1/2, R 2/3
    // AUC = (1/3)(1+1)/2 + 0 + (1/3)(1+1)/2 + 0 + 0 = 2/3.
    // R@100P: best wrong score 0.5; right ones strictly above: q0, q1 -> 2/3.
    // P@100R: q2 has a positive but a wrong best match -> recall 1 is unreachable -> None.
    // Recall: q0, q1 best positive ranks first; q2's positive (0.2) has 2 better rows.
    let (m, gt) = pr_case(MatrixKind::Similarity);
    let rep = evaluate(&m, &gt, &params(&[1, 3], 5)).unwrap();
    let curve = rep.pr_curve.as_ref().unwrap();
    assert_eq!(curve.precision, vec![1.0, 1.0, 1.0, 1.0, 1.0, 0.5]);
    assert_eq!(
        curve.recall,
        vec![0.0, 1.0 / 3.0, 1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0]
    );
    assert_eq!(curve.thresholds.first(), Some(&(0.8f32 as f64)));
    assert_eq!(curve.thresholds.last(), Some(&(0.4f32 as f64)));
    assert_eq!(rep.pr_auc, Some(2.0 / 3.0));
    assert_eq!(rep.recall_at_100_precision, Some(2.0 / 3.0));
    assert_eq!(rep.precision_at_100_recall, None);
    let r1 = rep.recall(1).unwrap();
    assert_eq!(
        (
            r1.optimistic,
            r1.pessimistic,
            r1.hits_optimistic,
            r1.n_queries
        ),
        (2.0 / 3.0, 2.0 / 3.0, 2, 3)
    );
    assert_eq!(rep.recall(3).unwrap().optimistic, 1.0);
}

#[test]
fn distance_matrix_equals_negated_similarity() {
    let (s, gt) = pr_case(MatrixKind::Similarity);
    let (d, _) = pr_case(MatrixKind::Distance);
    let a = evaluate(&s, &gt, &params(&[1, 2, 3], 5)).unwrap();
    let mut b = evaluate(&d, &gt, &params(&[1, 2, 3], 5)).unwrap();
    assert_eq!(b.kind, MatrixKind::Distance);
    let neg: Vec<f64> = b
        .pr_curve
        .as_ref()
        .unwrap()
        .thresholds
        .iter()
        .map(|t| -t)
        .collect();
    assert_eq!(neg, a.pr_curve.as_ref().unwrap().thresholds);
    b.kind = MatrixKind::Similarity;
    b.pr_curve.as_mut().unwrap().thresholds = neg;
    assert_eq!(a, b);
}

#[test]
fn perfect_matches_reach_full_recall_and_precision() {
    // Diagonal similarity 1.0, off-diagonal 0.0, positives on the diagonal: every best
    // match is right, P = 1 and R = 1 at every threshold (all scores are 1.0), AUC = 1
    // (a single segment from R 0 to R 1 at P 1), R@100P = 1, P@100R = 1.
    let n = 70; // more than one column block
    let mut m = ScoreMatrix::new(n, n, vec![0.0; n * n], MatrixKind::Similarity);
    let mut gt = GtMatrix::empty(n, n);
    for i in 0..n {
        m.data[i * n + i] = 1.0;
        gt.set(i, i, true);
    }
    let rep = evaluate(&m, &gt, &MetricsParams::default()).unwrap();
    for r in rep.recall_at_k.as_ref().unwrap() {
        assert_eq!((r.optimistic, r.pessimistic), (1.0, 1.0));
    }
    assert_eq!(rep.pr_auc, Some(1.0));
    assert_eq!(rep.recall_at_100_precision, Some(1.0));
    assert_eq!(rep.precision_at_100_recall, Some(1.0));
    assert_eq!(rep.pr_curve.as_ref().unwrap().precision.len(), 101);
}

#[test]
fn nan_scores_rank_last() {
    // q0: [NaN, 0.5, 0.2], positive r0 (NaN): both other rows are better -> n_better 2:
    //     miss at K=1 and 2, hit at K=3.
    // q1: [NaN, NaN, NaN], positive r1: everything ties -> n_better 0, n_tied 2: optimistic
    //     hit at K=1, pessimistic only at K=3.
    // Distance, so the best match of q0 is r2 (0.2, wrong); q1's is r0 (NaN, never
    // selected). 4 NaN scores.
    let nan = f32::NAN;
    let m = from_columns(&[&[nan, 0.5, 0.2], &[nan, nan, nan]], MatrixKind::Distance);
    let gt = gt_from_columns(3, &[&[0], &[1]]);
    let rep = evaluate(&m, &gt, &params(&[1, 2, 3], 10)).unwrap();
    assert_eq!(rep.n_nan_scores, 4);
    let hits: Vec<(usize, usize)> = rep
        .recall_at_k
        .as_ref()
        .unwrap()
        .iter()
        .map(|r| (r.hits_optimistic, r.hits_pessimistic))
        .collect();
    assert_eq!(hits, vec![(1, 0), (1, 0), (2, 2)]);
    // Thresholds span only q0's 0.2 (the distance best of q0 is 0.2, not NaN): all P = 0.
    let curve = rep.pr_curve.as_ref().unwrap();
    assert!(curve.thresholds.iter().all(|&t| t == 0.2f32 as f64));
    assert!(curve.precision[1..].iter().all(|&p| p == 0.0));
}

#[test]
fn all_nan_best_matches_have_no_pr_curve() {
    let nan = f32::NAN;
    let m = from_columns(&[&[nan, nan]], MatrixKind::Similarity);
    let gt = gt_from_columns(2, &[&[1]]);
    let rep = evaluate(&m, &gt, &MetricsParams::default()).unwrap();
    assert!(rep.pr_curve.is_none() && rep.pr_auc.is_none());
    assert!(rep.unavailable_reason.as_deref().unwrap().contains("NaN"));
    assert!(rep.recall_at_k.is_some());
}

#[test]
fn no_positive_gives_no_metric_and_a_reason() {
    let m = ScoreMatrix::new(3, 2, vec![0.0; 6], MatrixKind::Similarity);
    let rep = evaluate(&m, &GtMatrix::empty(3, 2), &MetricsParams::default()).unwrap();
    assert!(rep.recall_at_k.is_none() && rep.pr_curve.is_none() && rep.pr_auc.is_none());
    assert!(rep.recall_at_100_precision.is_none());
    assert!(rep
        .unavailable_reason
        .as_deref()
        .unwrap()
        .contains("no positive"));
    // Also for an empty matrix.
    let m = ScoreMatrix::new(0, 4, vec![], MatrixKind::Distance);
    let rep = evaluate(&m, &GtMatrix::empty(0, 4), &MetricsParams::default()).unwrap();
    assert!(rep.recall_at_k.is_none());
    // And the report serialises.
    let json = serde_json::to_string(&rep).unwrap();
    assert!(json.contains("\"recall_at_k\":null"), "{json}");
}

#[test]
fn bad_inputs_are_errors() {
    let m = ScoreMatrix::new(3, 2, vec![0.0; 6], MatrixKind::Similarity);
    let err = evaluate(&m, &GtMatrix::empty(2, 3), &MetricsParams::default()).unwrap_err();
    assert!(matches!(err, MetricsError::ShapeMismatch { .. }));
    assert!(
        err.to_string().contains("3x2") && err.to_string().contains("2x3"),
        "{err}"
    );
    let err = evaluate(&m, &GtMatrix::empty(3, 2), &params(&[1, 0], 100)).unwrap_err();
    assert!(err.to_string().contains("K must be at least 1"), "{err}");
    let err = evaluate(&m, &GtMatrix::empty(3, 2), &params(&[1], 0)).unwrap_err();
    assert!(err.to_string().contains("n_thresholds"), "{err}");
    let mut broken = m.clone();
    broken.data.pop();
    let err = evaluate(&broken, &GtMatrix::empty(3, 2), &MetricsParams::default()).unwrap_err();
    assert!(
        matches!(
            err,
            MetricsError::InvalidData {
                what: "score matrix",
                ..
            }
        ),
        "{err}"
    );
}
