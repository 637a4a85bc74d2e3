//! End-to-end: `bifurcar simulate --slow-flow` integrates a problem's own equations and
//! measures the period, checked on the Stuart-Landau oscillator whose limit cycle is known
//! in closed form (radius sqrt(-mu/s), period 2 pi / (omega + b r^2)).

mod common;

use common::{bifurcar, bin, model, read_json, run as output_of, stderr, temp_path};

/// Runs `simulate --slow-flow` on the Stuart-Landau model; `name` keeps the output files
/// of tests running in parallel apart.
fn run(name: &str, args: &[&str]) -> serde_json::Value {
    let out = temp_path(&format!("{name}.json"));
    let result = output_of(
        bin()
            .arg("simulate")
            .arg(model("stuart-landau.toml"))
            .arg("--slow-flow")
            .args(args)
            .arg("--out")
            .arg(&out),
    );
    assert!(result.status.success(), "{}", stderr(&result));
    let value = read_json(&out);
    std::fs::remove_file(&out).unwrap();
    value
}

#[test]
fn a_start_off_the_cycle_converges_to_the_analytic_cycle_and_period() {
    // mu = 0.25, omega = 1, s = -1, b = 0.5: r = 0.5, period = 2 pi / 1.125.
    let v = run(
        "cycle",
        &["--start", "x=0.05", "--time", "120", "--samples", "3000"],
    );
    let r = 0.5;
    let period = std::f64::consts::TAU / (1.0 + 0.5 * r * r);
    let measured = v["period"].as_f64().unwrap();
    assert!(
        (measured - period).abs() < 1e-7 * period,
        "{measured} vs {period}"
    );
    for var in ["x", "y"] {
        let (lo, hi) = (
            v["ranges"][var]["min"].as_f64().unwrap(),
            v["ranges"][var]["max"].as_f64().unwrap(),
        );
        assert!(
            (hi - r).abs() < 1e-5 && (lo + r).abs() < 1e-5,
            "{var}: [{lo}, {hi}]"
        );
    }
    assert_eq!(v["schema"], "bifurcar.flow/1");
}

#[test]
fn below_the_hopf_point_the_orbit_settles_on_the_equilibrium() {
    // mu = -0.2: |z| decays like exp(-0.2 t), below 1e-16 after t = 150.
    let v = run(
        "decay",
        &["--set", "mu=-0.2", "--start", "x=0.3", "--time", "200"],
    );
    assert!(v["period"].is_null(), "{}", v["period"]);
    let x = &v["ranges"]["x"];
    assert!(x["max"].as_f64().unwrap().abs() < 1e-10, "{x}"); // atol 1e-12
}

#[test]
fn bad_options_name_the_option() {
    let result = bifurcar(&["simulate", "brusselator", "--slow-flow", "--time", "-1"]);
    assert!(!result.status.success());
    let err = stderr(&result);
    assert!(err.contains("--time -1"), "{err}");
}
