//! One integer ordering key per score, so every comparison in the hot loops is an integer
//! comparison that treats both matrix kinds and NaN the same way.
//!
//! Why a key instead of float comparisons: distance and similarity must be handled without
//! rewriting the matrix (`max - x` changes ties through rounding), NaN must rank below every
//! other score (float comparisons with NaN are all false, which silently turns a NaN into a
//! hit or a miss depending on the expression), and `-0.0` must tie with `0.0` as it does in
//! NumPy. The key is a `u32` where a larger key is a better score: NaN maps to 0 and every
//! other value to a key of at least `0x007F_FFFF`, so equal keys mean tied scores.

use eventlab_core::MatrixKind;

/// The key of `v` in a similarity matrix (higher is better), NaN excluded.
#[inline(always)]
fn similarity_bits(v: f32) -> u32 {
    // `+ 0.0` turns -0.0 into +0.0 (IEEE round-to-nearest), so the two zeros tie.
    let bits = (v + 0.0).to_bits();
    if bits & 0x8000_0000 != 0 {
        !bits
    } else {
        bits | 0x8000_0000
    }
}

/// The ordering key of score `v` for matrix `kind`: larger is better, equal means tied, NaN
/// is 0 (worse than everything, tied only with other NaNs).
#[inline(always)]
pub fn score_key(kind: MatrixKind, v: f32) -> u32 {
    match kind {
        MatrixKind::Similarity => SimilarityKey::key(v),
        MatrixKind::Distance => DistanceKey::key(v),
    }
}

/// A key function fixed at compile time, so the kernels are monomorphised per kind and the
/// kind branch leaves the inner loop.
pub(crate) trait KeyFn: Send + Sync {
    /// The key of `v` (see [`score_key`]).
    fn key(v: f32) -> u32;
}

/// Higher is better.
pub(crate) struct SimilarityKey;
/// Lower is better.
pub(crate) struct DistanceKey;

impl KeyFn for SimilarityKey {
    #[inline(always)]
    fn key(v: f32) -> u32 {
        let k = similarity_bits(v);
        if v.is_nan() {
            0
        } else {
            k
        }
    }
}

impl KeyFn for DistanceKey {
    /// The similarity key of `-v`: negation is exact, so a distance matrix ranks exactly
    /// as the similarity matrix of its negation.
    #[inline(always)]
    fn key(v: f32) -> u32 {
        SimilarityKey::key(-v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORDERED: [f32; 11] = [
        f32::NEG_INFINITY,
        f32::MIN,
        -1.5,
        -f32::MIN_POSITIVE,
        -1e-45,
        0.0,
        1e-45,
        f32::MIN_POSITIVE,
        1.5,
        f32::MAX,
        f32::INFINITY,
    ];

    #[test]
    fn similarity_keys_follow_value_order_and_nan_is_worst() {
        for w in ORDERED.windows(2) {
            assert!(
                score_key(MatrixKind::Similarity, w[0]) < score_key(MatrixKind::Similarity, w[1]),
                "{w:?}"
            );
        }
        let nan_key = score_key(MatrixKind::Similarity, f32::NAN);
        assert_eq!(nan_key, 0);
        assert_eq!(score_key(MatrixKind::Similarity, -f32::NAN), 0);
        assert!(score_key(MatrixKind::Similarity, f32::NEG_INFINITY) > 0);
    }

    #[test]
    fn distance_keys_reverse_the_order_and_nan_is_still_worst() {
        for w in ORDERED.windows(2) {
            assert!(
                score_key(MatrixKind::Distance, w[0]) > score_key(MatrixKind::Distance, w[1]),
                "{w:?}"
            );
        }
        assert_eq!(score_key(MatrixKind::Distance, f32::NAN), 0);
        assert!(score_key(MatrixKind::Distance, f32::INFINITY) > 0);
    }

    #[test]
    fn zeros_tie_and_negation_swaps_kinds() {
        for kind in [MatrixKind::Similarity, MatrixKind::Distance] {
            assert_eq!(score_key(kind, 0.0), score_key(kind, -0.0));
        }
        for v in ORDERED {
            assert_eq!(
                score_key(MatrixKind::Distance, v),
                score_key(MatrixKind::Similarity, -v)
            );
        }
    }
}
