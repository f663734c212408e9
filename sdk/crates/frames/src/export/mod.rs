//! Exporters: frames and events in the formats external methods read.
//!
//! - [`png`]: PNG folders, `frame_%06d.png` plus a `timestamps.txt` sidecar — grayscale
//!   counts summed over polarity and clipped to 255 (what LENS reads), or EventCV-style
//!   red/blue (ON red, OFF blue, on white; what vprmethods and ensemble read);
//! - [`npy`]: one `.npy` stack `[N, C, H, W]` in the frames' own integer dtype;
//! - [`e2vid`]: the rpg_e2vid event text (`W H`, then `t x y p` with t in seconds from the
//!   start, nine decimals), plain or zipped.
//!
//! Every exporter writes atomically: a folder is built under a temporary name and renamed,
//! a file goes through a temporary file, so an interrupted export never looks complete.
//! Timestamps are formatted from the integer ticks exactly (never through a float), so a
//! nanosecond clock keeps its last digit.

pub mod e2vid;
pub mod npy;
pub mod png;
mod timestamps;

pub use timestamps::{format_seconds, write_timestamps};
