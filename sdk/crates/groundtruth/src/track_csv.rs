//! The standard position-track file: a small CSV any tool can write.
//!
//! ```text
//! # eventlab position track v1
//! # frame: enu lat_deg=-27.4698 lon_deg=153.0251 height_m=12.5
//! t_us,x_m,y_m,z_m
//! 0,0,0,0
//! 1000000,4.25,-0.5,0
//! ```
//! or, for landmark-timed datasets, the header `t_<unit>,route_pct`. The unit is in the
//! time column's name (`t_ns`, `t_us`, `t_ms`, `t_s`), never guessed. Optional `# frame:`
//! line: `enu lat_deg=.. lon_deg=.. height_m=..` or `local NAME`; without it a metric track
//! is in the local frame named `local`. Other `#` lines are comments. Times are integers in
//! the event clock of the traverse. Files are written atomically, floats in Rust's
//! shortest round-trip form, so writing and reading back loses nothing.

use std::fmt::Write as _;
use std::path::Path;

use eventlab_core::{atomic, TimeUnit};

use crate::error::GtError;
use crate::geo::Geodetic;
use crate::track::{MetricFrame, PositionTrack, TrackPositions};

/// First line written to every file.
const MAGIC: &str = "# eventlab position track v1";

/// Writes `track` to `path` atomically.
pub fn write_track_csv(path: &Path, track: &PositionTrack) -> Result<(), GtError> {
    track.validate()?;
    let mut out = String::with_capacity(track.len() * 40 + 128);
    out.push_str(MAGIC);
    out.push('\n');
    let unit = track.time_unit;
    match &track.pos {
        TrackPositions::Metric { frame, x, y, z } => {
            match frame {
                MetricFrame::Local { name } => {
                    if name.contains(['\n', '\r']) || name.trim().is_empty() || name.trim() != name
                    {
                        return Err(GtError::InvalidTrack(format!(
                            "frame name {name:?} cannot be written to a track file"
                        )));
                    }
                    let _ = writeln!(out, "# frame: local {name}");
                }
                MetricFrame::Enu { origin } => {
                    let _ = writeln!(
                        out,
                        "# frame: enu lat_deg={} lon_deg={} height_m={}",
                        origin.lat_deg, origin.lon_deg, origin.height_m
                    );
                }
            }
            let _ = writeln!(out, "t_{unit},x_m,y_m,z_m");
            for i in 0..track.len() {
                let _ = writeln!(out, "{},{},{},{}", track.t[i], x[i], y[i], z[i]);
            }
        }
        TrackPositions::RoutePercent { pct } => {
            let _ = writeln!(out, "t_{unit},route_pct");
            for (t, p) in track.t.iter().zip(pct) {
                let _ = writeln!(out, "{t},{p}");
            }
        }
    }
    atomic::write_bytes(path, out.as_bytes())?;
    Ok(())
}

/// Reads a standard track file.
pub fn read_track_csv(path: &Path) -> Result<PositionTrack, GtError> {
    let text = std::fs::read_to_string(path).map_err(|e| GtError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    parse_track_csv(&text, path)
}

/// Parses the text of a standard track file (`path` only names it in errors).
pub fn parse_track_csv(text: &str, path: &Path) -> Result<PositionTrack, GtError> {
    let err = |line: usize, offset: usize, reason: String| GtError::Parse {
        path: path.to_path_buf(),
        line,
        byte_offset: offset,
        reason,
    };
    let mut frame: Option<MetricFrame> = None;
    let mut header: Option<(TimeUnit, bool)> = None; // (unit, metric?)
    let mut t = Vec::new();
    let mut cols: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut offset = 0usize;
    for (idx, raw) in text.split_inclusive('\n').enumerate() {
        let line_no = idx + 1;
        let line_offset = offset;
        offset += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']).trim();
        if line.is_empty() {
            continue;
        }
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(spec) = comment.trim().strip_prefix("frame:") {
                if header.is_some() {
                    return Err(err(
                        line_no,
                        line_offset,
                        "the frame line must come before the header".into(),
                    ));
                }
                frame = Some(parse_frame(spec.trim()).map_err(|r| err(line_no, line_offset, r))?);
            }
            continue;
        }
        let Some((unit, metric)) = header else {
            header = Some(parse_header(line).map_err(|r| err(line_no, line_offset, r))?);
            continue;
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let expected = if metric { 4 } else { 2 };
        if fields.len() != expected {
            return Err(err(
                line_no,
                line_offset,
                format!("expected {expected} fields, found {}", fields.len()),
            ));
        }
        let tv: i64 = fields[0].parse().map_err(|_| {
            err(
                line_no,
                line_offset,
                format!("time {:?} is not an integer number of {unit}", fields[0]),
            )
        })?;
        t.push(tv);
        for (k, f) in fields[1..].iter().enumerate() {
            let v: f64 = f
                .parse()
                .map_err(|_| err(line_no, line_offset, format!("value {f:?} is not a number")))?;
            if !v.is_finite() {
                return Err(err(
                    line_no,
                    line_offset,
                    format!("value {f:?} is not finite"),
                ));
            }
            cols[k].push(v);
        }
    }
    let Some((unit, metric)) = header else {
        return Err(GtError::BadFile {
            path: path.to_path_buf(),
            reason: "no header line (t_<unit>,x_m,y_m,z_m or t_<unit>,route_pct)".into(),
        });
    };
    let [x, y, z] = cols;
    let pos = if metric {
        TrackPositions::Metric {
            frame: frame.unwrap_or_else(MetricFrame::default_local),
            x,
            y,
            z,
        }
    } else {
        if frame.is_some() {
            return Err(GtError::BadFile {
                path: path.to_path_buf(),
                reason: "a route_pct track cannot declare a metric frame".into(),
            });
        }
        TrackPositions::RoutePercent { pct: x }
    };
    PositionTrack::new(unit, t, pos).map_err(|e| GtError::BadFile {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

fn parse_header(line: &str) -> Result<(TimeUnit, bool), String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    let unit = fields
        .first()
        .and_then(|f| f.strip_prefix("t_"))
        .ok_or_else(|| {
            format!("header {line:?} must start with t_<unit> (t_ns, t_us, t_ms or t_s)")
        })?;
    let unit: TimeUnit = unit.parse().map_err(|e| format!("header {line:?}: {e}"))?;
    match &fields[1..] {
        ["x_m", "y_m", "z_m"] => Ok((unit, true)),
        ["route_pct"] => Ok((unit, false)),
        _ => Err(format!(
            "header {line:?} must be t_<unit>,x_m,y_m,z_m or t_<unit>,route_pct"
        )),
    }
}

fn parse_frame(spec: &str) -> Result<MetricFrame, String> {
    if let Some(name) = spec.strip_prefix("local") {
        let name = name.trim();
        if name.is_empty() {
            return Err("`# frame: local` needs a name".into());
        }
        return Ok(MetricFrame::Local {
            name: name.to_string(),
        });
    }
    let Some(rest) = spec.strip_prefix("enu") else {
        return Err(format!("unknown frame {spec:?}: expected `local NAME` or `enu lat_deg=.. lon_deg=.. height_m=..`"));
    };
    let (mut lat, mut lon, mut h) = (None, None, None);
    for kv in rest.split_whitespace() {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| format!("frame field {kv:?} is not key=value"))?;
        let v: f64 = v
            .parse()
            .map_err(|_| format!("frame field {kv:?} is not a number"))?;
        match k {
            "lat_deg" => lat = Some(v),
            "lon_deg" => lon = Some(v),
            "height_m" => h = Some(v),
            _ => return Err(format!("unknown frame field {k:?}")),
        }
    }
    match (lat, lon) {
        (Some(lat_deg), Some(lon_deg)) if lat_deg.abs() <= 90.0 && lon_deg.abs() <= 360.0 => {
            Ok(MetricFrame::Enu {
                origin: Geodetic {
                    lat_deg,
                    lon_deg,
                    height_m: h.unwrap_or(0.0),
                },
            })
        }
        _ => Err("an enu frame needs lat_deg (within +-90) and lon_deg".into()),
    }
}
