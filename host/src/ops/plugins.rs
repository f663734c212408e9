//! Plugin resolution: registry entry → up-to-date library → loaded plugin.

use std::path::PathBuf;

use crate::build::{self, BuildError, BuildLayout, LibraryState};
use crate::plugin::{self, LoadError, LoadedBaseline, LoadedDataset, PluginMeta};
use crate::registry::{Entry, Kind, Registry, RegistryError, Source};

/// Errors opening a plugin.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// Registry lookup.
    #[error(transparent)]
    Registry(Box<RegistryError>),
    /// Build.
    #[error(transparent)]
    Build(Box<BuildError>),
    /// Load.
    #[error(transparent)]
    Load(Box<LoadError>),
    /// Missing and building is disabled.
    #[error("plugin {name}'s library {path} is {state}, and building on demand is disabled (EVENTLAB_NO_BUILD); build it with `{fix}`")]
    NotBuilt {
        /// Plugin.
        name: String,
        /// Library.
        path: PathBuf,
        /// `missing` or `stale`.
        state: &'static str,
        /// Build command.
        fix: String,
    },
}

impl From<RegistryError> for OpenError {
    fn from(e: RegistryError) -> Self {
        Self::Registry(Box::new(e))
    }
}
impl From<BuildError> for OpenError {
    fn from(e: BuildError) -> Self {
        Self::Build(Box::new(e))
    }
}
impl From<LoadError> for OpenError {
    fn from(e: LoadError) -> Self {
        Self::Load(Box::new(e))
    }
}

/// How plugins are located and built.
#[derive(Debug, Clone)]
pub struct Resolver {
    /// The registry.
    pub registry: Registry,
    /// Where libraries live.
    pub layout: BuildLayout,
    /// Build missing or stale in-tree libraries on demand.
    pub build_on_demand: bool,
}

/// The status shown by `eventlab plugins list`.
#[derive(Debug, Clone, serde::Serialize)]
#[serde(tag = "status", rename_all = "lowercase")]
pub enum Status {
    /// Built, up to date and loadable.
    Built,
    /// Not built.
    Missing,
    /// Built but older than its sources.
    Stale {
        /// A newer source file.
        newer_source: PathBuf,
    },
    /// Built but refused by the loader.
    Incompatible {
        /// The loader's sentence.
        reason: String,
    },
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Built => f.write_str("built"),
            Status::Missing => f.write_str("missing"),
            Status::Stale { .. } => f.write_str("stale"),
            Status::Incompatible { .. } => f.write_str("incompatible"),
        }
    }
}

/// One row of `plugins list`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PluginRow {
    /// Registry name.
    pub name: String,
    /// Kind.
    pub kind: Kind,
    /// Source description.
    pub source: String,
    /// Library path.
    pub library: PathBuf,
    /// What the library says, when it loaded.
    pub meta: Option<PluginMeta>,
    /// Status.
    #[serde(flatten)]
    pub status: Status,
}

impl Resolver {
    /// The resolver for the checkout containing `start` (or `$EVENTLAB_ROOT`).
    pub fn discover(start: &std::path::Path) -> Result<Self, RegistryError> {
        let registry = Registry::discover(start)?;
        let layout = BuildLayout::from_env(&registry.root);
        let build_on_demand =
            std::env::var_os("EVENTLAB_NO_BUILD").is_none_or(|v| v.is_empty() || v == "0");
        Ok(Self {
            registry,
            layout,
            build_on_demand,
        })
    }

    /// The rebuild command for an entry, as shown in messages.
    pub fn fix_command(&self, entry: &Entry) -> String {
        match &entry.source {
            Source::Path(_) => self
                .layout
                .build_command(entry, &self.registry.root)
                .join(" "),
            Source::Git { .. } => format!("eventlab plugins build {}", entry.name),
        }
    }

    /// Library path and state of an entry.
    pub fn state(&self, entry: &Entry) -> (PathBuf, LibraryState) {
        let lib = self.layout.library_path(entry);
        let state = match &entry.source {
            Source::Path(dir) => build::library_state(&lib, dir, &self.registry.root),
            Source::Git { .. } => {
                if lib.exists() {
                    LibraryState::Fresh
                } else {
                    LibraryState::Missing
                }
            }
        };
        (lib, state)
    }

    /// Builds an entry now.
    pub fn build(&self, entry: &Entry) -> Result<PathBuf, BuildError> {
        match &entry.source {
            Source::Path(_) => build::build_in_tree(entry, &self.layout, &self.registry.root),
            Source::Git { .. } => build::build_git(entry, &self.layout),
        }
    }

    /// The library of an entry, built first if missing or stale (and allowed).
    pub fn ensure_built(&self, entry: &Entry) -> Result<PathBuf, OpenError> {
        let (lib, state) = self.state(entry);
        let why = match state {
            LibraryState::Fresh => return Ok(lib),
            LibraryState::Missing => "missing",
            LibraryState::Stale { .. } => "stale",
        };
        if !self.build_on_demand {
            if why == "stale" && lib.exists() {
                tracing::warn!("plugin {}'s library {} is older than its sources; using it anyway (EVENTLAB_NO_BUILD)", entry.name, lib.display());
                return Ok(lib);
            }
            return Err(OpenError::NotBuilt {
                name: entry.name.clone(),
                path: lib,
                state: why,
                fix: self.fix_command(entry),
            });
        }
        tracing::info!("plugin {}'s library is {why}; building it", entry.name);
        Ok(self.build(entry)?)
    }

    /// Opens a baseline by name.
    pub fn open_baseline(&self, name: &str) -> Result<LoadedBaseline, OpenError> {
        let entry = self.registry.find(Kind::Baseline, name)?;
        let lib = self.ensure_built(entry)?;
        Ok(plugin::load_baseline(name, &lib, &self.fix_command(entry))?)
    }

    /// Opens a dataset by name.
    pub fn open_dataset(&self, name: &str) -> Result<LoadedDataset, OpenError> {
        let entry = self.registry.find(Kind::Dataset, name)?;
        let lib = self.ensure_built(entry)?;
        Ok(plugin::load_dataset(name, &lib, &self.fix_command(entry))?)
    }

    /// Loads an entry's existing library (no building) to report its status.
    pub fn row(&self, entry: &Entry) -> PluginRow {
        let (lib, state) = self.state(entry);
        let fix = self.fix_command(entry);
        let (meta, status) = match state {
            LibraryState::Missing => (None, Status::Missing),
            LibraryState::Stale { newer_source } => (
                load_meta(entry, &lib, &fix).ok(),
                Status::Stale { newer_source },
            ),
            LibraryState::Fresh => match load_meta(entry, &lib, &fix) {
                Ok(m) => (Some(m), Status::Built),
                Err(e) => (
                    None,
                    Status::Incompatible {
                        reason: e.to_string(),
                    },
                ),
            },
        };
        PluginRow {
            name: entry.name.clone(),
            kind: entry.kind,
            source: entry.source.to_string(),
            library: lib,
            meta,
            status,
        }
    }
}

/// Parameter overrides a plugin ships for the conformance suite
/// (`<plugin folder>/tests/conformance_params.yaml`, for plugins whose defaults cannot run on
/// the suite's small fixture); `{}` when absent.
pub fn conformance_overrides(
    entry: &Entry,
    layout: &BuildLayout,
) -> Result<serde_json::Value, crate::yaml::YamlError> {
    let dir = match &entry.source {
        Source::Path(p) => p.clone(),
        Source::Git { .. } => layout.git_checkout(entry),
    };
    let file = dir.join("tests").join("conformance_params.yaml");
    match std::fs::read_to_string(&file) {
        Ok(text) => crate::yaml::to_json(&text, &file),
        Err(_) => Ok(serde_json::json!({})),
    }
}

fn load_meta(entry: &Entry, lib: &std::path::Path, fix: &str) -> Result<PluginMeta, LoadError> {
    match entry.kind {
        Kind::Baseline => plugin::load_baseline(&entry.name, lib, fix).map(|p| p.meta),
        Kind::Dataset => plugin::load_dataset(&entry.name, lib, fix).map(|p| p.meta),
    }
}
