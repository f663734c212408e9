//! The dataset plugin: eventlab's `synthetic` dataset through the plugin API.
//!
//! Sequences are the traverses of the configuration (the embedded `synthetic.yaml`, merged
//! by the host with the user's overrides). Preparing a sequence generates it into the
//! host's output folder, or reuses an earlier generation with identical parameters (see
//! [`crate::output`]); there is nothing to download.

use crate::motion::Drive;
use crate::output::{generate, GeneratedTraverse};
use crate::params::{SyntheticConfig, EMBEDDED_YAML};
use crate::route::Route;
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, SequenceFacts, TimeUnitName, TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};

/// The `synthetic` dataset.
pub struct SyntheticDataset {
    config: SyntheticConfig,
}

impl SyntheticDataset {
    fn sensor(&self) -> [u16; 2] {
        [
            self.config.defaults.camera.width,
            self.config.defaults.camera.height,
        ]
    }

    /// Generates (or reuses) the traverse a request names, on a pool of the requested size
    /// (the output does not depend on the number of threads).
    fn generated(&self, request: &PrepareRequest) -> Result<GeneratedTraverse, PluginError> {
        let name = request.sequence.as_str();
        if !self.config.traverses.contains_key(name) {
            return Err(eventlab_sdk::plugin_io::unknown_sequence(
                "synthetic sequence",
                name,
                self.config.names().iter().map(String::as_str),
            ));
        }
        let params = self
            .config
            .traverse(name)
            .map_err(|e| PluginError::invalid_params(e.to_string()))?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(request.threads.max(1))
            .build()
            .map_err(|e| {
                PluginError::other(format!(
                    "cannot start {} worker threads: {e}",
                    request.threads
                ))
            })?;
        pool.install(|| generate(name, &params, &request.out_dir))
            .map_err(|e| match e {
                crate::output::GenerateError::Params(p) => {
                    PluginError::invalid_params(p.to_string())
                }
                other => PluginError::io(other.to_string()),
            })
    }
}

fn track_ref(g: &GeneratedTraverse) -> TrackRef {
    TrackRef {
        path: g.track_path.clone(),
        format: "standard_csv".into(),
        time_offset: None,
        options: Default::default(),
    }
}

impl Dataset for SyntheticDataset {
    type Params = SyntheticConfig;
    const INFO: StaticInfo = StaticInfo {
        name: "synthetic",
        version: env!("CARGO_PKG_VERSION"),
        description: "Built-in synthetic VPR dataset: a simulated event camera driving a procedural 1 km street \
                      (day, day2, fast, slow, night); generated offline in seconds, exact positions.",
        citation: "eventlab synthetic dataset (generated; no publication)",
    };
    const DEFAULT_PARAMS_YAML: &'static str = EMBEDDED_YAML;

    fn new(params: SyntheticConfig) -> Result<Self, PluginError> {
        params
            .check("synthetic parameters")
            .map_err(|e| PluginError::invalid_params(e.to_string()))?;
        Ok(Self { config: params })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        let mut sequences = Vec::new();
        for name in self.config.names() {
            let p = self
                .config
                .traverse(&name)
                .map_err(|e| PluginError::invalid_params(e.to_string()))?;
            // Planning the drive is cheap (no rendering) and gives the exact duration.
            let duration_s =
                Drive::plan(&p, Route::generate(p.seed, p.route_length_m)).duration_us() / 1e6;
            sequences.push(SequenceFacts {
                name: name.clone(),
                description: p.description.clone(),
                files: Vec::new(),
                duration_s: Some(duration_s),
                position_source: "standard_csv".into(),
                notes: vec![
                    format!(
                        "generated locally (seed {}, noise seed {}); positions are the simulated camera's exact track",
                        p.seed, p.noise_seed
                    ),
                    format!("route {} m, nominal speed {} m/s", p.route_length_m, p.motion.speed_mps),
                ],
            });
        }
        Ok(DatasetDescription {
            camera: self.config.dataset.camera.clone(),
            sensor: self.sensor(),
            licence: "CC0-1.0 (generated data)".into(),
            sequences,
        })
    }

    fn prepare(&mut self, request: &PrepareRequest) -> Result<PreparedSequence, PluginError> {
        let g = self.generated(request)?;
        Ok(PreparedSequence {
            events_path: g.events_path.clone(),
            layout: None,
            time_unit: TimeUnitName::Us,
            sensor: self.sensor(),
            start_offset: None,
            hot_pixels_path: None,
            track: Some(track_ref(&g)),
            events_sha256: Some(g.metadata.events_sha256.clone()),
        })
    }

    fn position_track(
        &mut self,
        request: &PrepareRequest,
    ) -> Result<Option<TrackRef>, PluginError> {
        Ok(Some(track_ref(&self.generated(request)?)))
    }
}

eventlab_plugin_api::export_dataset!(SyntheticDataset);

#[cfg(test)]
mod tests {
    use super::*;
    use eventlab_plugin_api::ErrorCode;

    #[test]
    fn describe_lists_every_traverse_with_its_duration() {
        let ds = SyntheticDataset::new(SyntheticConfig::embedded().unwrap()).unwrap();
        let d = ds.describe().unwrap();
        let names: Vec<&str> = d.sequences.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["day", "day2", "fast", "night", "slow"]);
        assert_eq!(d.sensor, [160, 120]);
        let secs = |n: &str| {
            d.sequences
                .iter()
                .find(|s| s.name == n)
                .and_then(|s| s.duration_s)
                .unwrap()
        };
        assert!(secs("fast") < secs("day") && secs("day") < secs("slow"));
        assert!(d.sequences.iter().all(|s| s.files.is_empty()));
    }

    #[test]
    fn inconsistent_parameters_are_invalid_params_errors() {
        let mut cfg = SyntheticConfig::embedded().unwrap();
        cfg.reference = "dusk".into();
        let e = SyntheticDataset::new(cfg).err().unwrap();
        assert_eq!(e.code, ErrorCode::INVALID_PARAMS);
        assert!(e.message().contains("dusk"), "{}", e.message());
        let mut cfg = SyntheticConfig::embedded().unwrap();
        cfg.traverses
            .insert("tiny".into(), serde_json::json!({"camera": {"width": 80}}));
        let e = SyntheticDataset::new(cfg).err().unwrap();
        assert!(
            e.message().contains("tiny") && e.message().contains("sensor"),
            "{}",
            e.message()
        );
    }

    #[test]
    fn an_unknown_sequence_is_refused_with_the_known_names() {
        let mut ds = SyntheticDataset::new(SyntheticConfig::embedded().unwrap()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let req = PrepareRequest {
            sequence: "dusk".into(),
            raw_dir: dir.path().join("raw"),
            out_dir: dir.path().join("out"),
            cache_dir: dir.path().join("cache"),
            threads: 1,
        };
        let e = ds.prepare(&req).err().unwrap();
        assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
        assert!(e.hint().unwrap_or_default().contains("night"));
        assert!(!dir.path().join("out").exists());
    }
}
