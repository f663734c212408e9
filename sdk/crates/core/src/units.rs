//! Time units, always explicit.
//!
//! The original guessed units from magnitudes in at least five places, with different
//! defaults; eventlab never guesses. A unit is parsed from a declared string or it is an
//! error.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The unit of an integer timestamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnit {
    /// Nanoseconds.
    Ns,
    /// Microseconds.
    Us,
    /// Milliseconds.
    Ms,
    /// Seconds.
    S,
}

/// A unit string that is not one of `ns`, `us`, `ms`, `s`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown time unit {given:?}: expected one of ns, us, ms, s")]
pub struct UnknownTimeUnit {
    /// What was given.
    pub given: String,
}

impl TimeUnit {
    /// Ticks of this unit in one second.
    pub const fn ticks_per_second(self) -> i64 {
        match self {
            TimeUnit::Ns => 1_000_000_000,
            TimeUnit::Us => 1_000_000,
            TimeUnit::Ms => 1_000,
            TimeUnit::S => 1,
        }
    }

    /// The canonical short name (`ns`, `us`, `ms`, `s`).
    pub const fn as_str(self) -> &'static str {
        match self {
            TimeUnit::Ns => "ns",
            TimeUnit::Us => "us",
            TimeUnit::Ms => "ms",
            TimeUnit::S => "s",
        }
    }

    /// Converts a tick count in this unit to seconds.
    pub fn to_seconds(self, ticks: i64) -> f64 {
        ticks as f64 / self.ticks_per_second() as f64
    }

    /// Converts seconds to ticks of this unit, rounding to the nearest tick.
    pub fn from_seconds(self, seconds: f64) -> i64 {
        (seconds * self.ticks_per_second() as f64).round() as i64
    }

    /// Converts a duration in milliseconds to ticks, rounding to the nearest tick.
    pub fn from_millis(self, ms: f64) -> i64 {
        (ms * self.ticks_per_second() as f64 / 1000.0).round() as i64
    }

    /// Converts `ticks` of this unit into ticks of `to` (exact when going finer,
    /// truncating toward negative infinity when going coarser).
    pub fn convert(self, ticks: i64, to: TimeUnit) -> i64 {
        let (a, b) = (self.ticks_per_second(), to.ticks_per_second());
        if b >= a {
            ticks * (b / a)
        } else {
            ticks.div_euclid(a / b)
        }
    }
}

impl fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for TimeUnit {
    type Err = UnknownTimeUnit;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "ns" | "nanosecond" | "nanoseconds" => Ok(TimeUnit::Ns),
            "us" | "µs" | "microsecond" | "microseconds" => Ok(TimeUnit::Us),
            "ms" | "millisecond" | "milliseconds" => Ok(TimeUnit::Ms),
            "s" | "sec" | "second" | "seconds" => Ok(TimeUnit::S),
            _ => Err(UnknownTimeUnit {
                given: s.to_string(),
            }),
        }
    }
}

/// A duration or offset with its unit attached (the original mixed seconds and
/// microseconds in one YAML key).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantity {
    /// The number.
    pub value: f64,
    /// Its unit.
    pub unit: TimeUnit,
}

impl Quantity {
    /// This quantity in seconds.
    pub fn seconds(&self) -> f64 {
        self.value / self.unit.ticks_per_second() as f64
    }
    /// This quantity as ticks of `unit`, rounded.
    pub fn ticks(&self, unit: TimeUnit) -> i64 {
        unit.from_seconds(self.seconds())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_converts() {
        assert_eq!("US".parse::<TimeUnit>().unwrap(), TimeUnit::Us);
        assert!("minutes".parse::<TimeUnit>().is_err());
        assert_eq!(TimeUnit::Ms.convert(3, TimeUnit::Us), 3000);
        assert_eq!(TimeUnit::Us.convert(-1, TimeUnit::Ms), -1);
        assert_eq!(TimeUnit::Ns.from_millis(33.0), 33_000_000);
        let q = Quantity {
            value: 2.0,
            unit: TimeUnit::S,
        };
        assert_eq!(q.ticks(TimeUnit::Us), 2_000_000);
    }
}
