//! The dataset conformance suite.
//!
//! Cases: `info`, `schema`, `defaults`, `invalid-params`, `describe` (at least one sequence,
//! unique names, a sensor), `unknown-sequence` (refused with an error, not a panic),
//! `prepare` (for a sequence that needs no download, or one whose files are supplied in
//! `raw_dir` by the caller: the events file opens with eventlab-events, fits the declared
//! sensor and is time-sorted; the track file exists), `idempotent` (a second prepare gives
//! the same file with the same content).

use std::path::{Path, PathBuf};

use eventlab_core::EventSource;
use eventlab_plugin_api::client::{DatasetClient, DatasetInstance};
use eventlab_plugin_api::ffi::DatasetMod_Ref;
use eventlab_plugin_api::types::PrepareRequest;
use eventlab_plugin_api::PluginKind;

use crate::{
    check_info, check_schema, check_unknown_key_refused, params_from_defaults, run_cases, Case,
    CaseResult,
};

/// Where the suite finds downloaded files for sequences that need them.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// Params overrides (for example a loopback mirror URL).
    pub overrides: serde_json::Value,
    /// Folder holding `<sequence>/<filename>` for sequences with remote files; when `None`,
    /// only sequences without files are prepared.
    pub raw_root: Option<PathBuf>,
    /// The sequence to prepare (default: the first one that can be prepared).
    pub sequence: Option<String>,
}

impl Inputs {
    /// `sequence` prepared from the files under `raw_root/<sequence>/` (a stand-in the
    /// caller wrote), with the plugin's default params.
    pub fn from_raw(raw_root: &Path, sequence: &str) -> Self {
        Inputs {
            overrides: serde_json::json!({}),
            raw_root: Some(raw_root.to_path_buf()),
            sequence: Some(sequence.into()),
        }
    }
}

fn instance(client: &DatasetClient, inputs: &Inputs) -> Result<DatasetInstance, String> {
    let overrides = if inputs.overrides.is_null() {
        serde_json::json!({})
    } else {
        inputs.overrides.clone()
    };
    let params = params_from_defaults(&client.default_params_yaml(), &overrides)?;
    client.instantiate(&params).map_err(|e| e.to_string())
}

/// A prepare request for `sequence` as the host sends one: files in `raw_dir`, output in
/// `out_dir`, the cache in `out_dir/cache`, one thread.
pub fn prepare_request(raw_dir: &Path, out_dir: &Path, sequence: &str) -> PrepareRequest {
    PrepareRequest {
        sequence: sequence.into(),
        raw_dir: raw_dir.to_path_buf(),
        out_dir: out_dir.to_path_buf(),
        cache_dir: out_dir.join("cache"),
        threads: 1,
    }
}

fn request(root: &Path, raw_root: Option<&Path>, seq: &str) -> PrepareRequest {
    PrepareRequest {
        sequence: seq.into(),
        raw_dir: raw_root
            .map(|r| r.join(seq))
            .unwrap_or_else(|| root.join("raw").join(seq)),
        out_dir: root.join("out").join(seq),
        cache_dir: root.join("cache"),
        threads: 1,
    }
}

fn check_events(path: &Path, sensor: [u16; 2]) -> Result<(u64, String), String> {
    let mut reader = eventlab_events::EventReader::open(path).map_err(|e| e.to_string())?;
    let mut chunk = eventlab_core::EventChunk::default();
    let mut n = 0u64;
    let mut last = i64::MIN;
    while reader
        .next_chunk(&mut chunk, 1 << 16)
        .map_err(|e| e.to_string())?
    {
        for i in 0..chunk.len() {
            if chunk.x[i] >= sensor[0] || chunk.y[i] >= sensor[1] {
                return Err(format!(
                    "event {} at ({}, {}) is outside the declared {}x{} sensor",
                    n + i as u64,
                    chunk.x[i],
                    chunk.y[i],
                    sensor[0],
                    sensor[1]
                ));
            }
            if chunk.t[i] < last {
                return Err(format!("event {} goes back in time", n + i as u64));
            }
            last = chunk.t[i];
        }
        n += chunk.len() as u64;
    }
    if n == 0 {
        return Err(format!("{} holds no events", path.display()));
    }
    let sha = eventlab_core::cache_key::sha256_file(path).map_err(|e| e.to_string())?;
    Ok((n, sha))
}

/// Runs the suite against a loaded dataset.
pub fn run_suite(client: DatasetClient, inputs: &Inputs, filter: Option<&str>) -> Vec<CaseResult> {
    let info = client.info();
    let name = info.name.as_str().to_string();
    let dataset_overrides = if inputs.overrides.is_null() {
        serde_json::json!({})
    } else {
        inputs.overrides.clone()
    };
    let prefix = format!("kind=dataset plugin={name}");
    let dir = tempfile::tempdir();
    let root = dir
        .as_ref()
        .map(|d| d.path().to_path_buf())
        .unwrap_or_else(|_| std::env::temp_dir());
    let first_sequence = || -> Result<(String, [u16; 2]), String> {
        let d = instance(&client, inputs)?
            .describe()
            .map_err(|e| e.to_string())?;
        let seq = match &inputs.sequence {
            Some(s) => s.clone(),
            None => d
                .sequences
                .iter()
                .find(|s| s.files.is_empty() || inputs.raw_root.is_some())
                .map(|s| s.name.clone())
                .ok_or("every sequence needs downloaded files; give Inputs.raw_root")?,
        };
        Ok((seq, d.sensor))
    };
    let cases: Vec<Case<'_>> = vec![
        ("info", Box::new(|| check_info(&info, PluginKind::Dataset))),
        ("schema", Box::new(|| check_schema(client.params_schema()))),
        (
            "defaults",
            Box::new(|| instance(&client, inputs).map(|_| ())),
        ),
        (
            "invalid-params",
            Box::new(|| {
                check_unknown_key_refused(&client.default_params_yaml(), &dataset_overrides, |p| {
                    client.instantiate(p)
                })
            }),
        ),
        (
            "describe",
            Box::new(|| {
                let d = instance(&client, inputs)?
                    .describe()
                    .map_err(|e| e.to_string())?;
                if d.sequences.is_empty() {
                    return Err("describe lists no sequence".into());
                }
                let mut names: Vec<&str> = d.sequences.iter().map(|s| s.name.as_str()).collect();
                names.sort();
                if names.windows(2).any(|w| w[0] == w[1]) {
                    return Err("sequence names are not unique".into());
                }
                if d.sensor[0] == 0 || d.sensor[1] == 0 {
                    return Err("sensor size is zero".into());
                }
                Ok(())
            }),
        ),
        (
            "unknown-sequence",
            Box::new(|| {
                let mut ds = instance(&client, inputs)?;
                match ds.prepare(&request(&root, None, "no_such_sequence_xyz")) {
                    Ok(_) => Err("prepare accepted an unknown sequence".into()),
                    Err(e) if e.is_panic() => {
                        Err(format!("prepare panicked on an unknown sequence: {e}"))
                    }
                    Err(_) => Ok(()),
                }
            }),
        ),
        (
            "prepare",
            Box::new(|| {
                let (seq, sensor) = first_sequence()?;
                let mut ds = instance(&client, inputs)?;
                let req = request(&root, inputs.raw_root.as_deref(), &seq);
                let prepared = ds.prepare(&req).map_err(|e| e.to_string())?;
                if prepared.sensor != sensor {
                    return Err(format!(
                        "prepared sensor {:?} differs from describe's {:?}",
                        prepared.sensor, sensor
                    ));
                }
                if prepared.layout.is_none() {
                    check_events(&prepared.events_path, prepared.sensor)?;
                }
                if let Some(track) = &prepared.track {
                    if !track.path.is_file() {
                        return Err(format!("track {} does not exist", track.path.display()));
                    }
                }
                Ok(())
            }),
        ),
        (
            "idempotent",
            Box::new(|| {
                let (seq, _) = first_sequence()?;
                let mut ds = instance(&client, inputs)?;
                let req = request(&root, inputs.raw_root.as_deref(), &seq);
                let a = ds.prepare(&req).map_err(|e| e.to_string())?;
                let sha_a = eventlab_core::cache_key::sha256_file(&a.events_path)
                    .map_err(|e| e.to_string())?;
                let b = ds.prepare(&req).map_err(|e| e.to_string())?;
                let sha_b = eventlab_core::cache_key::sha256_file(&b.events_path)
                    .map_err(|e| e.to_string())?;
                if a.events_path != b.events_path || sha_a != sha_b {
                    return Err("a second prepare gave another file or other content".into());
                }
                Ok(())
            }),
        ),
    ];
    run_cases(&prefix, filter, cases)
}

/// In-process entry point for a plugin's `tests/conformance.rs`.
pub fn assert_conforms(root: fn() -> DatasetMod_Ref) {
    assert_conforms_with(root, &Inputs::default());
}

/// In-process entry point with inputs (for datasets whose sequences need files).
pub fn assert_conforms_with(root: fn() -> DatasetMod_Ref, inputs: &Inputs) {
    let filter = std::env::var("EVENTLAB_CONFORMANCE_FILTER").ok();
    let results = run_suite(DatasetClient::new(root()), inputs, filter.as_deref());
    for r in &results {
        println!("{r}");
    }
    crate::assert_all_passed(&results);
}
