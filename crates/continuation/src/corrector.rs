//! Newton's method: onto an equilibrium at fixed parameter (the start), and the
//! pseudo-arclength corrector on the bordered system `[F(y); t.(y - y0) - ds] = 0`, plus
//! the per-point analysis (unit tangent, augmented determinant, eigenvalues of `f_x`).
//!
//! The kernels are generic over the extended dimension `D = n + 1`: `Const<D>` for small
//! systems keeps every matrix on the stack (no heap allocation inside the Newton loop),
//! `Dyn` serves any size.

use nalgebra::{Complex, Const, DMatrix, DVector, DefaultAllocator, Dim, Dyn, OMatrix, OVector};

use crate::eval::Evaluator;
use crate::linalg::{eigenvalues, AugDim, Storage};
use crate::problem::DynProblem;
use crate::settings::Settings;

/// Extended state `y = (x, lambda)` of dimension `D`.
pub type ExtVector<D> = OVector<f64, D>;

/// Max-norm of a slice; NaN when an entry is NaN (so that a NaN residual never passes a
/// tolerance test and is reported as what it is).
pub fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| {
        if x.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}

/// Newton's convergence test on the last correction `step` at a point of size `scale`:
/// the next correction of a quadratically converging iteration is about `step^2`, so the
/// iteration has converged once `min(step, step^2) <= tolerance (1 + scale)` (the caller
/// then also checks the residual).
pub(crate) fn converged(step: f64, scale: f64, settings: &Settings) -> bool {
    step.min(step * step) <= settings.tolerance * (1.0 + scale)
}

/// Why Newton's method at fixed parameter found no equilibrium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EquilibriumFailure {
    /// The iterations ran out (or the residual became NaN or infinite).
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Last residual max-norm.
        residual: f64,
    },
    /// `f_x` was singular at an iterate that is no equilibrium: the Newton step does
    /// not exist (a fold of the equilibria, or a guess where `f_x` degenerates).
    Singular {
        /// The iteration at which `f_x` was singular.
        iteration: usize,
        /// The residual max-norm there.
        residual: f64,
    },
}

/// Newton onto `f(x, lambda) = 0` at fixed `lambda` from the guess `x`. An iterate whose
/// residual is already within the residual tolerance where `f_x` is singular (a point of
/// a non-isolated set of equilibria) is returned as the solution: it is one, and the
/// continuation decides from the extended Jacobian whether a curve passes through it.
pub fn solve_equilibrium<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    x: &[f64],
    lambda: f64,
    settings: &Settings,
    max_iterations: usize,
) -> Result<Vec<f64>, EquilibriumFailure> {
    let n = eval.dim();
    let mut y: Vec<f64> = x.iter().copied().chain([lambda]).collect();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    for iteration in 0..max_iterations {
        eval.jacobian(&y, &mut f, &mut jac, n, n);
        let residual = max_norm(&f);
        if !residual.is_finite() {
            return Err(EquilibriumFailure::NotConverged {
                iterations: iteration,
                residual,
            });
        }
        let mut dx = DVector::from_iterator(n, f.iter().map(|v| -v));
        let solved = Dyn::solve_in_place(DMatrix::from_column_slice(n, n, &jac), &mut dx);
        if solved.is_none() || dx.iter().any(|v| !v.is_finite()) {
            if residual <= settings.residual_tolerance {
                y.truncate(n);
                return Ok(y);
            }
            return Err(EquilibriumFailure::Singular {
                iteration,
                residual,
            });
        }
        for (yi, d) in y.iter_mut().zip(dx.iter()) {
            *yi += d;
        }
        let step = dx.amax();
        if step <= settings.tolerance * (1.0 + max_norm(&y[..n])) {
            eval.residual(&y, &mut f);
            let residual = max_norm(&f);
            if residual <= settings.residual_tolerance {
                y.truncate(n);
                return Ok(y);
            }
        }
    }
    eval.residual(&y, &mut f);
    Err(EquilibriumFailure::NotConverged {
        iterations: max_iterations,
        residual: max_norm(&f),
    })
}

/// A pair of eigenvalues whose sum is below this, relative to `1 +` the spectral radius,
/// sums to zero within rounding: the Hopf test is not trusted at that point. Eigenvalues
/// of a well-conditioned matrix carry errors of about `1e-15` of its norm; a Hopf or
/// neutral-saddle crossing between two steps of any usable size is far above this.
pub const PAIR_SUM_NOISE: f64 = 1e-10;

/// What the continuation needs to know about a converged point.
#[derive(Clone, Debug)]
pub struct Analysis<D: Dim>
where
    DefaultAllocator: Storage<D>,
{
    /// Unit tangent, oriented so that it has a positive dot product with the reference.
    pub tangent: ExtVector<D>,
    /// Branch-point test: `det([F_y; t^T])`, which changes sign at a branch point only.
    pub bp_test: f64,
    /// Eigenvalues of `f_x`, by decreasing real part; empty when they failed to converge.
    pub eigenvalues: Vec<Complex<f64>>,
}

impl<D: Dim> Analysis<D>
where
    DefaultAllocator: Storage<D>,
{
    /// Fold test: the tangent's parameter component, which changes sign at a fold.
    pub fn fold_test(&self) -> f64 {
        self.tangent[self.tangent.len() - 1]
    }

    /// Hopf test: the bialternate-product determinant `prod_{i<j} (lambda_i + lambda_j)`,
    /// zero when a pair of eigenvalues sums to zero (Hopf pair `+-i omega` or neutral saddle
    /// pair `+-mu`). `None` for `n < 2` or when the eigenvalues are unavailable. Where the
    /// product of the `n (n - 1) / 2` sums leaves the floating-point range (a discretised
    /// PDE: 7140 sums at `n = 120`), the test is its sign times the smallest `|lambda_i +
    /// lambda_j|`, which has the same zeros and sign changes.
    pub fn hopf_test(&self) -> Option<f64> {
        let ev = &self.eigenvalues;
        if ev.len() < 2 {
            return None;
        }
        let mut prod = Complex::new(1.0, 0.0);
        for i in 0..ev.len() {
            for j in i + 1..ev.len() {
                prod *= ev[i] + ev[j];
            }
        }
        if prod.re.is_finite() && prod.norm() >= f64::MIN_POSITIVE {
            return Some(prod.re);
        }
        // The product left the floating-point range: its sign from the product of the
        // unit factors, its size from the factor nearest zero (rare, so not on the hot path).
        let mut phase = Complex::new(1.0, 0.0);
        let mut nearest = f64::INFINITY;
        for i in 0..ev.len() {
            for j in i + 1..ev.len() {
                let sum = ev[i] + ev[j];
                let size = sum.norm();
                nearest = nearest.min(size);
                phase = if size > 0.0 {
                    phase * (sum / size)
                } else {
                    Complex::new(0.0, 0.0)
                };
            }
        }
        Some(phase.re.signum() * nearest)
    }

    /// Whether the sign of [`Analysis::hopf_test`] means something here: no pair sums to
    /// zero within the eigenvalues' rounding ([`PAIR_SUM_NOISE`] relative to the spectral
    /// radius). A conservative system has every pair on the imaginary axis all along its
    /// branches, and its product's sign is noise.
    pub fn hopf_test_trusted(&self) -> bool {
        let ev = &self.eigenvalues;
        let radius = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let noise = PAIR_SUM_NOISE * (1.0 + radius);
        (0..ev.len()).all(|i| (i + 1..ev.len()).all(|j| (ev[i] + ev[j]).norm() > noise))
    }
}

/// What the corrector evaluates: `G(z)` into `res` (`m` entries) and, when asked, the
/// Jacobian `G_z` into the top `m` rows of the column-major `(m + 1) x (m + 1)` matrix
/// `jac` (leading dimension `m + 1`). Returns `false` when `G` cannot be evaluated at `z`.
pub trait ExtendedSystem {
    /// Evaluates `G(z)` and optionally `G_z`.
    fn evaluate(&mut self, z: &[f64], res: &mut [f64], jac: Option<&mut [f64]>) -> bool;
}

/// `f(x, lambda)` of an evaluator as the extended system of equilibria, `m = n`.
struct EquilibriumEquations<'e, 'a, P: ?Sized>(&'e mut Evaluator<'a, P>);

impl<P: DynProblem + ?Sized> ExtendedSystem for EquilibriumEquations<'_, '_, P> {
    fn evaluate(&mut self, y: &[f64], res: &mut [f64], jac: Option<&mut [f64]>) -> bool {
        let m = y.len();
        match jac {
            Some(jac) => self.0.jacobian(y, res, jac, m, m),
            None => self.0.residual(y, res),
        }
        true
    }
}

/// The Newton kernel of every dense extended system `G(z) = 0`, `G: R^(m+1) -> R^m`
/// (equilibria, fold and Hopf curves), with its buffers, for `D = m + 1` unknowns:
/// `Const<D>` keeps every matrix on the stack (no heap allocation in the Newton loop).
pub struct Kernel<D: AugDim>
where
    DefaultAllocator: Storage<D>,
{
    dim: D,
    a: OMatrix<f64, D, D>,
    r: ExtVector<D>,
    fx: Vec<f64>,
}

impl<D: AugDim> Kernel<D>
where
    DefaultAllocator: Storage<D>,
{
    /// Buffers for equilibria of a problem of state dimension `n` (`D` must have `n + 1`
    /// rows).
    pub fn new(n: usize) -> Self {
        Self::with_unknowns(n + 1)
    }

    /// Buffers for an extended system with `unknowns = m + 1` unknowns.
    pub fn with_unknowns(unknowns: usize) -> Self {
        let dim = D::from_usize(unknowns);
        let n = unknowns - 1;
        Kernel {
            dim,
            a: OMatrix::<f64, D, D>::zeros_generic(dim, dim),
            r: ExtVector::<D>::zeros_generic(dim, Const::<1>),
            fx: vec![0.0; n * n],
        }
    }

    /// A zero extended vector.
    pub fn zeros(&self) -> ExtVector<D> {
        ExtVector::<D>::zeros_generic(self.dim, Const::<1>)
    }

    /// An extended vector from a slice of `m + 1` entries.
    pub fn vector(&self, values: &[f64]) -> ExtVector<D> {
        ExtVector::<D>::from_column_slice_generic(self.dim, Const::<1>, values)
    }

    /// Pseudo-arclength corrector on equilibria: [`Kernel::correct_system`] for
    /// `G = f(x, lambda)`.
    pub fn correct<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &mut ExtVector<D>,
        y0: &ExtVector<D>,
        t: &ExtVector<D>,
        ds: f64,
        settings: &Settings,
    ) -> Option<usize> {
        self.correct_system(&mut EquilibriumEquations(eval), y, y0, t, ds, settings)
    }

    /// Pseudo-arclength corrector: from the predictor `z0 + ds t`, Newton on
    /// `[G(z); t.(z - z0) - ds] = 0`. On success `z` holds the point and the iteration
    /// count is returned; on failure `None`.
    pub fn correct_system<S: ExtendedSystem + ?Sized>(
        &mut self,
        system: &mut S,
        z: &mut ExtVector<D>,
        z0: &ExtVector<D>,
        t: &ExtVector<D>,
        ds: f64,
        settings: &Settings,
    ) -> Option<usize> {
        let unknowns = z0.len();
        let m = unknowns - 1;
        z.copy_from(z0);
        z.axpy(ds, t, 1.0);
        for it in 1..=settings.max_newton_iterations {
            if !system.evaluate(
                z.as_slice(),
                &mut self.r.as_mut_slice()[..m],
                Some(self.a.as_mut_slice()),
            ) {
                return None;
            }
            let mut constraint = -ds;
            for j in 0..unknowns {
                self.a[(m, j)] = t[j];
                constraint += t[j] * (z[j] - z0[j]);
            }
            self.r[m] = constraint;
            self.r.neg_mut();
            D::solve_in_place(self.a.clone(), &mut self.r)?;
            let step = self.r.amax();
            if !step.is_finite() {
                return None;
            }
            *z += &self.r;
            if converged(step, z.amax(), settings) {
                if !system.evaluate(z.as_slice(), &mut self.r.as_mut_slice()[..m], None) {
                    return None;
                }
                let residual = max_norm(&self.r.as_slice()[..m]);
                if residual <= settings.residual_tolerance {
                    return Some(it);
                }
            }
        }
        None
    }

    /// The unit null vector of `G_z` at `z` oriented along `reference` (the solution of
    /// `[G_z; reference^T] t = e`, normalised) and `det([G_z; reference^T]) |t|`; `None`
    /// when that matrix is singular or `G` cannot be evaluated.
    pub fn tangent_system<S: ExtendedSystem + ?Sized>(
        &mut self,
        system: &mut S,
        z: &ExtVector<D>,
        reference: &ExtVector<D>,
    ) -> Option<(ExtVector<D>, f64)> {
        let m = z.len() - 1;
        if !system.evaluate(
            z.as_slice(),
            &mut self.r.as_mut_slice()[..m],
            Some(self.a.as_mut_slice()),
        ) {
            return None;
        }
        self.bordered_tangent(reference)
    }

    /// The tangent from the Jacobian in the top rows of `a`, bordered by `reference`.
    fn bordered_tangent(&mut self, reference: &ExtVector<D>) -> Option<(ExtVector<D>, f64)> {
        let m = reference.len() - 1;
        for j in 0..=m {
            self.a[(m, j)] = reference[j];
        }
        let mut tangent = self.zeros();
        tangent[m] = 1.0;
        let det = D::solve_in_place(self.a.clone(), &mut tangent)?;
        let norm = tangent.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        tangent /= norm;
        Some((tangent, det * norm))
    }

    /// Tangent, branch-point test and eigenvalues at a converged point `y`; the tangent is
    /// the null vector of `F_y` oriented along `reference`. `None` if `[F_y; reference^T]`
    /// is singular.
    pub fn analyze<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &ExtVector<D>,
        reference: &ExtVector<D>,
        with_eigenvalues: bool,
    ) -> Option<Analysis<D>> {
        let m = y.len();
        let n = m - 1;
        eval.jacobian(
            y.as_slice(),
            &mut self.r.as_mut_slice()[..n],
            self.a.as_mut_slice(),
            m,
            m,
        );
        for j in 0..n {
            self.fx[j * n..(j + 1) * n].copy_from_slice(&self.a.as_slice()[j * m..j * m + n]);
        }
        let (tangent, bp_test) = self.bordered_tangent(reference)?;
        let eigenvalues = if with_eigenvalues {
            eigenvalues(&self.fx, n).unwrap_or_default()
        } else {
            Vec::new()
        };
        Some(Analysis {
            tangent,
            bp_test,
            eigenvalues,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// Circle x^2 + lambda^2 = 1 as a one-dimensional "equilibrium" problem.
    struct Circle(ProblemInfo);
    impl Problem for Circle {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = x[0] * x[0] + p[0] * p[0] - 1.0;
        }
    }
    fn circle() -> Circle {
        Circle(ProblemInfo {
            name: "circle".into(),
            description: String::new(),
            variables: vec!["x".into()],
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![1.0],
        })
    }

    fn corrector_stays_on_circle<D: AugDim>()
    where
        DefaultAllocator: Storage<D>,
    {
        let problem = circle();
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut kernel = Kernel::<D>::new(1);
        let y0 = kernel.vector(&[1.0, 0.0]);
        let t = kernel.vector(&[0.0, 1.0]);
        let mut y = kernel.zeros();
        let iterations = kernel
            .correct(&mut eval, &mut y, &y0, &t, 0.1, &Settings::default())
            .unwrap();
        assert!(iterations <= 5);
        // The hyperplane lambda = 0.1 cuts the circle at x = sqrt(0.99).
        assert!((y[0] - 0.99f64.sqrt()).abs() < 1e-10 && (y[1] - 0.1).abs() < 1e-14);
        let analysis = kernel.analyze(&mut eval, &y, &t, true).unwrap();
        // Tangent of the circle at (x, lambda) is (-lambda, x), oriented along +lambda.
        let norm = y[0].hypot(y[1]);
        assert!((analysis.tangent[0] + y[1] / norm).abs() < 1e-14);
        assert!((analysis.tangent[1] - y[0] / norm).abs() < 1e-14);
        assert!(analysis.fold_test() > 0.0);
        assert!((analysis.eigenvalues[0].re - 2.0 * y[0]).abs() < 1e-14);
    }

    #[test]
    fn a_nan_is_not_hidden_by_the_max_norm() {
        // Issue 16, defect 9: a NaN residual was printed as `residual 0.000e0`.
        assert!(max_norm(&[1.0, f64::NAN, 3.0]).is_nan());
        assert!(max_norm(&[f64::NAN]).is_nan());
        assert_eq!(max_norm(&[-4.0, 3.0]), 4.0);
        assert_eq!(max_norm(&[]), 0.0);
    }

    #[test]
    fn the_hopf_test_is_not_trusted_where_a_pair_sums_to_zero_within_rounding() {
        // Issue 16, defect 5: every eigenvalue of an undamped system lies on the imaginary
        // axis; rounding gave the bialternate product random signs and spurious Hopf points.
        let analysis = |ev: Vec<Complex<f64>>| Analysis::<Const<3>> {
            tangent: ExtVector::<Const<3>>::zeros(),
            bp_test: 1.0,
            eigenvalues: ev,
        };
        let centre = analysis(vec![Complex::new(3e-16, 2.0), Complex::new(3e-16, -2.0)]);
        assert!(!centre.hopf_test_trusted());
        let near = analysis(vec![Complex::new(1e-6, 2.0), Complex::new(1e-6, -2.0)]);
        assert!(near.hopf_test_trusted());
        assert!((near.hopf_test().unwrap() - 2e-6).abs() < 1e-18);
        let saddle = analysis(vec![
            Complex::new(5.0, 0.0),
            Complex::new(-5.0 + 1e-15, 0.0),
        ]);
        assert!(!saddle.hopf_test_trusted());
    }

    /// With 120 eigenvalues of size up to 1e3 the product of the 7140 pair sums overflows:
    /// the test still changes sign where a pair crosses the imaginary axis, with the
    /// crossing pair's `|2 Re|` as its size there, as the exact product does for a few.
    #[test]
    fn the_hopf_test_changes_sign_where_the_product_leaves_the_floating_point_range() {
        let analysis = |ev: Vec<Complex<f64>>| Analysis::<Const<3>> {
            tangent: ExtVector::<Const<3>>::zeros(),
            bp_test: 1.0,
            eigenvalues: ev,
        };
        let spectrum = |re: f64, stable: usize| {
            let mut ev = vec![Complex::new(re, 2.0), Complex::new(re, -2.0)];
            ev.extend((0..stable).map(|k| Complex::new(-1.0 - 10.0 * k as f64, 0.0)));
            ev
        };
        let (before, after) = (
            analysis(spectrum(-1e-3, 118)),
            analysis(spectrum(1e-3, 118)),
        );
        let (b, a) = (before.hopf_test().unwrap(), after.hopf_test().unwrap());
        assert!(b * a < 0.0, "{b} {a}");
        assert!((a.abs() - 2e-3).abs() < 1e-15 && (b.abs() - 2e-3).abs() < 1e-15);
        // A few eigenvalues: the exact product, with the same sign change.
        let (before, after) = (analysis(spectrum(-1e-3, 3)), analysis(spectrum(1e-3, 3)));
        let (b3, a3) = (before.hopf_test().unwrap(), after.hopf_test().unwrap());
        assert!(b3 * a3 < 0.0 && b3.signum() == b.signum(), "{b3} {a3}");
    }

    #[test]
    fn fixed_and_dynamic_kernels_agree() {
        corrector_stays_on_circle::<Const<2>>();
        corrector_stays_on_circle::<Dyn>();
    }

    #[test]
    fn equilibrium_newton_converges_and_reports_failure() {
        let problem = circle();
        let mut eval = Evaluator::new(&problem, &[0.6], 0);
        let x = solve_equilibrium(&mut eval, &[2.0], 0.6, &Settings::default(), 30).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-14);
        // lambda = 2: no real solution.
        let err = solve_equilibrium(&mut eval, &[2.0], 2.0, &Settings::default(), 30);
        assert!(matches!(err, Err(EquilibriumFailure::NotConverged { .. })));
        // x = 0: f_x = 2x vanishes where f = -0.64 does not, so no Newton step exists.
        let err = solve_equilibrium(&mut eval, &[0.0], 0.6, &Settings::default(), 30);
        assert!(matches!(
            err,
            Err(EquilibriumFailure::Singular { iteration: 0, residual }) if (residual - 0.64).abs() < 1e-14
        ));
    }
}
