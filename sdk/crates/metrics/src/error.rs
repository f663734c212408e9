//! The errors metrics can report: bad shapes and parameters from the caller, and unreadable
//! or malformed files from the `eventlab metrics` command. Each message names what is wrong
//! and, for files, which file.

use std::path::PathBuf;

use eventlab_core::matrix::MatrixError;
use eventlab_core::npy::NpyError;

/// Why metrics could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// The score matrix and the ground truth disagree in shape.
    #[error(
        "the score matrix is {matrix_ref}x{matrix_query} (ref x query) but the ground truth is \
         {gt_ref}x{gt_query}; ground truth must be built for exactly the places the matrix covers"
    )]
    ShapeMismatch {
        /// Reference rows of the matrix.
        matrix_ref: usize,
        /// Query columns of the matrix.
        matrix_query: usize,
        /// Reference rows of the ground truth.
        gt_ref: usize,
        /// Query columns of the ground truth.
        gt_query: usize,
    },
    /// A matrix or ground-truth value is internally inconsistent (data length vs shape, or
    /// too many rows to index).
    #[error("invalid {what}: {reason}")]
    InvalidData {
        /// Which input (`score matrix` or `ground truth`).
        what: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A parameter is out of range.
    #[error("invalid metrics parameter: {0}")]
    InvalidParams(String),
    /// The worker pool could not be built.
    #[error("cannot start {threads} metric worker threads: {reason}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// Why it failed.
        reason: String,
    },
    /// Reading the matrix (and its sidecar) failed.
    #[error(transparent)]
    Matrix(#[from] MatrixError),
    /// Reading a `.npy` file failed.
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// The ground-truth file is readable but not a valid ground truth.
    #[error("{path} is not a valid ground truth: {reason}")]
    GtFormat {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The matrix kind is known neither from a sidecar nor from the caller.
    #[error(
        "the kind of {path} is unknown: it has no sidecar {sidecar}; pass --kind distance or \
         --kind similarity"
    )]
    MissingKind {
        /// The matrix file.
        path: PathBuf,
        /// The sidecar path that was looked for.
        sidecar: PathBuf,
    },
    /// The caller's kind contradicts the sidecar's.
    #[error(
        "{path}: its sidecar says the matrix is a {sidecar_kind:?} matrix but {given:?} was \
         requested; drop --kind or fix the sidecar"
    )]
    KindConflict {
        /// The matrix file.
        path: PathBuf,
        /// The kind the sidecar declares.
        sidecar_kind: eventlab_core::MatrixKind,
        /// The kind the caller gave.
        given: eventlab_core::MatrixKind,
    },
}
