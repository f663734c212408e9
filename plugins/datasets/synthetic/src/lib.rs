//! eventlab's built-in synthetic dataset: an event camera simulated along a procedural
//! street, with several traverses of the same route and exact positions.
//!
//! Why it exists: users see eventlab work within a minute, offline, and the test suite gets
//! realistic traverses with known ground truth. The pieces, in the order data flows:
//! [`route`] (the road) → [`world`] and [`texture`] (what stands beside it) → [`motion`]
//! (where the camera is, when) → [`render`] (log intensity per pixel) → [`sim`] (the DVS
//! pixel model, as an [`eventlab_core::EventSource`]) → [`output`] (standard event file,
//! track CSV, metadata; cached). [`params`] holds every parameter and the presets of the
//! embedded `synthetic.yaml`; [`plugin`] exposes it all as the `synthetic` dataset plugin.

#![warn(missing_docs)]

pub mod camera;
pub mod fastmath;
pub mod hash;
pub mod motion;
pub mod output;
pub mod params;
pub mod plugin;
pub mod render;
pub mod route;
pub mod sim;
pub mod texture;
pub mod world;

pub use output::{generate, GenerateError, GeneratedTraverse, TraverseMetadata};
pub use params::{ParamsError, SyntheticConfig, TraverseParams};
pub use plugin::{eventlab_root_module, SyntheticDataset};
pub use sim::{EventCounts, Simulator};
