//! The typed schema of `batch.yaml`: the paper's `batch_experiments` list.
//!
//! Why typed: the original generated a bash script from an unchecked dictionary, so a typo
//! (`timewindow:`) was silently ignored and a mapping where a list was expected broke the
//! run only hours later. Here every key is known, unknown keys are refused with the accepted
//! ones listed, and both forms the original produced for `timewindows` (a list, or the
//! mapping `{list: [...], num_events: [...]}` its generator wrote) are read.
//!
//! ```yaml
//! config_file: config.yaml        # optional base config passed as --config to every run
//! results_path: results           # optional; `--results` overrides it
//! local: {jobs: 2, timeout_s: 3600}
//! slurm: {cpus_per_task: 4, mem: 16G, gpus: 1, time: "02:00:00", partition: gpu}
//! batch_experiments:
//!   - dataset: brisbane_event
//!     reference: sunset2
//!     queries: [sunrise]
//!     baselines: [sparse_event, vprmethods]
//!     config: {frame_generator: frames, frame_accumulator: polarity, timewindows: {list: [33, 66]}}
//!     baseline_config: {vprmethods: {method: [cosplace, eigenplaces, mixvpr]}}
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

/// The whole batch file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchFile {
    /// The experiments, in order.
    pub batch_experiments: Vec<Experiment>,
    /// A base `config.yaml` passed to every run as `--config` (relative to the batch file).
    #[serde(default)]
    pub config_file: Option<PathBuf>,
    /// Where run directories go (relative to the working directory); `--results` overrides.
    #[serde(default)]
    pub results_path: Option<PathBuf>,
    /// Defaults of the local executor.
    #[serde(default)]
    pub local: LocalSettings,
    /// Resources of each Slurm array task.
    #[serde(default)]
    pub slurm: SlurmSettings,
}

/// One experiment: a dataset pair and the methods run on it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// The dataset plugin name.
    pub dataset: String,
    /// The reference traverse.
    pub reference: String,
    /// The query traverses (a single name is accepted too).
    #[serde(deserialize_with = "one_or_many")]
    pub queries: Vec<String>,
    /// The baselines run on every query.
    #[serde(deserialize_with = "one_or_many")]
    pub baselines: Vec<String>,
    /// Experiment configuration (frame settings and the other config.yaml keys).
    #[serde(default)]
    pub config: ExperimentConfig,
    /// Per-baseline parameter overrides; list values expand into variants.
    #[serde(default)]
    pub baseline_config: BaselineConfigs,
}

/// How frames accumulate events (the paper's `frame_accumulator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Accumulator {
    /// Fixed time windows, two polarity channels.
    Polarity,
    /// Fixed time windows, polarities summed.
    Count,
    /// Fixed event counts per frame (`num_events`).
    Eventcount,
}

/// The `config:` block of an experiment: the config.yaml keys a batch may set. Keys left out
/// keep the value of `config_file` (or the host's default).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// `frames` (reconstruction is not available in eventlab).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_generator: Option<String>,
    /// How frames accumulate events.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_accumulator: Option<Accumulator>,
    /// Time windows in milliseconds (a list, or the original generator's `{list: [...]}`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timewindows: Option<Windows>,
    /// Events per frame for `frame_accumulator: eventcount`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub num_events: Option<Vec<u64>>,
    /// Ground-truth match distance in metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_truth_tolerance: Option<f64>,
    /// Minimum seconds between kept places.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_places_sec: Option<f64>,
    /// Recall@K values reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recall_ks: Option<Vec<usize>>,
    /// Seed of every random choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Worker threads of each run (0: all cores).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    /// Seconds after which an external method process is killed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method_timeout_s: Option<u64>,
    /// Where datasets are stored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data_path: Option<PathBuf>,
    /// Per-dataset parameter overrides, by plugin name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub datasets: Option<serde_json::Map<String, serde_json::Value>>,
    /// Refused: the original wrote it but never read it.
    #[serde(default, skip_serializing)]
    pub gps_tolerance: Option<serde_json::Value>,
    /// Refused: reconstruction (E2VID/FireNet) is not available.
    #[serde(default, skip_serializing)]
    pub reconstruction_model: Option<serde_json::Value>,
}

/// `timewindows`, in either form the original produced.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Windows {
    /// Windows in milliseconds (`timewindows: [..]` or `timewindows: {list: [..]}`).
    pub list: Option<Vec<f64>>,
    /// Event counts written by the original generator as `timewindows.num_events`.
    pub num_events: Option<Vec<u64>>,
    /// `timewindows.gps_tolerance` (the original generator looked there too); refused.
    #[serde(skip)]
    pub gps_tolerance: bool,
}

impl<'de> Deserialize<'de> for Windows {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Windows;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of milliseconds such as [33, 66] or a mapping {list: [33, 66]}")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Windows, A::Error> {
                let mut list = Vec::new();
                while let Some(v) = seq.next_element::<f64>()? {
                    list.push(v);
                }
                Ok(Windows {
                    list: Some(list),
                    ..Default::default()
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Windows, A::Error> {
                let mut w = Windows::default();
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "list" => w.list = Some(map.next_value()?),
                        "num_events" => w.num_events = Some(map.next_value()?),
                        "gps_tolerance" => {
                            map.next_value::<de::IgnoredAny>()?;
                            w.gps_tolerance = true;
                        }
                        other => {
                            return Err(de::Error::unknown_field(other, &["list", "num_events"]))
                        }
                    }
                }
                Ok(w)
            }
        }
        d.deserialize_any(V)
    }
}

/// Per-baseline overrides: `{name: {param: value}}` or `[{name: {param: value}}, ...]`
/// (the two forms the original accepted). Names are sorted; a name given twice is refused.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BaselineConfigs(pub BTreeMap<String, serde_json::Map<String, serde_json::Value>>);

impl<'de> Deserialize<'de> for BaselineConfigs {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        type Params = Option<serde_json::Map<String, serde_json::Value>>;
        struct V;
        fn insert<E: de::Error>(
            out: &mut BaselineConfigs,
            name: String,
            params: Params,
        ) -> Result<(), E> {
            if out.0.contains_key(&name) {
                return Err(E::custom(format!("baseline {name:?} is configured twice")));
            }
            out.0.insert(name, params.unwrap_or_default());
            Ok(())
        }
        impl<'de> Visitor<'de> for V {
            type Value = BaselineConfigs;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping {baseline: {param: value}} or a list of such mappings")
            }
            fn visit_unit<E: de::Error>(self) -> Result<BaselineConfigs, E> {
                Ok(BaselineConfigs::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<BaselineConfigs, A::Error> {
                let mut out = BaselineConfigs::default();
                while let Some((name, params)) = map.next_entry::<String, Params>()? {
                    insert(&mut out, name, params)?;
                }
                Ok(out)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<BaselineConfigs, A::Error> {
                let mut out = BaselineConfigs::default();
                while let Some(item) = seq.next_element::<BTreeMap<String, Params>>()? {
                    for (name, params) in item {
                        insert(&mut out, name, params)?;
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_any(V)
    }
}

/// Defaults of the local executor (command-line flags override them).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocalSettings {
    /// Runs at a time (default 1).
    #[serde(default)]
    pub jobs: Option<usize>,
    /// Seconds after which a run is killed and recorded as failed (default: none).
    #[serde(default)]
    pub timeout_s: Option<u64>,
}

/// Resources of each Slurm array task (`#SBATCH` lines).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// `--cpus-per-task` (default 1).
    #[serde(default = "one")]
    pub cpus_per_task: u32,
    /// `--mem`, e.g. `16G` (default: the partition's default).
    #[serde(default)]
    pub mem: Option<String>,
    /// GPUs per task (`--gres=gpu:N`; default 0).
    #[serde(default)]
    pub gpus: u32,
    /// `--time`, e.g. `02:00:00` (default: the partition's limit).
    #[serde(default)]
    pub time: Option<String>,
    /// `--partition`.
    #[serde(default)]
    pub partition: Option<String>,
    /// `--account`.
    #[serde(default)]
    pub account: Option<String>,
    /// `--qos`.
    #[serde(default)]
    pub qos: Option<String>,
    /// At most this many array tasks at once (`--array=0-N%max_parallel`).
    #[serde(default)]
    pub max_parallel: Option<u32>,
    /// Further `#SBATCH` options, verbatim (e.g. `--constraint=a100`).
    #[serde(default)]
    pub extra_args: Vec<String>,
}

fn one() -> u32 {
    1
}

impl Default for SlurmSettings {
    fn default() -> Self {
        Self {
            cpus_per_task: 1,
            mem: None,
            gpus: 0,
            time: None,
            partition: None,
            account: None,
            qos: None,
            max_parallel: None,
            extra_args: Vec::new(),
        }
    }
}

fn one_or_many<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(String),
        Many(Vec<String>),
    }
    match OneOrMany::deserialize(d) {
        Ok(OneOrMany::One(s)) => Ok(vec![s]),
        Ok(OneOrMany::Many(v)) => Ok(v),
        Err(_) => Err(de::Error::custom("expected a name or a list of names")),
    }
}
