//! Frame parameters as stored in a run record: the full JSON object plus a short label.
//!
//! Why both: the object is the truth (every parameter that changed the frames, so runs are
//! grouped only with runs made from identical frames); the label is what a person reads in
//! folder names, spreadsheet rows and plot legends (`w33ms_off0s_pol-sum`). The label is a
//! pure function of the object, built by [`FrameParams::new`], so two records with the same
//! parameters always carry the same label.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// Frame parameters of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameParams {
    /// Every frame parameter, by name (keys sorted).
    pub params: Map<String, Value>,
    /// The canonical short label derived from `params`.
    pub label: String,
}

/// Well-known keys, in label order, with the label prefix and unit suffix of each.
const KNOWN: &[(&str, &str, &str)] = &[
    ("generator", "", ""),
    ("window_ms", "w", "ms"),
    ("events_per_frame", "n", "ev"),
    ("offset_s", "off", "s"),
    ("offset_ms", "off", "ms"),
    ("polarity", "pol-", ""),
    ("hot_pixels", "hot-", ""),
    ("filter_places_sec", "fp", "s"),
];

impl FrameParams {
    /// Frame parameters from a JSON object; computes the label.
    ///
    /// Well-known keys (`generator`, `window_ms`, `events_per_frame`, `offset_s`,
    /// `offset_ms`, `polarity`, `hot_pixels`, `filter_places_sec`) come first in a fixed
    /// order with short prefixes; any other key follows in sorted order as `key-value`.
    /// `null` values are left out of the label (they stay in `params`).
    pub fn new(params: Map<String, Value>) -> Self {
        let label = label_of(&params);
        Self { params, label }
    }

    /// The time window in milliseconds, when the frames are time-window frames.
    pub fn window_ms(&self) -> Option<f64> {
        self.params.get("window_ms").and_then(Value::as_f64)
    }

    /// The parameters as canonical JSON text (sorted keys, no spaces): the grouping key.
    pub fn canonical_json(&self) -> String {
        canonical(&Value::Object(self.params.clone())).to_string()
    }

    /// The parameters other than `window_ms`, as canonical JSON: runs that differ only in
    /// their window share this (used for recall-versus-window tables).
    pub fn canonical_json_without_window(&self) -> String {
        let mut p = self.params.clone();
        p.remove("window_ms");
        canonical(&Value::Object(p)).to_string()
    }

    /// The label without its window part (`w33ms`), for legends of recall-versus-window
    /// plots. Empty when the window was the only parameter.
    pub fn label_without_window(&self) -> String {
        let mut p = self.params.clone();
        p.remove("window_ms");
        label_of(&p)
    }
}

fn canonical(v: &Value) -> Value {
    match v {
        Value::Object(m) => {
            let mut entries: Vec<(&String, &Value)> = m.iter().collect();
            entries.sort_by(|a, b| a.0.cmp(b.0));
            Value::Object(
                entries
                    .into_iter()
                    .map(|(k, v)| (k.clone(), canonical(v)))
                    .collect(),
            )
        }
        Value::Array(a) => Value::Array(a.iter().map(canonical).collect()),
        other => other.clone(),
    }
}

fn label_of(params: &Map<String, Value>) -> String {
    let mut parts = Vec::new();
    for (key, prefix, suffix) in KNOWN {
        if let Some(v) = params.get(*key) {
            if !v.is_null() {
                parts.push(format!("{prefix}{}{suffix}", value_text(v)));
            }
        }
    }
    let mut others: Vec<(&String, &Value)> = params
        .iter()
        .filter(|(k, v)| !v.is_null() && !KNOWN.iter().any(|(n, _, _)| n == k))
        .collect();
    others.sort_by(|a, b| a.0.cmp(b.0));
    for (k, v) in others {
        parts.push(format!("{}-{}", safe_text(k), value_text(v)));
    }
    parts.join("_")
}

/// A value as label text: numbers in shortest form, booleans as on/off, strings cleaned.
fn value_text(v: &Value) -> String {
    match v {
        Value::Bool(true) => "on".into(),
        Value::Bool(false) => "off".into(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.to_string(),
            (None, Some(f)) => format!("{f}"),
            _ => n.to_string(),
        },
        Value::String(s) => safe_text(s),
        Value::Array(a) => a.iter().map(value_text).collect::<Vec<_>>().join("+"),
        Value::Object(m) => {
            let mut e: Vec<_> = m.iter().collect();
            e.sort_by(|a, b| a.0.cmp(b.0));
            e.into_iter()
                .map(|(k, v)| format!("{}-{}", safe_text(k), value_text(v)))
                .collect::<Vec<_>>()
                .join("+")
        }
        Value::Null => String::new(),
    }
}

/// Keeps letters, digits and `.+-=`; anything else becomes `-`, so labels are file names.
fn safe_text(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | '=') {
                c
            } else {
                '-'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn params(v: Value) -> FrameParams {
        match v {
            Value::Object(m) => FrameParams::new(m),
            _ => unreachable!("test passes objects"),
        }
    }

    #[test]
    fn label_orders_known_keys_then_others() {
        let p = params(json!({
            "zeta": "a b", "polarity": "sum", "window_ms": 33, "offset_s": 0.5,
            "hot_pixels": true, "filter_places_sec": 1, "alpha": null
        }));
        assert_eq!(p.label, "w33ms_off0.5s_pol-sum_hot-on_fp1s_zeta-a-b");
        assert_eq!(p.window_ms(), Some(33.0));
        assert_eq!(
            p.label_without_window(),
            "off0.5s_pol-sum_hot-on_fp1s_zeta-a-b"
        );
        let q = params(json!({"events_per_frame": 10000}));
        assert_eq!(q.label, "n10000ev");
        assert_eq!(q.window_ms(), None);
    }

    #[test]
    fn canonical_json_ignores_insertion_order() {
        let a = params(json!({"b": 1, "a": {"y": 2, "x": 1}}));
        let b = params(json!({"a": {"x": 1, "y": 2}, "b": 1}));
        assert_eq!(a.canonical_json(), b.canonical_json());
        assert_eq!(a.canonical_json(), r#"{"a":{"x":1,"y":2},"b":1}"#);
        let w1 = params(json!({"window_ms": 33, "p": "sum"}));
        let w2 = params(json!({"window_ms": 66, "p": "sum"}));
        assert_ne!(w1.canonical_json(), w2.canonical_json());
        assert_eq!(
            w1.canonical_json_without_window(),
            w2.canonical_json_without_window()
        );
    }
}
