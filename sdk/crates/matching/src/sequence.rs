//! The diagonal sequence filter: a convolution of the score matrix with `eye(L) / L`.
//!
//! Why: single-frame matches are noisy; averaging the scores along the diagonal assumes the
//! query moves through the route at the same speed as the reference (velocity 1) and makes
//! a place's score the mean over a run of `L` consecutive places. Sparse-Event-VPR, LENS and
//! SeqMatchNet all use this filter (UPSTREAM.md M3 A); they differ only at the borders, hence
//! the three [`SequenceVariant`]s.
//!
//! Alignment (one convention for all three variants, the one Sparse-Event-VPR's evaluation
//! uses): the run of places `k, k+1, …, k+L-1` is labelled with its place at offset `L/2`
//! (integer division), i.e. `filtered[i, j] = (1/L) · Σ_{l=0}^{L-1} D[i - L/2 + l, j - L/2 + l]`.
//! - [`SequenceVariant::Valid`] keeps only runs that lie wholly inside the matrix: output
//!   `(R-L+1) x (Q-L+1)`, output row `k` covers reference rows `k..k+L` and carries the place
//!   id of row `k + L/2` (likewise for columns). This is exactly the shift
//!   `times[L//2:]` that sparse-event-vpr's `plot_gt_percentage`/`plot_gt_gps` apply to the
//!   unpadded `conv2d(D, eye(L))/L` before scoring it.
//! - [`SequenceVariant::CentredZero`] keeps the full `R x Q` shape and treats scores outside
//!   the matrix as 0, still dividing by `L` (LENS: `convolve2d(S, eye(L), 'same')/L`, whose
//!   centre is the same `L/2` offset). On a distance matrix the zero padding makes border
//!   places look closer than they are; it is meant for similarity matrices.
//! - [`SequenceVariant::Replicate`] keeps `R x Q` and fills the border with the nearest
//!   valid value (index clamping: SeqMatchNet's `[L//2 : -(L - L//2) + 1]` placement with
//!   row/column replication). SeqMatchNet does not divide by `L`; we do, which scales every
//!   score by the same constant and changes no ranking.
//!
//! Sums are accumulated in f64 in increasing `l` and divided by `L` before narrowing to f32,
//! so results do not depend on the thread count or on summation tricks.

use eventlab_core::ScoreMatrix;

use crate::error::{check_matrix, MatchingError};

/// How the sequence filter treats the borders of the matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SequenceVariant {
    /// Only complete runs: `(R-L+1) x (Q-L+1)` (Sparse-Event-VPR).
    Valid,
    /// `R x Q`, scores outside the matrix count as 0 (LENS).
    CentredZero,
    /// `R x Q`, the border copies the nearest complete run (SeqMatchNet).
    Replicate,
}

impl std::str::FromStr for SequenceVariant {
    type Err = MatchingError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "valid" => Ok(Self::Valid),
            "centred_zero" | "centered_zero" | "same" => Ok(Self::CentredZero),
            "replicate" => Ok(Self::Replicate),
            other => Err(MatchingError::InvalidParameter {
                name: "sequence_variant",
                value: other.to_string(),
                reason: "expected valid, centred_zero or replicate".into(),
            }),
        }
    }
}

impl std::fmt::Display for SequenceVariant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Valid => "valid",
            Self::CentredZero => "centred_zero",
            Self::Replicate => "replicate",
        })
    }
}

/// The place ids a valid filter of length `length` keeps from `ids`: `ids[L/2 .. L/2 + n-L+1]`.
///
/// Returns an empty list when `length` is 0 or longer than `ids`.
pub fn valid_place_ids(ids: &[u32], length: usize) -> Vec<u32> {
    if length == 0 || length > ids.len() {
        return Vec::new();
    }
    let start = length / 2;
    ids[start..start + ids.len() - length + 1].to_vec()
}

/// Applies the diagonal sequence filter of `length` places with the given border `variant`.
///
/// Works on distance and similarity matrices alike (it is a mean); the kind is kept. The
/// output is named `<name>_seq` (or `seq` for an unnamed input). `length == 1` returns the
/// input unchanged apart from the name.
pub fn sequence_filter(
    m: &ScoreMatrix,
    length: usize,
    variant: SequenceVariant,
) -> Result<ScoreMatrix, MatchingError> {
    check_matrix(m)?;
    if length == 0 {
        return Err(MatchingError::InvalidParameter {
            name: "sequence_length",
            value: "0".into(),
            reason: "a sequence has at least 1 place".into(),
        });
    }
    let name = if m.name.is_empty() {
        "seq".to_string()
    } else {
        format!("{}_seq", m.name)
    };
    let fits = length <= m.n_ref && length <= m.n_query;
    if !fits && variant != SequenceVariant::CentredZero {
        return Err(MatchingError::TooSmall {
            name: m.name.clone(),
            n_ref: m.n_ref,
            n_query: m.n_query,
            reason: format!(
                "the {variant} sequence filter of length {length} needs at least {length} places on each axis"
            ),
        });
    }
    let out = match variant {
        SequenceVariant::Valid => {
            let (rows, cols) = (m.n_ref - length + 1, m.n_query - length + 1);
            let mut data = Vec::with_capacity(rows * cols);
            for i in 0..rows {
                for j in 0..cols {
                    data.push(diagonal_mean(m, i as isize, j as isize, length));
                }
            }
            ScoreMatrix {
                n_ref: rows,
                n_query: cols,
                data,
                kind: m.kind,
                ref_place_ids: valid_place_ids(&m.ref_place_ids, length),
                query_place_ids: valid_place_ids(&m.query_place_ids, length),
                name,
            }
        }
        SequenceVariant::CentredZero => {
            let half = (length / 2) as isize;
            let mut data = Vec::with_capacity(m.data.len());
            for i in 0..m.n_ref as isize {
                for j in 0..m.n_query as isize {
                    data.push(diagonal_mean(m, i - half, j - half, length));
                }
            }
            ScoreMatrix {
                data,
                name,
                ..m.clone()
            }
        }
        SequenceVariant::Replicate => {
            let half = length / 2;
            let (max_i, max_j) = (m.n_ref - length, m.n_query - length);
            let mut data = Vec::with_capacity(m.data.len());
            for i in 0..m.n_ref {
                let si = i.saturating_sub(half).min(max_i) as isize;
                for j in 0..m.n_query {
                    let sj = j.saturating_sub(half).min(max_j) as isize;
                    data.push(diagonal_mean(m, si, sj, length));
                }
            }
            ScoreMatrix {
                data,
                name,
                ..m.clone()
            }
        }
    };
    Ok(out)
}

/// `(1/L) Σ_{l<L} D[i0+l, j0+l]`, counting entries outside the matrix as 0.
fn diagonal_mean(m: &ScoreMatrix, i0: isize, j0: isize, length: usize) -> f32 {
    let mut sum = 0.0f64;
    for l in 0..length as isize {
        let (i, j) = (i0 + l, j0 + l);
        if i >= 0 && j >= 0 && (i as usize) < m.n_ref && (j as usize) < m.n_query {
            sum += f64::from(m.data[i as usize * m.n_query + j as usize]);
        }
    }
    (sum / length as f64) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_core::MatrixKind;

    fn m3x4() -> ScoreMatrix {
        let mut m = ScoreMatrix::new(
            3,
            4,
            vec![1., 2., 3., 4., 5., 6., 7., 8., 9., 10., 11., 12.],
            MatrixKind::Distance,
        );
        m.ref_place_ids = vec![10, 11, 12];
        m.query_place_ids = vec![20, 21, 22, 23];
        m.name = "raw".into();
        m
    }

    #[test]
    fn valid_length_two_by_hand() {
        // D = [[1 2 3 4],[5 6 7 8],[9 10 11 12]]; L = 2: mean of D[i,j] and D[i+1,j+1].
        let s = sequence_filter(&m3x4(), 2, SequenceVariant::Valid).unwrap();
        assert_eq!((s.n_ref, s.n_query), (2, 3));
        assert_eq!(s.data, vec![3.5, 4.5, 5.5, 7.5, 8.5, 9.5]);
        // L/2 = 1: the run starting at row 0 is labelled with row 1's id.
        assert_eq!(s.ref_place_ids, vec![11, 12]);
        assert_eq!(s.query_place_ids, vec![21, 22, 23]);
        assert_eq!(s.name, "raw_seq");
        assert_eq!(s.kind, MatrixKind::Distance);
    }

    #[test]
    fn valid_length_three_by_hand() {
        let s = sequence_filter(&m3x4(), 3, SequenceVariant::Valid).unwrap();
        assert_eq!((s.n_ref, s.n_query), (1, 2));
        // (1+6+11)/3 = 6, (2+7+12)/3 = 7.
        assert_eq!(s.data, vec![6.0, 7.0]);
        assert_eq!(s.ref_place_ids, vec![11]);
        assert_eq!(s.query_place_ids, vec![21, 22]);
    }

    #[test]
    fn centred_zero_by_hand() {
        let s = sequence_filter(&m3x4(), 2, SequenceVariant::CentredZero).unwrap();
        assert_eq!((s.n_ref, s.n_query), (3, 4));
        // Row 0 / column 0 start outside: only D[i,j] itself contributes, halved.
        assert_eq!(
            s.data,
            vec![0.5, 1.0, 1.5, 2.0, 2.5, 3.5, 4.5, 5.5, 4.5, 7.5, 8.5, 9.5]
        );
        assert_eq!(s.ref_place_ids, vec![10, 11, 12]);
    }

    #[test]
    fn replicate_by_hand() {
        let s = sequence_filter(&m3x4(), 2, SequenceVariant::Replicate).unwrap();
        // Valid block [[3.5 4.5 5.5],[7.5 8.5 9.5]] sits at rows 1.., cols 1..; borders copy.
        assert_eq!(
            s.data,
            vec![3.5, 3.5, 4.5, 5.5, 3.5, 3.5, 4.5, 5.5, 7.5, 7.5, 8.5, 9.5]
        );
    }

    #[test]
    fn length_one_is_identity_and_errors_are_clear() {
        let m = m3x4();
        for v in [
            SequenceVariant::Valid,
            SequenceVariant::CentredZero,
            SequenceVariant::Replicate,
        ] {
            let s = sequence_filter(&m, 1, v).unwrap();
            assert_eq!(s.data, m.data);
            assert_eq!(s.ref_place_ids, m.ref_place_ids);
        }
        assert!(sequence_filter(&m, 0, SequenceVariant::Valid).is_err());
        let e = sequence_filter(&m, 4, SequenceVariant::Valid)
            .unwrap_err()
            .to_string();
        assert!(e.contains("length 4"), "{e}");
        assert!(sequence_filter(&m, 4, SequenceVariant::Replicate).is_err());
        // Zero padding is defined for any length.
        assert!(sequence_filter(&m, 4, SequenceVariant::CentredZero).is_ok());
        assert_eq!(valid_place_ids(&[1, 2, 3, 4, 5], 3), vec![2, 3, 4]);
        assert_eq!(valid_place_ids(&[1, 2, 3, 4, 5, 6], 4), vec![3, 4, 5]);
    }
}
