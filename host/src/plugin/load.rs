//! Loading plugin libraries: `lib_header_from_path` + `init_root_module`, once per library.
//!
//! Not `RootModule::load_from_*`: those remember one module per interface type per process,
//! so a second baseline would silently return the first (BUILD_NOTES gotcha 1). Every failure
//! becomes one sentence naming the plugin, the path, both versions where relevant and the
//! fix; abi_stable's layout dump (hundreds of lines) is logged at debug level only.

use std::path::{Path, PathBuf};

use abi_stable::library::{lib_header_from_path, LibraryError, RootModule};
use eventlab_plugin_api::client::{BaselineClient, DatasetClient};
use eventlab_plugin_api::ffi::{BaselineMod_Ref, DatasetMod_Ref};
use eventlab_plugin_api::{PluginInfo, PluginKind};

use crate::registry::Kind;

/// What a loaded plugin says about itself, in host types.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct PluginMeta {
    /// Baseline or dataset.
    pub kind: Kind,
    /// Its name.
    pub name: String,
    /// Its crate version.
    pub version: String,
    /// The plugin-api version it was built against.
    pub api_version: String,
    /// One line.
    pub description: String,
    /// Citation.
    pub citation: String,
}

impl From<PluginInfo> for PluginMeta {
    fn from(i: PluginInfo) -> Self {
        Self {
            kind: match i.kind {
                PluginKind::Baseline => Kind::Baseline,
                PluginKind::Dataset => Kind::Dataset,
            },
            name: i.name.into(),
            version: i.version.into(),
            api_version: i.api_version.into(),
            description: i.description.into(),
            citation: i.citation.into(),
        }
    }
}

/// Why a plugin could not be loaded. Each renders as one sentence with the fix.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The library file could not be opened.
    #[error("cannot load plugin {name} from {path}: {reason}; rebuild it with `{fix}`")]
    Open {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// The loader's reason.
        reason: String,
        /// The command that rebuilds it.
        fix: String,
    },
    /// The library has no eventlab root module.
    #[error("{path} is not an eventlab plugin (it exports no root module), so plugin {name} cannot be loaded; the crate must call `eventlab_plugin_api::export_{kind}!(..)`, then rebuild it with `{fix}`")]
    NotAPlugin {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// Expected kind.
        kind: Kind,
        /// Rebuild command.
        fix: String,
    },
    /// Built against an incompatible plugin-api version.
    #[error("plugin {name} at {path} was built against plugin-api {plugin_version}, but this eventlab uses plugin-api {host_version}; rebuild the plugin against this eventlab with `{fix}`")]
    IncompatibleVersion {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// plugin-api version in the plugin.
        plugin_version: String,
        /// plugin-api version in the host.
        host_version: String,
        /// Rebuild command.
        fix: String,
    },
    /// Same version numbers but a different binary layout (or a library of the other kind).
    #[error("plugin {name} at {path} has an incompatible plugin-api layout (plugin-api {plugin_version} in the plugin, {host_version} in this eventlab, but their types differ); rebuild the plugin with `{fix}` (run with -v to see the layout differences)")]
    IncompatibleLayout {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// Version claimed by the plugin, if readable.
        plugin_version: String,
        /// Host's version.
        host_version: String,
        /// Rebuild command.
        fix: String,
    },
    /// The root-module constructor panicked or failed.
    #[error("plugin {name} at {path} failed while initialising ({reason}); this is a bug in the plugin, report it to its authors")]
    InitFailed {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// What happened.
        reason: String,
    },
    /// The library is of the other kind.
    #[error("{path} is a {actual} plugin, but registry.toml lists {name} as a {expected}; fix its `kind` in registry.toml")]
    WrongKind {
        /// Plugin.
        name: String,
        /// Library path.
        path: PathBuf,
        /// Kind in the registry.
        expected: Kind,
        /// Kind the library reports.
        actual: Kind,
    },
    /// The library reports another name.
    #[error("{path} calls itself {actual:?}, but registry.toml lists it as {name:?}; make the registry name and the plugin's INFO.name agree")]
    NameMismatch {
        /// Registry name.
        name: String,
        /// Library path.
        path: PathBuf,
        /// Name the library reports.
        actual: String,
    },
}

/// A loaded baseline library.
pub struct LoadedBaseline {
    /// Typed calls into the library.
    pub client: BaselineClient,
    /// What it says about itself.
    pub meta: PluginMeta,
    /// Where it was loaded from.
    pub path: PathBuf,
}

/// A loaded dataset library.
pub struct LoadedDataset {
    /// Typed calls into the library.
    pub client: DatasetClient,
    /// What it says about itself.
    pub meta: PluginMeta,
    /// Where it was loaded from.
    pub path: PathBuf,
}

/// The host's plugin-api version.
pub fn host_api_version() -> &'static str {
    eventlab_plugin_api::API_VERSION
}

fn map_library_error(
    name: &str,
    path: &Path,
    kind: Kind,
    fix: &str,
    err: LibraryError,
) -> LoadError {
    tracing::debug!(
        "loader error for plugin {name} at {}: {err}",
        path.display()
    );
    let host_version = host_api_version().to_string();
    match err {
        LibraryError::OpenError { err, .. } => LoadError::Open {
            name: name.into(),
            path: path.into(),
            reason: first_line(&err.to_string()),
            fix: fix.into(),
        },
        LibraryError::GetSymbolError { .. } => LoadError::NotAPlugin {
            name: name.into(),
            path: path.into(),
            kind,
            fix: fix.into(),
        },
        LibraryError::IncompatibleVersionNumber { actual_version, .. } => {
            LoadError::IncompatibleVersion {
                name: name.into(),
                path: path.into(),
                plugin_version: actual_version.to_string(),
                host_version,
                fix: fix.into(),
            }
        }
        LibraryError::ParseVersionError(e) => LoadError::IncompatibleVersion {
            name: name.into(),
            path: path.into(),
            plugin_version: format!("unreadable ({})", first_line(&e.to_string())),
            host_version,
            fix: fix.into(),
        },
        LibraryError::RootModule { err, .. } => LoadError::InitFailed {
            name: name.into(),
            path: path.into(),
            reason: first_line(&err.to_string()).replace(
                "the root module loader panicked",
                "its root-module constructor panicked",
            ),
        },
        LibraryError::AbiInstability(_)
        | LibraryError::InvalidAbiHeader(_)
        | LibraryError::InvalidCAbi { .. } => LoadError::IncompatibleLayout {
            name: name.into(),
            path: path.into(),
            plugin_version: host_version.clone(),
            host_version,
            fix: fix.into(),
        },
        LibraryError::Many(errs) => match errs.into_iter().next() {
            Some(first) => map_library_error(name, path, kind, fix, first),
            None => LoadError::InitFailed {
                name: name.into(),
                path: path.into(),
                reason: "unknown loader error".into(),
            },
        },
    }
}

fn first_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

fn check_identity(
    name: &str,
    path: &Path,
    expected: Kind,
    meta: &PluginMeta,
) -> Result<(), LoadError> {
    if meta.kind != expected {
        return Err(LoadError::WrongKind {
            name: name.into(),
            path: path.into(),
            expected,
            actual: meta.kind,
        });
    }
    if meta.name != name {
        return Err(LoadError::NameMismatch {
            name: name.into(),
            path: path.into(),
            actual: meta.name.clone(),
        });
    }
    Ok(())
}

/// Loads the root module `M` from `path` (once per library: `lib_header_from_path` +
/// `init_root_module`), mapping every failure to its sentence. A library of the other kind
/// is reported as such rather than as a layout mismatch.
fn load_module<M: RootModule>(
    name: &str,
    path: &Path,
    fix: &str,
    kind: Kind,
    is_other_kind: fn(&abi_stable::library::LibHeader) -> bool,
) -> Result<M, LoadError> {
    let header =
        lib_header_from_path(path).map_err(|e| map_library_error(name, path, kind, fix, e))?;
    header.init_root_module::<M>().map_err(|e| {
        if is_other_kind(header) {
            let actual = match kind {
                Kind::Baseline => Kind::Dataset,
                Kind::Dataset => Kind::Baseline,
            };
            return LoadError::WrongKind {
                name: name.into(),
                path: path.into(),
                expected: kind,
                actual,
            };
        }
        let mut err = map_library_error(name, path, kind, fix, e);
        if let LoadError::IncompatibleLayout { plugin_version, .. } = &mut err {
            // The version the library claims, so the message shows both sides.
            *plugin_version = header.version_strings().version.to_string();
        }
        err
    })
}

/// Loads the baseline library at `path`, registered as `name`. `fix` is the command that
/// rebuilds it (quoted in errors).
pub fn load_baseline(name: &str, path: &Path, fix: &str) -> Result<LoadedBaseline, LoadError> {
    let module: BaselineMod_Ref = load_module(name, path, fix, Kind::Baseline, is_dataset_library)?;
    let meta = PluginMeta::from(module.info()());
    check_identity(name, path, Kind::Baseline, &meta)?;
    Ok(LoadedBaseline {
        client: BaselineClient::new(module),
        meta,
        path: path.into(),
    })
}

/// Loads the dataset library at `path`, registered as `name`.
pub fn load_dataset(name: &str, path: &Path, fix: &str) -> Result<LoadedDataset, LoadError> {
    let module: DatasetMod_Ref = load_module(name, path, fix, Kind::Dataset, is_baseline_library)?;
    let meta = PluginMeta::from(module.info()());
    check_identity(name, path, Kind::Dataset, &meta)?;
    Ok(LoadedDataset {
        client: DatasetClient::new(module),
        meta,
        path: path.into(),
    })
}

fn is_dataset_library(header: &abi_stable::library::LibHeader) -> bool {
    header.root_mod_consts().name().as_str() == <DatasetMod_Ref as RootModule>::NAME
}

fn is_baseline_library(header: &abi_stable::library::LibHeader) -> bool {
    header.root_mod_consts().name().as_str() == <BaselineMod_Ref as RootModule>::NAME
}

impl LoadedBaseline {
    /// JSON Schema of its params.
    pub fn params_schema(&self) -> serde_json::Value {
        self.client.params_schema()
    }
    /// Its default params (YAML text).
    pub fn default_params_yaml(&self) -> String {
        self.client.default_params_yaml()
    }
}

impl LoadedDataset {
    /// JSON Schema of its params.
    pub fn params_schema(&self) -> serde_json::Value {
        self.client.params_schema()
    }
    /// Its default params (YAML text).
    pub fn default_params_yaml(&self) -> String {
        self.client.default_params_yaml()
    }
}
