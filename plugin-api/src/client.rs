//! The calling side of the boundary: typed wrappers over the JSON-speaking FFI objects.
//!
//! Used by the host (through its loader) and by the conformance test kit, so neither has to
//! name abi_stable types. Each call encodes its request as JSON, calls across the ABI and
//! decodes the reply, turning every failure into a [`PluginCallError`] that names the
//! plugin and the lifecycle step.

use crate::ffi::{BaselineBox, BaselineMod_Ref, DatasetBox, DatasetMod_Ref};
use crate::types::{
    DatasetDescription, Execution, MethodOutput, PrepareRequest, PreparedSequence, RunContext,
    TrackRef,
};
use crate::{PluginError, PluginInfo};
use abi_stable::std_types::{RResult, RStr};
use serde::{de::DeserializeOwned, Serialize};

/// A call into a plugin that returned an error (or whose reply could not be read).
#[derive(Debug, Clone, thiserror::Error)]
#[error("plugin {plugin} failed in {stage}: {message} [{code}]{}", .hint.as_ref().map(|h| format!("; hint: {h}")).unwrap_or_default())]
pub struct PluginCallError {
    /// Plugin name.
    pub plugin: String,
    /// The lifecycle step (`new`, `format_data`, `run`, ...).
    pub stage: &'static str,
    /// The error code's name (`panicked`, `invalid-params`, ...).
    pub code: String,
    /// The plugin's message.
    pub message: String,
    /// The plugin's hint, if any.
    pub hint: Option<String>,
}

impl PluginCallError {
    fn from_plugin(plugin: &str, stage: &'static str, e: PluginError) -> Self {
        Self {
            plugin: plugin.into(),
            stage,
            code: e.code.name().into(),
            hint: e.hint().map(str::to_string),
            message: e.message.into(),
        }
    }
    fn protocol(plugin: &str, stage: &'static str, message: String) -> Self {
        Self {
            plugin: plugin.into(),
            stage,
            code: "protocol".into(),
            message,
            hint: None,
        }
    }
    /// Whether the plugin panicked.
    pub fn is_panic(&self) -> bool {
        self.code == "panicked"
    }
}

fn unwrap<T>(
    plugin: &str,
    stage: &'static str,
    r: RResult<T, PluginError>,
) -> Result<T, PluginCallError> {
    r.into_result()
        .map_err(|e| PluginCallError::from_plugin(plugin, stage, e))
}

fn to_json<T: Serialize>(
    plugin: &str,
    stage: &'static str,
    v: &T,
) -> Result<String, PluginCallError> {
    serde_json::to_string(v).map_err(|e| {
        PluginCallError::protocol(plugin, stage, format!("cannot encode the request: {e}"))
    })
}

fn from_json<T: DeserializeOwned>(
    plugin: &str,
    stage: &'static str,
    s: &str,
) -> Result<T, PluginCallError> {
    serde_json::from_str(s).map_err(|e| {
        PluginCallError::protocol(
            plugin,
            stage,
            format!(
                "the plugin's reply does not match plugin-api {}: {e}",
                crate::API_VERSION
            ),
        )
    })
}

/// The part of a client that is the same for every plugin kind: metadata, schema,
/// defaults and instantiation.
macro_rules! plugin_client {
    ($(#[$doc:meta])* $client:ident, $module:ty, $instance:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy)]
        pub struct $client {
            module: $module,
        }

        impl $client {
            /// Wraps a root module (from the host's loader or a plugin's own
            /// `eventlab_root_module()`).
            pub fn new(module: $module) -> Self {
                Self { module }
            }
            /// What the plugin says about itself.
            pub fn info(&self) -> PluginInfo {
                self.module.info()()
            }
            /// JSON Schema of its params (`null` when the plugin's schema is not JSON; the
            /// conformance suite reports that).
            pub fn params_schema(&self) -> serde_json::Value {
                let text = self.module.params_schema()();
                serde_json::from_str(text.as_str()).unwrap_or(serde_json::Value::Null)
            }
            /// Its default params (YAML text).
            pub fn default_params_yaml(&self) -> String {
                self.module.default_params()().into()
            }
            /// Creates an instance from complete params.
            pub fn instantiate(
                &self,
                params: &serde_json::Value,
            ) -> Result<$instance, PluginCallError> {
                let info = self.info();
                let name = info.name.as_str();
                let json = to_json(name, "new", params)?;
                let obj = unwrap(name, "new", (self.module.new())(RStr::from_str(&json)))?;
                Ok($instance { obj, name: name.to_string() })
            }
        }
    };
}

plugin_client!(
    /// A loaded baseline root module.
    BaselineClient,
    BaselineMod_Ref,
    BaselineInstance
);

/// A baseline instance for one run.
pub struct BaselineInstance {
    obj: BaselineBox,
    name: String,
}

impl BaselineInstance {
    /// The plugin's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Step 1: write the method's inputs.
    pub fn format_data(&mut self, ctx: &RunContext) -> Result<(), PluginCallError> {
        let json = to_json(&self.name, "format_data", ctx)?;
        unwrap(
            &self.name,
            "format_data",
            self.obj.format_data(RStr::from_str(&json)),
        )
    }
    /// Step 2: how the method runs.
    pub fn build_execute(&self, ctx: &RunContext) -> Result<Execution, PluginCallError> {
        let json = to_json(&self.name, "build_execute", ctx)?;
        let out = unwrap(
            &self.name,
            "build_execute",
            self.obj.build_execute(RStr::from_str(&json)),
        )?;
        from_json(&self.name, "build_execute", out.as_str())
    }
    /// Step 3 (in-process methods): run.
    pub fn run(&mut self, ctx: &RunContext) -> Result<(), PluginCallError> {
        let json = to_json(&self.name, "run", ctx)?;
        unwrap(&self.name, "run", self.obj.run(RStr::from_str(&json)))
    }
    /// Step 4: the outputs in standard form.
    pub fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginCallError> {
        let json = to_json(&self.name, "parse_results", ctx)?;
        let out = unwrap(
            &self.name,
            "parse_results",
            self.obj.parse_results(RStr::from_str(&json)),
        )?;
        from_json(&self.name, "parse_results", out.as_str())
    }
    /// Step 5: clean up.
    pub fn cleanup(&mut self, ctx: &RunContext) -> Result<(), PluginCallError> {
        let json = to_json(&self.name, "cleanup", ctx)?;
        unwrap(
            &self.name,
            "cleanup",
            self.obj.cleanup(RStr::from_str(&json)),
        )
    }
}

plugin_client!(
    /// A loaded dataset root module.
    DatasetClient,
    DatasetMod_Ref,
    DatasetInstance
);

/// A dataset instance.
pub struct DatasetInstance {
    obj: DatasetBox,
    name: String,
}

impl DatasetInstance {
    /// The plugin's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Its sequences and facts.
    pub fn describe(&self) -> Result<DatasetDescription, PluginCallError> {
        let out = unwrap(&self.name, "describe", self.obj.describe())?;
        from_json(&self.name, "describe", out.as_str())
    }
    /// Makes a sequence available.
    pub fn prepare(&mut self, req: &PrepareRequest) -> Result<PreparedSequence, PluginCallError> {
        let json = to_json(&self.name, "prepare", req)?;
        let out = unwrap(
            &self.name,
            "prepare",
            self.obj.prepare(RStr::from_str(&json)),
        )?;
        from_json(&self.name, "prepare", out.as_str())
    }
    /// The sequence's position track.
    pub fn position_track(
        &mut self,
        req: &PrepareRequest,
    ) -> Result<Option<TrackRef>, PluginCallError> {
        let json = to_json(&self.name, "position_track", req)?;
        let out = unwrap(
            &self.name,
            "position_track",
            self.obj.position_track(RStr::from_str(&json)),
        )?;
        from_json(&self.name, "position_track", out.as_str())
    }
}
