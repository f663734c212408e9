//! Variants: list values in `baseline_config` expand into one run per value.
//!
//! The original expanded only `method: [cosplace, eigenplaces, mixvpr]`; here every list
//! value expands, and several lists expand into their Cartesian product (keys in sorted
//! order, values in the order given). A parameter whose value is itself a list is written as
//! a list of one list: `weights: [[0.5, 0.5]]` is one variant with `weights = [0.5, 0.5]`.

/// One variant of a baseline's overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// `method=cosplace` (expanded keys only, `,`-separated); `None` when nothing expanded.
    pub label: Option<String>,
    /// The overrides with every list resolved to one value.
    pub params: serde_json::Map<String, serde_json::Value>,
}

/// Expands `params` into its variants (at least one; an empty list yields none).
pub fn expand_variants(params: &serde_json::Map<String, serde_json::Value>) -> Vec<Variant> {
    let mut out = vec![(Vec::<String>::new(), serde_json::Map::new())];
    for (key, value) in params {
        match value {
            // `[[...]]`: one literal list, not a sweep.
            serde_json::Value::Array(choices)
                if matches!(choices.as_slice(), [serde_json::Value::Array(_)]) =>
            {
                for (_, partial) in &mut out {
                    partial.insert(key.clone(), choices[0].clone());
                }
            }
            serde_json::Value::Array(choices) => {
                let mut next = Vec::with_capacity(out.len() * choices.len());
                for (labels, partial) in &out {
                    for choice in choices {
                        let mut labels = labels.clone();
                        labels.push(format!("{key}={}", label_value(choice)));
                        let mut partial = partial.clone();
                        partial.insert(key.clone(), choice.clone());
                        next.push((labels, partial));
                    }
                }
                out = next;
            }
            other => {
                for (_, partial) in &mut out {
                    partial.insert(key.clone(), other.clone());
                }
            }
        }
    }
    out.into_iter()
        .map(|(labels, params)| Variant {
            label: if labels.is_empty() {
                None
            } else {
                Some(labels.join(","))
            },
            params,
        })
        .collect()
}

fn label_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn map(v: serde_json::Value) -> serde_json::Map<String, serde_json::Value> {
        v.as_object().cloned().unwrap_or_default()
    }

    #[test]
    fn lists_expand_into_a_product() {
        let v = expand_variants(&map(
            json!({"method": ["cosplace", "mixvpr"], "k": [1, 2, 3], "fixed": 7}),
        ));
        assert_eq!(v.len(), 6);
        assert_eq!(v[0].label.as_deref(), Some("k=1,method=cosplace"));
        assert_eq!(
            v[0].params,
            map(json!({"method": "cosplace", "k": 1, "fixed": 7}))
        );
        assert_eq!(v[5].label.as_deref(), Some("k=3,method=mixvpr"));
        let labels: std::collections::HashSet<_> = v.iter().map(|x| x.label.clone()).collect();
        assert_eq!(labels.len(), 6);
    }

    #[test]
    fn literal_lists_and_no_lists() {
        let v = expand_variants(&map(json!({"weights": [[0.5, 0.5]]})));
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].params["weights"], json!([0.5, 0.5]));
        let v = expand_variants(&map(json!({"a": 1})));
        assert_eq!(
            v,
            vec![Variant {
                label: None,
                params: map(json!({"a": 1}))
            }]
        );
        assert_eq!(expand_variants(&serde_json::Map::new()).len(), 1);
        assert!(expand_variants(&map(json!({"a": []}))).is_empty());
    }
}
