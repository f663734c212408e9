//! Why a download failed, in words a user can act on.
//!
//! Every variant names the URL and the final path, because the usual fix is either "place
//! the file there by hand" (no network on this machine) or "look at that folder" (disk full,
//! permissions). Transient failures are retried by [`crate::fetch`]; the error it returns is
//! the last one, with the number of attempts.

use std::path::PathBuf;

/// What went wrong with a download.
#[derive(Debug, thiserror::Error)]
pub enum DownloadError {
    /// The server could not be reached or the transfer kept failing.
    #[error(
        "could not download {url} after {attempts} attempt(s): {reason}. \
         If this machine has no network, download the file elsewhere and place it at {}",
        dest.display()
    )]
    Network {
        /// The URL (after Zenodo resolution).
        url: String,
        /// Where the file belongs.
        dest: PathBuf,
        /// Number of attempts made.
        attempts: u32,
        /// The last failure.
        reason: String,
    },
    /// The server answered with an HTTP status that retrying will not change.
    #[error("{url} answered HTTP {status} (downloading to {}){hint}", dest.display())]
    Status {
        /// The URL.
        url: String,
        /// Where the file belongs.
        dest: PathBuf,
        /// The HTTP status code.
        status: u16,
        /// Extra advice (for 401/403/404), starting with "; " or empty.
        hint: String,
    },
    /// Writing the file failed (disk full, permission denied, read-only file system, ...).
    #[error("cannot write {} while downloading {url}: {what}", path.display())]
    Write {
        /// The URL.
        url: String,
        /// The file or folder that could not be written.
        path: PathBuf,
        /// What happened, with advice.
        what: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Reading a local file (for verification) failed.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The downloaded bytes do not have the published size.
    #[error(
        "{url}: downloaded {actual} bytes but {expected} were expected; \
         the partial file was removed and nothing was written to {}",
        dest.display()
    )]
    SizeMismatch {
        /// The URL.
        url: String,
        /// Where the file belongs.
        dest: PathBuf,
        /// Published size.
        expected: u64,
        /// Size received.
        actual: u64,
    },
    /// The downloaded bytes do not have the published checksum.
    #[error(
        "{url}: {algorithm} of the downloaded file is {actual} but {expected} was expected; \
         the file was removed and nothing was written to {}",
        dest.display()
    )]
    ChecksumMismatch {
        /// The URL.
        url: String,
        /// Where the file belongs.
        dest: PathBuf,
        /// `sha256` or `md5`.
        algorithm: &'static str,
        /// Published checksum (lowercase hex).
        expected: String,
        /// Computed checksum.
        actual: String,
    },
    /// A file already at the destination does not match the published size or checksum.
    #[error(
        "{} already exists but its {what}; it was left untouched. \
         Delete it to download {url} again",
        dest.display()
    )]
    ExistingMismatch {
        /// The URL.
        url: String,
        /// The existing file.
        dest: PathBuf,
        /// Which check failed, with both values.
        what: String,
    },
    /// The Zenodo record does not list the file, or its answer could not be understood.
    #[error("Zenodo record {record} ({api_url}): {problem}")]
    Zenodo {
        /// The record id.
        record: String,
        /// The API URL queried.
        api_url: String,
        /// What was wrong.
        problem: String,
    },
    /// The request itself is malformed (bad URL, bad checksum text, bad option).
    #[error("invalid download request for {url}: {problem}")]
    Invalid {
        /// The URL as given.
        url: String,
        /// What was wrong.
        problem: String,
    },
}

impl DownloadError {
    /// Whether retrying the same request may succeed.
    pub fn is_transient(&self) -> bool {
        matches!(self, DownloadError::Network { .. })
    }
}

/// Turns an I/O error while writing `path` into a [`DownloadError::Write`] with advice.
pub(crate) fn write_error(url: &str, path: PathBuf, source: std::io::Error) -> DownloadError {
    use std::io::ErrorKind;
    let what = match source.kind() {
        ErrorKind::StorageFull => "no space left on the device; free some space or point the \
                                   data folder at a larger disk"
            .to_string(),
        ErrorKind::QuotaExceeded => "the disk quota is exceeded; free some space or point the \
                                     data folder elsewhere"
            .to_string(),
        ErrorKind::PermissionDenied => "permission denied; make the folder writable or choose \
                                        another data folder"
            .to_string(),
        ErrorKind::ReadOnlyFilesystem => "the file system is read-only; choose another data \
                                          folder"
            .to_string(),
        _ => source.to_string(),
    };
    DownloadError::Write {
        url: url.to_string(),
        path,
        what,
        source,
    }
}
