//! The periodic response of a forced problem in one parameter, set up by name.

use crate::branch::Branch;
use crate::error::ContinuationError;
use crate::forced::{
    continue_forced, continue_forced_from, ForcedMethod, ForcedSettings, GivenOrbit,
};
use crate::problem::DynProblem;

use super::names::{parameter_index, parameters, start_state};
use super::options::RunOptions;

/// The continuation of the periodic response of a forced problem `x' = f(x, t, p)` in
/// one parameter, set up by name: parameter values with [`set`](Self::set), the state
/// the transient integration starts from at `t = 0` with [`start`](Self::start), the
/// method with [`method`](Self::method) ([`harmonics`](Self::harmonics) and
/// [`subharmonic`](Self::subharmonic) for harmonic balance), every option at once with
/// [`forced_settings`](Self::forced_settings), bounds, direction
/// and step control. Names are checked when the run starts.
pub struct ForcedResponse<'a> {
    problem: &'a dyn DynProblem,
    parameter: String,
    sets: Vec<(String, f64)>,
    starts: Vec<(String, f64)>,
    options: RunOptions,
    forced: ForcedSettings,
    orbit: Option<GivenOrbit<'a>>,
}

impl<'a> ForcedResponse<'a> {
    /// The response of `problem` continued in the parameter named `parameter`.
    pub fn new(problem: &'a dyn DynProblem, parameter: &str) -> Self {
        ForcedResponse {
            problem,
            parameter: parameter.to_owned(),
            sets: Vec::new(),
            starts: Vec::new(),
            options: RunOptions::default(),
            forced: ForcedSettings::default(),
            orbit: None,
        }
    }

    /// Sets a parameter (the continuation parameter's value is its start value).
    pub fn set(mut self, name: &str, value: f64) -> Self {
        self.sets.push((name.to_owned(), value));
        self
    }

    /// Sets a component of the state the transient integration starts from.
    pub fn start(mut self, name: &str, value: f64) -> Self {
        self.starts.push((name.to_owned(), value));
        self
    }

    /// Starts from the approximate response `orbit(t, x)` (the state at `t` in `[0, T]`)
    /// corrected by Newton instead of a time integration; see [`continue_forced_from`].
    /// The [`start`](Self::start) values are then not used.
    pub fn orbit(mut self, orbit: GivenOrbit<'a>) -> Self {
        self.orbit = Some(orbit);
        self
    }

    /// Every forced-response option at once: method, collocation mesh, harmonic-balance
    /// truncation, transient length (replaces what [`method`](Self::method),
    /// [`harmonics`](Self::harmonics) and [`subharmonic`](Self::subharmonic) set before).
    pub fn forced_settings(mut self, forced: ForcedSettings) -> Self {
        self.forced = forced;
        self
    }

    /// The discretisation: collocation (the default) or harmonic balance.
    pub fn method(mut self, method: ForcedMethod) -> Self {
        self.forced.method = method;
        self
    }

    /// The harmonics a harmonic-balance run retains.
    pub fn harmonics(mut self, harmonics: usize) -> Self {
        self.forced.harmonic_balance.harmonics = harmonics;
        self
    }

    /// Continue responses of period `k` forcing periods (harmonic balance).
    pub fn subharmonic(mut self, k: usize) -> Self {
        self.forced.harmonic_balance.subharmonic = k;
        self
    }

    run_setters!();
    step_setters!();
    user_point_setters!();

    /// Integrates to the attracting response (or corrects the given [`orbit`](Self::orbit))
    /// and continues it; see [`continue_forced`] and [`continue_forced_from`].
    pub fn run(&self) -> Result<Branch, ContinuationError> {
        let info = self.problem.info();
        let free = parameter_index(info, &self.parameter)?;
        let params = parameters(info, &self.sets)?;
        let settings = self.options.settings()?;
        if let Some(orbit) = self.orbit {
            return continue_forced_from(
                self.problem,
                &params,
                free,
                orbit,
                &settings,
                &self.forced,
            );
        }
        let start = start_state(info, &self.starts)?;
        continue_forced(self.problem, &params, free, &start, &settings, &self.forced)
    }
}
