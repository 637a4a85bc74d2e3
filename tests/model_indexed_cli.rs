//! End-to-end: the indexed model files `problems/models/bratu-1d.toml` and
//! `brusselator-1d.toml`, sized on the command line (`FILE.toml:n=N`), against AUTO-07p's
//! folds, the built-in `bratu-1d:n=N`'s branch, the Brusselator's closed-form Hopf points,
//! and the restart from a branch file that records the size.

mod common;

use std::path::Path;

use common::{bifurcar, model, stderr, temp_dir};
use continuation::{Branch, SpecialKind};

fn continue_to(problem: &str, args: &[&str], out: &Path) -> Branch {
    let mut all = vec!["continue", problem];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let result = bifurcar(&all);
    assert!(result.status.success(), "{problem}: {}", stderr(&result));
    Branch::read(out).unwrap()
}

fn sized(file: &str, n: usize) -> String {
    format!("{}:n={n}", model(file).display())
}

/// AUTO-07p's folds of the discretisation, and the built-in problem's branch point by point
/// (both multiply the equations by h^2).
#[test]
fn the_indexed_bratu_file_has_auto_folds_and_the_builtin_branch() {
    let d = temp_dir("bratu");
    let args = [
        "--param",
        "lambda",
        "--max",
        "4",
        "--ds",
        "0.1",
        "--stop-at",
        "LP",
    ];
    for (n, auto_fold) in [(50, 3.5131277926), (100, 3.5136515063)] {
        let file = continue_to(
            &sized("bratu-1d.toml", n),
            &args,
            &d.join(format!("f{n}.json")),
        );
        let builtin = continue_to(
            &format!("bratu-1d:n={n}"),
            &args,
            &d.join(format!("b{n}.json")),
        );
        assert_eq!(file.problem, "bratu-1d-model");
        assert_eq!(file.model.as_ref().unwrap().sizes, [("n".into(), n as i64)]);
        assert_eq!(file.variables.len(), n);
        let fold = file.special_points_of(SpecialKind::LP).next().unwrap();
        assert!(
            (fold.parameter - auto_fold).abs() < 1e-9,
            "n = {n}: {}",
            fold.parameter
        );
        assert_eq!(file.points.len(), builtin.points.len(), "n = {n}");
        let mut largest: f64 = 0.0;
        for (a, b) in file.points.iter().zip(&builtin.points) {
            largest = largest.max((a.parameter - b.parameter).abs());
            for (x, y) in a.x.iter().zip(&b.x) {
                largest = largest.max((x - y).abs());
            }
        }
        assert!(largest < 1e-10, "n = {n}: {largest:e}");
        println!(
            "n = {n}: fold {:.10}, largest difference from the built-in {largest:.1e}",
            fold.parameter
        );
    }
}

/// From 500 unknowns `auto` takes the sparse path on the file's tridiagonal pattern: the
/// points carry the 6 eigenvalues of the Arnoldi iteration, not all 500.
#[test]
fn auto_takes_the_sparse_path_at_500_unknowns() {
    let d = temp_dir("auto");
    let branch = continue_to(
        &sized("bratu-1d.toml", 500),
        &[
            "--param",
            "lambda",
            "--max",
            "4",
            "--ds",
            "0.1",
            "--max-steps",
            "3",
        ],
        &d.join("b.json"),
    );
    assert_eq!(branch.variables.len(), 500);
    assert!(branch.points.iter().all(|p| p.eigenvalues.len() == 6));
}

/// The Hopf points of the homogeneous state `u = A`, `v = B/A` at
/// `B = 1 + A^2 + (dx + dy) kappa_k` (`kappa_k = 4 sin^2(k pi h / 2) / h^2`,
/// `dx = Dx / l^2`), with frequencies `sqrt(det)`, mode by mode.
#[test]
fn the_indexed_brusselator_file_has_the_closed_form_hopf_points() {
    let d = temp_dir("brusselator");
    let n = 60;
    let branch = continue_to(
        &sized("brusselator-1d.toml", n),
        &[
            "--param",
            "B",
            "--max",
            "11",
            "--ds",
            "0.1",
            "--ds-max",
            "0.25",
            "--linear-algebra",
            "sparse",
        ],
        &d.join("b.json"),
    );
    let (a, dx, dy) = (2.0f64, 0.008 / 0.09, 0.004 / 0.09);
    let h = 1.0 / (n as f64 + 1.0);
    let expected: Vec<(f64, f64)> = (1..=2)
        .map(|k| {
            let kappa = 4.0 * (k as f64 * std::f64::consts::PI * h / 2.0).sin().powi(2) / (h * h);
            let b = 1.0 + a * a + (dx + dy) * kappa;
            let (j11, j22) = (b - 1.0 - dx * kappa, -a * a - dy * kappa);
            (b, (j11 * j22 + b * a * a).sqrt())
        })
        .collect();
    let found: Vec<_> = branch.special_points_of(SpecialKind::H).collect();
    assert_eq!(
        found.len(),
        2,
        "{:?}",
        found.iter().map(|s| s.parameter).collect::<Vec<_>>()
    );
    for (s, (b, omega)) in found.iter().zip(&expected) {
        assert!((s.parameter - b).abs() < 1e-8, "{} vs {b}", s.parameter);
        let frequency = s.frequency.unwrap();
        assert!((frequency - omega).abs() < 1e-6, "{frequency} vs {omega}");
        println!(
            "H at B = {:.8} (closed form {b:.8}), frequency {frequency:.6} ({omega:.6})",
            s.parameter
        );
    }
}

/// A run from a special point of a sized file's branch compiles the same size again: from
/// the embedded model, and from `--model FILE.toml` (which takes the branch's size).
#[test]
fn a_restart_compiles_the_size_the_branch_records() {
    let d = temp_dir("restart");
    let one = d.join("one.json");
    let branch = continue_to(
        &sized("brusselator-1d.toml", 4),
        &["--param", "B", "--max", "7"],
        &one,
    );
    assert_eq!(branch.model.as_ref().unwrap().sizes, [("n".into(), 4)]);
    assert!(branch.special_points_of(SpecialKind::H).next().is_some());
    let hopf_args = [
        "--from",
        "H1",
        "--param",
        "B",
        "--param2",
        "A",
        "--max2",
        "2.2",
        "--max-steps",
        "5",
    ];
    let two = continue_to(one.to_str().unwrap(), &hopf_args, &d.join("two.json"));
    assert_eq!(two.variables.len(), 8);
    assert_eq!(two.model.as_ref().unwrap().sizes, [("n".into(), 4)]);
    let file = model("brusselator-1d.toml");
    let mut with_model = hopf_args.to_vec();
    with_model.extend(["--model", file.to_str().unwrap()]);
    let three = continue_to(one.to_str().unwrap(), &with_model, &d.join("three.json"));
    assert_eq!(three.variables.len(), 8);
}

#[test]
fn bad_sizes_are_clear_errors() {
    let file = model("bratu-1d.toml");
    for (suffix, message) in [
        ("n=abc", "size n = 'abc' is no integer"),
        ("m=3", "no size 'm' to set (its sizes: n)"),
        (
            "n=0",
            "line 7, column 17: the range 1..0 of 'u[1..n]' is empty",
        ),
        ("n=20000000", "larger than 10000000 unknowns"),
    ] {
        let argument = format!("{}:{suffix}", file.display());
        let out = bifurcar(&["continue", &argument, "--param", "lambda"]);
        assert!(!out.status.success());
        assert!(stderr(&out).contains(message), "{suffix}: {}", stderr(&out));
    }
}
