//! `eventlab metrics MATRIX.npy GT.npy [--kind] [--k 1,5,10]`: score any matrix file.
//!
//! Why a library function: the CLI stays a thin argument parser, and tests drive exactly
//! what users run. The matrix kind comes from the sidecar (`MATRIX.json`) when there is
//! one, otherwise from the caller; a bare `.npy` with no kind is refused, because guessing
//! distance vs similarity silently inverts every number.

use std::path::Path;

use eventlab_core::matrix::sidecar_path;
use eventlab_core::{MatrixKind, ScoreMatrix};

use crate::error::MetricsError;
use crate::evaluate::{evaluate, MetricsParams, MetricsReport, DEFAULT_KS};
use crate::gt::GtMatrix;

/// Reads a ground-truth `.npy` (bool, or uint8 holding 0/1).
pub fn read_gt_npy(path: &Path) -> Result<GtMatrix, MetricsError> {
    GtMatrix::read_npy(path)
}

/// Scores `matrix_npy` (float32 or float64, [n_ref, n_query]) against `gt_npy`.
///
/// `kind` is needed only when the matrix has no sidecar; when both exist they must agree.
/// An empty `ks` means [`DEFAULT_KS`].
pub fn metrics_command(
    matrix_npy: &Path,
    gt_npy: &Path,
    kind: Option<MatrixKind>,
    ks: &[usize],
) -> Result<MetricsReport, MetricsError> {
    let sidecar = sidecar_path(matrix_npy);
    let matrix = if sidecar.is_file() {
        let m = ScoreMatrix::read(matrix_npy)?;
        if let Some(given) = kind {
            if given != m.kind {
                return Err(MetricsError::KindConflict {
                    path: matrix_npy.to_path_buf(),
                    sidecar_kind: m.kind,
                    given,
                });
            }
        }
        m
    } else {
        let kind = kind.ok_or_else(|| MetricsError::MissingKind {
            path: matrix_npy.to_path_buf(),
            sidecar,
        })?;
        ScoreMatrix::read_bare(matrix_npy, kind)?
    };
    let gt = read_gt_npy(gt_npy)?;
    let params = MetricsParams {
        ks: if ks.is_empty() {
            DEFAULT_KS.to_vec()
        } else {
            ks.to_vec()
        },
        ..MetricsParams::default()
    };
    evaluate(&matrix, &gt, &params)
}
