//! Publishing a finished staging directory under its final name, atomically.
//!
//! A new run directory is a plain `rename`. Replacing an existing one (a failed run that is
//! re-run, a forced re-run) cannot be a plain rename: POSIX refuses to rename over a
//! non-empty directory. On Linux, `renameat2(RENAME_EXCHANGE)` swaps the two names in one
//! step, so the final name always holds a complete directory; the old content ends up under
//! the hidden staging name and is deleted. Elsewhere (or on a file system without exchange
//! support) the old directory is first renamed aside to `.<name>.old-*`; a writer killed
//! between the two renames leaves that hidden copy, which [`recover_aside`] (called by
//! `RunDir::create`) and `list_runs` treat as the current state, so readers still see the
//! old run.
//!
//! The report crate publishes its output folder with the same [`publish_dir`].

use std::path::{Path, PathBuf};

use crate::error::ResultsError;

/// Forces a directory's entries to disk (needed after creating or renaming entries in it).
pub fn sync_dir(dir: &Path) -> Result<(), ResultsError> {
    #[cfg(unix)]
    {
        let f = std::fs::File::open(dir).map_err(|e| ResultsError::io("cannot open", dir, e))?;
        f.sync_all()
            .map_err(|e| ResultsError::io("cannot sync", dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Swaps two existing paths atomically; `Ok(false)` when the platform or file system cannot.
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
            Ok(()) => Ok(true),
            Err(e)
                if e == rustix::io::Errno::INVAL
                    || e == rustix::io::Errno::NOSYS
                    || e == rustix::io::Errno::OPNOTSUPP =>
            {
                Ok(false)
            }
            Err(e) => Err(e.into()),
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (a, b);
        Ok(false)
    }
}

/// The hidden name a replaced directory is moved to on platforms without exchange.
fn aside_name(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dest.with_file_name(format!(".{name}.old-{}", crate::run_dir::unique_suffix()))
}

/// Moves the complete directory `staged` to `dest`, replacing any directory there, such that
/// `dest` holds the old or the new content at every moment (or, on the fallback path, the old
/// content sits under a hidden `.old-` name that is recovered).
pub fn publish_dir(staged: &Path, dest: &Path) -> Result<(), ResultsError> {
    let parent = dest.parent().unwrap_or(Path::new("."));
    if !dest.exists() {
        match std::fs::rename(staged, dest) {
            Ok(()) => return sync_dir(parent),
            // Another writer published the same run meanwhile: replace it below.
            Err(_) if dest.exists() => {}
            Err(e) => return Err(ResultsError::io("cannot move into place", dest, e)),
        }
    }
    let swapped =
        exchange(staged, dest).map_err(|e| ResultsError::io("cannot replace", dest, e))?;
    if swapped {
        sync_dir(parent)?;
        // `staged` now holds the old run; a failure to delete it leaves a hidden partial
        // folder that listing ignores.
        let _ = std::fs::remove_dir_all(staged);
        return Ok(());
    }
    let aside = aside_name(dest);
    std::fs::rename(dest, &aside)
        .map_err(|e| ResultsError::io("cannot move the old run aside", dest, e))?;
    std::fs::rename(staged, dest)
        .map_err(|e| ResultsError::io("cannot move into place", dest, e))?;
    sync_dir(parent)?;
    let _ = std::fs::remove_dir_all(&aside);
    Ok(())
}

/// If `dest` is missing but a hidden `.old-` copy of it exists (a writer was killed between
/// the two renames of the fallback path), moves the newest such copy back.
pub fn recover_aside(dest: &Path) -> Result<(), ResultsError> {
    if dest.exists() {
        return Ok(());
    }
    if let Some(old) = find_aside(dest) {
        std::fs::rename(&old, dest).map_err(|e| ResultsError::io("cannot restore", &old, e))?;
        sync_dir(dest.parent().unwrap_or(Path::new(".")))?;
    }
    Ok(())
}

/// The hidden `.old-` copy of `dest` that stands for it while `dest` is missing.
pub(crate) fn find_aside(dest: &Path) -> Option<PathBuf> {
    let parent = dest.parent()?;
    let name = dest.file_name()?.to_string_lossy().into_owned();
    let prefix = format!(".{name}.old-");
    let mut found: Vec<PathBuf> = std::fs::read_dir(parent)
        .ok()?
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .filter(|p| p.join(crate::record::RECORD_FILE).is_file())
        .collect();
    found.sort();
    found.pop()
}
