//! The one check of a run's inputs, shared by every curve kind: vector lengths, the
//! continuation parameters, finite numbers, the settings and the problem's own check.

use crate::error::ContinuationError;
use crate::problem::DynProblem;
use crate::settings::Settings;

/// What a run is given, by index (the [`crate::api`] builders resolve names first).
pub(crate) struct RunInputs<'a> {
    /// Every parameter's value.
    pub params: &'a [f64],
    /// The continuation parameters: one, or two for a codim-2 curve.
    pub free: &'a [usize],
    /// The start state, with what it is called in an error.
    pub state: Option<(&'a str, &'a [f64])>,
    /// The run's settings.
    pub settings: &'a Settings,
    /// Whether the run continues a forced response; every other curve kind needs an
    /// autonomous problem (a forced one has no equilibria and no free cycles).
    pub forced: bool,
}

/// Checks `inputs` against `problem`; the error names the first offending item.
pub(crate) fn check<P: DynProblem + ?Sized>(
    problem: &P,
    inputs: &RunInputs,
) -> Result<(), ContinuationError> {
    let info = problem.info();
    let length = |what: &str, expected: usize, found: usize| {
        if expected == found {
            Ok(())
        } else {
            Err(ContinuationError::Dimension {
                what: what.into(),
                expected,
                found,
            })
        }
    };
    length(
        "the parameter vector",
        info.parameters.len(),
        inputs.params.len(),
    )?;
    if let Some((what, x)) = inputs.state {
        length(what, info.dim(), x.len())?;
    }
    if info.dim() == 0 {
        return Err(ContinuationError::NoStateVariables {
            problem: info.name.clone(),
        });
    }
    let two = inputs.free.len() == 2;
    for (k, &index) in inputs.free.iter().enumerate() {
        if index >= inputs.params.len() {
            let what = match (two, k) {
                (false, _) => "continuation parameter",
                (true, 0) => "first continuation parameter",
                (true, _) => "second continuation parameter",
            };
            return Err(ContinuationError::ParameterIndex {
                what: what.into(),
                problem: info.name.clone(),
                index,
                count: inputs.params.len(),
            });
        }
    }
    if two && inputs.free[0] == inputs.free[1] {
        return Err(ContinuationError::SameParameter {
            name: info.parameters[inputs.free[0]].name.clone(),
        });
    }
    let finite = |name: &str, value: f64| {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ContinuationError::NonFinite {
                name: name.into(),
                value,
            })
        }
    };
    for (p, &v) in info.parameters.iter().zip(inputs.params) {
        finite(&p.name, v)?;
    }
    if let Some((_, x)) = inputs.state {
        for (name, &v) in info.variables.iter().zip(x) {
            finite(name, v)?;
        }
    }
    inputs.settings.check()?;
    let free_names: Vec<&str> = inputs
        .free
        .iter()
        .map(|&k| info.parameters[k].name.as_str())
        .collect();
    if let Some(at) = inputs
        .settings
        .at
        .iter()
        .find(|at| !free_names.contains(&at.parameter.as_str()))
    {
        return Err(ContinuationError::OutputNotContinued {
            parameter: at.parameter.clone(),
            continued: free_names.iter().map(|s| s.to_string()).collect(),
        });
    }
    problem
        .validate(inputs.params)
        .map_err(|message| ContinuationError::ParametersRejected {
            problem: info.name.clone(),
            message,
        })?;
    if inputs.forced {
        Ok(())
    } else {
        require_autonomous(problem, inputs.params)
    }
}

/// `Err(Forced)` when `problem` declares a forcing period at `params`.
pub(crate) fn require_autonomous<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
) -> Result<(), ContinuationError> {
    if problem.forcing_period_f64(params).is_some() {
        return Err(ContinuationError::Forced {
            problem: problem.info().name.clone(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Problem, ProblemInfo, Scalar};

    struct Two(ProblemInfo);
    impl Problem for Two {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] + p[1] * x[0];
        }
        fn validate(&self, p: &[f64]) -> Result<(), String> {
            if p[1] == 0.0 {
                Err("b = 0 makes the problem degenerate".into())
            } else {
                Ok(())
            }
        }
    }

    fn two() -> Two {
        Two(ProblemInfo::builder("two")
            .variable("x", 0.0)
            .parameter("a", 0.0, "")
            .parameter("b", 1.0, "")
            .build()
            .unwrap())
    }

    fn checked(params: &[f64], free: &[usize], x: &[f64]) -> Result<(), ContinuationError> {
        let settings = Settings::default();
        let inputs = RunInputs {
            params,
            free,
            state: Some(("the start vector", x)),
            settings: &settings,
            forced: false,
        };
        check(&two(), &inputs)
    }

    #[test]
    fn an_output_value_of_a_fixed_parameter_is_refused() {
        let settings = Settings {
            at: vec![crate::settings::ParameterValue {
                parameter: "b".into(),
                value: 2.0,
            }],
            ..Settings::default()
        };
        let inputs = RunInputs {
            params: &[0.0, 1.0],
            free: &[0],
            state: Some(("the start vector", &[0.0])),
            settings: &settings,
            forced: false,
        };
        let err = check(&two(), &inputs).unwrap_err().to_string();
        assert!(err.contains("'b'") && err.contains("a"), "{err}");
    }

    /// `x' = -x + cos(w t)`, period `2 pi / w`.
    struct Driven(ProblemInfo);
    impl Problem for Driven {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            self.rhs_at(x, S::zero(), p, f)
        }
        fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
            f[0] = -x[0] + (p[0] * t).cos();
        }
        fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
            Some(S::from(std::f64::consts::TAU) / p[0])
        }
    }

    #[test]
    fn equilibria_and_explore_refuse_a_forced_problem() {
        let problem = Driven(
            ProblemInfo::builder("driven")
                .variable("x", 0.0)
                .parameter("w", 1.0, "")
                .build()
                .unwrap(),
        );
        let settings = Settings::default();
        let forced = |r: Result<(), ContinuationError>| matches!(r, Err(ContinuationError::Forced { problem }) if problem == "driven");
        assert!(forced(
            crate::continue_branch(&problem, &[1.0], 0, &[0.0], &settings).map(|_| ())
        ));
        let options = crate::explore::ExploreOptions::new(vec![(-1.0, 1.0)], 0.5, 2.0);
        assert!(forced(
            crate::explore::explore(&problem, &[1.0], 0, &options).map(|_| ())
        ));
        let inputs = RunInputs {
            params: &[1.0],
            free: &[0],
            state: Some(("the start vector", &[0.0])),
            settings: &settings,
            forced: true,
        };
        assert_eq!(check(&problem, &inputs), Ok(()));
    }

    #[test]
    fn each_bad_input_is_named_by_its_own_variant() {
        assert_eq!(checked(&[0.0, 1.0], &[0], &[0.0]), Ok(()));
        assert_eq!(checked(&[0.0, 1.0], &[0, 1], &[0.0]), Ok(()));
        assert!(matches!(
            checked(&[0.0], &[0], &[0.0]),
            Err(ContinuationError::Dimension {
                expected: 2,
                found: 1,
                ..
            })
        ));
        assert!(matches!(
            checked(&[0.0, 1.0], &[0], &[0.0, 0.0]),
            Err(ContinuationError::Dimension {
                expected: 1,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            checked(&[0.0, 1.0], &[0, 2], &[0.0]),
            Err(ContinuationError::ParameterIndex { index: 2, count: 2, ref what, .. })
                if what == "second continuation parameter"
        ));
        assert_eq!(
            checked(&[0.0, 1.0], &[1, 1], &[0.0]),
            Err(ContinuationError::SameParameter { name: "b".into() })
        );
        assert!(matches!(
            checked(&[f64::NAN, 1.0], &[0], &[0.0]),
            Err(ContinuationError::NonFinite { ref name, .. }) if name == "a"
        ));
        assert!(matches!(
            checked(&[0.0, 1.0], &[0], &[f64::INFINITY]),
            Err(ContinuationError::NonFinite { ref name, .. }) if name == "x"
        ));
        let rejected = checked(&[0.0, 0.0], &[0], &[0.0]).unwrap_err();
        assert_eq!(rejected.to_string(), "b = 0 makes the problem degenerate");
    }
}
