//! The traits a plugin author implements, with ordinary Rust types.
//!
//! Implement [`Baseline`] or [`Dataset`] for your type and invoke
//! [`export_baseline!`](crate::export_baseline) or [`export_dataset!`](crate::export_dataset)
//! once; the macros and [`adapters`] do the rest (JSON at the edge, schema, panics caught).

pub mod adapters;
mod guard;

use serde::{de::DeserializeOwned, Serialize};

use crate::info::StaticInfo;
use crate::types::{
    DatasetDescription, Execution, MethodOutput, PrepareRequest, PreparedSequence, RunContext,
    TrackRef,
};
use crate::PluginError;

/// A localisation method.
///
/// Lifecycle per run, driven by the host: `new(params)` → `format_data` → `build_execute`
/// → (`run` when in-process, or the host spawns the returned process) → `parse_results` →
/// `cleanup`. Every method is required: a method with nothing to do returns `Ok(())`,
/// explicitly.
pub trait Baseline: Send + Sized + 'static {
    /// Typed parameters. Use `#[serde(deny_unknown_fields, default)]` so a misspelt key is
    /// an error and every field has the default from the plugin's YAML.
    type Params: DeserializeOwned + Serialize + schemars::JsonSchema;
    /// Static metadata (`name` must equal the registry key).
    const INFO: StaticInfo;
    /// The plugin's `<name>.yaml` (embed it with `include_str!`).
    const DEFAULT_PARAMS_YAML: &'static str;

    /// Creates an instance from validated parameters.
    fn new(params: Self::Params) -> Result<Self, PluginError>;
    /// Writes the method's input files into `ctx.work_dir`.
    fn format_data(&mut self, ctx: &RunContext) -> Result<(), PluginError>;
    /// Says how the method runs.
    fn build_execute(&self, ctx: &RunContext) -> Result<Execution, PluginError>;
    /// Runs the method in-process (only called for [`Execution::InProcess`]).
    fn run(&mut self, ctx: &RunContext) -> Result<(), PluginError>;
    /// Reads the method's outputs and returns them in standard form.
    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError>;
    /// Removes temporary files. Must be idempotent.
    fn cleanup(&mut self, ctx: &RunContext) -> Result<(), PluginError>;
}

/// A dataset.
pub trait Dataset: Send + Sized + 'static {
    /// Typed parameters (see [`Baseline::Params`]).
    type Params: DeserializeOwned + Serialize + schemars::JsonSchema;
    /// Static metadata.
    const INFO: StaticInfo;
    /// The plugin's `<name>.yaml`.
    const DEFAULT_PARAMS_YAML: &'static str;

    /// Creates an instance.
    fn new(params: Self::Params) -> Result<Self, PluginError>;
    /// The sequences and their facts.
    fn describe(&self) -> Result<DatasetDescription, PluginError>;
    /// Makes a sequence available in the standard event format (the host has already
    /// fetched the sequence's [`RemoteFile`](crate::types::RemoteFile)s into
    /// `request.raw_dir`). Must be idempotent and reuse earlier conversions.
    fn prepare(&mut self, request: &PrepareRequest) -> Result<PreparedSequence, PluginError>;
    /// The sequence's position track, if it has one.
    fn position_track(&mut self, request: &PrepareRequest)
        -> Result<Option<TrackRef>, PluginError>;
}
