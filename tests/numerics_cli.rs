//! Numerical defects a hostile user found (issue 16, defects 5 to 7), through the binary.

mod common;

use common::{ok, read_branch, temp_path};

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
