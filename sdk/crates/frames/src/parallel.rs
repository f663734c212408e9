//! Frame generation on several cores for recordings stored without filters.
//!
//! Why: on a plain file the I/O floor is a page-cache copy (50 million events in about
//! 0.055 s on the 2-core benchmark machine), and framing on one core costs that copy plus
//! about as much again for checking and counting. A reader thread feeding a counting
//! thread (the [`generate_frames_prefetched`] pipeline) does not halve it: every event's
//! columns are written into one core's cache and read back on the other's, and that
//! traffic slowed the copy itself by half. Here each worker does all the work for whole
//! frames on its own core: it reads their columns with positioned reads (no libhdf5 lock,
//! [`DirectColumns`]), checks and counts them into its own accumulator, and hands each
//! frame to the sink itself when the frame's turn comes. No event and no frame crosses
//! between cores.
//!
//! How frames are shared out:
//! - Frames are claimed in order. Where a time window starts is known only once the
//!   previous window's end has been found, so the worker that claims window `k` first reads
//!   only timestamps, up to the first one at or after the window's end, publishes that
//!   index, and only then reads `x`, `y` and `p` and counts; the next worker starts on
//!   window `k + 1` meanwhile. Event-count frames start at known indices.
//! - Frames reach the sink in order, on whichever worker made them (the sink is `Send`), so
//!   a sink sees exactly the calls the sequential [`FrameBuilder`] makes: same frames, same
//!   places (ids after place subsampling, which is decided in that order), same window
//!   indices. The statistics are the same too.
//! - Checks: every event's coordinates and polarity are tested in the counting loop
//!   (`kernels::cell_indices`), and every adjacent pair of timestamps once (a
//!   worker gets the timestamp before its first event with its claim). When events are
//!   bad, the error returned is that of the earliest frame with a bad event, naming the
//!   same event and in the same words as the sequential builder.
//!
//! Not taken (the sequential pipeline is used instead): compressed files (their
//! decompression is already spread over the cores by the reader), a reader with its own
//! streaming checks on (the pipeline reports the reader's errors, with file indices),
//! event-count frames with hot pixels (where a frame ends depends on every earlier hot
//! event), one core, short recordings, and a start offset after the last event.
//!
//! When an error is returned, the sink has been given the frames before the first bad
//! event's frame, which is not exactly what the sequential builder gives it (that one
//! stops at the bad event's chunk); a sink's contents after an error are not part of the
//! contract (the frames file writer discards them).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

use eventlab_core::{EventChunk, EventSource, Place, TimeUnit};
use eventlab_events::{DirectColumns, EventReader};

use crate::check::{self, ChunkChecker, Fault};
use crate::generate::{
    generate_frames_prefetched, layout_for, validate, FrameLayout, FrameSink, GenerationStats,
};
use crate::kernels;
use crate::params::{FrameMode, FrameParams, PolarityMode};
use crate::subsample::PlaceSubsampler;
use crate::{FramesError, HotPixelSet};

/// Recordings with fewer events are framed by the sequential pipeline: starting workers
/// would cost more than it saves.
pub const MIN_PARALLEL_EVENTS: u64 = 1 << 20;

/// At most this many workers: each frame's timestamps are scanned before the next frame
/// can be claimed, so more workers than this would mostly wait for the chain.
const MAX_WORKERS: usize = 4;

/// Events per positioned read (the values of one read stay in the worker's L2 cache).
pub const READ_EVENTS: u64 = 1 << 16;
const PIECE: u64 = READ_EVENTS;

/// Events per block of the counting loop (their cell indices stay in L1).
const COUNT_BLOCK: usize = 4096;

/// How [`generate_frames_parallel_with`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParallelOptions {
    /// Workers (the calling thread is one of them); fewer than 2 means sequential.
    pub workers: usize,
    /// Recordings with fewer events are framed sequentially.
    pub min_events: u64,
}

impl Default for ParallelOptions {
    /// One worker per core, at most four; [`MIN_PARALLEL_EVENTS`].
    fn default() -> Self {
        Self {
            workers: std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
                .min(MAX_WORKERS),
            min_events: MIN_PARALLEL_EVENTS,
        }
    }
}

/// Generates the frames of the events `reader` has not handed out yet, on every core when
/// the file allows it (see the module doc), else through [`generate_frames_prefetched`].
/// Same frames, places, statistics and errors either way. On success the reader is at the
/// end of the stream; after an error its position is unspecified.
pub fn generate_frames_parallel(
    reader: &mut EventReader,
    params: &FrameParams,
    hot: HotPixelSet,
    sink: &mut (dyn FrameSink + Send),
) -> Result<GenerationStats, FramesError> {
    generate_frames_parallel_with(reader, params, hot, sink, ParallelOptions::default())
}

/// [`generate_frames_parallel`] with explicit options.
pub fn generate_frames_parallel_with(
    reader: &mut EventReader,
    params: &FrameParams,
    hot: HotPixelSet,
    sink: &mut (dyn FrameSink + Send),
    options: ParallelOptions,
) -> Result<GenerationStats, FramesError> {
    let layout = layout_for(reader.info(), params)?;
    validate(params, layout, &hot)?;
    let Some(direct) = parallel_columns(reader, params, &hot, options) else {
        return generate_frames_prefetched(reader, params, hot, sink);
    };
    let Some(plan) = Plan::new(&direct, params, layout, &hot)? else {
        return generate_frames_prefetched(reader, params, hot, sink);
    };
    let stats = run(&plan, &direct, options.workers, sink)?;
    reader
        .seek_index(direct.events().end)
        .map_err(FramesError::source)?;
    Ok(stats)
}

/// Whether [`generate_frames_parallel_with`] would frame the rest of `reader` on several
/// workers (it still falls back when every event lies before the start tick).
pub fn runs_in_parallel(
    reader: &mut EventReader,
    params: &FrameParams,
    hot: &HotPixelSet,
    options: ParallelOptions,
) -> bool {
    parallel_columns(reader, params, hot, options).is_some()
}

/// The positioned-read handle the workers share, when this run can use them (see the
/// module doc for what is not taken).
fn parallel_columns(
    reader: &mut EventReader,
    params: &FrameParams,
    hot: &HotPixelSet,
    options: ParallelOptions,
) -> Option<DirectColumns> {
    let count_with_hot = matches!(params.mode, FrameMode::EventCount { .. }) && !hot.is_empty();
    if options.workers < 2 || count_with_hot || reader.stream_checks() {
        return None;
    }
    reader.direct_columns().filter(|d| {
        let r = d.events();
        r.end - r.start >= options.min_events.max(1)
    })
}

/// How frames are delimited.
#[derive(Debug, Clone, Copy)]
enum Delimit {
    /// Windows of `w` ticks from the start tick.
    Window { w: i64 },
    /// `n` events each from the first event at or after the start tick.
    Count { n: u64 },
}

/// Everything the workers share that is fixed before they start.
struct Plan {
    layout: FrameLayout,
    split: bool,
    delimit: Delimit,
    /// The start tick.
    start: i64,
    /// Hot pixels (row-major pixel indices).
    hot_linear: Vec<usize>,
    /// File index of the stream's first event (error messages count from it).
    stream_base: u64,
    /// File index of the first event at or after the start tick.
    first: u64,
    /// File index after the last event.
    end: u64,
    /// Timestamp of the event before `first`, if any.
    prev_t: Option<i64>,
    params: FrameParams,
}

impl Plan {
    /// Finds the start tick and the first event at or after it, and checks the events
    /// before it (sequentially: usually none). `None`: every event lies before the start
    /// (the sequential builder reports that).
    fn new(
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
            read_chunk(direct, at..hi, &mut chunk)?;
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
    fn window_end(&self, k: u64, w: i64) -> i64 {
        let n = i64::try_from(k).unwrap_or(i64::MAX).saturating_add(1);
        self.start.saturating_add(n.saturating_mul(w))
    }

    fn time_unit(&self) -> TimeUnit {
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

fn read_chunk(
    direct: &DirectColumns,
    range: std::ops::Range<u64>,
    chunk: &mut EventChunk,
) -> Result<(), FramesError> {
    direct
        .read_times(range.clone(), &mut chunk.t)
        .and_then(|()| direct.read_values(range, &mut chunk.x, &mut chunk.y, &mut chunk.p))
        .map_err(FramesError::source)
}

/// Where a claimed frame starts: its first event's file index and the timestamp before it.
#[derive(Debug, Clone, Copy)]
struct Start {
    index: u64,
    prev_t: Option<i64>,
}

/// The claiming chain: the next frame to claim and, once known, where it starts.
struct Chain {
    k: u64,
    next: Option<Start>,
    ended: bool,
}

/// The sink's side: whose turn it is, and what was kept.
struct Turn<'s> {
    next: u64,
    sink: &'s mut (dyn FrameSink + Send),
    subsampler: PlaceSubsampler,
    frames_before_subsampling: u64,
    frames_kept: u64,
    events_in_kept_frames: u64,
}

struct Shared<'a, 's> {
    plan: &'a Plan,
    direct: &'a DirectColumns,
    chain: Mutex<Chain>,
    chain_cv: Condvar,
    turn: Mutex<Turn<'s>>,
    turn_cv: Condvar,
    /// The earliest frame that failed (`u64::MAX`: none).
    failed_at: AtomicU64,
    /// Its error.
    error: Mutex<Option<(u64, FramesError)>>,
}

/// Locks `m`, ignoring poisoning (a worker that panicked has already recorded a failure,
/// and the values behind these locks stay consistent at every unlock).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared<'_, '_> {
    fn failed_before(&self, k: u64) -> bool {
        self.failed_at.load(Ordering::Acquire) < k
    }

    /// Records that frame `k` failed with `e` (the earliest failure wins) and wakes every
    /// waiting worker.
    fn fail(&self, k: u64, e: FramesError) {
        {
            let mut slot = lock(&self.error);
            if slot.as_ref().is_none_or(|(at, _)| k < *at) {
                *slot = Some((k, e));
            }
        }
        self.failed_at.fetch_min(k, Ordering::AcqRel);
        // Taking each lock before notifying means no waiter can miss the failure between
        // testing for it and sleeping.
        drop(lock(&self.chain));
        self.chain_cv.notify_all();
        drop(lock(&self.turn));
        self.turn_cv.notify_all();
    }

    /// The next frame to work on and where it starts; `None` when every frame is claimed
    /// or a failure stops the run. Event-count frames publish their successor at once.
    fn claim(&self) -> Option<(u64, Start, bool)> {
        let mut chain = lock(&self.chain);
        loop {
            if self.failed_at.load(Ordering::Acquire) != u64::MAX {
                return None;
            }
            if let Some(start) = chain.next.take() {
                let k = chain.k;
                let mut last = false;
                if let Delimit::Count { n } = self.plan.delimit {
                    let next = start.index.saturating_add(n);
                    if next < self.plan.end {
                        chain.next = Some(Start {
                            index: next,
                            prev_t: None,
                        });
                        chain.k = k + 1;
                    } else {
                        chain.ended = true;
                        last = next > self.plan.end;
                    }
                    drop(chain);
                    self.chain_cv.notify_all();
                }
                return Some((k, start, last));
            }
            if chain.ended {
                return None;
            }
            chain = self.chain_cv.wait(chain).unwrap_or_else(|p| p.into_inner());
        }
    }

    /// Window frames: the frame after the claimed ones is `k` and starts at `next` (`None`:
    /// the claimed window was the stream's last, partial one).
    fn publish(&self, k: u64, next: Option<Start>) {
        {
            let mut chain = lock(&self.chain);
            chain.k = k;
            chain.next = next;
            chain.ended = next.is_none();
        }
        self.chain_cv.notify_all();
    }

    /// Gives frame `k` to the sink once every earlier frame has been given. `false`: an
    /// earlier frame failed, so this one is not given.
    fn emit(&self, k: u64, mut place: Place, counts: Counts<'_>) -> Result<bool, FramesError> {
        let mut turn = lock(&self.turn);
        while turn.next != k {
            if self.failed_before(k) {
                return Ok(false);
            }
            turn = self.turn_cv.wait(turn).unwrap_or_else(|p| p.into_inner());
        }
        turn.frames_before_subsampling += 1;
        if turn.subsampler.keep(place.t_start) {
            place.id = u32::try_from(turn.frames_kept).map_err(|_| {
                FramesError::InvalidParams("more than 4 billion frames: use longer windows".into())
            })?;
            match counts {
                Counts::Narrow(c) => turn.sink.frame_u16(place, k, c)?,
                Counts::Wide(c) => turn.sink.frame(place, k, c)?,
            }
            turn.frames_kept += 1;
            turn.events_in_kept_frames += place.n_events;
        }
        turn.next = k + 1;
        drop(turn);
        self.turn_cv.notify_all();
        Ok(true)
    }
}

/// A finished frame's counts.
#[derive(Clone, Copy)]
enum Counts<'a> {
    Narrow(&'a [u16]),
    Wide(&'a [u32]),
}

/// Records a failure if a worker unwinds, so that the others stop waiting for its frames
/// (the panic itself is then resumed on the calling thread).
struct PanicGuard<'g, 'a, 's>(&'g Shared<'a, 's>);

impl Drop for PanicGuard<'_, '_, '_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.fail(
                0,
                FramesError::BadEvents("a framing worker thread panicked".into()),
            );
        }
    }
}

fn run(
    plan: &Plan,
    direct: &DirectColumns,
    workers: usize,
    sink: &mut (dyn FrameSink + Send),
) -> Result<GenerationStats, FramesError> {
    let shared = Shared {
        plan,
        direct,
        chain: Mutex::new(Chain {
            k: 0,
            next: Some(Start {
                index: plan.first,
                prev_t: plan.prev_t,
            }),
            ended: false,
        }),
        chain_cv: Condvar::new(),
        turn: Mutex::new(Turn {
            next: 0,
            sink,
            subsampler: PlaceSubsampler::new(plan.params.min_place_gap_ticks(plan.time_unit())),
            frames_before_subsampling: 0,
            frames_kept: 0,
            events_in_kept_frames: 0,
        }),
        turn_cv: Condvar::new(),
        failed_at: AtomicU64::new(u64::MAX),
        error: Mutex::new(None),
    };
    let work = || {
        let _guard = PanicGuard(&shared);
        let mut worker = Worker::new(plan.layout);
        worker.run(&shared);
        worker.events_hot
    };
    let events_hot: u64 = std::thread::scope(|scope| {
        // A thread that cannot be started is one worker fewer; the calling thread is one.
        let others: Vec<_> = (1..workers.clamp(1, MAX_WORKERS))
            .filter_map(|_| std::thread::Builder::new().spawn_scoped(scope, work).ok())
            .collect();
        let mut hot = work();
        for h in others {
            match h.join() {
                Ok(n) => hot += n,
                // A panic (a bug, or the sink's) reaches the caller as it would from the
                // sequential builder; the guard has already stopped the other workers.
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        hot
    });
    if let Some((_, e)) = shared.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let turn = shared.turn.into_inner().unwrap_or_else(|p| p.into_inner());
    Ok(GenerationStats {
        events_read: plan.end - plan.stream_base,
        events_before_start: plan.first - plan.stream_base,
        events_hot,
        events_in_kept_frames: turn.events_in_kept_frames,
        frames_before_subsampling: turn.frames_before_subsampling,
        frames_kept: turn.frames_kept,
        start_tick: Some(plan.start),
        window_ticks: plan.params.window_ticks(plan.time_unit())?,
    })
}

/// One worker's accumulators and buffers.
struct Worker {
    /// The open frame's counts when it has at most 65,535 events (no count can overflow).
    narrow: Vec<u16>,
    /// The open frame's counts otherwise (allocated on first use).
    wide: Vec<u32>,
    /// Whether the open frame counts into `wide`.
    is_wide: bool,
    cells: Vec<u32>,
    t: Vec<i64>,
    x: Vec<u16>,
    y: Vec<u16>,
    p: Vec<u8>,
    events_hot: u64,
    /// Events in this worker's last window: the size of the first timestamp read.
    expect: u64,
}

impl Worker {
    fn new(layout: FrameLayout) -> Self {
        Self {
            narrow: vec![0; layout.frame_len()],
            wide: Vec::new(),
            is_wide: false,
            cells: vec![0; COUNT_BLOCK],
            t: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            p: Vec::new(),
            events_hot: 0,
            expect: PIECE / 4,
        }
    }

    fn run(&mut self, sh: &Shared<'_, '_>) {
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
            self.open_frame(plan.end - start.index);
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
                if !sh.emit(e, place, Counts::Narrow(&self.narrow))? {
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
        self.open_frame(j - start.index);
        self.count(sh, start.index..j)?;
        let hot = self.remove_hot(plan);
        let place = Place {
            id: 0,
            t_start: end_k - w,
            t_end: end_k,
            n_events: (j - start.index) - hot,
        };
        sh.emit(k, place, self.counts())?;
        self.close_frame();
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
        self.open_frame(b - a);
        self.count(sh, a..b)?;
        if !last {
            let place = Place {
                id: 0,
                t_start: t_first.unwrap_or(0),
                t_end: t_last.unwrap_or(0).saturating_add(1),
                n_events: n,
            };
            sh.emit(k, place, self.counts())?;
        }
        self.close_frame();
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
                if self.is_wide {
                    scatter(&mut self.wide, cells);
                } else {
                    scatter(&mut self.narrow, cells);
                }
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
        self.open_frame(range.end - range.start);
        match self.count(sh, range) {
            Ok(()) => order.error,
            Err(e) => e,
        }
    }

    /// Chooses the accumulator for a frame of `events` events: 16 bits when no count can
    /// exceed 65,535.
    fn open_frame(&mut self, events: u64) {
        self.is_wide = events > u64::from(u16::MAX);
        if self.is_wide && self.wide.is_empty() {
            self.wide = vec![0; self.narrow.len()];
        }
    }

    /// The open frame's counts.
    fn counts(&self) -> Counts<'_> {
        if self.is_wide {
            Counts::Wide(&self.wide)
        } else {
            Counts::Narrow(&self.narrow)
        }
    }

    /// Zeroes the open frame's accumulator for the next frame.
    fn close_frame(&mut self) {
        if self.is_wide {
            self.wide.fill(0);
        } else {
            self.narrow.fill(0);
        }
    }

    /// Zeroes the hot pixels of the open frame; returns the events they held.
    fn remove_hot(&mut self, plan: &Plan) -> u64 {
        let hw = plan.layout.sensor.pixels();
        let mut removed = 0u64;
        for c in 0..plan.layout.channels {
            for &pix in &plan.hot_linear {
                let i = c * hw + pix;
                removed += if self.is_wide {
                    u64::from(std::mem::take(&mut self.wide[i]))
                } else {
                    u64::from(std::mem::take(&mut self.narrow[i]))
                };
            }
        }
        self.events_hot += removed;
        removed
    }
}

/// Adds one to `acc[c]` for every `c` in `cells`, which [`kernels::cell_indices`]
/// accepted for this frame's layout (so every `c < acc.len()`).
#[inline(always)]
fn scatter<C: Copy + std::ops::Add<Output = C> + From<u8>>(acc: &mut [C], cells: &[u32]) {
    debug_assert!(cells.iter().all(|&c| (c as usize) < acc.len()));
    for &c in cells {
        // SAFETY: the kernel accepted every event of this block: x < width, y < height,
        // p <= 1, so c = (p * height + y) * width + x < channels * height * width, which is
        // acc.len() (both accumulators are allocated with the layout's frame_len). Without
        // the bounds test the loop runs about 3% faster on the frame benchmark.
        let slot = unsafe { acc.get_unchecked_mut(c as usize) };
        *slot = *slot + C::from(1);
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
