//! Engine behaviour on small constructed systems: closed curves, neutral saddles versus
//! Hopf points, the dynamic-size kernel against the fixed-size one, and stop reasons.

use continuation::{
    continue_branch, Branch, Direction, Parameter, Problem, ProblemInfo, Scalar, Settings,
    SpecialKind,
};

fn info(variables: &[&str], parameters: &[(&str, f64)], start: Vec<f64>) -> ProblemInfo {
    ProblemInfo {
        name: "test".into(),
        description: String::new(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters: parameters
            .iter()
            .map(|(n, v)| Parameter::new(n, *v, ""))
            .collect(),
        derived: vec![],
        start,
    }
}

fn kinds(branch: &Branch) -> Vec<SpecialKind> {
    branch.special_points.iter().map(|s| s.kind).collect()
}

/// x' = x^2 + lambda^2 - 1: the branch is the unit circle, a closed curve.
struct Circle(ProblemInfo);
impl Problem for Circle {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = x[0] * x[0] + p[0] * p[0] - 1.0;
    }
}

#[test]
fn a_closed_curve_stops_when_it_returns_to_its_start() {
    let problem = Circle(info(&["x"], &[("lambda", 0.0)], vec![1.2]));
    let settings = Settings {
        ds_max: 0.1,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &[0.0], 0, &[1.2], &settings).unwrap();
    assert!(
        branch.termination.reason.contains("closed curve"),
        "{}",
        branch.termination.reason
    );
    assert_eq!(kinds(&branch), vec![SpecialKind::LP, SpecialKind::LP]);
    for lp in &branch.special_points {
        assert!((lp.parameter.abs() - 1.0).abs() < 1e-12 && lp.x[0].abs() < 1e-6);
    }
    // Arclength of the trace is about one circumference.
    let length: f64 = branch
        .points
        .windows(2)
        .map(|w| {
            ((w[1].x[0] - w[0].x[0]).powi(2) + (w[1].parameter - w[0].parameter).powi(2)).sqrt()
        })
        .sum();
    assert!(
        (length - 2.0 * std::f64::consts::PI).abs() < 0.2,
        "{length}"
    );
    // Upper half (x > 0) unstable (f_x = 2x), lower half stable.
    assert!(branch
        .points
        .iter()
        .all(|p| p.x[0].abs() < 1e-9 || p.stable == (p.x[0] < 0.0)));
}

/// x1' = (1 + lambda) x1, x2' = -x2 + x1: eigenvalues 1 + lambda and -1, whose sum
/// vanishes at lambda = 0 with real eigenvalues +-1: a neutral saddle, not a Hopf point.
struct Saddle(ProblemInfo);
impl Problem for Saddle {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = (p[0] + 1.0) * x[0];
        f[1] = x[0] - x[1];
    }
}

#[test]
fn a_neutral_saddle_is_reported_as_nse_never_as_hopf() {
    let problem = Saddle(info(&["x1", "x2"], &[("lambda", -0.5)], vec![0.0, 0.0]));
    let settings = Settings {
        param_max: 0.5,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &[-0.5], 0, &[0.0, 0.0], &settings).unwrap();
    assert_eq!(kinds(&branch), vec![SpecialKind::NSE]);
    let nse = &branch.special_points[0];
    assert!(nse.parameter.abs() < 1e-10);
    assert!(nse.frequency.is_none());
}

/// The cusp x0' = mu + x0 - x0^3 driving `k` stable linear modes x_i' = x0 - i x_i.
struct DrivenCusp(ProblemInfo);
impl Problem for DrivenCusp {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] + x[0] - x[0] * x[0] * x[0];
        for i in 1..x.len() {
            f[i] = x[0] - x[i] * i as f64;
        }
    }
}

fn driven_cusp(n: usize) -> Branch {
    let names: Vec<String> = (0..n).map(|i| format!("x{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let start: Vec<f64> = (0..n)
        .map(|i| if i == 0 { -1.3 } else { -1.3 / i as f64 })
        .collect();
    let problem = DrivenCusp(info(&refs, &[("mu", -1.0)], start.clone()));
    let settings = Settings {
        param_min: -1.0,
        param_max: 1.0,
        ..Settings::default()
    };
    continue_branch(&problem, &[-1.0], 0, &start, &settings).unwrap()
}

#[test]
fn the_dynamic_size_kernel_agrees_with_the_fixed_size_one() {
    // n = 3 runs on stack-allocated 4x4 matrices, n = 11 on heap matrices.
    let small = driven_cusp(3);
    let large = driven_cusp(11);
    assert_eq!(kinds(&small), vec![SpecialKind::LP, SpecialKind::LP]);
    assert_eq!(kinds(&large), kinds(&small));
    let mu_fold = 2.0 / (3.0 * 3f64.sqrt());
    for (s, l) in small.special_points.iter().zip(&large.special_points) {
        assert!((s.parameter.abs() - mu_fold).abs() < 1e-12);
        assert!((l.parameter.abs() - mu_fold).abs() < 1e-12);
        assert!((s.x[0] - l.x[0]).abs() < 1e-9);
    }
    // Eigenvalues of the driven modes are -i: the largest-real-part one decides stability.
    assert_eq!(large.points[0].eigenvalues.len(), 11);
    assert!((large.points[0].eigenvalues[10][0] + 10.0).abs() < 1e-9);
}

/// Brusselator plus a decoupled stable mode: a Hopf point found through the Schur path.
struct Brusselator3(ProblemInfo);
impl Problem for Brusselator3 {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let u2v = u * u * v;
        f[0] = p[0] - (p[1] + 1.0) * u + u2v;
        f[1] = p[1] * u - u2v;
        f[2] = -x[2] * 3.0;
    }
}

#[test]
fn hopf_in_three_dimensions_matches_the_planar_brusselator() {
    let problem = Brusselator3(info(
        &["x", "y", "z"],
        &[("A", 1.5), ("B", 1.0)],
        vec![1.5, 0.7, 0.0],
    ));
    let settings = Settings {
        param_max: 4.0,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &[1.5, 1.0], 1, &[1.5, 0.7, 0.0], &settings).unwrap();
    assert_eq!(kinds(&branch), vec![SpecialKind::H]);
    let h = &branch.special_points[0];
    assert!((h.parameter - 3.25).abs() < 1e-10);
    assert!((h.frequency.unwrap() - 1.5).abs() < 1e-9);
    assert!(h.normal_form.get("l1").unwrap() < 0.0);
    // Unstable after the Hopf point: one complex pair in the right half plane.
    assert_eq!(branch.points.last().unwrap().unstable, 2);
}

/// x' = lambda x - 1: x = 1/lambda blows up as lambda -> 0.
struct Blowup(ProblemInfo);
impl Problem for Blowup {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] * x[0] - 1.0;
    }
}

#[test]
fn the_state_bound_stops_a_diverging_branch() {
    let problem = Blowup(info(&["x"], &[("lambda", 1.0)], vec![1.0]));
    let settings = Settings {
        direction: Direction::Backward,
        state_bound: 100.0,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &[1.0], 0, &[1.0], &settings).unwrap();
    assert!(
        branch.termination.reason.contains("state bound"),
        "{}",
        branch.termination.reason
    );
    assert!(branch.points.last().unwrap().x[0] > 100.0);
    assert!(branch
        .points
        .iter()
        .all(|p| (p.parameter * p.x[0] - 1.0).abs() < 1e-9));
}

#[test]
fn every_accepted_point_is_counted_for_progress_displays() {
    let problem = Circle(info(&["x"], &[("lambda", 0.0)], vec![1.2]));
    let before = continuation::progress::points_accepted();
    let branch = continue_branch(&problem, &[0.0], 0, &[1.2], &Settings::default()).unwrap();
    // Other tests of this binary may run at the same time and only add to the count.
    let counted = continuation::progress::points_accepted() - before;
    assert!(
        counted >= branch.points.len() - 1,
        "{counted} counted, {} points",
        branch.points.len()
    );
}
