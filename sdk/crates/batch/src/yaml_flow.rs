//! Values for `--set key=value`, written as YAML flow text (`[33.0]`, `{"k": 1}`, `"cosplace"`).
//!
//! Strings are always quoted so a value such as `yes`, `1.0` or `null` stays a string when
//! the host parses it as YAML.

/// Writes `v` as YAML flow text that parses back to the same value.
pub fn to_flow(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Array(a) => {
            format!("[{}]", a.iter().map(to_flow).collect::<Vec<_>>().join(", "))
        }
        serde_json::Value::Object(m) => {
            let parts: Vec<String> = m
                .iter()
                .map(|(k, v)| format!("{}: {}", serde_json::Value::String(k.clone()), to_flow(v)))
                .collect();
            format!("{{{}}}", parts.join(", "))
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn round_trips_through_yaml() {
        for v in [
            json!([33.0, 66.5]),
            json!({"method": "yes", "k": [1, 2], "n": null, "o": {"x": "1.0"}}),
            json!("a \"q\""),
            json!(true),
        ] {
            let text = to_flow(&v);
            let back: serde_json::Value = serde_saphyr::from_str(&text).unwrap();
            assert_eq!(back, v, "{text}");
        }
    }
}
