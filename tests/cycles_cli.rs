//! End to end: `bifurcar continue BRANCH.json --from H1 --cycles` and
//! `bifurcar plot --orbit` on the Brusselator, and where cycle families end (Sel'kov:
//! at the other Hopf point; Lorenz: near a homoclinic orbit), with the real binary.

mod common;

use std::path::{Path, PathBuf};

use common::{bifurcar, stderr, temp_path};
use continuation::termination::Stop;
use continuation::{Branch, SpecialKind};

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

/// The equilibria of the model `model` in `param` up to `max`, written to `name`.
fn model_equilibria(model: &str, param: &str, max: &str, name: &str) -> PathBuf {
    let path = temp_path(name);
    let out = bifurcar(&[
        "continue",
        model,
        "--param",
        param,
        "--max",
        max,
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    path
}

/// The cycles from the Hopf point `from` of `source` in `param`, with extra options.
fn cycles_from(source: &Path, from: &str, param: &str, extra: &[&str], name: &str) -> Branch {
    let path = temp_path(name);
    let mut args = vec![
        "continue",
        source.to_str().unwrap(),
        "--from",
        from,
        "--cycles",
        "--param",
        param,
        "--out",
        path.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = bifurcar(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    Branch::read(&path).unwrap()
}

#[test]
fn the_selkov_family_ends_at_the_other_hopf_point_without_folds() {
    // Sel'kov at a = 0.08: Hopf points where b^4 + (2a - 1) b^2 + a + a^2 = 0, b^2 = 0.12
    // and 0.72 (closed form), omega^2 = a + b^2; one family of cycles joins them.
    let source = model_equilibria("problems/models/selkov.toml", "b", "1.2", "selkov.json");
    let hopf = [0.12f64.sqrt(), 0.72f64.sqrt()];
    for (from, other) in [("H1", hopf[1]), ("H2", hopf[0])] {
        let branch = cycles_from(&source, from, "b", &[], &format!("selkov-{from}.json"));
        let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [SpecialKind::H], "{from}: {kinds:?}");
        let end = &branch.special_points[0];
        assert!((end.parameter - other).abs() < 1e-9, "{}", end.parameter);
        assert!((end.x[0] - other).abs() < 1e-9, "x = b at the equilibrium");
        let omega = (0.08 + other * other).sqrt();
        assert!((end.frequency.unwrap() - omega).abs() < 1e-9);
        let last = branch.points.last().unwrap();
        assert!((last.parameter - other).abs() < 1e-9);
        assert!((last.period.unwrap() - 2.0 * std::f64::consts::PI / omega).abs() < 1e-8);
        assert!(branch.points.len() < 200, "{}", branch.points.len());
        match &branch.termination.ends[0].stop {
            Stop::HopfPoint { parameter, .. } => assert!((parameter - other).abs() < 1e-9),
            stop => panic!("{from}: stopped by {stop:?}"),
        }
    }
}

#[test]
fn the_lorenz_family_reaches_long_periods_and_names_the_saddle_of_its_homoclinic_orbit() {
    // Lorenz at sigma = 10, beta = 8/3: the cycles born at the Hopf point of C+ end at the
    // homoclinic orbit to the origin at rho = 13.926557 (AUTO-07p's longest cycle of its
    // `lor` demo, period 6.9e4, lies at 13.9265574). NTST 40: at NTST 20 the orbit is
    // under-resolved (the last cycles' rho scatters by 3e-4).
    let source = model_equilibria("problems/models/lorenz.toml", "rho", "30", "lorenz.json");
    let branch = cycles_from(
        &source,
        "H1",
        "rho",
        &["--ntst", "40"],
        "lorenz-cycles.json",
    );
    let last = branch.points.last().unwrap();
    assert!(last.period.unwrap() >= 1e4, "{:?}", last.period);
    assert!(
        (last.parameter - 13.926557).abs() < 1e-5,
        "{}",
        last.parameter
    );
    match &branch.termination.ends[0].stop {
        Stop::HomoclinicApproach { saddle, .. } => {
            assert!(saddle.iter().all(|s| s.abs() < 1e-9), "{saddle:?}")
        }
        stop => panic!("stopped by {stop:?}"),
    }
    assert!(branch
        .termination
        .reason
        .contains("homoclinic orbit to the saddle (0.000000, 0.000000, 0.000000)"));
    assert!(branch
        .special_points
        .iter()
        .all(|s| s.kind != SpecialKind::LPC));
}
