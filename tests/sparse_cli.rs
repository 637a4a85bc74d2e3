//! End-to-end tests of sized built-in problems and the sparse path: `bifurcar continue
//! bratu-1d:n=N` with the real binary.

mod common;

use common::{bifurcar, read_branch, stderr, temp_path};
use continuation::SpecialKind;

#[test]
fn the_grid_size_is_part_of_the_name_and_the_sparse_fold_matches_auto() {
    let path = temp_path("bratu-50.json");
    let out = bifurcar(&[
        "continue",
        "bratu-1d:n=50",
        "--param",
        "lambda",
        "--max",
        "4",
        "--ds",
        "0.1",
        "--stop-at",
        "LP",
        "--linear-algebra",
        "sparse",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = read_branch(&path);
    assert_eq!(branch.problem, "bratu-1d:n=50");
    assert_eq!(branch.variables.len(), 50);
    let fold = branch.special_points_of(SpecialKind::LP).next().unwrap();
    // AUTO-07p's fold of the same discretisation.
    assert!(
        (fold.parameter - 3.5131277926).abs() < 1e-9,
        "{}",
        fold.parameter
    );
    // Up to the fold the branch is stable, judged from 6 eigenvalues at each point.
    assert!(branch
        .points
        .iter()
        .all(|p| !p.stability_unknown && p.stable && p.eigenvalues.len() >= 6));
    // The summary line of the fold gives its derived quantities, not 50 components.
    let err = stderr(&out);
    let line = err
        .lines()
        .find(|l| l.trim_start().starts_with("LP1"))
        .unwrap_or_else(|| panic!("{err}"));
    let max_u = fold.derived.get("max_u").unwrap();
    assert!(
        line.contains(&format!("max_u={max_u:.6}"))
            && line.contains("(state of 50 components in the file)")
            && !line.contains("u1="),
        "{line}"
    );
}

#[test]
fn the_eigenvalue_window_is_an_option() {
    let path = temp_path("bratu-60-k3.json");
    let out = bifurcar(&[
        "continue",
        "bratu-1d:n=60",
        "--param",
        "lambda",
        "--max",
        "1",
        "--ds",
        "0.5",
        "--linear-algebra",
        "sparse",
        "--eigenvalues",
        "3",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = read_branch(&path);
    assert!(branch
        .points
        .iter()
        .all(|p| p.stable && (3..=4).contains(&p.eigenvalues.len())));
    let out = bifurcar(&[
        "continue",
        "bratu-1d:n=60",
        "--param",
        "lambda",
        "--linear-algebra",
        "sparse",
        "--eigenvalues",
        "0",
        "--out",
        "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("setting eigenvalues = 0 must be at least 1"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bad_sizes_and_sparse_runs_without_a_pattern_are_clear_errors() {
    let out = bifurcar(&[
        "continue",
        "bratu-1d:n=0",
        "--param",
        "lambda",
        "--out",
        "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("problem 'bratu-1d:n=0': grid size n = 0 is out of range"),
        "{}",
        stderr(&out)
    );
    let out = bifurcar(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--max",
        "3",
        "--linear-algebra",
        "sparse",
        "--out",
        "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains(
            "sparse linear algebra needs a Jacobian pattern, and problem 'duffing' declares none"
        ),
        "{}",
        stderr(&out)
    );
    // The root-mean-square arclength is the sparse path's; a dense run says so.
    let out = bifurcar(&[
        "continue",
        "bratu-1d:n=50",
        "--param",
        "lambda",
        "--arclength",
        "rms",
        "--out",
        "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("the arclength 'rms' applies to the sparse path only"),
        "{}",
        stderr(&out)
    );
}
