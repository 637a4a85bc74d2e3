//! The built-in problems and model files, by name or path: the `registry` crate with the
//! command line's error type.

use std::path::Path;

use anyhow::Result;
use continuation::branch::ModelSource;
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

/// [`resolve`], also returning the model file's text with its hash when the problem comes
/// from a model file (for the branch files computed from it).
pub fn resolve_with_model(
    name_or_path: &str,
) -> Result<(Box<dyn DynProblem>, Option<ModelSource>)> {
    let path = Path::new(name_or_path);
    // The rule of `registry::resolve`: a `.toml` name or an existing file is a model file.
    if name_or_path.ends_with(".toml") || path.is_file() {
        let (problem, text) = model::ModelProblem::load_with_text(path)?;
        return Ok((Box::new(problem), Some(registry::embed_model(text))));
    }
    Ok((find(name_or_path)?, None))
}
