//! Errors of the Sparse-Event-VPR method; each names the traverse, frame or key at fault.

use eventlab_matching::MatchingError;

/// Why a Sparse-Event-VPR run failed.
#[derive(Debug, thiserror::Error)]
pub enum SparseEventError {
    /// A parameter is missing, unknown or out of range.
    #[error("sparse_event parameters: {0}")]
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
    /// The traverses cannot be compared or used.
    #[error("{0}")]
    Input(String),
    /// The pixel sampler could not place the requested pixels.
    #[error(
        "could only place {found} of {wanted} pixels more than {radius} px apart after {rejections} consecutive rejected draws: lower num_target_pixels or local_suppression_radius"
    )]
    PixelSelection {
        /// Pixels accepted.
        found: usize,
        /// Pixels requested.
        wanted: usize,
        /// The suppression radius.
        radius: f64,
        /// The rejection limit that was hit.
        rejections: usize,
    },
    /// The events of the constant-event-count variant could not be read.
    #[error("{traverse} events: {reason}")]
    Events {
        /// `reference` or `query`.
        traverse: &'static str,
        /// The source's message.
        reason: String,
    },
    /// A matcher refused its input.
    #[error(transparent)]
    Matching(#[from] MatchingError),
}
