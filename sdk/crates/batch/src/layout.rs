//! Where a batch keeps its state under the results root.
//!
//! `<root>/batch/<batch key>/` holds `plan.json`, `summary.json`, `lock`, `logs/<run key>.log`,
//! `done/<run key>.json` (a run's completion marker) and `slurm/` (array script, job ids,
//! Slurm's own output). Run directories themselves are the host's, under `<root>/<dataset>/...`.

use std::path::{Path, PathBuf};

/// `<root>/batch`.
pub fn batches_dir(results_root: &Path) -> PathBuf {
    results_root.join("batch")
}

/// `<root>/batch/<batch key>`.
pub fn batch_dir(results_root: &Path, batch_key: &str) -> PathBuf {
    batches_dir(results_root).join(batch_key)
}

/// The log of one run: `<batch dir>/logs/<run key>.log`.
pub fn log_path(batch_dir: &Path, run_key: &str) -> PathBuf {
    batch_dir.join("logs").join(format!("{run_key}.log"))
}

/// The completion marker of one run: `<batch dir>/done/<run key>.json`.
pub fn marker_path(batch_dir: &Path, run_key: &str) -> PathBuf {
    batch_dir.join("done").join(format!("{run_key}.json"))
}
