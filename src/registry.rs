//! The built-in problems and model files, by name or path: the `registry` crate with the
//! command line's error type.

use anyhow::Result;
use continuation::DynProblem;

/// Every built-in problem, in listing order.
pub fn builtin() -> Vec<Box<dyn DynProblem>> {
    registry::builtin()
}

/// The built-in problem called `name`, or an error listing the known names.
pub fn find(name: &str) -> Result<Box<dyn DynProblem>> {
    Ok(registry::find(name)?)
}

/// The problem named on the command line: a model file when the argument ends in `.toml`
/// or names an existing file (errors then give the file, line and column), otherwise a
/// built-in problem name.
pub fn resolve(name_or_path: &str) -> Result<Box<dyn DynProblem>> {
    Ok(registry::resolve(name_or_path)?)
}
