//! The one kernel that reads the whole matrix: per query column, everything Recall@K and
//! the PR curve need, in two streaming passes.
//!
//! Why this shape: the matrix is row-major [n_ref, n_query] and can be 15,000 x 13,000
//! (780 MB of f32), so reading it is the whole cost. Both passes stream the rows in memory
//! order (the access pattern prefetchers and SIMD like best) and keep a small per-column state
//! (20 bytes per column: it stays in cache). Pass 1 finds, per column, the best positive's
//! score key (and how many positives share it), the best row and the counts of positives and
//! NaNs; pass 2 counts the rows strictly better than, and the rows tied with, the best
//! positive; the tied positives known from pass 1 are subtracted, so pass 2 reads only the
//! scores, not the truth.
//!
//! Parallelism: the rows are cut into contiguous bands scanned on rayon; band states are
//! merged in row order with integer sums, integer maxima and "earliest row wins" for the best
//! row. These merges are exact, so the result is identical for any number of threads or
//! bands. Nothing is sorted and the matrix is never copied.

use eventlab_core::{MatrixKind, ScoreMatrix};
use rayon::prelude::*;

use crate::error::MetricsError;
use crate::gt::GtMatrix;
use crate::score_key::{DistanceKey, KeyFn, SimilarityKey};

/// Smallest share of the matrix (bytes of scores) worth a band of its own.
const BAND_MIN_BYTES: usize = 4 << 20;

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
    let (n_ref, n_query) = (matrix.n_ref, matrix.n_query);
    if n_query == 0 {
        return Vec::new();
    }
    let bands = row_bands(n_ref, n_query);
    let scores = &matrix.data;
    let truth = &gt.data;

    // Pass 1: per band, then merged in band (row) order.
    let partial: Vec<PassOne> = bands
        .par_iter()
        .map(|rows| PassOne::scan::<K>(scores, truth, n_query, rows.clone()))
        .collect();
    let mut first = PassOne::new(n_query);
    for p in &partial {
        first.merge(p);
    }
    drop(partial);

    // Pass 2, only if some column has a positive.
    let mut second = PassTwo::new(n_query);
    if first.n_positive.iter().any(|&n| n > 0) {
        let partial: Vec<PassTwo> = bands
            .par_iter()
            .map(|rows| PassTwo::scan::<K>(scores, n_query, rows.clone(), &first.best_positive))
            .collect();
        for p in &partial {
            second.merge(p);
        }
    }

    (0..n_query)
        .map(|q| {
            let has_positive = first.n_positive[q] > 0;
            let best_row = first.best_row[q];
            ColumnStats {
                n_positive: first.n_positive[q],
                n_better: if has_positive { second.n_better[q] } else { 0 },
                n_tied_nonmatch: if has_positive {
                    second.n_tied[q] - first.n_positive_at_best[q]
                } else {
                    0
                },
                best_row,
                best_row_is_positive: n_ref > 0 && truth[best_row as usize * n_query + q],
                n_nan: first.n_nan[q],
            }
        })
        .collect()
}

/// Splits the rows into contiguous bands: enough for every worker to have several, few
/// enough that the per-band column state (20 bytes per column) stays small next to the
/// band's share of the matrix.
fn row_bands(n_ref: usize, n_query: usize) -> Vec<std::ops::Range<usize>> {
    let workers = rayon::current_num_threads().max(1);
    // At least ~4 MB of scores per band, at most 4 bands per worker.
    let min_rows = (BAND_MIN_BYTES / (4 * n_query).max(1)).max(1);
    let n_bands = (4 * workers).min(n_ref.div_ceil(min_rows)).max(1);
    let per_band = n_ref.div_ceil(n_bands).max(1);
    (0..n_ref)
        .step_by(per_band)
        .map(|r0| r0..(r0 + per_band).min(n_ref))
        .collect()
}

/// Pass 1 state over a band of rows.
struct PassOne {
    n_positive: Vec<u32>,
    /// Key of the best positive; 0 (the NaN key) is neutral for max, and columns without a
    /// positive are told apart by `n_positive`.
    best_positive: Vec<u32>,
    /// Positives whose key equals `best_positive` (so pass 2 needs no truth values).
    n_positive_at_best: Vec<u32>,
    best_key: Vec<u32>,
    best_row: Vec<u32>,
    n_nan: Vec<u32>,
}

impl PassOne {
    fn new(n_query: usize) -> Self {
        Self {
            n_positive: vec![0; n_query],
            best_positive: vec![0; n_query],
            n_positive_at_best: vec![0; n_query],
            best_key: vec![0; n_query],
            best_row: vec![0; n_query],
            n_nan: vec![0; n_query],
        }
    }

    fn scan<K: KeyFn>(
        scores: &[f32],
        truth: &[bool],
        n_query: usize,
        rows: std::ops::Range<usize>,
    ) -> Self {
        let mut s = Self::new(n_query);
        let r0 = rows.start;
        // Rows before the band start cannot win, so the band's first row seeds the state
        // (the merge then keeps the earliest best row across bands).
        s.best_row.iter_mut().for_each(|b| *b = r0 as u32);
        for r in rows {
            let row = &scores[r * n_query..(r + 1) * n_query];
            let n = row.len();
            let row_truth = &truth[r * n_query..r * n_query + n];
            let (n_positive, best_positive) = (&mut s.n_positive[..n], &mut s.best_positive[..n]);
            let at_best = &mut s.n_positive_at_best[..n];
            let (best_key, best_row, n_nan) = (
                &mut s.best_key[..n],
                &mut s.best_row[..n],
                &mut s.n_nan[..n],
            );
            let r = r as u32;
            for j in 0..n {
                let k = K::key(row[j]);
                let positive = row_truth[j];
                n_positive[j] += positive as u32;
                n_nan[j] += (k == 0) as u32;
                // A NaN positive (key 0) ties with the initial 0 and is counted, as it should.
                let new_best = positive & (k > best_positive[j]);
                let tie = positive & (k == best_positive[j]);
                at_best[j] = if new_best { 1 } else { at_best[j] + tie as u32 };
                best_positive[j] = if new_best { k } else { best_positive[j] };
                // Strictly greater keeps the first best row, like NumPy's argmax.
                let better = k > best_key[j];
                best_key[j] = if better { k } else { best_key[j] };
                best_row[j] = if better { r } else { best_row[j] };
            }
        }
        s
    }

    /// Folds in the state of the next band (later rows).
    fn merge(&mut self, later: &PassOne) {
        for q in 0..self.n_positive.len() {
            self.n_positive[q] += later.n_positive[q];
            self.n_nan[q] += later.n_nan[q];
            if later.best_positive[q] > self.best_positive[q] {
                self.best_positive[q] = later.best_positive[q];
                self.n_positive_at_best[q] = later.n_positive_at_best[q];
            } else if later.best_positive[q] == self.best_positive[q] {
                self.n_positive_at_best[q] += later.n_positive_at_best[q];
            }
            // The very first band also replaces the all-NaN seed of `new`, whose row 0 is
            // the right answer only when every score is NaN.
            if later.best_key[q] > self.best_key[q] {
                self.best_key[q] = later.best_key[q];
                self.best_row[q] = later.best_row[q];
            }
        }
    }
}

/// Pass 2 state over a band of rows.
struct PassTwo {
    n_better: Vec<u32>,
    /// Rows (positive or not) tied with the best positive.
    n_tied: Vec<u32>,
}

impl PassTwo {
    fn new(n_query: usize) -> Self {
        Self {
            n_better: vec![0; n_query],
            n_tied: vec![0; n_query],
        }
    }

    fn scan<K: KeyFn>(
        scores: &[f32],
        n_query: usize,
        rows: std::ops::Range<usize>,
        best_positive: &[u32],
    ) -> Self {
        let mut s = Self::new(n_query);
        for r in rows {
            let row = &scores[r * n_query..(r + 1) * n_query];
            let n = row.len();
            let (best_positive, n_better, n_tied) = (
                &best_positive[..n],
                &mut s.n_better[..n],
                &mut s.n_tied[..n],
            );
            for j in 0..n {
                let k = K::key(row[j]);
                n_better[j] += (k > best_positive[j]) as u32;
                n_tied[j] += (k == best_positive[j]) as u32;
            }
        }
        s
    }

    fn merge(&mut self, later: &PassTwo) {
        for q in 0..self.n_better.len() {
            self.n_better[q] += later.n_better[q];
            self.n_tied[q] += later.n_tied[q];
        }
    }
}
