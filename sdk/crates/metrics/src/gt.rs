//! The ground-truth matrix: which (reference place, query place) pairs are true matches.
//!
//! It has the same orientation as every score matrix ([n_ref, n_query], row-major, one
//! column per query) and is built for exactly the places the matrix covers, so metrics never
//! resize it. On disk it is a boolean `.npy` (`|b1`), which NumPy reads as `bool`; the
//! original's `uint8` 0/1 files are read too.

use std::path::Path;

use eventlab_core::npy::{self, NpyError};

use crate::error::MetricsError;

/// Ground truth: `data[r * n_query + q]` is true when reference place `r` and query place
/// `q` show the same place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GtMatrix {
    /// Number of rows (reference places).
    pub n_ref: usize,
    /// Number of columns (query places).
    pub n_query: usize,
    /// Row-major truth values, `n_ref * n_query` of them.
    pub data: Vec<bool>,
}

impl GtMatrix {
    /// Wraps row-major `data`, checking that it has `n_ref * n_query` values.
    pub fn new(n_ref: usize, n_query: usize, data: Vec<bool>) -> Result<Self, MetricsError> {
        let expected = n_ref
            .checked_mul(n_query)
            .ok_or_else(|| MetricsError::InvalidData {
                what: "ground truth",
                reason: format!("shape {n_ref}x{n_query} overflows"),
            })?;
        if data.len() != expected {
            return Err(MetricsError::InvalidData {
                what: "ground truth",
                reason: format!(
                    "shape {n_ref}x{n_query} needs {expected} values, found {}",
                    data.len()
                ),
            });
        }
        Ok(Self {
            n_ref,
            n_query,
            data,
        })
    }

    /// An all-false matrix.
    pub fn empty(n_ref: usize, n_query: usize) -> Self {
        Self {
            n_ref,
            n_query,
            data: vec![false; n_ref * n_query],
        }
    }

    /// Whether (reference `r`, query `q`) is a match.
    #[inline]
    pub fn get(&self, r: usize, q: usize) -> bool {
        self.data[r * self.n_query + q]
    }

    /// Sets (reference `r`, query `q`).
    #[inline]
    pub fn set(&mut self, r: usize, q: usize, value: bool) {
        self.data[r * self.n_query + q] = value;
    }

    /// Number of true cells.
    pub fn count_positive(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// Number of query columns with at least one true cell.
    pub fn queries_with_positive(&self) -> usize {
        let mut any = vec![false; self.n_query];
        for row in self.data.chunks_exact(self.n_query.max(1)) {
            for (a, &b) in any.iter_mut().zip(row) {
                *a |= b;
            }
        }
        any.iter().filter(|&&b| b).count()
    }

    /// Writes the matrix as a boolean `.npy` file, atomically.
    pub fn write_npy(&self, path: &Path) -> Result<(), MetricsError> {
        npy::write(path, &[self.n_ref, self.n_query], &self.data)?;
        Ok(())
    }

    /// Reads a 2-D `.npy` of dtype `bool` or `uint8` (values 0 or 1 only).
    pub fn read_npy(path: &Path) -> Result<Self, MetricsError> {
        let (shape, data) = match npy::read::<bool>(path) {
            Ok(a) => (a.shape, a.data),
            Err(NpyError::Dtype { .. }) => {
                let a = npy::read::<u8>(path).map_err(|e| match e {
                    NpyError::Dtype { found, .. } => MetricsError::GtFormat {
                        path: path.to_path_buf(),
                        reason: format!("dtype {found} is not bool or uint8"),
                    },
                    other => other.into(),
                })?;
                if let Some((i, v)) = a.data.iter().enumerate().find(|(_, &v)| v > 1) {
                    return Err(MetricsError::GtFormat {
                        path: path.to_path_buf(),
                        reason: format!("uint8 value {v} at flat index {i}; expected only 0 or 1"),
                    });
                }
                (a.shape, a.data.into_iter().map(|v| v == 1).collect())
            }
            Err(e) => return Err(e.into()),
        };
        if shape.len() != 2 {
            return Err(MetricsError::GtFormat {
                path: path.to_path_buf(),
                reason: format!("expected a 2-D matrix [n_ref, n_query], found shape {shape:?}"),
            });
        }
        Ok(Self {
            n_ref: shape[0],
            n_query: shape[1],
            data,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_checks_length_and_counts() {
        assert!(GtMatrix::new(2, 3, vec![false; 5]).is_err());
        let mut g = GtMatrix::empty(2, 3);
        g.set(1, 2, true);
        g.set(0, 2, true);
        assert!(g.get(1, 2) && !g.get(1, 1));
        assert_eq!(g.count_positive(), 2);
        assert_eq!(g.queries_with_positive(), 1);
    }

    #[test]
    fn npy_round_trip_and_uint8_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("gt.npy");
        let g = GtMatrix::new(2, 2, vec![true, false, false, true]).unwrap();
        g.write_npy(&p).unwrap();
        assert_eq!(GtMatrix::read_npy(&p).unwrap(), g);

        npy::write(&p, &[2, 2], &[1u8, 0, 0, 1]).unwrap();
        assert_eq!(GtMatrix::read_npy(&p).unwrap(), g);

        npy::write(&p, &[2, 2], &[1u8, 0, 2, 1]).unwrap();
        let err = GtMatrix::read_npy(&p).unwrap_err().to_string();
        assert!(
            err.contains("value 2 at flat index 2") && err.contains("gt.npy"),
            "{err}"
        );

        npy::write(&p, &[4], &[1u8, 0, 0, 1]).unwrap();
        let err = GtMatrix::read_npy(&p).unwrap_err().to_string();
        assert!(err.contains("2-D"), "{err}");

        npy::write(&p, &[2, 2], &[1.0f32, 0.0, 0.0, 1.0]).unwrap();
        let err = GtMatrix::read_npy(&p).unwrap_err().to_string();
        assert!(err.contains("<f4 is not bool or uint8"), "{err}");
    }
}
