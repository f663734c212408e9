//! eventlab-plugin-testkit: one conformance suite per plugin kind, run two ways.
//!
//! Each plugin's own `tests/conformance.rs` calls [`baseline::assert_conforms`] or
//! [`dataset::assert_conforms`] with its `eventlab_root_module` function (in-process, through
//! the rlib); `eventlab test-plugin NAME` and the workspace tests run the same cases against
//! the built library through dlopen ([`baseline::run_suite`], [`dataset::run_suite`]).
//! Every case has a label (`baseline=sad case=lifecycle`) and the suites take a filter, as
//! ripgrep's `SearcherTester` does.
//!
//! Beside the suites, the pieces every plugin's own tests kept copying: the sample
//! recordings ([`samples`]), an HDF5 stand-in writer ([`stand_ins`]), a prepare request
//! ([`dataset::prepare_request`]) and typed params ([`params_from_yaml`]).

pub mod baseline;
pub mod dataset;
mod fixtures;
pub mod glue;
pub mod samples;
pub mod stand_ins;

/// The outcome of one labelled case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseResult {
    /// `kind=<kind> plugin=<name> case=<case>`.
    pub label: String,
    /// `Ok` or the reason it failed.
    pub outcome: Result<(), String>,
}

impl CaseResult {
    /// Whether it passed.
    pub fn passed(&self) -> bool {
        self.outcome.is_ok()
    }
}

impl std::fmt::Display for CaseResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.outcome {
            Ok(()) => write!(f, "ok    {}", self.label),
            Err(e) => write!(f, "FAIL  {}: {e}", self.label),
        }
    }
}

/// One named case: a closure that says why it failed.
pub(crate) type Case<'a> = (&'static str, Box<dyn FnOnce() -> Result<(), String> + 'a>);

/// Runs named cases, keeping those whose label contains `filter`.
pub(crate) fn run_cases(
    prefix: &str,
    filter: Option<&str>,
    cases: Vec<Case<'_>>,
) -> Vec<CaseResult> {
    cases
        .into_iter()
        .map(|(name, f)| (format!("{prefix} case={name}"), f))
        .filter(|(label, _)| filter.is_none_or(|flt| label.contains(flt)))
        .map(|(label, f)| CaseResult {
            label,
            outcome: f(),
        })
        .collect()
}

/// Panics with every failed case if any failed (for `#[test]` functions).
pub fn assert_all_passed(results: &[CaseResult]) {
    let failed: Vec<String> = results
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.to_string())
        .collect();
    assert!(!results.is_empty(), "no conformance case ran");
    assert!(
        failed.is_empty(),
        "conformance failures:\n{}",
        failed.join("\n")
    );
}

/// Merges the plugin's YAML defaults with `overrides` into a params JSON object.
pub fn params_from_defaults(
    defaults_yaml: &str,
    overrides: &serde_json::Value,
) -> Result<serde_json::Value, String> {
    let mut base: serde_json::Value = serde_saphyr::from_str(defaults_yaml)
        .map_err(|e| format!("the default params YAML does not parse: {e}"))?;
    if base.is_null() {
        base = serde_json::json!({});
    }
    if let (Some(b), Some(o)) = (base.as_object_mut(), overrides.as_object()) {
        for (k, v) in o {
            b.insert(k.clone(), v.clone());
        }
    }
    Ok(base)
}

/// The plugin's YAML defaults with top-level `overrides` (as the host merges them),
/// deserialized into the plugin's own params type `P`.
pub fn params_from_yaml<P: serde::de::DeserializeOwned>(
    defaults_yaml: &str,
    overrides: &serde_json::Value,
) -> Result<P, String> {
    let json = params_from_defaults(defaults_yaml, overrides)?;
    serde_json::from_value(json).map_err(|e| format!("the merged params are refused: {e}"))
}

/// The `info` case of every suite: kind, name, API major and version shape.
pub(crate) fn check_info(
    info: &eventlab_plugin_api::PluginInfo,
    kind: eventlab_plugin_api::PluginKind,
) -> Result<(), String> {
    let name = info.name.as_str();
    if info.kind != kind {
        return Err(format!("PluginInfo.kind is not {kind}"));
    }
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    {
        return Err(format!(
            "name {name:?} must be lowercase letters, digits and _"
        ));
    }
    let host_major = eventlab_plugin_api::API_VERSION.split('.').next();
    if info.api_version.as_str().split('.').next() != host_major {
        return Err(format!(
            "api_version {} has another major than {}",
            info.api_version,
            eventlab_plugin_api::API_VERSION
        ));
    }
    if info.version.as_str().split('.').count() != 3 {
        return Err(format!(
            "version {:?} is not major.minor.patch",
            info.version
        ));
    }
    Ok(())
}

/// The `schema` case: the params schema is a JSON object.
pub(crate) fn check_schema(schema: serde_json::Value) -> Result<(), String> {
    match schema {
        serde_json::Value::Object(_) => Ok(()),
        other => Err(format!("params schema is not a JSON object: {other}")),
    }
}

/// The `invalid-params` case: the defaults (with the suite's overrides) plus one unknown
/// key must be refused with an `invalid-params` error, not accepted and not a panic.
pub(crate) fn check_unknown_key_refused<T>(
    defaults_yaml: &str,
    overrides: &serde_json::Value,
    instantiate: impl FnOnce(
        &serde_json::Value,
    ) -> Result<T, eventlab_plugin_api::client::PluginCallError>,
) -> Result<(), String> {
    let mut params = params_from_defaults(defaults_yaml, overrides)?;
    if let Some(m) = params.as_object_mut() {
        m.insert("__not_a_parameter__".into(), 1.into());
    }
    match instantiate(&params) {
        Ok(_) => {
            Err("an unknown parameter key was accepted (use #[serde(deny_unknown_fields)])".into())
        }
        Err(e) if e.code == "invalid-params" => Ok(()),
        Err(e) => Err(format!(
            "an unknown key gave {e} instead of an invalid-params error"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Params {
        window_ms: u32,
        mirror: Option<String>,
    }

    const YAML: &str = "window_ms: 66\nmirror: null\n";

    #[test]
    fn params_from_yaml_merges_overrides_into_the_plugin_type() {
        let p: Params = params_from_yaml(YAML, &serde_json::json!({})).unwrap();
        assert_eq!(
            p,
            Params {
                window_ms: 66,
                mirror: None
            }
        );
        let p: Params =
            params_from_yaml(YAML, &serde_json::json!({"mirror": "http://127.0.0.1:1/m"})).unwrap();
        assert_eq!(p.mirror.as_deref(), Some("http://127.0.0.1:1/m"));
        assert_eq!(p.window_ms, 66);
    }

    #[test]
    fn params_from_yaml_says_why_it_refuses() {
        let e = params_from_yaml::<Params>(YAML, &serde_json::json!({"windw_ms": 1})).unwrap_err();
        assert!(e.contains("refused") && e.contains("windw_ms"), "{e}");
        let e = params_from_yaml::<Params>("window_ms: [", &serde_json::json!({})).unwrap_err();
        assert!(e.contains("does not parse"), "{e}");
    }
}
