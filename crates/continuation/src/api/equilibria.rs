//! Branches of equilibria of a problem in one parameter named by name: one run
//! ([`Equilibria::run`]) or a family over a second parameter ([`Equilibria::family`]).

use crate::branch::Branch;
use crate::equilibria::continue_branch;
use crate::error::ContinuationError;
use crate::family::continue_family;
use crate::problem::DynProblem;

use super::names::{parameter_index, parameters, start_state};
use super::options::RunOptions;

/// The continuation of the equilibria of a problem in one parameter, set up by name:
/// parameter values with [`set`](Self::set), the start guess with [`start`](Self::start),
/// bounds, direction, step control and detection. Names are checked when the run starts;
/// a clone keeps the setup, so one base serves several runs.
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
#[derive(Clone)]
pub struct Equilibria<'a> {
    problem: &'a dyn DynProblem,
    parameter: String,
    sets: Vec<(String, f64)>,
    starts: Vec<(String, f64)>,
    options: RunOptions,
}

impl<'a> Equilibria<'a> {
    /// The continuation of `problem`'s equilibria in the parameter called `parameter`,
    /// from the problem's default parameters and start state, with default settings.
    pub fn new(problem: &'a dyn DynProblem, parameter: &str) -> Self {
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
    user_point_setters!();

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::test_problems::cusp;
    use crate::settings::{Direction, Settings};
    use crate::SpecialKind;

    #[test]
    fn names_become_the_indices_and_values_of_the_engine_call() {
        let problem = cusp();
        let branch = Equilibria::new(&problem, "mu")
            .set("lambda", 2.0)
            .start("x", -1.7)
            .bounds(-1.5, 1.5)
            .direction(Direction::Both)
            .ds(0.02)
            .max_steps(500)
            .run()
            .unwrap();
        let settings = Settings {
            param_min: -1.5,
            param_max: 1.5,
            direction: Direction::Both,
            ds: 0.02,
            max_steps: 500,
            ..Settings::default()
        };
        let direct = continue_branch(&problem, &[-1.0, 2.0], 0, &[-1.7], &settings).unwrap();
        assert_eq!(branch, direct);
        // Folds of x^3 - 2 x = mu at x^2 = 2/3: mu = +-2 (2/3)^(3/2).
        let mu = 2.0 * (2.0f64 / 3.0).powf(1.5);
        for fold in &branch.special_points {
            assert!((fold.parameter.abs() - mu).abs() < 1e-10, "{fold:?}");
        }
        assert_eq!(branch.special_points.len(), 2);
    }

    #[test]
    fn output_values_and_stops_reach_the_run() {
        // x' = mu + x - x^3 from x = -1.3: at mu = 0 the equilibrium is x = -1; the fold
        // LP1 at mu = 2 / (3 sqrt 3), x = -1 / sqrt 3 ends the run.
        let problem = cusp();
        let branch = Equilibria::new(&problem, "mu")
            .bounds(-2.0, 2.0)
            .output_at("mu", 0.0)
            .stop_at(crate::StopAt {
                kind: SpecialKind::LP,
                count: 1,
            })
            .tolerance(1e-12)
            .residual_tolerance(1e-13)
            .run()
            .unwrap();
        let uz: Vec<_> = branch.special_points_of(SpecialKind::UZ).collect();
        assert_eq!(uz.len(), 1);
        assert_eq!(uz[0].parameter, 0.0);
        assert!((uz[0].x[0] + 1.0).abs() < 1e-12, "{:?}", uz[0]);
        let last = branch.points.last().unwrap();
        let fold = 2.0 / (3.0 * 3f64.sqrt());
        assert!((last.parameter - fold).abs() < 1e-10, "{last:?}");
        assert!((last.x[0] + 1.0 / 3f64.sqrt()).abs() < 1e-5, "{last:?}");
        assert_eq!(branch.settings["tolerance"], 1e-12);
    }

    #[test]
    fn bad_names_and_bounds_are_typed_errors() {
        let problem = cusp();
        let run = |e: Equilibria| e.run().unwrap_err();
        assert!(matches!(
            run(Equilibria::new(&problem, "nu")),
            ContinuationError::UnknownParameter { name, known, .. }
                if name == "nu" && known == ["mu", "lambda"]
        ));
        assert!(matches!(
            run(Equilibria::new(&problem, "mu").set("k", 1.0)),
            ContinuationError::UnknownParameter { name, .. } if name == "k"
        ));
        assert!(matches!(
            run(Equilibria::new(&problem, "mu").start("y", 1.0)),
            ContinuationError::UnknownVariable { name, known, .. } if name == "y" && known == ["x"]
        ));
        assert_eq!(
            run(Equilibria::new(&problem, "mu").min(f64::NEG_INFINITY)),
            ContinuationError::NonFinite {
                name: "param_min".into(),
                value: f64::NEG_INFINITY
            }
        );
        // The settings check names the setting and its value.
        assert_eq!(
            run(Equilibria::new(&problem, "mu").ds(f64::INFINITY)).to_string(),
            "setting ds = inf is not a finite number"
        );
    }

    #[test]
    fn a_family_member_is_the_single_run_at_its_value() {
        let problem = cusp();
        let setup = Equilibria::new(&problem, "mu").bounds(-1.0, 1.0);
        let family = setup.family("lambda", &[0.5, 1.5]).unwrap();
        assert_eq!(family.len(), 2);
        let single = setup.clone().set("lambda", 1.5).run().unwrap();
        assert_eq!(family[1].as_ref().unwrap(), &single);
        assert_ne!(family[0].as_ref().unwrap(), &single);
    }

    #[test]
    fn a_family_parameter_must_be_another_unset_parameter() {
        let problem = cusp();
        let setup = Equilibria::new(&problem, "mu");
        assert_eq!(
            setup.family("mu", &[1.0]).unwrap_err(),
            ContinuationError::SameParameter { name: "mu".into() }
        );
        assert_eq!(
            setup
                .set("lambda", 2.0)
                .family("lambda", &[1.0])
                .unwrap_err(),
            ContinuationError::SetAndVaried {
                name: "lambda".into()
            }
        );
        assert!(matches!(
            Equilibria::new(&problem, "mu")
                .family("nope", &[1.0])
                .unwrap_err(),
            ContinuationError::UnknownParameter { .. }
        ));
    }
}
