//! HDF5 filter pipelines: naming them, and refusing early when one is missing.
//!
//! Without this check a file compressed with a plugin filter (DSEC's Blosc, id 32001) opens
//! fine and then fails at the first read with "required filter is not registered"; the
//! check turns that into a message naming the dataset, the filter and the fix.

use crate::error::EventsError;
use hdf5::filters::Filter;
use std::path::Path;

/// The usual name of a registered HDF5 filter id.
pub(crate) fn filter_name(id: i32) -> &'static str {
    match id {
        1 => "deflate",
        2 => "shuffle",
        3 => "fletcher32",
        4 => "szip",
        5 => "nbit",
        6 => "scaleoffset",
        307 => "bzip2",
        32000 => "LZF",
        32001 => "Blosc",
        32004 => "LZ4",
        32008 => "bitshuffle",
        32013 => "ZFP",
        32015 => "Zstandard",
        32017 => "SZ",
        32026 => "Blosc2",
        _ => "unknown plugin filter",
    }
}

/// Fails with [`EventsError::MissingFilter`] if `ds` needs a filter libhdf5 lacks.
pub(crate) fn check_available(
    ds: &hdf5::Dataset,
    path: &Path,
    name: &str,
) -> Result<(), EventsError> {
    for f in ds.filters() {
        let id = match f {
            Filter::User(id, _) => id,
            _ => continue,
        };
        let avail = hdf5::sync::sync(|| unsafe { hdf5_sys::h5z::H5Zfilter_avail(id) });
        if avail <= 0 {
            let hint = match id {
                32001 => "Blosc is DSEC's compressor: repack the file with standard compression \
                          (`h5repack -f GZIP=4 in.h5 out.h5` with the hdf5plugin package's plugins on \
                          HDF5_PLUGIN_PATH) or point HDF5_PLUGIN_PATH at a Blosc plugin"
                    .to_string(),
                _ => "install the HDF5 plugin for it and set HDF5_PLUGIN_PATH, or repack the file \
                      with standard compression (h5repack -f GZIP=4)"
                    .to_string(),
            };
            return Err(EventsError::MissingFilter {
                path: path.to_path_buf(),
                dataset: name.to_string(),
                filter_id: id,
                filter_name: filter_name(id).to_string(),
                hint,
            });
        }
    }
    Ok(())
}

/// A short description of a filter pipeline (`shuffle+deflate(4)`, `lzf`, `none`).
pub(crate) fn describe(filters: &[Filter]) -> String {
    if filters.is_empty() {
        return "none".to_string();
    }
    filters
        .iter()
        .map(|f| match f {
            Filter::Deflate(level) => format!("deflate({level})"),
            Filter::Shuffle => "shuffle".to_string(),
            Filter::Fletcher32 => "fletcher32".to_string(),
            Filter::SZip(..) => "szip".to_string(),
            Filter::NBit => "nbit".to_string(),
            Filter::ScaleOffset(_) => "scaleoffset".to_string(),
            Filter::LZF => "lzf".to_string(),
            Filter::User(id, _) => format!("{}({id})", filter_name(*id).to_ascii_lowercase()),
        })
        .collect::<Vec<_>>()
        .join("+")
}
