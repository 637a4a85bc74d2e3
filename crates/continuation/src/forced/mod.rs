//! Continuation of the periodic response of a forced system `x' = f(x, t, lambda)`,
//! periodic in `t` with the period `T(lambda)` the problem declares
//! ([`crate::Problem::forcing_period`]), by one of two methods ([`ForcedMethod`]), each a
//! curve kind of the [tracer](crate::tracer) with the same test functions and derived
//! quantities:
//!
//! - `start`: the attracting response from a time integration over a number of forcing
//!   periods, or a given approximate orbit, corrected by Newton at the start parameter;
//! - `trace`: by the orthogonal collocation of the cycles ([`crate::cycles`]): the
//!   collocation equations `u' = T f(u, T t, lambda)` on `[0, 1]` bordered by
//!   `T - T(lambda) = 0` in place of a phase condition (the forcing fixes the phase),
//!   stability from the Floquet multipliers of the condensed system (none of them
//!   trivial);
//! - `harmonic_balance`: by harmonic balance: the Fourier coefficients of a response of
//!   period `K T(lambda)` (`fourier`: the series and its AFT transforms; `galerkin`: the
//!   projected equations and their exact Jacobian), stability by Hill's method (`hill`),
//!   a stop where the retained harmonics no longer resolve the response;
//! - `detection`: the test functions of folds of the response (`LPC`), period doublings
//!   (`PD`) and torus points (`NS`);
//! - `harmonics`: the derived quantities, the amplitude of each variable's first harmonic
//!   at the forcing frequency and its largest absolute value.

mod detection;
mod fourier;
mod galerkin;
mod harmonic_balance;
mod harmonics;
mod hill;
mod start;
mod trace;

/// An approximate forced response to start from: `orbit(t, x)` writes the state at time
/// `t` in `[0, T]` into `x` ([`continue_forced_from`]).
pub type GivenOrbit<'a> = &'a dyn Fn(f64, &mut [f64]);

/// Where the first response comes from.
#[derive(Clone, Copy)]
pub(super) enum Initial<'a> {
    /// A time integration from this state at `t = 0`.
    Integrate(&'a [f64]),
    /// A given orbit `x(t)` on `[0, T]`.
    Orbit(GivenOrbit<'a>),
}

use serde::{Deserialize, Serialize};

use crate::branch::Branch;
use crate::cycles::CycleSettings;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::input::{self, RunInputs};
use crate::problem::DynProblem;
use crate::settings::Settings;

/// Newton iterations allowed to turn the last integrated period into a response of
/// either method (more than a step's: the integrated orbit is not yet the discrete one).
const START_NEWTON_ITERATIONS: usize = 20;

/// How the periodic response is discretised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForcedMethod {
    /// Orthogonal collocation on a mesh (the cycles' discretisation).
    #[default]
    Collocation,
    /// Truncated Fourier series, nonlinear terms by alternating frequency-time evaluation.
    HarmonicBalance,
}

/// Options of the harmonic-balance method, with their defaults (defined once, here).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HarmonicBalanceSettings {
    /// Retained harmonics `H` of the response's fundamental frequency (default 10).
    pub harmonics: usize,
    /// `K`: responses of period `K` forcing periods (default 1, the primary response).
    pub subharmonic: usize,
    /// The run stops when the top two retained harmonics hold more than this fraction
    /// of the amplitude of the response's oscillating part (default 1e-3): the series
    /// then no longer resolves it.
    pub resolution_tolerance: f64,
}

impl Default for HarmonicBalanceSettings {
    fn default() -> Self {
        HarmonicBalanceSettings {
            harmonics: 10,
            subharmonic: 1,
            resolution_tolerance: 1e-3,
        }
    }
}

/// Options of a forced-response continuation beyond [`crate::Settings`], with their
/// defaults (defined once, here and in [`CycleSettings`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcedSettings {
    /// The discretisation (default collocation; absent in files written before harmonic
    /// balance existed).
    #[serde(default)]
    pub method: ForcedMethod,
    /// The collocation mesh, its adaptation and the stored profiles, as for cycles;
    /// `max_period` bounds the forcing period of either method (collocation ends exactly
    /// on the bound; harmonic balance, whose period follows from the parameter, at the
    /// first point beyond it). Harmonic balance stores its profiles on this mesh too.
    pub collocation: CycleSettings,
    /// The harmonic-balance truncation (used with [`ForcedMethod::HarmonicBalance`]).
    #[serde(default)]
    pub harmonic_balance: HarmonicBalanceSettings,
    /// Forcing periods integrated from the start state before the last one becomes the
    /// first response (default 200).
    pub transient_periods: usize,
}

impl Default for ForcedSettings {
    fn default() -> Self {
        ForcedSettings {
            method: ForcedMethod::default(),
            collocation: CycleSettings::default(),
            harmonic_balance: HarmonicBalanceSettings::default(),
            transient_periods: 200,
        }
    }
}

/// The error of a setting `name = value` that must be `requirement`.
fn invalid(name: &str, value: f64, requirement: &str) -> ContinuationError {
    ContinuationError::InvalidSetting {
        name: name.into(),
        value,
        requirement: requirement.into(),
    }
}

impl ForcedSettings {
    /// Checks the options; the error names the option and its value.
    pub fn check(&self) -> Result<(), ContinuationError> {
        self.collocation.check()?;
        if self.transient_periods == 0 {
            return Err(invalid("transient_periods", 0.0, "at least 1"));
        }
        let hb = &self.harmonic_balance;
        if hb.harmonics == 0 {
            return Err(invalid("harmonics", 0.0, "at least 1"));
        }
        if hb.subharmonic == 0 {
            return Err(invalid("subharmonic", 0.0, "at least 1"));
        }
        if hb.subharmonic > hb.harmonics {
            return Err(invalid(
                "subharmonic",
                hb.subharmonic as f64,
                &format!(
                    "at most harmonics = {} (the forcing frequency is harmonic K of the \
                     response)",
                    hb.harmonics
                ),
            ));
        }
        if self.method == ForcedMethod::Collocation && hb.subharmonic != 1 {
            return Err(invalid(
                "subharmonic",
                hb.subharmonic as f64,
                "1 with collocation (subharmonic responses need harmonic balance)",
            ));
        }
        if !(hb.resolution_tolerance > 0.0 && hb.resolution_tolerance <= 1.0) {
            return Err(invalid(
                "resolution_tolerance",
                hb.resolution_tolerance,
                "in (0, 1]",
            ));
        }
        Ok(())
    }

    /// The options as JSON for the branch file's settings.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "method": self.method,
            "collocation": self.collocation.to_json(),
            "harmonic_balance": self.harmonic_balance,
            "transient_periods": self.transient_periods,
        })
    }
}

/// Continues the periodic response of the forced problem `problem` in the parameter
/// `free` (the others fixed at `params`) by the method of `forced`, starting from the
/// attracting response reached by integrating `forced.transient_periods` forcing periods
/// from `x0` at `t = 0`. Fails only when the run cannot start (an autonomous problem, a
/// forcing period that is not positive and finite, bad settings, a failed integration or
/// correction); a run that starts returns the branch computed so far with the reason it
/// stopped.
pub fn continue_forced(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    x0: &[f64],
    settings: &Settings,
    forced: &ForcedSettings,
) -> Result<Branch, ContinuationError> {
    run(
        problem,
        params,
        free,
        Initial::Integrate(x0),
        settings,
        forced,
    )
}

/// [`continue_forced`] from a given approximate response instead of a time integration:
/// `orbit(t, x)` writes the state at time `t` in `[0, T]` (for example the leading-order
/// response of a slow-flow equilibrium), sampled where the method needs it and corrected
/// by Newton at the start parameter. Reaches unstable responses, which no integration
/// settles on.
pub fn continue_forced_from(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    orbit: GivenOrbit,
    settings: &Settings,
    forced: &ForcedSettings,
) -> Result<Branch, ContinuationError> {
    run(
        problem,
        params,
        free,
        Initial::Orbit(orbit),
        settings,
        forced,
    )
}

/// The run of [`continue_forced`] and [`continue_forced_from`]: the checks, then the
/// method.
fn run(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    initial: Initial,
    settings: &Settings,
    forced: &ForcedSettings,
) -> Result<Branch, ContinuationError> {
    let state = match initial {
        Initial::Integrate(x0) => Some(("the start state", x0)),
        Initial::Orbit(_) => None,
    };
    let inputs = RunInputs {
        params,
        free: &[free],
        state,
        settings,
        forced: true,
    };
    input::check(problem, &inputs)?;
    forced.check()?;
    let info = problem.info();
    let lambda = params[free];
    let mut eval = Evaluator::new(problem, params, free);
    let period = match eval.forcing_period(lambda) {
        None => {
            return Err(ContinuationError::NotForced {
                problem: info.name.clone(),
            })
        }
        Some((t, _)) if t.is_finite() && t > 0.0 => t,
        Some((t, _)) => {
            return Err(ContinuationError::InvalidForcingPeriod {
                value: t,
                parameter: info.parameters[free].name.clone(),
                at: lambda,
            })
        }
    };
    match forced.method {
        ForcedMethod::Collocation => {
            trace::continue_collocation(eval, period, initial, settings, forced)
        }
        ForcedMethod::HarmonicBalance => {
            harmonic_balance::continue_harmonic_balance(eval, period, initial, settings, forced)
        }
    }
}

#[cfg(test)]
mod tests;
