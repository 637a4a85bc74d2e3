//! The periodic response of a forced problem in one parameter, set up by name.

use crate::branch::Branch;
use crate::error::ContinuationError;
use crate::forced::{continue_forced, ForcedMethod, ForcedSettings};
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
pub struct ForcedResponse<'a, P: ?Sized> {
    problem: &'a P,
    parameter: String,
    sets: Vec<(String, f64)>,
    starts: Vec<(String, f64)>,
    options: RunOptions,
    forced: ForcedSettings,
}

impl<'a, P: DynProblem + ?Sized> ForcedResponse<'a, P> {
    /// The response of `problem` continued in the parameter named `parameter`.
    pub fn new(problem: &'a P, parameter: &str) -> Self {
        ForcedResponse {
            problem,
            parameter: parameter.to_owned(),
            sets: Vec::new(),
            starts: Vec::new(),
            options: RunOptions::default(),
            forced: ForcedSettings::default(),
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

    /// Integrates to the attracting response and continues it; see
    /// [`continue_forced`].
    pub fn run(&self) -> Result<Branch, ContinuationError> {
        let info = self.problem.info();
        let free = parameter_index(info, &self.parameter)?;
        let params = parameters(info, &self.sets)?;
        let start = start_state(info, &self.starts)?;
        continue_forced(
            self.problem,
            &params,
            free,
            &start,
            &self.options.settings()?,
            &self.forced,
        )
    }
}
