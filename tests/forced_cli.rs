//! End-to-end: `bifurcar continue MODEL --forced` on the forced Duffing oscillator traces
//! its frequency response with both folds of the jump, each checked against a direct time
//! integration on either side of it; `plot` draws the branch; bad input fails with one
//! line.

mod common;

use common::{bifurcar, model, ok, stderr, temp_dir};
use continuation::{Branch, BranchKind, SpecialKind};
use ode::{DormandPrince, OdeOptions};

/// `x'' + 2 mu x' + x + alpha x^3 = F cos(Omega t)` integrated from `x0` at `t = 0` over
/// `periods` forcing periods; the largest `|x|` over the last one.
fn integrated_peak(
    omega: f64,
    (mu, alpha, force): (f64, f64, f64),
    x0: [f64; 2],
    periods: usize,
) -> f64 {
    let mut rhs = |t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
        dy[0] = y[1];
        dy[1] = -2.0 * mu * y[1] - y[0] - alpha * y[0].powi(3) + force * (omega * t).cos();
    };
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut solver = DormandPrince::new(OdeOptions::default());
    let (mut t, mut y) = (0.0, x0);
    solver
        .advance(&mut rhs, &mut t, &mut y, (periods - 1) as f64 * period)
        .unwrap();
    let mut peak = 0.0f64;
    for k in 1..=200 {
        let end = (periods - 1) as f64 * period + period * k as f64 / 200.0;
        solver.advance(&mut rhs, &mut t, &mut y, end).unwrap();
        peak = peak.max(y[0].abs());
    }
    peak
}

/// `max_abs_x` of the stable responses of `branch` at `omega`, linearly interpolated
/// between consecutive stable points on either side of it.
fn stable_peaks(branch: &Branch, omega: f64) -> Vec<f64> {
    let peak = |p: &continuation::Point| p.derived.get("max_abs_x").unwrap();
    branch
        .points
        .windows(2)
        .filter(|w| w[0].stable && w[1].stable)
        .filter(|w| (w[0].parameter - omega) * (w[1].parameter - omega) <= 0.0)
        .map(|w| {
            let s = (omega - w[0].parameter) / (w[1].parameter - w[0].parameter);
            peak(&w[0]) + s * (peak(&w[1]) - peak(&w[0]))
        })
        .collect()
}

#[test]
fn the_forced_duffing_response_has_the_jumps_a_time_integration_shows() {
    let dir = temp_dir("duffing");
    let out = dir.join("forced.json");
    let duffing = model("duffing-forced.toml");
    ok(&[
        "continue",
        duffing.to_str().unwrap(),
        "--forced",
        "--param",
        "Omega",
        "--min",
        "0.85",
        "--max",
        "1.25",
        "--direction",
        "both",
        "--ds-max",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    let branch = Branch::read(&out).unwrap();
    assert_eq!(branch.kind, Some(BranchKind::Forced));
    assert!(branch.derived.contains(&"h1_x".to_string()));
    let folds: Vec<_> = branch.special_points_of(SpecialKind::LPC).collect();
    assert_eq!(folds.len(), 2, "{:?}", branch.special_points);
    // The unstable middle branch lies between the folds: exactly one multiplier outside
    // the unit circle there.
    assert!(branch.points.iter().any(|p| !p.stable && p.unstable == 1));
    let parameters = (0.01, 0.1, 0.03);
    let h1 = |s: &continuation::SpecialPoint| s.derived.get("h1_x").unwrap();
    let top = folds.iter().map(|s| h1(s)).fold(0.0, f64::max);
    for fold in &folds {
        let start = [fold.x[0], fold.x[1]];
        let at = fold.derived.get("max_abs_x").unwrap();
        // Just inside the fold the response it started on persists; just beyond it the
        // integration jumps to the other stable branch, far from the fold's amplitude.
        let upper = h1(fold) == top;
        let (inside, beyond) = if upper {
            (fold.parameter - 2e-3, fold.parameter + 2e-3)
        } else {
            (fold.parameter + 2e-3, fold.parameter - 2e-3)
        };
        let stays = integrated_peak(inside, parameters, start, 4000);
        let jumps = integrated_peak(beyond, parameters, start, 4000);
        assert!(
            (jumps - at).abs() > 0.3 * at,
            "{}: {jumps} vs {at}",
            fold.label
        );
        assert!(
            (stays - at).abs() < 0.5 * (jumps - at).abs(),
            "{}: {stays}, {jumps} vs {at}",
            fold.label
        );
        // Both are stable responses of the branch at those frequencies.
        for (w, peak) in [(inside, stays), (beyond, jumps)] {
            let nearest = stable_peaks(&branch, w)
                .iter()
                .map(|a| (a - peak).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 0.01 * peak,
                "{} at {w}: {peak}, {nearest}",
                fold.label
            );
        }
    }
    let figure = dir.join("forced.svg");
    ok(&[
        "plot",
        out.to_str().unwrap(),
        "--x",
        "Omega",
        "--y",
        "h1_x",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&figure).unwrap().len() > 1000);
}

/// Runs `bifurcar ARGS`, asserts that it failed with a one-line message containing
/// `needle`.
fn fails_with(args: &[&str], needle: &str) {
    let out = bifurcar(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let text = stderr(&out);
    assert_eq!(text.trim().lines().count(), 1, "{text}");
    assert!(text.contains(needle), "{text}");
}

#[test]
fn bad_input_fails_with_one_line() {
    let duffing = model("duffing-forced.toml");
    let duffing = duffing.to_str().unwrap();
    fails_with(
        &["continue", "duffing", "--forced", "--param", "sigma"],
        "autonomous",
    );
    for omega in ["Omega=0", "Omega=-1"] {
        fails_with(
            &[
                "continue", duffing, "--forced", "--param", "Omega", "--set", omega,
            ],
            "forcing period",
        );
    }
    fails_with(&["continue", duffing, "--param", "Omega"], "--forced");
}

/// The typed kinds of the ends of the run in the branch file `path`.
fn end_kinds(path: &std::path::Path) -> Vec<String> {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    json["termination"]["ends"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn harmonic_balance_traces_the_duffing_response_and_plot_draws_it() {
    let dir = temp_dir("duffing-hb");
    let out = dir.join("forced.json");
    let duffing = model("duffing-forced.toml");
    ok(&[
        "continue",
        duffing.to_str().unwrap(),
        "--forced",
        "--method",
        "harmonic-balance",
        "--harmonics",
        "8",
        "--param",
        "Omega",
        "--min",
        "0.85",
        "--max",
        "1.25",
        "--direction",
        "both",
        "--ds-max",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    let branch = Branch::read(&out).unwrap();
    assert_eq!(branch.kind, Some(BranchKind::Forced));
    let forced = &branch.settings["forced"];
    assert_eq!(forced["method"], "harmonic-balance", "{forced}");
    assert_eq!(forced["harmonic_balance"]["harmonics"], 8, "{forced}");
    assert_eq!(end_kinds(&out), ["parameter_bound", "parameter_bound"]);
    let folds: Vec<_> = branch.special_points_of(SpecialKind::LPC).collect();
    assert_eq!(folds.len(), 2, "{:?}", branch.special_points);
    assert!(branch.points.iter().any(|p| !p.stable && p.unstable == 1));
    // The profiles are the collocation's: NTST 20, NCOL 4 nodes over one period.
    let profile = folds[0].profile.as_ref().unwrap();
    assert_eq!((profile.ncol, profile.t.len()), (4, 81));
    let figure = dir.join("forced.svg");
    ok(&[
        "plot",
        out.to_str().unwrap(),
        "--x",
        "Omega",
        "--y",
        "h1_x",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&figure).unwrap().len() > 1000);
}

/// Three harmonics cannot hold the Duffing response near its resonance peak: the run
/// stops there with the reason, keeping the points before.
#[test]
fn too_few_harmonics_stop_the_run_with_the_reason() {
    let dir = temp_dir("duffing-hb-unresolved");
    let out = dir.join("forced.json");
    let duffing = model("duffing-forced.toml");
    ok(&[
        "continue",
        duffing.to_str().unwrap(),
        "--forced",
        "--method",
        "harmonic-balance",
        "--harmonics",
        "3",
        "--param",
        "Omega",
        "--min",
        "0.85",
        "--max",
        "1.25",
        "--ds-max",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(end_kinds(&out), ["unresolved_harmonics"]);
    let branch = Branch::read(&out).unwrap();
    assert!(branch.points.len() > 5, "{}", branch.points.len());
    let reason = &branch.termination.reason;
    assert!(
        reason.contains("3 harmonics cannot resolve the response"),
        "{reason}"
    );
    assert!(reason.contains("--harmonics"), "{reason}");
}

#[test]
fn bad_harmonic_balance_options_fail_with_one_line() {
    let duffing = model("duffing-forced.toml");
    let duffing = duffing.to_str().unwrap();
    let hb = [
        "continue",
        duffing,
        "--forced",
        "--param",
        "Omega",
        "--method",
        "harmonic-balance",
    ];
    let with = |extra: &[&'static str]| -> Vec<&str> { hb.iter().chain(extra).copied().collect() };
    fails_with(
        &with(&["--harmonics", "0"]),
        "harmonics = 0 must be at least 1",
    );
    fails_with(
        &with(&["--subharmonic", "0"]),
        "subharmonic = 0 must be at least 1",
    );
    fails_with(
        &[
            "continue",
            duffing,
            "--forced",
            "--param",
            "Omega",
            "--harmonics",
            "5",
        ],
        "--harmonics needs --method harmonic-balance",
    );
    for flag in ["--method", "--harmonics", "--transient-periods"] {
        let value = if flag == "--method" {
            "harmonic-balance"
        } else {
            "5"
        };
        fails_with(
            &["continue", "duffing", "--param", "k", flag, value],
            &format!("{flag} is an option of a forced response: it needs --forced"),
        );
    }
}
