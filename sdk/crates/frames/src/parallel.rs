//! Frame generation by two workers that each read *and* count their own share of a plain
//! (unfiltered) recording, merged in order on the calling thread.
//!
//! Why: with one reading thread and one counting thread the plain-file benchmark spent
//! 0.22 s of CPU (read 0.09, checks 0.03, counting and zeroing 0.08, and the cost of moving
//! every chunk between cores) for a 0.09 s read; one pipeline stage is always the
//! bottleneck. Here the recording is cut into blocks of [`DEFAULT_CHUNK_EVENTS`] events
//! (the same boundaries the single-threaded path reads, so checks fail at the same event);
//! worker `w` takes blocks `w, w + 2, ...`, reads each with positioned reads
//! ([`eventlab_events::DirectColumns`]: no libhdf5 call, so no global lock), checks it
//! exactly as [`crate::FrameBuilder::push`] would, and counts every frame (or part of a
//! frame) of the block into a buffer of its own. The calling thread takes the blocks in
//! order: a frame split over block edges is summed from its parts, windows without events
//! are emitted as empty frames, hot pixels are removed, places are subsampled, and the first
//! block that failed (in stream order) decides the error, as in the sequential path.
//!
//! Memory is bounded by the frame buffers in flight (a few per worker, see
//! [`buffers_per_worker`]) and one event block per worker, whatever the recording length.
//! Event-count frames with hot pixels are not split this way (their boundaries depend on
//! the hot events before them); callers use the sequential path for them.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};

use eventlab_core::{EventChunk, Place};
use eventlab_events::DirectColumns;

use crate::check::ChunkChecker;
use crate::generate::{FrameLayout, FrameSink, GenerationStats, DEFAULT_CHUNK_EVENTS};
use crate::hot_pixels::HotPixelSet;
use crate::kernels;
use crate::params::{FrameMode, FrameParams, PolarityMode};
use crate::subsample::PlaceSubsampler;
use crate::FramesError;

/// Workers reading and counting (the benchmark machine and CI have two cores).
const WORKERS: usize = 2;

/// How events map to frames.
#[derive(Debug, Clone, Copy)]
enum Framing {
    /// Window `k` holds `start + k * w <= t < start + (k + 1) * w`.
    Window { start: i64, w: i64 },
    /// Frame `k` holds the events with file index `first + k * target ..` (`target` each).
    Count { start: i64, first: u64, target: u64 },
}

impl Framing {
    fn start(&self) -> i64 {
        match *self {
            Framing::Window { start, .. } | Framing::Count { start, .. } => start,
        }
    }
}

/// One worker's count of the events of frame `k` that lie in one block.
struct Piece {
    worker: usize,
    k: u64,
    counts: Vec<u32>,
    events: u64,
    first_t: i64,
    last_t: i64,
}

/// A block's totals, sent after its pieces.
struct BlockDone {
    events: u64,
    before_start: u64,
    last_t: Option<i64>,
}

enum Msg {
    Piece(Piece),
    Done(Result<BlockDone, FramesError>),
}

/// Frame buffers one worker may have in flight: about 3 MiB, at least 3, at most 16.
///
/// Few, so that they stay in the last-level cache as they go round (worker, merger,
/// worker): with 16 buffers of 720 KiB per worker (346x260, two channels) zeroing and
/// counting missed the cache and framing took ~0.1 s more CPU per 50 million events.
fn buffers_per_worker(frame_len: usize) -> usize {
    ((3usize << 20) / (frame_len * 4).max(1)).clamp(3, 16)
}

/// Whether this path can generate `params` (see the module doc), before any reading.
pub(crate) fn supports(params: &FrameParams, hot: &HotPixelSet) -> bool {
    !matches!(params.mode, FrameMode::EventCount { .. }) || hot.is_empty()
}

/// Generates frames from `direct` as the sequential path would, or returns `Ok(None)`
/// (nothing read, nothing emitted) when the stream does not suit this path: fewer than two
/// blocks, or times whose window arithmetic could overflow.
pub(crate) fn generate(
    direct: &DirectColumns,
    params: &FrameParams,
    layout: FrameLayout,
    hot: &HotPixelSet,
    sink: &mut dyn FrameSink,
) -> Result<Option<GenerationStats>, FramesError> {
    let events = direct.events();
    let block = DEFAULT_CHUNK_EVENTS as u64;
    if events.end - events.start < 2 * block {
        return Ok(None);
    }
    let t_first = direct
        .timestamp(events.start)
        .map_err(FramesError::source)?;
    let t_last = direct
        .timestamp(events.end - 1)
        .map_err(FramesError::source)?;
    let start = params.start_tick(t_first, layout.time_unit);
    let framing = match params.mode {
        FrameMode::TimeWindow { .. } => {
            let w = params.window_ticks(layout.time_unit)?.unwrap_or(1);
            // Window ends must not saturate (the sequential path's arithmetic saturates).
            let fits = t_last
                .checked_sub(start)
                .map(|d| d.max(0) / w)
                .and_then(|k| k.checked_add(2))
                .and_then(|k| k.checked_mul(w))
                .and_then(|span| start.checked_add(span))
                .is_some();
            if !fits {
                return Ok(None);
            }
            Framing::Window { start, w }
        }
        FrameMode::EventCount { events_per_frame } => {
            let first = first_at_or_after(direct, events.clone(), start)?;
            Framing::Count {
                start,
                first,
                target: events_per_frame,
            }
        }
    };
    let n_blocks = (events.end - events.start).div_ceil(block);
    let job = Job {
        direct,
        layout,
        framing,
        split: params.polarity == PolarityMode::Split,
        events: events.clone(),
        block,
        n_blocks,
        buffers: buffers_per_worker(layout.frame_len()),
    };
    let mut merger = Merger::new(params, layout, hot, framing)?;
    let stop = AtomicBool::new(false);
    let result = std::thread::scope(|scope| {
        let mut pieces_rx: Vec<Receiver<Msg>> = Vec::new();
        let mut returns_tx: Vec<Sender<Vec<u32>>> = Vec::new();
        let mut handles = Vec::new();
        for worker in 0..WORKERS {
            let (tx, rx) = mpsc::channel::<Msg>();
            let (ret_tx, ret_rx) = mpsc::channel::<Vec<u32>>();
            pieces_rx.push(rx);
            returns_tx.push(ret_tx);
            let (job, stop) = (&job, &stop);
            handles.push(scope.spawn(move || job.run(worker, &tx, &ret_rx, stop)));
        }
        let merged = merger.take_blocks(n_blocks, &pieces_rx, &returns_tx, sink);
        stop.store(true, Ordering::Relaxed);
        drop(pieces_rx);
        drop(returns_tx);
        let panicked = handles.into_iter().any(|h| h.join().is_err());
        match merged {
            Err(e) => Err(e),
            Ok(()) if panicked => Err(FramesError::BadEvents(
                "a frame counting thread panicked".into(),
            )),
            Ok(()) => Ok(()),
        }
    });
    result?;
    merger.finish().map(Some)
}

/// File index of the first event of `events` at or after tick `start` (binary search;
/// the stream is in time order, which the workers check).
fn first_at_or_after(
    direct: &DirectColumns,
    events: Range<u64>,
    start: i64,
) -> Result<u64, FramesError> {
    let (mut lo, mut hi) = (events.start, events.end);
    if direct.timestamp(lo).map_err(FramesError::source)? >= start {
        return Ok(lo);
    }
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if direct.timestamp(mid).map_err(FramesError::source)? < start {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// What the workers share.
struct Job<'a> {
    direct: &'a DirectColumns,
    layout: FrameLayout,
    framing: Framing,
    split: bool,
    events: Range<u64>,
    block: u64,
    n_blocks: u64,
    buffers: usize,
}

/// A worker's frame buffers: recycled through the merger, allocated up to a limit.
struct Pool<'a> {
    returned: &'a Receiver<Vec<u32>>,
    made: usize,
    limit: usize,
    frame_len: usize,
}

impl Pool<'_> {
    /// A zeroed frame buffer, or `None` when the merger has gone (it stopped).
    fn take(&mut self) -> Option<Vec<u32>> {
        let mut buf = match self.returned.try_recv() {
            Ok(b) => b,
            Err(_) if self.made < self.limit => {
                self.made += 1;
                return Some(vec![0; self.frame_len]);
            }
            Err(_) => self.returned.recv().ok()?,
        };
        buf.fill(0);
        Some(buf)
    }
}

impl Job<'_> {
    fn block_range(&self, b: u64) -> Range<u64> {
        let lo = self.events.start + b * self.block;
        lo..(lo + self.block).min(self.events.end)
    }

    /// Worker `worker`: its blocks in order, until the last, an error, or `stop`.
    fn run(
        &self,
        worker: usize,
        tx: &Sender<Msg>,
        returned: &Receiver<Vec<u32>>,
        stop: &AtomicBool,
    ) {
        let mut pool = Pool {
            returned,
            made: 0,
            limit: self.buffers,
            frame_len: self.layout.frame_len(),
        };
        let mut chunk = EventChunk::with_capacity(self.block as usize);
        let mut cells = vec![0u32; kernels::COUNT_BLOCK];
        let mut b = worker as u64;
        while b < self.n_blocks && !stop.load(Ordering::Relaxed) {
            let done = self.count_block(worker, b, &mut chunk, &mut cells, &mut pool, tx);
            let failed = done.is_err();
            if tx.send(Msg::Done(done)).is_err() || failed {
                return;
            }
            b += WORKERS as u64;
        }
    }

    /// Reads, checks and counts block `b`, sending one piece per frame it touches.
    fn count_block(
        &self,
        worker: usize,
        b: u64,
        chunk: &mut EventChunk,
        cells: &mut [u32],
        pool: &mut Pool<'_>,
        tx: &Sender<Msg>,
    ) -> Result<BlockDone, FramesError> {
        let range = self.block_range(b);
        self.direct
            .read(range.clone(), chunk)
            .map_err(FramesError::source)?;
        // The checks of `FrameBuilder::push`, resumed at this block: values, then order
        // (after the previous block's last event), naming events by stream index.
        let previous = if range.start == self.events.start {
            None
        } else {
            Some(
                self.direct
                    .timestamp(range.start - 1)
                    .map_err(FramesError::source)?,
            )
        };
        ChunkChecker::resume(
            self.layout.sensor,
            range.start - self.events.start,
            previous,
        )
        .check(chunk)?;
        let n = chunk.len();
        let start = self.framing.start();
        let skip = chunk.t.partition_point(|&t| t < start);
        let mut i = skip;
        while i < n {
            let (k, j) = match self.framing {
                Framing::Window { start, w } => {
                    let k = (i128::from(chunk.t[i]) - i128::from(start)) / i128::from(w);
                    let end = i128::from(start) + (k + 1) * i128::from(w);
                    let j = i + chunk.t[i..].partition_point(|&t| i128::from(t) < end);
                    (k as u64, j)
                }
                Framing::Count { first, target, .. } => {
                    let idx = (range.start + i as u64).saturating_sub(first);
                    let take = (target - idx % target).min((n - i) as u64);
                    (idx / target, i + take as usize)
                }
            };
            let Some(mut counts) = pool.take() else {
                return Err(FramesError::BadEvents("frame merging stopped".into()));
            };
            let w = u32::from(self.layout.sensor.width);
            let h = u32::from(self.layout.sensor.height);
            kernels::count_into(
                &mut counts,
                &chunk.x[i..j],
                &chunk.y[i..j],
                &chunk.p[i..j],
                w,
                h,
                self.split,
                cells,
            );
            let piece = Piece {
                worker,
                k,
                counts,
                events: (j - i) as u64,
                first_t: chunk.t[i],
                last_t: chunk.t[j - 1],
            };
            if tx.send(Msg::Piece(piece)).is_err() {
                return Err(FramesError::BadEvents("frame merging stopped".into()));
            }
            i = j;
        }
        Ok(BlockDone {
            events: n as u64,
            before_start: skip as u64,
            last_t: chunk.t.last().copied(),
        })
    }
}

/// The calling thread's side: pieces in stream order become frames.
struct Merger {
    layout: FrameLayout,
    framing: Framing,
    hot_linear: Vec<usize>,
    subsampler: PlaceSubsampler,
    stats: GenerationStats,
    /// The frame still open (window `next_k`, or the event-count frame being filled).
    open: Option<Piece>,
    /// The next window index to emit (time windows).
    next_k: u64,
    /// An all-zero frame for windows without events (made on first use).
    zeros: Vec<u32>,
    last_t: Option<i64>,
}

impl Merger {
    fn new(
        params: &FrameParams,
        layout: FrameLayout,
        hot: &HotPixelSet,
        framing: Framing,
    ) -> Result<Self, FramesError> {
        Ok(Self {
            layout,
            framing,
            hot_linear: hot.linear_indices(),
            subsampler: PlaceSubsampler::new(params.min_place_gap_ticks(layout.time_unit)),
            stats: GenerationStats {
                window_ticks: params.window_ticks(layout.time_unit)?,
                ..Default::default()
            },
            open: None,
            next_k: 0,
            zeros: Vec::new(),
            last_t: None,
        })
    }

    /// Takes blocks `0..n_blocks` in order from the workers (block `b` from worker
    /// `b % WORKERS`); stops at the first failed block or sink error.
    fn take_blocks(
        &mut self,
        n_blocks: u64,
        pieces: &[Receiver<Msg>],
        returns: &[Sender<Vec<u32>>],
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        for b in 0..n_blocks {
            let rx = &pieces[(b % WORKERS as u64) as usize];
            loop {
                let msg = rx.recv().map_err(|_| {
                    FramesError::BadEvents("a frame counting thread stopped early".into())
                })?;
                match msg {
                    Msg::Piece(p) => self.piece(p, returns, sink)?,
                    Msg::Done(done) => {
                        let done = done?;
                        self.stats.events_read += done.events;
                        self.stats.events_before_start += done.before_start;
                        self.last_t = done.last_t.or(self.last_t);
                        break;
                    }
                }
            }
        }
        Ok(())
    }

    fn give_back(returns: &[Sender<Vec<u32>>], piece: Piece) {
        // A worker that has stopped needs no buffers.
        let _ = returns[piece.worker].send(piece.counts);
    }

    fn piece(
        &mut self,
        p: Piece,
        returns: &[Sender<Vec<u32>>],
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        if let Some(open) = self.open.as_mut().filter(|o| o.k == p.k) {
            // The same frame continued from the previous block: sum the parts.
            for (a, b) in open.counts.iter_mut().zip(&p.counts) {
                *a += *b;
            }
            open.events += p.events;
            open.last_t = p.last_t;
            Self::give_back(returns, p);
        } else {
            match self.framing {
                Framing::Window { .. } => {
                    // Every window before this piece's is complete (an event at or after
                    // its end has arrived): the open one, then empty ones.
                    while self.next_k < p.k {
                        match self.open.take() {
                            Some(mut open) if open.k == self.next_k => {
                                self.emit_window(&mut open, sink)?;
                                Self::give_back(returns, open);
                            }
                            other => {
                                self.open = other;
                                self.emit_empty_window(sink)?;
                            }
                        }
                        self.next_k += 1;
                    }
                }
                Framing::Count { .. } => {
                    // The previous frame was emitted when it filled up.
                    if let Some(old) = self.open.take() {
                        Self::give_back(returns, old);
                    }
                }
            }
            self.open = Some(p);
        }
        if let Framing::Count { target, .. } = self.framing {
            if let Some(open) = self.open.take_if(|o| o.events == target) {
                let place = Place {
                    id: 0,
                    t_start: open.first_t,
                    t_end: open.last_t.saturating_add(1),
                    n_events: open.events,
                };
                self.emit(place, open.k, &open.counts, sink)?;
                Self::give_back(returns, open);
            }
        }
        Ok(())
    }

    fn window_place(&self, k: u64, n_events: u64) -> Place {
        let Framing::Window { start, w } = self.framing else {
            unreachable!("windows only in time-window framing")
        };
        // No overflow: `generate` checked the span of the stream's windows.
        let t_start = start + k as i64 * w;
        Place {
            id: 0,
            t_start,
            t_end: t_start + w,
            n_events,
        }
    }

    /// Emits `open` (window `next_k`) with its hot pixels removed.
    fn emit_window(
        &mut self,
        open: &mut Piece,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        let hw = self.layout.sensor.pixels();
        for c in 0..self.layout.channels {
            for &pix in &self.hot_linear {
                let v = &mut open.counts[c * hw + pix];
                open.events -= u64::from(*v);
                self.stats.events_hot += u64::from(*v);
                *v = 0;
            }
        }
        let place = self.window_place(open.k, open.events);
        self.emit(place, open.k, &open.counts, sink)
    }

    fn emit_empty_window(&mut self, sink: &mut dyn FrameSink) -> Result<(), FramesError> {
        if self.zeros.is_empty() {
            self.zeros = vec![0; self.layout.frame_len()];
        }
        let place = self.window_place(self.next_k, 0);
        let zeros = std::mem::take(&mut self.zeros);
        let result = self.emit(place, self.next_k, &zeros, sink);
        self.zeros = zeros;
        result
    }

    /// The sequential builder's `emit`: subsampling, ids, statistics.
    fn emit(
        &mut self,
        mut place: Place,
        window_index: u64,
        counts: &[u32],
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        self.stats.frames_before_subsampling += 1;
        if self.subsampler.keep(place.t_start) {
            place.id = u32::try_from(self.stats.frames_kept).map_err(|_| {
                FramesError::InvalidParams("more than 4 billion frames: use longer windows".into())
            })?;
            sink.frame(place, window_index, counts)?;
            self.stats.frames_kept += 1;
            self.stats.events_in_kept_frames += place.n_events;
        }
        Ok(())
    }

    /// The sequential builder's `finish`: the open frame is dropped (its hot events still
    /// counted for time windows); the start offset must not pass the last event.
    fn finish(self) -> Result<GenerationStats, FramesError> {
        let mut stats = self.stats;
        let start = self.framing.start();
        stats.start_tick = Some(start);
        if let Some(last) = self.last_t {
            if last < start {
                return Err(FramesError::InvalidParams(format!(
                    "the start offset puts the first frame at tick {start}, after the last event (tick {last})"
                )));
            }
        }
        if let (Framing::Window { .. }, Some(open)) = (self.framing, &self.open) {
            let hw = self.layout.sensor.pixels();
            for c in 0..self.layout.channels {
                for &pix in &self.hot_linear {
                    stats.events_hot += u64::from(open.counts[c * hw + pix]);
                }
            }
        }
        Ok(stats)
    }
}
