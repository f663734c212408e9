//! Catching panics at the boundary.
//!
//! A panic that unwinds out of an `extern "C"` function aborts the host. Every call into
//! plugin code runs under [`guarded`], which turns a panic into an
//! [`ErrorCode::PANICKED`](crate::ErrorCode::PANICKED) error carrying the panic message and
//! its location. While a guarded call runs, the default "thread panicked" banner is
//! suppressed (the message is in the error instead); outside guarded calls the previous
//! panic hook is untouched, so test failures still print normally.

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use abi_stable::std_types::RResult;

use crate::{ErrorCode, PluginError};

thread_local! {
    static IN_GUARD: Cell<bool> = const { Cell::new(false) };
    static LAST_LOCATION: Cell<Option<(&'static str, u32)>> = const { Cell::new(None) };
}

static HOOK: Once = Once::new();

fn install_hook() {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if IN_GUARD.with(|g| g.get()) {
                // Remember where; the message travels in the payload.
                let loc = info.location().map(|l| {
                    // Leak-free: file names are 'static in practice for panics.
                    let file: &'static str = Box::leak(l.file().to_string().into_boxed_str());
                    (file, l.line())
                });
                LAST_LOCATION.with(|c| c.set(loc));
            } else {
                previous(info);
            }
        }));
    });
}

fn payload_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic with a non-text payload".to_string()
    }
}

/// Runs `f`, turning a panic into a `PANICKED` error.
pub(crate) fn guarded<T>(f: impl FnOnce() -> Result<T, PluginError>) -> RResult<T, PluginError> {
    install_hook();
    let was = IN_GUARD.with(|g| g.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    IN_GUARD.with(|g| g.set(was));
    match result {
        Ok(Ok(v)) => RResult::ROk(v),
        Ok(Err(e)) => RResult::RErr(e),
        Err(payload) => {
            let msg = payload_message(payload.as_ref());
            let at = LAST_LOCATION
                .with(|c| c.take())
                .map(|(f, l)| format!(" ({f}:{l})"))
                .unwrap_or_default();
            RResult::RErr(
                PluginError::new(
                    ErrorCode::PANICKED,
                    format!("the plugin panicked: {msg}{at}"),
                )
                .with_hint(
                    "this is a bug in the plugin; report it to its authors with the run's log",
                ),
            )
        }
    }
}
