//! Odometry or pose tables in CSV with configurable columns.
//!
//! Datasets export poses in many table layouts (QCR-Fast-and-Slow's `{t, x, y}` in ROS
//! seconds, GNSS logs with latitude/longitude, ECEF dumps). [`CsvPoseSpec`] names the time
//! column and its unit (never guessed), the position columns and their frame; the reader
//! converts to a [`PositionTrack`] in the event clock. Geodetic and ECEF positions become ENU
//! around the first row (or a given origin).

use std::path::Path;

use eventlab_core::TimeUnit;
use serde::{Deserialize, Serialize};

use crate::error::GtError;
use crate::geo::{ecef_to_enu, ecef_to_geodetic, geodetic_to_enu, Geodetic};
use crate::ticks::parse_ticks;
use crate::track::{MetricFrame, PositionTrack, TrackPositions};

/// A column by header name or by 0-based index.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CsvColumn {
    /// 0-based index.
    Index(usize),
    /// Header name (needs `has_header`).
    Name(String),
}

/// Which columns hold the position, and in which frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CsvPositions {
    /// Metres in a local frame; a missing z is 0.
    Local {
        /// x column.
        x: CsvColumn,
        /// y column.
        y: CsvColumn,
        /// Optional z column.
        z: Option<CsvColumn>,
        /// The frame's name.
        frame_name: String,
    },
    /// ECEF metres.
    Ecef {
        /// x column.
        x: CsvColumn,
        /// y column.
        y: CsvColumn,
        /// z column.
        z: CsvColumn,
    },
    /// WGS84 degrees, optional ellipsoidal height in metres.
    Geodetic {
        /// Latitude column.
        lat: CsvColumn,
        /// Longitude column.
        lon: CsvColumn,
        /// Optional height column.
        height: Option<CsvColumn>,
    },
}

/// How to read a pose CSV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CsvPoseSpec {
    /// Field separator (`,`, `;`, `\t`, or `' '` for any whitespace run).
    pub delimiter: char,
    /// Whether the first non-comment line is a header.
    pub has_header: bool,
    /// The time column.
    pub time: CsvColumn,
    /// Unit of the values in the time column (decimals allowed: `1629361542.25` s).
    pub time_unit_in_file: TimeUnit,
    /// Unit of the track's times.
    pub time_unit: TimeUnit,
    /// Added to every time (ticks of `time_unit`) to reach the event clock.
    pub time_offset: i64,
    /// Position columns and frame.
    pub positions: CsvPositions,
    /// ENU origin for ECEF/geodetic positions; `None` uses the first row.
    pub origin: Option<Geodetic>,
}

/// Reads a pose CSV.
pub fn read_pose_csv(path: &Path, spec: &CsvPoseSpec) -> Result<PositionTrack, GtError> {
    let text = std::fs::read_to_string(path).map_err(|e| GtError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    parse_pose_csv(&text, path, spec)
}

fn split(line: &str, delimiter: char) -> Vec<&str> {
    if delimiter == ' ' {
        line.split_whitespace().collect()
    } else {
        line.split(delimiter).map(str::trim).collect()
    }
}

/// Parses pose CSV text (`path` only names it in errors).
pub fn parse_pose_csv(
    text: &str,
    path: &Path,
    spec: &CsvPoseSpec,
) -> Result<PositionTrack, GtError> {
    let bad = |reason: String| GtError::BadFile {
        path: path.to_path_buf(),
        reason,
    };
    let mut header: Option<Vec<String>> = None;
    let mut resolved: Option<Vec<usize>> = None;
    let mut t = Vec::new();
    let mut cols: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let wanted: Vec<Option<&CsvColumn>> = match &spec.positions {
        CsvPositions::Local { x, y, z, .. } => vec![Some(x), Some(y), z.as_ref()],
        CsvPositions::Ecef { x, y, z } => vec![Some(x), Some(y), Some(z)],
        CsvPositions::Geodetic { lat, lon, height } => vec![Some(lat), Some(lon), height.as_ref()],
    };
    let mut offset = 0usize;
    for (idx, raw) in text.split_inclusive('\n').enumerate() {
        let (line_no, line_offset) = (idx + 1, offset);
        offset += raw.len();
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |reason: String| GtError::Parse {
            path: path.to_path_buf(),
            line: line_no,
            byte_offset: line_offset,
            reason,
        };
        let fields = split(line, spec.delimiter);
        if spec.has_header && header.is_none() {
            header = Some(fields.iter().map(|f| f.to_string()).collect());
            continue;
        }
        let idx = match &resolved {
            Some(i) => i.clone(),
            None => {
                let find = |c: &CsvColumn| -> Result<usize, GtError> {
                    match c {
                        CsvColumn::Index(i) => Ok(*i),
                        CsvColumn::Name(n) => header
                            .as_ref()
                            .and_then(|h| h.iter().position(|f| f == n))
                            .ok_or_else(|| {
                                bad(format!(
                                    "no column named {n:?} (header: {:?})",
                                    header.as_deref().unwrap_or(&[])
                                ))
                            }),
                    }
                };
                let mut i = vec![find(&spec.time)?];
                for w in &wanted {
                    i.push(match w {
                        Some(c) => find(c)?,
                        None => usize::MAX,
                    });
                }
                resolved = Some(i.clone());
                i
            }
        };
        let get = |i: usize| {
            fields.get(i).copied().ok_or_else(|| {
                err(format!(
                    "line has {} fields, column {i} is missing",
                    fields.len()
                ))
            })
        };
        let tv = get(idx[0])?;
        let ticks = parse_ticks(tv, spec.time_unit_in_file, spec.time_unit)
            .and_then(|v| v.checked_add(spec.time_offset))
            .ok_or_else(|| {
                err(format!(
                    "time {tv:?} is not a number of {}",
                    spec.time_unit_in_file
                ))
            })?;
        t.push(ticks);
        for k in 0..3 {
            let v = if idx[k + 1] == usize::MAX {
                f64::NAN // filled below
            } else {
                let f = get(idx[k + 1])?;
                f.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| err(format!("value {f:?} is not a finite number")))?
            };
            cols[k].push(v);
        }
    }
    if t.is_empty() {
        return Err(bad("no data rows".into()));
    }
    let [a, b, c] = cols;
    let c: Vec<f64> = c
        .into_iter()
        .map(|v| if v.is_nan() { 0.0 } else { v })
        .collect();
    let pos = match &spec.positions {
        CsvPositions::Local { frame_name, .. } => TrackPositions::Metric {
            frame: MetricFrame::Local {
                name: frame_name.clone(),
            },
            x: a,
            y: b,
            z: c,
        },
        CsvPositions::Ecef { .. } => {
            let origin = spec
                .origin
                .unwrap_or_else(|| ecef_to_geodetic([a[0], b[0], c[0]]));
            enu_positions(
                (0..a.len()).map(|i| ecef_to_enu([a[i], b[i], c[i]], origin)),
                origin,
            )
        }
        CsvPositions::Geodetic { .. } => {
            if let Some(i) = a.iter().position(|v| v.abs() > 90.0) {
                return Err(bad(format!(
                    "latitude {} of data row {} is outside +-90 degrees",
                    a[i],
                    i + 1
                )));
            }
            let geo = |i: usize| Geodetic {
                lat_deg: a[i],
                lon_deg: b[i],
                height_m: c[i],
            };
            let origin = spec.origin.unwrap_or_else(|| geo(0));
            enu_positions(
                (0..a.len()).map(|i| geodetic_to_enu(geo(i), origin)),
                origin,
            )
        }
    };
    PositionTrack::new(spec.time_unit, t, pos).map_err(|e| bad(e.to_string()))
}

/// Collects ENU points into metric positions.
pub(crate) fn enu_positions(
    points: impl Iterator<Item = [f64; 3]>,
    origin: Geodetic,
) -> TrackPositions {
    let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
    for p in points {
        x.push(p[0]);
        y.push(p[1]);
        z.push(p[2]);
    }
    TrackPositions::Metric {
        frame: MetricFrame::Enu { origin },
        x,
        y,
        z,
    }
}
