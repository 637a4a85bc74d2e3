//! End to end: `bifurcar continue BRANCH.json --from H1 --cycles` and
//! `bifurcar plot --orbit` on the Brusselator, with the real binary.

mod common;

use std::path::PathBuf;

use common::{bifurcar, stderr, temp_path};
use continuation::Branch;

/// The Brusselator's equilibria in B at A = 1 (Hopf point H1 at B = 2, omega = 1).
fn equilibria(name: &str) -> PathBuf {
    let path = temp_path(name);
    let out = bifurcar(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--set",
        "A=1",
        "--start",
        "x=1",
        "--start",
        "y=1",
        "--max",
        "3",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    path
}

#[test]
fn cycles_from_the_brusselator_hopf_point_and_their_orbit_figure() {
    let source = equilibria("brusselator.json");
    let cycles = temp_path("cycles.json");
    let out = bifurcar(&[
        "continue",
        source.to_str().unwrap(),
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--max",
        "3",
        "--ntst",
        "25",
        "--profile-every",
        "5",
        "--out",
        cycles.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("stopped: parameter bound reached"),
        "{}",
        stderr(&out)
    );
    let branch = Branch::read(&cycles).unwrap();
    assert_eq!(branch.settings["cycles"]["ntst"], 25);
    let first = &branch.points[0];
    assert!((first.parameter - 2.0).abs() < 1e-9);
    assert!((first.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-9);
    for point in &branch.points[1..] {
        // Every cycle has a multiplier 1 (the trivial one) and one inside the unit circle.
        assert_eq!(point.multipliers.len(), 2);
        let near_one = point
            .multipliers
            .iter()
            .filter(|m| (m[0] - 1.0).hypot(m[1]) < 1e-6)
            .count();
        assert_eq!(near_one, 1, "{:?}", point.multipliers);
        assert!(point.stable);
        let (max_x, min_x) = (
            point.derived.get("max_x").unwrap(),
            point.derived.get("min_x").unwrap(),
        );
        // The equilibrium x = A = 1 lies inside every cycle's range.
        assert!(min_x < 1.0 && 1.0 < max_x, "{min_x} {max_x}");
        assert!(point.derived.get("l2_norm").is_some());
        assert_eq!(
            point.profile.is_some(),
            point.index % 5 == 0 || point.index == branch.points.len() - 1
        );
    }
    assert!((branch.points.last().unwrap().parameter - 3.0).abs() < 1e-9);

    let figure = temp_path("orbits.svg");
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--orbit",
        "5",
        "--orbit",
        "10",
        "--x",
        "x",
        "--y",
        "y",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("#5: B = "),
        "legend names the orbits"
    );

    let figure = temp_path("period.svg");
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--x",
        "B",
        "--y",
        "period",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));

    // A point without a stored profile is refused with the list of those that have one.
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--orbit",
        "3",
        "--x",
        "t",
        "--y",
        "x",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("point 3 has no stored orbit profile; points with profiles: 0, 5"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn cycles_need_a_hopf_point_and_valid_options() {
    let source = equilibria("brusselator-errors.json");
    let src = source.to_str().unwrap();
    let out = bifurcar(&["continue", src, "--from", "H1", "--cycles", "--param", "A"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--param B"), "{}", stderr(&out));
    let out = bifurcar(&[
        "continue", src, "--from", "H1", "--cycles", "--param", "B", "--ncol", "9", "--out", "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("ncol = 9 must be between 1 and 7"),
        "{}",
        stderr(&out)
    );
    let out = bifurcar(&[
        "continue",
        src,
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--direction",
        "both",
    ]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--direction"), "{}", stderr(&out));
    // A period bound ends the run at that period.
    let path = temp_path("bounded.json");
    let out = bifurcar(&[
        "continue",
        src,
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--max-period",
        "7",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = Branch::read(&path).unwrap();
    assert_eq!(branch.termination.reason, "period bound 7 reached");
    assert!((branch.points.last().unwrap().period.unwrap() - 7.0).abs() < 1e-9);
}

/// The twisted-bundle system of problems/samples/tests/cycles.rs as a model file: a
/// supercritical Hopf point at mu = 0 whose cycles (period 2 pi) double their period at
/// sqrt(mu) = (sqrt(1.8) - 1)/2; the doubled cycles have |z|^2 = mu + sqrt(mu) - 0.2.
const TWISTED: &str = r#"
name = "twisted"
variables = ["p", "q", "z1", "z2"]

[parameters]
mu = -0.05

[equations]
p = "mu*p - q - p*(p^2 + q^2)"
q = "p + mu*q - q*(p^2 + q^2)"
z1 = "(mu - 0.2)*z1 + (p*z1 + q*z2) - 0.5*z2 - (z1^2 + z2^2)*z1"
z2 = "(mu - 0.2)*z2 + (q*z1 - p*z2) + 0.5*z1 - (z1^2 + z2^2)*z2"

[start]
p = 0.0
q = 0.0
z1 = 0.0
z2 = 0.0
"#;

#[test]
fn period_doubling_from_the_command_line_and_the_doubled_branch() {
    let model = temp_path("twisted.toml");
    std::fs::write(&model, TWISTED).unwrap();
    let model = model.to_str().unwrap();
    let equilibria = temp_path("twisted-eq.json");
    let out = bifurcar(&[
        "continue",
        model,
        "--param",
        "mu",
        "--max",
        "0.1",
        "--out",
        equilibria.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cycles = temp_path("twisted-cycles.json");
    let out = bifurcar(&[
        "continue",
        equilibria.to_str().unwrap(),
        "--model",
        model,
        "--from",
        "H1",
        "--cycles",
        "--param",
        "mu",
        "--max",
        "0.1",
        "--out",
        cycles.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("PD1"), "{}", stderr(&out));
    let branch = Branch::read(&cycles).unwrap();
    let pd = branch
        .special_points
        .iter()
        .find(|s| s.label == "PD1")
        .unwrap();
    let mu_pd = ((1.8f64.sqrt() - 1.0) / 2.0).powi(2);
    assert!((pd.parameter - mu_pd).abs() < 1e-8);
    let doubled = temp_path("twisted-doubled.json");
    let out = bifurcar(&[
        "continue",
        cycles.to_str().unwrap(),
        "--model",
        model,
        "--from",
        "PD1",
        "--cycles",
        "--param",
        "mu",
        "--max",
        "0.1",
        "--out",
        doubled.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = Branch::read(&doubled).unwrap();
    let last = branch.points.last().unwrap();
    assert!((last.parameter - 0.1).abs() < 1e-9);
    assert!((last.period.unwrap() - 4.0 * std::f64::consts::PI).abs() < 1e-7);
    let l1 = last.parameter + last.parameter.sqrt() - 0.2;
    let z1 = last.derived.get("max_z1").unwrap();
    assert!((z1 - l1.sqrt()).abs() < 1e-4, "{z1} vs {}", l1.sqrt());
    // An H is not a PD: --from H1 on the equilibria with --cycles works, PD1 on the
    // equilibrium file does not exist.
    let out = bifurcar(&[
        "continue",
        equilibria.to_str().unwrap(),
        "--model",
        model,
        "--from",
        "PD1",
        "--cycles",
        "--param",
        "mu",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no special point 'PD1'"),
        "{}",
        stderr(&out)
    );
}
