//! One worker: reads the columns of the frames it claims with positioned reads, checks
//! every event, counts into its own accumulator (16-bit while no count can overflow) and
//! emits each frame when its turn comes.
//!
//! Why a module of its own: this is the per-event hot loop; everything in it runs on one
//! core with no locks except the claim and the emit.

use eventlab_core::Place;

use super::plan::{Delimit, Plan};
use super::shared::{Shared, Start};
use super::{COUNT_BLOCK, PIECE};
use crate::accumulator::Accumulator;
use crate::check::{self, Fault};
use crate::generate::FrameLayout;
use crate::kernels;
use crate::FramesError;

/// One worker's accumulators and buffers.
pub(super) struct Worker {
    /// The open frame's counts.
    acc: Accumulator,
    cells: Vec<u32>,
    t: Vec<i64>,
    x: Vec<u16>,
    y: Vec<u16>,
    p: Vec<u8>,
    pub(super) events_hot: u64,
    /// Events in this worker's last window: the size of the first timestamp read.
    expect: u64,
}

impl Worker {
    pub(super) fn new(layout: FrameLayout) -> Self {
        Self {
            acc: Accumulator::new(layout.frame_len()),
            cells: vec![0; COUNT_BLOCK],
            t: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            p: Vec::new(),
            events_hot: 0,
            expect: PIECE / 4,
        }
    }

    pub(super) fn run(&mut self, sh: &Shared<'_, '_>) {
        while let Some((k, start, last)) = sh.claim() {
            let done = match sh.plan.delimit {
                Delimit::Window { w } => self.window(sh, k, start, w),
                Delimit::Count { n } => self.count_frame(sh, k, start, n, last),
            };
            if let Err(e) = done {
                sh.fail(k, e);
                return;
            }
        }
    }

    /// Window `k`, starting at `start`: finds where the next window starts, publishes it,
    /// then counts and emits (or, for the last, partial window, only checks and counts).
    fn window(
        &mut self,
        sh: &Shared<'_, '_>,
        k: u64,
        start: Start,
        w: i64,
    ) -> Result<(), FramesError> {
        let plan = sh.plan;
        let end_k = plan.window_end(k, w);
        let Some((j, prev_j)) = self.scan_to(sh, start, end_k)? else {
            sh.publish(k, None);
            self.count(sh, start.index..plan.end)?;
            self.remove_hot(plan);
            return Ok(());
        };
        if j == start.index {
            // No event in window k: windows k .. (the window of the next event) are empty.
            let t = self.t.first().copied().unwrap_or(end_k);
            let next_k = u64::try_from(t.saturating_sub(plan.start) / w)
                .unwrap_or(k + 1)
                .max(k + 1);
            sh.publish(next_k, Some(start));
            for e in k..next_k {
                let place = Place {
                    id: 0,
                    t_start: plan.window_end(e, w) - w,
                    t_end: plan.window_end(e, w),
                    n_events: 0,
                };
                if !sh.emit(e, place, &self.acc)? {
                    break;
                }
            }
            return Ok(());
        }
        sh.publish(
            k + 1,
            Some(Start {
                index: j,
                prev_t: Some(prev_j),
            }),
        );
        self.expect = j - start.index;
        self.count(sh, start.index..j)?;
        let hot = self.remove_hot(plan);
        let place = Place {
            id: 0,
            t_start: end_k - w,
            t_end: end_k,
            n_events: (j - start.index) - hot,
        };
        sh.emit(k, place, &self.acc)?;
        self.acc.clear();
        Ok(())
    }

    /// Reads timestamps from `start` until the first one at or after `end` and returns its
    /// index with the timestamp before it (`None`: the stream ends first). Checks time order
    /// up to there; on return `self.t` begins with the timestamp at `start.index`.
    fn scan_to(
        &mut self,
        sh: &Shared<'_, '_>,
        start: Start,
        end: i64,
    ) -> Result<Option<(u64, i64)>, FramesError> {
        let plan = sh.plan;
        let mut pos = start.index;
        let mut prev = start.prev_t;
        // The first read is this worker's last window plus a little: whatever lies past the
        // window's end is read again by the next worker, so a generous guess costs reads; a
        // short one costs a second, smaller read.
        let mut len = (self.expect + self.expect / 32 + 64).min(PIECE);
        let mut first_piece = true;
        let mut piece = Vec::new();
        while pos < plan.end {
            let hi = (pos + len).min(plan.end);
            let buf = if first_piece { &mut self.t } else { &mut piece };
            sh.direct
                .read_times(pos..hi, buf)
                .map_err(FramesError::source)?;
            let ordered = ordered_prefix(prev, buf);
            let cut = buf[..ordered].partition_point(|&t| t < end);
            if cut < ordered {
                let before = if cut > 0 { Some(buf[cut - 1]) } else { prev };
                // `before` is None only when `start` is the stream's first event and the
                // window is empty; the claim then carries no timestamp either.
                return Ok(Some((pos + cut as u64, before.unwrap_or(i64::MIN))));
            }
            if ordered < buf.len() {
                let previous = if ordered > 0 {
                    buf[ordered - 1]
                } else {
                    prev.unwrap_or(i64::MIN)
                };
                let at = pos + ordered as u64;
                let order = check::backwards(at - plan.stream_base, buf[ordered], previous);
                return Err(self.first_fault(sh, start.index..at + 1, order));
            }
            prev = buf.last().copied().or(prev);
            pos = hi;
            len = (self.expect / 4).clamp(1024, PIECE);
            first_piece = false;
        }
        Ok(None)
    }

    /// Event-count frame `k` starting at `start` (the stream's trailing, partial frame when
    /// `last`): checks time order, counts, emits.
    fn count_frame(
        &mut self,
        sh: &Shared<'_, '_>,
        k: u64,
        start: Start,
        n: u64,
        last: bool,
    ) -> Result<(), FramesError> {
        let plan = sh.plan;
        let a = start.index;
        let b = if last { plan.end } else { a + n };
        // The timestamp before the frame: given for the first frame, read for the others.
        let mut prev = match start.prev_t {
            Some(t) => Some(t),
            None if a > plan.first => {
                Some(sh.direct.timestamp(a - 1).map_err(FramesError::source)?)
            }
            None => plan.prev_t,
        };
        let (mut t_first, mut t_last) = (None, None);
        let mut pos = a;
        while pos < b {
            let hi = (pos + PIECE).min(b);
            sh.direct
                .read_times(pos..hi, &mut self.t)
                .map_err(FramesError::source)?;
            let ordered = ordered_prefix(prev, &self.t);
            if ordered < self.t.len() {
                let previous = if ordered > 0 {
                    self.t[ordered - 1]
                } else {
                    prev.unwrap_or(i64::MIN)
                };
                let at = pos + ordered as u64;
                let order = check::backwards(at - plan.stream_base, self.t[ordered], previous);
                return Err(self.first_fault(sh, a..at + 1, order));
            }
            t_first = t_first.or(self.t.first().copied());
            t_last = self.t.last().copied().or(t_last);
            prev = t_last;
            pos = hi;
        }
        self.count(sh, a..b)?;
        if !last {
            let place = Place {
                id: 0,
                t_start: t_first.unwrap_or(0),
                t_end: t_last.unwrap_or(0).saturating_add(1),
                n_events: n,
            };
            sh.emit(k, place, &self.acc)?;
        }
        self.acc.clear();
        Ok(())
    }

    /// Reads `x`, `y` and `p` of `range` and counts them, checking every event.
    fn count(
        &mut self,
        sh: &Shared<'_, '_>,
        range: std::ops::Range<u64>,
    ) -> Result<(), FramesError> {
        let plan = sh.plan;
        let sensor = plan.layout.sensor;
        let (w, h) = (u32::from(sensor.width), u32::from(sensor.height));
        let mut pos = range.start;
        while pos < range.end {
            let hi = (pos + PIECE).min(range.end);
            sh.direct
                .read_values(pos..hi, &mut self.x, &mut self.y, &mut self.p)
                .map_err(FramesError::source)?;
            let blocks = self
                .x
                .chunks(COUNT_BLOCK)
                .zip(self.y.chunks(COUNT_BLOCK))
                .zip(self.p.chunks(COUNT_BLOCK));
            for (b, ((xb, yb), pb)) in blocks.enumerate() {
                let cells = &mut self.cells[..xb.len()];
                if !kernels::cell_indices(xb, yb, pb, w, h, plan.split, cells) {
                    let i = (0..xb.len())
                        .find(|&i| xb[i] >= sensor.width || yb[i] >= sensor.height || pb[i] > 1)
                        .unwrap_or(0);
                    let at = pos + (b * COUNT_BLOCK + i) as u64;
                    let t = sh.direct.timestamp(at).map_err(FramesError::source)?;
                    let fault =
                        check::value_fault(at - plan.stream_base, t, (xb[i], yb[i], pb[i]), sensor);
                    return Err(fault.error);
                }
                // SAFETY: the kernel accepted every event of this block: x < width,
                // y < height, p <= 1, so each cell (p * height + y) * width + x is below
                // channels * height * width, the accumulator's length (the layout's).
                unsafe { self.acc.add_cells_unchecked(cells) };
            }
            pos = hi;
        }
        Ok(())
    }

    /// The error for a frame whose time order fails with `order` at the last event of
    /// `range`: that one, unless an event of `range` has bad values (then the first of
    /// those), so the first bad event is named whatever is wrong with it.
    fn first_fault(
        &mut self,
        sh: &Shared<'_, '_>,
        range: std::ops::Range<u64>,
        order: Fault,
    ) -> FramesError {
        match self.count(sh, range) {
            Ok(()) => order.error,
            Err(e) => e,
        }
    }

    /// Zeroes the hot pixels of the open frame; returns the events they held.
    fn remove_hot(&mut self, plan: &Plan) -> u64 {
        let (channels, hw) = (plan.layout.channels, plan.layout.sensor.pixels());
        let removed = self.acc.remove_hot(&plan.hot_linear, channels, hw);
        self.events_hot += removed;
        removed
    }
}

/// How many leading values of `t` are in order (each at least the one before it, the first
/// at least `prev`).
fn ordered_prefix(prev: Option<i64>, t: &[i64]) -> usize {
    if t.is_empty() {
        return 0;
    }
    if prev.is_some_and(|p| t[0] < p) {
        return 0;
    }
    if eventlab_events::checks::is_sorted(t) {
        return t.len();
    }
    t.windows(2)
        .position(|w| w[1] < w[0])
        .map_or(t.len(), |i| i + 1)
}
