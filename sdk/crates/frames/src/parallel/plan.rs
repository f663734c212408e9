//! What the workers share that is fixed before they start: how frames are delimited, the
//! start tick and the first event at or after it (found by binary search over the
//! timestamps, so nothing before it is framed), and the hot pixels.
//!
//! Why a module of its own: the plan is computed once, sequentially, and read by every
//! worker without locks; keeping it apart keeps it free of anything that changes while the
//! workers run.

use eventlab_core::{EventChunk, TimeUnit};
use eventlab_events::DirectColumns;

use super::PIECE;
use crate::check::ChunkChecker;
use crate::generate::FrameLayout;
use crate::params::{FrameMode, FrameParams, PolarityMode};
use crate::{FramesError, HotPixelSet};

/// How frames are delimited.
#[derive(Debug, Clone, Copy)]
pub(super) enum Delimit {
    /// Windows of `w` ticks from the start tick.
    Window { w: i64 },
    /// `n` events each from the first event at or after the start tick.
    Count { n: u64 },
}

/// Everything the workers share that is fixed before they start.
pub(super) struct Plan {
    pub(super) layout: FrameLayout,
    pub(super) split: bool,
    pub(super) delimit: Delimit,
    /// The start tick.
    pub(super) start: i64,
    /// Hot pixels (row-major pixel indices).
    pub(super) hot_linear: Vec<usize>,
    /// File index of the stream's first event (error messages count from it).
    pub(super) stream_base: u64,
    /// File index of the first event at or after the start tick.
    pub(super) first: u64,
    /// File index after the last event.
    pub(super) end: u64,
    /// Timestamp of the event before `first`, if any.
    pub(super) prev_t: Option<i64>,
    pub(super) params: FrameParams,
}

impl Plan {
    /// Finds the start tick and the first event at or after it, and checks the events
    /// before it (sequentially: usually none). `None`: every event lies before the start
    /// (the sequential builder reports that).
    pub(super) fn new(
        direct: &DirectColumns,
        params: &FrameParams,
        layout: FrameLayout,
        hot: &HotPixelSet,
    ) -> Result<Option<Self>, FramesError> {
        let events = direct.events();
        let (e0, e1) = (events.start, events.end);
        let t0 = direct.timestamp(e0).map_err(FramesError::source)?;
        let start = params.start_tick(t0, layout.time_unit);
        let first = lower_bound(direct, e0..e1, start)?;
        if first == e1 {
            return Ok(None);
        }
        let mut checker = ChunkChecker::new(layout.sensor);
        let mut chunk = EventChunk::default();
        let mut at = e0;
        while at < first {
            let hi = (at + PIECE).min(first);
            // The reader's checks are off on this path: `read` only reads and converts.
            direct
                .read(at..hi, &mut chunk)
                .map_err(FramesError::source)?;
            checker.check(&chunk)?;
            at = hi;
        }
        let delimit = match params.mode {
            FrameMode::TimeWindow { .. } => Delimit::Window {
                w: params.window_ticks(layout.time_unit)?.unwrap_or(1).max(1),
            },
            FrameMode::EventCount { events_per_frame } => Delimit::Count {
                n: events_per_frame.max(1),
            },
        };
        Ok(Some(Self {
            layout,
            split: params.polarity == PolarityMode::Split,
            delimit,
            start,
            hot_linear: hot.linear_indices(),
            stream_base: e0,
            first,
            end: e1,
            prev_t: checker.last_t(),
            params: params.clone(),
        }))
    }

    /// The end tick of window `k` (exclusive).
    pub(super) fn window_end(&self, k: u64, w: i64) -> i64 {
        let n = i64::try_from(k).unwrap_or(i64::MAX).saturating_add(1);
        self.start.saturating_add(n.saturating_mul(w))
    }

    pub(super) fn time_unit(&self) -> TimeUnit {
        self.layout.time_unit
    }
}

/// The first index in `range` whose timestamp is at least `t` (binary search; on events
/// out of order the result is some index in `range`, and the checks report the disorder).
fn lower_bound(
    direct: &DirectColumns,
    range: std::ops::Range<u64>,
    t: i64,
) -> Result<u64, FramesError> {
    let (mut lo, mut hi) = (range.start, range.end);
    if lo < hi && direct.timestamp(lo).map_err(FramesError::source)? >= t {
        return Ok(lo);
    }
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if direct.timestamp(mid).map_err(FramesError::source)? < t {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
