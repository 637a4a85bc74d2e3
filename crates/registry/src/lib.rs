//! The built-in problems of bifurcar, gathered from the problem crates, and the lookup of
//! a problem by name or model-file path. The command line and the Python package both use
//! this one list.

#![warn(missing_docs)]

use std::path::Path;

use continuation::branch::ModelSource;
use continuation::DynProblem;
use sha2::{Digest, Sha256};

/// Why no problem was found.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// No built-in problem has this name.
    #[error("unknown problem '{name}'; built-in problems: {}", known.join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The built-in names, in listing order.
        known: Vec<String>,
    },
    /// The model file does not read or compile.
    #[error(transparent)]
    Model(#[from] model::ModelError),
}

/// The record a branch file carries of the model file it was computed from: the text and
/// its SHA-256 (the command line and the Python package write the same bytes).
pub fn embed_model(text: String) -> ModelSource {
    let sha256 = model_sha256(&text);
    ModelSource { text, sha256 }
}

/// SHA-256 of the UTF-8 bytes of a model text, in lowercase hexadecimal.
pub fn model_sha256(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Every built-in problem, in listing order.
pub fn builtin() -> Vec<Box<dyn DynProblem>> {
    let mut v = samples::all();
    v.extend(halfcar::all());
    v
}

/// The built-in problem called `name`, or an error listing the known names.
pub fn find(name: &str) -> Result<Box<dyn DynProblem>, RegistryError> {
    let all = builtin();
    let known: Vec<String> = all.iter().map(|p| p.info().name.clone()).collect();
    match all.into_iter().find(|p| p.info().name == name) {
        Some(problem) => Ok(problem),
        None => Err(RegistryError::Unknown {
            name: name.to_owned(),
            known,
        }),
    }
}

/// A model file when `name_or_path` ends in `.toml` or names an existing file (errors then
/// give the file, line and column), otherwise the built-in problem of that name.
pub fn resolve(name_or_path: &str) -> Result<Box<dyn DynProblem>, RegistryError> {
    let path = Path::new(name_or_path);
    if name_or_path.ends_with(".toml") || path.is_file() {
        return Ok(Box::new(model::ModelProblem::load(path)?));
    }
    find(name_or_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_is_found_by_its_name_and_names_are_distinct() {
        let names: Vec<String> = builtin().iter().map(|p| p.info().name.clone()).collect();
        assert!(names.contains(&"duffing".to_owned()));
        assert!(names.contains(&"halfcar-1to1".to_owned()));
        for (i, name) in names.iter().enumerate() {
            assert!(!names[..i].contains(name), "{name} is listed twice");
            assert_eq!(find(name).unwrap().info().name, *name);
        }
    }

    #[test]
    fn unknown_names_list_the_known_ones() {
        let err = find("nope").err().unwrap().to_string();
        assert!(err.starts_with("unknown problem 'nope'; built-in problems: "));
        assert!(err.contains("duffing"), "{err}");
    }

    #[test]
    fn model_files_resolve_by_path_and_errors_name_the_file() {
        let dir = env!("CARGO_MANIFEST_DIR");
        let file = format!("{dir}/../../problems/models/brusselator.toml");
        assert_eq!(resolve(&file).unwrap().info().variables, ["x", "y"]);
        let err = resolve("no/such/file.toml").err().unwrap();
        assert!(matches!(err, RegistryError::Model(_)));
        assert!(err.to_string().starts_with("no/such/file.toml: "), "{err}");
    }
}
