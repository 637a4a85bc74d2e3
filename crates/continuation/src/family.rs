//! Families of branches: one branch per value of a second parameter, traced in parallel
//! on rayon's thread pool (the runs are independent; each has its own evaluator).

use rayon::prelude::*;

use crate::branch::Branch;
use crate::equilibria::continue_branch;
use crate::error::ContinuationError;
use crate::problem::DynProblem;
use crate::settings::Settings;

/// Traces the branch of [`continue_branch`] (continuation parameter `free`, start guess
/// `start`) once for every value in `values` of parameter `member`, the other parameters
/// as in `params`. The runs go in parallel on the current rayon thread pool (call inside
/// `ThreadPool::install` to choose it); the results are in the order of `values`, each
/// member's error kept with it.
///
/// Errors only when `member` is not a usable second parameter.
pub fn continue_family(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    member: usize,
    values: &[f64],
    start: &[f64],
    settings: &Settings,
) -> Result<Vec<Result<Branch, ContinuationError>>, ContinuationError> {
    let info = problem.info();
    if member >= params.len() {
        return Err(ContinuationError::ParameterIndex {
            what: "family parameter".into(),
            problem: info.name.clone(),
            index: member,
            count: params.len(),
        });
    }
    if member == free {
        return Err(ContinuationError::SameParameter {
            name: info.parameters[member].name.clone(),
        });
    }
    Ok(values
        .par_iter()
        .map(|&value| {
            let mut p = params.to_vec();
            p[member] = value;
            continue_branch(problem, &p, free, start, settings)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// `x' = mu + lambda x - x^3` (cusp normal form).
    struct Cusp(ProblemInfo);
    impl Problem for Cusp {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
        }
    }

    #[test]
    fn members_equal_single_runs_in_order_and_keep_their_errors() {
        let problem = Cusp(ProblemInfo {
            name: "cusp".into(),
            description: String::new(),
            variables: vec!["x".into()],
            parameters: vec![
                Parameter::new("mu", -1.0, ""),
                Parameter::new("lambda", 1.0, ""),
            ],
            derived: vec![],
            start: vec![-1.3],
        });
        let settings = Settings {
            param_min: -1.0,
            param_max: 1.0,
            ..Settings::default()
        };
        let values = [0.5, 1.0, f64::NAN, 1.5];
        let family =
            continue_family(&problem, &[-1.0, 0.0], 0, 1, &values, &[-1.3], &settings).unwrap();
        assert_eq!(family.len(), 4);
        for (value, member) in values.iter().zip(&family) {
            if value.is_nan() {
                let err = member.as_ref().unwrap_err();
                assert!(err.to_string().contains("lambda = NaN"), "{err}");
                continue;
            }
            let single = continue_branch(&problem, &[-1.0, *value], 0, &[-1.3], &settings);
            assert_eq!(member.as_ref().unwrap(), &single.unwrap());
            // Folds of x^3 - lambda x = mu at x^2 = lambda / 3: mu = +-2 (lambda/3)^(3/2).
            let folds: Vec<f64> = member
                .as_ref()
                .unwrap()
                .special_points
                .iter()
                .map(|s| s.parameter)
                .collect();
            let mu = 2.0 * (value / 3.0).powf(1.5);
            assert_eq!(folds.len(), 2, "{folds:?}");
            assert!(
                (folds[0] - mu).abs() < 1e-9 && (folds[1] + mu).abs() < 1e-9,
                "{folds:?}"
            );
        }
        let err =
            continue_family(&problem, &[-1.0, 0.0], 0, 0, &values, &[-1.3], &settings).unwrap_err();
        assert!(err.to_string().contains("mu is the continuation parameter"));
    }
}
