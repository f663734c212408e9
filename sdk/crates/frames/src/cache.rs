//! The frames cache: one frames file per (source content, frame parameters).
//!
//! Why content-addressed: the original keyed derived files by names (sequence, window) and
//! reused stale ones when an offset or hot-pixel setting changed. Here the key is a
//! [`CacheKey`] over the source file's checksum, *every* frame parameter (destructured
//! exhaustively, so a new parameter cannot be forgotten — it fails to compile here), the
//! checksum of the hot-pixel list's *content* (not its path), the frames file format version
//! and the generator version. A changed input always gives a different file name.
//!
//! Layout: `<root>/frames-<key16>.h5`, plus `<root>/frames-<key16>.key.json` holding the
//! canonical key text (provenance; never read back to decide anything).
//!
//! Concurrency: each builder writes its own temporary file and renames it into place, so
//! two processes building the same key at once both succeed and the last rename wins; the
//! two files are identical in content (generation is deterministic and the file stores no
//! creation times), so which one wins does not matter. An entry is only reused after it
//! opens as a valid frames file carrying the expected full key; anything else is rebuilt.

use eventlab_core::cache_key::{sha256_file, CacheKey};
use eventlab_core::EventSource;
use std::path::{Path, PathBuf};

use crate::file::{FramesFile, FORMAT_VERSION};
use crate::params::{FrameParams, HotPixelParams};
use crate::pipeline::build_frames_file;
use crate::FramesError;

/// Version of the frame-generation rules; bump when the same parameters would give
/// different frames.
pub const GENERATOR_VERSION: u32 = 1;

/// A folder of cached frames files.
#[derive(Debug, Clone)]
pub struct FrameCache {
    root: PathBuf,
}

/// Whether [`FrameCache::get_or_build_with`] reused an entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CacheEntry {
    /// The frames file.
    pub path: PathBuf,
    /// Whether it was built by this call (false: reused).
    pub built: bool,
    /// The full key (hex SHA-256).
    pub key: String,
}

impl FrameCache {
    /// A cache under `root` (created on first build).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    /// The cache folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The key of the frames of a source with `source_checksum` under `params`. Reads the
    /// hot-pixel list (if any) to checksum its content.
    pub fn key(
        &self,
        source_checksum: &str,
        params: &FrameParams,
    ) -> Result<CacheKey, FramesError> {
        let FrameParams {
            mode,
            start_offset,
            polarity,
            hot_pixels: HotPixelParams { list_file, detect },
            filter_places_sec,
        } = params;
        let list_sha = match list_file {
            Some(p) => Some(sha256_file(p).map_err(|e| FramesError::io(p, e))?),
            None => None,
        };
        Ok(CacheKey::new("frames", FORMAT_VERSION)
            .part("generator_version", &GENERATOR_VERSION)
            .part("source_checksum", &source_checksum)
            .part("mode", mode)
            .part("start_offset", start_offset)
            .part("polarity", polarity)
            .part("hot_pixel_list_sha256", &list_sha)
            .part("hot_pixel_detect", detect)
            .part("filter_places_sec", filter_places_sec))
    }

    /// Where the entry for `key` lives.
    pub fn path_for(&self, key: &CacheKey) -> PathBuf {
        self.root.join(format!("frames-{}.h5", key.short()))
    }

    /// The cached frames for `params` over the event file at `source_path` (any layout
    /// [`eventlab_events::EventReader`] reads) whose content has `source_checksum`, building
    /// them if there is no valid entry. Returns the frames file's path.
    pub fn get_or_build(
        &self,
        source_path: &Path,
        source_checksum: &str,
        params: &FrameParams,
    ) -> Result<PathBuf, FramesError> {
        // build_frames_file turns the reader's own streaming checks off.
        let mut open =
            || eventlab_events::EventReader::open(source_path).map_err(FramesError::source);
        Ok(self
            .get_or_build_with(source_checksum, params, &mut open)?
            .path)
    }

    /// The cached frames for `params` over the source that `open_source` opens, building them
    /// if there is no valid entry.
    pub fn get_or_build_with<S: EventSource + Send + 'static>(
        &self,
        source_checksum: &str,
        params: &FrameParams,
        open_source: &mut dyn FnMut() -> Result<S, FramesError>,
    ) -> Result<CacheEntry, FramesError> {
        params.validate()?;
        let key = self.key(source_checksum, params)?;
        let path = self.path_for(&key);
        let hex = key.hex();
        if path.is_file() {
            if let Ok(f) = FramesFile::open(&path) {
                if f.cache_key() == hex {
                    return Ok(CacheEntry {
                        path,
                        built: false,
                        key: hex,
                    });
                }
            }
        }
        build_frames_file(open_source, params, source_checksum, &hex, &path)?;
        let sidecar = path.with_extension("key.json");
        eventlab_core::atomic::write_bytes(&sidecar, key.canonical_text().as_bytes())?;
        Ok(CacheEntry {
            path,
            built: true,
            key: hex,
        })
    }
}
