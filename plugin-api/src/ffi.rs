//! The binary boundary: root modules (prefix types) and the trait objects they hand out.
//!
//! Values richer than a string cross as JSON text (see [`crate::types`]). The host converts
//! these into its own types in `host/src/plugin/`; nothing else touches them.

#![allow(non_camel_case_types)] // abi_stable names prefix references `<Type>_Ref`.

use abi_stable::{
    declare_root_module_statics,
    library::RootModule,
    package_version_strings, sabi_trait,
    sabi_types::VersionStrings,
    std_types::{RBox, RResult, RStr, RString},
    StableAbi,
};

use crate::{PluginError, PluginInfo};

/// A baseline instance as the host sees it. Every method takes and returns JSON text of
/// the types in [`crate::types`].
#[sabi_trait]
pub trait FfiBaseline: Send {
    /// Writes the method's input from the run context (`RunContext` JSON).
    fn format_data(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError>;
    /// Returns an `Execution` JSON: run in-process, or a process to spawn.
    fn build_execute(&self, ctx_json: RStr<'_>) -> RResult<RString, PluginError>;
    /// Runs the method in-process (called only when `build_execute` said `in_process`).
    fn run(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError>;
    /// Returns a `MethodOutput` JSON.
    fn parse_results(&self, ctx_json: RStr<'_>) -> RResult<RString, PluginError>;
    /// Removes temporary files; idempotent.
    // ABI 1.0's last method: new methods go after it and only in a major version (abi_stable
    // judged even default-bodied trait additions incompatible, BUILD_NOTES gotcha 2); add
    // capabilities as new root-module fields instead.
    #[sabi(last_prefix_field)]
    fn cleanup(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError>;
}

/// The boxed baseline trait object.
pub type BaselineBox = FfiBaseline_TO<'static, RBox<()>>;

/// A dataset instance as the host sees it.
#[sabi_trait]
pub trait FfiDataset: Send {
    /// Returns a `DatasetDescription` JSON.
    fn describe(&self) -> RResult<RString, PluginError>;
    /// Makes a sequence available (`PrepareRequest` JSON in, `PreparedSequence` JSON out).
    fn prepare(&mut self, request_json: RStr<'_>) -> RResult<RString, PluginError>;
    /// The sequence's position track (`PrepareRequest` JSON in, `Option<TrackRef>` JSON out)
    /// for callers that only need ground truth.
    #[sabi(last_prefix_field)]
    fn position_track(&mut self, request_json: RStr<'_>) -> RResult<RString, PluginError>;
}

/// The boxed dataset trait object.
pub type DatasetBox = FfiDataset_TO<'static, RBox<()>>;

/// Root module of a baseline library.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = BaselineMod_Ref)))]
#[sabi(missing_field(panic))]
pub struct BaselineMod {
    /// Static metadata.
    pub info: extern "C" fn() -> PluginInfo,
    /// JSON Schema of the params object accepted by `new`.
    pub params_schema: extern "C" fn() -> RString,
    /// The plugin's default parameters as YAML text (its `<name>.yaml`).
    pub default_params: extern "C" fn() -> RString,
    /// Creates an instance from params JSON (defaults already merged by the host).
    // ABI 1.0's last field: 1.x additions go after it, and the host reads them through
    // the `Option`-returning accessors that abi_stable generates.
    #[sabi(last_prefix_field)]
    pub new: extern "C" fn(params_json: RStr<'_>) -> RResult<BaselineBox, PluginError>,
}

impl RootModule for BaselineMod_Ref {
    declare_root_module_statics! {BaselineMod_Ref}
    const BASE_NAME: &'static str = "eventlab_baseline";
    const NAME: &'static str = "eventlab baseline plugin";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}

/// Root module of a dataset library.
#[repr(C)]
#[derive(StableAbi)]
#[sabi(kind(Prefix(prefix_ref = DatasetMod_Ref)))]
#[sabi(missing_field(panic))]
pub struct DatasetMod {
    /// Static metadata.
    pub info: extern "C" fn() -> PluginInfo,
    /// JSON Schema of the params object accepted by `new`.
    pub params_schema: extern "C" fn() -> RString,
    /// The plugin's default parameters as YAML text (its `<name>.yaml`).
    pub default_params: extern "C" fn() -> RString,
    /// Creates an instance from params JSON.
    // ABI 1.0's last field (see BaselineMod).
    #[sabi(last_prefix_field)]
    pub new: extern "C" fn(params_json: RStr<'_>) -> RResult<DatasetBox, PluginError>,
}

impl RootModule for DatasetMod_Ref {
    declare_root_module_statics! {DatasetMod_Ref}
    const BASE_NAME: &'static str = "eventlab_dataset";
    const NAME: &'static str = "eventlab dataset plugin";
    const VERSION_STRINGS: VersionStrings = package_version_strings!();
}
