//! Glue between an author's [`Baseline`]/[`Dataset`] and the FFI root modules.

use abi_stable::{
    prefix_type::PrefixTypeTrait,
    sabi_trait::TD_Opaque,
    std_types::{RResult, RStr, RString},
};
use serde::{de::DeserializeOwned, Serialize};

use super::guard::guarded;
use super::{Baseline, Dataset};
use crate::ffi::{
    BaselineBox, BaselineMod, BaselineMod_Ref, DatasetBox, DatasetMod, DatasetMod_Ref, FfiBaseline,
    FfiBaseline_TO, FfiDataset, FfiDataset_TO,
};
use crate::types::{PrepareRequest, RunContext};
use crate::{ErrorCode, PluginError, PluginInfo, PluginKind};

fn parse<T: DeserializeOwned>(json: RStr<'_>, what: &str) -> Result<T, PluginError> {
    serde_json::from_str(json.as_str()).map_err(|e| {
        PluginError::new(ErrorCode::PROTOCOL, format!("the host sent a {what} this plugin cannot read: {e}"))
            .with_hint("the host and the plugin disagree on the plugin API; rebuild the plugin against the host's plugin-api")
    })
}

fn to_json<T: Serialize>(value: &T, what: &str) -> Result<RString, PluginError> {
    serde_json::to_string(value)
        .map(RString::from)
        .map_err(|e| PluginError::new(ErrorCode::PROTOCOL, format!("cannot encode {what}: {e}")))
}

fn parse_params<P: DeserializeOwned>(json: RStr<'_>, plugin: &str) -> Result<P, PluginError> {
    serde_json::from_str(json.as_str()).map_err(|e| {
        PluginError::invalid_params(format!("invalid parameters for {plugin}: {e}")).with_hint(
            format!("see `eventlab plugins schema {plugin}` for the accepted keys"),
        )
    })
}

fn schema_json<P: schemars::JsonSchema>() -> RString {
    let schema = schemars::schema_for!(P);
    serde_json::to_string(&schema)
        .unwrap_or_else(|_| "{}".to_string())
        .into()
}

// ----- baselines -----

struct BaselineAdapter<B>(B);

impl<B: Baseline> FfiBaseline for BaselineAdapter<B> {
    fn format_data(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError> {
        guarded(|| {
            self.0
                .format_data(&parse::<RunContext>(ctx_json, "run context")?)
        })
    }
    fn build_execute(&self, ctx_json: RStr<'_>) -> RResult<RString, PluginError> {
        guarded(|| {
            let exec = self
                .0
                .build_execute(&parse::<RunContext>(ctx_json, "run context")?)?;
            to_json(&exec, "execution plan")
        })
    }
    fn run(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError> {
        guarded(|| self.0.run(&parse::<RunContext>(ctx_json, "run context")?))
    }
    fn parse_results(&self, ctx_json: RStr<'_>) -> RResult<RString, PluginError> {
        guarded(|| {
            let out = self
                .0
                .parse_results(&parse::<RunContext>(ctx_json, "run context")?)?;
            to_json(&out, "method output")
        })
    }
    fn cleanup(&mut self, ctx_json: RStr<'_>) -> RResult<(), PluginError> {
        guarded(|| {
            self.0
                .cleanup(&parse::<RunContext>(ctx_json, "run context")?)
        })
    }
}

extern "C" fn baseline_info<B: Baseline>() -> PluginInfo {
    B::INFO.to_plugin_info(PluginKind::Baseline)
}
extern "C" fn baseline_schema<B: Baseline>() -> RString {
    match guarded(|| Ok(schema_json::<B::Params>())) {
        RResult::ROk(s) => s,
        RResult::RErr(_) => RString::from("{}"),
    }
}
extern "C" fn baseline_defaults<B: Baseline>() -> RString {
    RString::from(B::DEFAULT_PARAMS_YAML)
}
extern "C" fn baseline_new<B: Baseline>(
    params_json: RStr<'_>,
) -> RResult<BaselineBox, PluginError> {
    guarded(|| {
        let params = parse_params::<B::Params>(params_json, B::INFO.name)?;
        let instance = B::new(params)?;
        Ok(FfiBaseline_TO::from_value(
            BaselineAdapter(instance),
            TD_Opaque,
        ))
    })
}

/// Builds the root module for baseline `B` (called by [`export_baseline!`](crate::export_baseline)).
pub fn baseline_module<B: Baseline>() -> BaselineMod_Ref {
    BaselineMod {
        info: baseline_info::<B>,
        params_schema: baseline_schema::<B>,
        default_params: baseline_defaults::<B>,
        new: baseline_new::<B>,
    }
    .leak_into_prefix()
}

// ----- datasets -----

struct DatasetAdapter<D>(D);

impl<D: Dataset> FfiDataset for DatasetAdapter<D> {
    fn describe(&self) -> RResult<RString, PluginError> {
        guarded(|| to_json(&self.0.describe()?, "dataset description"))
    }
    fn prepare(&mut self, request_json: RStr<'_>) -> RResult<RString, PluginError> {
        guarded(|| {
            let req = parse::<PrepareRequest>(request_json, "prepare request")?;
            to_json(&self.0.prepare(&req)?, "prepared sequence")
        })
    }
    fn position_track(&mut self, request_json: RStr<'_>) -> RResult<RString, PluginError> {
        guarded(|| {
            let req = parse::<PrepareRequest>(request_json, "prepare request")?;
            to_json(&self.0.position_track(&req)?, "position track")
        })
    }
}

extern "C" fn dataset_info<D: Dataset>() -> PluginInfo {
    D::INFO.to_plugin_info(PluginKind::Dataset)
}
extern "C" fn dataset_schema<D: Dataset>() -> RString {
    match guarded(|| Ok(schema_json::<D::Params>())) {
        RResult::ROk(s) => s,
        RResult::RErr(_) => RString::from("{}"),
    }
}
extern "C" fn dataset_defaults<D: Dataset>() -> RString {
    RString::from(D::DEFAULT_PARAMS_YAML)
}
extern "C" fn dataset_new<D: Dataset>(params_json: RStr<'_>) -> RResult<DatasetBox, PluginError> {
    guarded(|| {
        let params = parse_params::<D::Params>(params_json, D::INFO.name)?;
        let instance = D::new(params)?;
        Ok(FfiDataset_TO::from_value(
            DatasetAdapter(instance),
            TD_Opaque,
        ))
    })
}

/// Builds the root module for dataset `D` (called by [`export_dataset!`](crate::export_dataset)).
pub fn dataset_module<D: Dataset>() -> DatasetMod_Ref {
    DatasetMod {
        info: dataset_info::<D>,
        params_schema: dataset_schema::<D>,
        default_params: dataset_defaults::<D>,
        new: dataset_new::<D>,
    }
    .leak_into_prefix()
}
