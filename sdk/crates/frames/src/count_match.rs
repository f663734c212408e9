//! Reference ↔ query event-count matching (the paper's "count matching", which the original
//! computed parts of but never wired into a run).
//!
//! Why: a traverse driven faster, or under brighter light, produces more events per time
//! window; comparing a dense query window with a sparse reference window confounds the
//! method with the event rate. Matching gives both traverses frames with the same number of
//! events.
//!
//! The rule, precisely:
//! 1. Both traverses come with time-window parameters of the *same* `window_ms` (their
//!    other parameters — offset, polarity, hot pixels, subsampling — may differ, e.g. each
//!    traverse has its own hot-pixel list).
//! 2. `M_ref` = mean events per complete time window of the **reference**: the events
//!    counted into its complete windows (after its start offset and hot-pixel removal,
//!    before place subsampling) divided by the number of those windows, empty windows
//!    included. A reference shorter than one window is an error.
//! 3. `N = max(1, round(M_ref))` (round half away from zero).
//! 4. Both traverses are then framed in event-count mode with `events_per_frame = N`, every
//!    other parameter unchanged. Every frame of both has exactly `N` events, so their mean
//!    events per frame are equal exactly (not just within rounding), and the reference has
//!    about as many places as it had windows.
//!
//! The query's own mean per window (`M_query`) is measured and reported, never used: it
//! tells the user how different the two rates were (`M_query / M_ref`).

use eventlab_core::EventSource;
use serde::{Deserialize, Serialize};

use crate::generate::{generate_frames, layout_for, FrameSink};
use crate::hot_pixels::resolve_hot_pixels;
use crate::params::{FrameMode, FrameParams};
use crate::FramesError;

/// The outcome of count matching.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountMatch {
    /// The time window both traverses were measured with.
    pub window_ms: f64,
    /// Mean events per complete window of the reference (`M_ref`).
    pub reference_mean_events_per_window: f64,
    /// Mean events per complete window of the query (`M_query`, reported only).
    pub query_mean_events_per_window: f64,
    /// Complete windows of the reference.
    pub reference_windows: u64,
    /// Complete windows of the query.
    pub query_windows: u64,
    /// `N`, the events per frame both traverses get.
    pub events_per_frame: u64,
    /// The reference's parameters in event-count mode.
    pub reference: FrameParams,
    /// The query's parameters in event-count mode.
    pub query: FrameParams,
}

struct Discard;

impl FrameSink for Discard {
    fn frame(&mut self, _: eventlab_core::Place, _: u64, _: &[u32]) -> Result<(), FramesError> {
        Ok(())
    }

    fn frame_u16(&mut self, _: eventlab_core::Place, _: u64, _: &[u16]) -> Result<(), FramesError> {
        Ok(())
    }
}

/// Mean events per complete window (and the window count) of one traverse.
fn mean_per_window<S: EventSource>(
    open: &mut dyn FnMut() -> Result<S, FramesError>,
    params: &FrameParams,
) -> Result<(f64, u64), FramesError> {
    let mut p = params.clone();
    p.filter_places_sec = 0.0;
    let mut source = open()?;
    let layout = layout_for(source.info(), &p)?;
    let hot = resolve_hot_pixels(&p.hot_pixels, layout.sensor, open)?;
    let stats = generate_frames(&mut source, &p, hot, &mut Discard)?;
    let n = stats.frames_kept;
    let mean = if n == 0 {
        0.0
    } else {
        stats.events_in_kept_frames as f64 / n as f64
    };
    Ok((mean, n))
}

/// Applies the rule of the module doc. Both parameter sets must be time-window mode with
/// the same `window_ms`.
pub fn match_event_counts<R: EventSource, Q: EventSource>(
    open_reference: &mut dyn FnMut() -> Result<R, FramesError>,
    reference_params: &FrameParams,
    open_query: &mut dyn FnMut() -> Result<Q, FramesError>,
    query_params: &FrameParams,
) -> Result<CountMatch, FramesError> {
    reference_params.validate()?;
    query_params.validate()?;
    let window_ms = match (reference_params.mode, query_params.mode) {
        (FrameMode::TimeWindow { window_ms: a }, FrameMode::TimeWindow { window_ms: b })
            if a == b =>
        {
            a
        }
        (FrameMode::TimeWindow { .. }, FrameMode::TimeWindow { .. }) => {
            return Err(FramesError::InvalidParams(
                "count matching needs the same window_ms for reference and query".into(),
            ))
        }
        _ => {
            return Err(FramesError::InvalidParams(
                "count matching starts from time-window parameters (mode: time_window)".into(),
            ))
        }
    };
    let (m_ref, n_ref) = mean_per_window(open_reference, reference_params)?;
    if n_ref == 0 {
        return Err(FramesError::InvalidParams(format!(
            "the reference is shorter than one {window_ms} ms window after its start offset; nothing to match"
        )));
    }
    let (m_query, n_query) = mean_per_window(open_query, query_params)?;
    let events_per_frame = (m_ref.round() as u64).max(1);
    let to_count = |p: &FrameParams| FrameParams {
        mode: FrameMode::EventCount { events_per_frame },
        ..p.clone()
    };
    Ok(CountMatch {
        window_ms,
        reference_mean_events_per_window: m_ref,
        query_mean_events_per_window: m_query,
        reference_windows: n_ref,
        query_windows: n_query,
        events_per_frame,
        reference: to_count(reference_params),
        query: to_count(query_params),
    })
}
