//! Any event source to the standard event file, reused when the source is unchanged — the
//! step every dataset plugin whose recordings are not standard HDF5 needs in `prepare`.
//!
//! Conversion is minutes for a real recording, so `prepare` reuses an earlier output. The
//! output is trusted only with its stamp (`<events>.source.json`: source file name and
//! size, converter version) written after the atomic events file: an interrupted run leaves
//! no stamp and converts again; a replaced source (another size) converts again.

use std::path::Path;

use eventlab_core::{atomic, EventSource};
use eventlab_events::{write_standard, EventFileMeta, StreamError};
use eventlab_plugin_api::PluginError;
use serde::{Deserialize, Serialize};

/// What the stamp records.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stamp {
    /// Source file name.
    pub source: String,
    /// Source size in bytes.
    pub size: u64,
    /// `eventlab-sdk <version>` that converted it.
    pub converter: String,
}

/// The stamp of `source` as this crate would write it.
pub fn stamp_for(source: &Path) -> Result<Stamp, PluginError> {
    let size = std::fs::metadata(source)
        .map_err(|e| PluginError::io(format!("cannot read {}: {e}", source.display())))?
        .len();
    Ok(Stamp {
        source: source
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        size,
        converter: concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION")).into(),
    })
}

fn stamp_path(events: &Path) -> std::path::PathBuf {
    let mut name = events.file_name().unwrap_or_default().to_os_string();
    name.push(".source.json");
    events.with_file_name(name)
}

/// Whether `events` is a finished conversion of the source described by `stamp`.
pub fn is_current(events: &Path, stamp: &Stamp) -> bool {
    let Ok(text) = std::fs::read_to_string(stamp_path(events)) else {
        return false;
    };
    events.is_file() && serde_json::from_str::<Stamp>(&text).ok().as_ref() == Some(stamp)
}

/// Streams `source` into a new standard file at `events` (atomic), then writes the stamp.
pub fn convert<S: EventSource>(
    mut source: S,
    events: &Path,
    meta: &EventFileMeta,
    stamp: &Stamp,
) -> Result<u64, PluginError> {
    if let Some(dir) = events.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| PluginError::io(format!("cannot create {}: {e}", dir.display())))?;
    }
    let write_err =
        |e: &dyn std::fmt::Display| PluginError::io(format!("{}: {e}", events.display()));
    let summary = write_standard(&mut source, events, meta).map_err(|e| match e {
        StreamError::Source(e) => PluginError::bad_data(e.to_string()),
        StreamError::Write(e) => write_err(&e),
    })?;
    let json = serde_json::to_vec_pretty(stamp).map_err(PluginError::other)?;
    atomic::write_bytes(&stamp_path(events), &json).map_err(|e| write_err(&e))?;
    Ok(summary.n_events)
}
