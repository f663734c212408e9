//! Finding every run directory under a results root.
//!
//! A run directory is any folder holding a `record.json`. Hidden folders are skipped: they
//! are staging directories of writers that are still running or were killed
//! (`.<key>.partial-*`), or replaced runs awaiting deletion. One unreadable record never
//! hides the others: it is reported beside the readable runs, and the caller decides.

use std::path::{Path, PathBuf};

use crate::error::ResultsError;
use crate::publish::find_aside;
use crate::record::{RunRecord, RECORD_FILE};

/// How deep below the root run directories are searched (the default layout uses 5 levels).
const MAX_DEPTH: usize = 8;

/// Everything found under a results root.
#[derive(Debug, Default)]
pub struct RunListing {
    /// Readable runs, sorted by path.
    pub runs: Vec<(PathBuf, RunRecord)>,
    /// Folders with a `record.json` that could not be read, or folders that could not be
    /// listed, with the reason.
    pub unreadable: Vec<(PathBuf, ResultsError)>,
    /// Hidden staging folders left by writers that are running or were killed.
    pub partial_dirs: Vec<PathBuf>,
}

/// Lists every run under `root`, sorted by path.
///
/// # Errors
/// Only when `root` itself cannot be read; problems below it are reported in
/// [`RunListing::unreadable`].
pub fn list_runs(root: &Path) -> Result<RunListing, ResultsError> {
    let mut listing = RunListing::default();
    let entries = sorted_subdirs(root)
        .map_err(|e| ResultsError::io("cannot list results folder", root, e))?;
    for dir in entries {
        walk(&dir, 1, &mut listing);
    }
    listing.runs.sort_by(|a, b| a.0.cmp(&b.0));
    listing.unreadable.sort_by(|a, b| a.0.cmp(&b.0));
    listing.partial_dirs.sort();
    Ok(listing)
}

fn walk(dir: &Path, depth: usize, out: &mut RunListing) {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if let Some(hidden) = name.strip_prefix('.') {
        if hidden.contains(".partial-") {
            out.partial_dirs.push(dir.to_path_buf());
        } else if let Some((final_name, _)) = hidden.split_once(".old-") {
            // A replaced run whose writer was killed before its successor was moved in:
            // it is the current state while the final name is missing.
            let dest = dir.with_file_name(final_name);
            if !dest.exists() && find_aside(&dest).as_deref() == Some(dir) {
                read_run(dir, out);
            }
        }
        return;
    }
    if dir.join(RECORD_FILE).is_file() {
        read_run(dir, out);
        return;
    }
    if depth >= MAX_DEPTH {
        return;
    }
    match sorted_subdirs(dir) {
        Ok(children) => {
            for child in children {
                walk(&child, depth + 1, out);
            }
        }
        Err(e) => out
            .unreadable
            .push((dir.to_path_buf(), ResultsError::io("cannot list", dir, e))),
    }
}

fn read_run(dir: &Path, out: &mut RunListing) {
    match RunRecord::read(&dir.join(RECORD_FILE)) {
        Ok(r) => out.runs.push((dir.to_path_buf(), r)),
        Err(e) => out.unreadable.push((dir.to_path_buf(), e)),
    }
}

fn sorted_subdirs(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut v = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        if path.is_dir() {
            v.push(path);
        }
    }
    v.sort();
    Ok(v)
}

/// Deletes the partial directories of `listing` last modified at least `min_age` ago (a
/// writer still running touches its staging directory as it adds files; pick an age longer
/// than any run's write phase). Returns how many were removed.
pub fn remove_stale_partials(
    listing: &RunListing,
    min_age: std::time::Duration,
) -> Result<usize, ResultsError> {
    let now = std::time::SystemTime::now();
    let mut removed = 0;
    for dir in &listing.partial_dirs {
        let modified = std::fs::metadata(dir).and_then(|m| m.modified());
        let Ok(modified) = modified else { continue };
        if now.duration_since(modified).unwrap_or_default() >= min_age {
            std::fs::remove_dir_all(dir).map_err(|e| ResultsError::io("cannot remove", dir, e))?;
            removed += 1;
        }
    }
    Ok(removed)
}
