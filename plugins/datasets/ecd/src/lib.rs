//! The Event Camera Dataset (Mueggler et al., IJRR 2017) as an eventlab dataset.
//!
//! Why this dataset: it is the SLAM benchmark the Event-LAB paper advertises but never
//! shipped. Each sequence is published as `<sequence>.zip` holding `events.txt` (`t x y p`,
//! t in seconds), `groundtruth.txt` (OptiTrack poses, same clock), images, IMU and
//! calibration. `describe` lists the zip (the host downloads it into the raw folder);
//! `prepare` streams the events member into the standard event file (nanoseconds, exact
//! decimal conversion) and turns the motion capture into the standard track CSV, on the
//! event clock with no offset (both start at the recording start). An unpacked copy
//! (`events.txt` and `groundtruth.txt` directly in the raw folder) is accepted as well.

pub mod params;
mod zip_member;

use eventlab_sdk::convert;
use std::path::{Path, PathBuf};

use eventlab_core::{SensorSize, TimeUnit};
use eventlab_events::EventFileMeta;
use eventlab_formats::OpenOptions;
use eventlab_groundtruth::{parse_tum, write_track_csv, TumOptions};
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts, TimeUnitName,
    TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};

pub use params::{GroundTruth, Params, SequenceParams};

/// The dataset.
pub struct EcdDataset {
    params: Params,
}

/// The standard event file written for a sequence.
const EVENTS_FILE: &str = "events.h5";
/// The standard track written for a sequence.
const TRACK_FILE: &str = "track.csv";

impl EcdDataset {
    fn sequence(&self, name: &str) -> Result<&SequenceParams, PluginError> {
        eventlab_sdk::plugin_io::lookup_sequence(&self.params.sequences, "ECD sequence", name)
    }

    fn zip_name(sequence: &str) -> String {
        format!("{sequence}.zip")
    }

    fn url(&self, file: &str) -> String {
        let base = self
            .params
            .mirror
            .as_deref()
            .unwrap_or(&self.params.base_url);
        format!("{}/{file}", base.trim_end_matches('/'))
    }

    fn sensor(&self) -> SensorSize {
        SensorSize::new(self.params.sensor[0], self.params.sensor[1])
    }

    /// Where the events come from: the zip, else an unpacked events.txt.
    fn source(&self, request: &PrepareRequest) -> Result<PathBuf, PluginError> {
        let zip = request.raw_dir.join(Self::zip_name(&request.sequence));
        let txt = request.raw_dir.join("events.txt");
        if zip.is_file() {
            Ok(zip)
        } else if txt.is_file() {
            Ok(txt)
        } else {
            Err(PluginError::missing_input(format!(
                "neither {} nor {} exists",
                zip.display(),
                txt.display()
            ))
            .with_hint(format!(
                "download {} into {} (or unpack it there)",
                self.url(&Self::zip_name(&request.sequence)),
                request.raw_dir.display()
            )))
        }
    }

    /// groundtruth.txt from the zip or the raw folder, if present.
    fn ground_truth_text(
        source: &Path,
        raw_dir: &Path,
    ) -> Result<Option<(String, PathBuf)>, PluginError> {
        if source.extension().is_some_and(|e| e == "zip") {
            let entries = eventlab_formats::zip_entries(source)
                .map_err(|e| PluginError::bad_data(e.to_string()))?;
            let Some(entry) = entries
                .iter()
                .find(|e| e.name == "groundtruth.txt" || e.name.ends_with("/groundtruth.txt"))
            else {
                return Ok(None);
            };
            let bytes = zip_member::read_member(source, entry).map_err(PluginError::bad_data)?;
            let label = PathBuf::from(format!("{}!{}", source.display(), entry.name));
            let text = String::from_utf8(bytes).map_err(|_| {
                PluginError::bad_data(format!("{} is not UTF-8 text", label.display()))
            })?;
            return Ok(Some((text, label)));
        }
        let path = raw_dir.join("groundtruth.txt");
        if !path.is_file() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PluginError::io(format!("cannot read {}: {e}", path.display())))?;
        Ok(Some((text, path)))
    }
}

impl Dataset for EcdDataset {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "ecd",
        version: env!("CARGO_PKG_VERSION"),
        description: "Event Camera Dataset (DAVIS240C, 240x180): indoor/outdoor sequences with \
                      OptiTrack ground truth, for SLAM and odometry.",
        citation: "E. Mueggler, H. Rebecq, G. Gallego, T. Delbruck, D. Scaramuzza. The \
                   event-camera dataset and simulator: Event-based data for pose estimation, \
                   visual odometry, and SLAM. IJRR 36(2):142-149, 2017.",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../ecd.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if params.event_time_unit != TimeUnitName::Ns {
            return Err(PluginError::invalid_params(format!(
                "event_time_unit must be ns (events.txt has 9 decimals of seconds), got {:?}",
                params.event_time_unit
            )));
        }
        if params.sensor[0] == 0 || params.sensor[1] == 0 {
            return Err(PluginError::invalid_params(
                "sensor must be two non-zero numbers",
            ));
        }
        if params.sequences.is_empty() {
            return Err(PluginError::invalid_params("sequences lists nothing"));
        }
        Ok(Self { params })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        let sequences = self
            .params
            .sequences
            .iter()
            .map(|(name, s)| {
                let filename = Self::zip_name(name);
                let mut notes = Vec::new();
                if s.size.is_none() && s.sha256.is_none() && s.md5.is_none() {
                    notes.push(
                        "no size or checksum is published for the zip; it is checked by its \
                         own CRC-32s while converting"
                            .to_string(),
                    );
                }
                if s.ground_truth == GroundTruth::Unknown {
                    notes.push("whether the zip holds motion capture was not checked".into());
                }
                SequenceFacts {
                    name: name.clone(),
                    description: format!("ECD sequence {name} (DAVIS240C)"),
                    files: vec![RemoteFile {
                        role: "events".into(),
                        url: self.url(&filename),
                        filename,
                        size: s.size,
                        sha256: s.sha256.clone(),
                        md5: s.md5.clone(),
                    }],
                    duration_s: None,
                    position_source: match s.ground_truth {
                        GroundTruth::Mocap => "mocap".into(),
                        GroundTruth::None => "none".into(),
                        GroundTruth::Unknown => "mocap (if present)".into(),
                    },
                    notes,
                }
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
        self.sequence(&request.sequence)?;
        let source = self.source(request)?;
        let events_path = request.out_dir.join(EVENTS_FILE);
        let stamp = convert::stamp_for(&source)?;
        if !convert::is_current(&events_path, &stamp) {
            let opts = OpenOptions::new().sensor(self.sensor());
            let reader = eventlab_formats::open(&source, &opts)
                .map_err(|e| PluginError::bad_data(e.to_string()))?;
            let meta = EventFileMeta {
                time_unit: TimeUnit::Ns,
                sensor: self.sensor(),
                camera: self.params.camera.clone(),
                source_file: stamp.source.clone(),
                source_sha256: String::new(),
            };
            convert::convert(reader, &events_path, &meta, &stamp)?;
        }
        Ok(PreparedSequence {
            events_path,
            layout: None,
            time_unit: TimeUnitName::Ns,
            sensor: self.params.sensor,
            start_offset: self.params.start_offset,
            hot_pixels_path: None,
            track: self.position_track(request)?,
            events_sha256: None,
        })
    }

    fn position_track(
        &mut self,
        request: &PrepareRequest,
    ) -> Result<Option<TrackRef>, PluginError> {
        let seq = self.sequence(&request.sequence)?.clone();
        let source = self.source(request)?;
        let Some((text, label)) = Self::ground_truth_text(&source, &request.raw_dir)? else {
            if seq.ground_truth == GroundTruth::Mocap {
                return Err(PluginError::bad_data(format!(
                    "{} holds no groundtruth.txt, but sequence {} has motion capture",
                    source.display(),
                    request.sequence
                ))
                .with_hint(
                    "the download may be incomplete or another file; delete it and fetch again",
                ));
            }
            return Ok(None);
        };
        let options = TumOptions {
            time_unit: TimeUnit::Ns,
            time_offset: 0,
            frame_name: "optitrack".into(),
        };
        let track =
            parse_tum(&text, &label, &options).map_err(|e| PluginError::bad_data(e.to_string()))?;
        let path = request.out_dir.join(TRACK_FILE);
        std::fs::create_dir_all(&request.out_dir).map_err(|e| {
            PluginError::io(format!("cannot create {}: {e}", request.out_dir.display()))
        })?;
        write_track_csv(&path, &track).map_err(|e| PluginError::io(e.to_string()))?;
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            options: serde_json::Value::Null,
        }))
    }
}

eventlab_plugin_api::export_dataset!(EcdDataset);
