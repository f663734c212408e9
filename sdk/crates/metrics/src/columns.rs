//! The one kernel that reads the whole matrix: per query column, everything Recall@K and
//! the PR curve need, in two passes over a block of columns.
//!
//! Why this shape: the matrix is row-major [n_ref, n_query] and can be 15,000 x 13,000
//! (780 MB of f32), so reading it is the whole cost. Columns are processed in blocks of
//! [`BLOCK_COLUMNS`] adjacent columns: for each row the block's scores are one contiguous run,
//! and the block (scores + truth) stays in the shared cache between the two passes. Pass 1
//! finds the best positive score and the best match of each column; pass 2 counts the rows
//! strictly better than, and the non-positive rows tied with, the best positive. Blocks run
//! in parallel on rayon; every count is an integer per column, so the result does not depend
//! on the number of threads or on scheduling. Nothing is sorted and nothing is copied.

use eventlab_core::{MatrixKind, ScoreMatrix};
use rayon::prelude::*;

use crate::error::MetricsError;
use crate::gt::GtMatrix;
use crate::score_key::{DistanceKey, KeyFn, SimilarityKey};

/// Columns per block. 64 columns of f32 + bool over 15,000 rows is 4.8 MB, which fits the
/// shared last-level cache for two concurrent blocks on the benchmark machine; the benchmark
/// (`examples/bench_metrics.rs`) measures other widths.
pub const BLOCK_COLUMNS: usize = 64;

/// What one query column contributes to every metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ColumnStats {
    /// Number of positive (true) ground-truth rows in the column.
    pub n_positive: u32,
    /// Rows whose score is strictly better than the best positive's (0 without positives).
    pub n_better: u32,
    /// Non-positive rows whose score ties with the best positive's (0 without positives).
    pub n_tied_nonmatch: u32,
    /// The best-scoring row (first such row on ties), the method's single best match.
    pub best_row: u32,
    /// Whether the best-scoring row is a positive.
    pub best_row_is_positive: bool,
    /// NaN scores in the column.
    pub n_nan: u32,
}

/// Computes [`ColumnStats`] for every query column, in column order.
///
/// `threads`: `None` uses rayon's global pool; `Some(n)` runs on a private pool of `n`
/// threads (the result is identical either way).
pub fn column_stats(
    matrix: &ScoreMatrix,
    gt: &GtMatrix,
    threads: Option<usize>,
) -> Result<Vec<ColumnStats>, MetricsError> {
    check_inputs(matrix, gt)?;
    let run = || match matrix.kind {
        MatrixKind::Similarity => all_columns::<SimilarityKey>(matrix, gt),
        MatrixKind::Distance => all_columns::<DistanceKey>(matrix, gt),
    };
    match threads {
        None => Ok(run()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| MetricsError::ThreadPool {
                    threads: n,
                    reason: e.to_string(),
                })?;
            Ok(pool.install(run))
        }
    }
}

/// Shapes agree, data lengths match the shapes, and rows fit the `u32` row index.
fn check_inputs(matrix: &ScoreMatrix, gt: &GtMatrix) -> Result<(), MetricsError> {
    if (matrix.n_ref, matrix.n_query) != (gt.n_ref, gt.n_query) {
        return Err(MetricsError::ShapeMismatch {
            matrix_ref: matrix.n_ref,
            matrix_query: matrix.n_query,
            gt_ref: gt.n_ref,
            gt_query: gt.n_query,
        });
    }
    let cells = matrix.n_ref.checked_mul(matrix.n_query);
    if cells != Some(matrix.data.len()) {
        return Err(MetricsError::InvalidData {
            what: "score matrix",
            reason: format!(
                "shape {}x{} does not match its {} values",
                matrix.n_ref,
                matrix.n_query,
                matrix.data.len()
            ),
        });
    }
    if cells != Some(gt.data.len()) {
        return Err(MetricsError::InvalidData {
            what: "ground truth",
            reason: format!(
                "shape {}x{} does not match its {} values",
                gt.n_ref,
                gt.n_query,
                gt.data.len()
            ),
        });
    }
    if matrix.n_ref > u32::MAX as usize {
        return Err(MetricsError::InvalidData {
            what: "score matrix",
            reason: format!(
                "{} reference rows exceed the supported {}",
                matrix.n_ref,
                u32::MAX
            ),
        });
    }
    Ok(())
}

fn all_columns<K: KeyFn>(matrix: &ScoreMatrix, gt: &GtMatrix) -> Vec<ColumnStats> {
    let n_query = matrix.n_query;
    let n_blocks = n_query.div_ceil(BLOCK_COLUMNS);
    let blocks: Vec<Vec<ColumnStats>> = (0..n_blocks)
        .into_par_iter()
        .map(|b| {
            let c0 = b * BLOCK_COLUMNS;
            let width = BLOCK_COLUMNS.min(n_query - c0);
            column_block::<K>(&matrix.data, &gt.data, matrix.n_ref, n_query, c0, width)
        })
        .collect();
    blocks.into_iter().flatten().collect()
}

/// Statistics of columns `c0 .. c0 + width` (`width <= BLOCK_COLUMNS`).
fn column_block<K: KeyFn>(
    scores: &[f32],
    truth: &[bool],
    n_ref: usize,
    n_query: usize,
    c0: usize,
    width: usize,
) -> Vec<ColumnStats> {
    let mut n_positive = [0u32; BLOCK_COLUMNS];
    // Key of the best positive; 0 (the NaN key) is neutral for max, and columns without a
    // positive are told apart by `n_positive`.
    let mut best_positive = [0u32; BLOCK_COLUMNS];
    let mut best_key = [0u32; BLOCK_COLUMNS];
    let mut best_row = [0u32; BLOCK_COLUMNS];
    let mut n_nan = [0u32; BLOCK_COLUMNS];
    for r in 0..n_ref {
        let start = r * n_query + c0;
        let row = &scores[start..start + width];
        let row_truth = &truth[start..start + width];
        for j in 0..width {
            let k = K::key(row[j]);
            let positive = row_truth[j];
            n_positive[j] += positive as u32;
            n_nan[j] += (k == 0) as u32;
            let candidate = if positive { k } else { 0 };
            best_positive[j] = best_positive[j].max(candidate);
            // Strictly greater keeps the first best row, like NumPy's argmax.
            if k > best_key[j] {
                best_key[j] = k;
                best_row[j] = r as u32;
            }
        }
    }

    let mut n_better = [0u32; BLOCK_COLUMNS];
    let mut n_tied = [0u32; BLOCK_COLUMNS];
    // Pass 2 only matters for columns with a positive.
    let pass_two = n_positive[..width].iter().any(|&n| n > 0);
    for r in (0..n_ref).filter(|_| pass_two) {
        let start = r * n_query + c0;
        let row = &scores[start..start + width];
        let row_truth = &truth[start..start + width];
        for j in 0..width {
            let k = K::key(row[j]);
            n_better[j] += (k > best_positive[j]) as u32;
            n_tied[j] += (k == best_positive[j] && !row_truth[j]) as u32;
        }
    }

    (0..width)
        .map(|j| {
            let has_positive = n_positive[j] > 0;
            let best_row_is_positive = n_ref > 0 && truth[best_row[j] as usize * n_query + c0 + j];
            ColumnStats {
                n_positive: n_positive[j],
                n_better: if has_positive { n_better[j] } else { 0 },
                n_tied_nonmatch: if has_positive { n_tied[j] } else { 0 },
                best_row: best_row[j],
                best_row_is_positive,
                n_nan: n_nan[j],
            }
        })
        .collect()
}
