//! eventlab-download: verified, resumable downloads of dataset files.
//!
//! Why a crate of its own: every dataset plugin lists its files ([`FileSpec`]: URL, size,
//! checksums) and the host fetches them before `prepare`. Dataset files are gigabytes on
//! academic hosts (Zenodo, Hugging Face, Deep Blue) that drop connections, so a download
//! must resume, retry, and never leave an unverified file where a finished one belongs.
//!
//! - [`fetch`] resolves Zenodo record URLs through the record API ([`zenodo`]), transfers
//!   into `<dest>.part` continuing an earlier partial file with a Range request (restarting
//!   when the server ignores Range), retries transient failures with exponential backoff
//!   ([`FetchOptions`]), verifies size, SHA-256 and MD5, and renames atomically.
//! - Errors ([`DownloadError`]) name the URL and the final path; with no network they say
//!   where to place the file by hand; a full disk or a permission problem says so.
//! - A progress bar is drawn on stderr when it is a terminal.
//!
//! HTTP is reqwest's blocking client with rustls and the ring crypto provider (no OpenSSL,
//! no aws-lc C build).

#![deny(missing_docs)]

mod error;
mod fetch;
mod progress;
mod spec;
mod transfer;
pub mod verify;
pub mod zenodo;

pub use error::DownloadError;
pub use fetch::{fetch, part_path};
pub use spec::{FetchOptions, FetchReport, FileSpec, Progress};
pub use verify::{digest_file, FileDigest};
#[cfg(feature = "loopback")]
pub mod loopback;
