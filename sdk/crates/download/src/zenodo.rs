//! Zenodo record file URLs resolved through the record API.
//!
//! Why: the pretty URL (`https://zenodo.org/records/<id>/files/<name>?download=1`) publishes
//! no size or checksum, and Zenodo has moved its download paths before. The record API
//! (`<api>/records/<id>`) lists every file with its key, size, `md5:` checksum and current
//! download link, so the download is verified against what the record publishes.

use serde_json::Value;

use crate::error::DownloadError;

/// A Zenodo record file named by a pretty URL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ZenodoFile {
    /// The record id (digits).
    pub record: String,
    /// The file key (percent-decoded).
    pub key: String,
}

/// What the record API says about one file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResolvedFile {
    /// The download link (`links.content`, else `links.self`, else `links.download`).
    pub url: String,
    /// Size in bytes, if listed.
    pub size: Option<u64>,
    /// Lowercase hex MD5, if listed.
    pub md5: Option<String>,
}

/// Recognises `http(s)://[www.]zenodo.org/record(s)/<id>/files/<name>[?...]`.
pub fn parse_zenodo_url(url: &str) -> Option<ZenodoFile> {
    let rest = url
        .strip_prefix("https://")
        .or_else(|| url.strip_prefix("http://"))?;
    let rest = rest.strip_prefix("www.").unwrap_or(rest);
    let rest = rest.strip_prefix("zenodo.org/")?;
    let rest = rest
        .strip_prefix("records/")
        .or_else(|| rest.strip_prefix("record/"))?;
    let (record, rest) = rest.split_once('/')?;
    let name = rest.strip_prefix("files/")?;
    let name = name.split(['?', '#']).next().unwrap_or_default();
    let name = name.strip_suffix("/content").unwrap_or(name);
    if record.is_empty() || !record.bytes().all(|b| b.is_ascii_digit()) || name.is_empty() {
        return None;
    }
    Some(ZenodoFile {
        record: record.to_string(),
        key: percent_decode(name),
    })
}

/// Decodes `%XX` escapes; malformed escapes are kept as written.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The record API URL for `file`.
pub fn api_url(api_base: &str, file: &ZenodoFile) -> String {
    format!("{}/records/{}", api_base.trim_end_matches('/'), file.record)
}

/// Finds `file` in a record API answer.
pub fn resolve_in_record(
    file: &ZenodoFile,
    api_url: &str,
    record: &Value,
) -> Result<ResolvedFile, DownloadError> {
    let problem = |p: String| DownloadError::Zenodo {
        record: file.record.clone(),
        api_url: api_url.to_string(),
        problem: p,
    };
    // Current API: `files: [..]`; some answers nest it as `files: {entries: [..]}`.
    let files = match record.get("files") {
        Some(Value::Array(a)) => a.as_slice(),
        Some(Value::Object(o)) => match o.get("entries") {
            Some(Value::Array(a)) => a.as_slice(),
            _ => return Err(problem("`files` has no `entries` list".into())),
        },
        _ => return Err(problem("the answer has no `files` list".into())),
    };
    let key_of = |f: &Value| {
        f.get("key")
            .or_else(|| f.get("filename"))
            .and_then(Value::as_str)
            .map(str::to_string)
    };
    let entry = files
        .iter()
        .find(|f| key_of(f).as_deref() == Some(file.key.as_str()))
        .ok_or_else(|| {
            let keys: Vec<String> = files.iter().filter_map(key_of).collect();
            problem(format!(
                "no file {:?}; the record lists: {}",
                file.key,
                if keys.is_empty() {
                    "(nothing)".to_string()
                } else {
                    keys.join(", ")
                }
            ))
        })?;
    let links = entry.get("links");
    let link = ["content", "self", "download"]
        .iter()
        .find_map(|k| links.and_then(|l| l.get(*k)).and_then(Value::as_str))
        .ok_or_else(|| problem(format!("file {:?} has no download link", file.key)))?;
    let size = entry
        .get("size")
        .or_else(|| entry.get("filesize"))
        .and_then(Value::as_u64);
    let md5 = match entry.get("checksum").and_then(Value::as_str) {
        Some(c) => match c.split_once(':') {
            Some(("md5", hex)) => Some(hex.to_ascii_lowercase()),
            Some(_) => None, // another algorithm: not verifiable here
            None => Some(c.to_ascii_lowercase()),
        },
        None => None,
    };
    Ok(ResolvedFile {
        url: link.to_string(),
        size,
        md5,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pretty_urls_are_recognised() {
        let f = parse_zenodo_url(
            "https://zenodo.org/records/4302805/files/20200421_170039-sunset1_concat.nmea?download=1",
        )
        .unwrap();
        assert_eq!(f.record, "4302805");
        assert_eq!(f.key, "20200421_170039-sunset1_concat.nmea");
        let g = parse_zenodo_url("https://zenodo.org/record/1/files/a%20b.txt").unwrap();
        assert_eq!(g.key, "a b.txt");
        assert!(parse_zenodo_url("https://zenodo.org/records/abc/files/x").is_none());
        assert!(parse_zenodo_url("https://example.org/records/1/files/x").is_none());
        assert!(parse_zenodo_url("https://zenodo.org/records/1/files/").is_none());
    }

    #[test]
    fn record_answers_are_read() {
        let file = ZenodoFile {
            record: "7".into(),
            key: "a.nmea".into(),
        };
        let json = serde_json::json!({"files": [
            {"key": "b.nmea", "size": 1, "checksum": "md5:00", "links": {"self": "x"}},
            {"key": "a.nmea", "size": 42, "checksum": "md5:ABCD",
             "links": {"self": "https://h/a", "content": "https://h/a/content"}}
        ]});
        let r = resolve_in_record(&file, "api", &json).unwrap();
        assert_eq!(r.url, "https://h/a/content");
        assert_eq!(r.size, Some(42));
        assert_eq!(r.md5.as_deref(), Some("abcd"));
        let missing = ZenodoFile {
            record: "7".into(),
            key: "c".into(),
        };
        let e = resolve_in_record(&missing, "api", &json)
            .unwrap_err()
            .to_string();
        assert!(e.contains("b.nmea, a.nmea"), "{e}");
    }
}
