//! eventlab-matching: the matchers every VPR method shares, over [`ScoreMatrix`].
//!
//! Why one crate: Sparse-Event-VPR, LENS, SAD baselines and ensembles all end with the same
//! few steps (a distance between descriptors, a sequence filter along the diagonal, a ratio
//! test, an ensemble mean). Written once, with the alignment of the place ids fixed and
//! documented, they give the same numbers for every method, and metrics are computed on
//! exactly the places each matrix covers.
//!
//! All functions take and return [`ScoreMatrix`] in `[n_ref, n_query]` orientation with its
//! [`MatrixKind`](eventlab_core::MatrixKind) and place ids, and fail with a
//! [`MatchingError`] that names the matrix and the problem.
//!
//! - [`distance`]: L1 / mean-absolute / L2 / cosine between descriptor sets;
//! - [`sequence`]: the diagonal `eye(L)/L` filter (valid, centred zero-padding, replicate);
//! - [`seqslam`]: SeqSLAM's contrast enhancement and velocity search;
//! - [`ratio`]: the ratio test (best vs best outside an exclusion radius);
//! - [`ensemble`]: the checked mean of several matrices.

#![deny(missing_docs)]

pub mod distance;
pub mod ensemble;
pub mod error;
pub mod ratio;
pub mod seqslam;
pub mod sequence;

pub use distance::{pairwise_distances, Descriptors, DistanceMetric};
pub use ensemble::mean_ensemble;
pub use error::MatchingError;
pub use eventlab_core::ScoreMatrix;
pub use ratio::{ratio_test, RatioTest, DEFAULT_EXCLUSION_RADIUS};
pub use seqslam::{contrast_enhance, seqslam_search, SeqSlamMatch, SeqSlamParams, SeqSlamResult};
pub use sequence::{sequence_filter, valid_place_ids, SequenceVariant};
