//! The entry point the host calls: one matrix, its ground truth, every metric in one report.

use eventlab_core::{MatrixKind, ScoreMatrix};
use serde::{Deserialize, Serialize};

use crate::columns::column_stats;
use crate::error::MetricsError;
use crate::gt::GtMatrix;
use crate::pr::{exact_operating_points, pr_auc, pr_curve, BestMatches, PrCurve};
use crate::recall::{recall_at_k, RecallAtK};

/// The K list reported by default.
pub const DEFAULT_KS: [usize; 3] = [1, 5, 10];
/// The K list of the original's result sheets (`EventBaseline.K_list`).
pub const EXTENDED_KS: [usize; 6] = [1, 5, 10, 15, 20, 25];

/// What to compute.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MetricsParams {
    /// The K of Recall@K, reported in this order; each at least 1.
    pub ks: Vec<usize>,
    /// Thresholds of the PR curve (the original uses 100); at least 1.
    pub n_thresholds: usize,
    /// Worker threads: `None` uses the global rayon pool. Results never depend on it.
    pub threads: Option<usize>,
}

impl Default for MetricsParams {
    fn default() -> Self {
        Self {
            ks: DEFAULT_KS.to_vec(),
            n_thresholds: 100,
            threads: None,
        }
    }
}

impl MetricsParams {
    fn validate(&self) -> Result<(), MetricsError> {
        if let Some(k) = self.ks.iter().find(|&&k| k == 0) {
            return Err(MetricsError::InvalidParams(format!(
                "K must be at least 1, got {k}"
            )));
        }
        if self.n_thresholds == 0 {
            return Err(MetricsError::InvalidParams(
                "n_thresholds must be at least 1".into(),
            ));
        }
        if self.threads == Some(0) {
            return Err(MetricsError::InvalidParams(
                "threads must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// Every metric of one score matrix against its ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricsReport {
    /// Reference places (rows).
    pub n_ref: usize,
    /// Query places (columns).
    pub n_query: usize,
    /// How the matrix was read.
    pub kind: MatrixKind,
    /// Query columns with at least one positive: the recall denominator.
    pub n_queries_with_positive: usize,
    /// NaN scores in the matrix (ranked below every other score).
    pub n_nan_scores: u64,
    /// Recall@K per requested K, both tie policies; `None` when no query has a positive.
    pub recall_at_k: Option<Vec<RecallAtK>>,
    /// The PR curve; `None` when no query has a positive or every best match is NaN.
    pub pr_curve: Option<PrCurve>,
    /// Area under `pr_curve`.
    pub pr_auc: Option<f64>,
    /// Recall at 100 % precision, exact over all thresholds.
    pub recall_at_100_precision: Option<f64>,
    /// Precision at 100 % recall, exact over all thresholds; `None` also when some query
    /// with a positive has a wrong best match (recall 1 is never reached).
    pub precision_at_100_recall: Option<f64>,
    /// Why metrics are missing, when they are.
    pub unavailable_reason: Option<String>,
}

impl MetricsReport {
    /// Recall@K for one K, if it was computed.
    pub fn recall(&self, k: usize) -> Option<&RecallAtK> {
        self.recall_at_k.as_ref()?.iter().find(|r| r.k == k)
    }
}

/// Computes every metric of `matrix` against `gt` (same shape, [n_ref, n_query]).
pub fn evaluate(
    matrix: &ScoreMatrix,
    gt: &GtMatrix,
    params: &MetricsParams,
) -> Result<MetricsReport, MetricsError> {
    params.validate()?;
    let columns = column_stats(matrix, gt, params.threads)?;
    let best = BestMatches::from_columns(matrix, &columns);
    let recall = recall_at_k(&columns, &params.ks);
    let curve = pr_curve(&best, params.n_thresholds);
    let auc = curve.as_ref().map(pr_auc);
    let (r_at_100p, p_at_100r) = exact_operating_points(&best);
    let unavailable_reason = if best.n_with_positive == 0 {
        Some(format!(
            "the ground truth has no positive in any of the {} query columns; recall and precision are undefined",
            matrix.n_query
        ))
    } else if curve.is_none() {
        Some("every query's best score is NaN; the PR curve has no threshold range".into())
    } else {
        None
    };
    Ok(MetricsReport {
        n_ref: matrix.n_ref,
        n_query: matrix.n_query,
        kind: matrix.kind,
        n_queries_with_positive: best.n_with_positive,
        n_nan_scores: columns.iter().map(|c| c.n_nan as u64).sum(),
        recall_at_k: recall,
        pr_curve: curve,
        pr_auc: auc,
        recall_at_100_precision: r_at_100p,
        precision_at_100_recall: p_at_100r,
        unavailable_reason,
    })
}
