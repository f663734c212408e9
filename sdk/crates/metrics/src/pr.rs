//! Precision-recall over each query's single best match, and the area under it.
//!
//! Definition (VPR_Tutorial `createPR(matching='single', n_thresh=100)` as used by
//! Event-LAB, with the later `utils/metrics.py` fix that P = 1 when nothing is selected):
//! every query column contributes its best-scoring row, that row's score `s`, and whether it
//! is a true match. The number of ground-truth positives `GTP` is the number of columns with
//! any positive. The curve starts at (P=1, R=0); then for each of `n` thresholds spaced evenly
//! from the best to the worst `s`, the queries whose `s` is at least as good as the threshold
//! are selected, `P = TP / (TP + FP)` (1 when none is selected) and `R = TP / GTP`.
//!
//! For distance matrices "best" is the minimum and "at least as good" is `<=`. Thresholds are
//! computed in float64 from the float32 scores; negation is exact in both, so a distance
//! matrix `D` gives exactly the curve of the similarity matrix `-D`. NaN scores are never
//! selected and never set the threshold range.

use eventlab_core::{MatrixKind, ScoreMatrix};
use serde::{Deserialize, Serialize};

use crate::columns::ColumnStats;
use crate::numpy_compat::{linspace, trapezoid};
use crate::score_key::score_key;

/// Each query's single best match, as the PR curve sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct BestMatches {
    /// The kind of the matrix the scores come from.
    pub kind: MatrixKind,
    /// The best score of each query column (NaN if the whole column is NaN).
    pub scores: Vec<f32>,
    /// Whether that best-scoring row is a true match.
    pub correct: Vec<bool>,
    /// Columns with at least one positive (the recall denominator `GTP`).
    pub n_with_positive: usize,
}

impl BestMatches {
    /// Collects the best matches from the per-column statistics of `matrix`.
    pub fn from_columns(matrix: &ScoreMatrix, columns: &[ColumnStats]) -> Self {
        let scores = columns
            .iter()
            .enumerate()
            .map(|(q, c)| {
                if matrix.n_ref == 0 {
                    f32::NAN
                } else {
                    matrix.get(c.best_row as usize, q)
                }
            })
            .collect();
        Self {
            kind: matrix.kind,
            scores,
            correct: columns.iter().map(|c| c.best_row_is_positive).collect(),
            n_with_positive: columns.iter().filter(|c| c.n_positive > 0).count(),
        }
    }
}

/// A precision-recall curve: `precision[0] = 1`, `recall[0] = 0`, then one point per
/// threshold (`precision[i + 1]`, `recall[i + 1]` at `thresholds[i]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrCurve {
    /// Thresholds from the best to the worst best-match score.
    pub thresholds: Vec<f64>,
    /// Precision at the start point and at each threshold.
    pub precision: Vec<f64>,
    /// Recall at the start point and at each threshold.
    pub recall: Vec<f64>,
}

/// Whether `s` is selected at threshold `t` (NaN never is).
#[inline]
fn selected(kind: MatrixKind, s: f32, t: f64) -> bool {
    match kind {
        MatrixKind::Similarity => s as f64 >= t,
        MatrixKind::Distance => s as f64 <= t,
    }
}

/// The PR curve with `n_thresholds` thresholds. `None` when no query has a positive or every
/// best-match score is NaN (there is no threshold range).
pub fn pr_curve(best: &BestMatches, n_thresholds: usize) -> Option<PrCurve> {
    if best.n_with_positive == 0 {
        return None;
    }
    let kind = best.kind;
    let mut finite = best.scores.iter().copied().filter(|s| !s.is_nan());
    let first = finite.next()?;
    let (mut lo, mut hi) = (first, first);
    for s in finite {
        lo = lo.min(s);
        hi = hi.max(s);
    }
    let (start, stop) = match kind {
        MatrixKind::Similarity => (hi, lo),
        MatrixKind::Distance => (lo, hi),
    };
    let thresholds = linspace(start as f64, stop as f64, n_thresholds);
    let gtp = best.n_with_positive as f64;
    let mut precision = Vec::with_capacity(n_thresholds + 1);
    let mut recall = Vec::with_capacity(n_thresholds + 1);
    precision.push(1.0);
    recall.push(0.0);
    for &t in &thresholds {
        let (mut tp, mut fp) = (0usize, 0usize);
        for (&s, &ok) in best.scores.iter().zip(&best.correct) {
            if selected(kind, s, t) {
                if ok {
                    tp += 1;
                } else {
                    fp += 1;
                }
            }
        }
        precision.push(if tp + fp == 0 {
            1.0
        } else {
            tp as f64 / (tp + fp) as f64
        });
        recall.push(tp as f64 / gtp);
    }
    Some(PrCurve {
        thresholds,
        precision,
        recall,
    })
}

/// Area under the curve: the trapezoid rule over the points sorted by recall (a stable sort,
/// so tied recalls keep threshold order), summed as `np.trapz` sums.
pub fn pr_auc(curve: &PrCurve) -> f64 {
    let mut order: Vec<usize> = (0..curve.recall.len()).collect();
    order.sort_by(|&a, &b| curve.recall[a].total_cmp(&curve.recall[b]));
    let x: Vec<f64> = order.iter().map(|&i| curve.recall[i]).collect();
    let y: Vec<f64> = order.iter().map(|&i| curve.precision[i]).collect();
    trapezoid(&y, &x)
}

/// Recall at 100 % precision and precision at 100 % recall, exact over every threshold (not
/// only the grid of [`pr_curve`]).
///
/// - R@100P: the largest recall with no false positive selected = correct best matches
///   strictly better than the best incorrect one, over `GTP`; 0 when the best-scoring query is
///   wrong.
/// - P@100R: `None` unless every query with a positive has a correct, non-NaN best match;
///   then the precision at the threshold of the worst of them.
///
/// Both are `None` when no query has a positive.
pub fn exact_operating_points(best: &BestMatches) -> (Option<f64>, Option<f64>) {
    if best.n_with_positive == 0 {
        return (None, None);
    }
    let kind = best.kind;
    let keys: Vec<u32> = best.scores.iter().map(|&s| score_key(kind, s)).collect();
    let best_wrong = keys
        .iter()
        .zip(&best.correct)
        .filter(|(&k, &ok)| k > 0 && !ok)
        .map(|(&k, _)| k)
        .max();
    let above_wrong = keys
        .iter()
        .zip(&best.correct)
        .filter(|(&k, &ok)| k > 0 && ok && best_wrong.is_none_or(|w| k > w))
        .count();
    let gtp = best.n_with_positive;
    let r_at_100p = above_wrong as f64 / gtp as f64;

    let correct_keys: Vec<u32> = keys
        .iter()
        .zip(&best.correct)
        .filter(|(&k, &ok)| k > 0 && ok)
        .map(|(&k, _)| k)
        .collect();
    let p_at_100r = if correct_keys.len() == gtp {
        correct_keys.iter().min().map(|&worst| {
            let selected = keys.iter().filter(|&&k| k > 0 && k >= worst).count();
            gtp as f64 / selected as f64
        })
    } else {
        None
    };
    (Some(r_at_100p), p_at_100r)
}
