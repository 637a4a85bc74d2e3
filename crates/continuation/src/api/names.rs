//! Names to indices: a problem's parameters and state variables looked up by name, with
//! errors that name the problem, the bad name and the names it has.

use crate::error::ContinuationError;
use crate::problem::ProblemInfo;

/// Index of the parameter `name`.
pub(crate) fn parameter_index(info: &ProblemInfo, name: &str) -> Result<usize, ContinuationError> {
    info.parameter_index(name)
        .ok_or_else(|| ContinuationError::UnknownParameter {
            problem: info.name.clone(),
            name: name.to_owned(),
            known: info.parameters.iter().map(|p| p.name.clone()).collect(),
        })
}

/// Index of the state variable `name`.
pub(crate) fn variable_index(info: &ProblemInfo, name: &str) -> Result<usize, ContinuationError> {
    info.variable_index(name)
        .ok_or_else(|| ContinuationError::UnknownVariable {
            problem: info.name.clone(),
            name: name.to_owned(),
            known: info.variables.clone(),
        })
}

/// The problem's default parameters with `sets` applied in order.
pub(crate) fn parameters(
    info: &ProblemInfo,
    sets: &[(String, f64)],
) -> Result<Vec<f64>, ContinuationError> {
    let mut params = info.default_parameters();
    for (name, value) in sets {
        params[parameter_index(info, name)?] = *value;
    }
    Ok(params)
}

/// The problem's default start state with `starts` applied in order.
pub(crate) fn start_state(
    info: &ProblemInfo,
    starts: &[(String, f64)],
) -> Result<Vec<f64>, ContinuationError> {
    let mut x = info.start.clone();
    for (name, value) in starts {
        x[variable_index(info, name)?] = *value;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Parameter;

    fn info() -> ProblemInfo {
        ProblemInfo {
            name: "cusp".into(),
            description: String::new(),
            variables: vec!["x".into()],
            parameters: vec![
                Parameter::new("mu", 0.0, ""),
                Parameter::new("lambda", 1.0, ""),
            ],
            derived: vec![],
            start: vec![0.5],
        }
    }

    #[test]
    fn names_resolve_in_order_and_unknown_ones_list_the_known() {
        let info = info();
        let sets = [("lambda".to_owned(), 2.0), ("lambda".to_owned(), 3.0)];
        assert_eq!(parameters(&info, &sets), Ok(vec![0.0, 3.0]));
        assert_eq!(start_state(&info, &[("x".into(), -1.0)]), Ok(vec![-1.0]));
        assert_eq!(
            parameters(&info, &[("nope".into(), 1.0)]),
            Err(ContinuationError::UnknownParameter {
                problem: "cusp".into(),
                name: "nope".into(),
                known: vec!["mu".into(), "lambda".into()],
            })
        );
        let e = start_state(&info, &[("z".into(), 1.0)]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "problem 'cusp' has no state variable 'z'; its variables are: x"
        );
    }
}
