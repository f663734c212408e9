//! Frame parameters: everything that changes the frames of a traverse, with units in the
//! names, validated before any event is read.
//!
//! The original spread these over config keys whose units changed between versions
//! (`timewindows` in ms, offsets in seconds or in µs depending on a second key, polarity
//! order depending on the code path). Here one typed struct holds them, unknown keys are
//! rejected, and the whole struct goes into the frames file and the cache key.
//!
//! Semantics, precisely:
//! - **Start**: frames begin at the *start tick*. [`StartOffset::AfterFirstEvent`] puts it
//!   `offset` after the first event of the recording; [`StartOffset::Absolute`] puts it at
//!   the given absolute time in the recording's clock (dataset YAMLs give absolute epoch
//!   offsets), or at the first event if that is later (as the original did:
//!   `start = max(t0, offset)`). An absolute offset after the last event is an error, not
//!   an empty frames file.
//! - **Time windows** ([`FrameMode::TimeWindow`]): frame `k` covers
//!   `[start + k*w, start + (k+1)*w)` with `w = round(window_ms)` in source ticks. A window
//!   is complete, and becomes a frame, once an event at or after its end tick has been seen;
//!   the partial last window is dropped (as upstream: `(t_last - start) // w` frames).
//!   Windows without events are kept as all-zero frames so that frame `k` always starts at
//!   `start + k*w`.
//! - **Event counts** ([`FrameMode::EventCount`]): each frame holds exactly
//!   `events_per_frame` counted events (after hot-pixel removal), in stream order; its span
//!   is `[t of its first event, t of its last event + 1)`. The partial last frame is
//!   dropped, so every frame has the same number of events (the original's count path kept
//!   it; dropping makes count-matched comparisons exact).
//! - **Polarity**: [`PolarityMode::Split`] gives 2 channels, channel 0 = OFF (p = 0),
//!   channel 1 = ON (p = 1), the one order of `eventlab_core::frames`;
//!   [`PolarityMode::Summed`] gives 1 channel with both.
//! - **Hot pixels** are removed before counting (see [`crate::hot_pixels`]): their events are
//!   neither counted in the frame nor in `n_events`, nor do they count towards
//!   `events_per_frame`.
//! - **Place subsampling** (`filter_places_sec`): see [`crate::subsample`].

use eventlab_core::units::Quantity;
use eventlab_core::TimeUnit;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use crate::FramesError;

/// How a traverse is cut into frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum FrameMode {
    /// Fixed-duration windows.
    TimeWindow {
        /// Window length in milliseconds (> 0; rounded to whole source ticks).
        window_ms: f64,
    },
    /// Fixed number of (non-hot) events per frame.
    EventCount {
        /// Events in every frame (> 0).
        events_per_frame: u64,
    },
}

/// Where the first frame starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum StartOffset {
    /// This long after the first event of the recording (must be ≥ 0).
    AfterFirstEvent(Quantity),
    /// At this absolute time on the recording's clock, or at the first event if later.
    Absolute(Quantity),
}

impl Default for StartOffset {
    fn default() -> Self {
        StartOffset::AfterFirstEvent(Quantity {
            value: 0.0,
            unit: TimeUnit::S,
        })
    }
}

/// Whether polarities are kept apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PolarityMode {
    /// Two channels: 0 = OFF (p = 0), 1 = ON (p = 1).
    #[default]
    Split,
    /// One channel, both polarities added.
    Summed,
}

impl PolarityMode {
    /// Number of channels of a frame.
    pub fn channels(self) -> usize {
        match self {
            PolarityMode::Split => 2,
            PolarityMode::Summed => 1,
        }
    }
}

/// Automatic hot-pixel detection (see [`crate::hot_pixels`] for the rule).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HotPixelDetection {
    /// A pixel is hot when its event count over the whole recording exceeds this multiple of
    /// the median count of the pixels that fired at all (> 1; 10 to 100 are typical).
    pub max_count_over_median: f64,
}

/// Which pixels to drop before counting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct HotPixelParams {
    /// A list file with one `x, y` pair per line (Brisbane-Event-VPR's `_hot_pixels.txt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub list_file: Option<PathBuf>,
    /// Detect hot pixels from the recording itself (needs one extra pass over the events).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detect: Option<HotPixelDetection>,
}

impl HotPixelParams {
    /// Whether any hot-pixel removal is configured.
    pub fn is_enabled(&self) -> bool {
        self.list_file.is_some() || self.detect.is_some()
    }
}

/// Everything that determines the frames of one traverse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameParams {
    /// Time windows or event counts.
    pub mode: FrameMode,
    /// Where the first frame starts.
    #[serde(default)]
    pub start_offset: StartOffset,
    /// Split or summed polarities.
    #[serde(default)]
    pub polarity: PolarityMode,
    /// Hot-pixel removal.
    #[serde(default)]
    pub hot_pixels: HotPixelParams,
    /// Keep a frame only if it starts at least this many seconds after the start of the last
    /// kept frame (0 keeps every frame).
    #[serde(default)]
    pub filter_places_sec: f64,
}

impl FrameParams {
    /// Fixed time windows of `window_ms` from the first event, split polarity, no hot-pixel
    /// removal, no subsampling.
    pub fn time_window(window_ms: f64) -> Self {
        Self::with_mode(FrameMode::TimeWindow { window_ms })
    }

    /// Fixed event counts of `events_per_frame` from the first event, split polarity, no
    /// hot-pixel removal, no subsampling.
    pub fn event_count(events_per_frame: u64) -> Self {
        Self::with_mode(FrameMode::EventCount { events_per_frame })
    }

    fn with_mode(mode: FrameMode) -> Self {
        Self {
            mode,
            start_offset: StartOffset::default(),
            polarity: PolarityMode::Split,
            hot_pixels: HotPixelParams::default(),
            filter_places_sec: 0.0,
        }
    }

    /// Checks ranges that do not depend on the recording.
    pub fn validate(&self) -> Result<(), FramesError> {
        let bad = |m: String| Err(FramesError::InvalidParams(m));
        match self.mode {
            FrameMode::TimeWindow { window_ms } if !(window_ms.is_finite() && window_ms > 0.0) => {
                return bad(format!(
                    "window_ms must be a positive number, got {window_ms}"
                ));
            }
            FrameMode::EventCount {
                events_per_frame: 0,
            } => {
                return bad("events_per_frame must be at least 1".into());
            }
            _ => {}
        }
        match self.start_offset {
            StartOffset::AfterFirstEvent(q) if !(q.value.is_finite() && q.value >= 0.0) => {
                return bad(format!(
                    "start_offset.after_first_event must be ≥ 0, got {} {}",
                    q.value, q.unit
                ));
            }
            StartOffset::Absolute(q) if !q.value.is_finite() => {
                return bad(format!(
                    "start_offset.absolute must be finite, got {}",
                    q.value
                ));
            }
            _ => {}
        }
        if !(self.filter_places_sec.is_finite() && self.filter_places_sec >= 0.0) {
            return bad(format!(
                "filter_places_sec must be ≥ 0, got {}",
                self.filter_places_sec
            ));
        }
        if let Some(d) = self.hot_pixels.detect {
            if !(d.max_count_over_median.is_finite() && d.max_count_over_median > 1.0) {
                return bad(format!(
                    "hot_pixels.detect.max_count_over_median must be > 1, got {}",
                    d.max_count_over_median
                ));
            }
        }
        Ok(())
    }

    /// The window length in ticks of `unit`, for time-window mode.
    pub fn window_ticks(&self, unit: TimeUnit) -> Result<Option<i64>, FramesError> {
        match self.mode {
            FrameMode::TimeWindow { window_ms } => {
                let w = unit.from_millis(window_ms);
                if w < 1 {
                    return Err(FramesError::InvalidParams(format!(
                        "window_ms = {window_ms} is shorter than one tick of the source unit ({unit})"
                    )));
                }
                Ok(Some(w))
            }
            FrameMode::EventCount { .. } => Ok(None),
        }
    }

    /// The start tick for a recording whose first event is at `t_first` (source `unit`).
    pub fn start_tick(&self, t_first: i64, unit: TimeUnit) -> i64 {
        match self.start_offset {
            StartOffset::AfterFirstEvent(q) => t_first.saturating_add(q.ticks(unit)),
            StartOffset::Absolute(q) => t_first.max(q.ticks(unit)),
        }
    }

    /// `filter_places_sec` in ticks of `unit` (0 when subsampling is off).
    pub fn min_place_gap_ticks(&self, unit: TimeUnit) -> i64 {
        unit.from_seconds(self.filter_places_sec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_json_with_units_and_rejects_unknown_keys() {
        let p: FrameParams = serde_json::from_str(
            r#"{"mode": {"time_window": {"window_ms": 33}},
                "start_offset": {"absolute": {"value": 12.5, "unit": "s"}},
                "polarity": "summed", "filter_places_sec": 1.0}"#,
        )
        .unwrap();
        assert_eq!(p.mode, FrameMode::TimeWindow { window_ms: 33.0 });
        assert_eq!(p.window_ticks(TimeUnit::Us).unwrap(), Some(33_000));
        assert_eq!(p.start_tick(0, TimeUnit::Ms), 12_500);
        assert_eq!(p.start_tick(20_000, TimeUnit::Ms), 20_000);
        assert_eq!(p.polarity.channels(), 1);
        let err = serde_json::from_str::<FrameParams>(
            r#"{"mode": {"time_window": {"window_ms": 33}}, "timewindow": 5}"#,
        );
        assert!(err.is_err());
        let err =
            serde_json::from_str::<FrameParams>(r#"{"mode": {"time_window": {"window": 33}}}"#);
        assert!(err.is_err());
    }

    #[test]
    fn validation_catches_bad_ranges() {
        assert!(FrameParams::time_window(0.0).validate().is_err());
        assert!(FrameParams::time_window(f64::NAN).validate().is_err());
        assert!(FrameParams::event_count(0).validate().is_err());
        let mut p = FrameParams::event_count(10);
        p.filter_places_sec = -1.0;
        assert!(p.validate().is_err());
        let mut p = FrameParams::time_window(33.0);
        p.start_offset = StartOffset::AfterFirstEvent(Quantity {
            value: -1.0,
            unit: TimeUnit::S,
        });
        assert!(p.validate().is_err());
        assert!(FrameParams::time_window(0.0001)
            .window_ticks(TimeUnit::Ms)
            .is_err());
        assert!(FrameParams::time_window(33.0).validate().is_ok());
    }
}
