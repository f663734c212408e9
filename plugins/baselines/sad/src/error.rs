//! Errors of the SAD baseline; each names the traverse, frame or key at fault.

use eventlab_matching::MatchingError;

/// Why a SAD run failed.
#[derive(Debug, thiserror::Error)]
pub enum SadError {
    /// A parameter is missing, unknown or out of range.
    #[error("sad parameters: {0}")]
    Params(String),
    /// A frame could not be read.
    #[error("{traverse} traverse, frame {index}: {reason}")]
    Frame {
        /// `reference` or `query`.
        traverse: &'static str,
        /// The frame index.
        index: usize,
        /// The reader's message.
        reason: String,
    },
    /// The traverses cannot be used.
    #[error("{0}")]
    Input(String),
    /// A matcher refused its input.
    #[error(transparent)]
    Matching(#[from] MatchingError),
}
