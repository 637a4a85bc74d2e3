//! The Newton kernel of equilibria of large sparse systems: the pseudo-arclength corrector
//! and the tangent on the bordered Jacobian `M = [f_x f_lambda; c^T d]` (`f_x` by
//! compressed AD on its pattern), solved by block elimination on the sparse LU of `f_x`.
//! No dense `n x n` matrix is formed. The arclength is measured in the inner product
//! `<a, b> = w a_x . b_x + a_lambda b_lambda` with the state weight `w` of the
//! [`Arclength`] setting (1, or `1 / n` for the root-mean-square norm).
//!
//! **Block elimination.** With `v = f_x^{-1} f_lambda` (one solve per factorisation) and
//! `delta = d - c^T v`, the system `M [x; xi] = [r; g]` has `xi = (g - c^T w) / delta`,
//! `x = w - xi v` for `w = f_x^{-1} r`. The solution is accepted where its componentwise
//! backward error on `M` is at most [`BACKWARD_ERROR`], else after one step of iterative
//! refinement on `M` where that one's is. Near a fold `f_x` is nearly singular while `M`
//! is not, and elimination alone loses digits in the cancellation `w - xi v`; the
//! refinement recovers them while `f_x` keeps a few digits of regularity. Where it does not (`f_x` singular to
//! rounding, exactly at a fold) the bordered matrix is factored as a whole
//! ([`WholeBordered`]) and solved directly.
//!
//! The LU of `f_x` is the [`ShiftedJacobian`]'s at shift 0, so at a corrected point the
//! factorisation of the tangent is the eigenvalue solver's too: one numeric factorisation
//! serves both, and `f`, `f_x` and `f_lambda` are evaluated once per point. On a 2-D grid
//! this matters most: the LU of `f_x` may be supernodal, the bordered matrix's cannot
//! (its dense row makes the structure of `A^T A`, from which the supernodal variant
//! predicts its fill, a full matrix).

use crate::arnoldi::ArnoldiError;
use crate::corrector::{converged, max_norm};
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::{Arclength, Settings};
use crate::sparse_lu::{SparseLu, Variant};
use crate::sparse_spectrum::{ShiftedJacobian, Spectrum};
use crate::sparsity::{Colouring, Pattern};

/// Largest componentwise backward error `max_i |M z - b|_i / (|M| |z| + |b|)_i` of a
/// solution by block elimination that is accepted; a larger one falls back to the LU of
/// the bordered matrix as a whole.
pub(crate) const BACKWARD_ERROR: f64 = 1e-11;

/// Size of the border row relative to the largest entry of `f_x` after scaling in the
/// whole bordered matrix: small enough that the row is never chosen as a pivot while `f_x`
/// offers one.
const BORDER_SIZE: f64 = 1e-8;

/// The power of two that brings the largest entry of `border` to about [`BORDER_SIZE`]
/// times the largest entry of `f_x` (values `fx`). The border row is dense: where partial
/// pivoting picks it early (its Schur-complement entries grow along the elimination),
/// the whole factor fills in. Scaled down it is picked only where `f_x` has no pivot
/// left (at a fold), at the end. A power of two changes no rounding.
fn border_scale(fx: &[f64], border: &[f64]) -> f64 {
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (a, b) = (largest(fx), largest(border));
    if !(a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()) {
        return 1.0;
    }
    (BORDER_SIZE * a / b).log2().round().exp2()
}

/// The bordered matrix `[f_x f_lambda; s c^T s d]` (`s` from [`border_scale`]) as one
/// sparse matrix and its simplicial LU: the fallback of the block elimination.
struct WholeBordered {
    /// Column offsets (`n + 2` entries): column `j < n` holds `f_x`'s column `j`, then
    /// the border entry in row `n`; column `n` holds `f_lambda` (every row) and the
    /// border's last entry.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    lu: SparseLu,
    /// The power of two the border row is multiplied by in the last factorisation.
    scale: f64,
}

impl WholeBordered {
    fn new(pattern: &Pattern) -> Option<Self> {
        let n = pattern.dim();
        let mut col_ptr = Vec::with_capacity(n + 2);
        let mut row_idx = Vec::with_capacity(pattern.nnz() + 2 * n + 1);
        col_ptr.push(0);
        for j in 0..n {
            row_idx.extend_from_slice(pattern.column(j));
            row_idx.push(n);
            col_ptr.push(row_idx.len());
        }
        row_idx.extend(0..=n);
        col_ptr.push(row_idx.len());
        let lu = SparseLu::new(n + 1, &col_ptr, &row_idx, Variant::Simplicial)?;
        Some(WholeBordered {
            values: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            lu,
            scale: 1.0,
        })
    }

    /// Factors the bordered matrix of `f_x` (entries `fx` in the order of `pattern`),
    /// `f_lambda` and `border`; `false` when the factorisation fails.
    fn factor(&mut self, pattern: &Pattern, fx: &[f64], f_lambda: &[f64], border: &[f64]) -> bool {
        let n = f_lambda.len();
        self.scale = border_scale(fx, border);
        for (j, &b) in border[..n].iter().enumerate() {
            let (from, to) = (pattern.col_start()[j], pattern.col_start()[j + 1]);
            let start = self.col_ptr[j];
            self.values[start..start + to - from].copy_from_slice(&fx[from..to]);
            self.values[start + to - from] = b * self.scale;
        }
        let last = self.col_ptr[n];
        self.values[last..last + n].copy_from_slice(f_lambda);
        self.values[last + n] = border[n] * self.scale;
        self.lu.factor(&self.col_ptr, &self.row_idx, &self.values)
    }

    /// Solves with the last factorisation in place; `false` when the solution is not
    /// finite.
    fn solve(&mut self, rhs: &mut [f64]) -> bool {
        let n = rhs.len() - 1;
        rhs[n] *= self.scale;
        self.lu.solve(rhs)
    }
}

/// How the bordered matrix of the last factorisation is solved.
enum Bordering {
    /// By block elimination on the LU of `f_x`: `v = f_x^{-1} f_lambda`, `delta = d - c^T v`.
    Block { v: Vec<f64>, delta: f64 },
    /// By the LU of the bordered matrix as a whole.
    Whole,
    /// Not factored (or the last factorisation failed).
    None,
}

/// The bordered sparse Jacobian of a problem of dimension `n` and its factorisation.
pub(crate) struct SparseKernel {
    n: usize,
    pattern: Pattern,
    colouring: Colouring,
    fx_values: Vec<f64>,
    f_lambda: Vec<f64>,
    f: Vec<f64>,
    /// The point at which `f`, `fx_values` and `f_lambda` were last evaluated.
    evaluated_at: Option<Vec<f64>>,
    /// The LU of `f_x - s I`: the block elimination's at `s = 0`, and the eigenvalue
    /// solver's.
    jacobian: ShiftedJacobian,
    whole: WholeBordered,
    /// The border `(c, d)` of the last factorisation.
    border: Vec<f64>,
    bordering: Bordering,
    /// The weight `w` of the state in the arclength's inner product.
    state_weight: f64,
}

impl SparseKernel {
    /// The kernel for `f_x` of structure `pattern` with the arclength `arclength`; `None`
    /// when a symbolic analysis fails (out of memory).
    pub fn new(pattern: Pattern, arclength: Arclength) -> Option<Self> {
        let n = pattern.dim();
        Some(SparseKernel {
            n,
            colouring: Colouring::greedy(&pattern),
            fx_values: vec![0.0; pattern.nnz()],
            f_lambda: vec![0.0; n],
            f: vec![0.0; n],
            evaluated_at: None,
            jacobian: ShiftedJacobian::new(&pattern)?,
            whole: WholeBordered::new(&pattern)?,
            border: vec![0.0; n + 1],
            bordering: Bordering::None,
            state_weight: match arclength {
                Arclength::Euclidean => 1.0,
                Arclength::Rms => 1.0 / n.max(1) as f64,
            },
            pattern,
        })
    }

    /// The arclength's inner product `w a_x . b_x + a_lambda b_lambda`.
    pub fn inner(&self, a: &[f64], b: &[f64]) -> f64 {
        let n = self.n;
        self.state_weight * dot(&a[..n], &b[..n]) + a[n] * b[n]
    }

    /// `W v`: the state part of `v` times the weight, its parameter part as it is.
    fn weighted(&self, v: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut w = v.to_vec();
        w[..n].iter_mut().for_each(|x| *x *= self.state_weight);
        w
    }

    /// Evaluates `f`, `f_x` and `f_lambda` at `y` by compressed AD, unless they are those
    /// of `y` already; `false` when an entry of `f_x` or `f_lambda` is not finite.
    fn evaluate<P: DynProblem + ?Sized>(&mut self, eval: &mut Evaluator<P>, y: &[f64]) -> bool {
        if self.evaluated_at.as_deref() != Some(y) {
            eval.jacobian_compressed(
                y,
                &mut self.f,
                (&self.pattern, &self.colouring),
                &mut self.fx_values,
                &mut self.f_lambda,
            );
            self.evaluated_at = Some(y.to_vec());
        }
        self.fx_values
            .iter()
            .chain(&self.f_lambda)
            .all(|v| v.is_finite())
    }

    /// Evaluates the Jacobian at `y`, bordered by `border`, and factors it: by block
    /// elimination where `f_x` has an LU and `delta != 0`, else as a whole. `false` when
    /// an entry is not finite or both factorisations fail.
    fn factor<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
        border: &[f64],
    ) -> bool {
        self.bordering = Bordering::None;
        if !self.evaluate(eval, y) || border.iter().any(|b| !b.is_finite()) {
            return false;
        }
        self.border.copy_from_slice(border);
        self.bordering = match self.block() {
            Some((v, delta)) => Bordering::Block { v, delta },
            None => self.factor_whole(),
        };
        !matches!(self.bordering, Bordering::None)
    }

    /// `v = f_x^{-1} f_lambda` and `delta = d - c^T v` from the LU of `f_x`; `None` where
    /// `f_x` has none or `delta` is zero or not finite.
    fn block(&mut self) -> Option<(Vec<f64>, f64)> {
        if !self.jacobian.factor(&self.fx_values, 0.0) {
            return None;
        }
        let mut v = self.f_lambda.clone();
        if !self.jacobian.solve(&mut v) {
            return None;
        }
        let n = self.n;
        let delta = self.border[n] - dot(&self.border[..n], &v);
        (delta.is_finite() && delta != 0.0).then_some((v, delta))
    }

    fn factor_whole(&mut self) -> Bordering {
        if self
            .whole
            .factor(&self.pattern, &self.fx_values, &self.f_lambda, &self.border)
        {
            Bordering::Whole
        } else {
            Bordering::None
        }
    }

    /// Solves `M z = b` in place (`b` of length `n + 1`) with the last factorisation;
    /// `false` when it fails.
    fn solve(&mut self, b: &mut [f64]) -> bool {
        match &self.bordering {
            Bordering::None => false,
            Bordering::Whole => self.whole.solve(b),
            Bordering::Block { .. } => {
                let rhs = b.to_vec();
                if self.eliminate(b) {
                    let (mut correction, error) = self.residual_of(b, &rhs);
                    if error <= BACKWARD_ERROR {
                        return true;
                    }
                    if self.eliminate(&mut correction) {
                        b.iter_mut().zip(&correction).for_each(|(z, c)| *z += c);
                        if self.residual_of(b, &rhs).1 <= BACKWARD_ERROR {
                            return true;
                        }
                    }
                }
                // Elimination lost too much to the near-singularity of f_x.
                b.copy_from_slice(&rhs);
                self.bordering = self.factor_whole();
                matches!(self.bordering, Bordering::Whole) && self.whole.solve(b)
            }
        }
    }

    /// One block elimination in place (module docs); `false` when a solve fails.
    fn eliminate(&mut self, b: &mut [f64]) -> bool {
        let Bordering::Block { v, delta } = &self.bordering else {
            return false;
        };
        let n = self.n;
        let (r, g) = b.split_at_mut(n);
        // w = f_x^{-1} r (no solve for r = 0, the tangent's right-hand side).
        if r.iter().any(|x| *x != 0.0) && !self.jacobian.solve(r) {
            return false;
        }
        let xi = (g[0] - dot(&self.border[..n], r)) / delta;
        r.iter_mut().zip(v).for_each(|(x, vi)| *x -= xi * vi);
        g[0] = xi;
        b.iter().all(|x| x.is_finite())
    }

    /// The residual `b - M z` and the componentwise backward error
    /// `max_i |b - M z|_i / (|M| |z| + |b|)_i` of `z`.
    fn residual_of(&self, z: &[f64], b: &[f64]) -> (Vec<f64>, f64) {
        let n = self.n;
        let (x, xi) = (&z[..n], z[n]);
        let mut residual = b.to_vec();
        let mut size: Vec<f64> = b.iter().map(|v| v.abs()).collect();
        for (j, &xj) in x.iter().enumerate() {
            let range = self.pattern.col_start()[j]..self.pattern.col_start()[j + 1];
            for (&a, &i) in self.fx_values[range.clone()]
                .iter()
                .zip(&self.pattern.row_indices()[range])
            {
                residual[i] -= a * xj;
                size[i] += (a * xj).abs();
            }
        }
        for i in 0..n {
            residual[i] -= self.f_lambda[i] * xi;
            size[i] += (self.f_lambda[i] * xi).abs();
        }
        for (j, &xj) in x.iter().enumerate() {
            residual[n] -= self.border[j] * xj;
            size[n] += (self.border[j] * xj).abs();
        }
        residual[n] -= self.border[n] * xi;
        size[n] += (self.border[n] * xi).abs();
        let error = residual
            .iter()
            .zip(&size)
            .map(|(r, s)| {
                if *s > 0.0 {
                    r.abs() / s
                } else {
                    r.abs() * f64::INFINITY
                }
            })
            .fold(0.0, |m: f64, e| if e.is_nan() { m } else { m.max(e) });
        (residual, error)
    }

    /// The eigenvalues of `f_x` at `y` nearest the imaginary axis, at least `window`
    /// ([`ShiftedJacobian::spectrum`]); the LU of the last tangent at `y` is reused.
    pub fn spectrum<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
        window: usize,
    ) -> Result<Spectrum, ArnoldiError> {
        if !self.evaluate(eval, y) {
            return Err(ArnoldiError::Singular { shift: 0.0 });
        }
        self.jacobian.spectrum(&self.fx_values, window)
    }

    /// Pseudo-arclength corrector: from the predictor `y0 + ds t`, Newton on
    /// `[f(y); <t, y - y0> - ds] = 0` with the convergence test of the dense kernel. The
    /// corrected point and the iteration count, or `None`.
    pub fn correct<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y0: &[f64],
        t: &[f64],
        ds: f64,
        settings: &Settings,
    ) -> Option<(Vec<f64>, usize)> {
        let n = self.n;
        let mut y: Vec<f64> = y0.iter().zip(t).map(|(a, b)| a + ds * b).collect();
        let mut r = vec![0.0; n + 1];
        let mut residual = vec![0.0; n];
        let border = self.weighted(t);
        for it in 1..=settings.max_newton_iterations {
            if !self.factor(eval, &y, &border) {
                return None;
            }
            let constraint = -ds
                + border
                    .iter()
                    .zip(y.iter().zip(y0))
                    .map(|(ti, (a, b))| ti * (a - b))
                    .sum::<f64>();
            for (ri, fi) in r.iter_mut().zip(&self.f) {
                *ri = -fi;
            }
            r[n] = -constraint;
            if !self.solve(&mut r) {
                return None;
            }
            let step = max_norm(&r);
            for (yi, d) in y.iter_mut().zip(&r) {
                *yi += d;
            }
            if converged(step, max_norm(&y), settings) {
                eval.residual(&y, &mut residual);
                if max_norm(&residual) <= settings.residual_tolerance {
                    return Some((y, it));
                }
            }
        }
        None
    }

    /// The null vector of `F_y` at `y` of unit length in the arclength's norm, oriented
    /// along `reference`: the solution of `[F_y; (W reference)^T] t = e_(n+1)`,
    /// normalised; `None` when that matrix is singular.
    pub fn tangent<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
        reference: &[f64],
    ) -> Option<Vec<f64>> {
        let border = self.weighted(reference);
        if !self.factor(eval, y, &border) {
            return None;
        }
        let mut t = vec![0.0; self.n + 1];
        t[self.n] = 1.0;
        if !self.solve(&mut t) {
            return None;
        }
        let norm = self.inner(&t, &t).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        t.iter_mut().for_each(|v| *v /= norm);
        Some(t)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// `f_0 = lambda - x_0^2`, `f_i = (i + 1) x_i + x_{i-1}^2` (`i >= 1`): a fold at
    /// `x = 0, lambda = 0`, where `f_x` is lower triangular with the diagonal
    /// `(-2 x_0, 2, 3, ...)`, so exactly singular.
    struct Fold(ProblemInfo);

    impl Fold {
        fn new(n: usize) -> Self {
            Fold(ProblemInfo {
                name: "fold".into(),
                description: String::new(),
                variables: (0..n).map(|i| format!("x{i}")).collect(),
                parameters: vec![Parameter::new("lambda", 0.0, "")],
                derived: vec![],
                start: vec![0.0; n],
            })
        }
    }

    impl Problem for Fold {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] - x[0] * x[0];
            for i in 1..x.len() {
                f[i] = x[i] * (i as f64 + 1.0) + x[i - 1] * x[i - 1];
            }
        }
        fn jacobian_pattern(&self) -> Option<Pattern> {
            Some(Pattern::banded(self.0.dim(), 1, 0))
        }
    }

    /// The point of [`Fold`]'s branch (`n = 6`) at `x_0`: `x_i` from the recursion,
    /// `lambda = x_0^2`.
    fn on_branch(x0: f64) -> Vec<f64> {
        let n = 6;
        let mut y = vec![x0; n + 1];
        for i in 1..n {
            y[i] = -y[i - 1] * y[i - 1] / (i as f64 + 1.0);
        }
        y[n] = x0 * x0;
        y
    }

    /// The reference direction `e_0` of the tangents.
    fn along_x0() -> Vec<f64> {
        let mut e = vec![0.0; 7];
        e[0] = 1.0;
        e
    }

    /// The tangent `[F_y; r^T] t = e` at `(x, lambda)` by the kernel and by hand:
    /// `F_y t = 0` gives `t_lambda = 2 x_0 t_0` and `t_i = -2 x_{i-1} t_{i-1} / (i + 1)`.
    fn tangent_at(x0: f64) -> (Vec<f64>, Vec<f64>) {
        let n = 6;
        let problem = Fold::new(n);
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut kernel = SparseKernel::new(Pattern::banded(n, 1, 0), Arclength::Euclidean).unwrap();
        let y = on_branch(x0);
        let t = kernel.tangent(&mut eval, &y, &along_x0()).unwrap();
        let mut exact = vec![1.0; n + 1];
        for i in 1..n {
            exact[i] = -2.0 * y[i - 1] * exact[i - 1] / (i as f64 + 1.0);
        }
        exact[n] = 2.0 * x0;
        let norm = dot(&exact, &exact).sqrt();
        exact.iter_mut().for_each(|v| *v /= norm);
        (t, exact)
    }

    #[test]
    fn tangents_by_block_elimination_match_the_closed_form_near_and_at_a_fold() {
        // Regular, nearly singular (f_x's smallest pivot 2e-9) and exactly singular (the
        // LU of f_x fails or gives no finite solution: the whole bordered matrix is used).
        for x0 in [0.5, 1e-3, 1e-9, 0.0] {
            let (t, exact) = tangent_at(x0);
            for (a, b) in t.iter().zip(&exact) {
                assert!((a - b).abs() < 1e-14, "x0 = {x0}: {t:?} vs {exact:?}");
            }
        }
    }

    #[test]
    fn the_rms_arclength_weighs_the_state_by_one_over_n() {
        let n = 6;
        let problem = Fold::new(n);
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut kernel = SparseKernel::new(Pattern::banded(n, 1, 0), Arclength::Rms).unwrap();
        let y0 = on_branch(-0.3);
        let t = kernel.tangent(&mut eval, &y0, &along_x0()).unwrap();
        // Unit in |t_x|^2 / n + t_lambda^2, and the closed-form direction.
        let weighted = t[..n].iter().map(|v| v * v).sum::<f64>() / n as f64 + t[n] * t[n];
        assert!((weighted - 1.0).abs() < 1e-14, "{weighted}");
        assert!((t[n] / t[0] - 2.0 * y0[0]).abs() < 1e-14, "{t:?}");
        let (y, _) = kernel
            .correct(&mut eval, &y0, &t, 0.05, &Settings::default())
            .unwrap();
        let d: Vec<f64> = y.iter().zip(&y0).map(|(a, b)| a - b).collect();
        let along = t[..n].iter().zip(&d).map(|(a, b)| a * b).sum::<f64>() / n as f64 + t[n] * d[n];
        assert!((along - 0.05).abs() < 1e-12, "{along}");
    }

    #[test]
    fn the_corrector_lands_on_the_branch_across_the_fold() {
        // From x_0 = -0.1 along the tangent through the fold at x_0 = 0 to x_0 ~ 0.1.
        let n = 6;
        let problem = Fold::new(n);
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let mut kernel = SparseKernel::new(Pattern::banded(n, 1, 0), Arclength::Euclidean).unwrap();
        let y0 = on_branch(-0.1);
        let t = kernel.tangent(&mut eval, &y0, &along_x0()).unwrap();
        let tight = Settings {
            tolerance: 1e-14,
            residual_tolerance: 1e-14,
            ..Settings::default()
        };
        for ds in [0.1, 0.2] {
            let (y, _) = kernel.correct(&mut eval, &y0, &t, ds, &tight).unwrap();
            let mut f = vec![0.0; n];
            eval.residual(&y, &mut f);
            assert!(max_norm(&f) <= 1e-14, "ds = {ds}: {f:?}");
            let arclength: f64 = t
                .iter()
                .zip(y.iter().zip(&y0))
                .map(|(a, (b, c))| a * (b - c))
                .sum();
            assert!((arclength - ds).abs() < 1e-12, "ds = {ds}: {arclength}");
        }
    }
}
