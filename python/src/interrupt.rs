//! Long runs without the GIL, ended by Ctrl-C.
//!
//! A run goes on a worker thread while the calling thread, detached from the interpreter,
//! checks for signals every [`POLL`]. On Ctrl-C the problem the engine evaluates starts
//! returning NaN (see [`Cancellable`]), so every following Newton step fails and the
//! engine ends the run the way it ends any run that cannot go on: with the branch
//! computed so far. The engine has no cancellation hook of its own yet.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use continuation::problem::Dual5;
use continuation::{Branch, DynProblem, Point, ProblemInfo, Scalar, SpecialPoint};
use num_dual::{Dual64, HyperDual64, HyperHyperDual64};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use crate::errors::BifurcarError;

/// How often the waiting thread checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

/// Stack of the worker thread (the engine keeps small matrices on the stack).
const STACK_BYTES: usize = 16 << 20;

/// A problem whose evaluations become NaN once `cancel` is set.
pub struct Cancellable<'a> {
    inner: &'a dyn DynProblem,
    cancel: &'a AtomicBool,
}

impl Cancellable<'_> {
    fn cancelled<S: Scalar>(&self, f: &mut [S]) {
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

/// Runs `job` on `problem` without the GIL on a worker thread; Ctrl-C makes the problem
/// return NaN so that the engine stops soon with what it has. A panic in the engine
/// becomes a [`BifurcarError`].
pub fn run<T: Send>(
    py: Python<'_>,
    problem: &dyn DynProblem,
    job: impl FnOnce(&dyn DynProblem) -> T + Send,
) -> PyResult<Outcome<T>> {
    let cancel = AtomicBool::new(false);
    let wrapped = Cancellable {
        inner: problem,
        cancel: &cancel,
    };
    py.detach(|| {
        std::thread::scope(|scope| {
            let (send, receive) = mpsc::channel();
            let worker = std::thread::Builder::new()
                .name("bifurcar-run".into())
                .stack_size(STACK_BYTES)
                .spawn_scoped(scope, move || {
                    // The receiver outlives the worker; a failed send cannot happen.
                    let _ = send.send(job(&wrapped));
                })
                .map_err(|e| BifurcarError::new_err(format!("cannot start a run thread: {e}")))?;
            let mut interrupted = None;
            loop {
                match receive.recv_timeout(POLL) {
                    Ok(value) => return Ok(Outcome { value, interrupted }),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupted.is_none() {
                            if let Err(signal) = Python::attach(|py| py.check_signals()) {
                                cancel.store(true, Ordering::Relaxed);
                                interrupted = Some(signal);
                            }
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        let message = match worker.join() {
                            Err(panic) => panic
                                .downcast_ref::<&str>()
                                .map(|s| s.to_string())
                                .or_else(|| panic.downcast_ref::<String>().cloned())
                                .unwrap_or_else(|| "unknown panic".into()),
                            Ok(()) => "the run thread ended without a result".into(),
                        };
                        return Err(BifurcarError::new_err(format!(
                            "internal error in the engine: {message}"
                        )));
                    }
                }
            }
        })
    })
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
