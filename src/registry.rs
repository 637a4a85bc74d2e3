//! The built-in problems and model files, by name or path: the `registry` crate with the
//! command line's error type.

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
/// or names an existing file (errors then give the file, line and column), or is one with
/// sizes (`FILE.toml:n=1000`), otherwise a built-in problem name.
pub fn resolve(name_or_path: &str) -> Result<Box<dyn DynProblem>> {
    Ok(registry::resolve(name_or_path)?)
}

/// [`resolve`], also returning the model file's text with its hash and sizes when the
/// problem comes from a model file (for the branch files computed from it). A model file
/// named without sizes takes `default_sizes` (those of the branch it restarts).
pub fn resolve_with_model(
    name_or_path: &str,
    default_sizes: &[(String, i64)],
) -> Result<(Box<dyn DynProblem>, Option<ModelSource>)> {
    let Some(model) = registry::model_argument(name_or_path) else {
        return Ok((find(name_or_path)?, None));
    };
    let (path, mut sizes) = model?;
    if sizes.is_empty() {
        sizes = default_sizes.to_vec();
    }
    let (problem, text) = model::ModelProblem::load_sized(path, &sizes)?;
    let source = ModelSource {
        sizes: problem.sizes().to_vec(),
        ..registry::embed_model(text)
    };
    Ok((Box::new(problem), Some(source)))
}
