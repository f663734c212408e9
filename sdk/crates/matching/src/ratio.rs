//! The ratio test: how much better the best match is than the best match elsewhere.
//!
//! Why: a query whose best reference score is barely better than a far-away reference is an
//! unreliable match, however low its distance. Sparse-Event-VPR's "_ratio" curves threshold
//! this ratio instead of the raw score (`get_score_ratio_test`, UPSTREAM.md MM2.4 step 8).
//!
//! Definition, per query column `j`: `b` = the best reference row (first on ties; NaN scores
//! rank last), `b2` = the best row with `|b2 - b| ≥ exclusion_radius` (upstream:
//! `np.abs(refs_sorted - best) >= 3`, so rows `b-2 ..= b+2` are excluded for radius 3).
//! - distance matrices: `score_j = D[b, j] / D[b2, j]`;
//! - similarity matrices: `score_j = S[b2, j] / S[b, j]` (meaningful for non-negative
//!   similarities).
//!
//! In both cases the score is in [0, 1] for non-negative inputs and **lower is more
//! confident**. A zero denominator gives 1.0, as upstream does.

use eventlab_core::{MatrixKind, ScoreMatrix};

use crate::error::{check_matrix, MatchingError};

/// Upstream's exclusion radius (rows).
pub const DEFAULT_EXCLUSION_RADIUS: usize = 3;

/// Per-query output of [`ratio_test`].
#[derive(Debug, Clone, PartialEq)]
pub struct RatioTest {
    /// Query place id of each entry (the matrix's column ids).
    pub query_place_ids: Vec<u32>,
    /// The best reference row of each query.
    pub best_ref_index: Vec<usize>,
    /// The best reference place id of each query.
    pub best_ref_place_id: Vec<u32>,
    /// The ratio score of each query; lower is more confident.
    pub score: Vec<f32>,
}

/// Runs the ratio test on every query column of `m`.
pub fn ratio_test(m: &ScoreMatrix, exclusion_radius: usize) -> Result<RatioTest, MatchingError> {
    check_matrix(m)?;
    if exclusion_radius == 0 {
        return Err(MatchingError::InvalidParameter {
            name: "exclusion_radius",
            value: "0".into(),
            reason: "must be at least 1 (0 would let the best match be its own runner-up)".into(),
        });
    }
    if m.n_ref <= exclusion_radius {
        return Err(MatchingError::TooSmall {
            name: m.name.clone(),
            n_ref: m.n_ref,
            n_query: m.n_query,
            reason: format!(
                "the ratio test with exclusion radius {exclusion_radius} needs more than {exclusion_radius} reference places"
            ),
        });
    }
    let mut out = RatioTest {
        query_place_ids: m.query_place_ids.clone(),
        best_ref_index: Vec::with_capacity(m.n_query),
        best_ref_place_id: Vec::with_capacity(m.n_query),
        score: Vec::with_capacity(m.n_query),
    };
    let column = |j: usize| (0..m.n_ref).map(move |i| m.data[i * m.n_query + j]);
    for j in 0..m.n_query {
        // At least one row exists, so the best is found.
        let best = best_index(m.kind, column(j).enumerate()).unwrap_or(0);
        let far = column(j)
            .enumerate()
            .filter(|&(i, _)| i.abs_diff(best) >= exclusion_radius);
        // n_ref > radius, so row 0 or row n_ref-1 is always far enough from `best`.
        let second = best_index(m.kind, far).unwrap_or(0);
        let (b, s) = (m.get(best, j), m.get(second, j));
        let (num, den) = match m.kind {
            MatrixKind::Distance => (b, s),
            MatrixKind::Similarity => (s, b),
        };
        out.score.push(if den == 0.0 { 1.0 } else { num / den });
        out.best_ref_index.push(best);
        out.best_ref_place_id.push(m.ref_place_ids[best]);
    }
    Ok(out)
}

/// The first index with the best value; NaN never beats a number.
pub(crate) fn best_index(
    kind: MatrixKind,
    values: impl Iterator<Item = (usize, f32)>,
) -> Option<usize> {
    let mut best: Option<(usize, f32)> = None;
    for (i, v) in values {
        best = match best {
            None => Some((i, v)),
            Some((_, bv)) if bv.is_nan() && !v.is_nan() => Some((i, v)),
            Some((bi, bv)) => Some(if kind.better(v, bv) { (i, v) } else { (bi, bv) }),
        };
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_by_hand() {
        // One query column over 6 references.
        let m = ScoreMatrix::new(
            6,
            1,
            vec![5.0, 1.0, 2.0, 1.5, 4.0, 8.0],
            MatrixKind::Distance,
        );
        let r = ratio_test(&m, 3).unwrap();
        // Best row 1; rows 0..=3 are within |Δ| < 3; best far row is 4 (4.0).
        assert_eq!(r.best_ref_index, vec![1]);
        assert_eq!(r.score, vec![0.25]);
    }

    #[test]
    fn similarity_and_zero_denominator() {
        let s = ScoreMatrix::new(5, 1, vec![0.9, 0.2, 0.1, 0.3, 0.45], MatrixKind::Similarity);
        let r = ratio_test(&s, 3).unwrap();
        assert_eq!(r.best_ref_index, vec![0]);
        assert_eq!(r.score, vec![0.5]); // 0.45 / 0.9
        let d = ScoreMatrix::new(4, 1, vec![0.0, 3.0, 3.0, 0.0], MatrixKind::Distance);
        let r = ratio_test(&d, 3).unwrap();
        assert_eq!(r.best_ref_index, vec![0]); // first of the tied zeros
        assert_eq!(r.score, vec![1.0]); // 0 / 0 → 1.0
    }

    #[test]
    fn nan_ranks_last_and_small_matrices_are_refused() {
        let d = ScoreMatrix::new(4, 1, vec![f32::NAN, 2.0, 3.0, 4.0], MatrixKind::Distance);
        let r = ratio_test(&d, 2).unwrap();
        assert_eq!(r.best_ref_index, vec![1]);
        assert_eq!(r.score, vec![0.5]);
        assert!(ratio_test(&d, 4).is_err());
        assert!(ratio_test(&d, 0).is_err());
    }
}
