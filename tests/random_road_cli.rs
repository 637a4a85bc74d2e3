//! End-to-end tests of `bifurcar random-road` and `bifurcar random-road-mc` (real binary).

mod common;

use common::{bin, run, temp_dir, text};

#[test]
fn quarter_sweep_writes_schema_json_and_figures() {
    let d = temp_dir("quarter");
    let out = d.join("q.json");
    let plots = d.join("plots");
    let o = run(bin()
        .args(["random-road", "quarter", "--speeds", "10:30:10", "--out"])
        .arg(&out)
        .arg("--plots")
        .arg(&plots));
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).expect("well-formed JSON");
    assert_eq!(j["schema"], "bifurcar.random-road/1");
    assert_eq!(j["model"], "quarter");
    assert_eq!(j["delay"], "exact");
    assert_eq!(j["parameters"]["vehicle"]["sprung_mass"], 240.0);
    let res = j["results"].as_array().unwrap();
    assert_eq!(res.len(), 4 * 3);
    for r in res {
        for k in [
            "sprung_acceleration",
            "suspension_stroke",
            "road_holding",
            "control_force",
        ] {
            let v = r["rms"][k].as_f64().unwrap();
            assert!(v.is_finite() && v > 0.0, "{k}: {v}");
        }
        assert!(r["iterations"].as_u64().is_some());
        assert!(r["residual"].as_f64().unwrap() <= 1e-10);
        assert!(r["current"].as_f64().is_some() && r["speed"].as_f64().is_some());
    }
    for f in ["fig2_3", "fig2_4"] {
        for ext in ["svg", "png"] {
            let p = plots.join(format!("random-road-quarter-{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{p:?}"
            );
        }
    }
}

#[test]
fn half_sweep_to_stdout_with_both_delay_treatments() {
    let mut values = Vec::new();
    for delay in ["exact", "neglected"] {
        let o = run(bin().args([
            "random-road",
            "half",
            "--current",
            "0.5",
            "--current",
            "1.5",
            "--speeds",
            "20",
            "--delay",
            delay,
        ]));
        assert!(o.status.success(), "{}", text(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
        assert_eq!(j["schema"], "bifurcar.random-road/1");
        assert_eq!(j["model"], "half");
        assert_eq!(j["delay"], delay);
        let res = j["results"].as_array().unwrap();
        assert_eq!(res.len(), 2);
        assert_eq!(res[0]["rms"].as_object().unwrap().len(), 8);
        values.push(res[0]["rms"]["pitch_acceleration"].as_f64().unwrap());
    }
    // The delay matters for pitch: the two treatments must differ.
    assert!(
        (values[0] - values[1]).abs() > 0.05 * values[1],
        "{values:?}"
    );
    // --no-delay is --delay neglected.
    let o = run(bin().args([
        "random-road",
        "half",
        "--current",
        "0.5",
        "--speeds",
        "20",
        "--no-delay",
    ]));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["delay"], "neglected");
}

#[test]
fn bad_params_file_error_names_file_and_key() {
    let d = temp_dir("bad");
    let bad = d.join("bad.toml");
    std::fs::write(
        &bad,
        "[quarter]\nsprung_mass = 240.0\ntyre_stifness = 1.0\n",
    )
    .unwrap();
    let o = run(bin().args(["random-road", "quarter", "--params"]).arg(&bad));
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains("bad.toml") && e.contains("quarter.tyre_stifness"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");

    std::fs::write(&bad, "[[damper]]\ncurrent = 1.0\nc1 = -5\n").unwrap();
    let o = run(bin().args(["random-road", "quarter", "--params"]).arg(&bad));
    let e = text(&o.stderr);
    assert!(!o.status.success());
    assert!(
        e.contains("bad.toml") && e.contains("damper[0].c1") && e.contains("-5"),
        "{e}"
    );

    // A good override file changes the result.
    let good = d.join("good.toml");
    std::fs::write(&good, "[road]\nvariance = 1.2e-3\n").unwrap();
    let get = |extra: &[&str]| -> f64 {
        let o = run(bin()
            .args(["random-road", "quarter", "--current", "1", "--speeds", "20"])
            .args(extra));
        assert!(o.status.success(), "{}", text(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        j["results"][0]["rms"]["suspension_stroke"]
            .as_f64()
            .unwrap()
    };
    let base = get(&[]);
    let rough = get(&["--params", good.to_str().unwrap()]);
    assert!(rough > 1.5 * base, "{base} {rough}");
}

#[test]
fn bad_arguments_fail_cleanly() {
    for args in [
        vec!["random-road", "quarter", "--current", "0.7"],
        vec!["random-road", "quarter", "--speeds", "5:1"],
        vec!["random-road", "quarter", "--speeds", "-5"],
        vec!["random-road", "quarter", "--delay", "neglected"],
        vec![
            "random-road-mc",
            "quarter",
            "--current",
            "1",
            "--speed",
            "20",
            "--paths",
            "1",
        ],
    ] {
        let o = run(bin().args(&args));
        assert!(!o.status.success(), "{args:?}");
        let e = text(&o.stderr);
        assert!(
            e.starts_with("error: ") && !e.contains("panicked"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn monte_carlo_command_reports_comparison() {
    let d = temp_dir("mc");
    let out = d.join("mc.json");
    let o = run(bin()
        .args([
            "random-road-mc",
            "quarter",
            "--current",
            "1.0",
            "--speed",
            "20",
            "--paths",
            "4",
            "--seed",
            "3",
            "--burn-in",
            "1",
            "--duration",
            "2",
            "--dt",
            "4e-5",
            "--out",
        ])
        .arg(&out));
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s = text(&o.stdout);
    assert!(
        s.contains("sprung_acceleration") && s.contains("std err"),
        "{s}"
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(j["schema"], "bifurcar.random-road-mc/1");
    let rows = j["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        let (c, m, se) = (
            r["covariance"].as_f64().unwrap(),
            r["monte_carlo"].as_f64().unwrap(),
            r["std_error"].as_f64().unwrap(),
        );
        assert!(se > 0.0);
        // Four short paths: a loose bound, the library test is the precise one.
        assert!((c - m).abs() < 0.25 * c, "{r}");
    }
}
