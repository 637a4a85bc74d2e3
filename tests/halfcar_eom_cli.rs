//! End-to-end: the half car's equations of motion (`halfcar-eom-*`) started from points of
//! its slow-flow branches (`continue SLOWFLOW.json --from INDEX --forced --set eps=E`)
//! converge to the slow-flow equilibria as eps -> 0 with a measured order 1, stable and
//! unstable points and a point of the 1:1 isola alike; a stable response is the one a
//! direct time integration (`simulate`) settles on; the forced Duffing oscillator's folds
//! converge to the closed-form slow-flow folds with order 1; harmonic balance and
//! collocation started from the same slow-flow point find the same fold of the response;
//! bad input fails with one line.

mod common;

use std::path::{Path, PathBuf};

use common::{bifurcar, model, ok, read_branch, read_json, stderr, temp_dir};
use continuation::{Branch, BranchKind, Point, SpecialKind};

/// The eps of the convergence study, each twice the one before, as multiples of a case's
/// smallest (1e-3 for the small 1:1 response, 2.5e-4 for the 1:3 cases, whose
/// second-order terms are larger: at 1e-3 the 1:3 primary upper branch measures 1.10 and
/// 1.15).
const EPS: [f64; 3] = [1.0, 2.0, 4.0];

/// The collocation mesh of the responses (the superharmonic case's rear mode sits at
/// 9 times the forcing frequency).
const MESH: [&str; 4] = ["--ntst", "80", "--ncol", "5"];

/// The slow-flow branch of `problem` in `param` from `start`, written to `dir`.
fn slow_flow(dir: &Path, problem: &str, param: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(format!("{problem}.json"));
    let mut args = vec!["continue", problem, "--param", param, "--out"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    ok(&args);
    out
}

/// The first point of the equations of motion's response started from point `index` of
/// the slow-flow branch file `slow` at `eps`.
fn response(slow: &Path, index: usize, param: &str, eps: f64, dir: &Path) -> Point {
    let out = dir.join(format!("eom-{index}-{eps}.json"));
    let from = index.to_string();
    let set = format!("eps={eps}");
    let mut args = vec![
        "continue",
        slow.to_str().unwrap(),
        "--from",
        &from,
        "--forced",
        "--param",
        param,
        "--set",
        &set,
        "--max-steps",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(&MESH);
    ok(&args);
    let branch = read_branch(&out);
    assert_eq!(branch.kind, Some(BranchKind::Forced));
    branch.points[0].clone()
}

/// `(a1, a2)` of a point.
fn amplitudes(point: &Point) -> [f64; 2] {
    ["a1", "a2"].map(|n| point.derived.get(n).unwrap())
}

/// The coefficients `(p1, q1, p2, q2)` of `cos` and `sin` of the response's harmonics
/// `a1`, `a2` (amplitude and phase), which the slow flow's state approximates.
fn coefficients(point: &Point) -> [f64; 4] {
    let d = &point.derived;
    let [a1, a2] = amplitudes(point);
    let (s1, c1) = d.get("a1_phase").unwrap().sin_cos();
    let (s2, c2) = d.get("a2_phase").unwrap().sin_cos();
    [a1 * c1, a1 * s1, a2 * c2, a2 * s2]
}

/// `log2(e(2 eps) / e(eps))` of successive errors.
fn orders_of(errors: &[f64]) -> [f64; 2] {
    [
        (errors[1] / errors[0]).log2(),
        (errors[2] / errors[1]).log2(),
    ]
}

/// The distances of the full model's `(a1, a2)` from the slow flow's at each of [`EPS`],
/// and the measured orders `log2(e(2 eps) / e(eps))`; the orders of the distances of its
/// harmonics' coefficients (amplitudes and phases) from the slow flow's state `(p1, q1,
/// p2, q2)` are asserted to be 1 too.
fn convergence(
    (slow, branch): (&Path, &Branch),
    index: usize,
    (param, smallest): (&str, f64),
    dir: &Path,
) -> [f64; 2] {
    let point = &branch.points[index];
    let want = amplitudes(point);
    let (errors, cartesian): (Vec<f64>, Vec<f64>) = EPS
        .iter()
        .map(|&multiple| {
            let eps = multiple * smallest;
            let got = response(slow, index, param, eps, dir);
            assert!((got.parameter - point.parameter).abs() < 1e-12);
            let [a1, a2] = amplitudes(&got);
            let distance = coefficients(&got)
                .iter()
                .zip(&point.x)
                .map(|(g, w)| (g - w).powi(2))
                .sum::<f64>()
                .sqrt();
            ((a1 - want[0]).hypot(a2 - want[1]), distance)
        })
        .unzip();
    let orders = orders_of(&errors);
    let phase_orders = orders_of(&cartesian);
    eprintln!("  with the phases: errors {cartesian:.4?}, orders {phase_orders:.4?}");
    assert_order_one(
        phase_orders,
        &format!("{} point {index} (p, q)", branch.problem),
    );
    eprintln!(
        "{} point {index} ({param} = {:.4}, a1 = {:.5}, a2 = {:.6}, {}): errors {:.4e} {:.4e} {:.4e}, orders {orders:.4?}",
        branch.problem,
        point.parameter,
        want[0],
        want[1],
        if point.stable { "stable" } else { "unstable" },
        errors[0],
        errors[1],
        errors[2]
    );
    orders
}

fn assert_order_one(orders: [f64; 2], what: &str) {
    for order in orders {
        assert!((0.9..=1.1).contains(&order), "{what}: order {order}");
    }
}

/// Index of the point of `branch` whose parameter is nearest `value` among those `keep`
/// accepts.
fn nearest(branch: &Branch, value: f64, keep: impl Fn(&Point) -> bool) -> usize {
    branch
        .points
        .iter()
        .filter(|p| keep(p))
        .min_by(|a, b| {
            (a.parameter - value)
                .abs()
                .total_cmp(&(b.parameter - value).abs())
        })
        .map(|p| p.index)
        .expect("no such point on the branch")
}

#[test]
fn every_case_converges_to_its_slow_flow_with_order_one() {
    let dir = temp_dir("cases");
    let mut unstable_points = 0;
    // Each case: the slow-flow branch, the stable point tested (nearest `at` with
    // `a1 >= above`: for 1:3 primary the upper branch, away from its folds) and eps.
    for (problem, param, range, (at, above), smallest) in [
        (
            "halfcar-1to1",
            "sigma",
            ["--min", "-100", "--max", "-40"],
            (-57.0, 0.0),
            1e-3,
        ),
        (
            "halfcar-1to3-primary",
            "sigma1",
            ["--min", "-60", "--max", "10"],
            (-12.0, 0.15),
            2.5e-4,
        ),
        (
            "halfcar-1to3-superharmonic",
            "sigma1",
            ["--min", "-70", "--max", "-30"],
            (-42.0, 0.0),
            2.5e-4,
        ),
    ] {
        let slow = slow_flow(&dir, problem, param, &range);
        let branch = read_branch(&slow);
        let stable = nearest(&branch, at, |p| {
            p.stable && p.derived.get("a1").unwrap() >= above
        });
        let orders = convergence((&slow, &branch), stable, (param, smallest), &dir);
        assert_order_one(orders, problem);
        // The middle of the unstable part (1:3 primary: between its two folds).
        let unstable: Vec<usize> = branch
            .points
            .iter()
            .filter(|p| !p.stable)
            .map(|p| p.index)
            .collect();
        if let Some(&index) = unstable.get(unstable.len() / 2) {
            let orders = convergence((&slow, &branch), index, (param, smallest), &dir);
            assert_order_one(orders, &format!("{problem} unstable"));
            unstable_points += 1;
        }
    }
    assert!(
        unstable_points >= 1,
        "no unstable slow-flow point was tested"
    );
}

#[test]
fn a_point_of_the_one_to_one_isola_converges_with_order_one() {
    // The isola of fig. 4.3 near sigma = -58.55, a1 = 0.53 (all of it unstable): seeds on
    // that circle until the continuation starts on it. Its slow-flow balance is between
    // the tiny forcing F/2 = 0.004 and the net damping, which nearly vanishes there, while
    // the second-order terms grow with eps B1^2 (B1 ~ -555): the first-order regime is
    // eps below about 1e-5 (at 1e-5 .. 1e-3 Newton from the leading order does not
    // converge; measured errors 3.9e-6, 7.8e-6, 1.6e-5, 3.2e-5, 7.0e-5 at eps = 5e-7 ..
    // 8e-6).
    let dir = temp_dir("isola");
    let slow = dir.join("isola.json");
    let start = (0..36).find(|&k| {
        let g = k as f64 * std::f64::consts::TAU / 36.0;
        let (p1, q1) = (
            format!("p1={}", 0.53 * g.cos()),
            format!("q1={}", 0.53 * g.sin()),
        );
        let out = bifurcar(&[
            "continue",
            "halfcar-1to1",
            "--param",
            "sigma",
            "--set",
            "sigma=-58.55",
            "--start",
            &p1,
            "--start",
            &q1,
            "--min",
            "-58.7",
            "--max",
            "-58.4",
            "--max-steps",
            "40",
            "--out",
            slow.to_str().unwrap(),
        ]);
        out.status.success() && {
            let branch = read_branch(&slow);
            branch.points[0].derived.get("a1").unwrap() > 0.3
        }
    });
    assert!(start.is_some(), "no seed reached the isola");
    let branch = read_branch(&slow);
    let index = branch.points.len() / 2;
    assert!(!branch.points[index].stable, "the isola is unstable");
    let orders = convergence((&slow, &branch), index, ("sigma", 5e-7), &dir);
    assert_order_one(orders, "isola");
}

#[test]
fn a_stable_response_is_where_a_time_integration_settles() {
    let dir = temp_dir("simulate");
    let (problem, param) = ("halfcar-1to3-primary", "sigma1");
    let slow = slow_flow(&dir, problem, param, &["--min", "-60", "--max", "-20"]);
    let branch = read_branch(&slow);
    let index = nearest(&branch, -25.0, |p| p.stable);
    let eps = 4e-3;
    let point = response(&slow, index, param, eps, &dir);
    assert!(
        point.stable,
        "the response of a stable slow-flow point is stable"
    );
    // From 90 % of the response's state at tau = 0: the transient decays (rate ~ eps B2/2).
    let sigma = format!("{param}={}", point.parameter);
    let set = format!("eps={eps}");
    let starts: Vec<String> = ["z1", "dz1", "z2", "dz2"]
        .iter()
        .zip(&point.x)
        .map(|(n, v)| format!("{n}={}", 0.9 * v))
        .collect();
    let out = dir.join("sim.json");
    let mut args = vec![
        "simulate",
        problem,
        "--set",
        &sigma,
        "--set",
        &set,
        "--periods",
        "1500",
        "--average",
        "10",
        "--record",
        "1",
        "--rtol",
        "1e-11",
        "--atol",
        "1e-13",
        "--out",
    ];
    args.push(out.to_str().unwrap());
    for s in &starts {
        args.extend_from_slice(&["--start", s]);
    }
    ok(&args);
    let sim = read_json(&out);
    let [a1, a2] = amplitudes(&point);
    let (s1, s2) = (
        sim["amplitudes"]["a1"].as_f64().unwrap(),
        sim["amplitudes"]["a2"].as_f64().unwrap(),
    );
    eprintln!("eps {eps}: collocation a1 {a1:.10} a2 {a2:.10}; simulate a1 {s1:.10} a2 {s2:.10}");
    assert!((a1 - s1).abs() < 1e-6 * a1, "a1 {a1} vs simulate {s1}");
    assert!((a2 - s2).abs() < 1e-6 * a1, "a2 {a2} vs simulate {s2}");
}

/// The folds of the `duffing` slow flow's frequency response `a^2 (mu^2 + (sigma - c a^2)^2)
/// = k^2/4`, `c = 3 alpha / 8`, in closed form: with `v = sigma - c a^2` at a fold,
/// `(mu^2 + v^2)^2 = k^2 c v / 2`, `a^2 = (mu^2 + v^2) / (2 c v)`; the two roots `v > 0` by
/// bisection on either side of the maximum of `k^2 c v / 2 - (mu^2 + v^2)^2`.
fn duffing_folds(mu: f64, alpha: f64, k: f64) -> [f64; 2] {
    let c = 3.0 * alpha / 8.0;
    let g = |v: f64| k * k * c * v / 2.0 - (mu * mu + v * v).powi(2);
    // g' = k^2 c / 2 - 4 v (mu^2 + v^2) vanishes once for v > 0.
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if k * k * c / 2.0 - 4.0 * m * (mu * mu + m * m) > 0.0 {
            lo = m
        } else {
            hi = m
        }
    }
    let top = lo;
    assert!(g(top) > 0.0, "no folds at these parameters");
    let root = |mut a: f64, mut b: f64| {
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if (g(m) > 0.0) == (g(b) > 0.0) {
                b = m
            } else {
                a = m
            }
        }
        0.5 * (a + b)
    };
    [root(0.0, top), root(top, 10.0)].map(|v| v + (mu * mu + v * v) / (2.0 * v))
}

#[test]
fn duffing_folds_converge_to_the_slow_flow_folds_with_order_one() {
    // The scaling of duffing-forced.toml's comments: mu = eps mu_s, alpha = eps alpha_s,
    // F = eps k_s, Omega = 1 + eps sigma, with the `duffing` sample's values.
    let (mu, alpha, k) = (0.1, 1.0, 0.3);
    let mut want = duffing_folds(mu, alpha, k);
    want.sort_by(f64::total_cmp);
    let dir = temp_dir("duffing");
    let duffing = model("duffing-forced.toml");
    let mut errors = Vec::new();
    for eps in [0.0025, 0.005, 0.01] {
        let out = dir.join(format!("duffing-{eps}.json"));
        let sets = [
            format!("mu={}", eps * mu),
            format!("alpha={}", eps * alpha),
            format!("F={}", eps * k),
            format!("Omega={}", 1.0 - eps),
        ];
        let (max, ds) = (
            format!("{}", 1.0 + 1.5 * eps),
            // Arclength is dominated by the response (O(1) whatever eps).
            "0.01".to_owned(),
        );
        let mut args = vec![
            "continue",
            duffing.to_str().unwrap(),
            "--forced",
            "--param",
            "Omega",
            "--max",
            &max,
            "--ds",
            "0.001",
            "--ds-max",
            &ds,
            "--transient-periods",
            "3000",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in &sets {
            args.extend_from_slice(&["--set", s]);
        }
        ok(&args);
        let branch = read_branch(&out);
        let mut folds: Vec<f64> = branch
            .special_points_of(SpecialKind::LPC)
            .map(|s| (s.parameter - 1.0) / eps)
            .collect();
        folds.sort_by(f64::total_cmp);
        assert_eq!(folds.len(), 2, "eps {eps}: folds at sigma {folds:?}");
        let e = [(folds[0] - want[0]).abs(), (folds[1] - want[1]).abs()];
        eprintln!("eps {eps}: folds at sigma {folds:?} (slow flow {want:?}), errors {e:.3?}");
        errors.push(e);
    }
    for fold in 0..2 {
        for pair in errors.windows(2) {
            let order = (pair[1][fold] / pair[0][fold]).log2();
            eprintln!("fold {fold}: order {order:.3}");
            assert!((0.9..=1.1).contains(&order), "fold {fold}: order {order}");
        }
    }
}

#[test]
fn bad_slow_flow_starts_are_one_line_errors() {
    let dir = temp_dir("bad");
    let slow = slow_flow(
        &dir,
        "halfcar-1to3-primary",
        "sigma1",
        &["--set", "sigma1=-25", "--min", "-30", "--max", "-20"],
    );
    let slow = slow.to_str().unwrap();
    let fails = |args: &[&str], needle: &str| {
        let out = bifurcar(args);
        let err = stderr(&out);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    };
    let base = ["continue", slow, "--forced", "--param", "sigma1", "--from"];
    fails(
        &[&base[..], &["99999"]].concat(),
        "no point with that index",
    );
    fails(&[&base[..], &["LP9"]].concat(), "no special point 'LP9'");
    fails(&[&base[..], &["0", "--set", "nope=1"]].concat(), "nope");
    fails(
        &[&base[..], &["0", "--start", "z1=1"]].concat(),
        "--start cannot be combined",
    );
    // A slow flow without built-in equations of motion.
    let cusp = slow_flow(&dir, "cusp", "mu", &["--max", "1"]);
    fails(
        &[
            "continue",
            cusp.to_str().unwrap(),
            "--forced",
            "--param",
            "mu",
            "--from",
            "0",
        ],
        "no equations of motion are built in for problem 'cusp'",
    );
}

/// The `LPC` nearest the slow-flow fold at `near` of the response of the 1:3 primary
/// equations of motion started from point `index` of `slow`, at `eps = 1e-3`, by
/// `method`: `(sigma1, a1)` there.
fn fold_by(slow: &Path, (index, near): (usize, f64), method: &[&str], dir: &Path) -> (f64, f64) {
    let out = dir.join(format!("fold-{}.json", method.join("")));
    let from = index.to_string();
    let mut args = vec![
        "continue",
        slow.to_str().unwrap(),
        "--from",
        &from,
        "--forced",
        "--param",
        "sigma1",
        "--set",
        "eps=0.001",
        "--direction",
        "both",
        "--max-steps",
        "40",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(method);
    ok(&args);
    let branch = read_branch(&out);
    let lpc = branch
        .special_points_of(SpecialKind::LPC)
        .min_by(|a, b| {
            (a.parameter - near)
                .abs()
                .total_cmp(&(b.parameter - near).abs())
        })
        .expect("a fold of the response");
    (lpc.parameter, branch.special_value(lpc, "a1").unwrap())
}

#[test]
fn harmonic_balance_and_collocation_find_the_same_fold_from_a_slow_flow_point() {
    // Two discretisations of the same full model, each converged: the fold of the 1:3
    // primary response near the slow flow's LP1 must agree between them far below the
    // O(eps) distance to the slow-flow fold.
    let dir = temp_dir("fold-two-methods");
    let slow = slow_flow(
        &dir,
        "halfcar-1to3-primary",
        "sigma1",
        &["--min", "-60", "--max", "10"],
    );
    let branch = read_branch(&slow);
    let lp = branch.special_point("LP1").unwrap();
    // The slow flow's fold region is flat (sigma1 within 1e-3 over many points): start on
    // its unstable sheet a unit of sigma1 away, so the full model's fold lies ahead.
    let start = nearest(&branch, lp.parameter - 1.0, |p| !p.stable);
    let at = (start, lp.parameter);
    let hb = fold_by(
        &slow,
        at,
        &["--method", "harmonic-balance", "--harmonics", "8"],
        &dir,
    );
    let collocation = fold_by(&slow, at, &MESH, &dir);
    assert!(
        (hb.0 - collocation.0).abs() < 1e-8 && (hb.1 - collocation.1).abs() < 1e-8,
        "harmonic balance {hb:?}, collocation {collocation:?}"
    );
    let distance = (hb.0 - lp.parameter).abs();
    assert!(
        distance > 1e-4 && distance < 0.1,
        "the full model's fold is O(eps) from the slow flow's: {distance}"
    );
}
