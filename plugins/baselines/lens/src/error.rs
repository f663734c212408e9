//! The one error type of the LENS crate: each variant names the input that is wrong.

use std::path::PathBuf;

use eventlab_core::FrameAccessError;

use crate::params::InvalidParams;
use crate::preprocess::GridError;
use crate::torch::WeightFileError;

/// Why LENS could not run.
#[derive(Debug, thiserror::Error)]
pub enum LensError {
    /// Parameters out of range.
    #[error(transparent)]
    Params(#[from] InvalidParams),
    /// A frame could not be read.
    #[error("{traverse} traverse, frame {frame}: {source}")]
    Frames {
        /// `reference` or `query`.
        traverse: &'static str,
        /// Frame index.
        frame: usize,
        /// The reader's error.
        source: FrameAccessError,
    },
    /// A traverse has no frames.
    #[error("the {0} traverse has no frames")]
    EmptyTraverse(&'static str),
    /// The sampling grid does not fit the frames.
    #[error("{traverse} traverse: {source}")]
    Grid {
        /// `reference` or `query`.
        traverse: &'static str,
        /// What does not fit.
        source: GridError,
    },
    /// A weight file is unreadable or not a LENS model.
    #[error(transparent)]
    Weights(#[from] WeightFileError),
    /// The model does not fit the frames.
    #[error("model does not fit the data: {0}")]
    ModelMismatch(String),
    /// The model cache could not be written.
    #[error("model cache {path}: {reason}")]
    Cache {
        /// The cache file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// The sequence filter refused the matrix.
    #[error(transparent)]
    Matching(#[from] eventlab_matching::MatchingError),
}
