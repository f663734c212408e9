//! YAML parsing for config files and plugin defaults, with errors that name the file.

use std::path::{Path, PathBuf};

/// A YAML document that could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct YamlError {
    /// The file (or a label such as `<defaults of sad>`).
    pub path: PathBuf,
    /// The parser's message, with line and column.
    pub message: String,
}

/// Parses YAML text into a JSON value (the form params cross the plugin boundary in).
pub fn to_json(text: &str, origin: &Path) -> Result<serde_json::Value, YamlError> {
    let v: serde_json::Value = serde_saphyr::from_str(text).map_err(|e| YamlError {
        path: origin.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(match v {
        serde_json::Value::Null => serde_json::Value::Object(Default::default()),
        other => other,
    })
}

/// Deep-merges `overlay` onto `base` (objects merge key by key; anything else replaces).
pub fn merge(base: &mut serde_json::Value, overlay: &serde_json::Value) {
    match (base, overlay) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                merge(b.entry(k.clone()).or_insert(serde_json::Value::Null), v);
            }
        }
        (b, o) => *b = o.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_merges() {
        let mut a = to_json("a: 1\nb: {c: 2, d: [1, 2]}\n", Path::new("x.yaml")).unwrap();
        let b = to_json("b: {c: 3}\n", Path::new("y.yaml")).unwrap();
        merge(&mut a, &b);
        assert_eq!(a, serde_json::json!({"a": 1, "b": {"c": 3, "d": [1, 2]}}));
        let err = to_json("a: [1, 2\n", Path::new("bad.yaml"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("bad.yaml:"), "{err}");
    }
}
