//! The SAD baseline: the raw-image comparison that SeqSLAM (Milford & Wyeth 2012) and LENS
//! (Hines et al. 2025) report next to their methods, on event count frames.
//!
//! Why it exists: every VPR number needs a floor. SAD on small normalised images is the
//! classic one; a learned or spiking method that does not beat it has learned nothing.
//!
//! Pipeline ([`pipeline::run`]): polarity-summed count frame → area average to
//! `resolution` ([`downsample`]) → per-patch z-score ([`normalise`]) → mean absolute
//! difference between every reference and query image → optional diagonal sequence filter
//! (eventlab-matching). Frames are read one at a time; only the small images are kept.
//! [`plugin`] is the eventlab plugin glue.

#![deny(missing_docs)]

pub mod downsample;
pub mod error;
pub mod normalise;
pub mod params;
pub mod pipeline;
pub mod plugin;

pub use error::SadError;
pub use params::{Normalisation, SadParams, DEFAULT_YAML};
pub use pipeline::run;
pub use plugin::SadBaseline;
