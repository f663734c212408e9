//! Size and checksum checks of a local file.
//!
//! Both digests are computed in one read of the file: datasets are gigabytes and reading
//! them twice would double the verification time.

use std::io::Read;
use std::path::Path;

use md5::Md5;
use sha2::{Digest, Sha256};

use crate::error::DownloadError;

/// Size and digests of a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileDigest {
    /// Bytes.
    pub size: u64,
    /// Lowercase hex SHA-256.
    pub sha256: String,
    /// Lowercase hex MD5.
    pub md5: String,
}

/// Reads `path` once and returns its size, SHA-256 and MD5.
pub fn digest_file(path: &Path) -> Result<FileDigest, DownloadError> {
    let read_err = |source| DownloadError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(read_err)?;
    let mut sha = Sha256::new();
    let mut md5 = Md5::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut size = 0u64;
    loop {
        let n = match file.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(read_err(e)),
        };
        sha.update(&buf[..n]);
        md5.update(&buf[..n]);
        size += n as u64;
    }
    Ok(FileDigest {
        size,
        sha256: hex::encode(sha.finalize()),
        md5: hex::encode(md5.finalize()),
    })
}

/// SHA-256 and MD5 of bytes as they are written, so a fresh download needs no second read.
pub(crate) struct StreamDigest {
    sha: Sha256,
    md5: Md5,
    len: u64,
}

impl StreamDigest {
    /// Nothing hashed yet.
    pub(crate) fn new() -> Self {
        Self {
            sha: Sha256::new(),
            md5: Md5::new(),
            len: 0,
        }
    }

    /// The first `len` bytes of `path` hashed (the part of a file an attempt continues).
    pub(crate) fn of_prefix(path: &Path, len: u64) -> Result<Self, DownloadError> {
        let read_err = |source| DownloadError::Read {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::open(path).map_err(read_err)?;
        let mut d = Self::new();
        let mut reader = file.take(len);
        let mut buf = vec![0u8; 1 << 20];
        loop {
            let n = match reader.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(read_err(e)),
            };
            d.update(&buf[..n]);
        }
        Ok(d)
    }

    /// Adds bytes.
    pub(crate) fn update(&mut self, bytes: &[u8]) {
        self.sha.update(bytes);
        self.md5.update(bytes);
        self.len += bytes.len() as u64;
    }

    /// Bytes hashed so far.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// The digests.
    pub(crate) fn finish(self) -> FileDigest {
        FileDigest {
            size: self.len,
            sha256: hex::encode(self.sha.finalize()),
            md5: hex::encode(self.md5.finalize()),
        }
    }
}

/// Normalises a published hex checksum (trims, lowercases, drops an `md5:`/`sha256:`
/// prefix) and checks its length; `None` passes through.
pub(crate) fn normalise_hex(
    url: &str,
    algorithm: &str,
    value: Option<&str>,
    hex_len: usize,
) -> Result<Option<String>, DownloadError> {
    let Some(raw) = value else { return Ok(None) };
    let trimmed = raw.trim();
    let body = trimmed
        .strip_prefix(&format!("{algorithm}:"))
        .unwrap_or(trimmed)
        .to_ascii_lowercase();
    if body.len() != hex_len || !body.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(DownloadError::Invalid {
            url: url.to_string(),
            problem: format!("{algorithm} {raw:?} is not {hex_len} hex digits"),
        });
    }
    Ok(Some(body))
}

/// The first check that `digest` fails, as `(algorithm, expected, actual)`.
pub(crate) fn first_mismatch(
    digest: &FileDigest,
    size: Option<u64>,
    sha256: Option<&str>,
    md5: Option<&str>,
) -> Option<(&'static str, String, String)> {
    if let Some(expected) = size {
        if expected != digest.size {
            return Some(("size", expected.to_string(), digest.size.to_string()));
        }
    }
    if let Some(expected) = sha256 {
        if expected != digest.sha256 {
            return Some(("sha256", expected.to_string(), digest.sha256.clone()));
        }
    }
    if let Some(expected) = md5 {
        if expected != digest.md5 {
            return Some(("md5", expected.to_string(), digest.md5.clone()));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digests_match_known_vectors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("abc");
        std::fs::write(&p, b"abc").unwrap();
        let d = digest_file(&p).unwrap();
        assert_eq!(d.size, 3);
        assert_eq!(
            d.sha256,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(d.md5, "900150983cd24fb0d6963f7d28e17f72");
    }

    #[test]
    fn streamed_digest_equals_the_file_digest() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        let bytes: Vec<u8> = (0..3_000_000u32).map(|i| (i * 7 % 251) as u8).collect();
        std::fs::write(&p, &bytes).unwrap();
        let mut d = StreamDigest::of_prefix(&p, 1_234_567).unwrap();
        assert_eq!(d.len(), 1_234_567);
        d.update(&bytes[1_234_567..]);
        assert_eq!(d.finish(), digest_file(&p).unwrap());
    }

    #[test]
    fn hex_is_normalised_and_checked() {
        let md5 = normalise_hex(
            "u",
            "md5",
            Some(" md5:900150983CD24FB0D6963F7D28E17F72 "),
            32,
        );
        assert_eq!(md5.unwrap().unwrap(), "900150983cd24fb0d6963f7d28e17f72");
        assert!(normalise_hex("u", "md5", Some("xyz"), 32).is_err());
        assert!(normalise_hex("u", "md5", None, 32).unwrap().is_none());
    }
}
