//! The engine's special points against analytic references of the sample problems.
//! Every reference value is derived here from the equations, independently of the engine.

use continuation::{continue_branch, Branch, Direction, Problem, Settings, SpecialKind};
use proptest::prelude::*;
use samples::{Brusselator, Cusp, Duffing, Pitchfork, Transcritical};

fn run<P: Problem>(
    problem: &P,
    sets: &[(&str, f64)],
    free: &str,
    start: &[f64],
    settings: Settings,
) -> Branch {
    let info = problem.info();
    let mut params = info.default_parameters();
    for (name, value) in sets {
        params[info.parameter_index(name).unwrap()] = *value;
    }
    let free = info.parameter_index(free).unwrap();
    continue_branch(problem, &params, free, start, &settings).unwrap()
}

fn bounded(min: f64, max: f64) -> Settings {
    Settings {
        param_min: min,
        param_max: max,
        ..Settings::default()
    }
}

fn kinds(branch: &Branch) -> Vec<SpecialKind> {
    branch.special_points.iter().map(|s| s.kind).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Bisection root of a continuous function on a bracket (reference solver).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no bracket");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Duffing folds from the frequency-response relation
/// `(mu^2 + (sigma - c A)^2) A = k^2/4`, `A = a^2`, `c = 3 alpha / 8`.
/// `dG/dA = 0` gives `mu^2 + u^2 = 2 c A u` with `u = sigma - c A`, so
/// `A = (mu^2 + u^2) / (2 c u)` and `(mu^2 + u^2)^2 = c u k^2 / 2`: a quartic in `u` whose two
/// positive roots are the folds. Returns `(sigma, a)` pairs, sorted by sigma.
fn duffing_folds(mu: f64, alpha: f64, k: f64) -> Option<Vec<(f64, f64)>> {
    let c = 3.0 * alpha / 8.0;
    let h = |u: f64| (mu * mu + u * u).powi(2) - c * u * k * k / 2.0;
    // h has its minimum where 4 u (mu^2 + u^2) = c k^2 / 2; both roots bracket it.
    let u_min = bisect(|u| 4.0 * u * (mu * mu + u * u) - c * k * k / 2.0, 0.0, 1e3);
    if h(u_min) >= 0.0 {
        return None;
    }
    let roots = [bisect(h, 0.0, u_min), bisect(h, u_min, 1e3)];
    let mut folds: Vec<(f64, f64)> = roots
        .iter()
        .map(|&u| {
            let a2 = (mu * mu + u * u) / (2.0 * c * u);
            (u + c * a2, a2.sqrt())
        })
        .collect();
    folds.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap());
    Some(folds)
}

#[test]
fn duffing_folds_match_the_frequency_response_relation_and_no_hopf() {
    let branch = run(
        &Duffing::default(),
        &[],
        "sigma",
        &[0.0, 0.0],
        bounded(-1.0, 3.0),
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::LP, SpecialKind::LP]);
    let expected = duffing_folds(0.1, 1.0, 0.3).unwrap();
    let mut found: Vec<_> = branch.special_points.iter().collect();
    found.sort_by(|a, b| a.parameter.partial_cmp(&b.parameter).unwrap());
    for (sp, (sigma, a)) in found.iter().zip(&expected) {
        assert!(
            rel(sp.parameter, *sigma) < 1e-10,
            "{} vs {sigma}",
            sp.parameter
        );
        assert!(rel(sp.derived.get("a").unwrap(), *a) < 1e-8);
        assert!(sp.residual < 1e-12);
        assert!(sp.normal_form.get("a").unwrap().abs() > 1e-3);
    }
    assert_eq!(branch.special_points[0].label, "LP1");
    assert_eq!(branch.special_points[1].label, "LP2");
    assert!(branch.termination.reason.contains("parameter bound"));
    // trace f_x = -2 mu: every point is a node or focus with negative real parts, or a saddle.
    for p in &branch.points {
        let trace: f64 = p.eigenvalues.iter().map(|e| e[0]).sum();
        assert!((trace + 0.2).abs() < 1e-12);
    }
    assert_eq!(branch.points.last().unwrap().parameter, 3.0);
}

#[test]
fn duffing_middle_branch_is_unstable_with_one_positive_eigenvalue() {
    let branch = run(
        &Duffing::default(),
        &[],
        "sigma",
        &[0.0, 0.0],
        bounded(-1.0, 3.0),
    );
    let lp1 = branch.special_points[0].index;
    let lp2 = branch.special_points[1].index;
    for p in &branch.points[lp1 + 1..=lp2] {
        assert_eq!(p.unstable, 1);
        assert!(!p.stable);
    }
    assert!(branch.points[..=lp1].iter().all(|p| p.stable));
    assert!(branch.points[lp2 + 1..].iter().all(|p| p.stable));
}

#[test]
fn cusp_folds_at_plus_minus_two_over_three_root_three() {
    let branch = run(
        &Cusp::default(),
        &[("mu", -1.0)],
        "mu",
        &[-1.3],
        bounded(-1.0, 1.0),
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::LP, SpecialKind::LP]);
    let mu_fold = 2.0 / (3.0 * 3f64.sqrt());
    let (lp1, lp2) = (&branch.special_points[0], &branch.special_points[1]);
    assert!(rel(lp1.parameter, mu_fold) < 1e-12, "{}", lp1.parameter);
    assert!(rel(lp2.parameter, -mu_fold) < 1e-12, "{}", lp2.parameter);
    assert!(rel(lp1.x[0], -1.0 / 3f64.sqrt()) < 1e-10);
    // a = 1/2 p B(q, q) = -3 x q with |q| = 1, p q = 1: |a| = sqrt 3 at both folds.
    for lp in [lp1, lp2] {
        assert!(rel(lp.normal_form.get("a").unwrap().abs(), 3f64.sqrt()) < 1e-10);
    }
}

#[test]
fn pitchfork_has_a_branch_point_not_a_fold() {
    let branch = run(
        &Pitchfork::new(false),
        &[],
        "mu",
        &[0.0],
        bounded(-1.0, 1.0),
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::BP]);
    let bp = &branch.special_points[0];
    assert!(bp.parameter.abs() < 1e-10, "{}", bp.parameter);
    assert!(bp.residual < 1e-9);
}

#[test]
fn imperfect_pitchfork_has_a_fold_and_no_branch_point() {
    let delta = 0.01;
    let branch = run(
        &Pitchfork::new(true),
        &[("mu", 2.0), ("delta", delta)],
        "mu",
        &[-1.4],
        Settings {
            direction: Direction::Backward,
            ..bounded(-1.0, 3.0)
        },
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::LP]);
    // mu = x^2 - delta/x has its minimum at x = -(delta/2)^(1/3), mu = 3 (delta/2)^(2/3).
    let lp = &branch.special_points[0];
    assert!(rel(lp.parameter, 3.0 * (delta / 2.0).powf(2.0 / 3.0)) < 1e-10);
    assert!(rel(lp.x[0], -(delta / 2.0).cbrt()) < 1e-8);
}

#[test]
fn transcritical_branch_point_at_the_origin() {
    let branch = run(
        &Transcritical::default(),
        &[],
        "mu",
        &[0.0],
        bounded(-1.0, 1.0),
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::BP]);
    assert!(branch.special_points[0].parameter.abs() < 1e-10);
    // The trivial branch is stable for mu < 0 and unstable for mu > 0.
    assert!(branch
        .points
        .iter()
        .all(|p| p.stable == (p.parameter < 0.0)));
}

#[test]
fn brusselator_hopf_at_one_plus_a_squared_with_frequency_a_supercritical() {
    for a in [1.0, 2.0, 0.5] {
        let branch = run(
            &Brusselator::default(),
            &[("A", a), ("B", 1.0)],
            "B",
            &[a, 1.0 / a],
            bounded(0.5, 2.0 + a * a),
        );
        assert_eq!(kinds(&branch), vec![SpecialKind::H], "A = {a}");
        let h = &branch.special_points[0];
        assert!(rel(h.parameter, 1.0 + a * a) < 1e-10, "{}", h.parameter);
        assert!(rel(h.frequency.unwrap(), a) < 1e-9);
        assert!(h.normal_form.get("l1").unwrap() < 0.0);
        assert!(rel(h.x[0], a) < 1e-10 && rel(h.x[1], (1.0 + a * a) / a) < 1e-10);
    }
}

#[test]
fn both_directions_join_into_one_ordered_branch() {
    let settings = Settings {
        direction: Direction::Both,
        ..bounded(-1.0, 3.0)
    };
    let branch = run(
        &Duffing::default(),
        &[("sigma", 1.5)],
        "sigma",
        &[0.0, 0.0],
        settings,
    );
    assert_eq!(branch.points.first().unwrap().parameter, -1.0);
    assert_eq!(branch.points.last().unwrap().parameter, 3.0);
    for (i, p) in branch.points.iter().enumerate() {
        assert_eq!(p.index, i);
    }
    assert_eq!(kinds(&branch), vec![SpecialKind::LP, SpecialKind::LP]);
    // Each special point lies between its index point and the next one in arclength.
    for sp in &branch.special_points {
        let (a, b) = (&branch.points[sp.index], &branch.points[sp.index + 1]);
        let d = |u: &[f64], v: &[f64], pu: f64, pv: f64| {
            (u.iter().zip(v).map(|(x, y)| (x - y).powi(2)).sum::<f64>() + (pu - pv).powi(2)).sqrt()
        };
        let gap = d(&a.x, &b.x, a.parameter, b.parameter);
        assert!(d(&a.x, &sp.x, a.parameter, sp.parameter) <= gap * 1.01);
        assert!(d(&b.x, &sp.x, b.parameter, sp.parameter) <= gap * 1.01);
    }
}

#[test]
fn bounds_steps_and_bad_starts_end_runs_with_reasons() {
    let settings = Settings {
        max_steps: 5,
        ..Settings::default()
    };
    let branch = run(&Duffing::default(), &[], "sigma", &[0.0, 0.0], settings);
    assert_eq!(branch.points.len(), 6);
    assert!(branch
        .termination
        .reason
        .contains("maximum number of steps"));

    let info = Transcritical::default();
    let err = continue_branch(&info, &[0.5], 0, &[1e300], &Settings::default()).unwrap_err();
    assert!(err.to_string().contains("did not converge"), "{err}");
    let err = continue_branch(&info, &[f64::NAN], 0, &[0.0], &Settings::default()).unwrap_err();
    assert!(err.to_string().contains("mu = NaN"), "{err}");
    let err = continue_branch(
        &Brusselator::default(),
        &[0.0, 1.0],
        1,
        &[1.0, 1.0],
        &Settings::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("A = 0"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_duffing_parameters_give_both_analytic_folds(
        mu in 0.02f64..0.2,
        alpha in 0.3f64..3.0,
        k in 0.1f64..1.0,
    ) {
        let folds = duffing_folds(mu, alpha, k);
        prop_assume!(folds.is_some());
        let folds = folds.unwrap();
        // Start far below resonance and run past the upper fold.
        let sigma_max = folds[1].0 + 1.0;
        let branch = run(
            &Duffing::default(),
            &[("sigma", -1.0), ("mu", mu), ("alpha", alpha), ("k", k)],
            "sigma",
            &[0.0, 0.0],
            bounded(-1.0, sigma_max),
        );
        prop_assert_eq!(kinds(&branch), vec![SpecialKind::LP, SpecialKind::LP]);
        let mut found: Vec<f64> = branch.special_points.iter().map(|s| s.parameter).collect();
        found.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (f, (sigma, _)) in found.iter().zip(&folds) {
            prop_assert!(rel(*f, *sigma) < 1e-8, "{} vs {}", f, sigma);
        }
    }
}

/// Issue 16, defect 7: a first step of 2 (`--ds 2 --ds-max 2`) converged on the far side of
/// both Duffing folds with tangents nearly parallel, so neither the angle check nor the
/// fold test saw them. The secant check rejects a point that far from its predictor.
#[test]
fn a_huge_first_step_does_not_jump_over_the_duffing_folds() {
    let settings = Settings {
        ds: 2.0,
        ds_max: 2.0,
        ..bounded(-1.0, 3.0)
    };
    let branch = run(&Duffing::default(), &[], "sigma", &[0.0, 0.0], settings);
    assert_eq!(
        kinds(&branch),
        vec![SpecialKind::LP, SpecialKind::LP],
        "{:?}",
        branch.special_points
    );
    let reference = run(
        &Duffing::default(),
        &[],
        "sigma",
        &[0.0, 0.0],
        bounded(-1.0, 3.0),
    );
    for (a, b) in branch.special_points.iter().zip(&reference.special_points) {
        assert!((a.parameter - b.parameter).abs() < 1e-9, "{a:?} {b:?}");
    }
}
