//! A builder for [`ProblemInfo`]: the names, defaults and documentation of a problem,
//! checked once (distinct names, finite numbers, at least one state variable).

use crate::error::ContinuationError;
use crate::problem::{Parameter, ProblemInfo};

/// Builds a [`ProblemInfo`] name by name; [`build`](Self::build) checks it.
///
/// ```
/// use continuation::ProblemInfo;
///
/// let info = ProblemInfo::builder("duffing")
///     .description("Duffing slow flow")
///     .variable("p", 0.0)
///     .variable("q", 0.0)
///     .parameter("sigma", -1.0, "detuning")
///     .parameter("k", 0.3, "forcing amplitude")
///     .derived("a")
///     .build()?;
/// assert_eq!(info.dim(), 2);
/// assert_eq!(info.parameter_index("k"), Some(1));
/// assert_eq!(info.default_parameters(), [-1.0, 0.3]);
///
/// let twice = ProblemInfo::builder("bad").variable("x", 0.0).parameter("x", 1.0, "").build();
/// assert!(matches!(twice, Err(continuation::ContinuationError::DuplicateName { .. })));
/// # Ok::<(), continuation::ContinuationError>(())
/// ```
#[derive(Clone, Debug)]
pub struct ProblemInfoBuilder {
    info: ProblemInfo,
}

impl ProblemInfo {
    /// A builder for the problem called `name` (the name branch files record).
    pub fn builder(name: &str) -> ProblemInfoBuilder {
        ProblemInfoBuilder {
            info: ProblemInfo {
                name: name.to_owned(),
                description: String::new(),
                variables: Vec::new(),
                parameters: Vec::new(),
                derived: Vec::new(),
                start: Vec::new(),
            },
        }
    }
}

impl ProblemInfoBuilder {
    /// One-paragraph description (equations, source).
    pub fn description(mut self, text: &str) -> Self {
        self.info.description = text.to_owned();
        self
    }

    /// Appends the state variable `name` with its default start value.
    pub fn variable(mut self, name: &str, start: f64) -> Self {
        self.info.variables.push(name.to_owned());
        self.info.start.push(start);
        self
    }

    /// Appends the parameter `name` with its default value and a description.
    pub fn parameter(mut self, name: &str, default: f64, description: &str) -> Self {
        self.info
            .parameters
            .push(Parameter::new(name, default, description));
        self
    }

    /// Appends the derived quantity `name` (see [`crate::Problem::derived`]).
    pub fn derived(mut self, name: &str) -> Self {
        self.info.derived.push(name.to_owned());
        self
    }

    /// The checked info: at least one variable, distinct names among variables,
    /// parameters and derived quantities, finite defaults and start values.
    pub fn build(self) -> Result<ProblemInfo, ContinuationError> {
        let info = self.info;
        if info.variables.is_empty() {
            return Err(ContinuationError::NoStateVariables { problem: info.name });
        }
        let names: Vec<&String> = info
            .variables
            .iter()
            .chain(info.parameters.iter().map(|p| &p.name))
            .chain(&info.derived)
            .collect();
        let repeated = (1..names.len()).find(|&i| names[..i].contains(&names[i]));
        if let Some(i) = repeated {
            return Err(ContinuationError::DuplicateName {
                problem: info.name.clone(),
                name: names[i].clone(),
            });
        }
        let numbers = info
            .variables
            .iter()
            .zip(&info.start)
            .map(|(name, v)| (format!("start value of {name}"), *v))
            .chain(
                info.parameters
                    .iter()
                    .map(|p| (format!("default of parameter {}", p.name), p.default)),
            );
        for (name, value) in numbers {
            if !value.is_finite() {
                return Err(ContinuationError::NonFinite { name, value });
            }
        }
        Ok(info)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_infos_are_refused_with_the_offending_item() {
        let e = ProblemInfo::builder("p").parameter("a", 1.0, "").build();
        assert_eq!(
            e,
            Err(ContinuationError::NoStateVariables {
                problem: "p".into()
            })
        );
        let e = ProblemInfo::builder("p")
            .variable("x", 0.0)
            .derived("x")
            .build();
        assert_eq!(
            e,
            Err(ContinuationError::DuplicateName {
                problem: "p".into(),
                name: "x".into()
            })
        );
        let e = ProblemInfo::builder("p")
            .variable("x", 0.0)
            .parameter("a", f64::NAN, "")
            .build()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "default of parameter a = NaN is not a finite number"
        );
        let info = ProblemInfo::builder("p")
            .variable("x", 0.5)
            .variable("y", -1.0)
            .build()
            .unwrap();
        assert_eq!(
            (info.start, info.variables),
            (vec![0.5, -1.0], vec!["x".to_owned(), "y".to_owned()])
        );
    }
}
