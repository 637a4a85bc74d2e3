//! Fold and Hopf curves of normal forms whose curves and codim-2 points are known in
//! closed form.

use super::*;
use crate::branch::SpecialKind;
use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};
use crate::settings::Direction;

fn info(variables: &[&str], parameters: &[(&str, f64)]) -> ProblemInfo {
    ProblemInfo {
        name: "test".into(),
        description: String::new(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters: parameters
            .iter()
            .map(|(n, v)| Parameter::new(n, *v, ""))
            .collect(),
        derived: vec![],
        start: vec![0.0; variables.len()],
    }
}

fn settings(ds: f64, max: f64) -> Settings {
    Settings {
        ds,
        tolerance: 1e-12,
        residual_tolerance: 1e-12,
        ds_max: max,
        max_steps: 500,
        direction: Direction::Both,
        ..Settings::default()
    }
}

fn p(branch: &Branch, point: &crate::branch::Point, name: &str) -> f64 {
    branch.quantity(point, name).unwrap()
}

/// `x' = mu + lambda x - x^3`.
struct Cusp(ProblemInfo);
impl Problem for Cusp {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    }
}

#[test]
fn cusp_fold_curve_and_cusp_coefficient() {
    // Folds: f = mu + lambda x - x^3 = 0 and f_x = lambda - 3 x^2 = 0, so lambda = 3 x^2
    // and mu = -lambda x + x^3 = -2 x^3: mu = +-2 (lambda/3)^(3/2). The cusp is at x = 0
    // (f_xx = -6 x = 0) with c = f_xxx / 6 = -1.
    let problem = Cusp(info(&["x"], &[("mu", 0.0), ("lambda", 1.0)]));
    let x0 = 1.0 / 3f64.sqrt();
    let params = [-2.0 * x0.powi(3), 1.0];
    let branch = continue_fold_curve(
        &problem,
        &params,
        0,
        1,
        &[x0],
        &settings(0.05, 0.1),
        (-1.0, 1.5),
    )
    .unwrap();
    assert!(
        branch.termination.reason.contains("second parameter bound"),
        "{}",
        branch.termination.reason
    );
    assert!(branch.points.len() > 20);
    let mut max_err: f64 = 0.0;
    for pt in &branch.points {
        let (mu, lambda, x) = (p(&branch, pt, "mu"), p(&branch, pt, "lambda"), pt.x[0]);
        max_err = max_err
            .max((lambda - 3.0 * x * x).abs())
            .max((mu.abs() - 2.0 * (lambda / 3.0).powf(1.5)).abs());
    }
    eprintln!(
        "cusp fold curve: max error {max_err:.2e} over {} points",
        branch.points.len()
    );
    assert!(max_err < 1e-10, "curve error {max_err}");
    let cps: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::CP)
        .collect();
    assert_eq!(cps.len(), 1, "{:?}", branch.special_points);
    let cp = cps[0];
    let params = cp.parameters.as_ref().unwrap();
    assert!(cp.x[0].abs() < 1e-9 && params.get("mu").unwrap().abs() < 1e-12);
    assert!(params.get("lambda").unwrap().abs() < 1e-9, "{cp:?}");
    assert!(
        (cp.normal_form.get("c").unwrap() + 1.0).abs() < 1e-8,
        "{cp:?}"
    );
    assert_eq!(cp.label, "CP1");
    assert_eq!(
        branch.continuation_parameters.as_deref(),
        Some(&["mu".to_string(), "lambda".to_string()][..])
    );
}

/// Bogdanov-Takens normal form `x' = y`, `y' = beta1 + beta2 x + x^2 + s x y`.
struct Bt(ProblemInfo);
impl Problem for Bt {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = p[0] + p[1] * x[0] + x[0] * x[0] + p[2] * x[0] * x[1];
    }
}

#[test]
fn bogdanov_takens_on_the_fold_and_the_hopf_curve() {
    // Equilibria y = 0, x^2 + beta2 x + beta1 = 0. f_x = [[0, 1], [beta2 + 2x, s x]].
    // Fold: beta2 + 2 x = 0, i.e. beta1 = beta2^2 / 4, x = -beta2/2, eigenvalues 0, s x.
    // Hopf: trace s x = 0 with det -(beta2 + 2x) > 0: x = 0, beta1 = 0, beta2 < 0,
    // omega^2 = -beta2. Both curves end at the BT point beta = 0 with a = 1, b = s
    // (the system is the normal form itself; q0 = e_x, q1 = e_y, p0 = e_x, p1 = e_y).
    for s in [-1.0, 1.0] {
        let problem = Bt(info(
            &["x", "y"],
            &[("beta1", 0.0), ("beta2", 0.0), ("s", s)],
        ));
        let fold = continue_fold_curve(
            &problem,
            &[0.25, 1.0, s],
            0,
            1,
            &[-0.5, 0.0],
            &settings(0.05, 0.1),
            (-1.0, 1.0),
        )
        .unwrap();
        let mut err: f64 = 0.0;
        for pt in &fold.points {
            let (b1, b2) = (p(&fold, pt, "beta1"), p(&fold, pt, "beta2"));
            err = err
                .max((b1 - b2 * b2 / 4.0).abs())
                .max((pt.x[0] + b2 / 2.0).abs());
            // The non-critical eigenvalue s x = -s beta2 / 2.
            if (s * b2).abs() > 1e-6 {
                assert_eq!(pt.stable, s * b2 > 0.0, "{pt:?}");
                assert_eq!(pt.unstable, usize::from(s * b2 < 0.0));
            }
        }
        assert!(err < 1e-10, "fold curve error {err}");
        let bt: Vec<_> = fold
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::BT)
            .collect();
        assert_eq!(bt.len(), 1, "{:?}", fold.special_points);
        let bp = bt[0].parameters.as_ref().unwrap();
        assert!(bp.get("beta2").unwrap().abs() < 1e-9 && bp.get("beta1").unwrap().abs() < 1e-9);
        assert!(
            (bt[0].normal_form.get("a").unwrap() - 1.0).abs() < 1e-8,
            "{:?}",
            bt[0]
        );
        assert!(
            (bt[0].normal_form.get("b").unwrap() - s).abs() < 1e-8,
            "{:?}",
            bt[0]
        );

        let hopf = continue_hopf_curve(
            &problem,
            &[0.0, -1.0, s],
            1,
            0,
            &[0.0, 0.0],
            1.0,
            &Settings {
                param_min: -1.5,
                param_max: 1.0,
                ..settings(0.05, 0.1)
            },
            (-1.0, 1.0),
        )
        .unwrap();
        let mut err: f64 = 0.0;
        for pt in &hopf.points {
            let (b1, b2) = (p(&hopf, pt, "beta1"), p(&hopf, pt, "beta2"));
            err = err.max(b1.abs()).max(pt.x[0].abs()).max(pt.x[1].abs());
            // Eigenvalues +-sqrt(beta2): +-i omega for beta2 < 0, a neutral saddle beyond.
            let ev = &pt.eigenvalues;
            let r = b2.abs().sqrt();
            let (re, im) = if b2 < 0.0 { (0.0, r) } else { (r, 0.0) };
            err = err
                .max((ev[0][0].abs() - re).abs())
                .max((ev[0][1].abs() - im).abs());
        }
        assert!(err < 1e-9, "Hopf curve error {err}");
        let bt: Vec<_> = hopf
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::BT)
            .collect();
        assert_eq!(bt.len(), 1, "{:?}", hopf.special_points);
        let bp = bt[0].parameters.as_ref().unwrap();
        assert!(bp.get("beta2").unwrap().abs() < 1e-9, "{:?}", bt[0]);
        assert!(
            (bt[0].normal_form.get("b").unwrap() - s).abs() < 1e-8,
            "{:?}",
            bt[0]
        );
        assert!(!hopf
            .special_points
            .iter()
            .any(|s| s.kind == SpecialKind::GH));
    }
}

/// Bautin normal form in real coordinates, `z = x + i y`:
/// `z' = (beta1 + i) z + beta2 z |z|^2 + s z |z|^4`.
struct Bautin(ProblemInfo);
impl Problem for Bautin {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let r2 = u * u + v * v;
        let radial = p[0] + p[1] * r2 + p[2] * r2 * r2;
        f[0] = radial * u - v;
        f[1] = u + radial * v;
    }
}

#[test]
fn generalised_hopf_of_the_bautin_normal_form() {
    // Hopf curve beta1 = 0 (eigenvalues beta1 +- i), l1 = 2 beta2 / omega = 2 beta2 in
    // this engine's normalisation: GH at beta2 = 0.
    let problem = Bautin(info(
        &["x", "y"],
        &[("beta1", 0.0), ("beta2", -1.0), ("s", -1.0)],
    ));
    let branch = continue_hopf_curve(
        &problem,
        &[0.0, -1.0, -1.0],
        1,
        0,
        &[0.0, 0.0],
        1.0,
        &Settings {
            param_min: -1.0,
            param_max: 1.0,
            direction: Direction::Forward,
            ..settings(0.1, 0.2)
        },
        (-1.0, 1.0),
    )
    .unwrap();
    assert!(
        branch.termination.reason.contains("first parameter bound"),
        "{}",
        branch.termination.reason
    );
    for pt in &branch.points {
        assert!(p(&branch, pt, "beta1").abs() < 1e-12 && pt.x[0].abs() < 1e-12);
    }
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::GH]);
    let gh = &branch.special_points[0];
    assert!(
        gh.parameters.as_ref().unwrap().get("beta2").unwrap().abs() < 1e-10,
        "{gh:?}"
    );
    assert!((gh.frequency.unwrap() - 1.0).abs() < 1e-10);
    // l2 = 4 s / omega in the normalisation <q, q> = 1 (module lyapunov).
    assert!(
        (gh.normal_form.get("l2").unwrap() + 4.0).abs() < 1e-9,
        "{gh:?}"
    );
}

/// Fold-Hopf unfolding `x' = beta1 + x^2 - (y^2 + z^2)`,
/// `(y + i z)' = (beta2 + x + i) (y + i z)`.
struct FoldHopf(ProblemInfo);
impl Problem for FoldHopf {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (a, y, z) = (x[0], x[1], x[2]);
        let mu = p[1] + a;
        f[0] = p[0] + a * a - (y * y + z * z);
        f[1] = mu * y - z;
        f[2] = y + mu * z;
    }
}

#[test]
fn zero_hopf_on_the_fold_and_the_hopf_curve() {
    // Equilibria y = z = 0, x^2 = -beta1; eigenvalues 2x and beta2 + x +- i.
    // Fold curve: beta1 = 0, x = 0, eigenvalues 0, beta2 +- i: ZH at beta2 = 0.
    // Hopf curve: x = -beta2, beta1 = -beta2^2, eigenvalues -2 beta2, +-i: ZH at
    // beta2 = 0, omega = 1.
    let problem = FoldHopf(info(&["x", "y", "z"], &[("beta1", 0.0), ("beta2", 0.0)]));
    let fold = continue_fold_curve(
        &problem,
        &[0.0, -0.5],
        1,
        0,
        &[0.0, 0.0, 0.0],
        &Settings {
            param_min: -0.5,
            param_max: 0.5,
            ..settings(0.05, 0.1)
        },
        (-1.0, 1.0),
    )
    .unwrap();
    let zh: Vec<_> = fold
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::ZH)
        .collect();
    assert_eq!(zh.len(), 1, "{:?}", fold.special_points);
    assert!(
        zh[0]
            .parameters
            .as_ref()
            .unwrap()
            .get("beta2")
            .unwrap()
            .abs()
            < 1e-10
    );
    assert!((zh[0].frequency.unwrap() - 1.0).abs() < 1e-10);

    let hopf = continue_hopf_curve(
        &problem,
        &[-0.25, 0.5],
        1,
        0,
        &[-0.5, 0.0, 0.0],
        1.0,
        &Settings {
            param_min: -0.5,
            param_max: 0.7,
            ..settings(0.05, 0.1)
        },
        (-1.0, 1.0),
    )
    .unwrap();
    let mut err: f64 = 0.0;
    for pt in &hopf.points {
        let (b1, b2) = (p(&hopf, pt, "beta1"), p(&hopf, pt, "beta2"));
        err = err.max((b1 + b2 * b2).abs()).max((pt.x[0] + b2).abs());
    }
    assert!(err < 1e-10, "Hopf curve error {err}");
    let zh: Vec<_> = hopf
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::ZH)
        .collect();
    assert_eq!(zh.len(), 1, "{:?}", hopf.special_points);
    assert!(
        zh[0]
            .parameters
            .as_ref()
            .unwrap()
            .get("beta2")
            .unwrap()
            .abs()
            < 1e-10
    );
}

/// Two uncoupled Hopf normal forms with frequencies 1 and 2 and parameters beta1, beta2.
struct DoubleHopf(ProblemInfo);
impl Problem for DoubleHopf {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let r1 = x[0] * x[0] + x[1] * x[1];
        let r2 = x[2] * x[2] + x[3] * x[3];
        f[0] = (p[0] - r1) * x[0] - x[1];
        f[1] = x[0] + (p[0] - r1) * x[1];
        f[2] = (p[1] - r2) * x[2] - x[3] * 2.0;
        f[3] = x[2] * 2.0 + (p[1] - r2) * x[3];
    }
}

#[test]
fn double_hopf_where_the_second_pair_crosses() {
    // Eigenvalues beta1 +- i and beta2 +- 2i: the Hopf curve beta1 = 0 (omega = 1) meets
    // the second Hopf curve beta2 = 0 at an HH point.
    let problem = DoubleHopf(info(
        &["x1", "y1", "x2", "y2"],
        &[("beta1", 0.0), ("beta2", 0.0)],
    ));
    let branch = continue_hopf_curve(
        &problem,
        &[0.0, -0.5],
        1,
        0,
        &[0.0; 4],
        1.0,
        &Settings {
            param_min: -0.5,
            param_max: 0.5,
            direction: Direction::Forward,
            ..settings(0.05, 0.1)
        },
        (-1.0, 1.0),
    )
    .unwrap();
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::HH], "{:?}", branch.special_points);
    let hh = &branch.special_points[0];
    assert!(hh.parameters.as_ref().unwrap().get("beta2").unwrap().abs() < 1e-10);
}

#[test]
fn bad_inputs_are_named() {
    let problem = Cusp(info(&["x"], &[("mu", 0.0), ("lambda", 1.0)]));
    let s = Settings::default();
    let err =
        continue_fold_curve(&problem, &[0.0, 1.0], 0, 0, &[0.0], &s, (-1.0, 1.0)).unwrap_err();
    assert!(
        err.to_string().contains("mu is the continuation parameter"),
        "{err}"
    );
    let err =
        continue_fold_curve(&problem, &[0.0, 1.0], 0, 1, &[0.0], &s, (1.0, -1.0)).unwrap_err();
    assert!(err.to_string().contains("lambda"), "{err}");
    let err =
        continue_hopf_curve(&problem, &[0.0, 1.0], 0, 1, &[0.0], 1.0, &s, (-1.0, 1.0)).unwrap_err();
    assert!(err.to_string().contains("no Hopf"), "{err}");
    // x' = mu - x has no fold: Newton cannot reach a fold curve.
    let linear = Linear(info(&["x"], &[("mu", 0.0), ("lambda", 1.0)]));
    let err = continue_fold_curve(&linear, &[0.0, 1.0], 0, 1, &[0.0], &s, (-1.0, 1.0)).unwrap_err();
    assert!(
        matches!(err, ContinuationError::StartNotConverged { .. }),
        "{err}"
    );
}

/// `x' = mu - lambda^2 x - x`: no folds.
struct Linear(ProblemInfo);
impl Problem for Linear {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] - p[1] * p[1] * x[0] - x[0];
    }
}

#[test]
fn start_correction_is_normal_to_the_curve() {
    // The Hopf curve of the BT normal form is beta1 = 0 (x = y = 0, kappa = -beta2): it
    // lies in beta1 = const, so holding the second parameter (beta1) fixed while
    // correcting a perturbed start would be singular and can drift along the curve (it
    // did: to the neutral saddle beta2 = 0.41). Correcting normal to the tangent lands
    // next to the guess.
    use super::curve::{start_point, DefiningSystem};
    let problem = Bt(info(
        &["x", "y"],
        &[("beta1", 0.0), ("beta2", 0.0), ("s", -1.0)],
    ));
    let (b1, x0) = (5.6e-11, -7.8e-15);
    let eval = super::eval2::Eval2::new(&problem, &[b1, -1.0, -1.0], 1, 0);
    let z = vec![x0, 0.0, -1.0, b1, 1.0];
    let mut sys = super::hopf_curve::HopfSystem::new(eval, &z).unwrap();
    assert_eq!(sys.state_dim(), 2);
    let z0 = start_point(&mut sys, &z, &Settings::default()).unwrap();
    let exact = [0.0, 0.0, -1.0, 0.0, 1.0];
    let err = z0
        .iter()
        .zip(exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-9, "{z0:?}");
}

/// Hopf normal form with `mu = 1 - beta1^2 - beta2^2`: `z' = (mu + i) z - z |z|^2`.
struct HopfCircle(ProblemInfo);
impl Problem for HopfCircle {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let mu = -(p[0] * p[0] + p[1] * p[1]) + 1.0;
        let r2 = x[0] * x[0] + x[1] * x[1];
        f[0] = (mu - r2) * x[0] - x[1];
        f[1] = x[0] + (mu - r2) * x[1];
    }
}

#[test]
fn hopf_circle_is_detected_as_a_closed_curve() {
    // The Hopf curve mu = 0 is the unit circle in (beta1, beta2); from (1, 0) the curve is
    // tangent to beta1 = const, so the run starts along beta2 and must come back.
    let problem = HopfCircle(info(&["x", "y"], &[("beta1", 1.0), ("beta2", 0.0)]));
    let branch = continue_hopf_curve(
        &problem,
        &[1.0, 0.0],
        0,
        1,
        &[0.0, 0.0],
        1.0,
        &Settings {
            direction: Direction::Forward,
            ..settings(0.05, 0.1)
        },
        (-2.0, 2.0),
    )
    .unwrap();
    assert!(
        branch.termination.reason.contains("closed curve"),
        "{}",
        branch.termination.reason
    );
    let mut err: f64 = 0.0;
    let mut turned: f64 = 0.0;
    for pt in &branch.points {
        let (b1, b2) = (p(&branch, pt, "beta1"), p(&branch, pt, "beta2"));
        err = err.max((b1 * b1 + b2 * b2 - 1.0).abs());
        turned = turned.max(b2.atan2(b1).abs());
    }
    assert!(err < 1e-10, "{err}");
    // Went all the way round (the angle reaches pi), with no special points (l1 = -2).
    assert!(turned > 3.1, "{turned}");
    assert!(
        branch.special_points.is_empty(),
        "{:?}",
        branch.special_points
    );
    // Forward starts along +beta2 when beta1 is stationary.
    assert!(p(&branch, &branch.points[1], "beta2") > 0.0);
}
