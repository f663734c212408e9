//! Frame generation on several cores.
//!
//! Compressed recordings (chunked alike in all four columns) go to `chunks`: workers
//! decode whole chunks and frame them in order with the sequential builder. The rest of
//! this module is about recordings stored without filters.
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
//!   a sink sees exactly the calls the sequential [`crate::FrameBuilder`] makes: same
//!   frames, same places (ids after place subsampling, which is decided in that order), same
//!   window indices. The statistics are the same too.
//! - Checks: every event's coordinates and polarity are tested in the counting loop
//!   (`kernels::cell_indices`), and every adjacent pair of timestamps once (a
//!   worker gets the timestamp before its first event with its claim). When events are
//!   bad, the error returned is that of the earliest frame with a bad event, naming the
//!   same event and in the same words as the sequential builder.
//!
//! Not taken (the sequential pipeline is used instead): a reader with its own streaming
//! checks on (the pipeline reports the reader's errors, with file indices), one core,
//! short recordings; for compressed files, columns chunked differently, chunks longer than
//! 2^20 events or fewer than two, a pipeline the `rawchunk` decoder does not handle
//! (shuffle alone, other filters), unwritten chunks, a user block; for plain files,
//! event-count frames with hot pixels (where a frame ends depends on every earlier hot
//! event; the compressed path handles them) and a start offset after the last event.
//!
//! When an error is returned, the sink has been given the frames before the first bad
//! event's frame, which is not exactly what the sequential builder gives it (that one
//! stops at the bad event's chunk); a sink's contents after an error are not part of the
//! contract (the frames file writer discards them).

mod chunks;
mod plan;
mod shared;
mod worker;

use std::sync::atomic::AtomicU64;
use std::sync::{Condvar, Mutex};

use eventlab_core::EventSource;
use eventlab_events::{DirectColumns, EventReader};

use crate::generate::{
    generate_frames_prefetched, layout_for, validate, FrameBuilder, FrameSink, GenerationStats,
};
use crate::params::{FrameMode, FrameParams};
use crate::subsample::PlaceSubsampler;
use crate::{FramesError, HotPixelSet};

use plan::Plan;
use shared::{Chain, PanicGuard, Shared, Start, Turn};
use worker::Worker;

/// Recordings with fewer events are framed by the sequential pipeline: starting workers
/// would cost more than it saves.
pub const MIN_PARALLEL_EVENTS: u64 = 1 << 20;

/// At most this many workers: each frame's timestamps are scanned before the next frame
/// can be claimed, so more workers than this would mostly wait for the chain.
const MAX_WORKERS: usize = 4;

/// Compressed files with longer chunks are framed by the pipeline: a worker of the
/// compressed path holds about 30 bytes per event of a chunk (the decoded events, the
/// stored bytes, a decoded chunk for partial reads, the decoder's scratch), so 2^20-event
/// chunks cost about 30 MB per worker.
const MAX_CHUNK_EVENTS: u64 = 1 << 20;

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

/// Generates the frames of the events `reader` has not handed out yet, on up to four cores
/// when the file allows it (see the module doc), else through [`generate_frames_prefetched`].
/// Same frames, places and statistics either way, and the same errors but for the case
/// the `chunks` module doc describes. On success the reader is at the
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
    if let Some((direct, chunk_len)) = compressed_columns(reader, options) {
        let builder = FrameBuilder::new(params, layout, hot)?;
        let workers = options.workers.clamp(1, MAX_WORKERS);
        let stats = chunks::generate_by_chunks(&direct, chunk_len, builder, workers, sink)?;
        reader
            .seek_index(direct.events().end)
            .map_err(FramesError::source)?;
        return Ok(stats);
    }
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
/// workers (on a plain file it still falls back when every event lies before the start
/// tick).
pub fn runs_in_parallel(
    reader: &mut EventReader,
    params: &FrameParams,
    hot: &HotPixelSet,
    options: ParallelOptions,
) -> bool {
    compressed_columns(reader, options).is_some()
        || parallel_columns(reader, params, hot, options).is_some()
}

/// The positioned-read handle and the events per claim for the compressed path
/// ([`chunks::generate_by_chunks`]), when this run can use it: a compressed file chunked
/// alike in all four columns, in chunks of at most [`MAX_CHUNK_EVENTS`], at least two of
/// them; the reader's own checks off, two workers or more, enough events.
fn compressed_columns(
    reader: &mut EventReader,
    options: ParallelOptions,
) -> Option<(DirectColumns, u64)> {
    if options.workers < 2 || reader.stream_checks() {
        return None;
    }
    let direct = reader.direct_compressed_columns()?;
    let r = direct.events();
    let chunk_len = direct.chunk_len()?.max(1);
    let chunks = r.end.div_ceil(chunk_len) - r.start / chunk_len;
    let fits = chunk_len <= MAX_CHUNK_EVENTS && chunks >= 2;
    // Claims of whole chunks, at least READ_EVENTS events each (small chunks would
    // otherwise cost a turn of the turnstile every few events).
    let claim = chunk_len * READ_EVENTS.div_ceil(chunk_len);
    (fits && r.end - r.start >= options.min_events.max(1)).then_some((direct, claim))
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

/// Frames `plan` on `workers` workers (the calling thread is one) and returns the
/// statistics, or the error of the earliest frame that failed.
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
