//! eventlab-core: the vocabulary shared by the host, the SDK crates and every plugin.
//!
//! Why a separate crate: each SDK crate (events, frames, ground truth, metrics, matching)
//! must agree on what a timestamp unit is, how events are laid out in memory, what a place
//! is and how a score matrix and its sidecar look on disk. Keeping those here, with no heavy
//! dependencies, lets every other crate build and be tested on its own.

pub mod atomic;
pub mod cache_key;
pub mod events;
pub mod frames;
pub mod matrix;
pub mod npy;
pub mod places;
pub mod sensor;
pub mod units;

pub use events::{EventChunk, EventSource, MemorySource, StreamInfo};
pub use frames::{FrameAccess, FrameAccessError, MemoryFrames};
pub use matrix::{MatrixKind, MatrixSidecar, ScoreMatrix};
pub use places::Place;
pub use sensor::SensorSize;
pub use units::TimeUnit;
