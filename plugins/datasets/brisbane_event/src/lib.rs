//! Brisbane-Event-VPR (Fischer & Milford, RA-L 2020) as an eventlab dataset.
//!
//! Why these choices:
//! - Events: the Hugging Face HDF5 copies are read in place through a declared
//!   [`LayoutMapping`] (no multi-gigabyte conversion); because their layout was never
//!   observed, `prepare` validates it when opening and falls back to eventlab's layout
//!   detection. A Zenodo ROS bag placed in the raw folder instead is converted.
//! - Positions: the GPS comes from a consumer camera; its first fix is at the traverse's
//!   `video_beginning` on the bag clock (the events' clock, Unix-epoch nanoseconds), and
//!   later fixes keep their NMEA time differences. The track is written as the standard
//!   CSV in nanoseconds on the event clock.
//! - Offsets carry units (`{value, unit}`); the start offset handed to the host is
//!   `video_beginning - first event`, relative to the first event as the API defines it
//!   (the original mixed absolute epoch seconds and relative values under one key).

pub mod params;

use eventlab_sdk::convert;
use std::path::{Path, PathBuf};

use eventlab_core::{SensorSize, TimeUnit};
use eventlab_events::{EventFileMeta, EventReader, LayoutMapping};
use eventlab_formats::OpenOptions;
use eventlab_groundtruth::{read_nmea, write_track_csv, NmeaOptions, NmeaTimeBase};
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts, TimeUnitName,
    TimeValue, TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};

pub use params::{Params, SequenceParams, TimeParam};

/// The dataset.
pub struct BrisbaneEvent {
    params: Params,
}

/// The standard event file written when a bag is converted.
const EVENTS_FILE: &str = "events.h5";
/// The standard track written for a sequence.
const TRACK_FILE: &str = "track.csv";

/// Where a sequence's events are.
enum EventsSource {
    /// The HDF5, read in place with this layout (`None`: detected).
    Hdf5(PathBuf, Option<LayoutMapping>),
    /// A ROS bag to convert.
    Bag(PathBuf),
}

impl BrisbaneEvent {
    fn sequence(&self, name: &str) -> Result<&SequenceParams, PluginError> {
        eventlab_sdk::plugin_io::lookup_sequence(
            &self.params.sequences,
            "Brisbane-Event-VPR traverse",
            name,
        )
    }

    fn events_name(s: &SequenceParams) -> String {
        format!("dvs_vpr_{}.hdf5", s.bag_stamp)
    }

    fn bag_name(s: &SequenceParams) -> String {
        format!("dvs_vpr_{}.bag", s.bag_stamp)
    }

    fn hot_pixels_name(s: &SequenceParams) -> String {
        format!("dvs_vpr_{}_hot_pixels.txt", s.bag_stamp)
    }

    fn url(&self, base: &str, file: &str, query: &str) -> String {
        match &self.params.mirror {
            Some(m) => format!("{}/{file}", m.trim_end_matches('/')),
            None => format!("{}/{file}{query}", base.trim_end_matches('/')),
        }
    }

    fn sensor(&self) -> SensorSize {
        SensorSize::new(self.params.sensor[0], self.params.sensor[1])
    }

    fn find_events(&self, s: &SequenceParams, raw_dir: &Path) -> Result<EventsSource, PluginError> {
        let h5 = raw_dir.join(Self::events_name(s));
        if h5.is_file() {
            let declared = &self.params.events_layout;
            return match EventReader::open_with(&h5, declared) {
                Ok(_) => Ok(EventsSource::Hdf5(h5, Some(declared.clone()))),
                Err(declared_err) => match EventReader::open(&h5) {
                    Ok(_) => Ok(EventsSource::Hdf5(h5, None)),
                    Err(detect_err) => Err(PluginError::bad_data(format!(
                        "{} does not have the declared layout ({declared_err}) and no known \
                         layout was detected ({detect_err})",
                        h5.display()
                    ))
                    .with_hint(
                        "the Hugging Face layout was inferred, not observed: set `events_layout` \
                         to the file's datasets (see `eventlab data info FILE`)",
                    )),
                },
            };
        }
        let bag = raw_dir.join(Self::bag_name(s));
        if bag.is_file() {
            return Ok(EventsSource::Bag(bag));
        }
        Err(PluginError::missing_input(format!(
            "neither {} nor {} exists",
            h5.display(),
            bag.display()
        ))
        .with_hint(format!(
            "download {} into {}",
            self.url(
                &self.params.events_base_url,
                &Self::events_name(s),
                "?download=true"
            ),
            raw_dir.display()
        )))
    }
}

/// `video_beginning` in nanoseconds on the bag clock, exactly.
fn video_ns(s: &SequenceParams) -> Result<i64, PluginError> {
    s.video_beginning.ticks(TimeUnit::Ns).ok_or_else(|| {
        PluginError::invalid_params(format!(
            "video_beginning {} {:?} does not fit in nanoseconds",
            s.video_beginning.value, s.video_beginning.unit
        ))
    })
}

impl Dataset for BrisbaneEvent {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "brisbane_event",
        version: env!("CARGO_PKG_VERSION"),
        description: "Brisbane-Event-VPR: six DAVIS346 drives of one ~8 km Brisbane route at \
                      different times of day, with consumer-camera GPS.",
        citation: "T. Fischer, M. Milford. Event-Based Visual Place Recognition With Ensembles \
                   of Temporal Windows. IEEE RA-L 5(4):6924-6931, 2020.",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../brisbane_event.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if params.sequences.is_empty() {
            return Err(PluginError::invalid_params("sequences lists nothing"));
        }
        if params.events_layout.time_unit.is_none() {
            return Err(PluginError::invalid_params(
                "events_layout.time_unit must be given (the files carry no unit attribute)",
            ));
        }
        for (name, s) in &params.sequences {
            if !s.video_beginning.value.is_finite() || s.video_beginning.value <= 0.0 {
                return Err(PluginError::invalid_params(format!(
                    "{name}: video_beginning must be a positive epoch time"
                )));
            }
        }
        Ok(Self { params })
    }

    fn describe(&self) -> Result<DatasetDescription, PluginError> {
        let p = &self.params;
        let sequences = p
            .sequences
            .iter()
            .map(|(name, s)| {
                let mut files = vec![
                    RemoteFile {
                        role: "events".into(),
                        url: self.url(&p.events_base_url, &Self::events_name(s), "?download=true"),
                        filename: Self::events_name(s),
                        size: s.events_size,
                        sha256: s.events_sha256.clone(),
                        md5: None,
                    },
                    RemoteFile {
                        role: "positions".into(),
                        url: self.url(&p.positions_base_url, &s.nmea, "?download=1"),
                        filename: s.nmea.clone(),
                        size: None,
                        sha256: None,
                        md5: s.nmea_md5.clone(),
                    },
                ];
                if s.hot_pixels {
                    files.push(RemoteFile {
                        role: "hot_pixels".into(),
                        url: self.url(
                            &p.events_base_url,
                            &Self::hot_pixels_name(s),
                            "?download=true",
                        ),
                        filename: Self::hot_pixels_name(s),
                        size: None,
                        sha256: None,
                        md5: None,
                    });
                }
                let mut notes = vec![
                    "the event HDF5's internal layout was inferred, not observed; it is \
                     validated when prepared"
                        .to_string(),
                    "no size or checksum is published for the event HDF5".to_string(),
                ];
                if let Some(alt) = s.video_beginning_alt {
                    notes.push(format!(
                        "sparse-event-vpr used video_beginning {} {:?} instead of {} {:?}",
                        alt.value, alt.unit, s.video_beginning.value, s.video_beginning.unit
                    ));
                }
                SequenceFacts {
                    name: name.clone(),
                    description: format!("Brisbane-Event-VPR {name} (bag {})", s.bag_stamp),
                    files,
                    duration_s: None,
                    position_source: "nmea".into(),
                    notes,
                }
            })
            .collect();
        Ok(DatasetDescription {
            camera: p.camera.clone(),
            sensor: p.sensor,
            licence: p.licence.clone(),
            sequences,
        })
    }

    fn prepare(&mut self, request: &PrepareRequest) -> Result<PreparedSequence, PluginError> {
        let s = self.sequence(&request.sequence)?.clone();
        let (events_path, layout) = match self.find_events(&s, &request.raw_dir)? {
            EventsSource::Hdf5(path, layout) => (path, layout),
            EventsSource::Bag(bag) => {
                let out = request.out_dir.join(EVENTS_FILE);
                let stamp = convert::stamp_for(&bag)?;
                if !convert::is_current(&out, &stamp) {
                    let opts = OpenOptions::new()
                        .topic(self.params.bag_topic.clone())
                        .sensor(self.sensor());
                    let reader = eventlab_formats::open(&bag, &opts)
                        .map_err(|e| PluginError::bad_data(e.to_string()))?;
                    let meta = EventFileMeta {
                        time_unit: TimeUnit::Ns,
                        sensor: self.sensor(),
                        camera: self.params.camera.clone(),
                        source_file: stamp.source.clone(),
                        source_sha256: String::new(),
                    };
                    convert::convert(reader, &out, &meta, &stamp)?;
                }
                (out, None)
            }
        };
        let reader = match &layout {
            Some(m) => EventReader::open_with(&events_path, m),
            None => EventReader::open(&events_path),
        }
        .map_err(|e| PluginError::bad_data(e.to_string()))?;
        if reader.meta().time_unit != TimeUnit::Ns {
            return Err(PluginError::bad_data(format!(
                "{} has timestamps in {}, but Brisbane-Event-VPR's offsets are on the ROS \
                 clock in nanoseconds",
                events_path.display(),
                reader.meta().time_unit
            )));
        }
        let (t_first, t_last) = reader.t_range().ok_or_else(|| {
            PluginError::bad_data(format!("{} holds no events", events_path.display()))
        })?;
        let video_ns = video_ns(&s)?;
        if video_ns > t_last {
            return Err(PluginError::bad_data(format!(
                "{}: the video of {} begins at {video_ns} ns, after the last event ({t_last} ns): \
                 the file is not this traverse or not on the ROS clock",
                events_path.display(),
                request.sequence
            )));
        }
        let start_offset = TimeValue {
            value: video_ns.saturating_sub(t_first).max(0) as f64,
            unit: TimeUnitName::Ns,
        };
        let hot = request.raw_dir.join(Self::hot_pixels_name(&s));
        Ok(PreparedSequence {
            events_path,
            layout: layout
                .map(|m| serde_json::to_value(&m))
                .transpose()
                .map_err(PluginError::other)?,
            time_unit: TimeUnitName::Ns,
            sensor: self.params.sensor,
            start_offset: Some(start_offset),
            hot_pixels_path: (s.hot_pixels && hot.is_file()).then_some(hot),
            track: self.position_track(request)?,
            events_sha256: None,
        })
    }

    fn position_track(
        &mut self,
        request: &PrepareRequest,
    ) -> Result<Option<TrackRef>, PluginError> {
        let s = self.sequence(&request.sequence)?.clone();
        let nmea = request.raw_dir.join(&s.nmea);
        if !nmea.is_file() {
            return Err(
                PluginError::missing_input(format!("{} does not exist", nmea.display())).with_hint(
                    format!(
                        "download {} into {}",
                        self.url(&self.params.positions_base_url, &s.nmea, "?download=1"),
                        request.raw_dir.display()
                    ),
                ),
            );
        }
        let time_base = NmeaTimeBase::RelativeToFirstFix {
            first_fix_at: video_ns(&s)?,
        };
        let options = NmeaOptions {
            time_unit: TimeUnit::Ns,
            time_base,
            origin: None,
            strict: false,
        };
        let (track, report) =
            read_nmea(&nmea, &options).map_err(|e| PluginError::bad_data(e.to_string()))?;
        std::fs::create_dir_all(&request.out_dir).map_err(|e| {
            PluginError::io(format!("cannot create {}: {e}", request.out_dir.display()))
        })?;
        let path = request.out_dir.join(TRACK_FILE);
        write_track_csv(&path, &track).map_err(|e| PluginError::io(e.to_string()))?;
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            // What the log held, so skipped or corrupt lines are visible in the results.
            options: serde_json::json!({ "nmea": report }),
        }))
    }
}

eventlab_plugin_api::export_dataset!(BrisbaneEvent);
