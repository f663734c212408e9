//! Sparse-Event-VPR (Fischer & Milford, RA-L 2022, "How many events do you need?") as a
//! native eventlab method.
//!
//! Why native: upstream is a script that saves no matrices, samples pixels with an
//! unseeded RNG and stacks every full frame in RAM. This crate implements the published
//! algorithm exactly (UPSTREAM.md M2) — burst clipping at 10, saliency sampling of 150
//! pixels with outlier correction and local suppression (radius 7), L1 distances, the
//! valid `eye(L)/L` sequence matcher — seeded and recorded, streaming frames one at a
//! time.
//!
//! Modules: [`params`] (YAML defaults), [`saliency`] (pixel selection), [`descriptors`]
//! (frames → activity and sparse vectors), [`event_count`] (the constant-event-count
//! variant), [`pipeline`] (the run), [`plugin`] (the eventlab plugin glue).

#![deny(missing_docs)]

pub mod descriptors;
pub mod error;
pub mod event_count;
pub mod params;
pub mod pipeline;
pub mod plugin;
pub mod saliency;

pub use error::SparseEventError;
pub use params::{SparseEventParams, DEFAULT_SEED, DEFAULT_YAML};
pub use pipeline::{run, run_event_count, SparseEventOutput, StageTimings};
pub use plugin::SparseEventBaseline;
pub use saliency::Pixel;
