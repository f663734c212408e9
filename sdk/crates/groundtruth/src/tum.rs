//! Motion-capture and trajectory text in the TUM layout: `t x y z qx qy qz qw` per line.
//!
//! This is the Event Camera Dataset's `groundtruth.txt` (OptiTrack, t in seconds from the
//! recording start, the same clock as its `events.txt`) and the TUM RGB-D format many SLAM
//! tools write. Whitespace- or comma-separated; `#` starts a comment line. Times are scaled
//! from decimal seconds exactly (see `ticks`). The orientation is validated (a non-unit
//! quaternion means a wrong column order) but not kept: place matching uses positions, and
//! heading comes from the motion itself.

use std::path::Path;

use eventlab_core::TimeUnit;
use serde::{Deserialize, Serialize};

use crate::error::GtError;
use crate::ticks::parse_ticks;
use crate::track::{MetricFrame, PositionTrack, TrackPositions};

/// Options of [`read_tum`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TumOptions {
    /// Unit of the track's times.
    pub time_unit: TimeUnit,
    /// Added to every time (ticks of `time_unit`) to reach the event clock.
    pub time_offset: i64,
    /// Name of the local frame (for example `optitrack`).
    pub frame_name: String,
}

/// Reads a TUM/ECD pose file.
pub fn read_tum(path: &Path, options: &TumOptions) -> Result<PositionTrack, GtError> {
    let text = std::fs::read_to_string(path).map_err(|e| GtError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    parse_tum(&text, path, options)
}

/// Parses TUM text (`path` only names it in errors).
pub fn parse_tum(text: &str, path: &Path, options: &TumOptions) -> Result<PositionTrack, GtError> {
    let mut t = Vec::new();
    let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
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
        let fields: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|f| !f.is_empty())
            .collect();
        if fields.len() != 8 {
            return Err(err(format!(
                "expected 8 fields (t x y z qx qy qz qw), found {}",
                fields.len()
            )));
        }
        let ticks = parse_ticks(fields[0], TimeUnit::S, options.time_unit)
            .and_then(|v| v.checked_add(options.time_offset))
            .ok_or_else(|| err(format!("time {:?} is not a number of seconds", fields[0])))?;
        let mut v = [0f64; 7];
        for (k, f) in fields[1..].iter().enumerate() {
            v[k] = f
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| err(format!("value {f:?} is not a finite number")))?;
        }
        let norm = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]).sqrt();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(err(format!(
                "quaternion norm is {norm:.6}, not 1 (is the column order t x y z qx qy qz qw?)"
            )));
        }
        if let Some(&prev) = t.last() {
            if ticks <= prev {
                return Err(err(format!(
                    "time {} is not after the previous line's",
                    fields[0]
                )));
            }
        }
        t.push(ticks);
        x.push(v[0]);
        y.push(v[1]);
        z.push(v[2]);
    }
    if t.is_empty() {
        return Err(GtError::BadFile {
            path: path.to_path_buf(),
            reason: "no pose lines".into(),
        });
    }
    let frame = MetricFrame::Local {
        name: options.frame_name.clone(),
    };
    PositionTrack::new(
        options.time_unit,
        t,
        TrackPositions::Metric { frame, x, y, z },
    )
}
