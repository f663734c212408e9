//! The runs of a results folder, arranged into groups of identical configurations.
//!
//! A group is everything that must be equal for runs to be averaged: dataset, reference,
//! query, baseline, variant, the complete frame parameters (compared as canonical JSON,
//! not by label) and the scored matrix's name. Only repeats of one configuration share a
//! group; the original's Summary pooled different time windows and repeated runs into one
//! row, which is exactly what this key prevents.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eventlab_results::{RunRecord, SlamMetrics, VprMetrics};

/// One run as read from its directory.
#[derive(Debug, Clone)]
pub struct LoadedRun {
    /// The run directory.
    pub dir: PathBuf,
    /// The run directory relative to the results root, with `/` separators.
    pub rel_dir: String,
    /// Its record.
    pub record: RunRecord,
}

/// Everything but the matrix name: one configuration of the pipeline.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ConfigKey {
    /// Dataset plugin.
    pub dataset: String,
    /// Reference traverse.
    pub reference: String,
    /// Query traverse.
    pub query: String,
    /// Baseline plugin.
    pub baseline: String,
    /// Variant (empty when none).
    pub variant: String,
    /// Sort key of the time window: windows in increasing order, then count-based frames.
    pub window_order: (u8, u64),
    /// Canonical JSON of every frame parameter: the grouping truth.
    pub frame_json: String,
    /// The frames' label, for display.
    pub frame_label: String,
}

impl ConfigKey {
    /// The key of a run.
    pub fn of(record: &RunRecord) -> Self {
        let id = &record.identity;
        let window_order = match id.frames.window_ms() {
            Some(w) if w.is_finite() && w >= 0.0 => (0, w.to_bits()),
            _ => (1, 0),
        };
        Self {
            dataset: id.dataset.clone(),
            reference: id.reference.clone(),
            query: id.query.clone(),
            baseline: id.baseline.clone(),
            variant: id.variant.clone().unwrap_or_default(),
            window_order,
            frame_json: id.frames.canonical_json(),
            frame_label: id.frames.label.clone(),
        }
    }

    /// `baseline` or `baseline-variant`.
    pub fn method(&self) -> String {
        if self.variant.is_empty() {
            self.baseline.clone()
        } else {
            format!("{}-{}", self.baseline, self.variant)
        }
    }

    /// `reference→query` pair label, e.g. `sunset1_sunset2`.
    pub fn pair(&self) -> String {
        format!("{}_{}", self.reference, self.query)
    }
}

/// A configuration plus the name of the scored matrix.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct GroupKey {
    /// The configuration.
    pub config: ConfigKey,
    /// The matrix name (`trajectory` for SLAM metrics; empty for a configuration whose
    /// runs all failed).
    pub matrix: String,
}

/// The metrics of one run for one matrix (or its trajectory).
#[derive(Debug, Clone, Copy)]
pub struct Entry<'a> {
    /// The run.
    pub run: &'a LoadedRun,
    /// Place-recognition metrics, when this entry is a matrix.
    pub vpr: Option<&'a VprMetrics>,
    /// Trajectory metrics, when this entry is a trajectory.
    pub slam: Option<&'a SlamMetrics>,
}

/// The repeats of one configuration and matrix.
#[derive(Debug, Clone)]
pub struct Group<'a> {
    /// What the runs share.
    pub key: GroupKey,
    /// The successful runs' entries, in run-path order.
    pub entries: Vec<Entry<'a>>,
    /// Runs of this configuration that failed.
    pub n_failed: usize,
}

/// The grouped view over all runs.
#[derive(Debug)]
pub struct Model<'a> {
    /// Every run, sorted by directory.
    pub runs: &'a [LoadedRun],
    /// Groups in key order.
    pub groups: Vec<Group<'a>>,
    /// Every K reported by any run, increasing.
    pub ks: Vec<u32>,
    /// Whether any run has trajectory metrics.
    pub has_slam: bool,
}

impl<'a> Model<'a> {
    /// Groups `runs` (which must be sorted by directory for deterministic output).
    pub fn new(runs: &'a [LoadedRun]) -> Self {
        let mut groups: BTreeMap<GroupKey, Vec<Entry<'a>>> = BTreeMap::new();
        let mut failed: BTreeMap<ConfigKey, usize> = BTreeMap::new();
        let mut ks = Vec::new();
        let mut has_slam = false;
        for run in runs {
            let config = ConfigKey::of(&run.record);
            if !run.record.provenance.status.is_ok() {
                *failed.entry(config).or_default() += 1;
                continue;
            }
            for v in &run.record.metrics.vpr {
                ks.extend(v.recall_at_k.iter().map(|r| r.k));
                let key = GroupKey {
                    config: config.clone(),
                    matrix: v.matrix.clone(),
                };
                groups.entry(key).or_default().push(Entry {
                    run,
                    vpr: Some(v),
                    slam: None,
                });
            }
            if let Some(s) = &run.record.metrics.slam {
                has_slam = true;
                let key = GroupKey {
                    config: config.clone(),
                    matrix: "trajectory".into(),
                };
                groups.entry(key).or_default().push(Entry {
                    run,
                    vpr: None,
                    slam: Some(s),
                });
            }
        }
        for config in failed.keys() {
            if !groups.keys().any(|k| &k.config == config) {
                groups.insert(
                    GroupKey {
                        config: config.clone(),
                        matrix: String::new(),
                    },
                    Vec::new(),
                );
            }
        }
        ks.sort_unstable();
        ks.dedup();
        let groups = groups
            .into_iter()
            .map(|(key, entries)| {
                let n_failed = failed.get(&key.config).copied().unwrap_or(0);
                Group {
                    key,
                    entries,
                    n_failed,
                }
            })
            .collect();
        Self {
            runs,
            groups,
            ks,
            has_slam,
        }
    }
}

/// `dir` relative to `root` with `/` separators (the whole path when not below `root`).
pub fn relative(root: &Path, dir: &Path) -> String {
    let rel = dir.strip_prefix(root).unwrap_or(dir);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}
