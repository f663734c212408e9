//! eventlab-sdk: one dependency for plugin authors.
//!
//! Why a facade: the SDK is split into small crates (core types, events, frames, ground
//! truth, metrics, matching) so each builds and tests alone; a plugin depends on this one
//! crate and sees them all under stable paths.

pub use eventlab_core as core;
