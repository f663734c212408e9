//! The template baseline: what `eventlab new-plugin baseline <name>` copies.
//!
//! It is a complete, working method so that a freshly generated plugin builds and passes
//! `eventlab test-plugin <name>` before its author changes a line: each frame (polarity
//! summed) is block-averaged onto a small grid and places are compared by the L1 distance
//! of those grids. Replace the parts marked FIXME with your method.
//!
//! What the host guarantees: `ctx.reference.frames_path` and `ctx.query.frames_path` are
//! frames files built with the run's frame parameters (the same for every method), and
//! `ctx.output_dir` is an empty folder for this run. What the host expects back: one or more
//! score matrices [n_ref, n_query] with sidecars listing the place ids they cover.

use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{Execution, MatrixKind, MethodOutput, RunContext};
use eventlab_plugin_api::{Baseline, PluginError};
use eventlab_sdk::core::{FrameAccess, MatrixKind as CoreKind, ScoreMatrix};
use eventlab_sdk::plugin_io::{open_frames, written_matrix};
use serde::{Deserialize, Serialize};

/// Parameters, with defaults from `template.yaml`.
// FIXME: your method's parameters. Keep `deny_unknown_fields` so typos are errors.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Width and height of the block-average grid, in pixels.
    pub grid: [u16; 2],
}

/// The method's state for one run.
pub struct TemplateBaseline {
    params: Params,
}

const MATRIX_FILE: &str = "distance.npy";

impl Baseline for TemplateBaseline {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "template",
        version: env!("CARGO_PKG_VERSION"),
        // FIXME: one line saying what your method is, and how to cite it.
        description: "Template baseline: L1 distance between block-averaged count frames.",
        citation: "eventlab template (no publication)",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../template.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if params.grid[0] == 0 || params.grid[1] == 0 {
            return Err(PluginError::invalid_params(format!(
                "grid must be at least 1x1, got {}x{}",
                params.grid[0], params.grid[1]
            )));
        }
        Ok(Self { params })
    }

    fn format_data(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // FIXME: an external method would write its input files (PNG folders, .npy stacks)
        // into ctx.work_dir here, with eventlab_sdk::frames exporters. This one reads the
        // frames files directly.
        Ok(())
    }

    fn build_execute(&self, _ctx: &RunContext) -> Result<Execution, PluginError> {
        // FIXME: an external method returns Execution::Process(ExecSpec { program, args, .. }).
        Ok(Execution::InProcess)
    }

    fn run(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        let reference = self.descriptors(&ctx.reference.frames_path)?;
        let query = self.descriptors(&ctx.query.frames_path)?;
        // FIXME: your method's matching.
        let mut data = Vec::with_capacity(reference.1.len() * query.1.len());
        for r in &reference.1 {
            for q in &query.1 {
                data.push(r.iter().zip(q).map(|(a, b)| (a - b).abs()).sum::<f32>());
            }
        }
        let mut matrix =
            ScoreMatrix::new(reference.1.len(), query.1.len(), data, CoreKind::Distance);
        matrix.ref_place_ids = reference.0;
        matrix.query_place_ids = query.0;
        matrix.name = "raw".into();
        matrix
            .write(&ctx.output_dir.join(MATRIX_FILE))
            .map_err(|e| PluginError::io(e.to_string()))
    }

    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError> {
        let path = ctx.output_dir.join(MATRIX_FILE);
        let matrix = written_matrix(&path, "raw", MatrixKind::Distance)?;
        Ok(MethodOutput::Matrices {
            matrices: vec![matrix.with_primary(true)],
        })
    }

    fn cleanup(&mut self, _ctx: &RunContext) -> Result<(), PluginError> {
        // FIXME: remove what format_data wrote, if anything. Must be idempotent.
        Ok(())
    }
}

impl TemplateBaseline {
    /// Block-averaged grid of every frame, with the frames' place ids.
    fn descriptors(
        &self,
        path: &std::path::Path,
    ) -> Result<(Vec<u32>, Vec<Vec<f32>>), PluginError> {
        let mut frames = open_frames(path)?;
        let sensor = frames.sensor();
        let (gw, gh) = (self.params.grid[0] as usize, self.params.grid[1] as usize);
        let (w, h) = (sensor.width as usize, sensor.height as usize);
        let mut buf = Vec::new();
        let mut ids = Vec::with_capacity(frames.len());
        let mut out = Vec::with_capacity(frames.len());
        for i in 0..frames.len() {
            frames
                .read_summed(i, &mut buf)
                .map_err(|e| PluginError::bad_data(e.to_string()))?;
            let mut grid = vec![0f32; gw * gh];
            for y in 0..h {
                for x in 0..w {
                    grid[(y * gh / h) * gw + x * gw / w] += buf[y * w + x] as f32;
                }
            }
            let cell = ((w * h) as f32 / (gw * gh) as f32).max(1.0);
            grid.iter_mut().for_each(|v| *v /= cell);
            ids.push(frames.place(i).id);
            out.push(grid);
        }
        Ok((ids, out))
    }
}

eventlab_plugin_api::export_baseline!(TemplateBaseline);
