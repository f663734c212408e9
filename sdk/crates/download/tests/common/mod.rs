//! Helpers shared by the integration tests.

#![allow(dead_code)]

use std::path::PathBuf;

pub use eventlab_download::loopback::{Behaviour, Server};

/// The real sample recordings (EVENTLAB_SAMPLES, else ../shared/data/samples beside the
/// project root).
pub fn samples_dir() -> PathBuf {
    let dir = match std::env::var_os("EVENTLAB_SAMPLES") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples"),
    };
    assert!(
        dir.is_dir(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES to the samples folder)",
        dir.display()
    );
    dir
}

/// Bytes of a real sample file.
pub fn sample(rel: &str) -> Vec<u8> {
    let p = samples_dir().join(rel);
    std::fs::read(&p).unwrap_or_else(|e| panic!("cannot read sample {}: {e}", p.display()))
}

pub fn sha256_hex(b: &[u8]) -> String {
    use sha2::Digest;
    hex::encode(sha2::Sha256::digest(b))
}

pub fn md5_hex(b: &[u8]) -> String {
    use md5::Digest;
    hex::encode(md5::Md5::digest(b))
}
