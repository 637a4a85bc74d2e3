//! End-to-end tests of `bifurcar simulate` and `bifurcar sweep` with the real binary.

mod common;

use common::{bifurcar, read_json, temp_path};

#[test]
fn simulate_writes_time_series_and_amplitudes() {
    let out = temp_path("sim.json");
    let o = bifurcar(&[
        "simulate",
        "halfcar-1to3-primary",
        "--set",
        "eps=0.002",
        "--set",
        "sigma1=-25",
        "--periods",
        "40",
        "--record",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    assert_eq!(v["schema"], "bifurcar.simulation/1");
    assert_eq!(v["problem"], "halfcar-1to3-primary");
    assert_eq!(v["parameters"]["sigma1"], -25.0);
    assert_eq!(v["parameters"]["eps"], 0.002);
    let t = v["time_series"]["t"].as_array().unwrap();
    assert_eq!(t.len(), 2 * 64);
    assert_eq!(v["time_series"]["z1"].as_array().unwrap().len(), t.len());
    // After 40 periods from rest (~ 1 slow time unit) the front amplitude is on its way to
    // the slow-flow value a1 = 0.0214 (lower branch at sigma1 = -25) but not yet there.
    let a1 = v["amplitudes"]["a1"].as_f64().unwrap();
    assert!(a1 > 0.005 && a1 < 0.03, "a1 = {a1}");
    let w = v["forcing_frequency"].as_f64().unwrap();
    assert!((w - (1.0 - 0.002 * 25.0)).abs() < 1e-12);
    let _ = std::fs::remove_file(out);
}

#[test]
fn sweep_up_and_down_writes_every_step() {
    let out = temp_path("sweep.json");
    let o = bifurcar(&[
        "sweep",
        "halfcar-1to1",
        "--param",
        "sigma",
        "--min",
        "-30",
        "--max",
        "-20",
        "--steps",
        "3",
        "--periods",
        "20",
        "--set",
        "eps=0.002",
        "--set",
        "F=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out);
    assert_eq!(v["schema"], "bifurcar.sweep/1");
    assert_eq!(v["swept_parameter"], "sigma");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 6);
    let values: Vec<f64> = points
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    assert_eq!(values, [-30.0, -25.0, -20.0, -20.0, -25.0, -30.0]);
    assert_eq!(points[0]["direction"], "up");
    assert_eq!(points[5]["direction"], "down");
    assert!(points.iter().all(|p| p["a1"].as_f64().unwrap() > 0.0));
    let _ = std::fs::remove_file(out);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let cases: [(&[&str], &str); 7] = [
        (&["simulate", "no-such-problem"], "unknown problem"),
        (&["simulate", "duffing"], "no equations of motion"),
        (
            &["simulate", "halfcar-1to1", "--set", "nope=1"],
            "no parameter 'nope'",
        ),
        (
            &["simulate", "halfcar-1to1", "--set", "M=-5"],
            "parameter M = -5",
        ),
        (&["simulate", "halfcar-1to1", "--set", "F=NaN"], "finite"),
        (&["simulate", "halfcar-1to1", "--periods", "-3"], "-3"),
        (
            &[
                "sweep",
                "halfcar-1to1",
                "--param",
                "sigma",
                "--min",
                "1",
                "--max",
                "0",
            ],
            "min < max",
        ),
    ];
    for (args, needle) in cases {
        let o = bifurcar(args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    let o = bifurcar(&[
        "sweep",
        "halfcar-1to1",
        "--param",
        "zeta",
        "--min",
        "0",
        "--max",
        "1",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no parameter 'zeta'"));
}
