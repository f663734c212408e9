//! LENS's sequence matching: the diagonal filter `conv2d(S, eye(L))/L` (UPSTREAM.md MM1.5
//! step 6, M3 A), with place ids that say which places each filtered score stands for.
//!
//! The numbers come from the shared `eventlab-matching` valid filter: output `k` is the mean
//! over the run of places `k … k+L−1` on both axes. Upstream never keeps place ids; its
//! alignment is implied by how it pads or slices:
//! - 0.1.5 zero-pads the valid result back to full size with `pad_top = (L−1)//2`, so the
//!   run starting at `k` is scored as place `k + (L−1)//2`;
//! - 0.1.1 keeps the valid result and slices the ground truth `GT[L−2:−1]`, i.e. place
//!   `k + L − 2` (`L ≥ 2`; for `L = 1` that slice is empty upstream, here offset 0).
//!
//! eventlab keeps only complete runs (no zero padding: padded borders would be scored
//! as matches with similarity 0) and labels them with those offsets.

use eventlab_core::ScoreMatrix;
use eventlab_matching::{sequence_filter, MatchingError, SequenceVariant};

use crate::params::LensVersion;

/// Offset of the place a run of `length` places is labelled with.
pub fn label_offset(version: LensVersion, length: usize) -> usize {
    match version {
        LensVersion::V0_1_5 => length.saturating_sub(1) / 2,
        LensVersion::V0_1_1 => length.saturating_sub(2),
    }
}

/// The sequence-filtered similarity matrix of `raw` (complete runs only), named `seq`.
pub fn lens_sequence_filter(
    raw: &ScoreMatrix,
    length: usize,
    version: LensVersion,
) -> Result<ScoreMatrix, MatchingError> {
    let mut m = sequence_filter(raw, length, SequenceVariant::Valid)?;
    let off = label_offset(version, length);
    m.ref_place_ids = raw.ref_place_ids[off..off + m.n_ref].to_vec();
    m.query_place_ids = raw.query_place_ids[off..off + m.n_query].to_vec();
    m.name = "seq".into();
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_core::MatrixKind;

    #[test]
    fn values_and_labels() {
        // 5x4 matrix with ids 10.. and 20..; L = 3.
        let data: Vec<f32> = (0..20).map(|v| v as f32).collect();
        let mut raw = ScoreMatrix::new(5, 4, data, MatrixKind::Similarity);
        raw.ref_place_ids = (10..15).collect();
        raw.query_place_ids = (20..24).collect();
        let s = lens_sequence_filter(&raw, 3, LensVersion::V0_1_5).unwrap();
        assert_eq!((s.n_ref, s.n_query), (3, 2));
        // (0,0): mean of S[0,0], S[1,1], S[2,2] = (0 + 5 + 10) / 3.
        assert_eq!(s.get(0, 0), 5.0);
        assert_eq!(s.get(2, 1), (9.0 + 14.0 + 19.0) / 3.0);
        assert_eq!(s.ref_place_ids, vec![11, 12, 13]);
        assert_eq!(s.query_place_ids, vec![21, 22]);
        let s = lens_sequence_filter(&raw, 3, LensVersion::V0_1_1).unwrap();
        assert_eq!(s.ref_place_ids, vec![11, 12, 13]);
        // Even lengths: 0.1.5 labels with (L-1)//2, 0.1.1 with L-2.
        assert_eq!(label_offset(LensVersion::V0_1_5, 10), 4);
        assert_eq!(label_offset(LensVersion::V0_1_1, 10), 8);
        let s = lens_sequence_filter(&raw, 4, LensVersion::V0_1_1).unwrap();
        assert_eq!(s.ref_place_ids, vec![12, 13]);
        assert!(lens_sequence_filter(&raw, 5, LensVersion::V0_1_5).is_err());
    }
}
