//! A request, from outside a run, that every running curve end at its next accepted point.
//!
//! Interrupts are process-wide, as the signal that usually asks for one (Ctrl-C) is: a
//! handler (the CLI's, or the Python package's) calls [`request`]; the tracer reads
//! [`requested`] once per accepted step, ends the curve with
//! [`Stop::Interrupted`](crate::termination::Stop::Interrupted) and returns everything
//! computed so far, so the caller can still write the branch. Whoever starts a new run
//! after an interrupt calls [`clear`] first.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running curve to stop at its next accepted point. Safe to call from a
/// signal handler (one atomic store).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraws a request, so that the next run goes to its end.
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop has been requested and not cleared.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
