//! Completion markers: when a run counts as complete, which is what resume trusts.
//!
//! Decision: a run is complete when `done/<run key>.json` exists in a batch folder under
//! the results root (any batch, so editing the batch file does not redo finished runs), says
//! exit code 0 for that key, and every run directory the child reported (the `--json` record
//! lines in its log, copied into the marker by the local executor) still holds a
//! `record.json` with the same host run key. The marker is written atomically only after the
//! child exited successfully, and the host writes `record.json` last and atomically, so a
//! kill at any moment leaves the run either complete or redone. Matching records alone would
//! not do: the host's record does not carry the batch's variant or the base config.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::BatchError;
use crate::layout;

/// A run directory the child reported.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordRef {
    /// The run directory, relative to the results root.
    pub dir: PathBuf,
    /// The host's run key in its `record.json`.
    pub host_run_key: String,
}

/// `done/<run key>.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoneMarker {
    /// The batch run key.
    pub run_key: String,
    /// The child's exit code (always 0 in a marker that counts).
    pub exit_code: i32,
    /// When it finished (UTC, RFC 3339).
    pub finished_utc: String,
    /// `local` or `slurm`.
    pub executor: String,
    /// Run directories written; `None` (Slurm tasks) means: read them from the log.
    #[serde(default)]
    pub records: Option<Vec<RecordRef>>,
}

/// Writes `marker` atomically into `batch_dir`.
pub fn write_marker(batch_dir: &Path, marker: &DoneMarker) -> Result<(), BatchError> {
    let path = layout::marker_path(batch_dir, &marker.run_key);
    let text = serde_json::to_string_pretty(marker).unwrap_or_default();
    eventlab_core::atomic::write_bytes(&path, text.as_bytes())?;
    Ok(())
}

/// Removes the marker of `run_key` from `batch_dir` (before a run is redone).
pub fn remove_marker(batch_dir: &Path, run_key: &str) -> Result<(), BatchError> {
    let path = layout::marker_path(batch_dir, run_key);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(BatchError::io("cannot remove", path, e))
        }
        _ => Ok(()),
    }
}

/// The run directories reported in a child's output (`eventlab run --json` prints one
/// record per line; other lines are ignored).
pub fn records_in_output(text: &str) -> Vec<RecordRef> {
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if !line.starts_with('{') {
            continue;
        }
        let Ok(record) = eventlab_results::RunRecord::from_json(line, Path::new("<child output>"))
        else {
            continue;
        };
        let id = record.identity;
        if let Ok(dir) = eventlab_results::relative_run_dir(&id) {
            out.push(RecordRef {
                dir,
                host_run_key: id.run_key,
            });
        }
    }
    out
}

/// The marker of `run_key` under `results_root` if the run is complete (see the module
/// documentation), with the batch folder holding it.
pub fn completed(results_root: &Path, run_key: &str) -> Option<(PathBuf, DoneMarker)> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(layout::batches_dir(results_root))
        .ok()?
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    dirs.into_iter().find_map(|batch_dir| {
        let marker = read_marker(&batch_dir, run_key)?;
        let records = match &marker.records {
            Some(r) => r.clone(),
            None => std::fs::read_to_string(layout::log_path(&batch_dir, run_key))
                .map(|t| records_in_output(&t))
                .unwrap_or_default(),
        };
        records
            .iter()
            .all(|r| record_present(results_root, r))
            .then_some((batch_dir, marker))
    })
}

fn read_marker(batch_dir: &Path, run_key: &str) -> Option<DoneMarker> {
    let text = std::fs::read_to_string(layout::marker_path(batch_dir, run_key)).ok()?;
    let m: DoneMarker = serde_json::from_str(&text).ok()?;
    (m.run_key == run_key && m.exit_code == 0).then_some(m)
}

fn record_present(results_root: &Path, r: &RecordRef) -> bool {
    let path = results_root
        .join(&r.dir)
        .join(eventlab_results::RECORD_FILE);
    eventlab_results::RunRecord::read(&path).is_ok_and(|rec| rec.identity.run_key == r.host_run_key)
}
