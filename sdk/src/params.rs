//! Parameter types that several plugins' YAML facts share.
//!
//! Why here: the dataset plugins each had their own copy of "a number with its unit", with
//! its own conversions; one type keeps the YAML form, the schema and the exact tick scaling
//! the same everywhere.

use eventlab_core::TimeUnit;
use eventlab_plugin_api::types::{TimeUnitName, TimeValue};
use serde::{Deserialize, Serialize};

/// A time with its unit, as written in the YAML (`{value: 2.0, unit: s}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TimeParam {
    /// The number.
    pub value: f64,
    /// `ns`, `us`, `ms` or `s`.
    #[schemars(with = "String")]
    pub unit: TimeUnitName,
}

/// The core unit of a boundary unit name.
pub fn time_unit(name: TimeUnitName) -> TimeUnit {
    match name {
        TimeUnitName::Ns => TimeUnit::Ns,
        TimeUnitName::Us => TimeUnit::Us,
        TimeUnitName::Ms => TimeUnit::Ms,
        TimeUnitName::S => TimeUnit::S,
    }
}

impl TimeParam {
    /// In ticks of `unit`, scaled exactly from the decimal digits (an epoch time in
    /// nanoseconds does not survive a trip through f64 multiplication). `None` if it does
    /// not fit.
    pub fn ticks(&self, unit: TimeUnit) -> Option<i64> {
        eventlab_groundtruth::parse_ticks(&format!("{}", self.value), time_unit(self.unit), unit)
    }

    /// In microseconds as a float, rounded to whole microseconds.
    pub fn micros(&self) -> f64 {
        let per_us = match self.unit {
            TimeUnitName::Ns => 1e-3,
            TimeUnitName::Us => 1.0,
            TimeUnitName::Ms => 1e3,
            TimeUnitName::S => 1e6,
        };
        (self.value * per_us).round()
    }

    /// As the boundary type.
    pub fn to_time_value(self) -> TimeValue {
        TimeValue {
            value: self.value,
            unit: self.unit,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epoch_seconds_scale_exactly_to_nanoseconds() {
        let t = TimeParam {
            value: 1_587_452_582.35,
            unit: TimeUnitName::S,
        };
        assert_eq!(t.ticks(TimeUnit::Ns), Some(1_587_452_582_350_000_000));
        assert_eq!(t.micros(), 1_587_452_582_350_000.0);
        let ms = TimeParam {
            value: 2.5,
            unit: TimeUnitName::Ms,
        };
        assert_eq!(ms.ticks(TimeUnit::Us), Some(2500));
        assert_eq!(ms.to_time_value().unit, TimeUnitName::Ms);
        let bad: Result<TimeParam, _> =
            serde_json::from_str(r#"{"value": 1, "unit": "s", "x": 0}"#);
        assert!(bad.is_err(), "unknown keys are refused");
    }
}
