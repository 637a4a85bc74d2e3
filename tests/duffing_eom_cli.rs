//! End-to-end: the forced Duffing oscillator `duffing-eom` started from points of the
//! `duffing` slow flow (`continue SLOWFLOW.json --from LABEL|INDEX --forced --set eps=E`):
//! its two folds (LPC) converge to the slow flow's (LP) with a measured order 1 as eps ->
//! 0, and a point of the slow flow's unstable middle branch starts an unstable response
//! whose amplitude and Floquet exponent converge to the slow flow's with order 1.

mod common;

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use common::{bifurcar, ok, read_branch, stderr, temp_dir};
use continuation::{Branch, BranchKind, Point, SpecialKind};

/// The eps of the convergence study, each twice the one before.
const EPS: [f64; 3] = [0.0025, 0.005, 0.01];

/// Harmonic balance: the response's harmonics fall off like eps^k, so 8 are ample.
const METHOD: [&str; 4] = ["--method", "harmonic-balance", "--harmonics", "8"];

/// The `duffing` slow flow in sigma through both folds, written to `dir`.
fn slow_flow(dir: &Path) -> (PathBuf, Branch) {
    let out = dir.join("duffing.json");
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
        out.to_str().unwrap(),
    ]);
    let branch = read_branch(&out);
    (out, branch)
}

/// The response of `duffing-eom` at `eps` started from point `from` of the slow flow
/// `slow`, continued in sigma by harmonic balance ([`METHOD`]) with `extra` options.
fn forced(slow: &Path, from: &str, eps: f64, extra: &[&str], dir: &Path) -> Branch {
    forced_by(slow, from, eps, (&METHOD, extra), dir)
}

/// [`forced`] by the method options `method` (empty: the default, collocation).
fn forced_by(
    slow: &Path,
    from: &str,
    eps: f64,
    (method, extra): (&[&str], &[&str]),
    dir: &Path,
) -> Branch {
    let out = forced_file(&format!("{from}{}", method.join("")), eps, dir);
    let set = format!("eps={eps}");
    let mut args = vec![
        "continue",
        slow.to_str().unwrap(),
        "--from",
        from,
        "--forced",
        "--param",
        "sigma",
        "--set",
        &set,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(method);
    args.extend_from_slice(extra);
    ok(&args);
    let branch = read_branch(&out);
    assert_eq!(branch.kind, Some(BranchKind::Forced));
    assert_eq!(branch.problem, "duffing-eom");
    branch
}

/// Where [`forced_by`] writes its branch: `from` is the start and the method's options.
fn forced_file(from: &str, eps: f64, dir: &Path) -> PathBuf {
    dir.join(format!("eom-{from}-{eps}.json"))
}

/// `log2(e(2 eps) / e(eps))` of the errors at [`EPS`], each asserted in [0.9, 1.1].
fn assert_order_one(errors: &[f64], what: &str) {
    for pair in errors.windows(2) {
        let order = (pair[1] / pair[0]).log2();
        eprintln!(
            "{what}: errors {:.4e} -> {:.4e}, order {order:.4}",
            pair[0], pair[1]
        );
        assert!((0.9..=1.1).contains(&order), "{what}: order {order}");
    }
}

/// `(sigma, a)` of the special points of `kind`, by increasing sigma.
fn folds(branch: &Branch, kind: SpecialKind) -> Vec<(f64, f64)> {
    let mut folds: Vec<(f64, f64)> = branch
        .special_points_of(kind)
        .map(|s| (s.parameter, branch.special_value(s, "a").unwrap()))
        .collect();
    folds.sort_by(|a, b| a.0.total_cmp(&b.0));
    folds
}

#[test]
fn folds_of_the_response_converge_to_the_slow_flow_folds_with_order_one() {
    let dir = temp_dir("folds");
    let (slow, branch) = slow_flow(&dir);
    let want = folds(&branch, SpecialKind::LP);
    assert_eq!(want.len(), 2, "slow-flow folds {want:?}");
    // From the lower fold (LP2, sigma = 0.364) back over it, up the unstable middle
    // branch and through the upper fold; the second fold met ends the run.
    let (mut sigma_errors, mut amplitude_errors) = ([vec![], vec![]], [vec![], vec![]]);
    for eps in EPS {
        let response = forced(
            &slow,
            "LP2",
            eps,
            &[
                "--direction",
                "backward",
                "--stop-at",
                "LPC2",
                "--min",
                "0",
                "--max",
                "1.5",
            ],
            &dir,
        );
        let got = folds(&response, SpecialKind::LPC);
        assert_eq!(got.len(), 2, "eps {eps}: response folds {got:?}");
        eprintln!("eps {eps}: response folds (sigma, a) {got:?}, slow flow {want:?}");
        for fold in 0..2 {
            sigma_errors[fold].push((got[fold].0 - want[fold].0).abs());
            amplitude_errors[fold].push((got[fold].1 - want[fold].1).abs());
        }
    }
    for fold in 0..2 {
        assert_order_one(&sigma_errors[fold], &format!("fold {fold} sigma"));
        assert_order_one(&amplitude_errors[fold], &format!("fold {fold} a"));
    }
}

/// The largest modulus among the nontrivial multipliers of a response.
fn largest_multiplier(point: &Point) -> f64 {
    point
        .multipliers
        .iter()
        .map(|[re, im]| re.hypot(*im))
        .fold(0.0, f64::max)
}

#[test]
fn an_unstable_slow_flow_point_starts_an_unstable_response() {
    let dir = temp_dir("unstable");
    let (slow, branch) = slow_flow(&dir);
    let middle: Vec<&Point> = branch.points.iter().filter(|p| !p.stable).collect();
    let point = middle[middle.len() / 2];
    let sigma = point.parameter;
    let want = point.derived.get("a").unwrap();
    // The slow flow's growth rate in the slow time eps t: a multiplier of the response
    // is exp(eps rate T) with T = 2 pi / (1 + eps sigma), to O(eps^2) in the exponent.
    let rate = point
        .eigenvalues
        .iter()
        .map(|[re, _]| *re)
        .fold(f64::MIN, f64::max);
    assert!(
        rate > 0.0,
        "point {} is no saddle of the slow flow",
        point.index
    );
    eprintln!("slow-flow point {} at sigma = {sigma:.6}", point.index);
    let (mut amplitude_errors, mut rate_errors) = (vec![], vec![]);
    for eps in EPS {
        let response = forced(
            &slow,
            &point.index.to_string(),
            eps,
            &["--max-steps", "1"],
            &dir,
        );
        let start = &response.points[0];
        assert!((start.parameter - sigma).abs() < 1e-12);
        assert!(!start.stable && start.unstable >= 1, "eps {eps}: {start:?}");
        let largest = largest_multiplier(start);
        assert!(
            largest > 1.0,
            "eps {eps}: multipliers {:?}",
            start.multipliers
        );
        let period = TAU / (1.0 + eps * sigma);
        let measured_rate = largest.ln() / (eps * period);
        let a = start.derived.get("a").unwrap();
        eprintln!(
            "eps {eps}: a {a:.8} (slow flow {want:.8}), largest multiplier {largest:.8}, \
             rate {measured_rate:.6} (slow flow {rate:.6})"
        );
        amplitude_errors.push((a - want).abs());
        rate_errors.push((measured_rate - rate).abs());
    }
    assert_order_one(&amplitude_errors, "unstable point a");
    assert_order_one(&rate_errors, "unstable point growth rate");
}

/// At the upper fold LP1 no response exists at LP1's sigma: the response's upper fold
/// lies below it in sigma (measured in the test above). The start is then corrected with
/// sigma free, on the hyperplane normal to the curve's direction; the runs from there, by
/// harmonic balance and by collocation, pass through the same upper fold as the run from
/// LP2 (a second, independent start), to 1e-8.
#[test]
fn a_start_at_a_fold_the_response_has_left_is_corrected_with_the_parameter_free() {
    let dir = temp_dir("fold-start");
    let (slow, branch) = slow_flow(&dir);
    let lp1 = branch
        .special_points
        .iter()
        .find(|s| s.label == "LP1")
        .unwrap()
        .parameter;
    let eps = 0.01;
    let window = ["--min", "0", "--max", "1.5"];
    let mut extra = vec!["--direction", "both", "--max-steps", "400"];
    extra.extend_from_slice(&window);
    let from_fold = forced(&slow, "LP1", eps, &extra, &dir);
    let start = from_fold
        .points
        .iter()
        .find(|p| p.index == 0)
        .expect("the start is point 0");
    assert!(
        (start.parameter - lp1).abs() > 1e-3,
        "the start moved off LP1's sigma {lp1}: {}",
        start.parameter
    );
    let mut extra = vec!["--direction", "backward", "--stop-at", "LPC2"];
    extra.extend_from_slice(&window);
    let from_lower = forced(&slow, "LP2", eps, &extra, &dir);
    let upper = |b: &Branch| -> (f64, f64) {
        folds(b, SpecialKind::LPC)
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a response fold")
    };
    let mut extra = vec!["--direction", "both", "--max-steps", "400"];
    extra.extend_from_slice(&window);
    let by_collocation = forced_by(&slow, "LP1", eps, (&[], &extra), &dir);
    let (b, c) = (upper(&from_lower), upper(&by_collocation));
    for (name, a) in [("harmonic balance", upper(&from_fold)), ("collocation", c)] {
        eprintln!("upper response fold from LP1 by {name} {a:?}, from LP2 {b:?}, LP1 sigma {lp1}");
        assert!(
            (a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-8,
            "{name}: {a:?} vs {b:?}"
        );
    }
}

#[test]
fn a_file_of_a_problem_without_equations_of_motion_is_a_one_line_error() {
    let dir = temp_dir("bad");
    let (slow, _) = slow_flow(&dir);
    // The response's own file is no slow flow.
    forced(&slow, "LP2", 0.01, &["--max-steps", "1"], &dir);
    let file = forced_file(&format!("LP2{}", METHOD.join("")), 0.01, &dir);
    let out = bifurcar(&[
        "continue",
        file.to_str().unwrap(),
        "--from",
        "0",
        "--forced",
        "--param",
        "sigma",
    ]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("no equations of motion are built in for problem 'duffing-eom'")
            && err.contains(
                "(duffing, halfcar-1to1, halfcar-1to3-primary, halfcar-1to3-superharmonic)"
            ),
        "{err}"
    );
}
