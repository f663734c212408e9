//! QCR-Event-VPR (Fischer & Milford, RA-L 2022) as an eventlab dataset.
//!
//! Why these choices:
//! - Events: the Hugging Face HDF5 copies are read in place through a declared
//!   [`LayoutMapping`], validated when opened (their layout was inferred, not observed),
//!   with eventlab's layout detection as the fallback.
//! - Positions: there is no GPS, only hand-timed landmark knots. They become a
//!   route-percent track (`t_ns,route_pct`, standard CSV) on the event clock; every landmark
//!   gets one percentage for all traverses (from a reference traverse), which the original
//!   did not do (its interpolation reduced to `100 t / t_last`).
//! - Offsets carry units; the two traverses without a published offset say so (`null`)
//!   instead of failing with a KeyError as the original did.

pub mod params;

use std::path::PathBuf;

use eventlab_core::TimeUnit;
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_groundtruth::{knot_percents_from_times, knot_track, write_track_csv};
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts, TimeUnitName,
    TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};

pub use params::{KnotOrigin, Params, SequenceParams, TimeParam};

/// The dataset.
pub struct QcrEvent {
    params: Params,
    /// Route percentage of each landmark (from the reference traverse).
    knot_percents: Vec<f64>,
}

/// The standard track written for a sequence.
const TRACK_FILE: &str = "track.csv";

/// A sequence's events file as found.
struct OpenedEvents {
    path: PathBuf,
    /// The declared layout, or `None` when detection had to find it.
    layout: Option<LayoutMapping>,
    /// First and last timestamp (ns).
    t_range: (i64, i64),
}

impl QcrEvent {
    fn sequence(&self, name: &str) -> Result<&SequenceParams, PluginError> {
        eventlab_sdk::plugin_io::lookup_sequence(
            &self.params.sequences,
            "QCR-Event-VPR traverse",
            name,
        )
    }

    fn file_name(s: &SequenceParams) -> String {
        format!("{}.hdf5", s.stamp)
    }

    fn url(&self, file: &str) -> String {
        match &self.params.mirror {
            Some(m) => format!("{}/{file}", m.trim_end_matches('/')),
            None => format!(
                "{}/{file}?download=true",
                self.params.events_base_url.trim_end_matches('/')
            ),
        }
    }

    /// The events file, opened and checked.
    fn open_events(
        &self,
        request: &PrepareRequest,
        s: &SequenceParams,
    ) -> Result<OpenedEvents, PluginError> {
        let path = request.raw_dir.join(Self::file_name(s));
        if !path.is_file() {
            return Err(
                PluginError::missing_input(format!("{} does not exist", path.display())).with_hint(
                    format!(
                        "download {} into {}",
                        self.url(&Self::file_name(s)),
                        request.raw_dir.display()
                    ),
                ),
            );
        }
        let declared = &self.params.events_layout;
        let (reader, layout) = match EventReader::open_with(&path, declared) {
            Ok(r) => (r, Some(declared.clone())),
            Err(declared_err) => match EventReader::open(&path) {
                Ok(r) => (r, None),
                Err(detect_err) => return Err(PluginError::bad_data(format!(
                    "{} does not have the declared layout ({declared_err}) and no known layout \
                         was detected ({detect_err})",
                    path.display()
                ))
                .with_hint(
                    "the Hugging Face layout was inferred, not observed: set `events_layout` to \
                         the file's datasets (see `eventlab data info FILE`)",
                )),
            },
        };
        if reader.meta().time_unit != TimeUnit::Ns {
            return Err(PluginError::bad_data(format!(
                "{} has timestamps in {}; this plugin declares nanoseconds",
                path.display(),
                reader.meta().time_unit
            )));
        }
        let range = reader
            .t_range()
            .ok_or_else(|| PluginError::bad_data(format!("{} holds no events", path.display())))?;
        Ok(OpenedEvents {
            path,
            layout,
            t_range: range,
        })
    }
}

impl Dataset for QcrEvent {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "qcr_event",
        version: env!("CARGO_PKG_VERSION"),
        description: "QCR-Event-VPR: seven indoor traverses of a robot with a side-facing \
                      DAVIS346, hand-timed landmarks as ground truth.",
        citation: "T. Fischer, M. Milford. How Many Events Do You Need? Event-Based Visual Place \
                   Recognition Using Sparse But Varying Pixels. IEEE RA-L 7(4):12275-12282, 2022.",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../qcr_event.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        let reference = params
            .sequences
            .get(&params.knot_percents_reference)
            .ok_or_else(|| {
                PluginError::invalid_params(format!(
                    "knot_percents_reference {:?} is not a sequence",
                    params.knot_percents_reference
                ))
            })?;
        let knot_percents = knot_percents_from_times(&reference.knot_times_s).map_err(|e| {
            PluginError::invalid_params(format!("{}: {e}", params.knot_percents_reference))
        })?;
        for (name, s) in &params.sequences {
            if s.knot_times_s.len() != knot_percents.len() {
                return Err(PluginError::invalid_params(format!(
                    "{name} has {} knot times, the reference has {}",
                    s.knot_times_s.len(),
                    knot_percents.len()
                )));
            }
            if let Some(off) = s.start_offset {
                if !(off.value.is_finite() && off.value >= 0.0) {
                    return Err(PluginError::invalid_params(format!(
                        "{name}: start_offset must be >= 0"
                    )));
                }
            }
        }
        if params.events_layout.time_unit != Some(TimeUnit::Ns) {
            return Err(PluginError::invalid_params(
                "events_layout.time_unit must be ns",
            ));
        }
        Ok(Self {
            params,
            knot_percents,
        })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        let sequences = self
            .params
            .sequences
            .iter()
            .map(|(name, s)| {
                let mut notes = vec![
                    "the event HDF5's internal layout was inferred, not observed; it is validated \
                     when prepared"
                        .to_string(),
                ];
                if s.start_offset.is_none() {
                    notes.push(
                        "no start offset is published; frames start at the first event".into(),
                    );
                }
                if s.size.is_none() && s.sha256.is_none() {
                    notes.push("no size or checksum is published for the HDF5".into());
                }
                SequenceFacts {
                    name: name.clone(),
                    description: format!("QCR-Event-VPR {name} (recording {})", s.stamp),
                    files: vec![RemoteFile {
                        role: "events".into(),
                        url: self.url(&Self::file_name(s)),
                        filename: Self::file_name(s),
                        size: s.size,
                        sha256: s.sha256.clone(),
                        md5: None,
                    }],
                    duration_s: s.knot_times_s.last().copied(),
                    position_source: "knots".into(),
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
        let s = self.sequence(&request.sequence)?.clone();
        let opened = self.open_events(request, &s)?;
        Ok(PreparedSequence {
            events_path: opened.path,
            layout: opened
                .layout
                .map(|m| serde_json::to_value(&m))
                .transpose()
                .map_err(PluginError::other)?,
            time_unit: TimeUnitName::Ns,
            sensor: self.params.sensor,
            start_offset: s.start_offset.map(TimeParam::to_time_value),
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
        let (t_first, t_last) = self.open_events(request, &s)?.t_range;
        let offset_ns = match (self.params.knot_origin, s.start_offset) {
            (KnotOrigin::StartOffset, Some(off)) => off.ticks(TimeUnit::Ns).ok_or_else(|| {
                PluginError::invalid_params(format!(
                    "start_offset {} {:?} does not fit in nanoseconds",
                    off.value, off.unit
                ))
            })?,
            _ => 0,
        };
        let origin = t_first.saturating_add(offset_ns);
        if origin > t_last {
            return Err(PluginError::bad_data(format!(
                "{}: the start offset ({offset_ns} ns) lies after the last event",
                request.sequence
            )));
        }
        let track = knot_track(&s.knot_times_s, &self.knot_percents, TimeUnit::Ns, origin)
            .map_err(|e| PluginError::bad_data(format!("{}: {e}", request.sequence)))?;
        std::fs::create_dir_all(&request.out_dir).map_err(|e| {
            PluginError::io(format!("cannot create {}: {e}", request.out_dir.display()))
        })?;
        let path = request.out_dir.join(TRACK_FILE);
        write_track_csv(&path, &track).map_err(|e| PluginError::io(e.to_string()))?;
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            options: serde_json::json!({ "tolerance_route_pct": self.params.gt_tolerance_route_pct }),
        }))
    }
}

eventlab_plugin_api::export_dataset!(QcrEvent);
