//! The metric part of a run record: typed, with optional parts, and no free-form JSON.
//!
//! Why typed: the report groups and averages these numbers across runs; a typed struct means
//! a misspelt key is a compile error in the host, not a silently empty spreadsheet column.
//! The metrics crate computes them (`eventlab-metrics`); the host converts its report into
//! these structs so that the stored format does not change whenever the metric code does.

use serde::{Deserialize, Serialize};

/// Everything a run measured. A VPR run fills `vpr` (one entry per scored matrix); a SLAM
/// run fills `slam`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// One entry per scored matrix (most methods return one; some return a raw and a
    /// sequence-matched matrix).
    #[serde(default)]
    pub vpr: Vec<VprMetrics>,
    /// Trajectory accuracy of a SLAM run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slam: Option<SlamMetrics>,
}

/// Place-recognition metrics of one score matrix against its ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VprMetrics {
    /// The matrix's short name (for example `raw` or `seq`); unique within a run.
    pub matrix: String,
    /// Recall@K for every K asked for, in increasing K.
    pub recall_at_k: Vec<RecallAtK>,
    /// Precision-recall points, in the order of decreasing threshold.
    #[serde(default)]
    pub pr_curve: Vec<PrPoint>,
    /// Area under the PR curve (trapezoids over recall-sorted points); NaN when undefined.
    #[serde(with = "crate::nan_null")]
    pub pr_auc: f64,
    /// Number of reference places (matrix rows).
    pub n_ref: usize,
    /// Number of query places (matrix columns).
    pub n_query: usize,
    /// Number of queries with at least one true match (the recall denominator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_query_with_match: Option<usize>,
    /// The matrix file inside the run directory (for example `matrix_raw.npy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix_file: Option<String>,
    /// The ground-truth file inside the run directory (for example `gt_raw.npy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_truth_file: Option<String>,
    /// Whether the matrix was scored as distances or similarities.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<eventlab_core::MatrixKind>,
    /// NaN scores found in the matrix.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_nan_scores: Option<u64>,
    /// Highest recall reached at 100 % precision.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub recall_at_100_precision: Option<f64>,
    /// Precision at 100 % recall (absent when recall 1 is never reached).
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub precision_at_100_recall: Option<f64>,
    /// Why metrics are missing, when the metric code could not compute them (for example
    /// no query has a true match).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unavailable_reason: Option<String>,
}

impl Default for VprMetrics {
    /// No metrics: an empty name, no Recall@K, no PR points and an undefined (NaN) PR-AUC.
    fn default() -> Self {
        Self {
            matrix: String::new(),
            recall_at_k: Vec::new(),
            pr_curve: Vec::new(),
            pr_auc: f64::NAN,
            n_ref: 0,
            n_query: 0,
            n_query_with_match: None,
            matrix_file: None,
            ground_truth_file: None,
            kind: None,
            n_nan_scores: None,
            recall_at_100_precision: None,
            precision_at_100_recall: None,
            unavailable_reason: None,
        }
    }
}

impl VprMetrics {
    /// The Recall@K entry for `k`, if it was computed.
    pub fn recall(&self, k: u32) -> Option<&RecallAtK> {
        self.recall_at_k.iter().find(|r| r.k == k)
    }
}

/// Recall@K under both tie policies.
///
/// Optimistic counts a query as found when its best true match is not beaten by more than
/// K-1 scores; pessimistic also counts non-matches tied with it against it. The two are
/// equal on tie-free matrices; the gap shows how much a result depends on ties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecallAtK {
    /// K.
    pub k: u32,
    /// Recall@K with ties counted in the query's favour; NaN when no query has a match.
    #[serde(with = "crate::nan_null")]
    pub optimistic: f64,
    /// Recall@K with ties counted against the query; NaN when no query has a match.
    #[serde(with = "crate::nan_null")]
    pub pessimistic: f64,
    /// Queries found under the optimistic policy (the numerator), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hits_optimistic: Option<usize>,
    /// Queries found under the pessimistic policy, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hits_pessimistic: Option<usize>,
}

/// One point of a precision-recall curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrPoint {
    /// The score threshold of this point (`None` for the conventional (R=0, P=1) start).
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub threshold: Option<f64>,
    /// Precision in [0, 1].
    #[serde(with = "crate::nan_null")]
    pub precision: f64,
    /// Recall in [0, 1]; NaN when no query has a match.
    #[serde(with = "crate::nan_null")]
    pub recall: f64,
}

/// How an estimated trajectory was aligned to the ground truth before measuring error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Alignment {
    /// Rotation and translation (stereo / inertial methods with metric scale).
    Se3,
    /// Rotation, translation and scale (monocular methods).
    Sim3,
    /// No alignment.
    None,
}

/// Absolute trajectory error of a SLAM run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlamMetrics {
    /// Root-mean-square absolute trajectory error after alignment, metres.
    #[serde(with = "crate::nan_null")]
    pub ate_rmse_m: f64,
    /// The alignment used.
    pub alignment: Alignment,
    /// Number of estimated poses associated with a ground-truth pose.
    pub n_matched_poses: usize,
    /// The scale of a Sim(3) alignment.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub scale: Option<f64>,
    /// Mean absolute trajectory error, metres.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub ate_mean_m: Option<f64>,
    /// Median absolute trajectory error, metres.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub ate_median_m: Option<f64>,
    /// Largest absolute trajectory error, metres.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub ate_max_m: Option<f64>,
}
