//! The eventlab plugin: LENS as a [`Baseline`], run in-process on the host's frames files.
//!
//! `run` reads both frames files (polarity summed), obtains the model (user weight file,
//! the plugin's model cache under `ctx.cache_dir`, or training on the reference) and writes
//! into `ctx.output_dir`: `lens_raw.npy` (spike counts, similarity), `lens_seq.npy` (the
//! sequence-filtered matrix; the headline result, as upstream scores it) with their
//! sidecars, and `lens_run.json` (the seed, where the model came from, the parameters).

use std::path::PathBuf;

use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{Execution, MatrixKind, MethodOutput, RunContext};
use eventlab_plugin_api::{Baseline, PluginError};
use eventlab_sdk::plugin_io::{open_frames, written_matrix};

use crate::error::LensError;
use crate::params::{LensParams, DEFAULT_PARAMS_YAML};
use crate::pipeline::{run, ModelSource};

/// Raw spike-count matrix file in the output folder.
pub const RAW_FILE: &str = "lens_raw.npy";
/// Sequence-filtered matrix file in the output folder.
pub const SEQ_FILE: &str = "lens_seq.npy";
/// Run record in the output folder.
pub const RECORD_FILE: &str = "lens_run.json";

/// The LENS baseline plugin.
pub struct LensBaseline {
    params: LensParams,
}

fn to_plugin_error(e: LensError) -> PluginError {
    match e {
        LensError::Params(p) => PluginError::invalid_params(p.to_string()),
        LensError::Cache { .. } => PluginError::io(e.to_string()),
        LensError::Weights(_) | LensError::ModelMismatch(_) => PluginError::bad_data(e.to_string())
            .with_hint(
                "check `weights`, `dims`, `roi` and `version` against the model's IN/FN/DB sizes",
            ),
        other => PluginError::bad_data(other.to_string()),
    }
}

impl LensBaseline {
    /// The parameters with the seed resolved (`seed: null` takes the host's run seed).
    fn resolved(&self, ctx: &RunContext) -> LensParams {
        LensParams {
            seed: Some(self.params.seed.unwrap_or(ctx.seed)),
            ..self.params.clone()
        }
    }
}

impl Baseline for LensBaseline {
    type Params = LensParams;
    const INFO: StaticInfo = StaticInfo {
        name: "lens",
        version: env!("CARGO_PKG_VERSION"),
        description: "LENS: STDP-trained spiking network, one output neuron per reference place (native Rust).",
        citation: "A. D. Hines, M. Milford, T. Fischer, \"A compact neuromorphic system for ultra-energy-efficient, \
                   on-device robot localization\", Science Robotics 10(103):eads3968, 2025",
    };
    const DEFAULT_PARAMS_YAML: &'static str = DEFAULT_PARAMS_YAML;

    fn new(params: LensParams) -> Result<Self, PluginError> {
        params
            .validate()
            .map_err(|e| PluginError::invalid_params(e.to_string()))?;
        if let Some(w) = &params.weights {
            if !w.is_file() {
                return Err(PluginError::invalid_params(format!(
                    "weights: {} is not a file",
                    w.display()
                )));
            }
        }
        Ok(Self { params })
    }

    fn format_data(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // LENS reads the host's frames files directly: nothing to convert.
        Ok(())
    }

    fn build_execute(&self, _ctx: &RunContext) -> Result<Execution, PluginError> {
        Ok(Execution::InProcess)
    }

    fn run(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        let params = self.resolved(ctx);
        let mut reference = open_frames(&ctx.reference.frames_path)?;
        let mut query = open_frames(&ctx.query.frames_path)?;
        std::fs::create_dir_all(&ctx.cache_dir).map_err(|e| {
            PluginError::io(format!(
                "cannot create the cache folder {}: {e}",
                ctx.cache_dir.display()
            ))
        })?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(ctx.threads.max(1))
            .build()
            .map_err(|e| {
                PluginError::other(format!("cannot start {} worker threads: {e}", ctx.threads))
            })?;
        let out = pool
            .install(|| run(&mut reference, &mut query, &params, Some(&ctx.cache_dir)))
            .map_err(to_plugin_error)?;
        let write = |m: &eventlab_core::ScoreMatrix, file: &str| {
            m.write(&ctx.output_dir.join(file))
                .map_err(|e| PluginError::io(e.to_string()))
        };
        write(&out.raw, RAW_FILE)?;
        if let Some(seq) = &out.sequence {
            write(seq, SEQ_FILE)?;
        }
        let (source, model_path): (&str, Option<&PathBuf>) = match &out.source {
            ModelSource::Trained { cached } => ("trained", cached.as_ref()),
            ModelSource::Cache(p) => ("cache", Some(p)),
            ModelSource::File(p) => ("weights_file", Some(p)),
        };
        let record = serde_json::json!({
            "method": "lens",
            "seed": out.seed,
            "model": {
                "source": source,
                "path": model_path,
                "n_input": out.model.n_input,
                "n_feature": out.model.n_feature,
                "n_output": out.model.n_output,
                "format": "torch state dict (.pth), upstream LENS key names",
            },
            "params": params,
            "reference_frames": ctx.reference.frames_path,
            "query_frames": ctx.query.frames_path,
        });
        let text = serde_json::to_string_pretty(&record).map_err(PluginError::other)?;
        eventlab_core::atomic::write_bytes(&ctx.output_dir.join(RECORD_FILE), text.as_bytes())
            .map_err(|e| PluginError::io(e.to_string()))
    }

    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError> {
        let has_seq = self.params.sequence_length > 0;
        let raw = written_matrix(
            &ctx.output_dir.join(RAW_FILE),
            "raw",
            MatrixKind::Similarity,
        )?;
        let mut matrices = vec![raw.with_primary(!has_seq)];
        if has_seq {
            let seq = written_matrix(
                &ctx.output_dir.join(SEQ_FILE),
                "seq",
                MatrixKind::Similarity,
            )?;
            matrices.push(seq.with_primary(true));
        }
        Ok(MethodOutput::Matrices { matrices })
    }

    fn cleanup(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // Nothing temporary is written (the model cache is meant to persist).
        Ok(())
    }
}

eventlab_plugin_api::export_baseline!(LensBaseline);
