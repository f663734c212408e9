//! One self-contained directory per run, written atomically.
//!
//! Everything (matrix, ground truth, plots, `record.json`) is written into a hidden staging
//! directory beside the final one (`.<run key>.partial-*`), each file synced, then the
//! staging directory is renamed into place in one step (see `publish`). A writer killed at
//! any moment leaves the previous run directory (or none) or the complete new one, never a
//! half directory under the final name; `list_runs` skips the hidden leftovers.
//! `record.json` is written last, so a directory without it was never published.

use serde::Serialize;
use std::path::{Path, PathBuf};

use eventlab_core::cache_key::{sha256_file, sha256_hex};
use eventlab_core::matrix::{MatrixSidecar, ORIENTATION};
use eventlab_core::npy::{self, NpyElement};
use eventlab_core::ScoreMatrix;

use crate::error::ResultsError;
use crate::layout::{check_file_name, run_dir_path};
use crate::publish::{publish_dir, recover_aside, sync_dir};
use crate::record::{Artifact, RunIdentity, RunRecord, RECORD_FILE, SCHEMA_VERSION};

/// A run directory being written. Dropping it without [`RunDir::commit`] deletes the
/// staging directory and leaves the results root as it was.
#[derive(Debug)]
pub struct RunDir {
    identity: RunIdentity,
    final_path: PathBuf,
    staging: PathBuf,
    artifacts: Vec<Artifact>,
    dirs: Vec<PathBuf>,
    committed: bool,
}

/// A published run directory.
#[derive(Debug, Clone, PartialEq)]
pub struct CommittedRun {
    /// The run directory's final path.
    pub path: PathBuf,
    /// The record as written (with its artifact list).
    pub record: RunRecord,
}

/// The sidecar written beside a ground-truth `.npy`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct GroundTruthSidecar {
    /// Always `"ref_x_query"`.
    pub orientation: String,
    /// Place ids of the rows (reference places).
    pub ref_place_ids: Vec<u32>,
    /// Place ids of the columns (query places).
    pub query_place_ids: Vec<u32>,
    /// How the ground truth was made (tolerance, position source, exclusions), as given by
    /// the ground-truth builder.
    #[serde(default)]
    pub params: serde_json::Value,
}

impl RunDir {
    /// Starts writing the run directory of `identity` under `root` (layout in
    /// [`crate::layout`]). Nothing is visible under the final name until
    /// [`RunDir::commit`].
    pub fn create(root: &Path, identity: &RunIdentity) -> Result<Self, ResultsError> {
        let final_path = run_dir_path(root, identity)?;
        let parent = final_path.parent().unwrap_or(root).to_path_buf();
        std::fs::create_dir_all(&parent)
            .map_err(|e| ResultsError::io("cannot create", &parent, e))?;
        recover_aside(&final_path)?;
        let staging = loop {
            let candidate =
                parent.join(format!(".{}.partial-{}", identity.run_key, unique_suffix()));
            match std::fs::create_dir(&candidate) {
                Ok(()) => break candidate,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(ResultsError::io("cannot create", &candidate, e)),
            }
        };
        Ok(Self {
            identity: identity.clone(),
            final_path,
            dirs: vec![staging.clone()],
            staging,
            artifacts: Vec::new(),
            committed: false,
        })
    }

    /// The path the run directory will have once committed.
    pub fn final_path(&self) -> &Path {
        &self.final_path
    }

    /// The staging directory, for writers that need a path; register what you write there
    /// with [`RunDir::register_file`].
    pub fn staging_path(&self) -> &Path {
        &self.staging
    }

    /// Files added so far.
    pub fn artifacts(&self) -> &[Artifact] {
        &self.artifacts
    }

    fn target(&mut self, name: &str) -> Result<PathBuf, ResultsError> {
        check_file_name(name)?;
        if self.artifacts.iter().any(|a| a.name == name) {
            return Err(ResultsError::DuplicateFile {
                dir: self.staging.clone(),
                name: name.into(),
            });
        }
        let path = self.staging.join(name);
        if let Some(parent) = path.parent() {
            if !self.dirs.iter().any(|d| d == parent) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| ResultsError::io("cannot create", parent, e))?;
                let mut p = parent.to_path_buf();
                while p != self.staging && !self.dirs.contains(&p) {
                    self.dirs.push(p.clone());
                    if !p.pop() {
                        break;
                    }
                }
            }
        }
        Ok(path)
    }

    /// Adds a file with `bytes` as `name` (a relative path such as `plots/pr.png`).
    pub fn add_bytes(&mut self, name: &str, bytes: &[u8]) -> Result<PathBuf, ResultsError> {
        let path = self.target(name)?;
        write_synced(&path, bytes)?;
        self.artifacts.push(Artifact {
            name: name.into(),
            bytes: bytes.len() as u64,
            sha256: sha256_hex(bytes),
        });
        Ok(path)
    }

    /// Adds `value` as pretty JSON.
    pub fn add_json<T: Serialize>(
        &mut self,
        name: &str,
        value: &T,
    ) -> Result<PathBuf, ResultsError> {
        let text = serde_json::to_string_pretty(value).map_err(|e| ResultsError::Record {
            path: self.staging.join(name),
            reason: format!("cannot serialise: {e}"),
        })?;
        self.add_bytes(name, text.as_bytes())
    }

    /// Adds an `.npy` array.
    ///
    /// # Errors
    /// [`ResultsError::InvalidName`] when `shape` does not match `data.len()`.
    pub fn add_npy<T: NpyElement>(
        &mut self,
        name: &str,
        shape: &[usize],
        data: &[T],
    ) -> Result<PathBuf, ResultsError> {
        if shape.iter().product::<usize>() != data.len() {
            return Err(ResultsError::InvalidName {
                what: "array shape",
                value: format!("{shape:?} for {} elements ({name})", data.len()),
                reason: "the shape does not match the data length",
            });
        }
        self.add_bytes(name, &npy::encode(shape, data))
    }

    /// Adds a score matrix as `<stem>.npy` with its standard sidecar `<stem>.json`.
    /// Returns the two file names.
    pub fn add_matrix(
        &mut self,
        stem: &str,
        matrix: &ScoreMatrix,
    ) -> Result<(String, String), ResultsError> {
        let npy_name = format!("{stem}.npy");
        let json_name = format!("{stem}.json");
        if matrix.ref_place_ids.len() != matrix.n_ref
            || matrix.query_place_ids.len() != matrix.n_query
        {
            return Err(ResultsError::InvalidName {
                what: "matrix",
                value: stem.into(),
                reason: "its place id lists do not match its shape",
            });
        }
        self.add_npy(&npy_name, &[matrix.n_ref, matrix.n_query], &matrix.data)?;
        let sidecar = MatrixSidecar {
            orientation: ORIENTATION.into(),
            kind: matrix.kind,
            ref_place_ids: matrix.ref_place_ids.clone(),
            query_place_ids: matrix.query_place_ids.clone(),
            name: matrix.name.clone(),
        };
        self.add_json(&json_name, &sidecar)?;
        Ok((npy_name, json_name))
    }

    /// Adds a boolean ground truth [n_ref, n_query] as `<stem>.npy` with its sidecar
    /// `<stem>.json`. Returns the two file names.
    pub fn add_ground_truth(
        &mut self,
        stem: &str,
        truth: &[bool],
        sidecar: &GroundTruthSidecar,
    ) -> Result<(String, String), ResultsError> {
        let shape = [sidecar.ref_place_ids.len(), sidecar.query_place_ids.len()];
        let npy_name = format!("{stem}.npy");
        let json_name = format!("{stem}.json");
        self.add_npy(&npy_name, &shape, truth)?;
        self.add_json(&json_name, sidecar)?;
        Ok((npy_name, json_name))
    }

    /// Copies the file `src` into the run directory as `name`.
    pub fn copy_file(&mut self, name: &str, src: &Path) -> Result<PathBuf, ResultsError> {
        let path = self.target(name)?;
        std::fs::copy(src, &path).map_err(|e| ResultsError::io("cannot copy", src, e))?;
        self.register_written(name, path)
    }

    /// Registers a file that was written directly into [`RunDir::staging_path`] (for
    /// example by a plotting library that wants a path): syncs and checksums it.
    pub fn register_file(&mut self, name: &str) -> Result<PathBuf, ResultsError> {
        let path = self.target(name)?;
        if !path.is_file() {
            return Err(ResultsError::io(
                "cannot register",
                &path,
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such file in the staging directory",
                ),
            ));
        }
        self.register_written(name, path)
    }

    fn register_written(&mut self, name: &str, path: PathBuf) -> Result<PathBuf, ResultsError> {
        let f =
            std::fs::File::open(&path).map_err(|e| ResultsError::io("cannot open", &path, e))?;
        f.sync_all()
            .map_err(|e| ResultsError::io("cannot sync", &path, e))?;
        let bytes = f
            .metadata()
            .map_err(|e| ResultsError::io("cannot stat", &path, e))?
            .len();
        let sha256 = sha256_file(&path).map_err(|e| ResultsError::io("cannot read", &path, e))?;
        self.artifacts.push(Artifact {
            name: name.into(),
            bytes,
            sha256,
        });
        Ok(path)
    }

    /// Writes `record.json` (with the artifact list filled in) and publishes the directory.
    ///
    /// # Errors
    /// [`ResultsError::IdentityMismatch`] when the record describes another run than the
    /// one the directory was created for; I/O errors. On error nothing is published.
    pub fn commit(mut self, mut record: RunRecord) -> Result<CommittedRun, ResultsError> {
        if let Some(field) = first_difference(&self.identity, &record.identity) {
            return Err(ResultsError::IdentityMismatch {
                dir_key: self.identity.run_key.clone(),
                record_key: record.identity.run_key.clone(),
                field,
            });
        }
        record.schema_version = SCHEMA_VERSION;
        let mut artifacts = self.artifacts.clone();
        artifacts.sort_by(|a, b| a.name.cmp(&b.name));
        record.artifacts = artifacts;
        write_synced(&self.staging.join(RECORD_FILE), record.to_json().as_bytes())?;
        // Deepest folders first, so each folder's entries are durable before its parent's.
        let mut dirs = self.dirs.clone();
        dirs.sort_by_key(|d| std::cmp::Reverse(d.components().count()));
        for d in &dirs {
            sync_dir(d)?;
        }
        publish_dir(&self.staging, &self.final_path)?;
        self.committed = true;
        Ok(CommittedRun {
            path: self.final_path.clone(),
            record,
        })
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

fn first_difference(a: &RunIdentity, b: &RunIdentity) -> Option<&'static str> {
    if a.run_key != b.run_key {
        Some("run_key")
    } else if a.baseline != b.baseline {
        Some("baseline")
    } else if a.variant != b.variant {
        Some("variant")
    } else if a.dataset != b.dataset {
        Some("dataset")
    } else if a.reference != b.reference {
        Some("reference")
    } else if a.query != b.query {
        Some("query")
    } else if a.frames != b.frames {
        Some("frames")
    } else if a.repeat != b.repeat {
        Some("repeat")
    } else {
        None
    }
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), ResultsError> {
    use std::io::Write;
    let mut f =
        std::fs::File::create(path).map_err(|e| ResultsError::io("cannot create", path, e))?;
    f.write_all(bytes)
        .map_err(|e| ResultsError::io("cannot write", path, e))?;
    f.sync_all()
        .map_err(|e| ResultsError::io("cannot sync", path, e))?;
    Ok(())
}

/// A name suffix unique within this machine and sortable by creation time:
/// seconds and nanoseconds since the epoch (fixed-width hex), process id, counter.
pub(crate) fn unique_suffix() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    format!(
        "{:012x}{:08x}-{}-{n}",
        d.as_secs(),
        d.subsec_nanos(),
        std::process::id()
    )
}
