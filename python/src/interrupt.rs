//! Long runs without the GIL, ended by Ctrl-C through the engine's interrupt request.
//!
//! [`run`] clears the engine's process-wide request ([`continuation::interrupt`]), puts
//! the run on a thread of its own and lets the calling thread wait without the GIL,
//! looking for signals every [`POLL`]. When a signal handler raises (Ctrl-C raises
//! `KeyboardInterrupt`) it asks the engine to stop ([`interrupt::request`]): every
//! running curve ends at its next accepted point with `Stop::Interrupted`, keeping its
//! points, and an exploration stops between rounds. The run then returns what it
//! computed, and the caller raises the signal's exception with it.
//!
//! The request is process-wide, as the signal is: Ctrl-C during a run from one Python
//! thread also ends the runs of other Python threads of the same process.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{mpsc, OnceLock};
use std::time::Duration;

use continuation::interrupt;
use pyo3::prelude::*;

use crate::errors::BifurcarError;

/// How often the waiting thread looks for signals.
const POLL: Duration = Duration::from_millis(25);

/// Stack of the run threads (the engine keeps small matrices on the stack).
const STACK_BYTES: usize = 16 << 20;

/// The result of a run, and the signal that ended it early, if one did.
pub struct Outcome<T> {
    /// What the run returned.
    pub value: T,
    /// The exception a signal handler raised during the run (`KeyboardInterrupt` for
    /// Ctrl-C); the engine was then asked to stop, so `value` holds a partial result.
    pub interrupted: Option<PyErr>,
}

/// The threads runs go on: a rayon pool (one thread per core) with large stacks, made
/// once, so that a call does not pay for a new thread. Families and explorations run
/// their members in the same pool.
fn pool() -> PyResult<&'static rayon::ThreadPool> {
    static POOL: OnceLock<Result<rayon::ThreadPool, String>> = OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .thread_name(|i| format!("bifurcar-{i}"))
            .stack_size(STACK_BYTES)
            .build()
            .map_err(|e| e.to_string())
    })
    .as_ref()
    .map_err(|e| BifurcarError::new_err(format!("cannot start the run threads: {e}")))
}

/// Runs `job` on a thread of [`pool`] while the calling thread waits without the GIL and
/// turns a signal into the engine's interrupt request (see the module doc). A panic in
/// the engine becomes a [`BifurcarError`].
pub fn run<T: Send>(py: Python<'_>, job: impl FnOnce() -> T + Send) -> PyResult<Outcome<T>> {
    let pool = pool()?;
    interrupt::clear();
    py.detach(|| {
        let (send, receive) = mpsc::channel();
        pool.in_place_scope(|scope| {
            scope.spawn(move |_| {
                let result = catch_unwind(AssertUnwindSafe(job));
                // The receiver outlives the scope; a failed send cannot happen.
                let _ = send.send(result);
            });
            let mut interrupted = None;
            loop {
                match receive.recv_timeout(POLL) {
                    Ok(Ok(value)) => return Ok(Outcome { value, interrupted }),
                    Ok(Err(panic)) => return Err(internal_error(panic)),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupted.is_none() {
                            if let Err(signal) = Python::attach(|py| py.check_signals()) {
                                interrupt::request();
                                interrupted = Some(signal);
                            }
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(BifurcarError::new_err(
                            "internal error: the run ended without a result",
                        ))
                    }
                }
            }
        })
    })
}

/// The exception of a panic in the engine.
fn internal_error(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    BifurcarError::new_err(format!("internal error in the engine: {message}"))
}
