//! `eventlab data list <dataset>` and `eventlab data fetch <dataset> <sequence>...`, and the
//! data stage of `eventlab run`, which uses the same fetch.
//!
//! Why one place: a file `data fetch` put under `<data_path>/<dataset>/<sequence>/raw/` must
//! be exactly the file `run` looks for, verified the same way (size and checksums from the
//! dataset's facts), so a fetched sequence is never downloaded twice and an offline run
//! names the very path a file must be copied to.

use std::path::{Path, PathBuf};

use eventlab_plugin_api::client::DatasetInstance;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts,
};
use serde::Serialize;

use crate::config::Config;
use crate::ops::plugins::Resolver;

/// Why listing or fetching failed; every message names the dataset, sequence or file.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The plugin could not be loaded, instantiated or described.
    #[error("dataset {dataset}: {reason}")]
    Plugin {
        /// Dataset name.
        dataset: String,
        /// What went wrong.
        reason: String,
    },
    /// A sequence name the dataset does not have.
    #[error("dataset {dataset} has no sequence {sequence:?} (known: {known})")]
    UnknownSequence {
        /// Dataset name.
        dataset: String,
        /// The name asked for.
        sequence: String,
        /// The names it has, comma-separated.
        known: String,
    },
    /// A file could not be made available.
    #[error("{0}")]
    Fetch(String),
    /// `prepare` failed.
    #[error("dataset {dataset}, sequence {sequence}: {reason}")]
    Prepare {
        /// Dataset name.
        dataset: String,
        /// Sequence.
        sequence: String,
        /// What the plugin said.
        reason: String,
    },
}

/// A dataset plugin, instantiated with the configuration's overrides, and its description.
pub struct OpenedDataset {
    /// The dataset's name.
    pub name: String,
    /// The instance.
    pub instance: DatasetInstance,
    /// The plugin's name, version and API version (for provenance).
    pub meta: crate::plugin::PluginMeta,
    /// What it says about itself.
    pub description: DatasetDescription,
    /// `<data_path>/<dataset>`.
    pub data_root: PathBuf,
}

impl OpenedDataset {
    /// Loads `name` through `resolver` with the parameters `config` gives it.
    pub fn open(resolver: &Resolver, config: &Config, name: &str) -> Result<Self, DataError> {
        let fail = |reason: String| DataError::Plugin {
            dataset: name.to_string(),
            reason,
        };
        let plugin = resolver
            .open_dataset(name)
            .map_err(|e| fail(e.to_string()))?;
        let mut params = crate::yaml::to_json(
            &plugin.default_params_yaml(),
            Path::new(&format!("<defaults of {name}>")),
        )
        .map_err(|e| fail(e.to_string()))?;
        if let Some(o) = config.datasets.get(name) {
            crate::yaml::merge(&mut params, o);
        }
        let instance = plugin
            .client
            .instantiate(&params)
            .map_err(|e| fail(e.to_string()))?;
        let description = instance.describe().map_err(|e| fail(e.to_string()))?;
        Ok(Self {
            name: name.to_string(),
            instance,
            meta: plugin.meta.clone(),
            description,
            data_root: config.data_path.join(name),
        })
    }

    /// The facts of one sequence.
    pub fn sequence(&self, name: &str) -> Result<&SequenceFacts, DataError> {
        self.description
            .sequences
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| DataError::UnknownSequence {
                dataset: self.name.clone(),
                sequence: name.to_string(),
                known: self
                    .description
                    .sequences
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Where a sequence's fetched files go.
    pub fn raw_dir(&self, sequence: &str) -> PathBuf {
        self.data_root.join(sequence).join("raw")
    }

    /// Fetches every file of `sequence` that is not already present.
    pub fn fetch(&self, sequence: &str, offline: bool) -> Result<(), DataError> {
        let facts = self.sequence(sequence)?;
        let raw_dir = self.raw_dir(sequence);
        for f in &facts.files {
            fetch_file(f, &raw_dir.join(&f.filename), offline).map_err(DataError::Fetch)?;
        }
        Ok(())
    }

    /// Converts a fetched sequence into the standard files (the plugin's `prepare`), with
    /// `threads` workers (0: one per core, as for the method).
    pub fn prepare(
        &mut self,
        sequence: &str,
        threads: usize,
    ) -> Result<PreparedSequence, DataError> {
        self.sequence(sequence)?;
        let request = PrepareRequest {
            sequence: sequence.to_string(),
            raw_dir: self.raw_dir(sequence),
            out_dir: self.data_root.join(sequence),
            cache_dir: crate::build::cache_root().join("datasets").join(&self.name),
            threads: worker_threads(threads),
        };
        self.instance
            .prepare(&request)
            .map_err(|e| DataError::Prepare {
                dataset: self.name.clone(),
                sequence: sequence.to_string(),
                reason: e.to_string(),
            })
    }

    /// Every sequence with the local state of its files.
    pub fn listing(&self) -> DatasetListing {
        let sequences = self
            .description
            .sequences
            .iter()
            .map(|s| {
                let raw_dir = self.raw_dir(&s.name);
                let files: Vec<FileStatus> = s
                    .files
                    .iter()
                    .map(|f| FileStatus::of(f, &raw_dir.join(&f.filename)))
                    .collect();
                SequenceListing {
                    name: s.name.clone(),
                    description: s.description.clone(),
                    duration_s: s.duration_s,
                    position_source: s.position_source.clone(),
                    size_bytes: files.iter().map(|f| f.size).sum(),
                    local: if files.iter().all(|f| f.state == FileState::Present) {
                        FileState::Present
                    } else if files.iter().any(|f| f.state != FileState::Missing) {
                        FileState::Partial
                    } else {
                        FileState::Missing
                    },
                    files,
                }
            })
            .collect();
        DatasetListing {
            dataset: self.name.clone(),
            camera: self.description.camera.clone(),
            sensor: self.description.sensor,
            licence: self.description.licence.clone(),
            data_root: self.data_root.clone(),
            sequences,
        }
    }
}

/// Whether a file (or a sequence's files) is here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileState {
    /// Present (with the published size, where one is known).
    Present,
    /// Partly downloaded (`<file>.part`, resumable) or of the wrong size.
    Partial,
    /// Not here.
    Missing,
}

impl FileState {
    /// A word for tables.
    pub fn word(self) -> &'static str {
        match self {
            Self::Present => "present",
            Self::Partial => "partial",
            Self::Missing => "missing",
        }
    }
}

/// One file of a sequence.
#[derive(Debug, Clone, Serialize)]
pub struct FileStatus {
    /// File name under the raw folder.
    pub filename: String,
    /// Its role (`events`, `positions`, ...).
    pub role: String,
    /// Where it comes from.
    pub url: String,
    /// Published size, if known.
    pub size: Option<u64>,
    /// Bytes here (the file, or its `.part`).
    pub local_bytes: Option<u64>,
    /// Local state.
    pub state: FileState,
    /// Where it is, or must be put by hand.
    pub path: PathBuf,
}

impl FileStatus {
    fn of(f: &RemoteFile, local: &Path) -> Self {
        let len = |p: &Path| std::fs::metadata(p).ok().map(|m| m.len());
        let mut part = local.as_os_str().to_owned();
        part.push(".part");
        let (local_bytes, state) = match (len(local), len(Path::new(&part))) {
            (Some(n), _) if f.size.is_none_or(|s| s == n) => (Some(n), FileState::Present),
            (Some(n), _) => (Some(n), FileState::Partial),
            (None, Some(n)) => (Some(n), FileState::Partial),
            (None, None) => (None, FileState::Missing),
        };
        Self {
            filename: f.filename.clone(),
            role: f.role.clone(),
            url: f.url.clone(),
            size: f.size,
            local_bytes,
            state,
            path: local.to_path_buf(),
        }
    }
}

/// One sequence in `data list`.
#[derive(Debug, Clone, Serialize)]
pub struct SequenceListing {
    /// Name.
    pub name: String,
    /// One line.
    pub description: String,
    /// Duration, if known.
    pub duration_s: Option<f64>,
    /// The position track's kind.
    pub position_source: String,
    /// Sum of the published sizes (`None` if any is unknown).
    pub size_bytes: Option<u64>,
    /// All files present, some, or none (generated datasets have no files: present).
    pub local: FileState,
    /// Its files.
    pub files: Vec<FileStatus>,
}

/// What `data list` prints.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetListing {
    /// Dataset name.
    pub dataset: String,
    /// Camera model.
    pub camera: String,
    /// Sensor width and height.
    pub sensor: [u16; 2],
    /// Licence.
    pub licence: String,
    /// `<data_path>/<dataset>`.
    pub data_root: PathBuf,
    /// Every sequence.
    pub sequences: Vec<SequenceListing>,
}

/// Makes one dataset file available: present and verified, or downloaded (resumable,
/// checksummed, atomic). Offline, a missing file names its URL and where to put it by hand.
pub fn fetch_file(f: &RemoteFile, local: &Path, offline: bool) -> Result<(), String> {
    if offline && !local.is_file() {
        return Err(format!(
            "{} is not available locally and downloads are off (offline): fetch {} and place it at {}",
            f.filename,
            f.url,
            local.display()
        ));
    }
    download(f, local)
}

#[cfg(feature = "download")]
fn download(f: &RemoteFile, local: &Path) -> Result<(), String> {
    let spec = eventlab_download::FileSpec {
        url: f.url.clone(),
        size: f.size,
        sha256: f.sha256.clone(),
        md5: f.md5.clone(),
    };
    eventlab_download::fetch(&spec, local, &eventlab_download::FetchOptions::default())
        .map(|_| ())
        .map_err(|e| {
            format!(
                "{e} (or fetch {} by hand and place it at {})",
                f.url,
                local.display()
            )
        })
}

#[cfg(not(feature = "download"))]
fn download(f: &RemoteFile, local: &Path) -> Result<(), String> {
    if local.is_file() {
        return Ok(());
    }
    Err(format!(
        "{} is not available locally and this eventlab was built without downloads: fetch {} and place it at {}, or rebuild with `cargo build --release -p eventlab-host` (default features)",
        f.filename,
        f.url,
        local.display()
    ))
}

/// The configuration's `threads` (0 = every core) as a worker count.
pub fn worker_threads(threads: usize) -> usize {
    if threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        threads
    }
}
