//! Evaluation of `f(x, p)` with two free parameters: the point is `z = (x, p1, p2, ...)`
//! (further entries, such as the Hopf curve's `kappa`, are ignored here). Exact first and
//! second derivatives in all `n + 2` directions by forward-mode dual numbers; buffers are
//! allocated once.

use nalgebra::DMatrix;
use num_dual::{Dual64, HyperDual64};

use crate::eval::Evaluator;
use crate::problem::DynProblem;

/// Evaluates a problem with parameters `free[0]` and `free[1]` taken from `z[n]`, `z[n+1]`.
pub struct Eval2<'a, P: ?Sized> {
    problem: &'a P,
    n: usize,
    free: [usize; 2],
    params: Vec<f64>,
    dual_x: Vec<Dual64>,
    dual_p: Vec<Dual64>,
    dual_f: Vec<Dual64>,
    hd_x: Vec<HyperDual64>,
    hd_p: Vec<HyperDual64>,
    hd_f: Vec<HyperDual64>,
}

impl<'a, P: DynProblem + ?Sized> Eval2<'a, P> {
    /// An evaluator at parameters `params` with `free1`, `free2` free (distinct indices).
    pub fn new(problem: &'a P, params: &[f64], free1: usize, free2: usize) -> Self {
        let n = problem.info().dim();
        let np = params.len();
        Eval2 {
            problem,
            n,
            free: [free1, free2],
            params: params.to_vec(),
            dual_x: vec![Dual64::from(0.0); n],
            dual_p: vec![Dual64::from(0.0); np],
            dual_f: vec![Dual64::from(0.0); n],
            hd_x: vec![HyperDual64::from(0.0); n],
            hd_p: vec![HyperDual64::from(0.0); np],
            hd_f: vec![HyperDual64::from(0.0); n],
        }
    }

    /// State dimension `n`.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The problem evaluated.
    pub fn problem(&self) -> &'a P {
        self.problem
    }

    /// The full parameter vector at the point `z`.
    pub fn parameters_at(&self, z: &[f64]) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.free[0]] = z[self.n];
        p[self.free[1]] = z[self.n + 1];
        p
    }

    /// A one-parameter evaluator frozen at the parameters of `z` (free parameter `free[0]`,
    /// so that its extended state is `(x, p1)`), for the normal-form coefficients.
    pub fn frozen(&self, z: &[f64]) -> (Evaluator<'a, P>, Vec<f64>) {
        let eval = Evaluator::new(self.problem, &self.parameters_at(z), self.free[0]);
        (eval, z[..=self.n].to_vec())
    }

    /// `f(z)` into `f` and the `n x (n + 2)` Jacobian `[f_x, f_p1, f_p2]` into `jac`.
    pub fn jacobian(&mut self, z: &[f64], f: &mut [f64], jac: &mut DMatrix<f64>) {
        let n = self.n;
        for (d, &v) in self.dual_x.iter_mut().zip(&z[..n]) {
            *d = Dual64::from(v);
        }
        for (d, &v) in self.dual_p.iter_mut().zip(&self.params) {
            *d = Dual64::from(v);
        }
        self.dual_p[self.free[0]] = Dual64::from(z[n]);
        self.dual_p[self.free[1]] = Dual64::from(z[n + 1]);
        for j in 0..n + 2 {
            self.seed_dual(j, 1.0);
            self.problem
                .rhs_dual(&self.dual_x, &self.dual_p, &mut self.dual_f);
            self.seed_dual(j, 0.0);
            for (i, d) in self.dual_f.iter().enumerate() {
                jac[(i, j)] = d.eps;
            }
        }
        for (fi, d) in f[..n].iter_mut().zip(&self.dual_f) {
            *fi = d.re;
        }
    }

    fn seed_dual(&mut self, j: usize, eps: f64) {
        if j < self.n {
            self.dual_x[j].eps = eps;
        } else {
            self.dual_p[self.free[j - self.n]].eps = eps;
        }
    }

    /// `D^2 f(z)[u, v]` into `out` for directions `u`, `v` with `n + 2` entries
    /// (state, then the two free parameters).
    pub fn second(&mut self, z: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            self.hd_x[i] = HyperDual64::new(z[i], u[i], v[i], 0.0);
        }
        for (d, &p) in self.hd_p.iter_mut().zip(&self.params) {
            *d = HyperDual64::from(p);
        }
        for k in 0..2 {
            self.hd_p[self.free[k]] = HyperDual64::new(z[n + k], u[n + k], v[n + k], 0.0);
        }
        self.problem
            .rhs_hyperdual(&self.hd_x, &self.hd_p, &mut self.hd_f);
        for (o, d) in out[..n].iter_mut().zip(&self.hd_f) {
            *o = d.eps1eps2;
        }
    }

    /// `d/dz_k (f_x(z) u)` for a state direction `u` (`n` entries) and every coordinate
    /// `k < n + 2`: column `k` of `out` (`n x (n + 2)`) is `D^2 f(z)[(u, 0, 0), e_k]`.
    pub fn jacobian_times_derivative(&mut self, z: &[f64], u: &[f64], out: &mut DMatrix<f64>) {
        let n = self.n;
        let mut ue = vec![0.0; n + 2];
        ue[..n].copy_from_slice(&u[..n]);
        let mut ek = vec![0.0; n + 2];
        let mut col = vec![0.0; n];
        for k in 0..n + 2 {
            ek[k] = 1.0;
            self.second(z, &ue, &ek, &mut col);
            ek[k] = 0.0;
            for i in 0..n {
                out[(i, k)] = col[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// f(x; a, b, c) = (a x0^2 + c, b^2 x1 + a b).
    struct Poly(ProblemInfo);
    impl Problem for Poly {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] * x[0] + p[2];
            f[1] = p[1] * p[1] * x[1] + p[0] * p[1];
        }
    }

    #[test]
    fn two_parameter_derivatives_are_exact() {
        let problem = Poly(ProblemInfo {
            name: "poly".into(),
            description: String::new(),
            variables: vec!["x0".into(), "x1".into()],
            parameters: vec![
                Parameter::new("a", 0.0, ""),
                Parameter::new("b", 0.0, ""),
                Parameter::new("c", 5.0, ""),
            ],
            derived: vec![],
            start: vec![0.0, 0.0],
        });
        // Free: b (first) and a (second); c = 5 fixed.
        let mut e = Eval2::new(&problem, &[0.0, 0.0, 5.0], 1, 0);
        let (x0, x1, b, a) = (0.5, -2.0, 3.0, 1.5);
        let z = [x0, x1, b, a];
        let mut f = [0.0; 2];
        let mut jac = DMatrix::zeros(2, 4);
        e.jacobian(&z, &mut f, &mut jac);
        assert_eq!(f, [a * x0 * x0 + 5.0, b * b * x1 + a * b]);
        let expected = DMatrix::from_row_slice(
            2,
            4,
            &[
                2.0 * a * x0,
                0.0,
                0.0,
                x0 * x0,
                0.0,
                b * b,
                2.0 * b * x1 + a,
                b,
            ],
        );
        assert!((&jac - &expected).amax() < 1e-14, "{jac}");
        // d/dz (f_x u) for u = (1, 1): f_x u = (2 a x0, b^2).
        let mut d = DMatrix::zeros(2, 4);
        e.jacobian_times_derivative(&z, &[1.0, 1.0], &mut d);
        let expected =
            DMatrix::from_row_slice(2, 4, &[2.0 * a, 0.0, 0.0, 2.0 * x0, 0.0, 0.0, 2.0 * b, 0.0]);
        assert!((&d - &expected).amax() < 1e-14, "{d}");
        assert_eq!(e.parameters_at(&z), vec![a, b, 5.0]);
    }
}
