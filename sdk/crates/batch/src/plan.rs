//! Expansion of a batch file into runs with stable keys.
//!
//! One run per (experiment, query, baseline, variant, window or event count). Each run is
//! the argument list of one `eventlab run` invocation that carries everything as `--set`
//! overrides, so nothing is ever edited in place (the original rewrote config.yaml and the
//! baseline YAMLs before every run, which broke concurrent runs and left the files changed).
//!
//! The run key hashes every field that defines the run (dataset, traverses, baseline,
//! parameters, the resolved config, the one window, the content of `config_file`) in
//! canonical JSON, so it does not change with key order, formatting, the order of
//! experiments or the other windows of the same list; it is what resume matches on.

use std::path::{Path, PathBuf};

use eventlab_core::cache_key::{sha256_hex, CacheKey};
use serde::Serialize;

use crate::error::BatchError;
use crate::schema::{Accumulator, BatchFile, Experiment, ExperimentConfig};
use crate::variants::{expand_variants, Variant};

/// Version of the run-key recipe; bump it when the fields hashed change.
const RUN_KEY_VERSION: u32 = 1;

/// What one run sweeps: exactly one window or one event count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// A time window in milliseconds.
    WindowMs(f64),
    /// Events per frame (`frame_accumulator: eventcount`).
    Events(u64),
}

impl Sweep {
    /// `33ms` or `100000ev`, for labels.
    pub fn label(&self) -> String {
        match self {
            Sweep::WindowMs(ms) => format!("{ms}ms"),
            Sweep::Events(n) => format!("{n}ev"),
        }
    }
}

/// One planned run: the argv of one `eventlab run` invocation and its stable key.
#[derive(Debug, Clone, Serialize)]
pub struct PlannedRun {
    /// Stable key (16 hex digits) over every field that defines the run.
    pub key: String,
    /// Index of the experiment in `batch_experiments` (first one that produced it).
    pub experiment: usize,
    /// Dataset plugin name.
    pub dataset: String,
    /// Reference traverse.
    pub reference: String,
    /// Query traverse.
    pub query: String,
    /// Baseline plugin name.
    pub baseline: String,
    /// Variant label (`method=cosplace`) when `baseline_config` expanded lists.
    pub variant: Option<String>,
    /// The baseline parameter overrides of this variant.
    pub params: serde_json::Map<String, serde_json::Value>,
    /// The window or event count.
    pub sweep: Sweep,
    /// The base config passed as `--config` (absolute), if any.
    pub config_file: Option<PathBuf>,
    /// The `--set` overrides, `key=value` with YAML values.
    pub sets: Vec<String>,
}

impl PlannedRun {
    /// A one-line description: `sad[method=x] synthetic day->fast 33ms`.
    pub fn label(&self) -> String {
        let variant = self
            .variant
            .as_ref()
            .map(|v| format!("[{v}]"))
            .unwrap_or_default();
        format!(
            "{}{variant} {} {}->{} {}",
            self.baseline,
            self.dataset,
            self.reference,
            self.query,
            self.sweep.label()
        )
    }

    /// The arguments after the `eventlab` binary: `run <baseline> <dataset> <ref> <query>
    /// [--config F] --set ... --results <root> --json`.
    pub fn argv(&self, results_root: &Path) -> Vec<String> {
        let mut a = vec![
            "run".to_string(),
            self.baseline.clone(),
            self.dataset.clone(),
            self.reference.clone(),
            self.query.clone(),
        ];
        if let Some(c) = &self.config_file {
            a.push("--config".into());
            a.push(c.display().to_string());
        }
        for s in &self.sets {
            a.push("--set".into());
            a.push(s.clone());
        }
        if let Some(v) = &self.variant {
            a.push("--variant".into());
            a.push(v.clone());
        }
        a.push("--results".into());
        a.push(results_root.display().to_string());
        a.push("--json".into());
        a
    }
}

/// A loaded and expanded batch.
#[derive(Debug, Clone)]
pub struct Batch {
    /// The batch file.
    pub path: PathBuf,
    /// Its parsed content.
    pub file: BatchFile,
    /// The runs, in file order, each key once.
    pub runs: Vec<PlannedRun>,
    /// Identical runs produced by more than one experiment (run once).
    pub duplicates: usize,
    /// Key of the whole batch (hash of its run keys in order): names its folder.
    pub key: String,
}

impl Batch {
    /// Reads, validates and expands `path`.
    pub fn load(path: &Path) -> Result<Self, BatchError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| BatchError::io("cannot read", path, e))?;
        Self::from_text(path, &text)
    }

    /// Validates and expands `text` (read from `path`, which names errors and anchors
    /// `config_file`).
    pub fn from_text(path: &Path, text: &str) -> Result<Self, BatchError> {
        let file: BatchFile =
            serde_saphyr::from_str(text).map_err(|e| BatchError::schema(path, e.to_string()))?;
        crate::validate::validate(path, &file)?;
        let base = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let config_file = match &file.config_file {
            Some(c) => {
                let p = if c.is_absolute() {
                    c.clone()
                } else {
                    base.join(c)
                };
                let p =
                    std::path::absolute(&p).map_err(|e| BatchError::io("cannot resolve", &p, e))?;
                let bytes = std::fs::read(&p).map_err(|e| {
                    BatchError::schema(path, format!("config_file {}: {e}", p.display()))
                })?;
                let value: serde_json::Value = serde_saphyr::from_slice(&bytes).map_err(|e| {
                    BatchError::schema(path, format!("config_file {}: {e}", p.display()))
                })?;
                Some(BaseConfig {
                    path: p,
                    sha256: sha256_hex(&bytes),
                    value,
                })
            }
            None => None,
        };
        let mut runs = Vec::new();
        let mut seen = std::collections::HashSet::new();
        let mut duplicates = 0;
        for (i, exp) in file.batch_experiments.iter().enumerate() {
            for run in expand_experiment(path, i, exp, config_file.as_ref())? {
                if seen.insert(run.key.clone()) {
                    runs.push(run);
                } else {
                    duplicates += 1;
                }
            }
        }
        let keys: Vec<&str> = runs.iter().map(|r| r.key.as_str()).collect();
        let key = CacheKey::new("batch", RUN_KEY_VERSION)
            .part("runs", &keys)
            .short();
        Ok(Self {
            path: path.to_path_buf(),
            file,
            runs,
            duplicates,
            key,
        })
    }

    /// The results root: `over` (the `--results` flag), else `results_path`, else `results`;
    /// made absolute so child processes and Slurm tasks agree on it.
    pub fn results_root(&self, over: Option<&Path>) -> PathBuf {
        let p = over
            .map(Path::to_path_buf)
            .or_else(|| self.file.results_path.clone())
            .unwrap_or_else(|| PathBuf::from("results"));
        std::path::absolute(&p).unwrap_or(p)
    }

    /// This batch's folder under a results root: `<root>/batch/<batch key>`.
    pub fn dir(&self, results_root: &Path) -> PathBuf {
        crate::layout::batch_dir(results_root, &self.key)
    }
}

/// Reads and expands `path`; backs `eventlab batch plan`.
pub fn plan(path: &Path) -> Result<Vec<PlannedRun>, BatchError> {
    Ok(Batch::load(path)?.runs)
}

struct BaseConfig {
    path: PathBuf,
    sha256: String,
    value: serde_json::Value,
}

fn expand_experiment(
    path: &Path,
    index: usize,
    exp: &Experiment,
    base: Option<&BaseConfig>,
) -> Result<Vec<PlannedRun>, BatchError> {
    let at = |key: &str| format!("batch_experiments[{index}].{key}");
    let cfg = &exp.config;
    let from_base = |key: &str| base.and_then(|b| b.value.get(key).cloned());
    let accumulator = match cfg.frame_accumulator {
        Some(a) => Some(a),
        None => match from_base("frame_accumulator") {
            Some(v) => Some(serde_json::from_value::<Accumulator>(v).map_err(|e| {
                BatchError::schema(path, format!("config_file frame_accumulator: {e}"))
            })?),
            None => None,
        },
    };
    let windows = cfg.timewindows.as_ref().and_then(|w| w.list.clone());
    let events = cfg
        .num_events
        .clone()
        .or_else(|| cfg.timewindows.as_ref().and_then(|w| w.num_events.clone()));
    let sweeps: Vec<Sweep> = if accumulator == Some(Accumulator::Eventcount) {
        let n = match events {
            Some(n) => n,
            None => from_base("num_events")
                .map(serde_json::from_value::<Vec<u64>>)
                .transpose()
                .map_err(|e| BatchError::schema(path, format!("config_file num_events: {e}")))?
                .unwrap_or_default(),
        };
        if n.is_empty() {
            return Err(BatchError::schema(path, format!("{}: frame_accumulator is eventcount but no num_events are given (one run per entry)", at("config"))));
        }
        n.into_iter().map(Sweep::Events).collect()
    } else {
        let w = match windows {
            Some(w) => w,
            None => from_base("timewindows")
                .map(serde_json::from_value::<Vec<f64>>)
                .transpose()
                .map_err(|e| BatchError::schema(path, format!("config_file timewindows: {e}")))?
                .unwrap_or_default(),
        };
        if w.is_empty() {
            return Err(BatchError::schema(
                path,
                format!(
                    "{}: no timewindows given (milliseconds, one run per entry)",
                    at("config")
                ),
            ));
        }
        w.into_iter().map(Sweep::WindowMs).collect()
    };
    // The config without the sweep: the sweep becomes one value per run.
    let fixed = ExperimentConfig {
        timewindows: None,
        num_events: None,
        frame_accumulator: accumulator,
        ..cfg.clone()
    };
    let fixed_json = serde_json::to_value(&fixed).unwrap_or_default();
    let mut runs = Vec::new();
    for query in &exp.queries {
        for baseline in &exp.baselines {
            let params = exp
                .baseline_config
                .0
                .get(baseline)
                .cloned()
                .unwrap_or_default();
            let variants = expand_variants(&params);
            for variant in &variants {
                for sweep in &sweeps {
                    runs.push(make_run(
                        index,
                        exp,
                        query,
                        baseline,
                        variant,
                        *sweep,
                        &fixed_json,
                        base,
                    ));
                }
            }
        }
    }
    Ok(runs)
}

#[allow(clippy::too_many_arguments)]
fn make_run(
    index: usize,
    exp: &Experiment,
    query: &str,
    baseline: &str,
    variant: &Variant,
    sweep: Sweep,
    fixed: &serde_json::Value,
    base: Option<&BaseConfig>,
) -> PlannedRun {
    let key = CacheKey::new("batch-run", RUN_KEY_VERSION)
        .part("dataset", &exp.dataset)
        .part("reference", &exp.reference)
        .part("query", &query)
        .part("baseline", &baseline)
        .part("params", &variant.params)
        .part("config", fixed)
        .part("sweep", &sweep)
        .part("config_file_sha256", &base.map(|b| b.sha256.clone()))
        .short();
    let mut sets = Vec::new();
    if let serde_json::Value::Object(m) = fixed {
        for (k, v) in m {
            sets.push(format!("{k}={}", crate::yaml_flow::to_flow(v)));
        }
    }
    match sweep {
        Sweep::WindowMs(ms) => sets.push(format!(
            "timewindows=[{}]",
            crate::yaml_flow::to_flow(&serde_json::json!(ms))
        )),
        Sweep::Events(n) => sets.push(format!("num_events=[{n}]")),
    }
    if !variant.params.is_empty() {
        sets.push(format!(
            "baselines.{baseline}={}",
            crate::yaml_flow::to_flow(&serde_json::Value::Object(variant.params.clone()))
        ));
    }
    PlannedRun {
        key,
        experiment: index,
        dataset: exp.dataset.clone(),
        reference: exp.reference.clone(),
        query: query.to_string(),
        baseline: baseline.to_string(),
        variant: variant.label.clone(),
        params: variant.params.clone(),
        sweep,
        config_file: base.map(|b| b.path.clone()),
        sets,
    }
}
