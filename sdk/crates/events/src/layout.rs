//! Where the event columns live in a file and how to interpret them.
//!
//! A [`LayoutMapping`] is data, not code, so a dataset YAML can declare the layout of a
//! foreign HDF5 file (`layout: {group: /events, t: ts, ..., time_unit: s}`) and eventlab reads
//! that file in place, with no conversion. The layouts eventlab knows are provided as
//! constructors; the `detect` module picks one by looking at the file.
//!
//! Units are never guessed: `time_unit` is the unit of the numbers stored in the `t` dataset.
//! When it is `None`, the file must state the unit in an attribute; if neither does, opening
//! fails with a message that says so.

use eventlab_core::{SensorSize, TimeUnit};
use serde::{Deserialize, Serialize};

/// How polarity is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PolarityEncoding {
    /// Integers 0 (OFF) and 1 (ON); anything else is an error.
    #[default]
    ZeroOne,
    /// HDF5 boolean (h5py's FALSE/TRUE enum) or 0/1 integers: false = OFF, true = ON.
    Bool,
    /// Integers or floats -1 (OFF) and +1 (ON); anything else is an error.
    MinusOnePlusOne,
}

impl PolarityEncoding {
    /// The name used in YAML and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            PolarityEncoding::ZeroOne => "zero_one",
            PolarityEncoding::Bool => "bool",
            PolarityEncoding::MinusOnePlusOne => "minus_one_plus_one",
        }
    }
}

/// The declared layout of an HDF5 event file.
///
/// Dataset names are relative to `group` unless they start with `/`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutMapping {
    /// A short name for messages and `info` (`standard`, `nsavp`, ...).
    #[serde(default = "custom_name")]
    pub name: String,
    /// The group holding the event columns.
    #[serde(default = "events_group")]
    pub group: String,
    /// Timestamp dataset.
    pub t: String,
    /// Column (x) dataset.
    pub x: String,
    /// Row (y) dataset.
    pub y: String,
    /// Polarity dataset.
    pub p: String,
    /// Unit of the numbers stored in `t`. `None`: the file must declare it in an attribute.
    #[serde(default)]
    pub time_unit: Option<TimeUnit>,
    /// Unit of the integer timestamps handed out when `t` holds floats (e.g. seconds as
    /// f64). Defaults to microseconds; ignored for integer timestamps, which are handed out
    /// in their stored unit, unchanged.
    #[serde(default)]
    pub float_time_output: Option<TimeUnit>,
    /// A scalar dataset (same unit as `t`) added to every timestamp, such as DSEC's
    /// `/t_offset`.
    #[serde(default)]
    pub time_offset: Option<String>,
    /// How polarity is stored.
    #[serde(default)]
    pub polarity: PolarityEncoding,
    /// Sensor size, when the file does not state it (or to override what it states).
    #[serde(default)]
    pub sensor: Option<SensorSize>,
}

fn custom_name() -> String {
    "custom".to_string()
}

fn events_group() -> String {
    "/events".to_string()
}

impl LayoutMapping {
    fn in_events(name: &str, t: &str, x: &str, y: &str, p: &str) -> Self {
        Self {
            name: name.to_string(),
            group: events_group(),
            t: t.to_string(),
            x: x.to_string(),
            y: y.to_string(),
            p: p.to_string(),
            time_unit: None,
            float_time_output: None,
            time_offset: None,
            polarity: PolarityEncoding::ZeroOne,
            sensor: None,
        }
    }

    /// eventlab's standard file: `/events/{t,x,y,p}`, unit and sensor from the attributes.
    pub fn standard() -> Self {
        Self::in_events("standard", "t", "x", "y", "p")
    }

    /// Event-LAB's own converter output (v0.1.0 `BagEventFormatter`): `/events/{x,y,t,p}`,
    /// `t` u64 nanoseconds (ROS time), `p` bool, LZF-compressed.
    pub fn eventlab_v0() -> Self {
        let mut m = Self::in_events("eventlab_v0", "t", "x", "y", "p");
        m.time_unit = Some(TimeUnit::Ns);
        m.polarity = PolarityEncoding::Bool;
        m
    }

    /// NSAVP (`nsavp_tools` RosEventsToH5Writer): `/events/{x_coordinates, y_coordinates,
    /// timestamps, polarities}`, `timestamps` u64 TAI nanoseconds, `polarities` u8 0/1,
    /// sensor size in `/events` attributes `width`/`height`.
    pub fn nsavp() -> Self {
        let mut m = Self::in_events(
            "nsavp",
            "timestamps",
            "x_coordinates",
            "y_coordinates",
            "polarities",
        );
        m.time_unit = Some(TimeUnit::Ns);
        m
    }

    /// DSEC: `/events/{p,t,x,y}` with `t` in microseconds, plus `/t_offset` (µs) that is
    /// added to reach the image clock. DSEC's sensor is 640x480 (not stored in the file).
    pub fn dsec() -> Self {
        let mut m = Self::in_events("dsec", "t", "x", "y", "p");
        m.time_unit = Some(TimeUnit::Us);
        m.time_offset = Some("/t_offset".to_string());
        m.sensor = Some(SensorSize::new(640, 480));
        m
    }

    /// e2vid / event_cnn_minimal `hdf5_packager`: `events/{xs,ys,ts,ps}`, `ts` f64 seconds,
    /// `ps` bool; the sensor is the root attribute `sensor_resolution` = [height, width].
    pub fn e2vid() -> Self {
        let mut m = Self::in_events("e2vid", "ts", "xs", "ys", "ps");
        m.time_unit = Some(TimeUnit::S);
        m.polarity = PolarityEncoding::Bool;
        m
    }

    /// Names accepted by [`LayoutMapping::known`].
    pub const KNOWN: &'static [&'static str] =
        &["standard", "eventlab_v0", "nsavp", "dsec", "e2vid"];

    /// A known layout by name (what a dataset YAML can write instead of a full mapping).
    pub fn known(name: &str) -> Option<Self> {
        match name {
            "standard" => Some(Self::standard()),
            "eventlab_v0" => Some(Self::eventlab_v0()),
            "nsavp" => Some(Self::nsavp()),
            "dsec" => Some(Self::dsec()),
            "e2vid" => Some(Self::e2vid()),
            _ => None,
        }
    }

    /// The full HDF5 path of a dataset named in this mapping.
    pub fn resolve(&self, name: &str) -> String {
        if name.starts_with('/') {
            name.to_string()
        } else {
            format!("{}/{}", self.group.trim_end_matches('/'), name)
        }
    }

    /// The unit of the integer timestamps handed out for floats.
    pub fn float_output_unit(&self) -> TimeUnit {
        self.float_time_output.unwrap_or(TimeUnit::Us)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_deserializes_from_json_with_defaults() {
        let m: LayoutMapping = serde_json::from_str(
            r#"{"t": "ts", "x": "xs", "y": "ys", "p": "ps", "time_unit": "s", "polarity": "minus_one_plus_one",
                "sensor": {"width": 240, "height": 180}}"#,
        )
        .unwrap();
        assert_eq!(m.group, "/events");
        assert_eq!(m.time_unit, Some(TimeUnit::S));
        assert_eq!(m.polarity, PolarityEncoding::MinusOnePlusOne);
        assert_eq!(m.resolve(&m.t), "/events/ts");
        assert_eq!(m.resolve("/t_offset"), "/t_offset");
        assert_eq!(m.float_output_unit(), TimeUnit::Us);
    }

    #[test]
    fn known_layouts_by_name() {
        for name in LayoutMapping::KNOWN {
            assert_eq!(
                LayoutMapping::known(name).map(|m| m.name),
                Some(name.to_string())
            );
        }
        assert!(LayoutMapping::known("tum-vie").is_none());
    }

    #[test]
    fn unknown_mapping_keys_are_rejected() {
        let r: Result<LayoutMapping, _> =
            serde_json::from_str(r#"{"t": "t", "x": "x", "y": "y", "p": "p", "unit": "us"}"#);
        assert!(r.is_err());
    }
}
