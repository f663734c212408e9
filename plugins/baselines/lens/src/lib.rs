//! LENS — Locational Encoding with Neuromorphic Systems (Hines, Milford & Fischer, Science
//! Robotics 10(103):eads3968, 2025; github.com/AdamDHines/LENS, MIT) — natively in Rust.
//!
//! Why native: upstream needs torch, torchvision and sinabs for a network of two small
//! matrices. Here the whole method — one-pixel-per-block sampling, gamma-corrected
//! training inputs, STDP feature learning, spike-forcing output learning with threshold
//! plasticity, homeostasis and annealing, Bernoulli rate coding and the integrate-and-fire
//! simulation — is a few hundred lines of seeded, reproducible code, and reads and writes
//! upstream's `.pth` weight files so published models run here and ours run upstream.
//!
//! Layout: [`params`] (typed parameters, defaults in `lens.yaml`), [`preprocess`] (frames
//! to input vectors), [`train`], [`simulate`] (inference), [`model`] and [`torch`] (weight
//! files), [`sequence`] (diagonal filter with place ids), [`cache`] (trained models by key),
//! [`pipeline`] (everything over `FrameAccess`), [`plugin`] (the eventlab baseline). Upstream behaviour is `lens-vpr` 0.1.5,
//! with 0.1.1's differences behind [`params::LensVersion`].

pub mod cache;
pub mod error;
pub mod model;
pub mod params;
pub mod pipeline;
pub mod plugin;
pub mod preprocess;
pub mod rng;
pub mod sequence;
pub mod simulate;
pub mod torch;
pub mod train;

pub use error::LensError;
pub use model::LensModel;
pub use params::{LensParams, LensVersion, Roi};
pub use pipeline::{
    infer, obtain_model, run, sample_traverse, train_on, LensOutput, ModelSource, SampledTraverse,
};
pub use plugin::{eventlab_root_module, LensBaseline};
