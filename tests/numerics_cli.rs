//! Numerical defects a hostile user found (issue 16, defects 5 to 7 and the singular start
//! of 9), through the binary.

mod common;

use common::{bifurcar, ok, read_branch, stderr, temp_path};

#[test]
fn the_undamped_half_car_reports_no_hopf_point_from_rounding_noise() {
    // Without damping every eigenvalue of the 1:1 slow flow lies on the imaginary axis all
    // along the branch: the bialternate product is rounding noise, and its random signs
    // gave 21 "Hopf points" with l1 ~ 1e-22.
    let out = temp_path("undamped-halfcar.json");
    let out_arg = out.to_str().unwrap();
    ok(&[
        "continue",
        "halfcar-1to1",
        "--param",
        "sigma",
        "--set",
        "C1f=0",
        "--set",
        "C1r=0",
        "--set",
        "C2f=0",
        "--set",
        "C2r=0",
        "--min",
        "-100",
        "--max",
        "-40",
        "--out",
        out_arg,
    ]);
    let branch = read_branch(&out);
    assert!(branch.points.len() > 20);
    // The spectrum is on the imaginary axis indeed (so the test checks the right thing).
    for p in &branch.points {
        assert!(p.eigenvalues.iter().all(|e| e[0].abs() < 1e-9), "{p:?}");
    }
    let kinds: Vec<_> = branch
        .special_points
        .iter()
        .map(|s| s.label.clone())
        .collect();
    assert!(
        branch
            .special_points
            .iter()
            .all(|s| s.kind != continuation::SpecialKind::H),
        "{kinds:?}"
    );
}

#[test]
fn a_first_step_of_two_still_finds_both_duffing_folds() {
    let out = temp_path("duffing-ds2.json");
    ok(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--ds",
        "2",
        "--ds-max",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let labels: Vec<_> = read_branch(&out)
        .special_points
        .iter()
        .map(|s| s.label.clone())
        .collect();
    assert_eq!(labels, ["LP1", "LP2"]);
}

/// A one-variable model file `x' = EQUATION` with parameter `p = P`, written for a test.
fn model(name: &str, equation: &str, p: f64) -> std::path::PathBuf {
    let path = temp_path(&format!("{name}.toml"));
    let text = format!(
        "name = \"{name}\"\nvariables = [\"x\"]\n[parameters]\np = {p}\n\
         [equations]\nx = \"{equation}\"\n[start]\nx = 1.0\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_start_at_an_exact_but_degenerate_equilibrium_runs_along_the_equilibrium_set() {
    // x' = 0*x + p at p = 0: every x is an equilibrium and f_x = 0. The start is one (the
    // residual is exactly 0); it was reported as Newton non-convergence with "0 iterations,
    // residual 0". The equilibria form the line p = 0, which the run follows in x.
    let path = model("degenerate", "0*x + p", 0.0);
    let out = temp_path("degenerate.json");
    ok(&[
        "continue",
        path.to_str().unwrap(),
        "--param",
        "p",
        "--max-steps",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    let branch = read_branch(&out);
    assert_eq!(branch.points.len(), 21);
    let xs: Vec<f64> = branch.points.iter().map(|q| q.x[0]).collect();
    assert!(branch.points.iter().all(|q| q.parameter == 0.0), "{xs:?}");
    assert!(xs.last().unwrap() - xs[0] > 0.1, "{xs:?}");
}

#[test]
fn a_singular_jacobian_away_from_an_equilibrium_is_named_as_such() {
    // x' = x^2 + p at p = 1 from x = 0: f_x = 0 where f = 1, so Newton has no step.
    let path = model("fold-guess", "x^2 + p", 1.0);
    let out = bifurcar(&[
        "continue",
        path.to_str().unwrap(),
        "--param",
        "p",
        "--start",
        "x=0",
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("singular at Newton iteration 0")
            && err.contains("1.000e0")
            && !err.contains("did not converge"),
        "{err}"
    );
}
