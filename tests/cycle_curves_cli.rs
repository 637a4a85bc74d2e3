//! End to end: `bifurcar continue CYCLES.json --from LPC1|PD1 --param P1 --param2 P2`,
//! the fold and period-doubling curves of cycles in two parameters, against closed forms
//! (the Bautin normal form's fold of cycles `beta1 = -beta2^2 / 4`; the twisted bundle's
//! period doubling `a = mu + sqrt(mu)`), with the real binary.

mod common;

use std::path::PathBuf;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, BranchKind};

/// Runs `bifurcar continue ARGS... --out NAME` and reads the branch it writes, with the
/// log and the file.
fn run(args: &[&str], name: &str) -> (Branch, String, PathBuf) {
    let path = temp_path(name);
    let mut all = vec!["continue"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", path.to_str().unwrap()]);
    let out = bifurcar(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    (Branch::read(&path).unwrap(), stderr(&out), path)
}

/// The Bautin cycles in beta1 at beta2 = 1 (subcritical Hopf at 0, fold of cycles at
/// beta1 = -1/4), in files named after `tag`.
fn bautin_cycles(tag: &str) -> PathBuf {
    let (_, _, equilibria) = run(
        &[
            "bautin", "--param", "beta1", "--set", "beta2=1", "--max", "0.5",
        ],
        &format!("{tag}-eq.json"),
    );
    let (_, log, cycles) = run(
        &[
            equilibria.to_str().unwrap(),
            "--from",
            "H1",
            "--cycles",
            "--param",
            "beta1",
            "--min",
            "-1",
            "--max",
            "0.5",
        ],
        &format!("{tag}-cycles.json"),
    );
    assert!(log.contains("LPC1"), "{log}");
    cycles
}

#[test]
fn the_bautin_fold_curve_of_cycles_from_the_command_line() {
    let cycles = bautin_cycles("bautin-curve");
    let (curve, log, _) = run(
        &[
            cycles.to_str().unwrap(),
            "--from",
            "LPC1",
            "--param",
            "beta1",
            "--param2",
            "beta2",
            "--min2",
            "0.3",
            "--max2",
            "2",
            "--direction",
            "both",
        ],
        "bautin-lpc.json",
    );
    assert_eq!(curve.kind, Some(BranchKind::CycleFolds));
    assert!(log.contains("stopped"), "{log}");
    assert!(curve.points.len() > 10);
    for point in &curve.points {
        let both = point.parameters.as_ref().unwrap();
        let (b1, b2) = (both.get("beta1").unwrap(), both.get("beta2").unwrap());
        assert!((b1 + b2 * b2 / 4.0).abs() < 1e-8, "beta1 {b1}, beta2 {b2}");
        assert!(point.period.is_some() && !point.multipliers.is_empty());
    }
    let b2: Vec<f64> = curve
        .points
        .iter()
        .map(|p| p.parameters.as_ref().unwrap().get("beta2").unwrap())
        .collect();
    assert!(b2.iter().any(|&b| (b - 0.3).abs() < 1e-9));
    assert!(b2.iter().any(|&b| (b - 2.0).abs() < 1e-9));
}

#[test]
fn the_bautin_fold_curve_of_cycles_from_the_generalised_hopf_point() {
    let (_, _, equilibria) = run(&["bautin", "--param", "beta1", "--max", "1"], "gh-eq.json");
    let (_, log, hopf) = run(
        &[
            equilibria.to_str().unwrap(),
            "--from",
            "H1",
            "--param",
            "beta2",
            "--param2",
            "beta1",
            "--min",
            "-1",
            "--max",
            "1",
        ],
        "gh-hopf.json",
    );
    assert!(log.contains("GH1"), "{log}");
    let (curve, log, _) = run(
        &[
            hopf.to_str().unwrap(),
            "--from",
            "GH1",
            "--param",
            "beta1",
            "--param2",
            "beta2",
            "--min",
            "-2",
            "--max",
            "0.5",
            "--max2",
            "2",
            "--direction",
            "both",
        ],
        "gh-lpc.json",
    );
    assert_eq!(curve.kind, Some(BranchKind::CycleFolds));
    assert!(
        log.contains("the cycles shrank onto an equilibrium"),
        "{log}"
    );
    for point in &curve.points {
        let both = point.parameters.as_ref().unwrap();
        let (b1, b2) = (both.get("beta1").unwrap(), both.get("beta2").unwrap());
        assert!((b1 + b2 * b2 / 4.0).abs() < 1e-8, "beta1 {b1}, beta2 {b2}");
    }
    // A label the Hopf curve does not have is refused by name.
    let out = bifurcar(&[
        "continue",
        hopf.to_str().unwrap(),
        "--from",
        "BT1",
        "--param",
        "beta1",
        "--param2",
        "beta2",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no special point 'BT1'"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_cycle_curve_needs_its_second_parameter_and_keeps_the_start_mesh() {
    let cycles = bautin_cycles("bautin-errors");
    let cycles = cycles.to_str().unwrap();
    let fail = |args: &[&str]| {
        let mut all = vec!["continue", cycles, "--from", "LPC1", "--param", "beta1"];
        all.extend_from_slice(args);
        let out = bifurcar(&all);
        assert!(!out.status.success());
        stderr(&out)
    };
    let log = fail(&[]);
    assert!(log.contains("LPC1 is a LPC: give --param2"), "{log}");
    let log = fail(&["--param2", "beta2", "--ntst", "40"]);
    assert!(log.contains("--ntst/--ncol"), "{log}");
    let log = fail(&["--param2", "gamma"]);
    assert!(log.contains("gamma"), "{log}");
    let log = fail(&["--param2", "beta1"]);
    assert!(log.contains("beta1"), "{log}");
}

const TWISTED: &str = r#"
name = "twisted"
variables = ["p", "q", "z1", "z2"]

[parameters]
mu = -0.05
a = 0.2

[equations]
p = "mu*p - q - p*(p^2 + q^2)"
q = "p + mu*q - q*(p^2 + q^2)"
z1 = "(mu - a)*z1 + (p*z1 + q*z2) - 0.5*z2 - (z1^2 + z2^2)*z1"
z2 = "(mu - a)*z2 + (q*z1 - p*z2) + 0.5*z1 - (z1^2 + z2^2)*z2"

[start]
p = 0.0
q = 0.0
z1 = 0.0
z2 = 0.0
"#;

#[test]
fn the_period_doubling_curve_of_a_model_file_from_the_command_line() {
    let model = temp_path("twisted-pd.toml");
    std::fs::write(&model, TWISTED).unwrap();
    let model = model.to_str().unwrap();
    let (_, _, equilibria) = run(
        &[model, "--param", "mu", "--max", "0.1"],
        "twisted-pd-eq.json",
    );
    let (_, log, cycles) = run(
        &[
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
        ],
        "twisted-pd-cycles.json",
    );
    assert!(log.contains("PD1"), "{log}");
    let (curve, _, _) = run(
        &[
            cycles.to_str().unwrap(),
            "--model",
            model,
            "--from",
            "PD1",
            "--param",
            "mu",
            "--param2",
            "a",
            "--min",
            "0.01",
            "--max",
            "0.3",
            "--direction",
            "both",
        ],
        "twisted-pd-curve.json",
    );
    assert_eq!(curve.kind, Some(BranchKind::CyclePeriodDoublings));
    let mus: Vec<f64> = curve.points.iter().map(|p| p.parameter).collect();
    assert!(mus.iter().any(|&m| (m - 0.01).abs() < 1e-9), "{mus:?}");
    assert!(mus.iter().any(|&m| (m - 0.3).abs() < 1e-9), "{mus:?}");
    for point in &curve.points {
        let both = point.parameters.as_ref().unwrap();
        let (mu, a) = (both.get("mu").unwrap(), both.get("a").unwrap());
        assert!((a - mu - mu.sqrt()).abs() < 1e-8, "mu {mu}, a {a}");
        // Every cycle of the curve has a multiplier -1.
        assert!(
            point
                .multipliers
                .iter()
                .any(|m| (m[0] + 1.0).abs() < 1e-6 && m[1].abs() < 1e-6),
            "{:?}",
            point.multipliers
        );
    }
}

/// Bautin with a decoupled pair whose multipliers on the Bautin cycles are
/// `e^(2 pi (beta1 + 0.1)) e^(+-2 pi sqrt(beta2 - 1.5))`.
const BAUTIN_PAIR: &str = r#"
name = "bautin-pair"
variables = ["x", "y", "w1", "w2"]

[parameters]
beta1 = -0.5
beta2 = 1.0

[equations]
x = "(beta1 + beta2*(x^2 + y^2) - (x^2 + y^2)^2)*x - y"
y = "x + (beta1 + beta2*(x^2 + y^2) - (x^2 + y^2)^2)*y"
w1 = "(beta1 + 0.1)*w1 + w2"
w2 = "(beta2 - 1.5)*w1 + (beta1 + 0.1)*w2"

[start]
x = 0.0
y = 0.0
w1 = 0.0
w2 = 0.0
"#;

#[test]
fn the_neimark_sacker_curve_of_a_model_file_from_the_command_line() {
    let model = temp_path("bautin-pair.toml");
    std::fs::write(&model, BAUTIN_PAIR).unwrap();
    let model = model.to_str().unwrap();
    let (_, _, equilibria) = run(
        &[model, "--param", "beta1", "--max", "0.5"],
        "bautin-pair-eq.json",
    );
    let (_, log, cycles) = run(
        &[
            equilibria.to_str().unwrap(),
            "--model",
            model,
            "--from",
            "H2",
            "--cycles",
            "--param",
            "beta1",
            "--min",
            "-0.5",
            "--max",
            "0.5",
        ],
        "bautin-pair-cycles.json",
    );
    assert!(log.contains("NS1"), "{log}");
    let (curve, log, _) = run(
        &[
            cycles.to_str().unwrap(),
            "--model",
            model,
            "--from",
            "NS1",
            "--param",
            "beta1",
            "--param2",
            "beta2",
            "--min2",
            "0.3",
            "--max2",
            "2",
            "--direction",
            "both",
        ],
        "bautin-pair-ns.json",
    );
    assert_eq!(curve.kind, Some(BranchKind::CycleNeimarkSackers));
    assert!(log.contains("R1") && log.contains("LPNS"), "{log}");
    for point in &curve.points {
        let both = point.parameters.as_ref().unwrap();
        assert!((both.get("beta1").unwrap() + 0.1).abs() < 1e-8, "{both:?}");
        assert!(point.derived.get("kappa").is_some());
    }
    let r1 = curve.special_point("R1_1").unwrap();
    let both = r1.parameters.as_ref().unwrap();
    assert!((both.get("beta2").unwrap() - 1.5).abs() < 1e-7, "{both:?}");
}
