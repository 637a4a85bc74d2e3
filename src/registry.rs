//! The built-in problems, gathered from the problem crates.

use anyhow::{bail, Result};
use continuation::DynProblem;

/// Every built-in problem, in listing order.
pub fn builtin() -> Vec<Box<dyn DynProblem>> {
    let mut v = samples::all();
    v.extend(halfcar::all());
    v
}

/// The built-in problem called `name`, or an error listing the known names.
pub fn find(name: &str) -> Result<Box<dyn DynProblem>> {
    let all = builtin();
    let names: Vec<String> = all.iter().map(|p| p.info().name.clone()).collect();
    match all.into_iter().find(|p| p.info().name == name) {
        Some(problem) => Ok(problem),
        None => bail!(
            "unknown problem '{name}'; built-in problems: {}",
            names.join(", ")
        ),
    }
}

/// The problem named on the command line: a model file when the argument ends in `.toml`
/// or names an existing file (errors then give the file, line and column), otherwise a
/// built-in problem name.
pub fn resolve(name_or_path: &str) -> Result<Box<dyn DynProblem>> {
    let path = std::path::Path::new(name_or_path);
    if name_or_path.ends_with(".toml") || path.is_file() {
        return Ok(Box::new(model::ModelProblem::load(path)?));
    }
    find(name_or_path)
}
