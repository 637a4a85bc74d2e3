//! Evaluation of `F(y) = f(x, p)` on the extended state `y = (x, lambda)`, where `lambda`
//! is the continuation parameter, and of its exact derivatives by forward-mode automatic
//! differentiation; for a forced system also `f(x, t, p)` with its derivative in `t`, and
//! the forcing period `T(lambda)` with its derivative. Buffers are allocated once, so
//! evaluations do not allocate.

use num_dual::{Derivative, Dual64, HyperDual64, HyperHyperDual64};

use crate::problem::{DualJacobian, DynProblem, JACOBIAN_DIRECTIONS};
use crate::sparsity::{Colouring, Pattern};

/// Evaluates a problem at fixed parameters with one of them free.
pub struct Evaluator<'a, P: ?Sized> {
    problem: &'a P,
    n: usize,
    free: usize,
    params: Vec<f64>,
    f64_p: Vec<f64>,
    dual_x: Vec<Dual64>,
    dual_p: Vec<Dual64>,
    dual_f: Vec<Dual64>,
    hd_x: Vec<HyperDual64>,
    hd_p: Vec<HyperDual64>,
    hd_f: Vec<HyperDual64>,
    hhd_x: Vec<HyperHyperDual64>,
    hhd_p: Vec<HyperHyperDual64>,
    hhd_f: Vec<HyperHyperDual64>,
    jd_x: Vec<DualJacobian>,
    jd_p: Vec<DualJacobian>,
    jd_f: Vec<DualJacobian>,
}

impl<'a, P: DynProblem + ?Sized> Evaluator<'a, P> {
    /// An evaluator with parameters `params` of which index `free` is the continuation
    /// parameter (its value is taken from `y[n]` at each call).
    pub fn new(problem: &'a P, params: &[f64], free: usize) -> Self {
        let n = problem.info().dim();
        let np = params.len();
        Evaluator {
            problem,
            n,
            free,
            params: params.to_vec(),
            f64_p: params.to_vec(),
            dual_x: vec![Dual64::from(0.0); n],
            dual_p: params.iter().map(|&v| Dual64::from(v)).collect(),
            dual_f: vec![Dual64::from(0.0); n],
            hd_x: vec![HyperDual64::from(0.0); n],
            hd_p: vec![HyperDual64::from(0.0); np],
            hd_f: vec![HyperDual64::from(0.0); n],
            hhd_x: vec![HyperHyperDual64::from(0.0); n],
            hhd_p: vec![HyperHyperDual64::from(0.0); np],
            hhd_f: vec![HyperHyperDual64::from(0.0); n],
            jd_x: vec![DualJacobian::from(0.0); n],
            jd_p: params.iter().map(|&v| DualJacobian::from(v)).collect(),
            jd_f: vec![DualJacobian::from(0.0); n],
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

    /// Index of the free parameter.
    pub fn free(&self) -> usize {
        self.free
    }

    /// The parameter vector given at construction (the run's start values).
    pub fn parameters(&self) -> &[f64] {
        &self.params
    }

    /// The full parameter vector at the continuation parameter value `lambda`.
    pub fn parameters_at(&self, lambda: f64) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.free] = lambda;
        p
    }

    /// `F(y)` into `f` (`n` entries).
    pub fn residual(&mut self, y: &[f64], f: &mut [f64]) {
        self.f64_p[self.free] = y[self.n];
        self.problem
            .rhs_f64(&y[..self.n], &self.f64_p, &mut f[..self.n]);
    }

    /// `F(y)` into `f` and the first `cols` columns of `F_y` into `jac`, column `j` at
    /// `jac[j * ld .. j * ld + n]` (column-major with leading dimension `ld`). Columns
    /// `0..n` are `f_x`, column `n` is `f_lambda`.
    pub fn jacobian(&mut self, y: &[f64], f: &mut [f64], jac: &mut [f64], ld: usize, cols: usize) {
        let n = self.n;
        for (d, &v) in self.dual_x.iter_mut().zip(&y[..n]) {
            *d = Dual64::from(v);
        }
        self.dual_p[self.free] = Dual64::from(y[n]);
        for j in 0..cols {
            if j < n {
                self.dual_x[j].eps = 1.0;
            } else {
                self.dual_p[self.free].eps = 1.0;
            }
            self.problem
                .rhs_dual(&self.dual_x, &self.dual_p, &mut self.dual_f);
            if j < n {
                self.dual_x[j].eps = 0.0;
            } else {
                self.dual_p[self.free].eps = 0.0;
            }
            let col = &mut jac[j * ld..j * ld + n];
            for (c, d) in col.iter_mut().zip(&self.dual_f) {
                *c = d.eps;
            }
        }
        for (fi, d) in f[..n].iter_mut().zip(&self.dual_f) {
            *fi = d.re;
        }
        if cols == 0 {
            self.residual(y, f);
        }
    }

    /// `f(x, t, p)` of a forced system at `y = (x, lambda)` into `f` (`n` entries).
    pub fn residual_at(&mut self, y: &[f64], t: f64, f: &mut [f64]) {
        self.f64_p[self.free] = y[self.n];
        self.problem
            .rhs_at_f64(&y[..self.n], t, &self.f64_p, &mut f[..self.n]);
    }

    /// `f(x, t, p)` into `f` and its `n + 2` derivative columns into `jac` (column `j` at
    /// `jac[j * ld .. j * ld + n]`): `f_x` (columns `0..n`), `f_lambda` (column `n`) and
    /// `f_t` (column `n + 1`).
    ///
    /// The columns are computed [`JACOBIAN_DIRECTIONS`] at a time, each block by one
    /// evaluation with [`DualJacobian`] numbers.
    pub fn jacobian_at(&mut self, y: &[f64], t: f64, f: &mut [f64], jac: &mut [f64], ld: usize) {
        let n = self.n;
        let seeded = |value: f64, column: usize, first: usize| {
            let number = DualJacobian::from(value);
            if (first..first + JACOBIAN_DIRECTIONS).contains(&column) {
                number.derivative(column - first)
            } else {
                number
            }
        };
        for first in (0..n + 2).step_by(JACOBIAN_DIRECTIONS) {
            for (k, (d, &v)) in self.jd_x.iter_mut().zip(&y[..n]).enumerate() {
                *d = seeded(v, k, first);
            }
            self.jd_p[self.free] = seeded(y[n], n, first);
            let time = seeded(t, n + 1, first);
            self.problem
                .rhs_at_dual_jacobian(&self.jd_x, time, &self.jd_p, &mut self.jd_f);
            let last = (first + JACOBIAN_DIRECTIONS).min(n + 2);
            for (r, d) in self.jd_f.iter().enumerate() {
                let Derivative(Some(eps)) = d.eps else {
                    for j in first..last {
                        jac[j * ld + r] = 0.0;
                    }
                    continue;
                };
                for j in first..last {
                    jac[j * ld + r] = eps[j - first];
                }
            }
        }
        self.jd_p[self.free] = DualJacobian::from(y[n]);
        for (fi, d) in f[..n].iter_mut().zip(&self.jd_f) {
            *fi = d.re;
        }
    }

    /// The forcing period `T(lambda)` and its derivative `dT/dlambda`, `None` for an
    /// autonomous problem.
    pub fn forcing_period(&mut self, lambda: f64) -> Option<(f64, f64)> {
        self.dual_p[self.free] = Dual64::new(lambda, 1.0);
        let period = self.problem.forcing_period_dual(&self.dual_p);
        self.dual_p[self.free] = Dual64::from(lambda);
        period.map(|t| (t.re, t.eps))
    }

    /// `F(y)` into `f`, the entries of `f_x` on `pattern` into `values` (in the pattern's
    /// column order, [`Pattern::row_indices`]) and `f_lambda` into `f_lambda`: one dual pass
    /// per colour of `colouring` (a colouring of `pattern`) and one for the parameter.
    /// Entries of `f_x` outside the pattern must vanish (the problem's declaration).
    pub fn jacobian_compressed(
        &mut self,
        y: &[f64],
        f: &mut [f64],
        (pattern, colouring): (&Pattern, &Colouring),
        values: &mut [f64],
        f_lambda: &mut [f64],
    ) {
        let n = self.n;
        for (d, &v) in self.dual_x.iter_mut().zip(&y[..n]) {
            *d = Dual64::from(v);
        }
        self.dual_p[self.free] = Dual64::from(y[n]);
        for c in 0..colouring.count() {
            for &j in colouring.group(c) {
                self.dual_x[j].eps = 1.0;
            }
            self.problem
                .rhs_dual(&self.dual_x, &self.dual_p, &mut self.dual_f);
            for &j in colouring.group(c) {
                self.dual_x[j].eps = 0.0;
                let range = pattern.col_start()[j]..pattern.col_start()[j + 1];
                for (v, &i) in values[range.clone()]
                    .iter_mut()
                    .zip(&pattern.row_indices()[range])
                {
                    *v = self.dual_f[i].eps;
                }
            }
        }
        self.dual_p[self.free].eps = 1.0;
        self.problem
            .rhs_dual(&self.dual_x, &self.dual_p, &mut self.dual_f);
        self.dual_p[self.free].eps = 0.0;
        for ((fi, dfi), d) in f[..n].iter_mut().zip(&mut f_lambda[..n]).zip(&self.dual_f) {
            *fi = d.re;
            *dfi = d.eps;
        }
    }

    /// Second directional derivative `D^2 F(y)[u, v]` into `out`, for directions `u`, `v`
    /// in the extended space (`n + 1` entries each).
    pub fn second(&mut self, y: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            self.hd_x[i] = HyperDual64::new(y[i], u[i], v[i], 0.0);
        }
        for (d, &p) in self.hd_p.iter_mut().zip(&self.params) {
            *d = HyperDual64::from(p);
        }
        self.hd_p[self.free] = HyperDual64::new(y[n], u[n], v[n], 0.0);
        self.problem
            .rhs_hyperdual(&self.hd_x, &self.hd_p, &mut self.hd_f);
        for (o, d) in out[..n].iter_mut().zip(&self.hd_f) {
            *o = d.eps1eps2;
        }
    }

    /// Third directional derivative `D^3 F(y)[u, v, w]` into `out` (directions in the
    /// extended space).
    pub fn third(&mut self, y: &[f64], u: &[f64], v: &[f64], w: &[f64], out: &mut [f64]) {
        let n = self.n;
        let hhd = |re: f64, a: f64, b: f64, c: f64| {
            HyperHyperDual64::new(re, a, b, c, 0.0, 0.0, 0.0, 0.0)
        };
        for i in 0..n {
            self.hhd_x[i] = hhd(y[i], u[i], v[i], w[i]);
        }
        for (d, &p) in self.hhd_p.iter_mut().zip(&self.params) {
            *d = HyperHyperDual64::from(p);
        }
        self.hhd_p[self.free] = hhd(y[n], u[n], v[n], w[n]);
        self.problem
            .rhs_hyperhyperdual(&self.hhd_x, &self.hhd_p, &mut self.hhd_f);
        for (o, d) in out[..n].iter_mut().zip(&self.hhd_f) {
            *o = d.eps1eps2eps3;
        }
    }

    /// Derived quantities at `y` into `out`.
    pub fn derived(&mut self, y: &[f64], out: &mut [f64]) {
        self.f64_p[self.free] = y[self.n];
        self.problem.derived(&y[..self.n], &self.f64_p, out);
    }

    /// The problem's events at `y = (x, lambda)`.
    pub fn event_values(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.problem.events().len()];
        let p = self.parameters_at(y[self.n]);
        self.problem.event_values(&y[..self.n], &p, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};
    use proptest::prelude::*;

    /// f(x, y; a) = (a x^2 y, sin(x) + a^3)
    struct Poly(ProblemInfo);
    impl Problem for Poly {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] * x[0] * x[1];
            f[1] = x[0].sin() + p[0] * p[0] * p[0];
        }
    }
    fn poly() -> Poly {
        Poly(ProblemInfo {
            name: "poly".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![Parameter::new("a", 2.0, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        })
    }

    /// `f_i = a x_i x_(i+1) + (i + 1) sin(t x_i)`, cyclic in `i`, nine components: the
    /// `n + 2 = 11` columns of `jacobian_at` take two blocks of directions.
    struct Ring(ProblemInfo);
    impl Problem for Ring {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            self.rhs_at(x, S::from(0.0), p, f);
        }
        fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
            let n = x.len();
            for i in 0..n {
                f[i] = p[0] * x[i] * x[(i + 1) % n] + (t * x[i]).sin() * (i + 1) as f64;
            }
        }
    }

    #[test]
    fn the_forced_jacobian_in_blocks_of_directions_is_exact() {
        let n = 9;
        let problem = Ring(ProblemInfo {
            name: "ring".into(),
            description: String::new(),
            variables: (0..n).map(|i| format!("x{i}")).collect(),
            parameters: vec![Parameter::new("a", 0.7, "")],
            derived: vec![],
            start: vec![0.0; n],
        });
        let mut e = Evaluator::new(&problem, &[0.7], 0);
        let mut y: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
        let a = 1.3;
        y.push(a);
        let t = 0.9;
        let mut f = vec![0.0; n];
        let mut jac = vec![f64::NAN; n * (n + 2)];
        e.jacobian_at(&y, t, &mut f, &mut jac, n);
        for i in 0..n {
            let (xi, xn) = (y[i], y[(i + 1) % n]);
            let k = (i + 1) as f64;
            assert!((f[i] - (a * xi * xn + k * (t * xi).sin())).abs() < 1e-15);
            for c in 0..n {
                let mut want = 0.0;
                if c == i {
                    want += a * xn + k * t * (t * xi).cos();
                }
                if c == (i + 1) % n {
                    want += a * xi;
                }
                assert!((jac[c * n + i] - want).abs() < 1e-14, "({i}, {c})");
            }
            assert!((jac[n * n + i] - xi * xn).abs() < 1e-15, "f_a of {i}");
            assert!(
                (jac[(n + 1) * n + i] - k * xi * (t * xi).cos()).abs() < 1e-14,
                "f_t of {i}"
            );
        }
    }

    #[test]
    fn jacobian_and_higher_derivatives_are_exact() {
        let problem = poly();
        let mut e = Evaluator::new(&problem, &[2.0], 0);
        let y = [0.5, -1.5, 3.0];
        let (x, yy, a) = (y[0], y[1], y[2]);
        let mut f = [0.0; 2];
        let mut jac = [0.0; 6];
        e.jacobian(&y, &mut f, &mut jac, 2, 3);
        assert_eq!(f, [a * x * x * yy, x.sin() + a * a * a]);
        let expected = [
            2.0 * a * x * yy,
            x.cos(),
            a * x * x,
            0.0,
            x * x * yy,
            3.0 * a * a,
        ];
        for (j, e) in jac.iter().zip(expected) {
            assert!((j - e).abs() < 1e-14);
        }
        // D^2 F [e_x, e_a] = (2 x y, 0); D^2 F [e_a, e_a] = (0, 6 a).
        let mut out = [0.0; 2];
        e.second(&y, &[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0], &mut out);
        assert!((out[0] - 2.0 * x * yy).abs() < 1e-14 && out[1].abs() < 1e-14);
        e.second(&y, &[0.0, 0.0, 1.0], &[0.0, 0.0, 1.0], &mut out);
        assert!((out[1] - 6.0 * a).abs() < 1e-14);
        // D^3 F [e_x, e_x, e_x] = (0, -cos x); [e_x, e_x, e_y] = (2 a, 0).
        e.third(
            &y,
            &[1.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &mut out,
        );
        assert!(out[0].abs() < 1e-14 && (out[1] + x.cos()).abs() < 1e-14);
        e.third(
            &y,
            &[1.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
            &mut out,
        );
        assert!((out[0] - 2.0 * a).abs() < 1e-14);
    }

    /// `f_i = sum_j a_ij sin(x_j + (j + 1) p0) x_j` over the entries `(j, a_ij)` of row `i`.
    struct RandomSparse {
        info: ProblemInfo,
        rows: Vec<Vec<(usize, f64)>>,
    }
    impl Problem for RandomSparse {
        fn info(&self) -> &ProblemInfo {
            &self.info
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            for (fi, row) in f.iter_mut().zip(&self.rows) {
                *fi = S::from(0.0);
                for &(j, a) in row {
                    *fi += (x[j] + p[0] * (j as f64 + 1.0)).sin() * x[j] * a;
                }
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn the_compressed_jacobian_equals_the_dense_one(
            (n, entries, y) in (1usize..30).prop_flat_map(|n| (
                Just(n),
                proptest::collection::vec((0..n, 0..n, -2.0f64..2.0), 0..5 * n),
                proptest::collection::vec(-1.5f64..1.5, n + 1),
            ))
        ) {
            let mut rows = vec![Vec::new(); n];
            for &(i, j, a) in &entries {
                rows[i].push((j, a));
            }
            let pattern = Pattern::from_entries(n, entries.iter().map(|&(i, j, _)| (i, j))).unwrap();
            let colouring = Colouring::greedy(&pattern);
            let problem = RandomSparse {
                info: ProblemInfo {
                    name: "random".into(),
                    description: String::new(),
                    variables: (0..n).map(|i| format!("x{i}")).collect(),
                    parameters: vec![Parameter::new("p", 0.3, "")],
                    derived: vec![],
                    start: vec![0.0; n],
                },
                rows,
            };
            let mut e = Evaluator::new(&problem, &[0.3], 0);
            let (mut f_dense, mut jac) = (vec![0.0; n], vec![0.0; n * (n + 1)]);
            e.jacobian(&y, &mut f_dense, &mut jac, n, n + 1);
            let (mut f, mut values, mut f_lambda) = (vec![0.0; n], vec![0.0; pattern.nnz()], vec![0.0; n]);
            e.jacobian_compressed(&y, &mut f, (&pattern, &colouring), &mut values, &mut f_lambda);
            prop_assert_eq!(&f, &f_dense);
            prop_assert_eq!(&f_lambda[..], &jac[n * n..]);
            // Every entry of the dense Jacobian: on the pattern from the compressed values,
            // zero off it.
            let mut expanded = vec![0.0; n * n];
            for j in 0..n {
                for (k, &i) in pattern.column(j).iter().enumerate() {
                    expanded[j * n + i] = values[pattern.col_start()[j] + k];
                }
            }
            for (a, b) in expanded.iter().zip(&jac[..n * n]) {
                prop_assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{} vs {}", a, b);
            }
        }
    }
}
