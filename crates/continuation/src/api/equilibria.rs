//! Branches of equilibria of a problem in one parameter named by name: one run
//! ([`Equilibria::run`]) or a family over a second parameter ([`Equilibria::family`]).

use crate::branch::Branch;
use crate::driver::continue_branch;
use crate::error::ContinuationError;
use crate::family::continue_family;
use crate::problem::DynProblem;

use super::names::{parameter_index, parameters, start_state};
use super::options::RunOptions;

/// The continuation of the equilibria of a problem in one parameter, set up by name:
/// parameter values with [`set`](Self::set), the start guess with [`start`](Self::start),
/// bounds, direction, step control and detection. Names are checked when the run starts.
///
/// The folds of the cusp normal form `x' = mu + lambda x - x^3` at `lambda = 1` lie at
/// `mu = +-2 / (3 sqrt 3)`:
///
/// ```
/// use continuation::{Direction, Equilibria, Problem, ProblemInfo, Scalar, SpecialKind};
///
/// struct Cusp(ProblemInfo);
/// impl Problem for Cusp {
///     fn info(&self) -> &ProblemInfo {
///         &self.0
///     }
///     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
///         f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
///     }
/// }
///
/// let cusp = Cusp(
///     ProblemInfo::builder("cusp")
///         .variable("x", 0.0)
///         .parameter("mu", 0.0, "")
///         .parameter("lambda", 0.0, "")
///         .build()?,
/// );
/// let branch = Equilibria::new(&cusp, "mu")
///     .set("lambda", 1.0)
///     .bounds(-1.0, 1.0)
///     .direction(Direction::Both)
///     .run()?;
/// let folds: Vec<f64> = branch.special_points_of(SpecialKind::LP).map(|s| s.parameter).collect();
/// let mu = 2.0 / (3.0 * 3f64.sqrt());
/// assert_eq!(folds.len(), 2);
/// assert!((folds[0].abs() - mu).abs() < 1e-10 && (folds[1].abs() - mu).abs() < 1e-10);
///
/// // A misspelt name is an error that names it.
/// let err = Equilibria::new(&cusp, "nu").run().unwrap_err();
/// assert!(matches!(err, continuation::ContinuationError::UnknownParameter { name, .. } if name == "nu"));
/// # Ok::<(), continuation::ContinuationError>(())
/// ```
pub struct Equilibria<'a, P: ?Sized> {
    problem: &'a P,
    parameter: String,
    sets: Vec<(String, f64)>,
    starts: Vec<(String, f64)>,
    options: RunOptions,
}

impl<'a, P: DynProblem + ?Sized> Equilibria<'a, P> {
    /// The continuation of `problem`'s equilibria in the parameter called `parameter`,
    /// from the problem's default parameters and start state, with default settings.
    pub fn new(problem: &'a P, parameter: &str) -> Self {
        Equilibria {
            problem,
            parameter: parameter.to_owned(),
            sets: Vec::new(),
            starts: Vec::new(),
            options: RunOptions::default(),
        }
    }

    /// Sets the parameter `name` to `value` (for the continuation parameter, its start
    /// value). A later call for the same name wins.
    pub fn set(mut self, name: &str, value: f64) -> Self {
        self.sets.push((name.to_owned(), value));
        self
    }

    /// Sets the start guess of the state variable `name` (default: the problem's start).
    pub fn start(mut self, name: &str, value: f64) -> Self {
        self.starts.push((name.to_owned(), value));
        self
    }

    run_setters!();
    step_setters!();

    /// Traces the branch: Newton onto an equilibrium from the start guess, then
    /// continuation until a stop criterion. Errors only when the run cannot start (an
    /// unknown name, an unusable value or setting, Newton failing from the guess); a run
    /// that starts returns the branch with the reason it stopped.
    pub fn run(&self) -> Result<Branch, ContinuationError> {
        let info = self.problem.info();
        let free = parameter_index(info, &self.parameter)?;
        let params = parameters(info, &self.sets)?;
        let start = start_state(info, &self.starts)?;
        continue_branch(
            self.problem,
            &params,
            free,
            &start,
            &self.options.settings()?,
        )
    }

    /// Traces the branch once for every value of the parameter `name` (the others as
    /// set), in parallel on the current rayon thread pool. The results are in the order
    /// of `values`, each member's error kept with it.
    ///
    /// Errors when `name` is unknown, is the continuation parameter, or was also given a
    /// value with [`set`](Self::set).
    ///
    /// ```
    /// # use continuation::{Equilibria, Problem, ProblemInfo, Scalar};
    /// # struct Cusp(ProblemInfo);
    /// # impl Problem for Cusp {
    /// #     fn info(&self) -> &ProblemInfo { &self.0 }
    /// #     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
    /// #         f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    /// #     }
    /// # }
    /// # let cusp = Cusp(ProblemInfo::builder("cusp").variable("x", -1.3)
    /// #     .parameter("mu", -1.0, "").parameter("lambda", 1.0, "").build()?);
    /// // x' = mu + lambda x - x^3 from x = -1.3 at mu = -1: the first fold of each member
    /// // is at mu = 2 (lambda / 3)^(3/2).
    /// let lambdas = [0.5, 1.0, 1.5];
    /// let family = Equilibria::new(&cusp, "mu").bounds(-1.0, 1.0).family("lambda", &lambdas)?;
    /// for (lambda, member) in lambdas.iter().zip(family) {
    ///     let fold = &member?.special_points[0];
    ///     assert!((fold.parameter - 2.0 * (lambda / 3.0).powf(1.5)).abs() < 1e-9);
    /// }
    /// # Ok::<(), continuation::ContinuationError>(())
    /// ```
    #[allow(clippy::type_complexity)]
    pub fn family(
        &self,
        name: &str,
        values: &[f64],
    ) -> Result<Vec<Result<Branch, ContinuationError>>, ContinuationError> {
        let info = self.problem.info();
        let free = parameter_index(info, &self.parameter)?;
        let member = parameter_index(info, name)?;
        if self.sets.iter().any(|(set, _)| set == name) && member != free {
            return Err(ContinuationError::SetAndVaried {
                name: name.to_owned(),
            });
        }
        let params = parameters(info, &self.sets)?;
        let start = start_state(info, &self.starts)?;
        let settings = self.options.settings()?;
        continue_family(
            self.problem,
            &params,
            free,
            member,
            values,
            &start,
            &settings,
        )
    }
}
