//! Helpers shared by the end-to-end tests under `tests/`: run the real binary, give each
//! test its own temporary folder, read what the binary wrote, and a small hand-made branch.
//!
//! Each test file compiles this module as `mod common;` and uses a part of it, so the rest
//! is unused there.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use continuation::branch::BRANCH_SCHEMA;
use continuation::{Branch, NamedValues, Point, SpecialKind, SpecialPoint, Termination};

/// The `bifurcar` binary under test, as a command to add arguments to.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bifurcar"))
}

/// Runs `bifurcar ARGS` to the end and returns its status and output.
pub fn bifurcar(args: &[&str]) -> Output {
    run(bin().args(args))
}

/// Runs a prepared command to the end.
pub fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary runs")
}

/// Runs `bifurcar ARGS`, asserts that it succeeded and returns its stderr (the summary).
pub fn ok(args: &[&str]) -> String {
    let out = bifurcar(args);
    let err = stderr(&out);
    assert!(out.status.success(), "{args:?}: {err}");
    err
}

/// Standard error as text.
pub fn stderr(out: &Output) -> String {
    text(&out.stderr)
}

/// Standard output as text.
pub fn stdout(out: &Output) -> String {
    text(&out.stdout)
}

/// Bytes as text (invalid UTF-8 replaced).
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The folder of this test file's temporary files: one per test binary and process.
fn suite_dir() -> PathBuf {
    std::env::temp_dir().join(format!(
        "bifurcar-{}-{}",
        env!("CARGO_CRATE_NAME").replace('_', "-"),
        std::process::id()
    ))
}

/// A fresh, empty folder for one test (an earlier one of the same name is removed).
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = suite_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A path for one test's file (or output folder) in this test file's temporary folder,
/// which exists; the path itself does not.
pub fn temp_path(name: &str) -> PathBuf {
    let dir = suite_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir_all(&path);
    path
}

/// A model file of `problems/models/`.
pub fn model(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems/models")
        .join(file)
}

/// Reads a branch file the binary wrote.
pub fn read_branch(path: &Path) -> Branch {
    Branch::read(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Reads a JSON file the binary wrote.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A fold-shaped branch of `x' = mu + x - x^3` written as a branch file: the S curve
/// `mu = x^3 - x` for x from -1.5 to 1.5, unstable between the folds at x = +-1/sqrt 3.
pub fn s_curve(problem: &str) -> Branch {
    let xf = 1.0 / 3f64.sqrt();
    let points = (0..=60)
        .map(|i| {
            let x = -1.5 + 3.0 * i as f64 / 60.0;
            let stable = x.abs() > xf;
            Point {
                index: i,
                parameter: x * x * x - x,
                x: vec![x],
                derived: NamedValues(vec![("amp".into(), x.abs())]),
                stable,
                unstable: usize::from(!stable),
                eigenvalues: vec![[1.0 - 3.0 * x * x, 0.0]],
                stability_unknown: false,
                parameters: None,
                period: None,
                multipliers: vec![],
                profile: None,
                trivial_multiplier_error: None,
                multipliers_trusted: None,
            }
        })
        .collect();
    let fold = |label: &str, x: f64, index: usize| SpecialPoint {
        kind: SpecialKind::LP,
        label: label.into(),
        index,
        parameter: x * x * x - x,
        x: vec![x],
        derived: NamedValues(vec![("amp".into(), x.abs())]),
        residual: 1e-13,
        normal_form: NamedValues(vec![("a".into(), -3.0 * x)]),
        frequency: None,
        eigenvalues: vec![[0.0, 0.0]],
        parameters: None,
        period: None,
        multipliers: vec![],
        profile: None,
        trivial_multiplier_error: None,
        multipliers_trusted: None,
        user: None,
    };
    Branch {
        schema: BRANCH_SCHEMA.into(),
        problem: problem.into(),
        kind: None,
        variables: vec!["x".into()],
        derived: vec!["amp".into()],
        parameters: NamedValues(vec![("mu".into(), 0.0), ("lambda".into(), 1.0)]),
        continuation_parameter: "mu".into(),
        continuation_parameters: None,
        settings: serde_json::json!({"ds": 0.05}),
        points,
        special_points: vec![fold("LP1", -xf, 12), fold("LP2", xf, 41)],
        termination: Termination {
            reason: "parameter bound reached".into(),
            steps: 60,
            ends: vec![],
        },
        model: None,
    }
}

/// Writes [`s_curve`] of `problem` to `dir/file` and returns the path.
pub fn write_s_curve(dir: &Path, file: &str, problem: &str) -> PathBuf {
    let path = dir.join(file);
    s_curve(problem).write(&path).unwrap();
    path
}
