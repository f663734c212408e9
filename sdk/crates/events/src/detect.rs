//! Recognising a file's event layout and resolving its units and sensor size.
//!
//! Detection looks at structure only (dataset names, attributes that name the writer, the
//! stored type of the polarity column); it never looks at the values to infer a unit. The
//! unit comes from the mapping or from an attribute in the file, and the two must agree.

use crate::attrs;
use crate::column::link_exists;
use crate::error::EventsError;
use crate::layout::{LayoutMapping, PolarityEncoding};
use crate::meta::{attr, EVENTS_GROUP};
use eventlab_core::{SensorSize, TimeUnit};
use hdf5::types::TypeDescriptor;
use std::path::Path;

/// Picks the known layout that matches `file`.
pub(crate) fn detect(file: &hdf5::File, path: &Path) -> Result<LayoutMapping, EventsError> {
    if !file.link_exists(EVENTS_GROUP) {
        let found = file
            .member_names()
            .map(|m| m.join(", "))
            .unwrap_or_default();
        return Err(EventsError::UnknownLayout {
            path: path.to_path_buf(),
            found: format!("no /events group; the root holds [{found}]"),
        });
    }
    let group = file
        .group(EVENTS_GROUP)
        .map_err(|e| EventsError::UnknownLayout {
            path: path.to_path_buf(),
            found: format!("/events is not a group ({})", crate::error::flatten(&e)),
        })?;
    let members = group.member_names().unwrap_or_default();
    let has = |names: &[&str]| names.iter().all(|n| members.iter().any(|m| m == n));
    if has(&["x_coordinates", "y_coordinates", "timestamps", "polarities"]) {
        return Ok(LayoutMapping::nsavp());
    }
    if has(&["xs", "ys", "ts", "ps"]) {
        let mut m = LayoutMapping::e2vid();
        if !is_bool(file, "/events/ps") {
            m.polarity = PolarityEncoding::ZeroOne;
        }
        return Ok(m);
    }
    if has(&["t", "x", "y", "p"]) {
        if group.attr(attr::FORMAT).is_ok() {
            return match attrs::read_int(&group, attr::FORMAT) {
                Some(v) if (1..=crate::meta::FORMAT_VERSION).contains(&v) => Ok(LayoutMapping::standard()),
                v => Err(EventsError::UnknownLayout {
                    path: path.to_path_buf(),
                    found: format!(
                        "/events@{} = {}, but this eventlab reads standard format versions 1..={} (written by a newer eventlab?)",
                        attr::FORMAT,
                        v.map(|v| v.to_string()).unwrap_or_else(|| "not an integer".to_string()),
                        crate::meta::FORMAT_VERSION
                    ),
                }),
            };
        }
        if file.link_exists("t_offset") || file.link_exists("ms_to_idx") {
            let mut m = LayoutMapping::dsec();
            if !file.link_exists("t_offset") {
                m.time_offset = None;
            }
            return Ok(m);
        }
        let by_bag_formatter = attrs::read_string(file, "formatter")
            .is_some_and(|f| f == "BagEventFormatter")
            || group.attr("message_type").is_ok();
        if by_bag_formatter {
            return Ok(LayoutMapping::eventlab_v0());
        }
        // Same names as ours but no writer we know: units must come from attributes.
        let mut m = LayoutMapping::standard();
        m.name = "generic".to_string();
        if is_bool(file, "/events/p") {
            m.polarity = PolarityEncoding::Bool;
        }
        return Ok(m);
    }
    Err(EventsError::UnknownLayout {
        path: path.to_path_buf(),
        found: format!("/events holds [{}]", members.join(", ")),
    })
}

fn is_bool(file: &hdf5::File, name: &str) -> bool {
    file.dataset(name)
        .ok()
        .and_then(|d| d.dtype().ok())
        .and_then(|t| t.to_descriptor().ok())
        .is_some_and(|d| d == TypeDescriptor::Boolean)
}

/// What the file (and mapping) say beyond the column locations.
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    /// Unit of the stored `t` values.
    pub(crate) stored_unit: TimeUnit,
    /// Sensor size, if stated anywhere.
    pub(crate) sensor: Option<SensorSize>,
    pub(crate) camera: String,
    pub(crate) source_file: String,
    pub(crate) source_sha256: String,
}

/// Attribute names that state a unit, looked up on the `t` dataset, then the group, then
/// the root.
const UNIT_ATTRS: &[&str] = &[
    "time_unit",
    "units",
    "unit",
    "timestamp_unit",
    "t_unit",
    "time_units",
];

/// The unit the file itself states, with where it states it.
fn unit_in_file(
    file: &hdf5::File,
    mapping: &LayoutMapping,
    path: &Path,
) -> Result<Option<(TimeUnit, String)>, EventsError> {
    let t_name = mapping.resolve(&mapping.t);
    let ds = file.dataset(&t_name).ok();
    let group = file.group(&mapping.group).ok();
    let mut places: Vec<(&hdf5::Location, String)> = Vec::new();
    if let Some(d) = &ds {
        let loc: &hdf5::Location = d;
        places.push((loc, t_name.clone()));
    }
    if let Some(g) = &group {
        let loc: &hdf5::Location = g;
        places.push((loc, mapping.group.clone()));
    }
    let root: &hdf5::Location = file;
    places.push((root, "/".to_string()));
    for (loc, where_) in places {
        for name in UNIT_ATTRS {
            if let Some(text) = attrs::read_string(loc, name) {
                let attribute = format!("{where_}@{name}");
                return match text.parse::<TimeUnit>() {
                    Ok(u) => Ok(Some((u, attribute))),
                    Err(_) => Err(EventsError::UnknownUnit {
                        path: path.to_path_buf(),
                        attribute,
                        given: text,
                    }),
                };
            }
        }
    }
    // eventcv-core writes the tick length in milliseconds.
    if let Some(scale) = attrs::read_float(file, "timestamp_scale_ms") {
        let unit = [
            (1e-6, TimeUnit::Ns),
            (1e-3, TimeUnit::Us),
            (1.0, TimeUnit::Ms),
            (1e3, TimeUnit::S),
        ]
        .iter()
        .find(|(s, _)| ((scale - s) / s).abs() < 1e-9)
        .map(|(_, u)| *u);
        return match unit {
            Some(u) => Ok(Some((u, "/@timestamp_scale_ms".to_string()))),
            None => Err(EventsError::UnknownUnit {
                path: path.to_path_buf(),
                attribute: "/@timestamp_scale_ms".to_string(),
                given: format!("{scale} ms per tick"),
            }),
        };
    }
    Ok(None)
}

/// Resolves unit, sensor and provenance for `mapping` on `file`.
pub(crate) fn resolve(
    file: &hdf5::File,
    mapping: &LayoutMapping,
    path: &Path,
) -> Result<Resolved, EventsError> {
    let in_file = unit_in_file(file, mapping, path)?;
    let stored_unit = match (mapping.time_unit, in_file) {
        (Some(declared), Some((found, attribute))) if declared != found => {
            return Err(EventsError::UnitConflict {
                path: path.to_path_buf(),
                declared: declared.to_string(),
                in_file: found.to_string(),
                attribute,
            })
        }
        (Some(declared), _) => declared,
        (None, Some((found, _))) => found,
        (None, None) => {
            return Err(EventsError::NoTimeUnit {
                path: path.to_path_buf(),
                dataset: mapping.resolve(&mapping.t),
            })
        }
    };
    let group = file.group(&mapping.group).ok();
    let sensor = mapping
        .sensor
        .or_else(|| sensor_in_file(file, group.as_ref()));
    let text = |name: &str| {
        group
            .as_ref()
            .and_then(|g| attrs::read_string(g, name))
            .unwrap_or_default()
    };
    Ok(Resolved {
        stored_unit,
        sensor,
        camera: text(attr::CAMERA),
        source_file: text(attr::SOURCE_FILE),
        source_sha256: text(attr::SOURCE_SHA256),
    })
}

fn sensor_in_file(file: &hdf5::File, group: Option<&hdf5::Group>) -> Option<SensorSize> {
    let size = |w: i64, h: i64| -> Option<SensorSize> {
        Some(SensorSize::new(
            u16::try_from(w).ok().filter(|&v| v > 0)?,
            u16::try_from(h).ok().filter(|&v| v > 0)?,
        ))
    };
    if let Some(g) = group {
        if let (Some(w), Some(h)) = (
            attrs::read_int(g, attr::WIDTH),
            attrs::read_int(g, attr::HEIGHT),
        ) {
            return size(w, h);
        }
    }
    if let (Some(w), Some(h)) = (
        attrs::read_int(file, attr::WIDTH),
        attrs::read_int(file, attr::HEIGHT),
    ) {
        return size(w, h);
    }
    // e2vid's hdf5_packager: sensor_resolution = [height, width].
    if let Some(v) = attrs::read_int_list(file, "sensor_resolution") {
        if v.len() >= 2 {
            return size(v[1], v[0]);
        }
    }
    None
}

/// A time offset as stored (same unit as `t`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Offset {
    /// An integer offset.
    Int(i64),
    /// A floating-point offset.
    Float(f64),
}

/// Reads the scalar time-offset dataset `name`.
pub(crate) fn read_offset(
    file: &hdf5::File,
    name: &str,
    path: &Path,
) -> Result<Offset, EventsError> {
    if !link_exists(file, name) {
        return Err(EventsError::MissingDataset {
            path: path.to_path_buf(),
            dataset: name.to_string(),
            role: "time offset".to_string(),
        });
    }
    let ds = file
        .dataset(name)
        .map_err(|e| EventsError::hdf5(path, format!("cannot open {name}"), &e))?;
    let desc = ds
        .dtype()
        .and_then(|t| t.to_descriptor())
        .map_err(|e| EventsError::hdf5(path, format!("cannot read the type of {name}"), &e))?;
    let bad = |found: String| EventsError::UnsupportedColumn {
        path: path.to_path_buf(),
        dataset: name.to_string(),
        role: "time offset".to_string(),
        found,
    };
    if ds.size() != 1 {
        return Err(bad(format!("{} values (one number is needed)", ds.size())));
    }
    match desc {
        TypeDescriptor::Integer(_) | TypeDescriptor::Unsigned(_) => {
            let v: Vec<i64> = ds
                .read_raw()
                .map_err(|e| EventsError::hdf5(path, format!("cannot read {name}"), &e))?;
            Ok(Offset::Int(v[0]))
        }
        TypeDescriptor::Float(_) => {
            let v: Vec<f64> = ds
                .read_raw()
                .map_err(|e| EventsError::hdf5(path, format!("cannot read {name}"), &e))?;
            Ok(Offset::Float(v[0]))
        }
        other => Err(bad(format!("type {other}"))),
    }
}
