//! Forced responses against closed forms: the linear oscillator's amplitude and Floquet
//! multipliers, and the bad inputs.

use std::f64::consts::PI;

use nalgebra::Complex;

use super::{continue_forced, ForcedMethod, ForcedSettings, HarmonicBalanceSettings};
use crate::branch::{BranchKind, SpecialKind};
use crate::error::ContinuationError;
use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};
use crate::settings::{Direction, Settings};

/// `x'' + 2 mu x' + x = F cos(Omega t)` as `x' = v, v' = -x - 2 mu v + F cos(Omega t)`,
/// period `2 pi / Omega`; parameters `Omega, mu, F`.
struct Linear(ProblemInfo);

impl Problem for Linear {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        let (omega, mu, force) = (p[0], p[1], p[2]);
        f[0] = x[1];
        f[1] = -x[0] - x[1] * mu * 2.0 + force * (omega * t).cos();
    }
    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        Some(p[0].recip() * (2.0 * PI))
    }
}

fn linear(omega: f64, mu: f64) -> Linear {
    Linear(ProblemInfo {
        name: "linear-forced".into(),
        description: String::new(),
        variables: vec!["x".into(), "v".into()],
        parameters: vec![
            Parameter::new("Omega", omega, ""),
            Parameter::new("mu", mu, ""),
            Parameter::new("F", 0.1, ""),
        ],
        derived: vec![],
        start: vec![0.0, 0.0],
    })
}

/// The same oscillator without forcing: autonomous, no period.
struct Free(ProblemInfo);

impl Problem for Free {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = x[1];
        f[1] = -x[0] - x[1] * p[1] * 2.0;
    }
}

fn settings(min: f64, max: f64) -> Settings {
    Settings {
        ds: 0.02,
        ds_max: 0.05,
        param_min: min,
        param_max: max,
        direction: Direction::Both,
        tolerance: 1e-12,
        residual_tolerance: 1e-10,
        ..Settings::default()
    }
}

fn mesh(ntst: usize, ncol: usize) -> ForcedSettings {
    ForcedSettings {
        collocation: crate::cycles::CycleSettings {
            ntst,
            ncol,
            ..Default::default()
        },
        transient_periods: 150,
        ..ForcedSettings::default()
    }
}

/// Harmonic balance with `harmonics` harmonics.
fn balance(harmonics: usize) -> ForcedSettings {
    ForcedSettings {
        method: ForcedMethod::HarmonicBalance,
        harmonic_balance: HarmonicBalanceSettings {
            harmonics,
            ..HarmonicBalanceSettings::default()
        },
        transient_periods: 150,
        ..ForcedSettings::default()
    }
}

#[test]
fn linear_oscillator_amplitude_and_multipliers_match_the_closed_forms() {
    linear_oscillator_matches_the_closed_forms(&mesh(40, 6));
}

/// Harmonic balance is exact on a linear response (all harmonics above the first
/// vanish) and so is Hill's method (a constant Jacobian): both to rounding.
#[test]
fn linear_oscillator_by_harmonic_balance_matches_the_closed_forms() {
    linear_oscillator_matches_the_closed_forms(&balance(3));
}

/// `x'' + 0.2 x' + x = 0.1 cos(Omega t)`, Omega from 0.6 to 1.4 both ways by `method`:
/// every point's first-harmonic amplitudes, period and multipliers against the closed
/// forms to 1e-10, and no special point but the ends.
fn linear_oscillator_matches_the_closed_forms(method: &ForcedSettings) {
    let (mu, force) = (0.1, 0.1);
    let problem = linear(1.0, mu);
    let p = problem.info().default_parameters();
    let branch =
        continue_forced(&problem, &p, 0, &[0.0, 0.0], &settings(0.6, 1.4), method).unwrap();
    assert_eq!(branch.kind, Some(BranchKind::Forced));
    assert!(branch.points.len() > 20, "{} points", branch.points.len());
    let (first, last) = (&branch.points[0], branch.points.last().unwrap());
    assert!((first.parameter - 0.6).abs() < 1e-12 && (last.parameter - 1.4).abs() < 1e-12);
    let (mut worst_amplitude, mut worst_multiplier) = (0.0f64, 0.0f64);
    for point in &branch.points {
        let w = point.parameter;
        let amplitude = force / ((1.0 - w * w).powi(2) + (2.0 * mu * w).powi(2)).sqrt();
        let h1 = point.derived.get("h1_x").unwrap();
        worst_amplitude = worst_amplitude.max((h1 - amplitude).abs());
        let hv = point.derived.get("h1_v").unwrap();
        worst_amplitude = worst_amplitude.max((hv - w * amplitude).abs());
        assert!((point.period.unwrap() - 2.0 * PI / w).abs() < 1e-12);
        // exp((-mu +- i sqrt(1 - mu^2)) T)
        let period = 2.0 * PI / w;
        let exact = (Complex::new(-mu, (1.0 - mu * mu).sqrt()) * period).exp();
        let exact = Complex::new(exact.re, exact.im.abs());
        assert_eq!(point.multipliers.len(), 2);
        for m in &point.multipliers {
            let z = Complex::new(m[0], m[1].abs());
            worst_multiplier = worst_multiplier.max((z - exact).norm());
        }
        assert!(point.stable && point.unstable == 0);
    }
    eprintln!("worst errors: amplitude {worst_amplitude:e}, multiplier {worst_multiplier:e}");
    assert!(
        worst_amplitude < 1e-10,
        "amplitude error {worst_amplitude:e}"
    );
    assert!(
        worst_multiplier < 1e-10,
        "multiplier error {worst_multiplier:e}"
    );
    // A linear response has no fold, period doubling or torus point.
    assert!(
        branch
            .special_points
            .iter()
            .all(|s| s.kind == SpecialKind::EP || s.kind == SpecialKind::UZ),
        "{:?}",
        branch.special_points
    );
}

/// `u' = 1 - lambda^2 - u^2`, `v' = -v + cos(w t)` with the forcing period declared `2 pi`:
/// its periodic responses are `u` constant on the circle `lambda^2 + u^2 = 1`, with folds
/// at `lambda = +-1`, and `v` the linear response `(cos(w t) + w sin(w t)) / (1 + w^2)`;
/// over a period `P` the multipliers are `exp(-2 P u)` and `exp(-P)`. With `w = 1` the
/// responses have the forcing period, with `w = 1/2` twice it (a subharmonic response).
struct Circle(ProblemInfo, f64);

impl Problem for Circle {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        f[0] = -(p[0] * p[0]) - x[0] * x[0] + 1.0;
        f[1] = -x[1] + (t * self.1).cos();
    }
    fn forcing_period<S: Scalar>(&self, _p: &[S]) -> Option<S> {
        Some(S::from(2.0 * PI))
    }
}

fn circle(w: f64) -> Circle {
    Circle(
        ProblemInfo {
            name: "circle-forced".into(),
            description: String::new(),
            variables: vec!["u".into(), "v".into()],
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![0.5, 0.0],
        },
        w,
    )
}

/// Harmonic balance with `--subharmonic 2` continues the responses of period twice the
/// forcing period of [`Circle`] at `w = 1/2` (no response of the forcing period exists):
/// every point on the circle, `v(0) = 1 / (1 + 1/4)`, the multipliers over `4 pi` in closed
/// form.
#[test]
fn a_subharmonic_response_is_continued_by_harmonic_balance() {
    let problem = circle(0.5);
    let run = Settings {
        ds_max: 0.1,
        max_steps: 30,
        direction: Direction::Forward,
        ..settings(-0.9, 0.9)
    };
    let mut method = balance(6);
    method.harmonic_balance.subharmonic = 2;
    let branch = continue_forced(&problem, &[0.0], 0, &[0.5, 0.0], &run, &method).unwrap();
    assert!(branch.points.len() > 5, "{}", branch.termination.reason);
    let period = 4.0 * PI;
    for p in &branch.points {
        let (u, v) = (p.x[0], p.x[1]);
        assert!((p.parameter.powi(2) + u * u - 1.0).abs() < 1e-9, "{p:?}");
        assert!((v - 0.8).abs() < 1e-9, "v(0) = {v}");
        let mut want = [(-2.0 * period * u).exp(), (-period).exp()];
        want.sort_by(|a, b| b.total_cmp(a));
        let got: Vec<f64> = p.multipliers.iter().map(|m| m[0]).collect();
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-9, "multipliers {got:?}, want {want:?}");
        }
    }
}

/// The responses of [`Circle`] form a closed curve: on a fixed mesh (collocation without
/// adaptation) and by harmonic balance the run ends as a closed curve, with both folds at
/// `lambda = +-1` and the multipliers of the closed form.
#[test]
fn a_closed_curve_of_responses_ends_the_run_with_its_folds_located() {
    let problem = circle(1.0);
    let run = Settings {
        ds_max: 0.1,
        direction: Direction::Forward,
        ..settings(-2.0, 2.0)
    };
    let mut fixed_mesh = mesh(20, 4);
    fixed_mesh.collocation.adapt_every = 0;
    for method in [fixed_mesh, balance(3)] {
        let name = format!("{:?}", method.method);
        let branch = continue_forced(&problem, &[0.0], 0, &[0.5, 0.0], &run, &method).unwrap();
        assert!(
            branch.termination.is_closed(),
            "{name}: {}",
            branch.termination.reason
        );
        let mut folds: Vec<f64> = branch
            .special_points
            .iter()
            .filter(|sp| sp.kind == SpecialKind::LPC)
            .map(|sp| sp.parameter)
            .collect();
        folds.sort_by(f64::total_cmp);
        assert_eq!(folds.len(), 2, "{name}: folds {folds:?}");
        assert!(
            (folds[0] + 1.0).abs() < 1e-8 && (folds[1] - 1.0).abs() < 1e-8,
            "{name}: {folds:?}"
        );
        for p in &branch.points {
            // The state at t = 0; u is constant on a response.
            let u = p.x[0];
            let circle = p.parameter.powi(2) + u * u - 1.0;
            assert!(
                circle.abs() < 1e-8,
                "{name}: lambda^2 + u^2 - 1 = {circle:e}"
            );
            let mut want = [(-4.0 * PI * u).exp(), (-2.0 * PI).exp()];
            want.sort_by(|a, b| b.total_cmp(a));
            let got: Vec<f64> = p.multipliers.iter().map(|m| m[0]).collect();
            // Relative: the unstable multiplier reaches exp(4 pi) = 3e5.
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() < 1e-7 * w,
                    "{name}: multipliers {got:?}, want {want:?}"
                );
            }
        }
    }
}

/// Harmonic balance ends at the first response whose forcing period `2 pi / Omega`
/// exceeds `max_period` (its period is no unknown: it follows from `Omega`).
#[test]
fn harmonic_balance_stops_beyond_the_period_bound() {
    let problem = linear(1.0, 0.1);
    let params = problem.info().default_parameters();
    let run = Settings {
        direction: Direction::Backward,
        ..settings(0.5, 1.5)
    };
    let mut method = balance(3);
    method.collocation.max_period = 7.0;
    let branch = continue_forced(&problem, &params, 0, &[0.0, 0.0], &run, &method).unwrap();
    assert_eq!(
        branch.termination.reason,
        "backward: period bound 7 reached"
    );
    let periods: Vec<f64> = branch.points.iter().map(|p| p.period.unwrap()).collect();
    let (last, before) = periods.split_last().unwrap();
    assert!(
        *last > 7.0 && before.iter().all(|&t| t <= 7.0),
        "{periods:?}"
    );
    for p in &branch.points {
        let want = 2.0 * PI / p.parameter;
        assert!((p.period.unwrap() - want).abs() < 1e-12, "{p:?}");
    }
}

#[test]
fn an_autonomous_problem_has_no_forced_response() {
    let problem = Free(linear(1.0, 0.1).0);
    let p = problem.info().default_parameters();
    let e = continue_forced(
        &problem,
        &p,
        0,
        &[0.0, 0.0],
        &settings(0.6, 1.4),
        &mesh(20, 4),
    )
    .unwrap_err();
    assert!(matches!(e, ContinuationError::NotForced { .. }), "{e}");
    assert!(e.to_string().contains("linear-forced"), "{e}");
}

#[test]
fn a_period_that_is_not_positive_and_finite_is_refused() {
    for omega in [0.0, -1.0] {
        let problem = linear(omega, 0.1);
        let p = problem.info().default_parameters();
        let e = continue_forced(
            &problem,
            &p,
            0,
            &[0.0, 0.0],
            &settings(-2.0, 2.0),
            &mesh(20, 4),
        )
        .unwrap_err();
        assert!(
            matches!(e, ContinuationError::InvalidForcingPeriod { at, .. } if at == omega),
            "{e}"
        );
    }
}

/// `x'' + 2 mu x' + x + alpha x^3 = F cos(Omega t)` with the parameters and defaults of
/// `problems/models/duffing-forced.toml` (Omega 0.9, mu 0.01, alpha 0.1, F 0.03).
struct Duffing(ProblemInfo);

impl Problem for Duffing {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        let (omega, mu, alpha, force) = (p[0], p[1], p[2], p[3]);
        f[0] = x[1];
        f[1] = -x[1] * mu * 2.0 - x[0] - alpha * x[0].powi(3) + force * (omega * t).cos();
    }
    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        Some(p[0].recip() * (2.0 * PI))
    }
}

fn duffing() -> Duffing {
    Duffing(ProblemInfo {
        name: "duffing-forced".into(),
        description: String::new(),
        variables: vec!["x".into(), "v".into()],
        parameters: vec![
            Parameter::new("Omega", 0.9, ""),
            Parameter::new("mu", 0.01, ""),
            Parameter::new("alpha", 0.1, ""),
            Parameter::new("F", 0.03, ""),
        ],
        derived: vec![],
        start: vec![0.0, 0.0],
    })
}

/// The forced Duffing response over Omega 0.85..1.25 (both folds of the resonance) by
/// collocation (NTST 40, NCOL 6) and by harmonic balance (H 9): the folds' Omega and
/// h1_x, and h1_x at the UZ points of common Omega values (five frequencies, three of
/// them met on all three sheets), agree to 1e-8, and so do the stability verdicts.
#[test]
fn duffing_by_harmonic_balance_agrees_with_collocation() {
    let problem = duffing();
    let p = problem.info().default_parameters();
    let mut run = settings(0.85, 1.25);
    run.at = [0.88, 1.0, 1.04, 1.05, 1.06, 1.2]
        .iter()
        .map(|&value| crate::settings::ParameterValue {
            parameter: "Omega".into(),
            value,
        })
        .collect();
    let by = |method: &ForcedSettings| {
        continue_forced(&problem, &p, 0, &[0.0, 0.0], &run, method).unwrap()
    };
    let collocation = by(&mesh(40, 6));
    let hb = by(&balance(9));
    type Located = (f64, f64, Vec<Complex<f64>>);
    let of = |b: &crate::branch::Branch, kind: SpecialKind| -> Vec<Located> {
        b.special_points
            .iter()
            .filter(|s| s.kind == kind)
            .map(|s| {
                let multipliers = s.multipliers.iter().map(|m| Complex::new(m[0], m[1]));
                (
                    s.parameter,
                    s.derived.get("h1_x").unwrap(),
                    multipliers.collect(),
                )
            })
            .collect()
    };
    let (mut worst, mut worst_multiplier) = (0.0f64, 0.0f64);
    for kind in [SpecialKind::LPC, SpecialKind::UZ] {
        let (a, b) = (of(&collocation, kind), of(&hb, kind));
        assert_eq!(a.len(), b.len(), "{kind:?}: {a:?} vs {b:?}");
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x.0 - y.0).abs()).max((x.1 - y.1).abs());
            assert_eq!(x.2.len(), 2);
            assert_eq!(y.2.len(), 2);
            for (u, v) in x.2.iter().zip(&y.2) {
                worst_multiplier = worst_multiplier.max((u - v).norm());
            }
        }
    }
    assert_eq!(of(&hb, SpecialKind::LPC).len(), 2);
    assert_eq!(of(&hb, SpecialKind::UZ).len(), 12);
    eprintln!("worst difference between the methods: {worst:e}, multipliers {worst_multiplier:e}");
    assert!(worst < 1e-8, "{worst:e}");
    assert!(worst_multiplier < 1e-8, "{worst_multiplier:e}");
}
