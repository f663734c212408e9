//! What the workers share while they run: the claiming chain (which frame comes next and
//! where it starts), the sink's turnstile (frames are given in order, on whichever worker
//! made them), and the earliest failure.
//!
//! Why a module of its own: these are the only places where workers wait for one another,
//! and each wait is paired with a failure test so that no worker sleeps past an error.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

use eventlab_core::Place;
use eventlab_events::DirectColumns;

use super::plan::{Delimit, Plan};
use crate::accumulator::Accumulator;
use crate::generate::FrameSink;
use crate::subsample::PlaceSubsampler;
use crate::FramesError;

/// Where a claimed frame starts: its first event's file index and the timestamp before it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Start {
    pub(super) index: u64,
    pub(super) prev_t: Option<i64>,
}

/// The claiming chain: the next frame to claim and, once known, where it starts.
pub(super) struct Chain {
    pub(super) k: u64,
    pub(super) next: Option<Start>,
    pub(super) ended: bool,
}

/// The sink's side: whose turn it is, and what was kept.
pub(super) struct Turn<'s> {
    pub(super) next: u64,
    pub(super) sink: &'s mut (dyn FrameSink + Send),
    pub(super) subsampler: PlaceSubsampler,
    pub(super) frames_before_subsampling: u64,
    pub(super) frames_kept: u64,
    pub(super) events_in_kept_frames: u64,
}

pub(super) struct Shared<'a, 's> {
    pub(super) plan: &'a Plan,
    pub(super) direct: &'a DirectColumns,
    pub(super) chain: Mutex<Chain>,
    pub(super) chain_cv: Condvar,
    pub(super) turn: Mutex<Turn<'s>>,
    pub(super) turn_cv: Condvar,
    /// The earliest frame that failed (`u64::MAX`: none).
    pub(super) failed_at: AtomicU64,
    /// Its error.
    pub(super) error: Mutex<Option<(u64, FramesError)>>,
}

/// Locks `m`, ignoring poisoning (a worker that panicked has already recorded a failure,
/// and the values behind these locks stay consistent at every unlock).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Shared<'_, '_> {
    pub(super) fn failed_before(&self, k: u64) -> bool {
        self.failed_at.load(Ordering::Acquire) < k
    }

    /// Records that frame `k` failed with `e` (the earliest failure wins) and wakes every
    /// waiting worker.
    pub(super) fn fail(&self, k: u64, e: FramesError) {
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
    pub(super) fn claim(&self) -> Option<(u64, Start, bool)> {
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
    pub(super) fn publish(&self, k: u64, next: Option<Start>) {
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
    pub(super) fn emit(
        &self,
        k: u64,
        mut place: Place,
        counts: &Accumulator,
    ) -> Result<bool, FramesError> {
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
            counts.give(place, k, &mut *turn.sink)?;
            turn.frames_kept += 1;
            turn.events_in_kept_frames += place.n_events;
        }
        turn.next = k + 1;
        drop(turn);
        self.turn_cv.notify_all();
        Ok(true)
    }
}

/// Records a failure if a worker unwinds, so that the others stop waiting for its frames
/// (the panic itself is then resumed on the calling thread).
pub(super) struct PanicGuard<'g, 'a, 's>(pub(super) &'g Shared<'a, 's>);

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
