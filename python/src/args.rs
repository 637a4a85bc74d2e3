//! Python dicts given as arguments (`set={"k": 0.2}`, `equations={"x": "..."}`) as
//! ordered lists of named values, with errors that name the argument and the entry.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The entries of `dict` (argument `what`) as `(name, number)` pairs, in order.
pub fn numbers(dict: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Vec<(String, f64)>> {
    entries(dict, what, "a number", |v| v.extract::<f64>().ok())
}

/// The entries of `dict` (argument `what`) as `(name, value)` pairs, in order, a
/// sequence of numbers giving one pair per number (`outputs={"sigma": [-60, -58.5]}`).
pub fn number_lists(dict: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Vec<(String, f64)>> {
    let lists = entries(dict, what, "a number or a list of numbers", |v| {
        v.extract::<f64>()
            .map(|x| vec![x])
            .or_else(|_| v.extract::<Vec<f64>>())
            .ok()
    })?;
    Ok(lists
        .into_iter()
        .flat_map(|(name, values)| values.into_iter().map(move |v| (name.clone(), v)))
        .collect())
}

/// The entries of `dict` (argument `what`) as `(name, text)` pairs, in order.
pub fn texts(dict: Option<&Bound<'_, PyDict>>, what: &str) -> PyResult<Vec<(String, String)>> {
    entries(dict, what, "a string", |v| v.extract::<String>().ok())
}

fn entries<T>(
    dict: Option<&Bound<'_, PyDict>>,
    what: &str,
    expected: &str,
    convert: impl Fn(&Bound<'_, PyAny>) -> Option<T>,
) -> PyResult<Vec<(String, T)>> {
    let Some(dict) = dict else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(dict.len());
    for (key, value) in dict.iter() {
        let Ok(name) = key.extract::<String>() else {
            return Err(PyTypeError::new_err(format!(
                "{what}: keys must be names (str), found {}",
                key.get_type().name()?
            )));
        };
        let Some(value) = convert(&value) else {
            return Err(PyTypeError::new_err(format!(
                "{what}['{name}'] must be {expected}, found {}",
                value.get_type().name()?
            )));
        };
        out.push((name, value));
    }
    Ok(out)
}
