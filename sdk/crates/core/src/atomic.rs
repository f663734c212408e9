//! Atomic writes: a temporary file in the destination's folder, flushed, then renamed.
//!
//! A killed process leaves the old file or the new one under the final name, never a half
//! file that looks complete. Directories are published the same way: built under a hidden
//! temporary name beside the destination, then renamed into place.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A write that could not be completed; the destination is untouched.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct AtomicWriteError {
    /// The destination.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: std::io::Error,
}

fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `path` atomically with the bytes produced by `fill`.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), AtomicWriteError> {
    let err = |e| AtomicWriteError {
        path: path.to_path_buf(),
        source: e,
    };
    let dir = parent_of(path);
    std::fs::create_dir_all(dir).map_err(err)?;
    let tmp = tempfile::Builder::new()
        .prefix(".eventlab-tmp-")
        .tempfile_in(dir)
        .map_err(err)?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        fill(&mut w).map_err(err)?;
        w.flush().map_err(err)?;
    }
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_with(path, |w| w.write_all(bytes))
}

/// A temporary path beside `dest` (same folder, so the final rename is atomic), for
/// writers such as HDF5 that need a path rather than a stream. Call [`TempPath::persist`]
/// when the file is complete; dropping it removes the temporary file.
pub struct TempPath {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
}

impl TempPath {
    /// Reserves a temporary name beside `dest`, creating the folder if needed.
    pub fn beside(dest: &Path) -> Result<Self, AtomicWriteError> {
        let err = |e| AtomicWriteError {
            path: dest.to_path_buf(),
            source: e,
        };
        let dir = parent_of(dest);
        std::fs::create_dir_all(dir).map_err(err)?;
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = dir.join(format!(
            ".{name}.{}.{}.partial",
            std::process::id(),
            unique_suffix()
        ));
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            done: false,
        })
    }
    /// The temporary path to write to.
    pub fn path(&self) -> &Path {
        &self.tmp
    }
    /// Renames the temporary file (or directory) to the destination.
    pub fn persist(mut self) -> Result<(), AtomicWriteError> {
        let err = |e| AtomicWriteError {
            path: self.dest.clone(),
            source: e,
        };
        if let Ok(f) = std::fs::File::open(&self.tmp) {
            if f.metadata().map(|m| m.is_file()).unwrap_or(false) {
                f.sync_all().map_err(err)?;
            }
        }
        if self.dest.is_dir() && self.tmp.is_dir() {
            // Directories cannot be renamed over a non-empty directory: move the old one aside.
            let old = self.dest.with_extension(format!("old.{}", unique_suffix()));
            std::fs::rename(&self.dest, &old).map_err(err)?;
            std::fs::rename(&self.tmp, &self.dest).map_err(err)?;
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.tmp, &self.dest).map_err(err)?;
        }
        self.done = true;
        Ok(())
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        if !self.done {
            if self.tmp.is_dir() {
                let _ = std::fs::remove_dir_all(&self.tmp);
            } else {
                let _ = std::fs::remove_file(&self.tmp);
            }
        }
    }
}

fn unique_suffix() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    format!("{nanos:x}{n:x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_keeps_old_content() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.txt");
        write_bytes(&p, b"old").unwrap();
        let r = write_with(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("boom"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1);
    }

    #[test]
    fn temp_path_is_removed_unless_persisted() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("x.h5");
        {
            let t = TempPath::beside(&dest).unwrap();
            std::fs::write(t.path(), b"data").unwrap();
        }
        assert!(!dest.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let t = TempPath::beside(&dest).unwrap();
        std::fs::write(t.path(), b"data").unwrap();
        t.persist().unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"data");
    }
}
