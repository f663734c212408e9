//! eventlab-metrics: the place-recognition metrics every method is scored with.
//!
//! Why one shared crate: published numbers are only comparable when every method is scored
//! by the same code on the same ground truth. The host calls [`evaluate`] on each method's
//! score matrix; nothing here knows which method produced it.
//!
//! What it computes (definitions follow Event-LAB's MIT `utils/metrics.py` and, for the PR
//! curve, the VPR_Tutorial `createPR(matching='single')` it replaced; the differences are
//! listed below):
//! - **Recall@K** for any list of K, under both tie policies, sort-free in O(R·Q): per query
//!   column with at least one positive, `n_better` = rows strictly better than the best
//!   positive, `n_tied` = non-positive rows tied with it; a hit at K is `n_better < K`
//!   (optimistic) or `n_better + n_tied < K` (pessimistic).
//! - **PR curve** over the single best match of each query at `n_thresholds` thresholds
//!   spaced evenly from the best to the worst best-match score, starting at (P=1, R=0), with
//!   P=1 where nothing is selected; **PR-AUC** by the trapezoid rule over the points sorted
//!   by recall (stable), summed the way NumPy sums, so the value matches `np.trapz` to the bit.
//! - **R@100P** and **P@100R**, exact over every possible threshold (not just the grid).
//!
//! Deliberate differences from the original:
//! - Distance matrices are scored as distances (lower is better, threshold comparison
//!   flipped), never converted with `max - x`, which can merge or split ties; the result equals
//!   scoring the similarity matrix `-D`, bit for bit.
//! - NaN scores rank below every other score (NumPy's `argmax` and `max` let NaN win).
//! - A matrix whose ground truth has no positive column yields no metric plus a reason,
//!   rather than NaN with a warning.
//! - The ground truth must have exactly the matrix's shape: there is no nearest-neighbour
//!   resize (the original's implicit time-warp); ground truth is built for the places the
//!   matrix covers.
//!
//! Where [`GtMatrix`] lives: here, because metrics are its first consumer and must not depend
//! on how ground truth is made; `eventlab-groundtruth` depends on this crate and builds it.

#![deny(missing_docs)]

mod columns;
mod command;
mod error;
mod evaluate;
mod gt;
mod numpy_compat;
mod pr;
mod recall;
mod score_key;

pub use columns::{column_stats, ColumnStats};
pub use command::{metrics_command, read_gt_npy};
pub use error::MetricsError;
pub use evaluate::{evaluate, MetricsParams, MetricsReport, DEFAULT_KS, EXTENDED_KS};
pub use gt::GtMatrix;
pub use numpy_compat::{linspace, pairwise_sum, trapezoid};
pub use pr::{exact_operating_points, pr_auc, pr_curve, BestMatches, PrCurve};
pub use recall::{recall_at_k, RecallAtK};
pub use score_key::score_key;

pub use eventlab_core::MatrixKind;
