//! Frame generation on several cores for compressed recordings: each worker decodes whole
//! HDF5 chunks on its own core and frames them there, in stream order.
//!
//! Why: on a compressed file decoding is most of the work (the benchmark's gzip file: about
//! 0.5 CPU seconds of inflating for 50 million events, against about 0.1 for checking and
//! counting them). The reader's own parallel decoding spreads the chunks of one read over
//! the rayon pool, which leaves cores idle at the end of every read, and the prefetching
//! pipeline then frames the decoded events on another thread, moving every event between
//! cores. Here each worker claims the next chunk (the same HDF5 chunk of all four columns),
//! reads its stored bytes with a positioned read and decodes it without the libhdf5 lock
//! ([`DirectColumns`]), then, when the chunk's turn comes, frames it with the one shared
//! sequential [`FrameBuilder`] on the same core while the events are still in its caches.
//! The other workers decode the next chunks meanwhile; a worker holds one claim (a few
//! whole chunks, at least `READ_EVENTS` events) at a time, so memory is a few chunks per
//! worker whatever the recording's length.
//!
//! The builder sees every event, in stream order, exactly as [`generate_frames`] feeds it,
//! so frames, places and statistics are the sequential builder's by construction; only the
//! chunk boundaries differ, and the builder's output does not depend on them.
//!
//! Errors: the first failure in stream order is reported — a bad event (checked by the
//! builder, named as the sequential builder names it), or a claim that cannot be read,
//! decoded or converted (reported at its turn, after every earlier claim was framed).
//! With one fault in a recording (or none in the same 2^18 events as another) that is the
//! error [`generate_frames`] reports. It reads 2^18 events at a time, decoding and
//! converting all of them before checking any, so when such a read holds a bad event and,
//! later in it, a corrupt chunk or a value no conversion accepts, it reports the later
//! fault; this path reports the earlier one.
//!
//! [`generate_frames`]: crate::generate_frames

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

use eventlab_core::EventChunk;
use eventlab_events::DirectColumns;

use crate::generate::{FrameBuilder, FrameSink, GenerationStats};
use crate::FramesError;

/// The framing side, passed from chunk to chunk in stream order.
struct Turn<'s> {
    /// The chunk whose turn it is.
    next: u64,
    builder: FrameBuilder,
    sink: &'s mut (dyn FrameSink + Send),
    /// The first error; every worker stops at it.
    failed: Option<FramesError>,
}

struct Shared<'a, 's> {
    direct: &'a DirectColumns,
    chunk_len: u64,
    /// The next chunk to claim.
    claim: AtomicU64,
    /// One past the last chunk.
    end: u64,
    turn: Mutex<Turn<'s>>,
    turn_cv: Condvar,
}

/// Locks `m`, ignoring poisoning (a worker that panicked has recorded a failure first, and
/// the turn is consistent at every unlock).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Records a failure if a worker unwinds, so that the others stop waiting for its chunk
/// (the panic itself is then resumed on the calling thread).
struct PanicGuard<'g, 'a, 's>(&'g Shared<'a, 's>);

impl Drop for PanicGuard<'_, '_, '_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            lock(&self.0.turn).failed.get_or_insert_with(|| {
                FramesError::BadEvents("a framing worker thread panicked".into())
            });
            self.0.turn_cv.notify_all();
        }
    }
}

/// Frames the events of `direct` with `builder` on `workers` workers (the calling thread is
/// one), `chunk_len` events per claimed chunk (the file's chunk length, so that each
/// stored chunk is decoded once).
pub(super) fn generate_by_chunks(
    direct: &DirectColumns,
    chunk_len: u64,
    builder: FrameBuilder,
    workers: usize,
    sink: &mut (dyn FrameSink + Send),
) -> Result<GenerationStats, FramesError> {
    let events = direct.events();
    let chunk_len = chunk_len.max(1);
    let first = events.start / chunk_len;
    let shared = Shared {
        direct,
        chunk_len,
        claim: AtomicU64::new(first),
        end: events.end.div_ceil(chunk_len),
        turn: Mutex::new(Turn {
            next: first,
            builder,
            sink,
            failed: None,
        }),
        turn_cv: Condvar::new(),
    };
    let work = || {
        let _guard = PanicGuard(&shared);
        work_on_chunks(&shared);
    };
    std::thread::scope(|scope| {
        // A thread that cannot be started is one worker fewer; the calling thread is one.
        let others: Vec<_> = (1..workers.max(1))
            .filter_map(|_| std::thread::Builder::new().spawn_scoped(scope, work).ok())
            .collect();
        work();
        for h in others {
            if let Err(panic) = h.join() {
                std::panic::resume_unwind(panic);
            }
        }
    });
    let turn = shared.turn.into_inner().unwrap_or_else(|p| p.into_inner());
    match turn.failed {
        Some(e) => Err(e),
        None => turn.builder.finish(),
    }
}

/// One worker: claims chunks in order until none is left or a chunk failed.
fn work_on_chunks(sh: &Shared<'_, '_>) {
    let events = sh.direct.events();
    let mut chunk = EventChunk::default();
    loop {
        let c = sh.claim.fetch_add(1, Ordering::Relaxed);
        if c >= sh.end {
            return;
        }
        let range = (c * sh.chunk_len).max(events.start)..((c + 1) * sh.chunk_len).min(events.end);
        // The reader's checks are off on this path: `read` only reads and converts.
        let read = sh
            .direct
            .read(range, &mut chunk)
            .map_err(FramesError::source);
        let mut turn = lock(&sh.turn);
        while turn.next != c && turn.failed.is_none() {
            turn = sh.turn_cv.wait(turn).unwrap_or_else(|p| p.into_inner());
        }
        if turn.failed.is_some() {
            return;
        }
        let framed = read.and_then(|()| {
            let Turn { builder, sink, .. } = &mut *turn;
            builder.push(&chunk, &mut **sink)
        });
        let stop = match framed {
            Ok(()) => {
                turn.next = c + 1;
                false
            }
            Err(e) => {
                turn.failed = Some(e);
                true
            }
        };
        drop(turn);
        sh.turn_cv.notify_all();
        if stop {
            return;
        }
    }
}
