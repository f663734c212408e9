//! Recall@K from the per-column counts, for any list of K and both tie policies.
//!
//! Definition (Event-LAB `utils/metrics.py`): over the query columns with at least one
//! positive, a query is a hit at K when its best positive would be among the top K rows.
//! With `n_better` rows strictly better than the best positive and `n_tied` non-positive rows
//! tied with it, the best positive's rank is `n_better` if ties break in its favour
//! (optimistic) and `n_better + n_tied` if they break against it (pessimistic). The old
//! VPR_Tutorial `argsort`-based recall lies between the two, depending on how an unstable sort
//! happened to order the ties.

use serde::{Deserialize, Serialize};

use crate::columns::ColumnStats;

/// Recall at one K, under both tie policies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecallAtK {
    /// The K.
    pub k: usize,
    /// Fraction of queries with a positive whose best positive ranks `< K` when ties break
    /// in its favour.
    pub optimistic: f64,
    /// The same fraction when ties break against it.
    pub pessimistic: f64,
    /// Hits counted for `optimistic`.
    pub hits_optimistic: usize,
    /// Hits counted for `pessimistic`.
    pub hits_pessimistic: usize,
    /// The denominator: queries with at least one positive.
    pub n_queries: usize,
}

/// Recall@K for each K in `ks` (in the given order). `None` when no column has a positive
/// (recall is undefined there).
pub fn recall_at_k(columns: &[ColumnStats], ks: &[usize]) -> Option<Vec<RecallAtK>> {
    let with_positive: Vec<&ColumnStats> = columns.iter().filter(|c| c.n_positive > 0).collect();
    let n = with_positive.len();
    if n == 0 {
        return None;
    }
    let result = ks
        .iter()
        .map(|&k| {
            let hits_optimistic = with_positive
                .iter()
                .filter(|c| (c.n_better as usize) < k)
                .count();
            let hits_pessimistic = with_positive
                .iter()
                .filter(|c| (c.n_better as usize + c.n_tied_nonmatch as usize) < k)
                .count();
            RecallAtK {
                k,
                optimistic: hits_optimistic as f64 / n as f64,
                pessimistic: hits_pessimistic as f64 / n as f64,
                hits_optimistic,
                hits_pessimistic,
                n_queries: n,
            }
        })
        .collect();
    Some(result)
}
