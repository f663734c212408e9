//! The one error type of this crate.
//!
//! Every variant names the file (where there is one) and what is wrong with it, so a user
//! reading the message knows what to fix without a backtrace.

use std::path::PathBuf;

/// Boxed error of an event source (each [`eventlab_core::EventSource`] has its own type).
pub type SourceError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Anything that can go wrong while generating, storing, caching or exporting frames.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// The frame parameters are inconsistent or out of range.
    #[error("invalid frame parameters: {0}")]
    InvalidParams(String),
    /// The event source failed.
    #[error("reading events failed: {0}")]
    Source(#[source] SourceError),
    /// The event stream broke an invariant frames rely on.
    #[error("bad event stream: {0}")]
    BadEvents(String),
    /// The sensor size is not known (neither declared by the source nor given).
    #[error("the event source declares no sensor size; frames need width and height")]
    UnknownSensor,
    /// A hot-pixel list file could not be read or parsed.
    #[error("hot-pixel list {path}: {reason}")]
    HotPixelList {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line number where one applies).
        reason: String,
    },
    /// An HDF5 operation on a frames file failed.
    #[error("frames file {path}: {reason}")]
    Hdf5 {
        /// The file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// A frames file exists but is not a valid eventlab frames file.
    #[error("{path} is not a valid eventlab frames file: {reason}")]
    BadFramesFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Plain file-system I/O failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// An atomic write could not be completed (the destination is untouched).
    #[error(transparent)]
    Atomic(#[from] eventlab_core::atomic::AtomicWriteError),
    /// An exporter failed (PNG or zip encoding).
    #[error("export to {path}: {reason}")]
    Export {
        /// The file being written.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
}

impl FramesError {
    /// Wraps an HDF5 error with the file it concerns.
    pub(crate) fn hdf5(path: &std::path::Path, what: &str, e: impl std::fmt::Display) -> Self {
        FramesError::Hdf5 {
            path: path.to_path_buf(),
            reason: format!("{what}: {e}"),
        }
    }

    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        FramesError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Wraps any source error.
    pub(crate) fn source(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        FramesError::Source(Box::new(e))
    }
}
