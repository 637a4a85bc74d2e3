//! The harmonic-balance equations of a forced response and their exact Jacobian.
//!
//! The unknowns are the Fourier coefficients `c` of a response of period `P = K T(lambda)`
//! ([`super::fourier`], `K` the subharmonic order) and `lambda`. With
//! `nu = 2 pi / P` the response's fundamental frequency and `theta = nu t`, the residual is
//! the Galerkin projection of `x' - f(x, t, lambda)` onto the retained harmonics:
//! `R = D(nu) c - P[f]`, where `D(nu)` maps `(a_k, b_k)` to `(k nu b_k, -k nu a_k)` and
//! `P[g]` are the Fourier coefficients of `g(theta_j)` on the AFT samples. The Jacobian in
//! `c` is `D(nu) - G`, `G` the projection of `f_x(t_j) phi_q(theta_j)` onto each harmonic
//! `psi_p`, formed from the discrete Fourier coefficients of the sampled entries of `f_x`
//! by the product-to-sum identities (exact for the discrete sums); the `lambda` column is
//! `D'(nu) c nu_lambda - P[f_lambda + f_t t_lambda]`, with `t_j = P theta_j / (2 pi)`, so
//! `nu` and the sample times move with the forcing period exactly.

use std::f64::consts::PI;

use nalgebra::DMatrix;

use crate::eval::Evaluator;
use crate::problem::DynProblem;

use super::fourier::{cosine_block, sine_block, Aft};

/// The residual and the Jacobian of the harmonic-balance equations at one point.
pub(super) struct Linearised {
    /// `R(c, lambda)`, one entry per coefficient.
    pub residual: Vec<f64>,
    /// `(coefficients + 1)` square: the Jacobian `[R_c, R_lambda]` in the first
    /// `coefficients` rows, the last row left zero for a border.
    pub matrix: DMatrix<f64>,
    /// The response period `P = K T(lambda)`.
    pub period: f64,
}

/// The harmonic-balance equations of one problem at one truncation.
pub(super) struct Galerkin {
    /// The transforms between coefficients and samples.
    pub aft: Aft,
    /// `K`: the response's period is `K` forcing periods.
    pub subharmonic: usize,
    states: Vec<f64>,
    values: Vec<f64>,
    derivatives: Vec<f64>,
    forcing_term: Vec<f64>,
}

impl Galerkin {
    /// The equations of `n` components, `harmonics` harmonics, period `subharmonic`
    /// forcing periods.
    pub fn new(n: usize, harmonics: usize, subharmonic: usize) -> Self {
        let aft = Aft::new(n, harmonics);
        let samples = aft.samples;
        Galerkin {
            aft,
            subharmonic,
            states: vec![0.0; samples * n],
            values: vec![0.0; samples * n],
            derivatives: vec![0.0; samples * n * (n + 2)],
            forcing_term: vec![0.0; samples * n],
        }
    }

    /// Number of unknowns, the coefficients and `lambda`.
    pub fn unknowns(&self) -> usize {
        self.aft.coefficients() + 1
    }

    /// The response period `K T(lambda)` and its derivative in `lambda`; `None` where the
    /// forcing period is not positive and finite.
    pub fn period<P: DynProblem + ?Sized>(
        &self,
        eval: &mut Evaluator<P>,
        lambda: f64,
    ) -> Option<(f64, f64)> {
        let (t, slope) = eval.forcing_period(lambda)?;
        let k = self.subharmonic as f64;
        (t.is_finite() && t > 0.0 && slope.is_finite()).then_some((k * t, k * slope))
    }

    /// The residual and the Jacobian at `z = (c, lambda)`; `None` where the forcing
    /// period is not positive and finite or a value is not finite.
    pub fn linearise<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        z: &[f64],
    ) -> Option<Linearised> {
        let (n, h, samples) = (self.aft.n, self.aft.harmonics, self.aft.samples);
        let m = self.aft.coefficients();
        let lambda = z[m];
        let (period, period_slope) = self.period(eval, lambda)?;
        let nu = 2.0 * PI / period;
        let nu_slope = -nu * period_slope / period;
        self.aft.synthesise(&z[..m], &mut self.states);
        let stride = n * (n + 2);
        let mut y = vec![0.0; n + 1];
        y[n] = lambda;
        for j in 0..samples {
            let fraction = j as f64 / samples as f64;
            y[..n].copy_from_slice(&self.states[j * n..(j + 1) * n]);
            let jac = &mut self.derivatives[j * stride..(j + 1) * stride];
            eval.jacobian_at(
                &y,
                period * fraction,
                &mut self.values[j * n..(j + 1) * n],
                jac,
                n,
            );
            for r in 0..n {
                // d f / d lambda along the samples, whose times t_j = P j / N move too.
                self.forcing_term[j * n + r] =
                    jac[n * n + r] + jac[(n + 1) * n + r] * period_slope * fraction;
            }
        }
        let mut residual = vec![0.0; m];
        let mut matrix = DMatrix::zeros(m + 1, m + 1);
        let mut column = vec![0.0; m];
        for i in 0..n {
            self.aft.transform(|j| self.values[j * n + i]);
            self.aft.project(i, &mut residual);
            self.aft.transform(|j| self.forcing_term[j * n + i]);
            self.aft.project(i, &mut column);
        }
        for (r, c) in residual.iter_mut().zip(&mut column) {
            *r = -*r;
            *c = -*c;
        }
        self.add_time_derivative(&mut residual, z, nu);
        for k in 1..=h {
            let kf = k as f64;
            for i in 0..n {
                let (ai, bi) = (cosine_block(k) * n + i, sine_block(k) * n + i);
                column[ai] += kf * nu_slope * z[bi];
                column[bi] -= kf * nu_slope * z[ai];
                matrix[(ai, bi)] += kf * nu;
                matrix[(bi, ai)] -= kf * nu;
            }
        }
        for (r, v) in column.iter().enumerate() {
            matrix[(r, m)] = *v;
        }
        for r in 0..n {
            for c in 0..n {
                self.aft
                    .transform(|j| self.derivatives[j * stride + c * n + r]);
                self.subtract_projected_entry(&mut matrix, r, c);
            }
        }
        let finite = residual.iter().all(|v| v.is_finite()) && matrix.iter().all(|v| v.is_finite());
        finite.then_some(Linearised {
            residual,
            matrix,
            period,
        })
    }

    /// The residual alone at `z = (c, lambda)` (no Jacobian: the right-hand side is
    /// evaluated in `f64`) and the response period; `None` as for
    /// [`linearise`](Self::linearise).
    pub fn residual<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Evaluator<P>,
        z: &[f64],
    ) -> Option<(Vec<f64>, f64)> {
        let (n, samples) = (self.aft.n, self.aft.samples);
        let m = self.aft.coefficients();
        let lambda = z[m];
        let (period, _) = self.period(eval, lambda)?;
        self.aft.synthesise(&z[..m], &mut self.states);
        let mut y = vec![0.0; n + 1];
        y[n] = lambda;
        for j in 0..samples {
            y[..n].copy_from_slice(&self.states[j * n..(j + 1) * n]);
            let t = period * j as f64 / samples as f64;
            eval.residual_at(&y, t, &mut self.values[j * n..(j + 1) * n]);
        }
        let mut residual = vec![0.0; m];
        for i in 0..n {
            self.aft.transform(|j| self.values[j * n + i]);
            self.aft.project(i, &mut residual);
        }
        residual.iter_mut().for_each(|r| *r = -*r);
        self.add_time_derivative(&mut residual, z, 2.0 * PI / period);
        residual
            .iter()
            .all(|v| v.is_finite())
            .then_some((residual, period))
    }

    /// Adds `D(nu) c` to `residual`: `(k nu b_k, -k nu a_k)` on harmonic `k`.
    fn add_time_derivative(&self, residual: &mut [f64], z: &[f64], nu: f64) {
        let n = self.aft.n;
        for k in 1..=self.aft.harmonics {
            let kf = k as f64;
            for i in 0..n {
                let (ai, bi) = (cosine_block(k) * n + i, sine_block(k) * n + i);
                residual[ai] += kf * nu * z[bi];
                residual[bi] -= kf * nu * z[ai];
            }
        }
    }

    /// Subtracts from `matrix` the projections `P_p[J_rc phi_q]` of the last transformed
    /// entry `J_rc` of `f_x` for every pair of harmonic blocks `p` (row, component `r`)
    /// and `q` (column, component `c`), by the product-to-sum identities on the discrete
    /// means `C(m) = mean(J cos(m theta))`, `S(m) = mean(J sin(m theta))`.
    fn subtract_projected_entry(&self, matrix: &mut DMatrix<f64>, r: usize, c: usize) {
        let (n, h) = (self.aft.n, self.aft.harmonics as isize);
        let cs = |m: isize| self.aft.mean_cos_sin(m);
        let block = |k: isize, cosine: bool| -> usize {
            match (k, cosine) {
                (0, _) => 0,
                (k, true) => cosine_block(k as usize),
                (k, false) => sine_block(k as usize),
            }
        };
        // Row harmonic 0: the mean of J phi_q.
        matrix[(r, c)] -= cs(0).0;
        for l in 1..=h {
            matrix[(r, block(l, true) * n + c)] -= cs(l).0;
            matrix[(r, block(l, false) * n + c)] -= cs(l).1;
        }
        for k in 1..=h {
            let (ra, rb) = (block(k, true) * n + r, block(k, false) * n + r);
            // The constant column: 2 mean(J cos k), 2 mean(J sin k).
            matrix[(ra, c)] -= 2.0 * cs(k).0;
            matrix[(rb, c)] -= 2.0 * cs(k).1;
            for l in 1..=h {
                let (ca, cb) = (block(l, true) * n + c, block(l, false) * n + c);
                let (sum, difference) = (cs(k + l), cs(k - l));
                // 2 cos k cos l = cos(k - l) + cos(k + l), and so on.
                matrix[(ra, ca)] -= difference.0 + sum.0;
                matrix[(ra, cb)] -= sum.1 - difference.1;
                matrix[(rb, ca)] -= sum.1 + difference.1;
                matrix[(rb, cb)] -= difference.0 - sum.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// `x'' + 0.1 x' + (1 + 0.2 sin(w t)) x + 0.5 x^3 = 0.3 cos(w t)` with `w` the free
    /// parameter: the `t`-dependent stiffness exercises `f_t`.
    struct Duffing(ProblemInfo);

    impl Problem for Duffing {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            self.rhs_at(x, S::from(0.0), p, f);
        }
        fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
            let stiffness = (p[0] * t).sin() * 0.2 + 1.0;
            f[0] = x[1];
            f[1] = -x[1] * 0.1 - x[0] * stiffness - x[0].powi(3) * 0.5 + (p[0] * t).cos() * 0.3;
        }
        fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
            Some(p[0].recip() * (2.0 * PI))
        }
    }

    fn duffing() -> Duffing {
        Duffing(ProblemInfo {
            name: "test".into(),
            description: String::new(),
            variables: vec!["x".into(), "v".into()],
            parameters: vec![Parameter::new("w", 0.9, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        })
    }

    /// The residual alone (evaluated in `f64`) equals the linearisation's residual.
    #[test]
    fn the_residual_alone_is_the_linearisations() {
        let problem = duffing();
        for subharmonic in [1, 3] {
            let mut eval = Evaluator::new(&problem, &[0.9], 0);
            let mut g = Galerkin::new(2, 4, subharmonic);
            let mut z: Vec<f64> = (0..g.unknowns())
                .map(|k| 0.2 * (k as f64 * 0.7).sin())
                .collect();
            z[g.unknowns() - 1] = 0.85;
            let full = g.linearise(&mut eval, &z).unwrap();
            let (alone, period) = g.residual(&mut eval, &z).unwrap();
            assert_eq!(period, full.period);
            for (a, b) in alone.iter().zip(&full.residual) {
                assert!((a - b).abs() < 1e-14, "K {subharmonic}: {a} vs {b}");
            }
        }
    }

    /// The assembled Jacobian against central differences of the residual, for the
    /// primary response and a subharmonic one.
    #[test]
    fn jacobian_matches_finite_differences() {
        let problem = duffing();
        for subharmonic in [1, 2] {
            let mut eval = Evaluator::new(&problem, &[0.9], 0);
            let mut g = Galerkin::new(2, 4, subharmonic);
            let mut z: Vec<f64> = (0..g.unknowns())
                .map(|k| 0.2 * (k as f64 * 1.3).cos())
                .collect();
            z[g.unknowns() - 1] = 0.9;
            let at = g.linearise(&mut eval, &z).unwrap();
            let d = 1e-6;
            for col in 0..z.len() {
                let mut plus = z.clone();
                plus[col] += d;
                let mut minus = z.clone();
                minus[col] -= d;
                let rp = g.linearise(&mut eval, &plus).unwrap().residual;
                let rm = g.linearise(&mut eval, &minus).unwrap().residual;
                for row in 0..z.len() - 1 {
                    let fd = (rp[row] - rm[row]) / (2.0 * d);
                    let exact = at.matrix[(row, col)];
                    assert!(
                        (fd - exact).abs() < 1e-7 * (1.0 + exact.abs()),
                        "K {subharmonic}, ({row}, {col}): {exact} vs {fd}"
                    );
                }
            }
        }
    }
}
