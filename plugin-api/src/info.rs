//! Static self-description of a plugin.

use abi_stable::{std_types::RString, StableAbi};

/// Which kind of plugin a library claims to be (checked against registry.toml).
/// Exhaustive on purpose: adding a kind is a major change.
#[repr(u8)]
#[derive(StableAbi, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PluginKind {
    /// A localisation method.
    Baseline,
    /// A dataset.
    Dataset,
}

impl PluginKind {
    /// `baseline` or `dataset`.
    pub fn as_str(self) -> &'static str {
        match self {
            PluginKind::Baseline => "baseline",
            PluginKind::Dataset => "dataset",
        }
    }
}

impl std::fmt::Display for PluginKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a plugin says about itself.
#[repr(C)]
#[derive(StableAbi, Debug, Clone, PartialEq, Eq)]
pub struct PluginInfo {
    /// Baseline or dataset.
    pub kind: PluginKind,
    /// Must equal the plugin's key in registry.toml.
    pub name: RString,
    /// The plugin crate's own version.
    pub version: RString,
    /// The plugin-api version it was built against (filled by the export macro).
    pub api_version: RString,
    /// One line saying what it is.
    pub description: RString,
    /// How to cite the method or dataset (BibTeX or a reference line).
    pub citation: RString,
}

/// The static description a plugin author gives (plain Rust strings).
#[derive(Debug, Clone, Copy)]
pub struct StaticInfo {
    /// Registry name.
    pub name: &'static str,
    /// Crate version (use `env!("CARGO_PKG_VERSION")`).
    pub version: &'static str,
    /// One line.
    pub description: &'static str,
    /// Citation.
    pub citation: &'static str,
}

impl StaticInfo {
    /// Converts into the boundary type for `kind`.
    pub fn to_plugin_info(&self, kind: PluginKind) -> PluginInfo {
        PluginInfo {
            kind,
            name: self.name.into(),
            version: self.version.into(),
            api_version: crate::API_VERSION.into(),
            description: self.description.into(),
            citation: self.citation.into(),
        }
    }
}
