//! [`fetch`]: resolve, transfer with retries, verify, rename.

use std::path::{Path, PathBuf};
use std::sync::Once;

use reqwest::blocking::Client;
use reqwest::header::AUTHORIZATION;

use crate::error::{write_error, DownloadError};
use crate::spec::{FetchOptions, FetchReport, FileSpec};
use crate::transfer::{describe, AttemptError, Transfer};
use crate::verify::{digest_file, first_mismatch, normalise_hex, FileDigest, StreamDigest};
use crate::zenodo::{api_url, parse_zenodo_url, resolve_in_record};

/// `<dest>.part`: where the bytes arrive before the final rename.
pub fn part_path(dest: &Path) -> PathBuf {
    let mut name = dest.file_name().unwrap_or_default().to_os_string();
    name.push(".part");
    dest.with_file_name(name)
}

/// Downloads `spec` to `dest`, verified.
///
/// - An existing `dest` that matches the published size and checksums is kept (nothing is
///   transferred); one that does not is an error and is left untouched.
/// - Zenodo record file URLs are resolved through the record API (size and MD5 from there).
/// - Bytes go to `<dest>.part`; an existing partial file is continued with a Range request
///   (restarted when the server replies 200, i.e. ignores Range).
/// - Transient failures are retried `opts.retries` times with exponential backoff.
/// - The file is checked (size, SHA-256, MD5 as published) and only then renamed to `dest`;
///   a file that fails is removed, so nothing unverified ever sits under the final name.
pub fn fetch(
    spec: &FileSpec,
    dest: &Path,
    opts: &FetchOptions,
) -> Result<FetchReport, DownloadError> {
    let url = spec.url.trim();
    if !(url.starts_with("http://") || url.starts_with("https://")) {
        return Err(DownloadError::Invalid {
            url: spec.url.clone(),
            problem: format!(
                "only http(s) URLs can be downloaded; place the file at {} by hand",
                dest.display()
            ),
        });
    }
    let mut sha256 = normalise_hex(url, "sha256", spec.sha256.as_deref(), 64)?;
    let mut md5 = normalise_hex(url, "md5", spec.md5.as_deref(), 32)?;
    let mut size = spec.size;

    if dest.is_file() {
        let digest = digest_file(dest)?;
        if let Some((what, expected, actual)) =
            first_mismatch(&digest, size, sha256.as_deref(), md5.as_deref())
        {
            return Err(DownloadError::ExistingMismatch {
                url: url.to_string(),
                dest: dest.to_path_buf(),
                what: format!("{what} is {actual}, not the published {expected}"),
            });
        }
        return Ok(report(dest, url, digest, 0, true, false, 0));
    }
    if let Some(parent) = dest.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| write_error(url, parent.to_path_buf(), e))?;
    }
    let client = client(opts).map_err(|e| DownloadError::Invalid {
        url: url.to_string(),
        problem: format!("cannot start the HTTP client: {}", describe(&e)),
    })?;

    let mut download_url = url.to_string();
    let mut api_attempts = 0;
    if let Some(file) = parse_zenodo_url(url) {
        let api = api_url(&opts.zenodo_api_base, &file);
        let (record, attempts) =
            with_retries(opts, dest, &api, || fetch_json(&client, &api, opts))?;
        api_attempts = attempts;
        let resolved = resolve_in_record(&file, &api, &record)?;
        if let (Some(ours), Some(theirs)) = (md5.as_deref(), resolved.md5.as_deref()) {
            if ours != theirs {
                return Err(DownloadError::Zenodo {
                    record: file.record,
                    api_url: api,
                    problem: format!(
                        "the record lists md5 {theirs} for {:?} but {ours} was expected; \
                         the record may have a new version",
                        file.key
                    ),
                });
            }
        }
        md5 = md5.or(resolved.md5);
        size = size.or(resolved.size);
        download_url = resolved.url;
    }
    sha256 = sha256.map(|s| s.to_ascii_lowercase());

    let part = part_path(dest);
    let transfer = Transfer {
        client: &client,
        url: &download_url,
        dest,
        part: &part,
        expected_size: size,
        opts,
    };
    let mut streamed = None;
    let (mut done, mut attempts) = with_retries(opts, dest, &download_url, || {
        transfer.attempt(&mut streamed)
    })?;
    let mut resumed = done.resumed;
    let mut digest = final_digest(&part, streamed.take())?;
    let mut mismatch = first_mismatch(&digest, size, sha256.as_deref(), md5.as_deref());
    if mismatch.is_some() && resumed {
        // The earlier partial file may have been damaged: one fresh download.
        remove_part(&part, &download_url)?;
        let (fresh, more) = with_retries(opts, dest, &download_url, || {
            transfer.attempt(&mut streamed)
        })?;
        done = fresh;
        attempts += more;
        resumed = false;
        digest = final_digest(&part, streamed.take())?;
        mismatch = first_mismatch(&digest, size, sha256.as_deref(), md5.as_deref());
    }
    if let Some((algorithm, expected, actual)) = mismatch {
        remove_part(&part, &download_url)?;
        return Err(match algorithm {
            "size" => DownloadError::SizeMismatch {
                url: download_url,
                dest: dest.to_path_buf(),
                expected: expected.parse().unwrap_or_default(),
                actual: digest.size,
            },
            algorithm => DownloadError::ChecksumMismatch {
                url: download_url,
                dest: dest.to_path_buf(),
                algorithm,
                expected,
                actual,
            },
        });
    }
    std::fs::rename(&part, dest).map_err(|e| write_error(&download_url, dest.to_path_buf(), e))?;
    sync_parent(dest);
    Ok(report(
        dest,
        &download_url,
        digest,
        done.received,
        false,
        resumed,
        attempts + api_attempts,
    ))
}

fn report(
    dest: &Path,
    url: &str,
    digest: FileDigest,
    downloaded: u64,
    already_present: bool,
    resumed: bool,
    attempts: u32,
) -> FetchReport {
    FetchReport {
        path: dest.to_path_buf(),
        url: url.to_string(),
        bytes: digest.size,
        downloaded,
        already_present,
        resumed,
        attempts,
        sha256: digest.sha256,
        md5: digest.md5,
    }
}

/// The digest hashed during the transfer when it covers the whole partial file, else one
/// read of the file.
fn final_digest(part: &Path, streamed: Option<StreamDigest>) -> Result<FileDigest, DownloadError> {
    let size = std::fs::metadata(part)
        .map_err(|source| DownloadError::Read {
            path: part.to_path_buf(),
            source,
        })?
        .len();
    match streamed {
        Some(d) if d.len() == size => Ok(d.finish()),
        _ => digest_file(part),
    }
}

fn remove_part(part: &Path, url: &str) -> Result<(), DownloadError> {
    match std::fs::remove_file(part) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(write_error(url, part.to_path_buf(), e)),
    }
}

/// Makes the rename durable (best effort: not every platform can open a folder).
fn sync_parent(dest: &Path) {
    if let Some(parent) = dest.parent() {
        if let Ok(dir) = std::fs::File::open(parent) {
            let _ = dir.sync_all();
        }
    }
}

/// Runs `attempt` until it succeeds, fails fatally, or the retries are spent.
/// Returns the value and the number of attempts made.
fn with_retries<T>(
    opts: &FetchOptions,
    dest: &Path,
    url: &str,
    mut attempt: impl FnMut() -> Result<T, AttemptError>,
) -> Result<(T, u32), DownloadError> {
    let mut made = 0;
    loop {
        made += 1;
        match attempt() {
            Ok(v) => return Ok((v, made)),
            Err(AttemptError::Fatal(e)) => return Err(e),
            Err(AttemptError::Transient(reason)) => {
                if made > opts.retries {
                    return Err(DownloadError::Network {
                        url: url.to_string(),
                        dest: dest.to_path_buf(),
                        attempts: made,
                        reason,
                    });
                }
                std::thread::sleep(opts.backoff(made - 1));
            }
        }
    }
}

/// GETs a JSON document (the Zenodo record).
fn fetch_json(
    client: &Client,
    url: &str,
    opts: &FetchOptions,
) -> Result<serde_json::Value, AttemptError> {
    let mut request = client.get(url).header("Accept", "application/json");
    if let Some(token) = &opts.zenodo_token {
        request = request.header(AUTHORIZATION, format!("Bearer {token}"));
    }
    let response = request
        .send()
        .map_err(|e| AttemptError::Transient(describe(&e)))?;
    let status = response.status();
    if status.as_u16() == 408 || status.as_u16() == 429 || status.is_server_error() {
        return Err(AttemptError::Transient(format!("HTTP {}", status.as_u16())));
    }
    let record = |problem: String| {
        AttemptError::Fatal(DownloadError::Zenodo {
            record: url.rsplit('/').next().unwrap_or_default().to_string(),
            api_url: url.to_string(),
            problem,
        })
    };
    if !status.is_success() {
        return Err(record(format!("HTTP {}", status.as_u16())));
    }
    let body = response
        .bytes()
        .map_err(|e| AttemptError::Transient(describe(&e)))?;
    serde_json::from_slice(&body).map_err(|e| record(format!("the answer is not JSON: {e}")))
}

/// The HTTP client: User-Agent, timeouts, ring as rustls' crypto provider.
fn client(opts: &FetchOptions) -> Result<Client, reqwest::Error> {
    static PROVIDER: Once = Once::new();
    PROVIDER.call_once(|| {
        // Fails only when another provider is already installed, which is as good.
        // rustls deprecates ring's provider for lacking post-quantum key exchange; it is
        // still a complete TLS 1.2/1.3 provider, and it builds without cmake or aws-lc's C.
        #[allow(deprecated)]
        let provider = rustls::crypto::ring::default_provider();
        let _ = provider.install_default();
    });
    Client::builder()
        .user_agent(opts.user_agent.clone())
        .connect_timeout(opts.connect_timeout)
        // Blocking reqwest applies this to the wait for the headers and to every single
        // read of the body: a stall detector, not a limit on the whole transfer.
        .timeout(opts.read_timeout)
        .build()
}
