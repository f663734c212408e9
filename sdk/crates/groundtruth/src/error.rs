//! Errors of track readers and of the ground-truth builder. File errors name the file, the
//! line and the byte offset of the line, so a user can open the file at the problem.

use std::path::PathBuf;

/// Why a track could not be read or ground truth not built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GtError {
    /// A file could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A text file has a malformed line.
    #[error("{path}:{line} (byte {byte_offset}): {reason}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Byte offset of the start of the line.
        byte_offset: usize,
        /// What is wrong.
        reason: String,
    },
    /// A file is readable but cannot become a track (no fixes, wrong shape, ...).
    #[error("{path}: {reason}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// An HDF5 file or dataset could not be read.
    #[error("{path}: HDF5 {what}: {reason}")]
    Hdf5 {
        /// The file.
        path: PathBuf,
        /// Which dataset or step.
        what: String,
        /// The library's message.
        reason: String,
    },
    /// A track's values are inconsistent (lengths, order of times, non-finite values).
    #[error("invalid position track: {0}")]
    InvalidTrack(String),
    /// A parameter is out of range or does not fit the tracks.
    #[error("invalid ground-truth parameter: {0}")]
    InvalidParams(String),
    /// The two traverses' tracks cannot be compared.
    #[error("the reference and query tracks cannot be compared: {0}")]
    IncompatibleTracks(String),
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] eventlab_core::atomic::AtomicWriteError),
}
