//! The mean ensemble of several score matrices (Ensemble-Event-VPR, UPSTREAM.md MM4.2 step 6).
//!
//! Why a checked function instead of an element-wise sum in each method: averaging matrices
//! that cover different places, or a distance with a similarity matrix, silently produces
//! garbage. Here every member must have the same kind, shape and place ids, or the call fails
//! naming the first member that differs. The mean is a plain arithmetic mean with no
//! per-member normalisation, as upstream; sums are accumulated in f64 in member order.

use eventlab_core::ScoreMatrix;

use crate::error::{check_matrix, MatchingError};

/// The element-wise mean of `members`, named `ensemble_mean`.
pub fn mean_ensemble(members: &[ScoreMatrix]) -> Result<ScoreMatrix, MatchingError> {
    let Some(first) = members.first() else {
        return Err(MatchingError::InvalidParameter {
            name: "members",
            value: "[]".into(),
            reason: "an ensemble needs at least one matrix".into(),
        });
    };
    for (index, m) in members.iter().enumerate() {
        check_matrix(m)?;
        let mismatch = |reason: String| MatchingError::Mismatch {
            index,
            name: m.name.clone(),
            first: first.name.clone(),
            reason,
        };
        if m.kind != first.kind {
            return Err(mismatch(format!("kind {:?} vs {:?}", m.kind, first.kind)));
        }
        if (m.n_ref, m.n_query) != (first.n_ref, first.n_query) {
            return Err(mismatch(format!(
                "shape {}x{} vs {}x{}",
                m.n_ref, m.n_query, first.n_ref, first.n_query
            )));
        }
        if m.ref_place_ids != first.ref_place_ids {
            return Err(mismatch("the reference place ids differ".into()));
        }
        if m.query_place_ids != first.query_place_ids {
            return Err(mismatch("the query place ids differ".into()));
        }
    }
    let mut sum = vec![0.0f64; first.data.len()];
    for m in members {
        for (acc, &v) in sum.iter_mut().zip(&m.data) {
            *acc += f64::from(v);
        }
    }
    let n = members.len() as f64;
    Ok(ScoreMatrix {
        data: sum.into_iter().map(|s| (s / n) as f32).collect(),
        name: "ensemble_mean".into(),
        ..first.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_core::MatrixKind;

    #[test]
    fn mean_by_hand() {
        let a = ScoreMatrix::new(1, 3, vec![1.0, 2.0, 3.0], MatrixKind::Distance);
        let b = ScoreMatrix::new(1, 3, vec![3.0, 2.0, 0.0], MatrixKind::Distance);
        let c = ScoreMatrix::new(1, 3, vec![2.0, 5.0, 0.0], MatrixKind::Distance);
        let e = mean_ensemble(&[a, b, c]).unwrap();
        assert_eq!(e.data, vec![2.0, 3.0, 1.0]);
        assert_eq!(e.name, "ensemble_mean");
    }

    #[test]
    fn mismatches_are_named() {
        let a = ScoreMatrix::new(2, 2, vec![0.0; 4], MatrixKind::Distance);
        let mut b = a.clone();
        b.query_place_ids = vec![0, 7];
        b.name = "w66".into();
        let e = mean_ensemble(&[a.clone(), b]).unwrap_err().to_string();
        assert!(
            e.contains("matrix 1 (\"w66\")") && e.contains("query place ids"),
            "{e}"
        );
        let s = ScoreMatrix::new(2, 2, vec![0.0; 4], MatrixKind::Similarity);
        assert!(mean_ensemble(&[a.clone(), s])
            .unwrap_err()
            .to_string()
            .contains("kind"));
        let t = ScoreMatrix::new(2, 1, vec![0.0; 2], MatrixKind::Distance);
        assert!(mean_ensemble(&[a, t])
            .unwrap_err()
            .to_string()
            .contains("shape"));
        assert!(mean_ensemble(&[]).is_err());
    }
}
