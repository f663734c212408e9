//! eventlab-frames: events → frames, the frames HDF5 file, the frames cache, exporters for
//! external methods, and the frame benchmark.
//!
//! Why one crate for all of this: every method must see *identical* frames for the same
//! traverse and parameters (the original built frames in each wrapper, with different
//! polarity orders and offsets). Generation ([`generate`]) is the single implementation;
//! its output is stored once per (traverse, parameters) in a frames file ([`mod@file`]), found
//! again through a content-addressed cache ([`cache`]), and converted to what external
//! methods read ([`export`]).
//!
//! Channel order, everywhere: with split polarity, channel 0 = OFF (p = 0), channel 1 = ON
//! (p = 1), as `eventlab_core::frames` documents.

#![deny(missing_docs)]

mod accumulator;
pub mod bench;
pub mod cache;
mod check;
pub mod count_match;
pub mod error;
pub mod export;
pub mod file;
pub mod generate;
pub mod hot_pixels;
mod kernels;
pub mod parallel;
pub mod params;
pub mod pipeline;
pub mod subsample;

pub use bench::{run_frames_benchmark, BenchOptions, BenchReport};
pub use cache::{CacheEntry, FrameCache};
pub use count_match::{match_event_counts, CountMatch};
pub use error::FramesError;
pub use file::{FramesFile, FramesMeta, FramesWriter};
pub use generate::{
    generate_frames, generate_frames_prefetched, generate_in_memory, FrameBuilder, FrameLayout,
    FrameSink, GenerationStats,
};
pub use hot_pixels::HotPixelSet;
pub use parallel::{
    generate_frames_parallel, generate_frames_parallel_with, runs_in_parallel, ParallelOptions,
};
pub use params::{
    FrameMode, FrameParams, HotPixelDetection, HotPixelParams, PolarityMode, StartOffset,
};
pub use pipeline::build_frames_file;
