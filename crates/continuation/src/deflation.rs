//! Deflated Newton's method (Farrell, Birkisson and Funke, "Deflation techniques for
//! finding distinct solutions of nonlinear partial differential equations", SIAM J. Sci.
//! Comput. 37, 2015): once a root `x_i` of `f(x, lambda) = 0` (fixed `lambda`) is known,
//! Newton is run on the deflated residual `g(x) = M(x) f(x)` with
//! `M(x) = prod_i (|x - x_i|^-p + shift)`, which has the same roots as `f` except the
//! known ones (there `M` blows up faster than `f` vanishes), so the iteration does not
//! converge to a root twice.
//!
//! The Newton step of `g` needs no extra linear solve: with the ordinary Newton step
//! `d = -f_x^-1 f`, the Sherman-Morrison formula on `g_x = M f_x + f (grad M)^T` gives the
//! deflated step `tau d` with `tau = 1 / (1 - d . grad ln M)` (Farrell et al., section 3).

use nalgebra::{DMatrix, DVector, Dyn};

use crate::corrector::max_norm;
use crate::eval::Evaluator;
use crate::linalg::AugDim;
use crate::problem::DynProblem;
use crate::settings::Settings;

/// The deflation operator `M(x) = prod_i (|x - x_i|^-power + shift)` over the known roots.
#[derive(Clone, Debug, PartialEq)]
pub struct Deflation {
    power: f64,
    shift: f64,
    roots: Vec<Vec<f64>>,
}

impl Default for Deflation {
    /// `power = 2`, `shift = 1`, the choice of Farrell et al.
    fn default() -> Self {
        Deflation::new(2.0, 1.0)
    }
}

impl Deflation {
    /// A deflation with no known roots; `power > 0`, `shift >= 0` (the shift keeps the
    /// deflated residual from vanishing far from the known roots).
    pub fn new(power: f64, shift: f64) -> Self {
        Deflation {
            power,
            shift,
            roots: Vec::new(),
        }
    }

    /// Deflates the root `x` from now on.
    pub fn add(&mut self, x: Vec<f64>) {
        self.roots.push(x);
    }

    /// `M(x)`: the oracle of the tests of [`Deflation::log_gradient`].
    #[cfg(test)]
    pub fn value(&self, x: &[f64]) -> f64 {
        self.roots
            .iter()
            .map(|r| distance_squared(x, r).powf(-0.5 * self.power) + self.shift)
            .product()
    }

    /// `grad ln M(x)` into `out`; `false` when `x` coincides with a known root.
    pub fn log_gradient(&self, x: &[f64], out: &mut [f64]) -> bool {
        out.iter_mut().for_each(|v| *v = 0.0);
        for r in &self.roots {
            let s = distance_squared(x, r);
            if s == 0.0 {
                return false;
            }
            // d/dx ln(s^(-p/2) + shift) = -p s^(-p/2 - 1) (x - r) / (s^(-p/2) + shift)
            let sp = s.powf(-0.5 * self.power);
            let c = -self.power * sp / s / (sp + self.shift);
            for ((o, xi), ri) in out.iter_mut().zip(x).zip(r) {
                *o += c * (xi - ri);
            }
        }
        true
    }

    /// The factor `tau = 1 / (1 - d . grad ln M(x))` that turns the Newton step `d` of `f`
    /// at `x` into the Newton step of the deflated residual; `None` when it is not finite
    /// (at a known root, or a step that the deflation sends to infinity).
    pub fn step_factor(&self, x: &[f64], d: &[f64]) -> Option<f64> {
        if self.roots.is_empty() {
            return Some(1.0);
        }
        let mut grad = vec![0.0; x.len()];
        if !self.log_gradient(x, &mut grad) {
            return None;
        }
        let dot: f64 = grad.iter().zip(d).map(|(g, di)| g * di).sum();
        let tau = 1.0 / (1.0 - dot);
        tau.is_finite().then_some(tau)
    }

    /// Whether `x` is one of the known roots to within `tolerance (1 + |x|)` in the
    /// max-norm.
    pub fn is_known(&self, x: &[f64], tolerance: f64) -> bool {
        let scale = 1.0 + max_norm(x);
        self.roots.iter().any(|r| {
            r.iter()
                .zip(x)
                .all(|(a, b)| (a - b).abs() <= tolerance * scale)
        })
    }
}

fn distance_squared(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum()
}

/// Why a deflated Newton iteration stopped without a new root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeflatedFailure {
    /// No convergence within the iteration limit.
    NoConvergence,
    /// A singular Jacobian, a non-finite value, or an iterate beyond the divergence bound.
    Breakdown,
    /// Converged onto a root that is already known (the deflation was too weak there).
    KnownRoot,
}

/// Deflated Newton on `f(x, lambda) = 0` at fixed `lambda` from the guess `x`.
///
/// Converged when the ordinary Newton correction is below `settings.tolerance (1 + |x|)`
/// and `|f| <= settings.residual_tolerance` (max-norms); the root returned includes that
/// last correction. An iterate with a component beyond `divergence` in absolute value
/// stops the iteration.
pub fn deflated_newton<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    deflation: &Deflation,
    x: &[f64],
    lambda: f64,
    settings: &Settings,
    max_iterations: usize,
    divergence: f64,
) -> Result<Vec<f64>, DeflatedFailure> {
    let n = eval.dim();
    let mut y: Vec<f64> = x.iter().copied().chain([lambda]).collect();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    for _ in 0..max_iterations {
        eval.jacobian(&y, &mut f, &mut jac, n, n);
        let residual = max_norm(&f);
        if !residual.is_finite() {
            return Err(DeflatedFailure::Breakdown);
        }
        let mut d = DVector::from_iterator(n, f.iter().map(|v| -v));
        if Dyn::solve_in_place(DMatrix::from_column_slice(n, n, &jac), &mut d).is_none()
            || d.iter().any(|v| !v.is_finite())
        {
            return Err(DeflatedFailure::Breakdown);
        }
        let xs = &y[..n];
        if residual <= settings.residual_tolerance
            && d.amax() <= settings.tolerance * (1.0 + max_norm(xs))
        {
            let root: Vec<f64> = xs.iter().zip(d.iter()).map(|(a, b)| a + b).collect();
            if deflation.is_known(&root, 1e3 * settings.tolerance) {
                return Err(DeflatedFailure::KnownRoot);
            }
            return Ok(root);
        }
        let tau = deflation
            .step_factor(xs, d.as_slice())
            .ok_or(DeflatedFailure::Breakdown)?;
        for (yi, di) in y.iter_mut().zip(d.iter()) {
            *yi += tau * di;
        }
        if y[..n]
            .iter()
            .any(|v| !v.is_finite() || v.abs() > divergence)
        {
            return Err(DeflatedFailure::Breakdown);
        }
    }
    Err(DeflatedFailure::NoConvergence)
}

/// Options of [`find_roots`].
#[derive(Clone, Debug, PartialEq)]
pub struct RootSearch {
    /// Deflation exponent `p` (default 2).
    pub power: f64,
    /// Deflation shift (default 1).
    pub shift: f64,
    /// Newton iterations per attempt (default 60; deflated iterations converge more
    /// slowly far from the roots).
    pub max_iterations: usize,
    /// An iterate beyond this in a component is abandoned (default 1e6).
    pub divergence: f64,
    /// Attempts from the same guess after a success (default 4): each success deflates the
    /// root just found, so the same guess leads elsewhere.
    pub repeats: usize,
}

impl Default for RootSearch {
    fn default() -> Self {
        RootSearch {
            power: 2.0,
            shift: 1.0,
            max_iterations: 60,
            divergence: 1e6,
            repeats: 4,
        }
    }
}

/// The distinct roots of `f(x, lambda) = 0` at fixed `lambda` reached by deflated Newton
/// from `guesses` (in order; each root found is deflated for every later attempt), and
/// the number of attempts made. Deterministic: the result depends only on the inputs.
pub fn find_roots<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    lambda: f64,
    guesses: &[Vec<f64>],
    search: &RootSearch,
    settings: &Settings,
) -> (Vec<Vec<f64>>, usize) {
    let mut deflation = Deflation::new(search.power, search.shift);
    let mut attempts = 0;
    for guess in guesses {
        for _ in 0..=search.repeats {
            attempts += 1;
            match deflated_newton(
                eval,
                &deflation,
                guess,
                lambda,
                settings,
                search.max_iterations,
                search.divergence,
            ) {
                Ok(root) => deflation.add(root),
                Err(_) => break,
            }
        }
    }
    (deflation.roots, attempts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    fn info(variables: &[&str]) -> ProblemInfo {
        ProblemInfo {
            name: "poly".into(),
            description: String::new(),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            parameters: vec![Parameter::new("c", 0.0, "")],
            derived: vec![],
            start: vec![0.0; variables.len()],
        }
    }

    /// f(x) = (x - 1)(x + 2)(x - 3)(x + 0.5) + c.
    struct Quartic(ProblemInfo);
    impl Problem for Quartic {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let x = x[0];
            f[0] = (x - 1.0) * (x + 2.0) * (x - 3.0) * (x + 0.5) + p[0];
        }
    }

    /// f(x, y) = (x^2 + y^2 - 4, x y - 1 + c).
    struct CircleHyperbola(ProblemInfo);
    impl Problem for CircleHyperbola {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = x[0] * x[0] + x[1] * x[1] - 4.0;
            f[1] = x[0] * x[1] - 1.0 + p[0];
        }
    }

    fn sorted(mut v: Vec<f64>) -> Vec<f64> {
        v.sort_by(f64::total_cmp);
        v
    }

    #[test]
    fn one_guess_finds_every_root_of_a_quartic_once() {
        let problem = Quartic(info(&["x"]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let search = RootSearch {
            repeats: 10,
            ..RootSearch::default()
        };
        let (roots, _) = find_roots(&mut eval, 0.0, &[vec![0.2]], &search, &Settings::default());
        // Undeflated Newton from 0.2 goes to one root only; deflation reaches all four.
        let found = sorted(roots.iter().map(|r| r[0]).collect());
        assert_eq!(found.len(), 4, "{found:?}");
        for (x, exact) in found.iter().zip([-2.0, -0.5, 1.0, 3.0]) {
            assert!((x - exact).abs() < 1e-12, "{found:?}");
        }
    }

    #[test]
    fn many_guesses_find_the_four_intersections_none_twice() {
        // x^2 + y^2 = 4, x y = 1: x^2 + 1/x^2 = 4, so x^2 = 2 +- sqrt(3), y = 1/x.
        let problem = CircleHyperbola(info(&["x", "y"]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let guesses: Vec<Vec<f64>> = (0..12)
            .map(|k| {
                let t = k as f64 * 0.5;
                vec![1.5 * t.cos() + 0.1, 1.5 * t.sin()]
            })
            .collect();
        let (roots, _) = find_roots(
            &mut eval,
            0.0,
            &guesses,
            &RootSearch::default(),
            &Settings::default(),
        );
        assert_eq!(roots.len(), 4, "{roots:?}");
        let s3 = 3f64.sqrt();
        let mut exact: Vec<[f64; 2]> = Vec::new();
        for x2 in [2.0 + s3, 2.0 - s3] {
            for sign in [1.0, -1.0] {
                let x = sign * f64::sqrt(x2);
                exact.push([x, 1.0 / x]);
            }
        }
        for e in &exact {
            let hits = roots
                .iter()
                .filter(|r| (r[0] - e[0]).abs() < 1e-10 && (r[1] - e[1]).abs() < 1e-10)
                .count();
            assert_eq!(hits, 1, "{e:?} in {roots:?}");
        }
    }

    #[test]
    fn deflated_step_is_the_newton_step_of_the_deflated_residual() {
        // Against the explicit Jacobian g_x = M f_x + f (grad M)^T of g = M f, with grad M
        // by central differences: the scaled step must solve g_x s = -g.
        let problem = CircleHyperbola(info(&["x", "y"]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut deflation = Deflation::default();
        deflation.add(vec![1.9, 0.5]);
        deflation.add(vec![-0.3, -1.8]);
        let x = [0.7, 1.1];
        let (mut f, mut jac) = ([0.0; 2], [0.0; 4]);
        eval.jacobian(&[x[0], x[1], 0.0], &mut f, &mut jac, 2, 2);
        let fx = DMatrix::from_column_slice(2, 2, &jac);
        let d = fx
            .clone()
            .lu()
            .solve(&-DVector::from_column_slice(&f))
            .unwrap();
        let tau = deflation.step_factor(&x, d.as_slice()).unwrap();
        let m = deflation.value(&x);
        let h = 1e-6;
        let grad: Vec<f64> = (0..2)
            .map(|i| {
                let (mut a, mut b) = (x, x);
                a[i] += h;
                b[i] -= h;
                (deflation.value(&a) - deflation.value(&b)) / (2.0 * h)
            })
            .collect();
        let fv = DVector::from_column_slice(&f);
        let gx = &fx * m + &fv * DVector::from_column_slice(&grad).transpose();
        let s = gx.lu().solve(&(-&fv * m)).unwrap();
        for i in 0..2 {
            assert!((tau * d[i] - s[i]).abs() < 1e-7 * s.amax(), "{tau} {d} {s}");
        }
        assert!((tau - 1.0).abs() > 1e-3, "the test point must be affected");
    }

    #[test]
    fn a_known_root_is_not_returned_again() {
        let problem = Quartic(info(&["x"]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut deflation = Deflation::default();
        deflation.add(vec![1.0]);
        let root = deflated_newton(
            &mut eval,
            &deflation,
            &[1.0 + 1e-9],
            0.0,
            &Settings::default(),
            60,
            1e6,
        );
        assert!(
            !matches!(root, Ok(ref r) if (r[0] - 1.0).abs() < 1e-6),
            "{root:?}"
        );
    }
}
