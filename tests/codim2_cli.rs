//! End-to-end tests of `bifurcar continue BRANCH.json --from LP1|H1 --param2`: fold and
//! Hopf curves in two parameters from the real binary, checked against closed-form
//! curves and codim-2 points, and drawn by `bifurcar plot` with a parameter on each axis.

mod common;

use common::{bifurcar, ok, temp_dir};
use continuation::{Branch, SpecialKind};

fn param(branch: &Branch, point: &continuation::Point, name: &str) -> f64 {
    point.parameters.as_ref().unwrap().get(name).unwrap();
    branch.quantity(point, name).unwrap()
}

#[test]
fn duffing_fold_curve_meets_at_the_analytic_cusp_and_plots() {
    // Slow flow with r^2 = p^2 + q^2 = u: equilibria satisfy
    // G(u) = u (mu^2 + nu^2) - k^2/4 = 0 with nu = sigma - beta u, beta = 3 alpha / 8.
    // Folds: G_u = mu^2 + nu^2 - 2 beta u nu = 0. Cusp: also G_uu = -4 beta nu + 2 beta^2 u
    // = 0, so nu = beta u / 2; then G_u = mu^2 - 3 beta^2 u^2 / 4 = 0 gives
    // u = 2 mu / (sqrt 3 beta), nu = mu / sqrt 3, sigma = nu + beta u = sqrt 3 mu and
    // k^2 = 4 u (mu^2 + nu^2) = 256 mu^3 / (9 sqrt 3 alpha).
    let d = temp_dir("duffing");
    let one = d.join("duffing-sigma.json");
    let two = d.join("fold.json");
    let svg = d.join("fold.svg");
    ok(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--out",
        one.to_str().unwrap(),
    ]);
    let summary = ok(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "sigma",
        "--param2",
        "k",
        "--min2",
        "0.05",
        "--max2",
        "0.5",
        "--direction",
        "both",
        "--out",
        two.to_str().unwrap(),
    ]);
    assert!(
        summary.contains("CP1") && summary.contains("k=0.128"),
        "{summary}"
    );
    let branch = Branch::read(&two).unwrap();
    assert_eq!(branch.continuation_parameter, "sigma");
    assert_eq!(
        branch.continuation_parameters.as_deref(),
        Some(&["sigma".to_string(), "k".to_string()][..])
    );
    let (mu, alpha) = (0.1, 1.0);
    let beta = 3.0 * alpha / 8.0;
    let mut err: f64 = 0.0;
    for pt in &branch.points {
        let (sigma, k) = (param(&branch, pt, "sigma"), param(&branch, pt, "k"));
        assert_eq!(pt.parameter, sigma);
        let u = pt.x[0] * pt.x[0] + pt.x[1] * pt.x[1];
        let nu = sigma - beta * u;
        err = err
            .max((u * (mu * mu + nu * nu) - k * k / 4.0).abs())
            .max((mu * mu + nu * nu - 2.0 * beta * u * nu).abs());
        assert_eq!(pt.eigenvalues.len(), 2);
        // trace f_x = -2 mu: the non-critical eigenvalue is -2 mu < 0 all along.
        assert!(pt.stable && pt.unstable == 0, "{pt:?}");
        assert!((pt.eigenvalues[1][0] + 2.0 * mu).abs() < 1e-8, "{pt:?}");
    }
    assert!(err < 1e-8, "fold curve residual {err}");
    // Both ends at k = 0.5, one on each side of the cusp.
    assert!(branch
        .termination
        .reason
        .contains("second parameter bound reached (0.5)"));
    let cps: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::CP)
        .collect();
    assert_eq!(cps.len(), 1, "{:?}", branch.special_points);
    let cp = cps[0];
    let sigma_c = 3f64.sqrt() * mu;
    let k_c = (256.0 * mu.powi(3) / (9.0 * 3f64.sqrt() * alpha)).sqrt();
    let u_c = 2.0 * mu / (3f64.sqrt() * beta);
    let cp_p = cp.parameters.as_ref().unwrap();
    assert!(
        (cp_p.get("sigma").unwrap() - sigma_c).abs() < 1e-10,
        "{cp:?}"
    );
    assert!((cp_p.get("k").unwrap() - k_c).abs() < 1e-10, "{cp:?}");
    assert!((cp.x[0].powi(2) + cp.x[1].powi(2) - u_c).abs() < 1e-10);
    assert!(cp.normal_form.get("c").is_some() && cp.residual < 1e-10);

    ok(&[
        "plot",
        two.to_str().unwrap(),
        "--x",
        "sigma",
        "--y",
        "k",
        "--out",
        svg.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.contains("CP1"),
        "{}",
        &text[..200.min(text.len())]
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn cusp_fold_curve_and_coefficient() {
    // x' = mu + lambda x - x^3: folds where lambda = 3 x^2, mu = -2 x^3, i.e.
    // mu = +-2 (lambda/3)^(3/2); cusp at the origin with c = f_xxx/6 = -1.
    let d = temp_dir("cusp");
    let one = d.join("cusp-mu.json");
    let two = d.join("fold.json");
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
        one.to_str().unwrap(),
    ]);
    ok(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "LP2",
        "--param",
        "mu",
        "--param2",
        "lambda",
        "--max2",
        "2",
        "--direction",
        "both",
        "--out",
        two.to_str().unwrap(),
    ]);
    let branch = Branch::read(&two).unwrap();
    let mut err: f64 = 0.0;
    for pt in &branch.points {
        let (mu, lambda) = (param(&branch, pt, "mu"), param(&branch, pt, "lambda"));
        err = err
            .max((mu.abs() - 2.0 * (lambda.max(0.0) / 3.0).powf(1.5)).abs())
            .max((lambda - 3.0 * pt.x[0] * pt.x[0]).abs());
    }
    assert!(err < 1e-8, "fold curve error {err}");
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::CP]);
    let cp = &branch.special_points[0];
    let p = cp.parameters.as_ref().unwrap();
    assert!(p.get("mu").unwrap().abs() < 1e-10 && p.get("lambda").unwrap().abs() < 1e-10);
    assert!(
        (cp.normal_form.get("c").unwrap() + 1.0).abs() < 1e-8,
        "{cp:?}"
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn brusselator_hopf_curve_is_b_equals_one_plus_a_squared() {
    // Equilibrium (A, B/A); f_x = [[B - 1, A^2], [-B, -A^2]]: trace B - 1 - A^2 vanishes on
    // the Hopf curve B = 1 + A^2, where det = A^2 = omega^2.
    let d = temp_dir("brusselator");
    let one = d.join("b.json");
    let two = d.join("hopf.json");
    let svg = d.join("hopf.svg");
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
        one.to_str().unwrap(),
    ]);
    ok(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "H1",
        "--param",
        "B",
        "--param2",
        "A",
        "--min2",
        "0.5",
        "--max2",
        "3",
        "--direction",
        "both",
        "--out",
        two.to_str().unwrap(),
    ]);
    let branch = Branch::read(&two).unwrap();
    assert!(branch.points.len() > 10);
    let mut err: f64 = 0.0;
    for pt in &branch.points {
        let (a, b) = (param(&branch, pt, "A"), param(&branch, pt, "B"));
        err = err
            .max((b - 1.0 - a * a).abs())
            .max((pt.x[0] - a).abs())
            .max((pt.x[1] - b / a).abs());
        // The critical pair +-i A.
        err = err
            .max(pt.eigenvalues[0][0].abs())
            .max((pt.eigenvalues[0][1].abs() - a).abs());
    }
    assert!(err < 1e-8, "Hopf curve error {err}");
    assert!(
        branch.special_points.is_empty(),
        "{:?}",
        branch.special_points
    );
    ok(&[
        "plot",
        two.to_str().unwrap(),
        "--x",
        "A",
        "--y",
        "B",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&svg).unwrap().len() > 1000);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bogdanov_takens_sample_from_both_curves() {
    // x' = y, y' = beta1 + beta2 x + x^2 + s x y, s = -1: fold curve beta1 = beta2^2/4,
    // Hopf curve beta1 = 0 (beta2 < 0); BT at the origin with a = 1, b = s = -1.
    let d = temp_dir("bt");
    let eq = d.join("eq.json");
    let fold = d.join("fold.json");
    // Equilibria x^2 + x + beta1 = 0 from beta1 = 0, x = -1: a fold at beta1 = 1/4.
    ok(&[
        "continue",
        "bogdanov-takens",
        "--param",
        "beta1",
        "--set",
        "beta1=0",
        "--start",
        "x=-1",
        "--max",
        "1",
        "--out",
        eq.to_str().unwrap(),
    ]);
    ok(&[
        "continue",
        eq.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "beta1",
        "--param2",
        "beta2",
        "--min2",
        "-1",
        "--max2",
        "1",
        "--direction",
        "both",
        "--out",
        fold.to_str().unwrap(),
    ]);
    let branch = Branch::read(&fold).unwrap();
    let mut err: f64 = 0.0;
    for pt in &branch.points {
        let (b1, b2) = (param(&branch, pt, "beta1"), param(&branch, pt, "beta2"));
        err = err
            .max((b1 - b2 * b2 / 4.0).abs())
            .max((pt.x[0] + b2 / 2.0).abs());
    }
    assert!(err < 1e-8, "fold curve error {err}");
    let bt: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::BT)
        .collect();
    assert_eq!(bt.len(), 1, "{:?}", branch.special_points);
    let p = bt[0].parameters.as_ref().unwrap();
    assert!(p.get("beta1").unwrap().abs() < 1e-10 && p.get("beta2").unwrap().abs() < 1e-9);
    assert!((bt[0].normal_form.get("a").unwrap() - 1.0).abs() < 1e-8);
    assert!((bt[0].normal_form.get("b").unwrap() + 1.0).abs() < 1e-8);

    // Equilibria x^2 - x + beta1 = 0 at beta2 = -1: the root through x = 0 has a Hopf
    // point at beta1 = 0 (trace s x = 0, det 1). Its Hopf curve reaches BT at beta2 = 0.
    let eq = d.join("eq-h.json");
    let hopf = d.join("hopf.json");
    ok(&[
        "continue",
        "bogdanov-takens",
        "--param",
        "beta1",
        "--set",
        "beta1=-0.5",
        "--set",
        "beta2=-1",
        "--start",
        "x=-0.366",
        "--max",
        "0.2",
        "--out",
        eq.to_str().unwrap(),
    ]);
    ok(&[
        "continue",
        eq.to_str().unwrap(),
        "--from",
        "H1",
        "--param",
        "beta2",
        "--param2",
        "beta1",
        "--min",
        "-1.5",
        "--max",
        "0.5",
        "--out",
        hopf.to_str().unwrap(),
    ]);
    let branch = Branch::read(&hopf).unwrap();
    assert!(
        branch
            .termination
            .reason
            .contains("first parameter bound reached (0.5)"),
        "{}",
        branch.termination.reason
    );
    for pt in &branch.points {
        assert!(param(&branch, pt, "beta1").abs() < 1e-9 && pt.x[0].abs() < 1e-9);
    }
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::BT]);
    let bt = &branch.special_points[0];
    assert!(bt.parameters.as_ref().unwrap().get("beta2").unwrap().abs() < 1e-9);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bad_second_parameter_and_wrong_start_are_named() {
    let d = temp_dir("errors");
    let one = d.join("cusp-mu.json");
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
        one.to_str().unwrap(),
    ]);
    let out = bifurcar(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "mu",
        "--param2",
        "nope",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("no parameter 'nope'") && err.contains("lambda"),
        "{err}"
    );
    let out = bifurcar(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "mu",
        "--param2",
        "mu",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("must differ"),
        "{err}"
    );
    let out = bifurcar(&[
        "continue",
        one.to_str().unwrap(),
        "--from",
        "LP1",
        "--param",
        "mu",
        "--param2",
        "lambda",
        "--min2",
        "3",
        "--max2",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("bounds [3, 1]"),
        "{err}"
    );
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn bautin_generalised_hopf_with_l2() {
    // z' = (beta1 + i) z + beta2 z|z|^2 + s z|z|^4, s = -1: Hopf at beta1 = 0 with
    // l1 = 2 beta2 (normalisation <q, q> = 1); GH at beta2 = 0 with l2 = 4 s = -4.
    let d = temp_dir("bautin");
    let one = d.join("b1.json");
    let two = d.join("hopf.json");
    ok(&[
        "continue",
        "bautin",
        "--param",
        "beta1",
        "--max",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]);
    let summary = ok(&[
        "continue",
        one.to_str().unwrap(),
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
        "--out",
        two.to_str().unwrap(),
    ]);
    assert!(summary.contains("GH1"), "{summary}");
    let branch = Branch::read(&two).unwrap();
    for pt in &branch.points {
        assert!(param(&branch, pt, "beta1").abs() < 1e-10);
    }
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::GH]);
    let gh = &branch.special_points[0];
    assert!(
        gh.parameters.as_ref().unwrap().get("beta2").unwrap().abs() < 1e-10,
        "{gh:?}"
    );
    assert!(
        (gh.normal_form.get("l2").unwrap() + 4.0).abs() < 1e-9,
        "{gh:?}"
    );
    assert!((gh.frequency.unwrap() - 1.0).abs() < 1e-12);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn fold_hopf_zero_hopf_from_both_curves() {
    // Equilibria y = z = 0, x^2 = -beta1, eigenvalues 2x and beta2 + x +- i. The fold
    // curve beta1 = 0 and the Hopf curve beta1 = -beta2^2 (x = -beta2) both pass through
    // the zero-Hopf point beta1 = beta2 = 0 with omega = 1.
    let d = temp_dir("fold-hopf");
    let one = d.join("b1.json");
    ok(&[
        "continue",
        "fold-hopf",
        "--param",
        "beta1",
        "--set",
        "beta1=-0.5",
        "--start",
        "x=-0.7071",
        "--min",
        "-1",
        "--max",
        "0.5",
        "--out",
        one.to_str().unwrap(),
    ]);
    for (label, curve) in [("LP1", "fold"), ("H1", "hopf")] {
        let out = d.join(format!("{curve}.json"));
        ok(&[
            "continue",
            one.to_str().unwrap(),
            "--from",
            label,
            "--param",
            "beta2",
            "--param2",
            "beta1",
            "--min",
            "-1",
            "--max",
            "1",
            "--direction",
            "both",
            "--out",
            out.to_str().unwrap(),
        ]);
        let branch = Branch::read(&out).unwrap();
        assert_eq!(branch.settings["curve"], curve);
        let mut err: f64 = 0.0;
        for pt in &branch.points {
            let (b1, b2) = (param(&branch, pt, "beta1"), param(&branch, pt, "beta2"));
            err = err.max(if curve == "fold" {
                b1.abs() + pt.x[0].abs()
            } else {
                (b1 + b2 * b2).abs() + (pt.x[0] + b2).abs()
            });
        }
        assert!(err < 1e-8, "{curve} curve error {err}");
        let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
        assert_eq!(kinds, [SpecialKind::ZH], "{curve}");
        let zh = &branch.special_points[0];
        let p = zh.parameters.as_ref().unwrap();
        assert!(
            p.get("beta1").unwrap().abs() < 1e-10 && p.get("beta2").unwrap().abs() < 1e-10,
            "{zh:?}"
        );
        assert!((zh.frequency.unwrap() - 1.0).abs() < 1e-10);
    }
    std::fs::remove_dir_all(d).unwrap();
}
