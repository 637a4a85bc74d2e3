//! The coupled covariance / equivalent-linearisation problem.
//!
//! Unknowns: `theta = (C_h, K_h)` for each damper. For given `theta`, the stationary covariance
//! `P` solves `F(theta) P + P F(theta)^T + W = 0`; Wen's n = 1 formulas (eqs 2.7-2.8,
//! 3.13-3.16) give new coefficients `G(theta)` from `P`. The fixed point `theta = G(theta)` is
//! found by Newton's method on `R(theta) = G(theta) - theta` with a forward-difference Jacobian
//! and a backtracking line search on the scaled residual; a step that fails (unstable F,
//! singular Jacobian, no decrease) falls back to a damped fixed-point step. The plain fixed-point
//! iteration of the thesis is available for comparison ([`Method::FixedPoint`]).

use crate::lyapunov::{lyapunov_residual, LinalgError, RealSchur};
use crate::model::{LinearSystem, Linearisation};
use crate::params::Damper;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// sqrt(2 / pi).
const SQRT_2_PI: f64 = 0.797_884_560_802_865_4;

/// Failure of the coupled solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// Linear algebra failed.
    #[error("linear algebra: {0}")]
    Linalg(#[from] LinalgError),
    /// The linearised system is unstable: no stationary covariance exists.
    #[error("linearised system is unstable (spectral abscissa {0:.3e} 1/s)")]
    Unstable(f64),
    /// No convergence within the iteration limit.
    #[error("linearisation did not converge in {iterations} iterations (residual {residual:.3e})")]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
        /// Last scaled residual.
        residual: f64,
    },
}

/// Iteration used for the coupled problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Newton with line search, damped fixed-point fallback (default).
    Newton,
    /// The thesis's plain fixed point `theta <- G(theta)`.
    FixedPoint,
}

/// Options of the coupled solve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolveOptions {
    /// Stop when the scaled residual `max_i |G_i - theta_i| / max(|theta_i|, A)` is below this.
    pub tolerance: f64,
    /// Maximum number of outer iterations.
    pub max_iterations: usize,
    /// Iteration.
    pub method: Method,
}

impl Default for SolveOptions {
    /// tolerance 1e-10, 100 iterations, Newton.
    fn default() -> Self {
        SolveOptions {
            tolerance: 1e-10,
            max_iterations: 100,
            method: Method::Newton,
        }
    }
}

/// Second-order statistics of one damper's Bouc-Wen velocity v and hysteretic variable z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WenStatistics {
    /// sigma\[v\] \[m/s\].
    pub sigma_v: f64,
    /// sigma\[z\] \[m\].
    pub sigma_z: f64,
    /// E[v z] [m^2/s].
    pub e_vz: f64,
}

/// Wen's n = 1 coefficients (eqs 2.7-2.8) from the statistics.
pub fn wen_coefficients(d: &Damper, s: &WenStatistics) -> Linearisation {
    let sv = s.sigma_v.max(f64::MIN_POSITIVE);
    let sz = s.sigma_z.max(f64::MIN_POSITIVE);
    Linearisation {
        c_h: SQRT_2_PI * (d.gamma * s.e_vz / sv + d.beta * s.sigma_z) - d.a,
        k_h: SQRT_2_PI * (d.gamma * s.sigma_v + d.beta * s.e_vz / sz),
    }
}

/// A converged stationary solution.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Covariance P.
    pub p: DMatrix<f64>,
    /// State matrix F at the solution.
    pub f: DMatrix<f64>,
    /// Linearisation coefficients, one per damper.
    pub lin: Vec<Linearisation>,
    /// Statistics per damper.
    pub stats: Vec<WenStatistics>,
    /// Outer iterations.
    pub iterations: usize,
    /// Lyapunov solves done.
    pub lyapunov_solves: usize,
    /// Final scaled linearisation residual.
    pub residual: f64,
    /// Relative Lyapunov residual `|F P + P F^T + W| / max(|W|, |F||P|)`.
    pub lyapunov_residual: f64,
    /// Spectral abscissa of F [1/s] (negative).
    pub spectral_abscissa: f64,
    /// Last (Broyden-updated) Jacobian of `G - theta`, to warm-start a neighbouring solve.
    pub jacobian: Option<DMatrix<f64>>,
}

impl Solution {
    /// rms of each named output, `sqrt(c P c^T)`.
    pub fn rms<S: LinearSystem>(&self, sys: &S) -> Vec<(&'static str, f64)> {
        sys.outputs(&self.f)
            .into_iter()
            .map(|(name, c)| (name, (c.transpose() * &self.p * &c)[(0, 0)].max(0.0).sqrt()))
            .collect()
    }
}

struct Eval {
    p: DMatrix<f64>,
    f: DMatrix<f64>,
    w: DMatrix<f64>,
    g: Vec<f64>,
    stats: Vec<WenStatistics>,
    abscissa: f64,
}

fn to_vec(lin: &[Linearisation]) -> Vec<f64> {
    lin.iter().flat_map(|l| [l.c_h, l.k_h]).collect()
}

fn to_lin(theta: &[f64]) -> Vec<Linearisation> {
    theta
        .chunks(2)
        .map(|c| Linearisation {
            c_h: c[0],
            k_h: c[1],
        })
        .collect()
}

fn evaluate<S: LinearSystem>(sys: &S, theta: &[f64]) -> Result<Eval, SolveError> {
    let lin = to_lin(theta);
    let f = sys.state_matrix(&lin);
    let schur = RealSchur::new(&f)?;
    let abscissa = schur.spectral_abscissa();
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(SolveError::Unstable(abscissa));
    }
    let w = sys.excitation(&f)?;
    let p = schur.solve_lyapunov(&w)?;
    let mut g = Vec::with_capacity(theta.len());
    let mut stats = Vec::new();
    for (d, rows) in sys.dampers() {
        let pv: DVector<f64> = &p * &rows.v;
        let var_v = rows.v.dot(&pv);
        let var_z = p[(rows.z_index, rows.z_index)];
        if !(var_v > 0.0 && var_z > 0.0) {
            return Err(SolveError::Unstable(abscissa));
        }
        let s = WenStatistics {
            sigma_v: var_v.sqrt(),
            sigma_z: var_z.sqrt(),
            e_vz: pv[rows.z_index],
        };
        let l = wen_coefficients(d, &s);
        g.push(l.c_h);
        g.push(l.k_h);
        stats.push(s);
    }
    Ok(Eval {
        p,
        f,
        w,
        g,
        stats,
        abscissa,
    })
}

/// A starting guess from assumed statistics (sigma_v = 0.1 m/s, sigma_z = A / (2 (beta +
/// gamma)), correlation 0.5), one per damper.
pub fn initial_guess<S: LinearSystem>(sys: &S) -> Vec<Linearisation> {
    sys.dampers()
        .iter()
        .map(|(d, _)| {
            let sigma_v = 0.1;
            let sigma_z = d.a / (2.0 * (d.beta + d.gamma));
            wen_coefficients(
                d,
                &WenStatistics {
                    sigma_v,
                    sigma_z,
                    e_vz: 0.5 * sigma_v * sigma_z,
                },
            )
        })
        .collect()
}

fn scales<S: LinearSystem>(sys: &S) -> Vec<f64> {
    sys.dampers()
        .iter()
        .flat_map(|(d, _)| [d.a.max(1.0), d.a.max(1.0)])
        .collect()
}

fn scaled_residual(theta: &[f64], g: &[f64], scale: &[f64]) -> f64 {
    theta
        .iter()
        .zip(g)
        .zip(scale)
        .map(|((t, g), s)| (g - t).abs() / t.abs().max(*s))
        .fold(0.0, f64::max)
}

/// Forward-difference Jacobian of `R = G - theta` at `theta` (where `G = cur.g`).
fn fd_jacobian<S: LinearSystem>(
    sys: &S,
    theta: &[f64],
    cur: &Eval,
    scale: &[f64],
    solves: &mut usize,
) -> Option<DMatrix<f64>> {
    let m = theta.len();
    let mut jac = DMatrix::<f64>::zeros(m, m);
    for j in 0..m {
        let h = 1e-7 * theta[j].abs().max(scale[j]);
        let mut tp = theta.to_vec();
        tp[j] += h;
        *solves += 1;
        let e = evaluate(sys, &tp).ok()?;
        for i in 0..m {
            jac[(i, j)] = (e.g[i] - cur.g[i]) / h - if i == j { 1.0 } else { 0.0 };
        }
    }
    Some(jac)
}

/// Solves the coupled problem from `start` (default: [`initial_guess`]).
///
/// `jacobian` is an approximation of `d(G - theta)/d theta` to start from (for instance
/// [`Solution::jacobian`] of a neighbouring speed); without it a forward-difference Jacobian
/// is computed. Newton steps update it by Broyden's rank-one formula and recompute it by
/// finite differences when a step fails to reduce the residual.
pub fn solve<S: LinearSystem>(
    sys: &S,
    start: Option<&[Linearisation]>,
    jacobian: Option<&DMatrix<f64>>,
    opts: &SolveOptions,
) -> Result<Solution, SolveError> {
    let scale = scales(sys);
    let mut theta = match start {
        Some(s) => to_vec(s),
        None => to_vec(&initial_guess(sys)),
    };
    let m = theta.len();
    let mut jac: Option<DMatrix<f64>> = jacobian
        .filter(|j| j.nrows() == m && j.ncols() == m)
        .cloned();
    let mut fresh = false;
    let mut solves = 1;
    let mut cur = match evaluate(sys, &theta) {
        Ok(e) => e,
        Err(_) if start.is_some() => {
            theta = to_vec(&initial_guess(sys));
            jac = None;
            solves += 1;
            evaluate(sys, &theta)?
        }
        Err(e) => return Err(e),
    };
    let mut res = scaled_residual(&theta, &cur.g, &scale);
    let mut iterations = 0;
    while res > opts.tolerance {
        if iterations >= opts.max_iterations {
            return Err(SolveError::NoConvergence {
                iterations,
                residual: res,
            });
        }
        iterations += 1;
        let r: Vec<f64> = cur.g.iter().zip(&theta).map(|(g, t)| g - t).collect();
        let mut next: Option<(Vec<f64>, Eval, f64)> = None;
        if opts.method == Method::Newton {
            if jac.is_none() {
                jac = fd_jacobian(sys, &theta, &cur, &scale, &mut solves);
                fresh = true;
            }
            let step = jac
                .as_ref()
                .and_then(|j| j.clone().lu().solve(&-DVector::from_column_slice(&r)));
            if let Some(step) = step.filter(|s| s.iter().all(|x| x.is_finite())) {
                let mut lambda = 1.0;
                for _ in 0..12 {
                    let trial: Vec<f64> = theta
                        .iter()
                        .zip(step.iter())
                        .map(|(t, s)| t + lambda * s)
                        .collect();
                    solves += 1;
                    if let Ok(e) = evaluate(sys, &trial) {
                        let tr = scaled_residual(&trial, &e.g, &scale);
                        if tr < res * (1.0 - 1e-4 * lambda) || tr <= opts.tolerance {
                            next = Some((trial, e, tr));
                            break;
                        }
                    }
                    lambda *= 0.5;
                }
            }
            match (&next, fresh) {
                (Some((trial, e, _)), _) => {
                    // Broyden update J += (dR - J s) s^T / (s^T s).
                    if let Some(j) = jac.as_mut() {
                        let s =
                            DVector::from_iterator(m, trial.iter().zip(&theta).map(|(a, b)| a - b));
                        let dr =
                            DVector::from_iterator(m, (0..m).map(|i| (e.g[i] - trial[i]) - r[i]));
                        let ss = s.dot(&s);
                        if ss > 0.0 {
                            let u = (dr - &*j * &s) / ss;
                            *j += u * s.transpose();
                        }
                    }
                    fresh = false;
                }
                (None, false) => {
                    // A stale Jacobian failed: recompute it and retry this iteration.
                    jac = None;
                    continue;
                }
                (None, true) => {}
            }
        }
        if next.is_none() {
            // Fixed point (plain, or damped as Newton's fallback), halving on failure.
            let mut omega = if opts.method == Method::FixedPoint {
                1.0
            } else {
                0.5
            };
            for _ in 0..30 {
                let trial: Vec<f64> = theta.iter().zip(&r).map(|(t, r)| t + omega * r).collect();
                solves += 1;
                if let Ok(e) = evaluate(sys, &trial) {
                    let tr = scaled_residual(&trial, &e.g, &scale);
                    next = Some((trial, e, tr));
                    break;
                }
                omega *= 0.5;
            }
            jac = None;
        }
        let Some((t, e, rr)) = next else {
            return Err(SolveError::NoConvergence {
                iterations,
                residual: res,
            });
        };
        theta = t;
        cur = e;
        res = rr;
    }
    let lyap = lyapunov_residual(&cur.f, &cur.p, &cur.w);
    Ok(Solution {
        p: cur.p,
        f: cur.f,
        lin: to_lin(&theta),
        stats: cur.stats,
        iterations,
        lyapunov_solves: solves,
        residual: res,
        lyapunov_residual: lyap,
        spectral_abscissa: cur.abscissa,
        jacobian: jac,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Delay, Half, Quarter};
    use crate::params::Parameters;

    #[test]
    fn quarter_converges_for_all_currents_and_speeds() {
        let p = Parameters::thesis();
        for d in &p.dampers {
            for v in (5..=40).step_by(5) {
                let sys = Quarter::new(p.quarter.clone(), p.road.clone(), d.clone(), v as f64);
                let s = solve(&sys, None, None, &SolveOptions::default()).unwrap();
                assert!(
                    s.residual <= 1e-10,
                    "{} A {v} m/s: {}",
                    d.current,
                    s.residual
                );
                assert!(s.lyapunov_residual < 1e-12, "{}", s.lyapunov_residual);
                // The fixed point really is one: recompute G from P.
                let g = wen_coefficients(d, &s.stats[0]);
                assert!((g.c_h - s.lin[0].c_h).abs() <= 1e-8 * d.a);
                assert!((g.k_h - s.lin[0].k_h).abs() <= 1e-8 * s.lin[0].k_h.abs().max(d.a));
                assert!(s.spectral_abscissa < 0.0);
            }
        }
    }

    #[test]
    fn half_converges_for_both_delay_treatments() {
        let p = Parameters::thesis();
        for d in &p.dampers {
            for v in [5.0, 20.0, 40.0] {
                for delay in [Delay::Exact, Delay::Neglected] {
                    let sys = Half::new(p.half.clone(), p.road.clone(), d.clone(), v, delay);
                    let s = solve(&sys, None, None, &SolveOptions::default()).unwrap();
                    assert!(s.residual <= 1e-10);
                    assert!(s.lyapunov_residual < 1e-12, "{}", s.lyapunov_residual);
                    let min_eig = s.p.clone().symmetric_eigen().eigenvalues.min();
                    assert!(min_eig > -1e-9 * s.p.norm(), "P not PSD: {min_eig}");
                }
            }
        }
    }

    /// The road block of P must be the exact stationary covariance of the delayed road:
    /// E[hf^2] = E[hr^2] = sigma^2, E[hf hr] = sigma^2 exp(-alpha_r V tau) (or sigma^2 when the
    /// delay is neglected).
    #[test]
    fn road_covariance_with_exact_delay() {
        let p = Parameters::thesis();
        let d = p.damper(1.0).unwrap().clone();
        for v in [5.0, 12.0, 33.0] {
            for delay in [Delay::Exact, Delay::Neglected] {
                let sys = Half::new(p.half.clone(), p.road.clone(), d.clone(), v, delay);
                let s = solve(&sys, None, None, &SolveOptions::default()).unwrap();
                let s2 = p.road.variance;
                let (hf, hr) = (Half::HF, Half::HR);
                assert!((s.p[(hf, hf)] - s2).abs() < 1e-12 * s2.max(1.0) + 1e-14);
                assert!((s.p[(hr, hr)] - s2).abs() < 1e-12);
                let want = match delay {
                    Delay::Exact => s2 * (-p.road.roughness * v * sys.tau()).exp(),
                    Delay::Neglected => s2,
                };
                assert!(
                    (s.p[(hf, hr)] - want).abs() < 1e-10 * s2,
                    "{v} {delay:?}: {} vs {want}",
                    s.p[(hf, hr)]
                );
            }
        }
    }

    /// With a tiny wheelbase the exact delay tends to the neglected one.
    #[test]
    fn exact_delay_tends_to_neglected_as_tau_vanishes() {
        let mut p = Parameters::thesis();
        p.half.front_distance = 1e-6;
        p.half.rear_distance = 1e-6;
        let d = p.damper(0.5).unwrap().clone();
        let opts = SolveOptions::default();
        let run = |delay| {
            let sys = Half::new(p.half.clone(), p.road.clone(), d.clone(), 20.0, delay);
            let s = solve(&sys, None, None, &opts).unwrap();
            s.rms(&sys)
        };
        let (e, n) = (run(Delay::Exact), run(Delay::Neglected));
        for ((name, a), (_, b)) in e.iter().zip(&n) {
            assert!(
                (a - b).abs() <= 1e-4 * b.abs() + 1e-12,
                "{name}: {a} vs {b}"
            );
        }
    }

    #[test]
    fn quarter_covariance_matches_kronecker_solve() {
        let p = Parameters::thesis();
        let d = p.damper(0.0).unwrap().clone();
        let sys = Quarter::new(p.quarter.clone(), p.road.clone(), d, 25.0);
        let s = solve(&sys, None, None, &SolveOptions::default()).unwrap();
        let w = sys.excitation(&s.f).unwrap();
        let pk = crate::lyapunov::lyapunov_kronecker(&s.f, &w).unwrap();
        assert!((&pk - &s.p).norm() < 1e-8 * s.p.norm());
    }

    /// The thesis's plain fixed point does not converge here (measured: from the cold start it
    /// diverges to an unstable F within 9-16 iterations; from 0.1 % off the solution it is
    /// still at a residual of 1e-6..1e-3 after 200 iterations), while Newton converges.
    #[test]
    fn plain_fixed_point_fails_where_newton_converges() {
        let p = Parameters::thesis();
        let fp = SolveOptions {
            method: Method::FixedPoint,
            max_iterations: 200,
            ..SolveOptions::default()
        };
        for d in &p.dampers {
            for v in [5.0, 20.0, 40.0] {
                let sys = Quarter::new(p.quarter.clone(), p.road.clone(), d.clone(), v);
                let newton = solve(&sys, None, None, &SolveOptions::default()).unwrap();
                assert!(newton.iterations <= 20);
                assert!(solve(&sys, None, None, &fp).is_err());
                let near: Vec<Linearisation> = newton
                    .lin
                    .iter()
                    .map(|l| Linearisation {
                        c_h: l.c_h,
                        k_h: l.k_h * 1.001,
                    })
                    .collect();
                match solve(&sys, Some(&near), None, &fp) {
                    Err(SolveError::NoConvergence { residual, .. }) => assert!(residual > 1e-8),
                    other => panic!("plain fixed point unexpectedly {other:?}"),
                }
            }
        }
    }

    #[test]
    fn warm_start_converges_in_fewer_iterations() {
        let p = Parameters::thesis();
        let d = p.damper(1.5).unwrap().clone();
        let opts = SolveOptions::default();
        let a = Quarter::new(p.quarter.clone(), p.road.clone(), d.clone(), 20.0);
        let sa = solve(&a, None, None, &opts).unwrap();
        let b = Quarter::new(p.quarter.clone(), p.road.clone(), d, 21.0);
        let cold = solve(&b, None, None, &opts).unwrap();
        let warm = solve(&b, Some(&sa.lin), sa.jacobian.as_ref(), &opts).unwrap();
        assert!(warm.iterations <= cold.iterations);
        assert!((warm.lin[0].k_h - cold.lin[0].k_h).abs() < 1e-7 * cold.lin[0].k_h.abs());
    }
}
