//! QCR-Fast-and-Slow (Nair, Milford, Fischer, IROS 2024) as an eventlab dataset.
//!
//! Why these choices:
//! - One file per sequence: `<q|r>_<high|med|low><iteration>` maps to
//!   `<iteration>/dvs/h5/c_<h|m|l>_<qry|ref>.hdf5`. Event-LAB pointed all three brightness
//!   levels at the same file, so its "low/med/high" comparisons compared a file with itself.
//! - Events: the HDF5 is read in place through a declared layout (validated; detection as
//!   fallback); a parquet event table, or the original archives' jAER AEDAT 2.0 recording
//!   (`<stem>.aedat`), placed instead is converted to the standard file (stamped, reused).
//!   AEDAT 2.0 events are decoded as the dataset's DAVIS346 (346x260, eventlab's top-left
//!   image origin, APS/IMU words skipped) and stay on the camera's µs clock, so
//!   `odometry_time_offset` must bring the ROS-time odometry onto it.
//! - Positions: the robot's odometry parquet (`t` ROS seconds, `x`, `y` metres in `map`)
//!   becomes the standard track in microseconds on the event clock.

pub mod odometry;
pub mod params;

use eventlab_sdk::convert;
use std::path::{Path, PathBuf};

use eventlab_core::{SensorSize, TimeUnit};
use eventlab_events::{EventFileMeta, EventReader, LayoutMapping};
use eventlab_formats::{Aedat2Layout, Format, OpenOptions};
use eventlab_groundtruth::write_track_csv;
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{
    DatasetDescription, PrepareRequest, PreparedSequence, RemoteFile, SequenceFacts, TimeUnitName,
    TrackRef,
};
use eventlab_plugin_api::{Dataset, PluginError};

pub use params::{Brightness, OdometryColumns, Params, Role, SequenceParams, TimeParam};

/// The dataset.
pub struct FastSlow {
    params: Params,
}

/// The standard event file written when a parquet table is converted.
const EVENTS_FILE: &str = "events.h5";
/// The standard track written for a sequence.
const TRACK_FILE: &str = "track.csv";

impl FastSlow {
    fn sequence(&self, name: &str) -> Result<&SequenceParams, PluginError> {
        eventlab_sdk::plugin_io::lookup_sequence(
            &self.params.sequences,
            "Fast-and-Slow sequence",
            name,
        )
    }

    fn events_name(s: &SequenceParams) -> String {
        format!("{}.hdf5", s.stem())
    }

    fn events_parquet_name(s: &SequenceParams) -> String {
        format!("{}_events.parquet", s.stem())
    }

    /// The original archives' recording: `<exp>/<iter>/aedats/<stem>.aedat`.
    fn events_aedat_name(s: &SequenceParams) -> String {
        format!("{}.aedat", s.stem())
    }

    fn odometry_name(s: &SequenceParams) -> String {
        format!("{}_odom.parquet", s.stem())
    }

    fn url(&self, s: &SequenceParams, remote: &str, local: &str) -> String {
        match &self.params.mirror {
            Some(m) => format!("{}/{local}", m.trim_end_matches('/')),
            None => format!(
                "{}/{}/{remote}",
                self.params.base_url.trim_end_matches('/'),
                s.iteration
            ),
        }
    }

    fn events_url(&self, s: &SequenceParams) -> String {
        self.url(
            s,
            &format!("dvs/h5/{}.hdf5", s.stem()),
            &Self::events_name(s),
        )
    }

    fn odometry_url(&self, s: &SequenceParams) -> String {
        self.url(
            s,
            &format!("odom/{}.parquet", s.stem()),
            &Self::odometry_name(s),
        )
    }

    fn sensor(&self) -> SensorSize {
        SensorSize::new(self.params.sensor[0], self.params.sensor[1])
    }

    /// The events file and its layout (`None`: standard or detected), converting a parquet
    /// table or an AEDAT 2.0 recording; the HDF5 wins, then parquet, then AEDAT.
    fn events(
        &self,
        request: &PrepareRequest,
        s: &SequenceParams,
    ) -> Result<(PathBuf, Option<LayoutMapping>), PluginError> {
        let h5 = request.raw_dir.join(Self::events_name(s));
        if h5.is_file() {
            let declared = &self.params.events_layout;
            return match EventReader::open_with(&h5, declared) {
                Ok(_) => Ok((h5, Some(declared.clone()))),
                Err(declared_err) => match EventReader::open(&h5) {
                    Ok(_) => Ok((h5, None)),
                    Err(detect_err) => Err(PluginError::bad_data(format!(
                        "{} does not have the declared layout ({declared_err}) and no known layout \
                         was detected ({detect_err})",
                        h5.display()
                    ))
                    .with_hint("the layout was inferred, not observed: set `events_layout` to the file's datasets")),
                },
            };
        }
        let pq = request.raw_dir.join(Self::events_parquet_name(s));
        if pq.is_file() {
            let opts = OpenOptions::new()
                .format(Format::Parquet)
                .sensor(self.sensor())
                .time_unit(TimeUnit::Us);
            return self.convert_events(request, &pq, &opts);
        }
        let aedat = request.raw_dir.join(Self::events_aedat_name(s));
        if aedat.is_file() {
            // The dataset's camera is a DAVIS346Red: a header naming it (or no chip) decodes
            // with the DAVIS layout at 346x260; a header naming another chip is refused.
            let opts = OpenOptions::new()
                .format(Format::Aedat2)
                .aedat2_layout(Aedat2Layout::Davis)
                .sensor(self.sensor());
            return self.convert_events(request, &aedat, &opts);
        }
        Err(PluginError::missing_input(format!(
            "none of {}, {} or {} exists",
            h5.display(),
            pq.display(),
            aedat.display()
        ))
        .with_hint(format!(
            "download {} into {} (or place the archives' aedats/{} there)",
            self.events_url(s),
            request.raw_dir.display(),
            Self::events_aedat_name(s)
        )))
    }

    /// Converts a non-HDF5 event file to `<out_dir>/events.h5`, unless an earlier
    /// conversion of the same source is still current (its stamp matches).
    fn convert_events(
        &self,
        request: &PrepareRequest,
        source: &Path,
        opts: &OpenOptions,
    ) -> Result<(PathBuf, Option<LayoutMapping>), PluginError> {
        let out = request.out_dir.join(EVENTS_FILE);
        let stamp = convert::stamp_for(source)?;
        if !convert::is_current(&out, &stamp) {
            let reader = eventlab_formats::open(source, opts)
                .map_err(|e| PluginError::bad_data(e.to_string()))?;
            let meta = EventFileMeta {
                time_unit: TimeUnit::Us,
                sensor: self.sensor(),
                camera: self.params.camera.clone(),
                source_file: stamp.source.clone(),
                source_sha256: String::new(),
            };
            convert::convert(reader, &out, &meta, &stamp)?;
        }
        Ok((out, None))
    }

    fn open(path: &Path, layout: Option<&LayoutMapping>) -> Result<EventReader, PluginError> {
        match layout {
            Some(m) => EventReader::open_with(path, m),
            None => EventReader::open(path),
        }
        .map_err(|e| PluginError::bad_data(e.to_string()))
    }
}

impl Dataset for FastSlow {
    type Params = Params;
    const INFO: StaticInfo = StaticInfo {
        name: "fast_slow",
        version: env!("CARGO_PKG_VERSION"),
        description: "QCR-Fast-and-Slow: a robot's DAVIS346Red loops of an indoor lab at low, \
                      medium and high brightness, reference and query traversals, odometry.",
        citation:
            "G. B. Nair, M. Milford, T. Fischer. Enhancing Visual Place Recognition via Fast \
                   and Slow Adaptive Biasing in Event Cameras. IEEE/RSJ IROS 2024.",
    };
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("../fast_slow.yaml");

    fn new(params: Params) -> Result<Self, PluginError> {
        if params.sequences.is_empty() {
            return Err(PluginError::invalid_params("sequences lists nothing"));
        }
        if params.events_layout.time_unit != Some(TimeUnit::Us) {
            return Err(PluginError::invalid_params(
                "events_layout.time_unit must be us",
            ));
        }
        let mut seen = std::collections::BTreeMap::new();
        for (name, s) in &params.sequences {
            let key = (s.iteration, s.stem());
            if let Some(other) = seen.insert(key, name) {
                return Err(PluginError::invalid_params(format!(
                    "{name} and {other} point at the same file (iteration {}, {}): each sequence needs its own",
                    s.iteration,
                    s.stem()
                )));
            }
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
                description: format!("Fast-and-Slow iteration {} {}", s.iteration, s.stem()),
                files: vec![
                    RemoteFile {
                        role: "events".into(),
                        url: self.events_url(s),
                        filename: Self::events_name(s),
                        size: None,
                        sha256: None,
                        md5: None,
                    },
                    RemoteFile {
                        role: "positions".into(),
                        url: self.odometry_url(s),
                        filename: Self::odometry_name(s),
                        size: None,
                        sha256: None,
                        md5: None,
                    },
                ],
                duration_s: None,
                position_source: "odometry".into(),
                notes: vec![
                    "file paths other than iteration 1 high brightness are inferred from the \
                     archives' naming, not checked"
                        .into(),
                    "the event HDF5 layout was inferred, not observed; it is validated when prepared".into(),
                    format!(
                        "instead of the HDF5, the original archives' AEDAT 2.0 recording \
                         (Fast_Slow/{}/aedats/{} from main_experiments/Fast_Slow.tar.gz) may be placed in the \
                         raw folder; its events are on the camera clock (set odometry_time_offset)",
                        s.iteration,
                        Self::events_aedat_name(s)
                    ),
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
        let (events_path, layout) = self.events(request, &s)?;
        Self::open(&events_path, layout.as_ref())?;
        Ok(PreparedSequence {
            events_path,
            layout: layout
                .map(|m| serde_json::to_value(&m))
                .transpose()
                .map_err(PluginError::other)?,
            time_unit: TimeUnitName::Us,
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
        let odom = request.raw_dir.join(Self::odometry_name(&s));
        if !odom.is_file() {
            return Err(
                PluginError::missing_input(format!("{} does not exist", odom.display())).with_hint(
                    format!(
                        "download {} into {}",
                        self.odometry_url(&s),
                        request.raw_dir.display()
                    ),
                ),
            );
        }
        let read = odometry::read_odometry(
            &odom,
            &self.params.odometry_columns,
            self.params.odometry_time_offset.micros(),
        )
        .map_err(PluginError::bad_data)?;
        let (events_path, layout) = self.events(request, &s)?;
        let reader = Self::open(&events_path, layout.as_ref())?;
        let (e0, e1) = reader.t_range().ok_or_else(|| {
            PluginError::bad_data(format!("{} holds no events", events_path.display()))
        })?;
        let (o0, o1) = read.track.span();
        if o1 < e0 || o0 > e1 {
            return Err(PluginError::bad_data(format!(
                "the odometry in {} spans {o0}..{o1} us but the events span {e0}..{e1} us: they are not \
                 on one clock",
                odom.display()
            ))
            .with_hint(
                "set `odometry_time_offset` to the offset between the two clocks (events \
                 converted from an AEDAT 2.0 recording are on the camera's clock, µs since its \
                 timestamp reset; the odometry is ROS time)",
            ));
        }
        std::fs::create_dir_all(&request.out_dir).map_err(|e| {
            PluginError::io(format!("cannot create {}: {e}", request.out_dir.display()))
        })?;
        let path = request.out_dir.join(TRACK_FILE);
        write_track_csv(&path, &read.track).map_err(|e| PluginError::io(e.to_string()))?;
        Ok(Some(TrackRef {
            path,
            format: "standard_csv".into(),
            time_offset: None,
            options: serde_json::json!({ "dropped_repeated_times": read.dropped }),
        }))
    }
}

eventlab_plugin_api::export_dataset!(FastSlow);
