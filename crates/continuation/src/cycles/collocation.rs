//! The collocation equations of a periodic orbit and their Jacobian, interval by interval.
//!
//! Time is rescaled to `t in [0, 1]`, so a `T`-periodic orbit of `x' = f(x, lambda)` is
//! a solution of `u' = T f(u, lambda)`, `u(0) = u(1)`; the `T`-periodic response of a
//! forced system `x' = f(x, s, lambda)` (period `T` in `s`) solves `u' = T f(u, T t,
//! lambda)` ([`Time::Forced`]). The mesh `0 = tau_0 < ... <
//! tau_N = 1` has `N = NTST` intervals; on interval `j` the orbit is the polynomial of
//! degree `m = NCOL` through the values at the nodes `tau_j + h_j i / m`, `i = 0..m`, and
//! the differential equation holds at the `m` Gauss points of the interval.
//!
//! Unknowns, in order: the `N m + 1` node values (`n` each; node `j m` is mesh point `j`,
//! node `N m` is the end `u(1)`, kept separate from `u(0)`), then `T`, then `lambda`.
//! Equations: `N m n` collocation equations, `n` periodicity equations `u(1) - u(0) = 0`,
//! and the bordering rows (phase condition, pseudo-arclength) given by the caller.

use crate::eval::Evaluator;
use crate::problem::DynProblem;

use super::basis::{lagrange, Basis};
use super::condense::System;

/// How the collocation equations depend on the rescaled time `t`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Time {
    /// `u' = T f(u, lambda)`: cycles of an autonomous system.
    Autonomous,
    /// `u' = T f(u, T t, lambda)`: the response of a system forced with period `T`, with
    /// the Jacobian's `T` column `-f - T t f_t`.
    Forced,
}

/// A collocation mesh with its basis, for a system of dimension `n`.
#[derive(Clone, Debug)]
pub struct Discretisation {
    /// State dimension.
    pub n: usize,
    /// Mesh points `tau_0 = 0 < ... < tau_N = 1`.
    pub mesh: Vec<f64>,
    /// The collocation basis.
    pub basis: Basis,
}

/// A linear functional `coefficients . y` on the unknowns with a right-hand side: one
/// bordering row of the collocation system.
#[derive(Clone, Debug)]
pub struct Border {
    /// One coefficient per unknown.
    pub coefficients: Vec<f64>,
    /// Right-hand side of the linear system (minus the functional's residual for Newton).
    pub rhs: f64,
}

impl Discretisation {
    /// A uniform mesh of `ntst` intervals with `ncol` collocation points each.
    pub fn uniform(n: usize, ntst: usize, ncol: usize) -> Self {
        Discretisation {
            n,
            mesh: (0..=ntst).map(|j| j as f64 / ntst as f64).collect(),
            basis: Basis::new(ncol),
        }
    }

    /// Number of mesh intervals `N`.
    pub fn ntst(&self) -> usize {
        self.mesh.len() - 1
    }

    /// Collocation points per interval `m`.
    pub fn ncol(&self) -> usize {
        self.basis.ncol
    }

    /// Number of nodes `N m + 1`.
    pub fn nodes(&self) -> usize {
        self.ntst() * self.ncol() + 1
    }

    /// Number of unknowns `(N m + 1) n + 2`.
    pub fn unknowns(&self) -> usize {
        self.nodes() * self.n + 2
    }

    /// Index of the period `T` in the unknowns.
    pub fn period_index(&self) -> usize {
        self.nodes() * self.n
    }

    /// Index of the parameter `lambda` in the unknowns.
    pub fn param_index(&self) -> usize {
        self.nodes() * self.n + 1
    }

    /// Rescaled time of node `k`.
    pub fn node_time(&self, k: usize) -> f64 {
        let m = self.ncol();
        let j = (k / m).min(self.ntst() - 1);
        let i = k - j * m;
        self.mesh[j] + (self.mesh[j + 1] - self.mesh[j]) * self.basis.node(i)
    }

    /// The weight of each node in `integral_0^1 <a(t), b(t)> dt` (exact for products of
    /// degree `m`); [`Discretisation::dot`] uses it.
    pub fn node_weights(&self) -> Vec<f64> {
        let m = self.ncol();
        let mut w = vec![0.0; self.nodes()];
        for j in 0..self.ntst() {
            let h = self.mesh[j + 1] - self.mesh[j];
            for i in 0..=m {
                w[j * m + i] += h * self.basis.node_weights[i];
            }
        }
        w
    }

    /// The inner product of the continuation, `integral <u, v> dt + w_T T_a T_b + w_l l_a
    /// l_b`, with the node weights `weights` and `[w_T, w_l] = tail` (the arclength
    /// weights of the period and the parameter).
    pub fn dot(&self, weights: &[f64], tail: [f64; 2], a: &[f64], b: &[f64]) -> f64 {
        let n = self.n;
        let mut sum = 0.0;
        for (k, w) in weights.iter().enumerate() {
            let (ak, bk) = (&a[k * n..(k + 1) * n], &b[k * n..(k + 1) * n]);
            sum += w * ak.iter().zip(bk).map(|(x, y)| x * y).sum::<f64>();
        }
        let p = self.period_index();
        sum + tail[0] * a[p] * b[p] + tail[1] * a[p + 1] * b[p + 1]
    }

    /// The pseudo-arclength row `<y - prev, tangent> = ds` in the inner product of
    /// [`dot`](Self::dot) with the node weights `weights` and the period and parameter
    /// weights `tail`, at the iterate `y` (the right-hand side is minus its residual).
    pub fn arclength_border(
        &self,
        (weights, tail): (&[f64], [f64; 2]),
        (prev, tangent, ds): (&[f64], &[f64], f64),
        y: &[f64],
    ) -> Border {
        let n = self.n;
        let mut coefficients = tangent.to_vec();
        for (k, w) in weights.iter().enumerate() {
            for c in &mut coefficients[k * n..(k + 1) * n] {
                *c *= w;
            }
        }
        coefficients[self.period_index()] *= tail[0];
        coefficients[self.param_index()] *= tail[1];
        let value: f64 = coefficients
            .iter()
            .zip(y.iter().zip(prev))
            .map(|(c, (a, b))| c * (a - b))
            .sum();
        Border {
            coefficients,
            rhs: ds - value,
        }
    }

    /// Coefficients of the phase condition `integral_0^1 <u(t), v'(t)> dt = 0` for the
    /// reference profile `v` (a full unknown vector; only its nodes are used).
    pub fn phase_coefficients(&self, v: &[f64]) -> Vec<f64> {
        let (n, m, q) = (self.n, self.ncol(), self.ncol() + 1);
        let mut c = vec![0.0; self.unknowns()];
        for j in 0..self.ntst() {
            for i in 0..q {
                // h_j w_i v'(node) with v' = sum_l l_l'(s_i) v_l / h_j: h_j cancels.
                let w = self.basis.node_weights[i];
                for l in 0..q {
                    let d = w * self.basis.node_derivatives[i * q + l];
                    for comp in 0..n {
                        c[(j * m + i) * n + comp] += d * v[(j * m + l) * n + comp];
                    }
                }
            }
        }
        c
    }

    /// The state at rescaled time `t in [0, 1]` from the piecewise polynomial `y`.
    pub fn state_at(&self, y: &[f64], t: f64, out: &mut [f64]) {
        let (n, m, q) = (self.n, self.ncol(), self.ncol() + 1);
        let ntst = self.ntst();
        let j = match self.mesh.partition_point(|&tau| tau <= t) {
            0 => 0,
            p => (p - 1).min(ntst - 1),
        };
        let h = self.mesh[j + 1] - self.mesh[j];
        let s = (t - self.mesh[j]) / h;
        let nodes: Vec<f64> = (0..q).map(|i| self.basis.node(i)).collect();
        let (mut values, mut derivatives) = (vec![0.0; q], vec![0.0; q]);
        lagrange(&nodes, s, &mut values, &mut derivatives);
        out[..n].fill(0.0);
        for (i, l) in values.iter().enumerate() {
            for c in 0..n {
                out[c] += l * y[(j * m + i) * n + c];
            }
        }
    }

    /// Rescaled time of collocation point `k` of interval `j`.
    fn collocation_time(&self, j: usize, k: usize) -> f64 {
        self.mesh[j] + (self.mesh[j + 1] - self.mesh[j]) * self.basis.gauss[k]
    }

    /// The collocation and periodicity residuals (`N m n + n` values) at `y`.
    pub fn residual<P: DynProblem + ?Sized>(
        &self,
        eval: &mut Evaluator<P>,
        time: Time,
        y: &[f64],
        out: &mut [f64],
    ) {
        let (n, m, q) = (self.n, self.ncol(), self.ncol() + 1);
        let (period, lambda) = (y[self.period_index()], y[self.param_index()]);
        let mut v = vec![0.0; n + 1];
        let mut f = vec![0.0; n];
        v[n] = lambda;
        for j in 0..self.ntst() {
            let h = self.mesh[j + 1] - self.mesh[j];
            for k in 0..m {
                let (values, derivatives) = (
                    &self.basis.values[k * q..(k + 1) * q],
                    &self.basis.derivatives[k * q..(k + 1) * q],
                );
                v[..n].fill(0.0);
                let row = &mut out[(j * m + k) * n..(j * m + k + 1) * n];
                row.fill(0.0);
                for i in 0..q {
                    for c in 0..n {
                        let u = y[(j * m + i) * n + c];
                        v[c] += values[i] * u;
                        row[c] += derivatives[i] / h * u;
                    }
                }
                match time {
                    Time::Autonomous => eval.residual(&v, &mut f),
                    Time::Forced => {
                        eval.residual_at(&v, period * self.collocation_time(j, k), &mut f)
                    }
                }
                for c in 0..n {
                    row[c] -= period * f[c];
                }
            }
        }
        let end = self.ntst() * m * n;
        for c in 0..n {
            out[end + c] = y[end + c] - y[c];
        }
    }

    /// The Newton system at `y`: Jacobian blocks interval by interval, periodicity, the
    /// two bordering rows. With `newton`, the right-hand side is minus the residual (the
    /// bordering rows carry their own); otherwise it is zero apart from the borders'.
    pub fn assemble<P: DynProblem + ?Sized>(
        &self,
        eval: &mut Evaluator<P>,
        time: Time,
        y: &[f64],
        borders: [&Border; 2],
        newton: bool,
    ) -> System {
        let (n, m, q) = (self.n, self.ncol(), self.ncol() + 1);
        let ntst = self.ntst();
        let mut system = System::new(n, m, ntst);
        let (period, lambda) = (y[self.period_index()], y[self.param_index()]);
        let mut v = vec![0.0; n + 1];
        let mut f = vec![0.0; n];
        let mut jac = vec![0.0; n * (n + 2)];
        let mut du = vec![0.0; n];
        v[n] = lambda;
        for j in 0..ntst {
            let h = self.mesh[j + 1] - self.mesh[j];
            let mut block = system.block_mut(j);
            for k in 0..m {
                let (values, derivatives) = (
                    &self.basis.values[k * q..(k + 1) * q],
                    &self.basis.derivatives[k * q..(k + 1) * q],
                );
                v[..n].fill(0.0);
                du.fill(0.0);
                for i in 0..q {
                    for c in 0..n {
                        let u = y[(j * m + i) * n + c];
                        v[c] += values[i] * u;
                        du[c] += derivatives[i] / h * u;
                    }
                }
                // f_t times dt/dT = t enters the T column of a forced system.
                let time_column = match time {
                    Time::Autonomous => {
                        eval.jacobian(&v, &mut f, &mut jac, n, n + 1);
                        None
                    }
                    Time::Forced => {
                        let t = self.collocation_time(j, k);
                        eval.jacobian_at(&v, period * t, &mut f, &mut jac, n);
                        Some(t)
                    }
                };
                for c in 0..n {
                    let row = block.row(k * n + c);
                    for i in 0..q {
                        let col = System::local_column(n, m, i);
                        for c2 in 0..n {
                            row[col + c2] = -period * values[i] * jac[c2 * n + c];
                        }
                        row[col + c] += derivatives[i] / h;
                    }
                    let tail = System::tail_column(n, m);
                    row[tail] = match time_column {
                        None => -f[c],
                        Some(t) => -f[c] - period * t * jac[(n + 1) * n + c],
                    };
                    row[tail + 1] = -period * jac[n * n + c];
                    row[tail + 2] = if newton {
                        -(du[c] - period * f[c])
                    } else {
                        0.0
                    };
                }
            }
        }
        let end = ntst * m * n;
        let periodicity: Vec<f64> = (0..n)
            .map(|c| if newton { -(y[end + c] - y[c]) } else { 0.0 })
            .collect();
        system.set_periodicity_rhs(&periodicity);
        for (r, border) in borders.iter().enumerate() {
            system.set_border(r, &border.coefficients, border.rhs);
        }
        system
    }
}
