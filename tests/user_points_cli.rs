//! Output points and stops that a user asks for, through the binary: `--at` (UZ points at
//! parameter values), `[events]` of a model file (UZ points at their zeros) and
//! `--stop-at`. The Duffing slow flow's equilibria obey the frequency response
//! `k^2/4 = a^2 (mu^2 + (sigma - 3 alpha a^2 / 8)^2)` in closed form, the oracle here.

mod common;

use continuation::{Branch, SpecialKind, UserFunction};

use common::{bifurcar, ok, read_branch, stderr, temp_dir};

/// Parameters of the `duffing` problem: mu, alpha, k.
const MU: f64 = 0.1;
const ALPHA: f64 = 1.0;
const K: f64 = 0.3;

/// The frequency response's residual at amplitude `a` and detuning `sigma`.
fn response_residual(a: f64, sigma: f64) -> f64 {
    a * a * (MU * MU + (sigma - 3.0 * ALPHA * a * a / 8.0).powi(2)) - K * K / 4.0
}

fn uz_points(branch: &Branch) -> Vec<&continuation::SpecialPoint> {
    branch.special_points_of(SpecialKind::UZ).collect()
}

#[test]
fn output_values_are_located_exactly_on_the_frequency_response() {
    let dir = temp_dir("at-duffing");
    let out = dir.join("d.json");
    let summary = ok(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--at",
        "sigma=-0.5,0.5",
        "--at",
        "sigma=2:2.5:2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let branch = read_branch(&out);
    let uz = uz_points(&branch);
    // sigma = 0.5 lies between the folds (0.364, 0.847): three equilibria there.
    let expected = [(-0.5, 1), (0.5, 3), (2.0, 1), (2.5, 1)];
    for (value, count) in expected {
        let here: Vec<_> = uz.iter().filter(|s| s.parameter == value).collect();
        assert_eq!(here.len(), count, "sigma = {value}: {uz:?}");
        for s in here {
            let a = s.x[0].hypot(s.x[1]);
            assert!(response_residual(a, value).abs() < 1e-12, "{s:?}");
            assert_eq!(
                s.user,
                Some(UserFunction::ParameterValue {
                    parameter: "sigma".into(),
                    value
                })
            );
        }
    }
    assert_eq!(uz.len(), 6);
    // The three at sigma = 0.5 have different amplitudes (three branches, not one thrice).
    let mut amplitudes: Vec<f64> = uz
        .iter()
        .filter(|s| s.parameter == 0.5)
        .map(|s| s.x[0].hypot(s.x[1]))
        .collect();
    amplitudes.sort_by(f64::total_cmp);
    assert!(
        amplitudes.windows(2).all(|w| w[1] - w[0] > 0.1),
        "{amplitudes:?}"
    );
    assert!(summary.contains("[sigma = 0.5]"), "{summary}");
    assert_eq!(read_json_settings(&out)["at"][0]["parameter"], "sigma");
}

fn read_json_settings(path: &std::path::Path) -> serde_json::Value {
    common::read_json(path)["settings"].clone()
}

#[test]
fn an_output_value_of_a_fixed_parameter_is_refused() {
    let out = bifurcar(&["continue", "duffing", "--param", "sigma", "--at", "k=0.2"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("'k' is fixed") && err.contains("continues sigma"),
        "{err}"
    );
    let out = bifurcar(&["continue", "duffing", "--param", "sigma", "--at", "sigma=x"]);
    assert!(stderr(&out).contains("'x' in 'sigma=x' is not a number"));
}

#[test]
fn events_of_a_model_file_are_located_where_they_vanish() {
    let dir = temp_dir("events-duffing");
    let model = common::model("duffing-events.toml");
    let out = dir.join("d.json");
    ok(&[
        "continue",
        model.to_str().unwrap(),
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let branch = read_branch(&out);
    let uz = uz_points(&branch);
    // a = 1 where sigma = 3 alpha / 8 -+ sqrt(k^2/4 - mu^2).
    let root = (K * K / 4.0 - MU * MU).sqrt();
    let expected = [3.0 * ALPHA / 8.0 - root, 3.0 * ALPHA / 8.0 + root];
    assert_eq!(uz.len(), 2, "{uz:?}");
    for (s, sigma) in uz.iter().zip(expected) {
        assert!((s.parameter - sigma).abs() < 1e-10, "{s:?} vs {sigma}");
        assert!((s.x[0].hypot(s.x[1]) - 1.0).abs() < 1e-10);
        assert_eq!(
            s.user,
            Some(UserFunction::Event {
                name: "amplitude_one".into()
            })
        );
    }
    // A name already used is refused with its line.
    let clash = dir.join("clash.toml");
    let text = std::fs::read_to_string(&model)
        .unwrap()
        .replace("amplitude_one =", "a =");
    std::fs::write(&clash, text).unwrap();
    let out = bifurcar(&["continue", clash.to_str().unwrap(), "--param", "sigma"]);
    let err = stderr(&out);
    assert!(
        err.contains("clash.toml: line") && err.contains("'a'"),
        "{err}"
    );
}

#[test]
fn a_run_stops_at_the_special_point_asked_for() {
    let dir = temp_dir("stop-at");
    let full = dir.join("full.json");
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "continue",
            "duffing",
            "--param",
            "sigma",
            "--min",
            "-1",
            "--max",
            "3",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        ok(&args);
        read_branch(out)
    };
    let whole = run(&full, &[]);
    let lp: Vec<f64> = whole
        .special_points_of(SpecialKind::LP)
        .map(|s| s.parameter)
        .collect();
    assert_eq!(lp.len(), 2);

    let second = run(&dir.join("lp2.json"), &["--stop-at", "LP2"]);
    let last = second.points.last().unwrap();
    assert!((last.parameter - lp[1]).abs() < 1e-8, "{last:?} vs {lp:?}");
    assert_eq!(second.special_points_of(SpecialKind::LP).count(), 2);
    assert!(second.points.len() < whole.points.len());
    assert!(second.termination.reason.contains("LP2"));

    let first = run(&dir.join("lp.json"), &["--stop-at", "LP"]);
    let last = first.points.last().unwrap();
    assert!((last.parameter - lp[0]).abs() < 1e-8, "{last:?} vs {lp:?}");
    assert_eq!(first.special_points_of(SpecialKind::LP).count(), 1);

    // Whichever comes first: the output value before the first fold.
    let uz = run(
        &dir.join("uz.json"),
        &["--at", "sigma=0", "--stop-at", "UZ", "--stop-at", "LP"],
    );
    assert_eq!(uz.points.last().unwrap().parameter, 0.0);
    assert_eq!(uz.special_points.len(), 1);

    let out = bifurcar(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--stop-at",
        "LP0",
    ]);
    assert!(
        stderr(&out).contains("must be 1 or more"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn output_values_work_on_cycles_and_on_fold_curves() {
    let dir = temp_dir("at-kinds");
    let eq = dir.join("bru.json");
    ok(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--set",
        "A=2",
        "--start",
        "x=2",
        "--start",
        "y=1.5",
        "--max",
        "8",
        "--out",
        eq.to_str().unwrap(),
    ]);
    let cycles = dir.join("cycles.json");
    ok(&[
        "continue",
        eq.to_str().unwrap(),
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--max",
        "5.6",
        "--at",
        "B=5.5",
        "--out",
        cycles.to_str().unwrap(),
    ]);
    let branch = read_branch(&cycles);
    let uz = uz_points(&branch);
    assert_eq!(uz.len(), 1, "{uz:?}");
    assert_eq!(uz[0].parameter, 5.5);
    assert!(uz[0].period.is_some() && uz[0].profile.is_some());

    let cusp = dir.join("cusp.json");
    ok(&[
        "continue",
        "cusp",
        "--param",
        "mu",
        "--direction",
        "both",
        "--min",
        "-2",
        "--max",
        "2",
        "--out",
        cusp.to_str().unwrap(),
    ]);
    let folds = dir.join("folds.json");
    ok(&[
        "continue",
        cusp.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "mu",
        "--param2",
        "lambda",
        "--min2",
        "-1",
        "--max2",
        "2",
        "--direction",
        "both",
        "--at",
        "lambda=0.5",
        "--out",
        folds.to_str().unwrap(),
    ]);
    let branch = read_branch(&folds);
    let uz = uz_points(&branch);
    // The fold curve through the cusp point passes lambda = 0.5 on either side of it.
    assert_eq!(uz.len(), 2, "{uz:?}");
    for s in uz {
        let both = s.parameters.as_ref().unwrap();
        assert_eq!(both.get("lambda"), Some(0.5), "{s:?}");
        // A fold of x' = mu + lambda x - x^3: f = 0 and f_x = lambda - 3 x^2 = 0.
        let (x, mu) = (s.x[0], both.get("mu").unwrap());
        assert!((mu + 0.5 * x - x.powi(3)).abs() < 1e-9, "{s:?}");
        assert!((0.5 - 3.0 * x * x).abs() < 1e-9, "{s:?}");
    }
}
