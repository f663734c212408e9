//! Content-addressed cache keys.
//!
//! Every cache (frames, ground truth, trained models, run keys) is keyed by a hash over
//! everything that changes its content: the source file's checksum and every parameter. The
//! original keyed its ground truth by (reference, query) alone and silently reused stale
//! files; a key built here changes whenever any input does.

use serde::Serialize;
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::Path;

/// Builds a key from named parts. Parts are serialised to canonical JSON (object keys
/// sorted), so field order and formatting never change the key.
#[derive(Debug, Default, Clone)]
pub struct CacheKey {
    parts: Vec<(String, serde_json::Value)>,
}

impl CacheKey {
    /// A key for caches of `kind` (for example `frames`), at format `version`: bump the
    /// version when the cached format changes, so old entries are never read.
    pub fn new(kind: &str, version: u32) -> Self {
        let mut k = Self::default();
        k.parts
            .push(("kind".into(), serde_json::Value::String(kind.into())));
        k.parts
            .push(("version".into(), serde_json::Value::from(version)));
        k
    }

    /// Adds a named part.
    pub fn part(mut self, name: &str, value: &impl Serialize) -> Self {
        let v = serde_json::to_value(value).unwrap_or(serde_json::Value::Null);
        self.parts.push((name.into(), canonical(v)));
        self
    }

    /// The canonical text the key hashes (useful in provenance records).
    pub fn canonical_text(&self) -> String {
        let mut parts = self.parts.clone();
        parts.sort_by(|a, b| a.0.cmp(&b.0));
        let obj: serde_json::Map<String, serde_json::Value> = parts.into_iter().collect();
        serde_json::Value::Object(obj).to_string()
    }

    /// The full hex SHA-256 of the canonical text.
    pub fn hex(&self) -> String {
        sha256_hex(self.canonical_text().as_bytes())
    }

    /// The first 16 hex digits, for file and folder names.
    pub fn short(&self) -> String {
        self.hex()[..16].to_string()
    }
}

/// Sorts object keys recursively (serde_json's default map is already a BTreeMap, but we do
/// not rely on a feature flag elsewhere in the tree staying off).
fn canonical(v: serde_json::Value) -> serde_json::Value {
    match v {
        serde_json::Value::Object(m) => {
            let mut entries: Vec<_> = m.into_iter().map(|(k, v)| (k, canonical(v))).collect();
            entries.sort_by(|a, b| a.0.cmp(&b.0));
            serde_json::Value::Object(entries.into_iter().collect())
        }
        serde_json::Value::Array(a) => {
            serde_json::Value::Array(a.into_iter().map(canonical).collect())
        }
        other => other,
    }
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex::encode(Sha256::digest(bytes))
}

/// Hex SHA-256 of a file's content, streamed.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(hex::encode(h.finalize()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_is_order_independent_and_sensitive() {
        let a = CacheKey::new("frames", 1)
            .part("w", &33)
            .part("src", &"abc");
        let b = CacheKey::new("frames", 1)
            .part("src", &"abc")
            .part("w", &33);
        let c = CacheKey::new("frames", 1)
            .part("src", &"abc")
            .part("w", &34);
        assert_eq!(a.hex(), b.hex());
        assert_ne!(a.hex(), c.hex());
        assert_ne!(
            a.hex(),
            CacheKey::new("frames", 2)
                .part("w", &33)
                .part("src", &"abc")
                .hex()
        );
        assert_eq!(a.short().len(), 16);
    }
}
