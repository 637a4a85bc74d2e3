//! The Newton kernel of equilibria of large sparse systems: the bordered Jacobian
//! `A = [f_x f_lambda; r^T]` as a sparse matrix (its structure built once from the pattern
//! of `f_x`, its entries by compressed AD), factored by faer's sparse LU (symbolic
//! analysis once per run, numeric factorisation per Newton iteration), with the
//! pseudo-arclength corrector and the tangent on it. No dense `n x n` matrix is formed.
//!
//! The bordered matrix is factored as a whole rather than by block elimination on `f_x`:
//! `f_x` is singular at a fold, exactly where the corrector must still solve, while `A`
//! stays regular along the branch through folds. Its dense last row and column are the
//! only non-sparse part. The border row is scaled down by a power of two before the
//! factorisation: unscaled, partial pivoting chose it as a pivot part-way through (its
//! Schur-complement entries grow along the elimination) and the factor filled in, making
//! a step cost `O(n^2)` (1-D Bratu, one step with stability, dev build: 45 ms at
//! n = 1000 and 450 ms at n = 4000 unscaled; 3.2 ms and 10 ms scaled).

use crate::corrector::{converged, max_norm};
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::sparse_lu::{SparseLu, Variant};
use crate::sparsity::{Colouring, Pattern};

/// Size of the border row relative to the largest entry of `f_x` after scaling: small
/// enough that the row is never chosen as a pivot while `f_x` offers one.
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

/// The bordered sparse Jacobian of a problem of dimension `n` and its factorisation.
pub(crate) struct SparseKernel {
    n: usize,
    pattern: Pattern,
    colouring: Colouring,
    /// Column offsets of `A` (`n + 2` entries): column `j < n` holds `f_x`'s column `j`,
    /// then the border entry in row `n`; column `n` holds `f_lambda` (every row) and the
    /// border's last entry.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    fx_values: Vec<f64>,
    f_lambda: Vec<f64>,
    f: Vec<f64>,
    lu: SparseLu,
    /// The power of two the border row is multiplied by in the last factorisation.
    border_scale: f64,
}

impl SparseKernel {
    /// The kernel for `f_x` of structure `pattern`; `None` when the symbolic analysis
    /// fails (out of memory).
    pub fn new(pattern: Pattern) -> Option<Self> {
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
        Some(SparseKernel {
            n,
            colouring: Colouring::greedy(&pattern),
            values: vec![0.0; row_idx.len()],
            fx_values: vec![0.0; pattern.nnz()],
            f_lambda: vec![0.0; n],
            f: vec![0.0; n],
            pattern,
            col_ptr,
            row_idx,
            lu,
            border_scale: 1.0,
        })
    }

    /// Evaluates `f` and the Jacobian at `y`, bordered by `border`, and factors it; `None`
    /// when an entry is not finite or the factorisation fails.
    fn factor<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
        border: &[f64],
    ) -> Option<()> {
        let n = self.n;
        self.evaluate(eval, y);
        self.border_scale = border_scale(&self.fx_values, border);
        for (j, &b) in border[..n].iter().enumerate() {
            let (from, to) = (self.pattern.col_start()[j], self.pattern.col_start()[j + 1]);
            let start = self.col_ptr[j];
            self.values[start..start + to - from].copy_from_slice(&self.fx_values[from..to]);
            self.values[start + to - from] = b * self.border_scale;
        }
        let last = self.col_ptr[n];
        self.values[last..last + n].copy_from_slice(&self.f_lambda);
        self.values[last + n] = border[n] * self.border_scale;
        if self.values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.lu
            .factor(&self.col_ptr, &self.row_idx, &self.values)
            .then_some(())
    }

    /// Evaluates `f`, `f_x` and `f_lambda` at `y` by compressed AD.
    fn evaluate<P: DynProblem + ?Sized>(&mut self, eval: &mut Evaluator<P>, y: &[f64]) {
        eval.jacobian_compressed(
            y,
            &mut self.f,
            (&self.pattern, &self.colouring),
            &mut self.fx_values,
            &mut self.f_lambda,
        );
    }

    /// The entries of `f_x` at `y` in the order of the pattern; `None` when one is not
    /// finite.
    pub fn jacobian_x<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
    ) -> Option<&[f64]> {
        self.evaluate(eval, y);
        self.fx_values
            .iter()
            .all(|v| v.is_finite())
            .then_some(&self.fx_values[..])
    }

    /// Pseudo-arclength corrector: from the predictor `y0 + ds t`, Newton on
    /// `[f(y); t.(y - y0) - ds] = 0` with the convergence test of the dense kernel. The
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
        for it in 1..=settings.max_newton_iterations {
            self.factor(eval, &y, t)?;
            let constraint = -ds
                + t.iter()
                    .zip(y.iter().zip(y0))
                    .map(|(ti, (a, b))| ti * (a - b))
                    .sum::<f64>();
            for (ri, fi) in r.iter_mut().zip(&self.f) {
                *ri = -fi;
            }
            r[n] = -constraint * self.border_scale;
            if !self.lu.solve(&mut r) {
                return None;
            }
            let step = max_norm(&r);
            for (yi, d) in y.iter_mut().zip(&r) {
                *yi += d;
            }
            if converged(step, max_norm(&y), settings) {
                eval.residual(&y, &mut self.f);
                if max_norm(&self.f) <= settings.residual_tolerance {
                    return Some((y, it));
                }
            }
        }
        None
    }

    /// The unit null vector of `F_y` at `y` oriented along `reference`: the solution of
    /// `[F_y; reference^T] t = e_(n+1)`, normalised; `None` when that matrix is singular.
    pub fn tangent<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        y: &[f64],
        reference: &[f64],
    ) -> Option<Vec<f64>> {
        self.factor(eval, y, reference)?;
        let mut t = vec![0.0; self.n + 1];
        t[self.n] = 1.0;
        if !self.lu.solve(&mut t) {
            return None;
        }
        let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        t.iter_mut().for_each(|v| *v /= norm);
        Some(t)
    }
}
