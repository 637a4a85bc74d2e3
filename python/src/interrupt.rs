//! Long runs without the GIL, ended by Ctrl-C.
//!
//! A run of one branch goes on the calling thread, detached from the interpreter, and
//! checks for signals from the problem's evaluations every [`POLL`] ([`run_inline`]); a
//! family or an exploration goes on a thread pool while the calling thread waits and
//! checks for signals every [`POLL`] ([`run`]). On Ctrl-C the problem the engine
//! evaluates starts returning NaN (see [`Cancellable`]), so every following Newton step
//! fails and the engine ends the run the way it ends any run that cannot go on: with the
//! branch computed so far. The engine has no cancellation hook of its own yet.

use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Mutex, OnceLock};
use std::thread::ThreadId;
use std::time::{Duration, Instant};

use continuation::problem::Dual5;
use continuation::{Branch, DynProblem, Point, ProblemInfo, Scalar, SpecialPoint};
use num_dual::{Dual64, HyperDual64, HyperHyperDual64};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use crate::errors::BifurcarError;

/// How often the waiting thread checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

/// Stack of the run threads (the engine keeps small matrices on the stack).
const STACK_BYTES: usize = 16 << 20;

/// Evaluations between two looks at the clock of an inline run's signal check.
const EVALUATIONS_PER_LOOK: u32 = 4096;

thread_local! {
    /// Evaluations made on this thread, for [`SignalCheck::tick`].
    static EVALUATIONS: Cell<u32> = const { Cell::new(0) };
}

/// The signal check of a run on the calling thread: every [`EVALUATIONS_PER_LOOK`]
/// evaluations on that thread it looks at the clock, and every [`POLL`] it attaches to
/// the interpreter to run the signal handlers.
struct SignalCheck {
    owner: ThreadId,
    last: Mutex<Instant>,
    interrupted: Mutex<Option<PyErr>>,
}

impl SignalCheck {
    fn tick(&self, cancel: &AtomicBool) {
        let n = EVALUATIONS.with(|c| {
            let n = c.get().wrapping_add(1);
            c.set(n);
            n
        });
        if n % EVALUATIONS_PER_LOOK != 0 || std::thread::current().id() != self.owner {
            return;
        }
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        if last.elapsed() < POLL {
            return;
        }
        *last = Instant::now();
        if let Err(signal) = Python::attach(|py| py.check_signals()) {
            cancel.store(true, Ordering::Relaxed);
            if let Ok(mut interrupted) = self.interrupted.lock() {
                interrupted.get_or_insert(signal);
            }
        }
    }
}

/// A problem whose evaluations become NaN once `cancel` is set; on an inline run it also
/// checks for signals.
pub struct Cancellable<'a> {
    inner: &'a dyn DynProblem,
    cancel: &'a AtomicBool,
    signals: Option<&'a SignalCheck>,
}

impl Cancellable<'_> {
    fn cancelled<S: Scalar>(&self, f: &mut [S]) {
        if let Some(signals) = self.signals {
            signals.tick(self.cancel);
        }
        if self.cancel.load(Ordering::Relaxed) {
            f.fill(S::from(f64::NAN));
        }
    }
}

impl DynProblem for Cancellable<'_> {
    fn info(&self) -> &ProblemInfo {
        self.inner.info()
    }
    fn rhs_f64(&self, x: &[f64], p: &[f64], f: &mut [f64]) {
        self.inner.rhs_f64(x, p, f);
        self.cancelled(f);
    }
    fn rhs_dual(&self, x: &[Dual64], p: &[Dual64], f: &mut [Dual64]) {
        self.inner.rhs_dual(x, p, f);
        self.cancelled(f);
    }
    fn rhs_hyperdual(&self, x: &[HyperDual64], p: &[HyperDual64], f: &mut [HyperDual64]) {
        self.inner.rhs_hyperdual(x, p, f);
        self.cancelled(f);
    }
    fn rhs_hyperhyperdual(
        &self,
        x: &[HyperHyperDual64],
        p: &[HyperHyperDual64],
        f: &mut [HyperHyperDual64],
    ) {
        self.inner.rhs_hyperhyperdual(x, p, f);
        self.cancelled(f);
    }
    fn rhs_dual5(&self, x: &[Dual5], p: &[Dual5], f: &mut [Dual5]) {
        self.inner.rhs_dual5(x, p, f);
        self.cancelled(f);
    }
    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.inner.derived(x, p, out);
    }
    fn validate(&self, p: &[f64]) -> Result<(), String> {
        self.inner.validate(p)
    }
}

/// The result of a run, and whether Ctrl-C ended it early.
pub struct Outcome<T> {
    /// What the run returned.
    pub value: T,
    /// The signal's exception when Ctrl-C (or another signal handler that raised) ended
    /// the run early.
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

/// Runs `job` on `problem` without the GIL on a thread of [`pool`]; Ctrl-C makes the
/// problem return NaN so that the engine stops soon with what it has. A panic in the
/// engine becomes a [`BifurcarError`].
pub fn run<T: Send>(
    py: Python<'_>,
    problem: &dyn DynProblem,
    job: impl FnOnce(&dyn DynProblem) -> T + Send,
) -> PyResult<Outcome<T>> {
    let pool = pool()?;
    let cancel = AtomicBool::new(false);
    let wrapped = Cancellable {
        inner: problem,
        cancel: &cancel,
        signals: None,
    };
    py.detach(|| {
        let (send, receive) = mpsc::channel();
        pool.in_place_scope(|scope| {
            scope.spawn(move |_| {
                let result = catch_unwind(AssertUnwindSafe(|| job(&wrapped)));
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
                                cancel.store(true, Ordering::Relaxed);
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

/// Runs `job` on `problem` on the calling thread without the GIL, checking for signals
/// from the problem's evaluations; Ctrl-C makes the problem return NaN so that the
/// engine stops soon with what it has. No thread hand-off: the call costs what the
/// engine costs. For runs whose work stays on the calling thread (one branch); families
/// and explorations, whose work goes to other threads, use [`run`].
pub fn run_inline<T: Send>(
    py: Python<'_>,
    problem: &dyn DynProblem,
    job: impl FnOnce(&dyn DynProblem) -> T + Send,
) -> PyResult<Outcome<T>> {
    let cancel = AtomicBool::new(false);
    let signals = SignalCheck {
        owner: std::thread::current().id(),
        last: Mutex::new(Instant::now()),
        interrupted: Mutex::new(None),
    };
    let wrapped = Cancellable {
        inner: problem,
        cancel: &cancel,
        signals: Some(&signals),
    };
    let value = py
        .detach(|| catch_unwind(AssertUnwindSafe(|| job(&wrapped))))
        .map_err(internal_error)?;
    let interrupted = signals.interrupted.into_inner().unwrap_or(None);
    Ok(Outcome { value, interrupted })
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

/// Whether every number of a point (other than its named values) is finite.
fn finite_point(p: &Point) -> bool {
    p.parameter.is_finite()
        && p.x.iter().all(|v| v.is_finite())
        && p.eigenvalues.iter().flatten().all(|v| v.is_finite())
        && p.multipliers.iter().flatten().all(|v| v.is_finite())
        && p.period.is_none_or(f64::is_finite)
}

/// Whether every number of a special point (other than its named values) is finite.
fn finite_special(s: &SpecialPoint) -> bool {
    s.parameter.is_finite()
        && s.residual.is_finite()
        && s.x.iter().all(|v| v.is_finite())
        && s.eigenvalues.iter().flatten().all(|v| v.is_finite())
        && s.multipliers.iter().flatten().all(|v| v.is_finite())
        && s.period.is_none_or(f64::is_finite)
        && s.frequency.is_none_or(f64::is_finite)
}

/// The part of an interrupted run's branch that was computed before Ctrl-C: the points
/// and special points with finite numbers, and a termination that says so.
pub fn computed_part(mut branch: Branch) -> Branch {
    branch.points.retain(finite_point);
    let last = branch.points.iter().map(|p| p.index).max();
    branch
        .special_points
        .retain(|s| finite_special(s) && last.is_some_and(|last| s.index <= last));
    branch.termination.reason = format!(
        "interrupted by Ctrl-C (the engine then stopped with: {})",
        branch.termination.reason
    );
    branch
}

/// Whether `error` is the KeyboardInterrupt of Ctrl-C.
pub fn is_keyboard_interrupt(py: Python<'_>, error: &PyErr) -> bool {
    error.is_instance_of::<PyKeyboardInterrupt>(py)
}
