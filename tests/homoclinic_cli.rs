//! End to end: `bifurcar continue CYCLES.json --from last --homoclinic --param rho
//! --param2 beta`, the homoclinic orbit to the origin of the Lorenz system in two
//! parameters, started from a long-period cycle at beta = 5/2 and read where the curve
//! crosses beta = 8/3 (sigma = 10): rho = 13.926557, AUTO-07p's 13.9265574 (its `lor`
//! demo's longest cycle), with the real binary; and the errors of bad starts.

mod common;

use std::path::PathBuf;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, BranchKind, SpecialKind};

/// Runs `bifurcar continue ARGS... --out NAME`, asserts that it succeeded and returns the
/// path of the branch it wrote.
fn run(args: &[&str], name: &str) -> PathBuf {
    let path = temp_path(name);
    let mut all = vec!["continue"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", path.to_str().unwrap()]);
    let out = bifurcar(&all);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    path
}

/// The error `bifurcar continue ARGS...` fails with.
fn failure(args: &[&str]) -> String {
    let mut all = vec!["continue"];
    all.extend_from_slice(args);
    let out = bifurcar(&all);
    assert!(!out.status.success(), "{args:?} succeeded");
    stderr(&out)
}

#[test]
fn the_lorenz_homoclinic_curve_passes_through_rho_13_926557_at_beta_8_3() {
    let equilibria = run(
        &[
            "problems/models/lorenz.toml",
            "--param",
            "rho",
            "--set",
            "beta=2.5",
            "--max",
            "30",
        ],
        "lorenz-hom-eq.json",
    );
    // The cycles from the Hopf point of C+ down to period 100.
    let cycles = run(
        &[
            equilibria.to_str().unwrap(),
            "--from",
            "H1",
            "--cycles",
            "--param",
            "rho",
            "--ntst",
            "40",
            "--max-period",
            "100",
        ],
        "lorenz-hom-cycles.json",
    );
    let source = Branch::read(&cycles).unwrap();
    let beta = 8.0 / 3.0;
    let curve = run(
        &[
            cycles.to_str().unwrap(),
            "--from",
            "last",
            "--homoclinic",
            "--param",
            "rho",
            "--param2",
            "beta",
            "--ntst",
            "40",
            "--min2",
            "2.4",
            "--max2",
            "2.8",
            "--at",
            &format!("beta={beta}"),
        ],
        "lorenz-homoclinic.json",
    );
    let curve = Branch::read(&curve).unwrap();
    assert_eq!(curve.kind, Some(BranchKind::Homoclinic));
    let uz: Vec<_> = curve
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::UZ)
        .collect();
    assert_eq!(uz.len(), 1, "{:?}", curve.special_points);
    let at = uz[0].parameters.as_ref().unwrap();
    let rho = at.get("rho").unwrap();
    assert!((at.get("beta").unwrap() - beta).abs() < 1e-12, "{at:?}");
    assert!((rho - 13.926557).abs() < 1e-6, "rho {rho}");
    // The saddle is the origin, with eigenvalues -beta and (-11 +- sqrt(121 + 40 (rho - 1))) / 2.
    assert!(uz[0].x.iter().all(|x| x.abs() < 1e-10), "{:?}", uz[0].x);
    let root = (121.0 + 40.0 * (rho - 1.0)).sqrt();
    let mut expected = [(-11.0 + root) / 2.0, -beta, (-11.0 - root) / 2.0];
    expected.sort_by(|a, b| b.total_cmp(a));
    for (e, x) in uz[0].eigenvalues.iter().zip(expected) {
        assert!(
            (e[0] - x).abs() < 1e-9 && e[1] == 0.0,
            "{:?}",
            uz[0].eigenvalues
        );
    }

    // Bad starts: an index out of range, a point without its profile, a cycle near no
    // saddle (the first, next to the Hopf point).
    let path = cycles.to_str().unwrap();
    let common = ["--homoclinic", "--param", "rho", "--param2", "beta"];
    let count = source.points.len();
    let mut args = vec![path, "--from"];
    let beyond = count.to_string();
    args.push(&beyond);
    args.extend_from_slice(&common);
    let err = failure(&args);
    assert!(
        err.contains(&format!("point index {count} is out of range")),
        "{err}"
    );
    let bare = source
        .points
        .iter()
        .position(|p| p.profile.is_none())
        .unwrap()
        .to_string();
    let mut args = vec![path, "--from", &bare];
    args.extend_from_slice(&common);
    let err = failure(&args);
    assert!(err.contains("has no stored orbit profile"), "{err}");
    let mut args = vec![path, "--from", "0"];
    args.extend_from_slice(&common);
    let err = failure(&args);
    assert!(
        err.contains("the orbit's closest approach to an equilibrium is"),
        "{err}"
    );
}

/// `--from BT1 --homoclinic` on a fold curve file of the Bogdanov-Takens normal form
/// (`bogdanov-takens`, `s = -1`): the homoclinic curve emanating from BT, read at
/// `beta2 = -0.05`, lies at `beta1 / beta2^2 = -6/25` to the order-`beta2` correction
/// measured in the engine's test (`-0.2386`); a BT point near no homoclinic orbit on the
/// allowed side (`--min2 0`: the Hopf curve leaves BT towards `beta2 < 0`) is a clear error
/// naming each offset tried.
#[test]
fn the_homoclinic_curve_from_a_bogdanov_takens_point_is_beta1_minus_6_25_beta2_squared() {
    let equilibria = run(
        &[
            "bogdanov-takens",
            "--param",
            "beta1",
            "--set",
            "beta1=0",
            "--start",
            "x=-1",
            "--min",
            "-1",
            "--max",
            "1",
            "--direction",
            "both",
        ],
        "bt-eq.json",
    );
    let fold = run(
        &[
            equilibria.to_str().unwrap(),
            "--from",
            "LP1",
            "--param",
            "beta1",
            "--param2",
            "beta2",
            "--direction",
            "both",
            "--min2",
            "-1",
            "--max2",
            "1",
        ],
        "bt-fold.json",
    );
    let from_bt = [
        fold.to_str().unwrap(),
        "--from",
        "BT1",
        "--homoclinic",
        "--param",
        "beta1",
        "--param2",
        "beta2",
        "--direction",
        "both",
    ];
    let mut args = from_bt.to_vec();
    args.extend_from_slice(&["--min2", "-0.2", "--max2", "0", "--at", "beta2=-0.05"]);
    let curve = Branch::read(&run(&args, "bt-homoclinic.json")).unwrap();
    assert_eq!(curve.kind, Some(BranchKind::Homoclinic));
    let uz = curve
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::UZ)
        .expect("the curve crosses beta2 = -0.05");
    let ratio = uz.parameter / 0.05f64.powi(2);
    assert!((ratio + 0.2386).abs() < 1e-3, "beta1 / beta2^2 = {ratio}");

    let mut args = from_bt.to_vec();
    args.extend_from_slice(&["--min2", "0", "--max2", "1"]);
    let err = failure(&args);
    assert!(
        err.contains("no homoclinic orbit was reached from the Bogdanov-Takens point")
            && err.contains("no Hopf point on the equilibria"),
        "{err}"
    );
}
