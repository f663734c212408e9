//! Score matrices in the standard form every method returns, and their sidecar.
//!
//! Orientation is always [n_ref, n_query]: one row per reference place, one column per
//! query place. The kind (distance: lower is better; similarity: higher is better) is
//! explicit and travels with the matrix; metrics never convert one into the other with
//! `max - x` tricks that can change ties. The sidecar lists the place ids the rows and
//! columns cover, so ground truth is built for exactly those places (sequence matching drops
//! edge places; some methods drop frames).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::atomic;
use crate::npy::{self, NpyError};

/// Whether lower or higher scores are better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MatrixKind {
    /// Lower is better.
    Distance,
    /// Higher is better.
    Similarity,
}

impl MatrixKind {
    /// Whether score `a` is strictly better than `b` for this kind.
    #[inline]
    pub fn better(self, a: f32, b: f32) -> bool {
        match self {
            MatrixKind::Distance => a < b,
            MatrixKind::Similarity => a > b,
        }
    }
}

impl std::str::FromStr for MatrixKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "distance" => Ok(Self::Distance),
            "similarity" => Ok(Self::Similarity),
            other => Err(format!(
                "unknown matrix kind {other:?}: expected distance or similarity"
            )),
        }
    }
}

/// The sidecar (`<matrix>.json`) beside every matrix `.npy`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixSidecar {
    /// Always `"ref_x_query"`.
    pub orientation: String,
    /// Distance or similarity.
    pub kind: MatrixKind,
    /// Place ids of the rows (reference places), in row order.
    pub ref_place_ids: Vec<u32>,
    /// Place ids of the columns (query places), in column order.
    pub query_place_ids: Vec<u32>,
    /// A short name for the matrix (for example `seq` or `raw`).
    #[serde(default)]
    pub name: String,
}

/// The orientation string used in every sidecar.
pub const ORIENTATION: &str = "ref_x_query";

/// A dense score matrix, row-major [n_ref, n_query], with its kind and place ids.
#[derive(Debug, Clone, PartialEq)]
pub struct ScoreMatrix {
    /// Number of rows (reference places).
    pub n_ref: usize,
    /// Number of columns (query places).
    pub n_query: usize,
    /// Scores, row-major.
    pub data: Vec<f32>,
    /// Distance or similarity.
    pub kind: MatrixKind,
    /// Place id of each row.
    pub ref_place_ids: Vec<u32>,
    /// Place id of each column.
    pub query_place_ids: Vec<u32>,
    /// Short name.
    pub name: String,
}

/// Errors reading or writing a matrix with its sidecar.
#[derive(Debug, thiserror::Error)]
pub enum MatrixError {
    /// The `.npy` part failed.
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// The sidecar could not be read.
    #[error("cannot read sidecar {path}: {reason}")]
    Sidecar {
        /// The sidecar file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// Shapes disagree.
    #[error("{path}: {reason}")]
    Shape {
        /// The matrix file.
        path: PathBuf,
        /// What disagrees.
        reason: String,
    },
    /// Writing the sidecar failed.
    #[error(transparent)]
    Write(#[from] atomic::AtomicWriteError),
}

/// The sidecar path for a matrix path: `x.npy` → `x.json`.
pub fn sidecar_path(matrix: &Path) -> PathBuf {
    matrix.with_extension("json")
}

impl ScoreMatrix {
    /// A matrix with consecutive place ids 0..n.
    pub fn new(n_ref: usize, n_query: usize, data: Vec<f32>, kind: MatrixKind) -> Self {
        assert_eq!(
            data.len(),
            n_ref * n_query,
            "matrix data does not match its shape"
        );
        Self {
            n_ref,
            n_query,
            data,
            kind,
            ref_place_ids: (0..n_ref as u32).collect(),
            query_place_ids: (0..n_query as u32).collect(),
            name: String::new(),
        }
    }

    /// Score at (reference row, query column).
    #[inline]
    pub fn get(&self, r: usize, q: usize) -> f32 {
        self.data[r * self.n_query + q]
    }

    /// Writes `<path>` (.npy, float32) and its sidecar `<path>.json`, each atomically.
    pub fn write(&self, path: &Path) -> Result<(), MatrixError> {
        npy::write(path, &[self.n_ref, self.n_query], &self.data)?;
        let sidecar = MatrixSidecar {
            orientation: ORIENTATION.into(),
            kind: self.kind,
            ref_place_ids: self.ref_place_ids.clone(),
            query_place_ids: self.query_place_ids.clone(),
            name: self.name.clone(),
        };
        let text = serde_json::to_string_pretty(&sidecar).map_err(|e| MatrixError::Sidecar {
            path: sidecar_path(path),
            reason: e.to_string(),
        })?;
        atomic::write_bytes(&sidecar_path(path), text.as_bytes())?;
        Ok(())
    }

    /// Reads a matrix and its sidecar. A float64 matrix is accepted and narrowed to f32.
    pub fn read(path: &Path) -> Result<Self, MatrixError> {
        let sc_path = sidecar_path(path);
        let text = std::fs::read_to_string(&sc_path).map_err(|e| MatrixError::Sidecar {
            path: sc_path.clone(),
            reason: e.to_string(),
        })?;
        let sidecar: MatrixSidecar =
            serde_json::from_str(&text).map_err(|e| MatrixError::Sidecar {
                path: sc_path.clone(),
                reason: e.to_string(),
            })?;
        if sidecar.orientation != ORIENTATION {
            return Err(MatrixError::Sidecar {
                path: sc_path,
                reason: format!(
                    "orientation {:?} is not {ORIENTATION:?}",
                    sidecar.orientation
                ),
            });
        }
        let mut m = Self::read_bare(path, sidecar.kind)?;
        if sidecar.ref_place_ids.len() != m.n_ref || sidecar.query_place_ids.len() != m.n_query {
            return Err(MatrixError::Shape {
                path: path.to_path_buf(),
                reason: format!(
                    "matrix is {}x{} but the sidecar lists {} reference and {} query places",
                    m.n_ref,
                    m.n_query,
                    sidecar.ref_place_ids.len(),
                    sidecar.query_place_ids.len()
                ),
            });
        }
        m.ref_place_ids = sidecar.ref_place_ids;
        m.query_place_ids = sidecar.query_place_ids;
        m.name = sidecar.name;
        Ok(m)
    }

    /// Reads a bare 2-D `.npy` (float32 or float64) as a matrix of `kind` with ids 0..n.
    pub fn read_bare(path: &Path, kind: MatrixKind) -> Result<Self, MatrixError> {
        let (shape, data) = match npy::read::<f32>(path) {
            Ok(a) => (a.shape, a.data),
            Err(NpyError::Dtype { .. }) => {
                let a = npy::read::<f64>(path)?;
                (a.shape, a.data.into_iter().map(|v| v as f32).collect())
            }
            Err(e) => return Err(e.into()),
        };
        if shape.len() != 2 {
            return Err(MatrixError::Shape {
                path: path.to_path_buf(),
                reason: format!("expected a 2-D matrix [n_ref, n_query], found shape {shape:?}"),
            });
        }
        Ok(Self::new(shape[0], shape[1], data, kind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_with_sidecar() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.npy");
        let mut m = ScoreMatrix::new(2, 3, vec![0., 1., 2., 3., 4., 5.], MatrixKind::Distance);
        m.query_place_ids = vec![4, 5, 6];
        m.name = "seq".into();
        m.write(&p).unwrap();
        let back = ScoreMatrix::read(&p).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.get(1, 2), 5.0);
    }
}
