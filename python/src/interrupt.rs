//! Long runs without the GIL, ended by Ctrl-C through the engine's interrupt request.
//!
//! [`run`] and [`run_parallel`] clear the engine's process-wide request
//! ([`continuation::interrupt`]) and run a job without the GIL. Ctrl-C asks the engine to
//! stop ([`interrupt::request`]): every running curve ends at its next accepted point with
//! `Stop::Interrupted`, keeping its points, and an exploration stops between rounds. The
//! run then returns what it computed, and the caller raises the signal's exception
//! (`KeyboardInterrupt` from Python's handler) with it.
//!
//! How Ctrl-C reaches the engine depends on the calling thread:
//! - On Python's main thread (on Unix), the job runs on the calling thread itself, so a
//!   call pays no hand-off to another thread. For the duration of the call a SIGINT
//!   handler ([`sigint`]) asks the engine to stop and passes the signal on to the handler
//!   it replaced (Python's), which it restores afterwards; Python's handler then runs when
//!   the call ends (a handler that raises nothing leaves the call returning the partial
//!   result). Only SIGINT stops such a run: the Python handlers of other signals run
//!   when it returns. When SIGINT's handler is `SIG_DFL` or `SIG_IGN` (no Python handler),
//!   none is installed and the signal acts as it would anyway.
//! - On other threads (and other platforms), the job goes on a thread of the package's
//!   pool while the calling thread waits, looking for signals every [`POLL`] and asking
//!   the engine to stop when a Python signal handler raises. Python runs signal handlers
//!   on its main thread only, so Ctrl-C reaches such a run only through the request of a
//!   run on the main thread.
//!
//! The request is process-wide, as the signal is: Ctrl-C during a run from one Python
//! thread also ends the runs of other Python threads of the same process.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{mpsc, OnceLock};
use std::time::Duration;

use continuation::interrupt;
use pyo3::prelude::*;

use crate::errors::BifurcarError;

/// How often a thread waiting for the pool looks for signals.
const POLL: Duration = Duration::from_millis(25);

/// Stack of the pool threads (the engine keeps small matrices on the stack).
const STACK_BYTES: usize = 16 << 20;

/// The result of a run, and the signal that ended it early, if one did.
pub struct Outcome<T> {
    /// What the run returned.
    pub value: T,
    /// The exception a signal handler raised during the run (`KeyboardInterrupt` for
    /// Ctrl-C); the engine was then asked to stop, so `value` holds a partial result.
    pub interrupted: Option<PyErr>,
}

/// The threads of runs started from threads other than the main one, and of the members
/// of families and explorations: a rayon pool (one thread per core) with large stacks,
/// made once, so that a call does not pay for a new thread.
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

/// Runs `job` without the GIL, ending it on Ctrl-C (see the module doc): on the calling
/// thread when that is Python's main thread, else on a thread of [`pool`]. A panic in the
/// engine becomes a [`BifurcarError`].
pub fn run<T: Send>(py: Python<'_>, job: impl FnOnce() -> T + Send) -> PyResult<Outcome<T>> {
    interrupt::clear();
    #[cfg(unix)]
    if sigint::on_main_thread(py)? {
        return sigint::run_here(py, job);
    }
    on_pool(py, pool()?, job)
}

/// As [`run`], for a job that runs members in parallel (families, explorations): the job
/// runs inside [`pool`], so that its parallel members do too.
pub fn run_parallel<T: Send>(
    py: Python<'_>,
    job: impl FnOnce() -> T + Send,
) -> PyResult<Outcome<T>> {
    let pool = pool()?;
    interrupt::clear();
    #[cfg(unix)]
    if sigint::on_main_thread(py)? {
        return sigint::run_here(py, || pool.install(job));
    }
    on_pool(py, pool, job)
}

/// Runs `job` on a thread of `pool` while the calling thread waits without the GIL and
/// turns a signal into the engine's interrupt request.
fn on_pool<T: Send>(
    py: Python<'_>,
    pool: &rayon::ThreadPool,
    job: impl FnOnce() -> T + Send,
) -> PyResult<Outcome<T>> {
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

/// Runs on Python's main thread itself, with a SIGINT handler for the duration of a run.
#[cfg(unix)]
mod sigint {
    use std::mem::MaybeUninit;
    use std::panic::{catch_unwind, AssertUnwindSafe};
    use std::ptr;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

    use continuation::interrupt;
    use pyo3::prelude::*;
    use pyo3::sync::PyOnceLock;

    use super::{internal_error, Outcome};

    /// Whether SIGINT arrived since [`Handler::install`].
    static SEEN: AtomicBool = AtomicBool::new(false);
    /// The replaced handler's function, which [`on_sigint`] passes the signal on to.
    static PREVIOUS: AtomicUsize = AtomicUsize::new(0);
    /// Whether the replaced handler takes `siginfo_t` (`SA_SIGINFO`).
    static PREVIOUS_SIGINFO: AtomicBool = AtomicBool::new(false);

    /// Whether the calling thread is Python's main thread, the one that runs signal
    /// handlers (asked each call: a fork from another thread makes that one the main).
    pub fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
        static MAIN_THREAD: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
        let main_thread = MAIN_THREAD.import(py, "threading", "main_thread")?;
        let ident: Option<u64> = main_thread.call0()?.getattr("ident")?.extract()?;
        // `threading.get_ident()` is `pthread_self()` as an integer.
        // SAFETY: pthread_self has no preconditions.
        let this = unsafe { libc::pthread_self() } as u64;
        Ok(ident == Some(this))
    }

    /// Runs `job` on the calling thread (Python's main thread) without the GIL, with
    /// [`Handler`] installed; after a SIGINT, the Python handler's exception (if it
    /// raised one) is the outcome's `interrupted`.
    pub fn run_here<T: Send>(
        py: Python<'_>,
        job: impl FnOnce() -> T + Send,
    ) -> PyResult<Outcome<T>> {
        let (result, ctrl_c) = py.detach(|| {
            let handler = Handler::install();
            let result = catch_unwind(AssertUnwindSafe(job));
            (result, handler.is_some_and(Handler::restore))
        });
        let value = result.map_err(internal_error)?;
        let interrupted = if ctrl_c {
            py.check_signals().err()
        } else {
            None
        };
        Ok(Outcome { value, interrupted })
    }

    /// [`on_sigint`] as SIGINT's handler, and the handler it replaced.
    struct Handler {
        previous: libc::sigaction,
    }

    impl Handler {
        /// Installs [`on_sigint`] for SIGINT, unless SIGINT's handler is `SIG_DFL` or
        /// `SIG_IGN` (then Python has no handler of its own to pass the signal on to,
        /// and the signal keeps its action).
        fn install() -> Option<Handler> {
            let mut previous = MaybeUninit::<libc::sigaction>::uninit();
            // SAFETY: a null new action only reads the present one into `previous`.
            if unsafe { libc::sigaction(libc::SIGINT, ptr::null(), previous.as_mut_ptr()) } != 0 {
                return None;
            }
            // SAFETY: sigaction succeeded, so it filled `previous`.
            let previous = unsafe { previous.assume_init() };
            if previous.sa_sigaction == libc::SIG_DFL || previous.sa_sigaction == libc::SIG_IGN {
                return None;
            }
            SEEN.store(false, Ordering::SeqCst);
            PREVIOUS.store(previous.sa_sigaction, Ordering::SeqCst);
            PREVIOUS_SIGINFO.store(previous.sa_flags & libc::SA_SIGINFO != 0, Ordering::SeqCst);
            let mut action = previous;
            action.sa_sigaction = on_sigint as *const () as libc::sighandler_t;
            action.sa_flags = previous.sa_flags | libc::SA_SIGINFO;
            // SAFETY: `action` is a valid action whose handler is async-signal-safe; the
            // mask is the replaced handler's.
            if unsafe { libc::sigaction(libc::SIGINT, &action, ptr::null_mut()) } != 0 {
                return None;
            }
            Some(Handler { previous })
        }

        /// Puts the replaced handler back; whether SIGINT arrived while installed.
        fn restore(self) -> bool {
            // SAFETY: `previous` is the action sigaction reported, so valid.
            unsafe { libc::sigaction(libc::SIGINT, &self.previous, ptr::null_mut()) };
            SEEN.load(Ordering::SeqCst)
        }
    }

    /// The SIGINT handler during a run: asks the engine to stop, notes the signal, and
    /// passes it on to the replaced handler (Python's, which marks the signal for the
    /// interpreter). Async-signal-safe: atomic loads and stores, then that handler.
    extern "C" fn on_sigint(
        signal: libc::c_int,
        info: *mut libc::siginfo_t,
        context: *mut libc::c_void,
    ) {
        interrupt::request();
        SEEN.store(true, Ordering::SeqCst);
        let previous = PREVIOUS.load(Ordering::SeqCst);
        if PREVIOUS_SIGINFO.load(Ordering::SeqCst) {
            // SAFETY: [`Handler::install`] stored the replaced handler's address, a
            // function of this signature since its flags have SA_SIGINFO.
            let handler: extern "C" fn(libc::c_int, *mut libc::siginfo_t, *mut libc::c_void) =
                unsafe { std::mem::transmute(previous) };
            handler(signal, info, context);
        } else {
            // SAFETY: as above, a plain handler since its flags lack SA_SIGINFO.
            let handler: extern "C" fn(libc::c_int) = unsafe { std::mem::transmute(previous) };
            handler(signal);
        }
    }
}
