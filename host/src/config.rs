//! The experiment configuration (`config.yaml`) with a typed schema.
//!
//! The paper's keys are accepted under their original names (`timewindows`,
//! `ground_truth_tolerance`, ...) so existing configs keep working, but every unit is
//! explicit in the documentation and the value types, unknown keys are rejected with the
//! accepted ones listed, and keys the original never read (`gps_tolerance`, `stream`,
//! `num_workers`, ...) are refused instead of silently ignored. `--set key=value` overrides
//! any key (values parse as YAML).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// How frames are accumulated (the paper's `frame_accumulator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Accumulator {
    /// Fixed time windows, two polarity channels (OFF, ON).
    Polarity,
    /// Fixed time windows, polarities summed.
    Count,
    /// Fixed event counts per frame (`num_events`), two polarity channels.
    Eventcount,
}

/// The experiment configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Where datasets are stored (`{data_path}/{dataset}/{sequence}/...`).
    pub data_path: PathBuf,
    /// Where run directories are written.
    pub results_path: PathBuf,
    /// `frames` (event frames). Reconstruction (E2VID/FireNet) is not available yet.
    pub frame_generator: String,
    /// How frames accumulate events.
    pub frame_accumulator: Accumulator,
    /// Time windows in milliseconds; one run per entry.
    pub timewindows: Vec<f64>,
    /// Events per frame, used instead of `timewindows` when `frame_accumulator` is
    /// `eventcount`; one run per entry.
    pub num_events: Vec<u64>,
    /// Ground-truth match distance in metres (route-percent tracks: percentage points).
    pub ground_truth_tolerance: f64,
    /// Keep a place only if it starts at least this many seconds after the last kept one.
    pub filter_places_sec: f64,
    /// Detect hot pixels: a pixel is hot when its event count exceeds this multiple of the
    /// median count (`null`: only the dataset's published hot-pixel list, if any).
    pub hot_pixel_detect: Option<f64>,
    /// Recall@K values reported.
    pub recall_ks: Vec<usize>,
    /// Seed for every random choice (recorded in each result).
    pub seed: u64,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Per-baseline parameter overrides, by plugin name.
    pub baselines: serde_json::Map<String, serde_json::Value>,
    /// Per-dataset parameter overrides, by plugin name.
    pub datasets: serde_json::Map<String, serde_json::Value>,
    /// Seconds after which an external method process is killed.
    pub method_timeout_s: u64,
    /// Never download: a missing dataset file is an error naming its URL and local path.
    pub offline: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            data_path: PathBuf::from("datasets"),
            results_path: PathBuf::from("results"),
            frame_generator: "frames".into(),
            frame_accumulator: Accumulator::Count,
            timewindows: vec![1000.0],
            num_events: vec![100_000],
            ground_truth_tolerance: 70.0,
            filter_places_sec: 0.0,
            hot_pixel_detect: None,
            recall_ks: vec![1, 5, 10],
            seed: 0,
            threads: 0,
            baselines: Default::default(),
            datasets: Default::default(),
            method_timeout_s: 24 * 3600,
            offline: std::env::var_os("EVENTLAB_OFFLINE")
                .is_some_and(|v| !v.is_empty() && v != "0"),
        }
    }
}

/// A configuration that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// YAML syntax.
    #[error(transparent)]
    Yaml(#[from] crate::yaml::YamlError),
    /// Schema violation.
    #[error("{origin}: {message}")]
    Schema {
        /// File or `--set`.
        origin: String,
        /// What is wrong (unknown keys list the accepted ones).
        message: String,
    },
    /// Bad `--set`.
    #[error("--set {given:?} is not key=value")]
    BadSet {
        /// What was given.
        given: String,
    },
}

impl Config {
    /// Reads `path` (if given) over the defaults, then applies `--set` overrides.
    pub fn load(path: Option<&Path>, sets: &[String]) -> Result<Self, ConfigError> {
        let mut value = serde_json::to_value(Config::default()).unwrap_or_default();
        let mut origin = "defaults".to_string();
        if let Some(p) = path {
            let text = std::fs::read_to_string(p).map_err(|e| ConfigError::Io {
                path: p.into(),
                source: e,
            })?;
            let v = crate::yaml::to_json(&text, p)?;
            check_keys(&v, &p.display().to_string())?;
            crate::yaml::merge(&mut value, &v);
            origin = p.display().to_string();
        }
        for s in sets {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| ConfigError::BadSet { given: s.clone() })?;
            let parsed = crate::yaml::to_json(v, Path::new("--set"))?;
            let parsed = if parsed == serde_json::json!({}) && !v.trim().starts_with('{') {
                serde_json::Value::String(v.into())
            } else {
                parsed
            };
            let mut overlay = serde_json::Value::Null;
            let mut slot = &mut overlay;
            for part in k.split('.') {
                *slot = serde_json::json!({});
                slot = slot
                    .as_object_mut()
                    .map(|m| m.entry(part.to_string()).or_insert(serde_json::Value::Null))
                    .unwrap_or_else(|| unreachable!());
            }
            *slot = parsed;
            check_keys(&overlay, &format!("--set {s}"))?;
            crate::yaml::merge(&mut value, &overlay);
        }
        serde_json::from_value(value).map_err(|e| ConfigError::Schema {
            origin,
            message: e.to_string(),
        })
    }

    /// The windows (or event counts) to run, as labels for messages.
    pub fn sweep_len(&self) -> usize {
        match self.frame_accumulator {
            Accumulator::Eventcount => self.num_events.len(),
            _ => self.timewindows.len(),
        }
    }
}

const KEYS: &[&str] = &[
    "data_path",
    "results_path",
    "frame_generator",
    "frame_accumulator",
    "timewindows",
    "num_events",
    "ground_truth_tolerance",
    "filter_places_sec",
    "hot_pixel_detect",
    "recall_ks",
    "seed",
    "threads",
    "baselines",
    "datasets",
    "method_timeout_s",
    "offline",
];

fn check_keys(v: &serde_json::Value, origin: &str) -> Result<(), ConfigError> {
    let Some(map) = v.as_object() else {
        return Err(ConfigError::Schema {
            origin: origin.into(),
            message: "the configuration must be a mapping of keys to values".into(),
        });
    };
    for k in map.keys() {
        if !KEYS.contains(&k.as_str()) {
            let nearest = KEYS
                .iter()
                .min_by_key(|c| crate::registry::edit_distance(c, k))
                .copied()
                .unwrap_or("");
            return Err(ConfigError::Schema {
                origin: origin.into(),
                message: format!(
                    "unknown key {k:?} (did you mean {nearest:?}? accepted keys: {})",
                    KEYS.join(", ")
                ),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_files_and_sets() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("config.yaml");
        std::fs::write(&p, "timewindows: [33, 66]\nfilter_places_sec: 1.0\n").unwrap();
        let c = Config::load(
            Some(&p),
            &["seed=5".into(), "baselines.sad.sequence_length=3".into()],
        )
        .unwrap();
        assert_eq!(c.timewindows, vec![33.0, 66.0]);
        assert_eq!(c.seed, 5);
        assert_eq!(c.baselines["sad"]["sequence_length"], 3);
        std::fs::write(&p, "timewindow: [33]\n").unwrap();
        let err = Config::load(Some(&p), &[]).unwrap_err().to_string();
        assert!(err.contains("did you mean \"timewindows\""), "{err}");
        assert!(Config::load(None, &["gps_tolerance=3".into()]).is_err());
    }
}
