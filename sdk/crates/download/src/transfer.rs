//! One HTTP transfer into `<dest>.part`, continuing it with a Range request when it exists.
//!
//! The outcome of an attempt is either done, transient (worth retrying: the partial file
//! keeps what arrived) or fatal (a status retrying cannot change, or a local write error).

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;

use reqwest::blocking::Client;
use reqwest::header::{CONTENT_RANGE, RANGE};
use reqwest::StatusCode;

use crate::error::{write_error, DownloadError};
use crate::progress::ProgressBar;
use crate::spec::FetchOptions;
use crate::verify::StreamDigest;

/// Read buffer (the original used 1 MiB chunks too).
const BUFFER: usize = 1 << 20;

/// Why an attempt did not finish.
pub(crate) enum AttemptError {
    /// Retrying may help; the text says what happened.
    Transient(String),
    /// Retrying will not help.
    Fatal(DownloadError),
}

/// What a finished attempt did.
pub(crate) struct AttemptDone {
    /// Bytes received in this attempt.
    pub(crate) received: u64,
    /// The attempt continued bytes already in the partial file.
    pub(crate) resumed: bool,
}

/// Everything an attempt needs.
pub(crate) struct Transfer<'a> {
    pub(crate) client: &'a Client,
    pub(crate) url: &'a str,
    pub(crate) dest: &'a Path,
    pub(crate) part: &'a Path,
    /// Published size, if known.
    pub(crate) expected_size: Option<u64>,
    pub(crate) opts: &'a FetchOptions,
}

impl Transfer<'_> {
    fn write_err(&self, e: std::io::Error) -> AttemptError {
        AttemptError::Fatal(write_error(self.url, self.part.to_path_buf(), e))
    }

    fn truncate_part(&self) -> Result<(), AttemptError> {
        File::create(self.part)
            .map(drop)
            .map_err(|e| self.write_err(e))
    }

    /// Runs one attempt. `digest` follows the partial file's bytes across attempts: it is
    /// rebuilt from the file when an attempt starts elsewhere than where it stands.
    pub(crate) fn attempt(
        &self,
        digest: &mut Option<StreamDigest>,
    ) -> Result<AttemptDone, AttemptError> {
        let mut have = std::fs::metadata(self.part).map(|m| m.len()).unwrap_or(0);
        if let Some(size) = self.expected_size {
            if have == size {
                return Ok(AttemptDone {
                    received: 0,
                    resumed: true,
                });
            }
            if have > size {
                // Longer than the published file: it cannot be a prefix of it.
                self.truncate_part()?;
                have = 0;
            }
        }
        let mut request = self.client.get(self.url);
        if have > 0 {
            request = request.header(RANGE, format!("bytes={have}-"));
        }
        let mut response = request
            .send()
            .map_err(|e| AttemptError::Transient(describe(&e)))?;
        let status = response.status();
        let (append, total) = match status {
            StatusCode::PARTIAL_CONTENT => {
                let range = response
                    .headers()
                    .get(CONTENT_RANGE)
                    .and_then(|v| v.to_str().ok())
                    .and_then(parse_content_range);
                match range {
                    Some((start, total)) if start == have => (true, total),
                    _ => {
                        // A range we did not ask for: start again from zero.
                        self.truncate_part()?;
                        return Err(AttemptError::Transient(format!(
                            "the server answered a Range request for bytes {have}- with \
                             another range; restarting from the beginning"
                        )));
                    }
                }
            }
            StatusCode::OK => {
                // The server ignores Range (or we sent none): the body is the whole file.
                (false, response.content_length())
            }
            StatusCode::RANGE_NOT_SATISFIABLE if have > 0 => {
                let total = response
                    .headers()
                    .get(CONTENT_RANGE)
                    .and_then(|v| v.to_str().ok())
                    .and_then(|v| v.strip_prefix("bytes */"))
                    .and_then(|v| v.trim().parse::<u64>().ok());
                if total == Some(have) {
                    return Ok(AttemptDone {
                        received: 0,
                        resumed: true,
                    });
                }
                self.truncate_part()?;
                return Err(AttemptError::Transient(format!(
                    "the server refused to resume at byte {have}; restarting from the beginning"
                )));
            }
            s if s == StatusCode::REQUEST_TIMEOUT
                || s == StatusCode::TOO_MANY_REQUESTS
                || s.is_server_error() =>
            {
                return Err(AttemptError::Transient(format!("HTTP {}", s.as_u16())));
            }
            s => {
                return Err(AttemptError::Fatal(DownloadError::Status {
                    url: self.url.to_string(),
                    dest: self.dest.to_path_buf(),
                    status: s.as_u16(),
                    hint: status_hint(s),
                }));
            }
        };
        let mut file = if append {
            OpenOptions::new().append(true).open(self.part)
        } else {
            File::create(self.part)
        }
        .map_err(|e| self.write_err(e))?;
        let start = if append { have } else { 0 };
        if digest.as_ref().map(StreamDigest::len) != Some(start) {
            *digest = Some(if start == 0 {
                StreamDigest::new()
            } else {
                StreamDigest::of_prefix(self.part, start).map_err(AttemptError::Fatal)?
            });
        }
        let hasher = digest.get_or_insert_with(StreamDigest::new);
        let total = total.or(self.expected_size);
        let label = self
            .dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut bar = ProgressBar::new(self.opts.progress, &label, total, start);
        let mut buf = vec![0u8; BUFFER];
        let mut done = start;
        loop {
            let n = match response.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    bar.finish(done);
                    file.flush().map_err(|e| self.write_err(e))?;
                    return Err(AttemptError::Transient(format!(
                        "the connection broke after {done} bytes: {e}"
                    )));
                }
            };
            file.write_all(&buf[..n]).map_err(|e| self.write_err(e))?;
            hasher.update(&buf[..n]);
            done += n as u64;
            bar.update(done);
        }
        bar.finish(done);
        file.sync_all().map_err(|e| self.write_err(e))?;
        if let Some(total) = total {
            if done < total {
                return Err(AttemptError::Transient(format!(
                    "the connection closed after {done} of {total} bytes"
                )));
            }
        }
        Ok(AttemptDone {
            received: done - start,
            resumed: append,
        })
    }
}

/// `bytes START-END/TOTAL` → (START, TOTAL if not `*`).
fn parse_content_range(value: &str) -> Option<(u64, Option<u64>)> {
    let rest = value.trim().strip_prefix("bytes ")?;
    let (range, total) = rest.split_once('/')?;
    let (start, _end) = range.split_once('-')?;
    let start = start.trim().parse().ok()?;
    let total = match total.trim() {
        "*" => None,
        t => Some(t.parse().ok()?),
    };
    Some((start, total))
}

/// Advice for statuses that retrying does not change.
fn status_hint(status: StatusCode) -> String {
    match status.as_u16() {
        401 | 403 => "; access was refused: the host may need a login or a token, or the \
                     file may have been withdrawn"
            .to_string(),
        404 | 410 => "; the file is not there: the dataset may have moved (check the URL in \
                     the dataset's YAML)"
            .to_string(),
        _ => String::new(),
    }
}

/// A reqwest error with its causes, one line.
pub(crate) fn describe(e: &reqwest::Error) -> String {
    let mut text = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        let s_text = s.to_string();
        if !text.contains(&s_text) {
            text.push_str(": ");
            text.push_str(&s_text);
        }
        source = s.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::parse_content_range;

    #[test]
    fn content_range_is_parsed() {
        assert_eq!(
            parse_content_range("bytes 10-99/100"),
            Some((10, Some(100)))
        );
        assert_eq!(parse_content_range("bytes 0-9/*"), Some((0, None)));
        assert_eq!(parse_content_range("items 0-9/10"), None);
    }
}
