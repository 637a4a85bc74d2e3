//! Unit tests of the collocation system: the condensed solve against a dense LU of the
//! whole system, and the monodromy matrix against the matrix exponential.

use nalgebra::DMatrix;

use super::collocation::{Border, Discretisation, Time};
use crate::eval::Evaluator;
use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

/// A nonlinear 3-D system with every Jacobian entry nonzero:
/// `x' = a y - x z + sin(y)`, `y' = -x + a z^2 - y`, `z' = x y - a z + cos(x)`.
struct Coupled(ProblemInfo);
impl Problem for Coupled {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let a = p[0];
        f[0] = a * x[1] - x[0] * x[2] + x[1].sin();
        f[1] = -x[0] + a * x[2] * x[2] - x[1];
        f[2] = x[0] * x[1] - a * x[2] + x[0].cos();
    }
}

/// The linear system `x' = A x` with `A = [[-a, w], [-w, -a]]`, parameters `a`, `w`.
struct Linear(ProblemInfo);
impl Problem for Linear {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = -p[0] * x[0] + p[1] * x[1];
        f[1] = -p[1] * x[0] - p[0] * x[1];
    }
}

fn info(name: &str, variables: &[&str], parameters: &[&str]) -> ProblemInfo {
    ProblemInfo {
        name: name.into(),
        description: String::new(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters: parameters
            .iter()
            .map(|p| Parameter::new(p, 1.0, ""))
            .collect(),
        derived: vec![],
        start: vec![0.0; variables.len()],
    }
}

/// A deterministic pseudo-random sequence in [-1, 1] (no dependency on a RNG crate).
fn noise(k: usize) -> f64 {
    ((k as f64 * 12.9898 + 1.0).sin() * 43758.5453).fract()
}

#[test]
fn condensed_solve_equals_dense_lu_of_the_whole_collocation_system() {
    let problem = Coupled(info("coupled", &["x", "y", "z"], &["a"]));
    for (ntst, ncol) in [(7, 3), (5, 4), (3, 1), (4, 6)] {
        let mut disc = Discretisation::uniform(3, ntst, ncol);
        // A non-uniform mesh.
        for (j, tau) in disc.mesh.iter_mut().enumerate() {
            let s = j as f64 / ntst as f64;
            *tau = s + 0.2 * s * (1.0 - s) * (s - 0.3);
        }
        let mut eval = Evaluator::new(&problem, &[0.7], 0);
        let mut y: Vec<f64> = (0..disc.unknowns()).map(|k| 0.5 * noise(k)).collect();
        let (pi, li) = (disc.period_index(), disc.param_index());
        y[pi] = 3.0;
        y[li] = 0.8;
        let phase = Border {
            coefficients: (0..disc.unknowns()).map(|k| noise(k + 1000)).collect(),
            rhs: 0.3,
        };
        let arclength = Border {
            coefficients: (0..disc.unknowns()).map(|k| noise(k + 5000)).collect(),
            rhs: -0.2,
        };
        let system = disc.assemble(&mut eval, Time::Autonomous, &y, [&phase, &arclength], true);
        let (a, b) = system.to_dense();
        let dense = a.clone().lu().solve(&b).unwrap();
        let condensed = system.solve().unwrap().x;
        let scale = dense.amax();
        for (d, c) in dense.iter().zip(&condensed) {
            assert!(
                (d - c).abs() <= 1e-10 * (1.0 + scale),
                "ntst {ntst} ncol {ncol}: {d} vs {c}"
            );
        }
        // The dense matrix is the Jacobian: its columns match finite differences of the
        // residual (collocation and periodicity rows), a check of the assembly itself.
        let rows = disc.unknowns() - 2;
        let mut r0 = vec![0.0; rows];
        let mut r1 = vec![0.0; rows];
        disc.residual(&mut eval, Time::Autonomous, &y, &mut r0);
        for (i, col) in [0, 4, disc.unknowns() / 2, pi, li].into_iter().enumerate() {
            let h = 1e-6;
            let mut z = y.clone();
            z[col] += h;
            disc.residual(&mut eval, Time::Autonomous, &z, &mut r1);
            for r in 0..rows {
                let fd = (r1[r] - r0[r]) / h;
                assert!(
                    (fd - a[(r, col)]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "case {i}: row {r} col {col}: {fd} vs {}",
                    a[(r, col)]
                );
            }
            // Right-hand side is minus the residual.
            assert!((b[i] + r0[i]).abs() < 1e-14);
        }
        disc.mesh = (0..=ntst).map(|j| j as f64 / ntst as f64).collect();
    }
}

#[test]
fn monodromy_of_a_linear_system_is_the_matrix_exponential() {
    // x' = A x, A = [[-a, w], [-w, -a]]: Phi(T) = e^{-a T} [[cos wT, sin wT], [-sin wT, cos wT]].
    let problem = Linear(info("linear", &["x", "y"], &["a", "w"]));
    let (a, w, period) = (0.3, 2.0, 1.7);
    let mut eval = Evaluator::new(&problem, &[a, w], 0);
    let exact = {
        let (c, s) = ((w * period).cos(), (w * period).sin());
        DMatrix::from_row_slice(2, 2, &[c, s, -s, c]) * (-a * period).exp()
    };
    let mut errors = Vec::new();
    for ntst in [4, 8] {
        let disc = Discretisation::uniform(2, ntst, 2);
        let mut y = vec![0.0; disc.unknowns()];
        y[disc.period_index()] = period;
        y[disc.param_index()] = a;
        let border = Border {
            coefficients: vec![1.0; disc.unknowns()],
            rhs: 0.0,
        };
        let m = disc
            .assemble(&mut eval, Time::Autonomous, &y, [&border, &border], false)
            .monodromy()
            .unwrap();
        let m = m.matrix();
        errors.push((m - &exact).amax());
    }
    // Gauss collocation with m = 2 is superconvergent of order 2m = 4 at mesh points:
    // halving h divides the error by about 16.
    let ratio = errors[0] / errors[1];
    assert!(
        errors[1] < 1e-4 && (12.0..20.0).contains(&ratio),
        "{errors:?}"
    );
    let disc = Discretisation::uniform(2, 20, 4);
    let mut y = vec![0.0; disc.unknowns()];
    y[disc.period_index()] = period;
    y[disc.param_index()] = a;
    let border = Border {
        coefficients: vec![1.0; disc.unknowns()],
        rhs: 0.0,
    };
    let m = disc
        .assemble(&mut eval, Time::Autonomous, &y, [&border, &border], false)
        .monodromy()
        .unwrap();
    let error = (m.matrix() - exact).amax();
    assert!(error < 1e-12, "{error}");
}

/// `z' = (mu + i) z - |z|^2 z` in `x + i y = z`: Hopf at `mu = 0`, `omega = 1`.
struct HopfNormalForm(ProblemInfo);
impl Problem for HopfNormalForm {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        f[0] = (p[0] - r2) * x[0] - x[1];
        f[1] = (p[0] - r2) * x[1] + x[0];
    }
}

#[test]
fn a_wrong_hopf_frequency_is_refused_and_max_steps_ends_the_run_with_its_reason() {
    use crate::branch::Branch;
    use crate::cycles::{continue_cycles, CycleSettings, HopfPoint};
    use crate::settings::Settings;
    let problem = HopfNormalForm(info("hopf", &["x", "y"], &["mu"]));
    let hopf = |frequency: f64| HopfPoint {
        x: vec![0.0, 0.0],
        parameter: 0.0,
        frequency,
    };
    let settings = Settings {
        max_steps: 3,
        ..Settings::default()
    };
    let cycle = CycleSettings::default();
    let err = continue_cycles(&problem, &[0.0], 0, &hopf(1.5), &settings, &cycle).unwrap_err();
    assert!(err.to_string().contains("omega = 1.5"), "{err}");
    let err = continue_cycles(
        &problem,
        &[0.0],
        0,
        &hopf(1.0),
        &settings,
        &CycleSettings {
            ncol: 0,
            ..cycle.clone()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("ncol = 0"), "{err}");
    let branch = continue_cycles(&problem, &[0.0], 0, &hopf(1.0), &settings, &cycle).unwrap();
    assert_eq!(
        branch.termination.reason,
        "maximum number of steps (3) reached"
    );
    assert_eq!(branch.points.len(), 4);
    // The first point is the Hopf point itself: amplitude 0, period 2 pi, and the
    // stationary monodromy exp(T f_x) = identity (f_x = rotation by omega T = 2 pi).
    let first = &branch.points[0];
    assert!((first.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-14);
    assert!(first.multipliers.iter().all(|m| (m[0] - 1.0).abs() < 1e-10));
    // Cycle fields survive a JSON round trip; the profile has N m + 1 nodes.
    let back = Branch::from_json(&branch.to_json(), "test").unwrap();
    assert_eq!(back, branch);
    let profile = back.points[0].profile.as_ref().unwrap();
    assert_eq!(
        (profile.t.len(), profile.x.len(), profile.mesh.len()),
        (81, 81, 21)
    );
}

/// `x' = p x - y`, `y' = x + p y`: at `p = 0` every orbit is a cycle of period `2 pi`, so
/// the family from the Hopf point is vertical in `p` and its tangent's `p` component is
/// rounding noise. Issue 16, defect 6: that noise changed sign and gave spurious LPC
/// points at `p ~ 1e-15`.
struct LinearCentre(ProblemInfo);
impl Problem for LinearCentre {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] * x[0] - x[1];
        f[1] = x[0] + p[0] * x[1];
    }
}

#[test]
fn a_vertical_family_of_a_linear_centre_has_no_fold() {
    let problem = LinearCentre(ProblemInfo {
        name: "centre".into(),
        description: String::new(),
        variables: vec!["x".into(), "y".into()],
        parameters: vec![Parameter::new("p", 0.0, "")],
        derived: vec![],
        start: vec![0.0, 0.0],
    });
    let settings = crate::settings::Settings {
        max_steps: 300,
        ds_max: 0.05,
        param_min: -1.0,
        param_max: 1.0,
        ..crate::settings::Settings::default()
    };
    let hopf = crate::cycles::HopfPoint {
        x: vec![0.0, 0.0],
        parameter: 0.0,
        frequency: 1.0,
    };
    let cycle = crate::cycles::CycleSettings::default();
    let branch =
        crate::cycles::continue_cycles(&problem, &[0.0], 0, &hopf, &settings, &cycle).unwrap();
    assert!(branch.points.len() > 100, "{}", branch.points.len());
    assert!(branch.points.iter().all(|p| p.parameter.abs() < 1e-9));
    assert!(branch
        .points
        .iter()
        .all(|p| (p.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-9));
    assert!(
        branch.special_points.is_empty(),
        "{:?}",
        branch.special_points
    );
}
