//! The eventlab plugin glue: [`SparseEventBaseline`] implements the plugin API's
//! [`Baseline`] and is exported as this library's root module.
//!
//! In-process: `run` opens both frames files the host built (the same frames every method
//! gets), runs [`crate::pipeline::run`] and writes, into `ctx.output_dir`,
//! - `subset.npy` and `subset_seq.npy` (`subset_seq{L}.npy` for several lengths), each with
//!   its sidecar (kind, place ids: the valid sequence matrix lists the places it covers);
//! - `sparse_event_run.json`: the seed actually used, the selected pixels and the time per
//!   stage, so a result can be reproduced and audited.
//!
//! The seed is the parameters' `seed`, or the run's seed (`ctx.seed`) when that is `null`.
//!
//! The constant-event-count variant (`multiplier_factor` set) reads the traverses' events
//! (within the span of the host's frames) and slices them itself, so its places are not the
//! host's frames: it also writes `event_count_places.json` and declares those places on
//! every matrix (plugin-api 1.1 `MatrixOutput::places`); the host builds the ground truth
//! from their time spans.

// abi_stable's `export_root_module` (inside `export_baseline!`) emits an undocumented
// static; everything written here is documented.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};

use eventlab_core::atomic;
use eventlab_events::EventReader;
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    Execution, MatrixKind, MethodOutput, MethodPlace, MethodPlaces, RunContext,
};
use eventlab_plugin_api::{Baseline, PluginError};
use eventlab_sdk::plugin_io::{matrix_path, open_frames, written_matrices};
use serde::Serialize;

use crate::error::SparseEventError;
use crate::params::SparseEventParams;
use crate::pipeline::{run, run_event_count, SparseEventOutput};
use crate::saliency::Pixel;

/// File name of the run record in the output folder.
pub const RUN_RECORD: &str = "sparse_event_run.json";

/// File name of the constant-event-count variant's places in the output folder.
pub const EVENT_COUNT_PLACES: &str = "event_count_places.json";

/// The Sparse-Event-VPR baseline for one run.
pub struct SparseEventBaseline {
    params: SparseEventParams,
}

/// What `sparse_event_run.json` holds.
#[derive(Debug, Serialize)]
struct RunRecord<'a> {
    seed: u64,
    /// `frames` (the host's frames) or `event_count` (multiplier_factor).
    variant: &'static str,
    /// Selected-pixel events per place in the event-count variant.
    #[serde(skip_serializing_if = "Option::is_none")]
    events_per_place: Option<usize>,
    num_target_pixels: usize,
    pixels: &'a [Pixel],
    matrices: Vec<String>,
    seconds: Timings,
}

#[derive(Debug, Serialize)]
struct Timings {
    activity: f64,
    selection: f64,
    reference_descriptors: f64,
    query_descriptors: f64,
    distances: f64,
    sequence: f64,
}

/// The names of the matrices a run with `params` writes, headline last.
fn matrix_names(params: &SparseEventParams) -> Vec<String> {
    let lengths = params.sequence_length.as_vec();
    let mut names = vec!["subset".to_string()];
    for l in lengths.iter().filter(|&&l| l > 1) {
        names.push(if lengths.len() == 1 {
            "subset_seq".into()
        } else {
            format!("subset_seq{l}")
        });
    }
    names
}

fn to_plugin_error(e: SparseEventError) -> PluginError {
    match e {
        SparseEventError::Params(m) => PluginError::invalid_params(m),
        SparseEventError::PixelSelection { .. } => PluginError::invalid_params(e.to_string()),
        SparseEventError::Matching(m) => PluginError::invalid_params(m.to_string()).with_hint(
            "the sequence length must not exceed the number of places in either traverse",
        ),
        other => PluginError::bad_data(other.to_string()),
    }
}

fn open_events(path: &Path) -> Result<EventReader, PluginError> {
    EventReader::open(path).map_err(|e| {
        PluginError::missing_input(format!("cannot open events file {}: {e}", path.display()))
    })
}

fn read_places(path: &Path) -> Result<MethodPlaces, PluginError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        PluginError::missing_input(format!(
            "{} was not written (did the run fail?): {e}",
            path.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| PluginError::bad_data(format!("{} is not a places list: {e}", path.display())))
}

impl Baseline for SparseEventBaseline {
    type Params = SparseEventParams;
    const INFO: StaticInfo = StaticInfo {
        name: "sparse_event",
        version: env!("CARGO_PKG_VERSION"),
        description: "Sparse-Event-VPR: L1 matching of ~150 saliency-sampled event pixels with sequence matching (native, seeded).",
        citation: "T. Fischer and M. Milford, \"How Many Events Do You Need? Event-Based Visual Place Recognition Using Sparse But Varying Pixels\", IEEE RA-L 7(4), 2022. doi:10.1109/LRA.2022.3216226",
    };
    const DEFAULT_PARAMS_YAML: &'static str = crate::params::DEFAULT_YAML;

    fn new(params: SparseEventParams) -> Result<Self, PluginError> {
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
        let mut params = self.params.clone();
        params.seed = Some(params.seed.unwrap_or(ctx.seed));
        let mut reference = open_frames(&ctx.reference.frames_path)?;
        let mut query = open_frames(&ctx.query.frames_path)?;
        let out = if params.multiplier_factor.is_some() {
            let mut ref_events = open_events(&ctx.reference.events_path)?;
            let mut query_events = open_events(&ctx.query.events_path)?;
            run_event_count(
                &mut reference,
                &query,
                &mut ref_events,
                &mut query_events,
                &params,
            )
        } else {
            run(&mut reference, &mut query, &params)
        }
        .map_err(to_plugin_error)?;
        write_outputs(&ctx.output_dir, &params, &out)
    }

    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError> {
        let places = match self.params.multiplier_factor {
            Some(_) => Some(read_places(&ctx.output_dir.join(EVENT_COUNT_PLACES))?),
            None => None,
        };
        let mut matrices = written_matrices(
            &ctx.output_dir,
            &matrix_names(&self.params),
            MatrixKind::Distance,
        )?;
        if let Some(p) = places {
            matrices = matrices
                .into_iter()
                .map(|m| m.with_places(p.clone()))
                .collect();
        }
        Ok(MethodOutput::Matrices { matrices })
    }

    fn cleanup(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // Nothing temporary is written; the outputs belong to the run directory.
        Ok(())
    }
}

fn write_outputs(
    dir: &Path,
    params: &SparseEventParams,
    out: &SparseEventOutput,
) -> Result<(), PluginError> {
    let mut written: Vec<PathBuf> = Vec::new();
    for m in &out.matrices {
        let path = matrix_path(dir, &m.name);
        m.write(&path)
            .map_err(|e| PluginError::io(format!("cannot write {}: {e}", path.display())))?;
        written.push(path);
    }
    if let Some((reference, query)) = &out.event_count_places {
        let convert = |ps: &[eventlab_core::Place]| -> Vec<MethodPlace> {
            ps.iter()
                .map(|p| MethodPlace {
                    id: p.id,
                    t_start: p.t_start,
                    t_end: p.t_end,
                    n_events: p.n_events,
                })
                .collect()
        };
        let places = MethodPlaces {
            reference: convert(reference),
            query: convert(query),
        };
        let text = serde_json::to_string(&places).map_err(PluginError::other)?;
        let path = dir.join(EVENT_COUNT_PLACES);
        atomic::write_bytes(&path, text.as_bytes())
            .map_err(|e| PluginError::io(format!("cannot write {}: {e}", path.display())))?;
    }
    let t = &out.timings;
    let record = RunRecord {
        seed: out.seed,
        variant: if out.event_count_places.is_some() {
            "event_count"
        } else {
            "frames"
        },
        events_per_place: params
            .multiplier_factor
            .map(|mf| mf as usize * params.num_target_pixels),
        num_target_pixels: params.num_target_pixels,
        pixels: &out.pixels,
        matrices: out.matrices.iter().map(|m| m.name.clone()).collect(),
        seconds: Timings {
            activity: t.activity.as_secs_f64(),
            selection: t.selection.as_secs_f64(),
            reference_descriptors: t.reference_descriptors.as_secs_f64(),
            query_descriptors: t.query_descriptors.as_secs_f64(),
            distances: t.distances.as_secs_f64(),
            sequence: t.sequence.as_secs_f64(),
        },
    };
    let text = serde_json::to_string_pretty(&record).map_err(PluginError::other)?;
    let path = dir.join(RUN_RECORD);
    atomic::write_bytes(&path, text.as_bytes())
        .map_err(|e| PluginError::io(format!("cannot write {}: {e}", path.display())))
}

eventlab_plugin_api::export_baseline!(SparseEventBaseline);
