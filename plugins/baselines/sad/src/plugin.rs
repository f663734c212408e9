//! The eventlab plugin glue: [`SadBaseline`] implements the plugin API's [`Baseline`] and
//! is exported as this library's root module.
//!
//! In-process: `run` opens both frames files the host built, runs [`crate::pipeline::run`]
//! and writes `raw.npy` (and `seq.npy` when `sequence_length > 1`) with their sidecars into
//! `ctx.output_dir`. The headline matrix is `seq` when it exists, else `raw`. SAD uses no
//! randomness.

// abi_stable's `export_root_module` (inside `export_baseline!`) emits an undocumented
// static; everything written here is documented.
#![allow(missing_docs)]

use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{Execution, MatrixKind, MethodOutput, RunContext};
use eventlab_plugin_api::{Baseline, PluginError};
use eventlab_sdk::plugin_io::{matrix_path, open_frames, written_matrices};

use crate::error::SadError;
use crate::params::SadParams;
use crate::pipeline::run;

/// The SAD baseline for one run.
pub struct SadBaseline {
    params: SadParams,
}

fn matrix_names(params: &SadParams) -> Vec<&'static str> {
    if params.sequence_length > 1 {
        vec!["raw", "seq"]
    } else {
        vec!["raw"]
    }
}

fn to_plugin_error(e: SadError) -> PluginError {
    match e {
        SadError::Params(m) => PluginError::invalid_params(m),
        SadError::Matching(m) => PluginError::invalid_params(m.to_string()).with_hint(
            "the sequence length must not exceed the number of places in either traverse",
        ),
        other => PluginError::bad_data(other.to_string()),
    }
}

impl Baseline for SadBaseline {
    type Params = SadParams;
    const INFO: StaticInfo = StaticInfo {
        name: "sad",
        version: env!("CARGO_PKG_VERSION"),
        description: "SAD baseline: mean absolute difference of area-downsampled, patch-normalised count frames, with a diagonal sequence filter.",
        citation: "M. Milford and G. Wyeth, \"SeqSLAM: Visual Route-Based Navigation for Sunny Summer Days and Stormy Winter Nights\", ICRA 2012 (the SAD image-difference baseline)",
    };
    const DEFAULT_PARAMS_YAML: &'static str = crate::params::DEFAULT_YAML;

    fn new(params: SadParams) -> Result<Self, PluginError> {
        params.validate().map_err(to_plugin_error)?;
        Ok(Self { params })
    }

    fn format_data(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // Native method: it reads the host's frames files directly.
        Ok(())
    }

    fn build_execute(&self, _ctx: &RunContext) -> Result<Execution, PluginError> {
        Ok(Execution::InProcess)
    }

    fn run(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        let mut reference = open_frames(&ctx.reference.frames_path)?;
        let mut query = open_frames(&ctx.query.frames_path)?;
        let matrices = run(&mut reference, &mut query, &self.params).map_err(to_plugin_error)?;
        for m in &matrices {
            let path = matrix_path(&ctx.output_dir, &m.name);
            m.write(&path)
                .map_err(|e| PluginError::io(format!("cannot write {}: {e}", path.display())))?;
        }
        Ok(())
    }

    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError> {
        let names: Vec<String> = matrix_names(&self.params)
            .into_iter()
            .map(String::from)
            .collect();
        let matrices = written_matrices(&ctx.output_dir, &names, MatrixKind::Distance)?;
        Ok(MethodOutput::Matrices { matrices })
    }

    fn cleanup(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // Nothing temporary is written; the outputs belong to the run directory.
        Ok(())
    }
}

eventlab_plugin_api::export_baseline!(SadBaseline);
