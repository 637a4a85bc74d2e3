//! End-to-end tests of branch switching: `bifurcar continue PROBLEM`, then
//! `bifurcar continue BRANCH.json --from BP1`, with the new branch checked against the
//! closed-form solutions of the normal forms.

mod common;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, SpecialKind};

/// The primary branch of `problem` from its default `mu = -1` over `[-1, 1]`, then the
/// switched branch at its `BP1` with `extra` options; returns both.
fn primary_and_switched(problem: &str, extra: &[&str]) -> (Branch, Branch) {
    let primary = temp_path(&format!("{problem}.json"));
    let switched = temp_path(&format!("{problem}-BP1{}.json", extra.join("")));
    let out = bifurcar(&[
        "continue",
        problem,
        "--param",
        "mu",
        "--min",
        "-1",
        "--max",
        "1",
        "--out",
        primary.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut args = vec![
        "continue",
        primary.to_str().unwrap(),
        "--from",
        "BP1",
        "--param",
        "mu",
        "--min",
        "-1",
        "--max",
        "1",
        "--out",
        switched.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = bifurcar(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("BP1"), "{}", stderr(&out));
    let branches = (
        Branch::read(&primary).unwrap(),
        Branch::read(&switched).unwrap(),
    );
    std::fs::remove_file(primary).unwrap();
    std::fs::remove_file(switched).unwrap();
    branches
}

/// The switched branch contains the BP of the primary branch as a point and as its only
/// special point.
fn assert_contains_the_bp(primary: &Branch, switched: &Branch) {
    let bp = &primary.special_points[0];
    assert_eq!(bp.kind, SpecialKind::BP);
    assert!(bp.parameter.abs() < 1e-9 && bp.x[0].abs() < 1e-9, "{bp:?}");
    assert_eq!(
        switched.special_points.len(),
        1,
        "{:?}",
        switched.special_points
    );
    let sp = &switched.special_points[0];
    assert_eq!((sp.kind, sp.label.as_str()), (SpecialKind::BP, "BP1"));
    // Refined onto the exact BP (0, 0).
    assert!(
        sp.parameter.abs() < 1e-14 && sp.x[0].abs() < 1e-14,
        "{sp:?}"
    );
    let p = &switched.points[sp.index];
    assert_eq!((p.parameter, p.x[0]), (sp.parameter, sp.x[0]));
}

#[test]
fn pitchfork_second_branch_is_x_squared_equals_mu_and_stable() {
    let (primary, switched) = primary_and_switched("pitchfork", &["--direction", "both"]);
    assert_contains_the_bp(&primary, &switched);
    assert_eq!(switched.continuation_parameter, "mu");
    // x' = mu x - x^3 = x (mu - x^2): the second branch is x^2 = mu, both halves up to the
    // bound mu = 1 (x = -1 first, the backward half), with f_x = mu - 3 x^2 = -2 mu < 0.
    let (first, last) = (&switched.points[0], switched.points.last().unwrap());
    assert!((first.parameter - 1.0).abs() < 1e-12 && (first.x[0] + 1.0).abs() < 1e-9);
    assert!((last.parameter - 1.0).abs() < 1e-12 && (last.x[0] - 1.0).abs() < 1e-9);
    assert!(switched.points.len() > 20);
    for p in &switched.points {
        assert!((p.x[0] * p.x[0] - p.parameter).abs() < 1e-9, "{p:?}");
        if p.parameter > 1e-9 {
            assert!(p.stable && p.unstable == 0, "{p:?}");
            assert!(
                (p.eigenvalues[0][0] + 2.0 * p.parameter).abs() < 1e-8,
                "{p:?}"
            );
        }
    }
    assert!(switched
        .termination
        .reason
        .starts_with("backward: parameter bound reached (1); forward: parameter bound"));
}

#[test]
fn transcritical_second_branch_is_x_equals_mu_with_exchanged_stability() {
    // x' = mu x - x^2 = x (mu - x): the second branch is x = mu, f_x = mu - 2 x = -mu on it:
    // stable for mu > 0, unstable for mu < 0 (the trivial branch has f_x = mu).
    for (direction, lo, hi) in [
        ("forward", 0.0, 1.0),
        ("backward", 0.0, -1.0),
        ("both", -1.0, 1.0),
    ] {
        let (primary, switched) =
            primary_and_switched("transcritical", &["--direction", direction]);
        assert_contains_the_bp(&primary, &switched);
        let (first, last) = (&switched.points[0], switched.points.last().unwrap());
        assert!(
            (first.parameter - lo).abs() < 1e-12,
            "{direction}: {first:?}"
        );
        assert!((last.parameter - hi).abs() < 1e-12, "{direction}: {last:?}");
        for p in &switched.points {
            assert!((p.x[0] - p.parameter).abs() < 1e-9, "{p:?}");
            if p.parameter.abs() > 1e-9 {
                assert_eq!(p.stable, p.parameter > 0.0, "{p:?}");
                assert!((p.eigenvalues[0][0] + p.parameter).abs() < 1e-8, "{p:?}");
            }
        }
    }
}

#[test]
fn switching_in_another_parameter_is_refused_with_the_branch_parameter_named() {
    let primary = temp_path("pitchfork-param.json");
    let out = bifurcar(&[
        "continue",
        "pitchfork",
        "--param",
        "mu",
        "--max",
        "1",
        "--out",
        primary.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = bifurcar(&[
        "continue",
        primary.to_str().unwrap(),
        "--from",
        "BP1",
        "--param",
        "delta",
    ]);
    std::fs::remove_file(&primary).unwrap();
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(
        text.contains("--param delta") && text.contains("parameter, mu"),
        "{text}"
    );
}
