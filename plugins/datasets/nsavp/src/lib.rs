//! NSAVP (UMich/Ford) as an eventlab dataset.
//!
//! Why these choices: NSAVP's event files are HDF5 in a layout eventlab reads in place
//! (`LayoutMapping` declared in `nsavp.yaml`, gzip + shuffle handled by libhdf5), so nothing
//! is converted. The Applanix poses are ECEF metres on the events' TAI clock; they become
//! local East-North-Up metres around the first pose, written as the standard track CSV (the
//! original compared raw ECEF x and y, which mixes the vertical into the distance).

use std::collections::BTreeMap;
use std::path::PathBuf;

use eventlab_core::TimeUnit;
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_groundtruth::{read_hdf5_poses, write_track_csv, Hdf5Frame, Hdf5PoseSpec};
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts, TimeUnitName,
    TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};
use serde::{Deserialize, Serialize};

/// Every key of `nsavp.yaml`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Camera model.
    pub camera: String,
    /// Sensor width and height.
    pub sensor: [u16; 2],
    /// Licence of the data.
    pub licence: String,
    /// How to cite the dataset.
    pub citation: String,
    /// Deep Blue download folder (`<base_url>/<id>`).
    pub base_url: String,
    /// A mirror folder URL (`<mirror>/<file name>`); `null` for none.
    pub mirror: Option<String>,
    /// The event HDF5 layout (eventlab-events' `LayoutMapping`).
    #[schemars(with = "serde_json::Value")]
    pub events_layout: LayoutMapping,
    /// Pose timestamps dataset (TAI ns).
    pub poses_time_dataset: String,
    /// Pose positions dataset (N x 3 ECEF metres).
    pub poses_position_dataset: String,
    /// The sequences.
    pub sequences: BTreeMap<String, SequenceParams>,
}

/// One sequence.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SequenceParams {
    /// Deep Blue id of the (left) DVXplorer event file.
    pub events_id: String,
    /// Deep Blue id of the Applanix pose file.
    pub poses_id: String,
}

/// The dataset.
pub struct Nsavp {
    params: Params,
}

/// The standard track written for a sequence.
const TRACK_FILE: &str = "track.csv";

impl Nsavp {
    fn sequence(&self, name: &str) -> Result<&SequenceParams, PluginError> {
        eventlab_sdk::plugin_io::lookup_sequence(&self.params.sequences, "NSAVP sequence", name)
    }

    fn events_name(seq: &str) -> String {
        format!("{seq}_dvxplorer_left.h5")
    }

    fn poses_name(seq: &str) -> String {
        format!("{seq}_applanix.h5")
    }

    fn url(&self, id: &str, file: &str) -> String {
        match &self.params.mirror {
            Some(m) => format!("{}/{file}", m.trim_end_matches('/')),
            None => format!("{}/{id}", self.params.base_url.trim_end_matches('/')),
        }
    }

    fn input(
        &self,
        request: &PrepareRequest,
        file: String,
        id: &str,
    ) -> Result<PathBuf, PluginError> {
        let path = request.raw_dir.join(&file);
        if path.is_file() {
            Ok(path)
        } else {
            Err(
                PluginError::missing_input(format!("{} does not exist", path.display())).with_hint(
                    format!(
                        "download {} and save it as {}",
                        self.url(id, &file),
                        path.display()
                    ),
                ),
            )
        }
    }
}

impl Dataset for Nsavp {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "nsavp",
        version: env!("CARGO_PKG_VERSION"),
        description: "NSAVP: urban drives of a car with stereo DVXplorer event cameras \
                      (640x480) and Applanix ground truth, same route forward/reverse at \
                      afternoon, sunset and night.",
        citation:
            "S. Carmichael, A. Buchan, M. Ramanagopal, R. Ravi, R. Vasudevan, K. A. Skinner. \
                   Dataset and Benchmark: Novel Sensors for Autonomous Vehicle Perception. \
                   https://umautobots.github.io/nsavp",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../nsavp.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if params.sequences.is_empty() {
            return Err(PluginError::invalid_params("sequences lists nothing"));
        }
        if params.events_layout.time_unit != Some(TimeUnit::Ns) {
            return Err(PluginError::invalid_params(
                "events_layout.time_unit must be ns (TAI nanoseconds)",
            ));
        }
        Ok(Self { params })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        let sequences = self
            .params
            .sequences
            .iter()
            .map(|(name, s)| SequenceFacts {
                name: name.clone(),
                description: format!("NSAVP {name}, left DVXplorer"),
                files: vec![
                    RemoteFile {
                        role: "events".into(),
                        url: self.url(&s.events_id, &Self::events_name(name)),
                        filename: Self::events_name(name),
                        size: None,
                        sha256: None,
                        md5: None,
                    },
                    RemoteFile {
                        role: "positions".into(),
                        url: self.url(&s.poses_id, &Self::poses_name(name)),
                        filename: Self::poses_name(name),
                        size: None,
                        sha256: None,
                        md5: None,
                    },
                ],
                duration_s: None,
                position_source: "ecef".into(),
                notes: vec![
                    "the events id is taken to be the left DVXplorer file (not stated upstream)"
                        .into(),
                    "no size or checksum is published with the Deep Blue ids".into(),
                ],
            })
            .collect();
        Ok(DatasetDescription {
            camera: self.params.camera.clone(),
            sensor: self.params.sensor,
            licence: self.params.licence.clone(),
            sequences,
        })
    }

    fn prepare(&mut self, request: &PrepareRequest) -> Result<PreparedSequence, PluginError> {
        let s = self.sequence(&request.sequence)?.clone();
        let events_path =
            self.input(request, Self::events_name(&request.sequence), &s.events_id)?;
        let reader = EventReader::open_with(&events_path, &self.params.events_layout)
            .map_err(|e| PluginError::bad_data(e.to_string()))?;
        if reader.is_empty() {
            return Err(PluginError::bad_data(format!(
                "{} holds no events",
                events_path.display()
            )));
        }
        Ok(PreparedSequence {
            events_path,
            layout: Some(
                serde_json::to_value(&self.params.events_layout).map_err(PluginError::other)?,
            ),
            time_unit: TimeUnitName::Ns,
            sensor: self.params.sensor,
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
        let s = self.sequence(&request.sequence)?.clone();
        let poses = self.input(request, Self::poses_name(&request.sequence), &s.poses_id)?;
        let spec = Hdf5PoseSpec {
            time_dataset: self.params.poses_time_dataset.clone(),
            time_unit_in_file: TimeUnit::Ns,
            time_unit: TimeUnit::Ns,
            time_offset: 0,
            position_dataset: self.params.poses_position_dataset.clone(),
            frame: Hdf5Frame::Ecef,
            origin: None,
        };
        let track =
            read_hdf5_poses(&poses, &spec).map_err(|e| PluginError::bad_data(e.to_string()))?;
        std::fs::create_dir_all(&request.out_dir).map_err(|e| {
            PluginError::io(format!("cannot create {}: {e}", request.out_dir.display()))
        })?;
        let path = request.out_dir.join(TRACK_FILE);
        write_track_csv(&path, &track).map_err(|e| PluginError::io(e.to_string()))?;
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            options: serde_json::Value::Null,
        }))
    }
}

eventlab_plugin_api::export_dataset!(Nsavp);
