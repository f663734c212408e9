//! SIGINT/SIGTERM turn into a cancellation flag the executors poll.
//!
//! Why: a batch that is interrupted must take its children down with it (they run in their
//! own process groups, so the terminal's Ctrl-C does not reach them) and must not record
//! the runs it interrupted as failed. A kill -9 of the batch cannot be caught; for that case
//! every child is started with PR_SET_PDEATHSIG (see [`crate::child`]).

use std::sync::atomic::{AtomicI32, Ordering};

static RECEIVED: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    RECEIVED.store(sig, Ordering::SeqCst);
}

/// Installs the handlers for SIGINT and SIGTERM (idempotent).
pub fn install() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: sigaction with a zeroed struct and a handler that only stores to an atomic
        // (async-signal-safe).
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(sig, &action, std::ptr::null_mut());
        }
    }
}

/// The signal received since the last [`clear`], if any.
pub fn received() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Forgets a received signal (a library caller that handled it).
pub fn clear() {
    RECEIVED.store(0, Ordering::SeqCst);
}
