//! End-to-end test of `bifurcar reproduce`: the real binary, a temporary output folder and
//! the reduced seed grid.

mod common;

use common::{bifurcar, temp_path};

/// Rounds to `decimals` decimal places.
fn round(v: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    (v * scale).round() / scale
}

#[test]
fn reproduce_writes_figures_branches_and_report_with_the_isola() {
    let dir = temp_path("run");
    let out = bifurcar(&[
        "reproduce",
        "--out-dir",
        dir.to_str().unwrap(),
        "--seeds",
        "reduced",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "reproduce failed: {stderr}");

    for fig in ["fig4_3", "fig4_4", "fig4_5"] {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("{fig}.{ext}"));
            let size = std::fs::metadata(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .len();
            assert!(size > 1000, "{} is only {size} bytes", path.display());
        }
    }

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let figures = summary["figures"].as_array().unwrap();
    assert_eq!(figures.len(), 3);
    // Every curve's branch file exists and is a branch file.
    for fig in figures {
        for run in fig["runs"].as_array().unwrap() {
            let curves = run["curves"].as_array().unwrap();
            assert!(!curves.is_empty(), "no curve in {run}");
            for c in curves {
                let file = dir.join(c["file"].as_str().unwrap());
                let text = std::fs::read_to_string(&file)
                    .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
                assert!(text.contains("bifurcar.branch/1"));
            }
        }
    }

    // Fig. 4.3: the isola with a1 ~ 0.53 and a2 ~ 0.006 is found, closed, and its two limit
    // points round to the printed -58.74 and -58.39.
    let fig43 = &figures[0];
    assert_eq!(fig43["figure"], "fig4_3");
    let curves = fig43["runs"][0]["curves"].as_array().unwrap();
    let isola = curves
        .iter()
        .find(|c| {
            let sps = c["special_points"].as_array().unwrap();
            sps.iter().any(|sp| {
                sp["kind"] == "LP"
                    && (sp["a1"].as_f64().unwrap() - 0.53).abs() < 0.01
                    && sp["a2"].as_f64().unwrap() < 0.01
            })
        })
        .expect("the 1:1 isola (a1 ~ 0.53, a2 ~ 0.006) was not found");
    assert_eq!(isola["closed"], true, "the isola is not reported closed");
    let mut lps: Vec<f64> = isola["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|sp| sp["kind"] == "LP")
        .map(|sp| sp["parameter"].as_f64().unwrap())
        .collect();
    lps.sort_by(f64::total_cmp);
    assert_eq!(lps.len(), 2, "limit points on the isola: {lps:?}");
    assert_eq!(round(lps[0], 2), -58.74, "{lps:?}");
    assert_eq!(round(lps[1], 2), -58.39, "{lps:?}");
    // The small-amplitude branch is open.
    assert!(curves.iter().any(|c| c["closed"] == false));

    equations_of_motion_converge(&dir, figures);

    // Fig. 4.4: the cycles born at the Hopf point of the large-amplitude 1:3 curve start at
    // the Hopf period 2 pi / omega and are followed to the period bound (the family ends in
    // a homoclinic orbit); the time-integration check agrees with the collocation period.
    let cycles =
        continuation::Branch::read(&dir.join("halfcar-1to3-primary-sigma1-curve2-H1-cycles.json"))
            .expect("the cycle branch of the 1:3 Hopf point");
    let hopf_period = cycles.points[0].period.unwrap();
    assert!(
        (hopf_period - std::f64::consts::TAU / 5.0222).abs() < 1e-3,
        "{hopf_period}"
    );
    // The run ends on the period bound, and says why the period grew: the orbit spends
    // most of it near the saddle of the same equilibrium curve.
    let reason = &cycles.termination.reason;
    assert!(
        reason.starts_with("the cycles approach a homoclinic orbit to the saddle")
            && reason.ends_with("then period bound 30 reached"),
        "{reason}"
    );
    // The cycle the time integration converges to is stable, so the cycles up to its
    // period keep their trivial multiplier 1; a cycle whose trivial multiplier is lost is
    // never reported stable.
    let error = |p: &continuation::Point| p.trivial_multiplier_error.unwrap();
    for p in cycles.points.iter().filter(|p| p.period.unwrap() < 3.0) {
        assert!(error(p) < 1e-4 && p.multipliers.len() == 4, "{p:?}");
    }
    for p in &cycles.points {
        assert!(error(p) < 1e-3 || !p.stable, "{p:?}");
    }
    for ext in ["svg", "png"] {
        assert!(dir
            .join(format!("halfcar-1to3-primary-sigma1-cycles.{ext}"))
            .is_file());
    }

    homoclinic_plane_agrees(&dir, figures);

    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let check = report
        .split("(relative difference ")
        .nth(1)
        .and_then(|rest| rest.split(',').next())
        .and_then(|v| v.parse::<f64>().ok())
        .expect("REPORT.md has the time-integration check of a cycle");
    assert!(
        check.abs() < 1e-5,
        "cycle period against integration: {check}"
    );
    for needle in [
        "## Fig. 4.3",
        "## Fig. 4.4",
        "## Fig. 4.5",
        "| curve | label | sigma |",
        "| curve | label | sigma1 |",
        "isola",
        "printed",
        "-58.74",
        "-58.39",
        "Local maxima of a1",
        "### Equations of motion of `halfcar-1to3-primary-sigma1` in sigma1",
        "### The homoclinic orbit of `halfcar-1to3-primary-sigma1` in (sigma1, F)",
        "torus (Neimark-Sacker) point",
        "**How large eps may be.**",
    ] {
        assert!(report.contains(needle), "REPORT.md lacks '{needle}'");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The homoclinic orbit that ends the 1:3 primary cycle family, continued in (sigma1, F),
/// against three other computations that `summary.json` records: the family's own end at
/// F = 1, a second family traced from the Hopf curve at F = 2 (its period-30 end lies where
/// the homoclinic curve passes), and the fold curve of equilibria where the homoclinic
/// curve's saddle becomes a saddle-node; the curve started from the Bogdanov-Takens point
/// passes F = 2 where the curve from the family does; the BT point that both the Hopf and
/// the fold curve locate is the same point; the neutral saddles move by less than 1e-6 when
/// the mesh is halved.
fn homoclinic_plane_agrees(dir: &std::path::Path, figures: &[serde_json::Value]) {
    let run = &figures[1]["runs"][0];
    assert_eq!(run["problem"], "halfcar-1to3-primary");
    let planes = run["planes"].as_array().unwrap();
    assert_eq!(planes.len(), 1, "{planes:?}");
    let plane = &planes[0];
    let diff = |key: &str| plane[key]["difference"].as_f64().unwrap().abs();
    assert!(diff("family_end") < 1e-8, "{plane}");
    assert!(diff("second_family") < 1e-6, "{plane}");
    assert!(diff("saddle_node") < 1e-6, "{plane}");
    // The curve started from the BT point (another truncation interval) passes F = 2 at
    // the same sigma1.
    assert!(diff("two_starts") < 1e-8, "{plane}");
    let curves = plane["curves"].as_array().unwrap();
    let located = |kind: &str, label: &str| -> (f64, f64) {
        let curve = curves.iter().find(|c| c["kind"] == kind).unwrap();
        let p = curve["located"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["label"] == label)
            .unwrap_or_else(|| panic!("no {label} on the {kind} curve: {curve}"));
        (p["first"].as_f64().unwrap(), p["second"].as_f64().unwrap())
    };
    let (hopf, fold) = (located("Hopf", "BT1"), located("fold", "BT1"));
    assert!(
        (hopf.0 - fold.0).abs() < 1e-8 && (hopf.1 - fold.1).abs() < 1e-8,
        "{hopf:?} {fold:?}"
    );
    // Both neutral saddle-foci (near the BT point and near the end) are located on both
    // meshes, within 1e-6 of each other.
    let mesh = plane["mesh_check"].as_array().unwrap();
    assert_eq!(mesh.len(), 2, "{plane}");
    for m in mesh {
        let d = |a: &str, b: &str| (m[a].as_f64().unwrap() - m[b].as_f64().unwrap()).abs();
        assert!(
            d("first", "coarse_first") < 1e-6 && d("second", "coarse_second") < 1e-6,
            "{m}"
        );
    }
    for c in curves {
        let branch = continuation::Branch::read(&dir.join(c["file"].as_str().unwrap())).unwrap();
        assert_eq!(branch.points.len(), c["points"].as_u64().unwrap() as usize);
    }
    let homoclinic = continuation::Branch::read(
        &dir.join("halfcar-1to3-primary-sigma1-curve2-H1-homoclinic-F.json"),
    )
    .unwrap();
    assert_eq!(homoclinic.kind, Some(continuation::BranchKind::Homoclinic));
    for ext in ["svg", "png"] {
        assert!(dir
            .join(format!("halfcar-1to3-primary-sigma1-F-plane.{ext}"))
            .is_file());
    }
}

/// The equations of motion themselves (`halfcar-eom-*`) in `summary.json` and their branch
/// files: every fold of the responses converges to its slow-flow limit point, and the
/// torus point to the Hopf point of fig. 4.4, with order 1 in the parameter and `a1` as
/// eps halves (the slow flows are an independent first-order derivation, checked against
/// golden vectors); the torus point's multiplier angle gives the Hopf frequency; the eps
/// predicted for a 1% difference measures 1% where the responses continue there.
fn equations_of_motion_converge(dir: &std::path::Path, figures: &[serde_json::Value]) {
    let mut points = 0;
    let mut hopf = 0;
    let mut one_percent = 0;
    for run in figures.iter().flat_map(|f| f["runs"].as_array().unwrap()) {
        let eom = &run["equations_of_motion"];
        let problem = eom["problem"].as_str().unwrap();
        assert!(eom["not_started"].as_array().unwrap().is_empty(), "{eom}");
        for r in eom["responses"].as_array().unwrap() {
            let Some(file) = r["file"].as_str() else {
                continue;
            };
            let branch = continuation::Branch::read(&dir.join(file)).unwrap();
            assert_eq!(
                branch.kind,
                Some(continuation::BranchKind::Forced),
                "{file}"
            );
            assert_eq!(branch.problem, problem, "{file}");
        }
        for p in eom["points"].as_array().unwrap() {
            let what = format!("{problem} curve {} {}", p["curve"], p["label"]);
            for name in [run["parameter"].as_str().unwrap(), "a1"] {
                let orders = p["orders"][name].as_array().unwrap();
                assert_eq!(orders.len(), 2, "{what}");
                for o in orders {
                    let o = o
                        .as_f64()
                        .unwrap_or_else(|| panic!("{what}: no order in {name}"));
                    assert!((0.9..=1.15).contains(&o), "{what}: order {o} in {name}");
                }
            }
            if p["kind"] == "H" {
                hopf += 1;
                let slow = p["frequency"].as_f64().unwrap();
                let full = p["full_model"][0]["slow_frequency"].as_f64().unwrap();
                assert!(
                    (full / slow - 1.0).abs() < 0.03,
                    "{what}: {full} against {slow}"
                );
                for o in p["frequency_orders"].as_array().unwrap() {
                    let o = o.as_f64().unwrap();
                    assert!((0.9..=1.15).contains(&o), "{what}: frequency order {o}");
                }
            }
            points += 1;
        }
        if let Some(measured) = eom["one_percent"]["measured"].as_f64() {
            assert!(
                (0.008..=0.0125).contains(&measured),
                "{problem}: {measured}"
            );
            one_percent += 1;
        }
    }
    // The isola's two limit points (fig. 4.3), four points of fig. 4.4 (three limit points
    // and the Hopf point) and the two limit points of fig. 4.5.
    assert_eq!((points, hopf), (8, 1));
    assert_eq!(one_percent, 2, "figs. 4.4 and 4.5 measure their 1% eps");
    let svg = std::fs::read_to_string(dir.join("fig4_4.svg")).unwrap();
    assert!(svg.contains("equations of motion, eps = 5e-4"));
}

#[test]
fn an_out_dir_that_is_a_file_is_a_clear_error() {
    let dir = temp_path("file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("not-a-folder");
    std::fs::write(&file, "x").unwrap();
    let out = bifurcar(&["reproduce", "--out-dir", file.to_str().unwrap()]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--out-dir") && stderr.contains("not a folder"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_chapters_2_and_3_writes_their_figures_checks_and_claims() {
    let dir = temp_path("chapters23");
    let out = bifurcar(&[
        "reproduce",
        "--out-dir",
        dir.to_str().unwrap(),
        "--quick",
        "--chapter",
        "2",
        "--chapter",
        "3",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "reproduce failed: {stderr}");
    for fig in [
        "fig2_2",
        "fig2_3",
        "fig2_4",
        "fig3_2",
        "fig3_3",
        "fig3_4",
        "fig3_5",
        "neglected-fig3_2",
        "neglected-fig3_5",
    ] {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("{fig}.{ext}"));
            assert!(path.is_file(), "{} missing", path.display());
        }
    }
    // Chapter 4 was not asked for.
    assert!(!dir.join("fig4_3.svg").exists());
    assert!(!dir.join("summary.json").exists());
    // The Monte Carlo estimate is marked on fig. 2.3 with its value as a tooltip.
    let svg = std::fs::read_to_string(dir.join("fig2_3.svg")).unwrap();
    assert!(svg.contains("<title>MC 1 A: vehicle speed V [m/s] = 20, rms sprung acceleration"));
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for needle in [
        "# Chapter 2",
        "## Fig. 2.2",
        "![fig2_2](fig2_2.svg)",
        "## Figs. 2.3-2.4",
        "| fig. 2.4(b) | control force | *rises* with current | 0 -> 0.5 A: 36, 0.5 -> 1 A: 36, 1 -> 1.5 A: 36 (holds) |",
        "# Chapter 3",
        "### Delay neglected (the thesis)",
        "Monte Carlo check of the equivalent linearisation (half car, exact delay)",
    ] {
        assert!(report.contains(needle), "REPORT.md lacks '{needle}'");
    }
    // Every quick Monte Carlo row agrees with the covariance within 4 standard errors.
    let zs: Vec<f64> = report
        .lines()
        .filter(|l| l.starts_with("| quarter |") || l.starts_with("| half |"))
        .map(|l| l.split('|').nth(10).unwrap().trim().parse::<f64>().unwrap())
        .collect();
    assert_eq!(zs.len(), 4 + 8, "{zs:?}");
    assert!(zs.iter().all(|z| z.abs() < 4.0), "{zs:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_chapter_4_draws_the_passive_damper() {
    let dir = temp_path("chapter4");
    let out = bifurcar(&[
        "reproduce",
        "--out-dir",
        dir.to_str().unwrap(),
        "--quick",
        "--chapter",
        "4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!dir.join("fig2_2.svg").exists());
    let svg = std::fs::read_to_string(dir.join("fig4_2.svg")).unwrap();
    assert!(
        svg.contains("<title>stiffness 0: displacement x [mm] = 24.49"),
        "no tooltip"
    );
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let at_42 = report.find("## Fig. 4.2").expect("fig. 4.2 section");
    assert!(at_42 < report.find("## Fig. 4.3").unwrap());
    assert!(report.contains("Zero stiffness at |x| = 24.495 mm"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unknown_chapter_is_a_clear_error() {
    let out = bifurcar(&["reproduce", "--chapter", "5", "--out-dir", "/nonexistent/x"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--chapter") && stderr.contains("5"),
        "{stderr}"
    );
}
