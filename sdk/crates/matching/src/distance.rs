//! Pairwise distances between reference and query descriptors.
//!
//! Why here: every hand-crafted method (SAD on downsampled frames, Sparse-Event-VPR's L1 on
//! sparse pixels, ensemble-lite) ends in the same `cdist`; one implementation keeps the
//! numbers identical across methods. Each entry is summed in f64 in dimension order and then
//! narrowed to f32, so the result does not depend on the thread count (rows run in
//! parallel). For integer counts, as in Sparse-Event-VPR, the L1 distances are exact.

use eventlab_core::{MatrixKind, ScoreMatrix};
use rayon::prelude::*;

use crate::error::MatchingError;

/// The distance between two descriptors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DistanceMetric {
    /// `Σ |a - b|` (SAD, cityblock; Sparse-Event-VPR's default).
    L1,
    /// `Σ |a - b| / dim` (SeqSLAM's per-pixel SAD).
    MeanAbsolute,
    /// `sqrt(Σ (a - b)²)`.
    L2,
    /// `1 - a·b / max(|a| |b|, 1e-8)` (torch-style clamp, as upstream's `cosine_distance_torch`).
    Cosine,
}

impl std::str::FromStr for DistanceMetric {
    type Err = MatchingError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "l1" | "cityblock" | "sad" => Ok(Self::L1),
            "mean_absolute" => Ok(Self::MeanAbsolute),
            "l2" | "euclidean" => Ok(Self::L2),
            "cosine" => Ok(Self::Cosine),
            other => Err(MatchingError::InvalidParameter {
                name: "metric",
                value: other.into(),
                reason: "expected l1 (cityblock), mean_absolute, l2 (euclidean) or cosine".into(),
            }),
        }
    }
}

/// A set of equal-length descriptors, one per place, stored row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptors {
    /// Length of each descriptor.
    pub dim: usize,
    /// `place_ids.len() * dim` values.
    pub data: Vec<f32>,
    /// The place each descriptor describes.
    pub place_ids: Vec<u32>,
}

impl Descriptors {
    /// An empty set of descriptors of length `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            dim,
            data: Vec::new(),
            place_ids: Vec::new(),
        }
    }
    /// Appends the descriptor of `place_id`. Fails if its length is not `dim`.
    pub fn push(&mut self, place_id: u32, descriptor: &[f32]) -> Result<(), MatchingError> {
        if descriptor.len() != self.dim {
            return Err(MatchingError::Descriptors(format!(
                "descriptor of place {place_id} has {} values, expected {}",
                descriptor.len(),
                self.dim
            )));
        }
        self.data.extend_from_slice(descriptor);
        self.place_ids.push(place_id);
        Ok(())
    }
    /// Number of descriptors.
    pub fn len(&self) -> usize {
        self.place_ids.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.place_ids.is_empty()
    }
    /// Descriptor `i`.
    pub fn row(&self, i: usize) -> &[f32] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }
    fn check(&self, which: &str) -> Result<(), MatchingError> {
        if self.data.len() != self.place_ids.len() * self.dim {
            return Err(MatchingError::Descriptors(format!(
                "{which}: {} values for {} descriptors of length {}",
                self.data.len(),
                self.place_ids.len(),
                self.dim
            )));
        }
        Ok(())
    }
}

/// The `[n_ref, n_query]` distance matrix between `reference` and `query`, named `name`.
pub fn pairwise_distances(
    reference: &Descriptors,
    query: &Descriptors,
    metric: DistanceMetric,
    name: &str,
) -> Result<ScoreMatrix, MatchingError> {
    reference.check("reference")?;
    query.check("query")?;
    if reference.dim != query.dim {
        return Err(MatchingError::Descriptors(format!(
            "reference descriptors have {} values, query descriptors {}",
            reference.dim, query.dim
        )));
    }
    let norms = |d: &Descriptors| -> Vec<f64> {
        (0..d.len())
            .map(|i| {
                d.row(i)
                    .iter()
                    .map(|&v| f64::from(v) * f64::from(v))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    };
    let (ref_norms, query_norms) = match metric {
        DistanceMetric::Cosine => (norms(reference), norms(query)),
        _ => (Vec::new(), Vec::new()),
    };
    let n_query = query.len();
    let mut data = vec![0.0f32; reference.len() * n_query];
    if n_query > 0 {
        data.par_chunks_mut(n_query)
            .enumerate()
            .for_each(|(i, out)| {
                let a = reference.row(i);
                for (j, cell) in out.iter_mut().enumerate() {
                    let b = query.row(j);
                    *cell = match metric {
                        DistanceMetric::L1 => l1(a, b) as f32,
                        DistanceMetric::MeanAbsolute => (l1(a, b) / a.len().max(1) as f64) as f32,
                        DistanceMetric::L2 => {
                            let s: f64 = a
                                .iter()
                                .zip(b)
                                .map(|(&x, &y)| (f64::from(x) - f64::from(y)).powi(2))
                                .sum();
                            s.sqrt() as f32
                        }
                        DistanceMetric::Cosine => {
                            let dot: f64 = a
                                .iter()
                                .zip(b)
                                .map(|(&x, &y)| f64::from(x) * f64::from(y))
                                .sum();
                            (1.0 - dot / (ref_norms[i] * query_norms[j]).max(1e-8)) as f32
                        }
                    };
                }
            });
    }
    Ok(ScoreMatrix {
        n_ref: reference.len(),
        n_query,
        data,
        kind: MatrixKind::Distance,
        ref_place_ids: reference.place_ids.clone(),
        query_place_ids: query.place_ids.clone(),
        name: name.into(),
    })
}

fn l1(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (f64::from(x) - f64::from(y)).abs())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(rows: &[&[f32]], first_id: u32) -> Descriptors {
        let mut d = Descriptors::new(rows[0].len());
        for (k, r) in rows.iter().enumerate() {
            d.push(first_id + k as u32, r).unwrap();
        }
        d
    }

    #[test]
    fn metrics_by_hand() {
        let r = set(&[&[1.0, 0.0], &[0.0, 2.0]], 5);
        let q = set(&[&[1.0, 1.0], &[3.0, 0.0], &[0.0, 0.0]], 0);
        let l1 = pairwise_distances(&r, &q, DistanceMetric::L1, "x").unwrap();
        assert_eq!(l1.data, vec![1.0, 2.0, 1.0, 2.0, 5.0, 2.0]);
        assert_eq!(l1.ref_place_ids, vec![5, 6]);
        assert_eq!(l1.query_place_ids, vec![0, 1, 2]);
        let mean = pairwise_distances(&r, &q, DistanceMetric::MeanAbsolute, "x").unwrap();
        assert_eq!(mean.data, vec![0.5, 1.0, 0.5, 1.0, 2.5, 1.0]);
        let l2 = pairwise_distances(&r, &q, DistanceMetric::L2, "x").unwrap();
        assert_eq!(l2.get(1, 1), 13f32.sqrt());
        let cos = pairwise_distances(&r, &q, DistanceMetric::Cosine, "x").unwrap();
        assert!((cos.get(0, 0) - (1.0 - 1.0 / 2f32.sqrt())).abs() < 1e-6);
        assert_eq!(cos.get(0, 1), 0.0);
        assert_eq!(cos.get(0, 2), 1.0); // zero vector: clamped denominator
    }

    #[test]
    fn wrong_lengths_are_refused() {
        let mut d = Descriptors::new(3);
        assert!(d.push(0, &[1.0]).is_err());
        let r = set(&[&[1.0, 0.0]], 0);
        let q = set(&[&[1.0, 0.0, 0.0]], 0);
        assert!(pairwise_distances(&r, &q, DistanceMetric::L1, "x").is_err());
    }
}
