//! What to fetch, how, and what happened.

use std::path::PathBuf;
use std::time::Duration;

/// One remote file and what is published about it.
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct FileSpec {
    /// http(s) URL, or a Zenodo record file URL
    /// (`https://zenodo.org/records/<id>/files/<name>`), which is resolved through the
    /// record API first.
    pub url: String,
    /// Size in bytes, if published.
    #[serde(default)]
    pub size: Option<u64>,
    /// Lowercase or uppercase hex SHA-256, if published.
    #[serde(default)]
    pub sha256: Option<String>,
    /// Hex MD5, if published (Zenodo publishes MD5 only).
    #[serde(default)]
    pub md5: Option<String>,
}

/// When to draw the progress bar on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Progress {
    /// Only when stderr is a terminal.
    #[default]
    Auto,
    /// Never.
    Off,
}

/// How to fetch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FetchOptions {
    /// Retries after the first attempt for transient failures (connection refused or
    /// dropped, timeouts, HTTP 408/429/5xx). The original tool used 5.
    pub retries: u32,
    /// Wait before the first retry; doubled after each further failure.
    pub backoff_initial: Duration,
    /// Longest wait between two attempts.
    pub backoff_max: Duration,
    /// Time allowed to connect.
    pub connect_timeout: Duration,
    /// Longest silence while reading the body before the attempt counts as failed.
    pub read_timeout: Duration,
    /// Base of the Zenodo REST API (`https://zenodo.org/api`); tests point it at loopback.
    pub zenodo_api_base: String,
    /// Optional Zenodo token sent as `Authorization: Bearer` to the record API (the
    /// default reads `ZENODO_API_TOKEN`, then `ZENODO_TOKEN`).
    pub zenodo_token: Option<String>,
    /// The User-Agent header.
    pub user_agent: String,
    /// Progress bar policy.
    pub progress: Progress,
}

impl Default for FetchOptions {
    /// 5 retries, backoff 1 s doubling up to 60 s, 30 s connect and read timeouts, the
    /// public Zenodo API, an `eventlab/<version>` User-Agent, progress on terminals.
    fn default() -> Self {
        let token = std::env::var("ZENODO_API_TOKEN")
            .or_else(|_| std::env::var("ZENODO_TOKEN"))
            .ok()
            .filter(|t| !t.trim().is_empty());
        Self {
            retries: 5,
            backoff_initial: Duration::from_secs(1),
            backoff_max: Duration::from_secs(60),
            connect_timeout: Duration::from_secs(30),
            read_timeout: Duration::from_secs(30),
            zenodo_api_base: "https://zenodo.org/api".to_string(),
            zenodo_token: token,
            user_agent: concat!(
                "eventlab/",
                env!("CARGO_PKG_VERSION"),
                " (event-camera dataset downloader)"
            )
            .to_string(),
            progress: Progress::Auto,
        }
    }
}

impl FetchOptions {
    /// The wait before retry number `retry` (0-based): `backoff_initial * 2^retry`, capped.
    pub fn backoff(&self, retry: u32) -> Duration {
        let factor = 1u32.checked_shl(retry.min(30)).unwrap_or(u32::MAX);
        self.backoff_initial
            .checked_mul(factor)
            .unwrap_or(self.backoff_max)
            .min(self.backoff_max)
    }
}

/// What [`crate::fetch`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FetchReport {
    /// The final file.
    pub path: PathBuf,
    /// The URL the bytes came from (after Zenodo resolution).
    pub url: String,
    /// Size of the final file.
    pub bytes: u64,
    /// Bytes transferred by this call (0 when the file was already there).
    pub downloaded: u64,
    /// The file was already present and verified; nothing was transferred.
    pub already_present: bool,
    /// The last attempt continued bytes already in `<dest>.part` (left by an earlier
    /// call or by an earlier attempt of this one) with a Range request.
    pub resumed: bool,
    /// HTTP attempts made (0 when already present).
    pub attempts: u32,
    /// Hex SHA-256 of the final file.
    pub sha256: String,
    /// Hex MD5 of the final file.
    pub md5: String,
}
