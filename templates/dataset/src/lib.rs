//! The template dataset: what `eventlab new-plugin dataset <name>` copies.
//!
//! A complete, working dataset so a freshly generated plugin passes `eventlab test-plugin
//! <name>` unchanged: two tiny sequences (`reference`, `query`) of a bright bar sweeping a
//! 64x48 sensor while the camera moves along a straight line, written in the standard event
//! format with a standard position track. A real dataset instead lists its files in
//! `describe` (the host downloads and verifies them) and converts them in `prepare`.

use std::path::Path;

use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, SequenceFacts, TimeUnitName, TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};
use eventlab_sdk::core::{atomic, EventChunk, SensorSize, TimeUnit};
use eventlab_sdk::events::{EventFileMeta, StandardWriter};
use eventlab_sdk::plugin_io::unknown_sequence;
use serde::{Deserialize, Serialize};

/// Parameters, with defaults from `template.yaml`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Seconds of events per sequence.
    pub duration_s: f64,
}

/// The dataset.
pub struct TemplateDataset {
    params: Params,
}

const SENSOR: SensorSize = SensorSize::new(64, 48);
// FIXME: your dataset's sequences.
const SEQUENCES: [&str; 2] = ["reference", "query"];
/// Camera speed along x, metres per second.
const SPEED_M_S: f64 = 5.0;

impl Dataset for TemplateDataset {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "template",
        version: env!("CARGO_PKG_VERSION"),
        // FIXME: what the dataset is, and how to cite it.
        description: "Template dataset: a bar sweeping a tiny sensor, generated on the fly.",
        citation: "eventlab template (no publication)",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../template.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if !(params.duration_s > 0.0 && params.duration_s <= 600.0) {
            return Err(PluginError::invalid_params(format!(
                "duration_s must be in (0, 600], got {}",
                params.duration_s
            )));
        }
        Ok(Self { params })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        Ok(DatasetDescription {
            camera: "simulated".into(),
            sensor: [SENSOR.width, SENSOR.height],
            licence: "CC0-1.0".into(),
            sequences: SEQUENCES
                .iter()
                .map(|name| SequenceFacts {
                    name: (*name).into(),
                    description: format!("generated sequence {name}"),
                    files: Vec::new(), // FIXME: RemoteFile entries the host downloads.
                    duration_s: Some(self.params.duration_s),
                    position_source: "standard_csv".into(),
                    notes: Vec::new(),
                })
                .collect(),
        })
    }

    fn prepare(&mut self, request: &PrepareRequest) -> Result<PreparedSequence, PluginError> {
        let seed = sequence_index(&request.sequence)? as u64;
        let events_path = request.out_dir.join("events.h5");
        if !events_path.exists() {
            // FIXME: convert the files the host fetched into request.raw_dir instead.
            write_events(&events_path, self.params.duration_s, seed)?;
        }
        Ok(PreparedSequence {
            events_path,
            layout: None,
            time_unit: TimeUnitName::Us,
            sensor: [SENSOR.width, SENSOR.height],
            start_offset: None,
            hot_pixels_path: None,
            track: self.position_track(request)?,
            events_sha256: None,
        })
    }

    fn position_track(
        &mut self,
        request: &PrepareRequest,
    ) -> Result<Option<TrackRef>, PluginError> {
        sequence_index(&request.sequence)?;
        let path = request.out_dir.join("track.csv");
        if !path.exists() {
            let mut text = String::from("t_us,x_m,y_m,z_m\n");
            let steps = (self.params.duration_s * 10.0).ceil() as i64;
            for k in 0..=steps {
                let t_s = k as f64 / 10.0;
                text.push_str(&format!(
                    "{},{:.3},0,0\n",
                    (t_s * 1e6) as i64,
                    t_s * SPEED_M_S
                ));
            }
            atomic::write_bytes(&path, text.as_bytes())
                .map_err(|e| PluginError::io(e.to_string()))?;
        }
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            options: Default::default(),
        }))
    }
}

fn sequence_index(name: &str) -> Result<usize, PluginError> {
    SEQUENCES
        .iter()
        .position(|s| *s == name)
        .ok_or_else(|| unknown_sequence("sequence", name, SEQUENCES))
}

/// A bar whose column follows the camera position, with a little deterministic jitter.
fn write_events(path: &Path, duration_s: f64, seed: u64) -> Result<(), PluginError> {
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: "simulated".into(),
        source_file: "generated".into(),
        source_sha256: String::new(),
    };
    let io = |e: &dyn std::fmt::Display| PluginError::io(format!("{}: {e}", path.display()));
    let mut writer = StandardWriter::create(path, &meta).map_err(|e| io(&e))?;
    let mut chunk = EventChunk::default();
    let total_us = (duration_s * 1e6) as i64;
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    for t in (0..total_us).step_by(200) {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = ((t / 20_000) % SENSOR.width as i64) as u16;
        let y = ((state >> 33) % SENSOR.height as u64) as u16;
        chunk.push(t, x, y, ((state >> 20) & 1) as u8);
    }
    writer.append(&chunk).map_err(|e| io(&e))?;
    writer.finish().map_err(|e| io(&e))?;
    Ok(())
}

eventlab_plugin_api::export_dataset!(TemplateDataset);
