//! eventlab-sdk: one dependency for plugin authors.
//!
//! Why a facade: the SDK is split into small crates (core types, events, frames, ground
//! truth, metrics, matching) so each builds and tests alone; a plugin depends on this one
//! crate and sees them all under stable paths.

pub mod convert;
pub mod params;
pub mod plugin_io;

pub use eventlab_core as core;
pub use eventlab_events as events;
pub use eventlab_frames as frames;
pub use eventlab_groundtruth as groundtruth;
pub use eventlab_matching as matching;
pub use eventlab_metrics as metrics;
