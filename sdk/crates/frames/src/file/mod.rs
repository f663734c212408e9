//! The frames HDF5 file: one per (traverse, frame parameters).
//!
//! Layout (format version [`FORMAT_VERSION`]):
//! - `/frames/counts` `[N, C, H, W]`, `uint16` when every count fits, else `uint32` (the
//!   attribute `dtype` says which); one chunk per frame, byte-shuffled and deflated, so one
//!   frame is read without touching the others;
//! - `/frames/t_start`, `/frames/t_end` `[N]` int64 ticks in the source's unit
//!   (`[t_start, t_end)`), `/frames/n_events` `[N]` uint64, `/frames/window_index` `[N]`
//!   uint64 (index before place subsampling);
//! - attributes on `/frames`: `format_version`, `params_json` (the [`crate::FrameParams`]),
//!   `source_checksum`, `time_unit`, `sensor_width`, `sensor_height`, `channel_order`
//!   (`"OFF,ON"` or `"SUM"`), `dtype`, `hot_pixels_json` (the removed pixels, `[[x, y], …]`),
//!   `stats_json` ([`crate::GenerationStats`]), `cache_key` (empty outside the cache),
//!   `compression`, `eventlab_frames_version`.
//!
//! Why: counts are stored losslessly (the original wrote float32 `.npy` per frame), the
//! parameters that made them travel with them, and timestamps are exact integers in the
//! source's declared unit. Files are written under a temporary name and renamed when
//! complete, so a reader never sees a half file.

mod read;
mod write;

pub use read::FramesFile;
pub use write::{FramesMeta, FramesWriter};

/// Version of the layout above; bump on any change (it is part of every cache key).
pub const FORMAT_VERSION: u32 = 1;

/// Channel-order attribute for split polarity.
pub const CHANNEL_ORDER_SPLIT: &str = "OFF,ON";
/// Channel-order attribute for summed polarity.
pub const CHANNEL_ORDER_SUMMED: &str = "SUM";

use hdf5::types::VarLenUnicode;

pub(crate) fn write_str_attr(loc: &hdf5::Location, name: &str, value: &str) -> hdf5::Result<()> {
    let v: VarLenUnicode = value
        .parse()
        .map_err(|e| hdf5::Error::from(format!("{e}")))?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)?
        .write_scalar(&v)
}

pub(crate) fn read_str_attr(loc: &hdf5::Location, name: &str) -> hdf5::Result<String> {
    let v: VarLenUnicode = loc.attr(name)?.read_scalar()?;
    Ok(v.as_str().to_string())
}
