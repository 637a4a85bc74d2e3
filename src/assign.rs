//! `NAME=VALUE` command-line assignments (`--set`, `--start`) and their application to a
//! problem's parameters and start state, with errors that name the offending item.

use anyhow::{bail, Result};
use continuation::ProblemInfo;

/// Parses `NAME=VALUE` with a finite number; used as a clap value parser.
pub fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not of the form NAME=VALUE"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("'{text}' has no name before '='"));
    }
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("'{}' in '{text}' is not a number", value.trim()))?;
    if !value.is_finite() {
        return Err(format!("{name} = {value} is not a finite number"));
    }
    Ok((name.to_owned(), value))
}

/// Index of the parameter `name`, or an error naming the problem and listing its
/// parameters.
pub fn parameter_index(info: &ProblemInfo, name: &str) -> Result<usize> {
    match info.parameter_index(name) {
        Some(i) => Ok(i),
        None => bail!(
            "problem '{}' has no parameter '{name}'; its parameters are: {}",
            info.name,
            info.parameters
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The problem's default parameters with `sets` applied.
pub fn parameters(info: &ProblemInfo, sets: &[(String, f64)]) -> Result<Vec<f64>> {
    let mut params = info.default_parameters();
    for (name, value) in sets {
        params[parameter_index(info, name)?] = *value;
    }
    Ok(params)
}

/// The problem's default start state with `starts` applied.
pub fn start_state(info: &ProblemInfo, starts: &[(String, f64)]) -> Result<Vec<f64>> {
    let mut x = info.start.clone();
    for (name, value) in starts {
        match info.variable_index(name) {
            Some(i) => x[i] = *value,
            None => bail!(
                "problem '{}' has no state variable '{name}'; its variables are: {}",
                info.name,
                info.variables.join(", ")
            ),
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_assignment("k=0.5"), Ok(("k".into(), 0.5)));
        assert_eq!(
            parse_assignment(" sigma = -1e-3 "),
            Ok(("sigma".into(), -1e-3))
        );
        assert!(parse_assignment("k").unwrap_err().contains("NAME=VALUE"));
        assert!(parse_assignment("=1").unwrap_err().contains("no name"));
        assert!(parse_assignment("k=abc")
            .unwrap_err()
            .contains("not a number"));
        assert!(parse_assignment("k=NaN").unwrap_err().contains("finite"));
        assert!(parse_assignment("k=inf").unwrap_err().contains("finite"));
    }
}
