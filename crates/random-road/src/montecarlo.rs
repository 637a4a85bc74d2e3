//! Monte Carlo simulation of the full nonlinear model (Bouc-Wen law of eq 2.5 as written,
//! n = 1) on a white-noise-filtered road, and its comparison with the covariance results.
//!
//! * Road: the Ornstein-Uhlenbeck process `h' + alpha_r V h = w`, sampled exactly on a grid of
//!   step `dt` (`h_{k+1} = e^{-lambda dt} h_k + sigma sqrt(1 - e^{-2 lambda dt}) xi_k`), started
//!   from its stationary law, linearly interpolated between samples. The rear wheel sees
//!   `h_r(t) = h_f(t - tau)` (exact delay) or `h_f(t)` (neglected).
//! * Vehicle: classical fourth-order Runge-Kutta with step `dt`, from rest, for `burn_in`
//!   seconds, then `duration` seconds during which the squared outputs are time-averaged.
//! * Paths are independent (ChaCha8 generator, seed `seed`, stream = path index), so the
//!   standard error of the mean square is the sample standard deviation over paths divided by
//!   sqrt(paths); the rms standard error follows by the delta method, `SE(ms) / (2 rms)`.
//! * Time-step check: every path is rerun with step `2 dt` on the same road (every other
//!   sample), and the relative change of each rms is reported.

use crate::covariance::SolveOptions;
use crate::model::{half_rhs, quarter_rhs, Delay};
use crate::params::{Damper, Parameters};
use crate::sweep::{solve_point, ModelKind, SweepError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Monte Carlo settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct McOptions {
    /// Number of independent paths (at least 2).
    pub paths: usize,
    /// Base seed.
    pub seed: u64,
    /// Time step \[s\].
    pub dt: f64,
    /// Discarded initial time \[s\].
    pub burn_in: f64,
    /// Averaging time per path \[s\].
    pub duration: f64,
    /// Also run every path with step 2 dt and report the change.
    pub check_dt: bool,
}

impl Default for McOptions {
    /// 200 paths, seed 1, dt = 2e-5 s, 5 s burn-in, 20 s averaging, step check on.
    fn default() -> Self {
        McOptions {
            paths: 200,
            seed: 1,
            dt: 2e-5,
            burn_in: 5.0,
            duration: 20.0,
            check_dt: true,
        }
    }
}

/// Monte Carlo failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum McError {
    /// Bad options.
    #[error("Monte Carlo option {name} = {value}: {reason}")]
    Option {
        /// Option name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The simulation blew up (step too large for the stiff hysteresis).
    #[error("simulation diverged on path {path} at t = {time:.4} s (time step {dt} s too large?)")]
    Diverged {
        /// Path index.
        path: usize,
        /// Time of the blow-up.
        time: f64,
        /// Step used.
        dt: f64,
    },
    /// Sweep-level failure (unknown current, bad speed, solve failure).
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// rms estimate of one output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct McEstimate {
    /// Output name.
    pub name: &'static str,
    /// rms over all paths, SI units.
    pub rms: f64,
    /// Standard error of `rms`.
    pub std_error: f64,
    /// rms with step 2 dt (when checked).
    pub rms_coarse: Option<f64>,
}

/// Result of a Monte Carlo run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct McResult {
    /// Settings used.
    pub options: McOptions,
    /// One estimate per output.
    pub estimates: Vec<McEstimate>,
}

/// Road sample path on a uniform grid starting at time `t0`.
struct RoadPath {
    t0: f64,
    step: f64,
    h: Vec<f64>,
}

impl RoadPath {
    #[inline]
    fn at(&self, t: f64, stride: usize) -> f64 {
        let step = self.step * stride as f64;
        let x = (t - self.t0) / step;
        let k = (x.floor().max(0.0) as usize).min((self.h.len() - 1) / stride - 1);
        let frac = (x - k as f64).clamp(0.0, 1.0);
        let (a, b) = (self.h[k * stride], self.h[(k + 1) * stride]);
        a + frac * (b - a)
    }
}

fn road_path(rng: &mut ChaCha8Rng, lambda: f64, sigma: f64, dt: f64, t0: f64, t1: f64) -> RoadPath {
    let n = ((t1 - t0) / dt).ceil() as usize + 3;
    let n = n + (n % 2); // even count keeps the stride-2 grid inside the path
    let a = (-lambda * dt).exp();
    let s = sigma * (1.0 - a * a).sqrt();
    let mut h = Vec::with_capacity(n + 1);
    let mut x = sigma * rng.sample::<f64, _>(StandardNormal);
    h.push(x);
    for _ in 0..n {
        x = a * x + s * rng.sample::<f64, _>(StandardNormal);
        h.push(x);
    }
    RoadPath { t0, step: dt, h }
}

/// RK4 over [0, burn_in + duration] with step `stride * dt`; returns per-output mean squares.
fn integrate<const N: usize, const K: usize, F>(
    rhs: F,
    opts: &McOptions,
    stride: usize,
    path: usize,
) -> Result<[f64; K], McError>
where
    F: Fn(&[f64; N], f64) -> ([f64; N], [f64; K]),
{
    let h = opts.dt * stride as f64;
    let n_burn = (opts.burn_in / h).round() as usize;
    let n_avg = ((opts.duration / h).round() as usize).max(1);
    let mut x = [0.0; N];
    let mut acc = [0.0; K];
    let axpy = |x: &[f64; N], k: &[f64; N], c: f64| {
        let mut y = *x;
        for i in 0..N {
            y[i] += c * k[i];
        }
        y
    };
    for step in 0..n_burn + n_avg {
        let t = step as f64 * h;
        let (k1, out) = rhs(&x, t);
        if step >= n_burn {
            for i in 0..K {
                acc[i] += out[i] * out[i];
            }
        }
        let (k2, _) = rhs(&axpy(&x, &k1, 0.5 * h), t + 0.5 * h);
        let (k3, _) = rhs(&axpy(&x, &k2, 0.5 * h), t + 0.5 * h);
        let (k4, _) = rhs(&axpy(&x, &k3, h), t + h);
        for i in 0..N {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if !x.iter().all(|v| v.is_finite() && v.abs() < 1e6) {
            return Err(McError::Diverged {
                path,
                time: t,
                dt: h,
            });
        }
    }
    for a in acc.iter_mut() {
        *a /= n_avg as f64;
    }
    Ok(acc)
}

fn check_options(o: &McOptions) -> Result<(), McError> {
    let bad = |name, value: f64, reason| {
        Err(McError::Option {
            name,
            value,
            reason,
        })
    };
    if o.paths < 2 {
        return bad(
            "paths",
            o.paths as f64,
            "at least 2 paths are needed for a standard error",
        );
    }
    if !(o.dt.is_finite() && o.dt > 0.0 && o.dt <= 1e-2) {
        return bad("dt", o.dt, "must be in (0, 0.01] s");
    }
    if !(o.burn_in.is_finite() && o.burn_in >= 0.0) {
        return bad("burn_in", o.burn_in, "must be finite and non-negative");
    }
    if !(o.duration.is_finite() && o.duration > 0.0) {
        return bad("duration", o.duration, "must be finite and positive");
    }
    let steps = (o.burn_in + o.duration) / o.dt;
    if steps > 2e7 {
        return bad(
            "dt",
            o.dt,
            "more than 2e7 steps per path (the road path is kept in memory)",
        );
    }
    Ok(())
}

/// Per-path mean squares (fine step, and coarse step when checked).
type PathMs = (Vec<f64>, Option<Vec<f64>>);

fn simulate_path(
    params: &Parameters,
    model: ModelKind,
    d: &Damper,
    speed: f64,
    delay: Delay,
    opts: &McOptions,
    path: usize,
) -> Result<PathMs, McError> {
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    rng.set_stream(path as u64);
    let lambda = params.road.roughness * speed;
    let sigma = params.road.variance.sqrt();
    let t_end = opts.burn_in + opts.duration + 4.0 * opts.dt;
    let strides: &[usize] = if opts.check_dt { &[1, 2] } else { &[1] };
    let mut out: Vec<Vec<f64>> = Vec::new();
    match model {
        ModelKind::Quarter => {
            let road = road_path(&mut rng, lambda, sigma, opts.dt, 0.0, t_end);
            for &s in strides {
                let f = |x: &[f64; 6], t: f64| quarter_rhs(&params.quarter, d, x, road.at(t, s));
                out.push(integrate::<6, 4, _>(f, opts, s, path)?.to_vec());
            }
        }
        ModelKind::Half => {
            let tau = match delay {
                Delay::Exact => (params.half.front_distance + params.half.rear_distance) / speed,
                Delay::Neglected => 0.0,
            };
            let road = road_path(
                &mut rng,
                lambda,
                sigma,
                opts.dt,
                -tau - 2.0 * opts.dt,
                t_end,
            );
            for &s in strides {
                let f = |x: &[f64; 12], t: f64| {
                    half_rhs(&params.half, d, x, road.at(t, s), road.at(t - tau, s))
                };
                out.push(integrate::<12, 8, _>(f, opts, s, path)?.to_vec());
            }
        }
    }
    let coarse = if out.len() > 1 { out.pop() } else { None };
    Ok((out.remove(0), coarse))
}

/// Runs the Monte Carlo simulation of the nonlinear model (paths in parallel).
pub fn simulate(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speed: f64,
    delay: Delay,
    opts: &McOptions,
) -> Result<McResult, McError> {
    simulate_with_progress(params, model, current, speed, delay, opts, &|_, _| {})
}

/// [`simulate`] that calls `progress(paths done, paths)` after each path (from the worker
/// threads, in completion order).
pub fn simulate_with_progress(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speed: f64,
    delay: Delay,
    opts: &McOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<McResult, McError> {
    check_options(opts)?;
    if !(speed.is_finite() && speed > 0.0) {
        return Err(SweepError::BadSpeed(speed).into());
    }
    if model == ModelKind::Quarter && delay == Delay::Neglected {
        return Err(SweepError::DelayForQuarter.into());
    }
    let d = params
        .damper(current)
        .ok_or_else(|| SweepError::UnknownCurrent {
            current,
            available: params
                .dampers
                .iter()
                .map(|d| d.current.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    let done = AtomicUsize::new(0);
    let per_path: Vec<Result<PathMs, McError>> = (0..opts.paths)
        .into_par_iter()
        .map(|p| {
            let result = simulate_path(params, model, d, speed, delay, opts, p);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, opts.paths);
            result
        })
        .collect();
    let per_path: Vec<PathMs> = per_path.into_iter().collect::<Result<_, _>>()?;
    let names = model.outputs();
    let n = per_path.len() as f64;
    let estimates = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let ms: Vec<f64> = per_path.iter().map(|(f, _)| f[i]).collect();
            let mean = ms.iter().sum::<f64>() / n;
            let var = ms.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let rms = mean.sqrt();
            let se_ms = (var / n).sqrt();
            let rms_coarse = if opts.check_dt {
                let c: f64 = per_path
                    .iter()
                    .filter_map(|(_, c)| c.as_ref().map(|c| c[i]))
                    .sum::<f64>()
                    / n;
                Some(c.sqrt())
            } else {
                None
            };
            McEstimate {
                name,
                rms,
                std_error: se_ms / (2.0 * rms.max(f64::MIN_POSITIVE)),
                rms_coarse,
            }
        })
        .collect();
    Ok(McResult {
        options: *opts,
        estimates,
    })
}

/// One row of the covariance / Monte Carlo comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComparisonRow {
    /// Output name.
    pub name: &'static str,
    /// rms from the equivalent-linearisation covariance.
    pub covariance: f64,
    /// rms from Monte Carlo.
    pub monte_carlo: f64,
    /// Monte Carlo standard error.
    pub std_error: f64,
    /// (covariance - Monte Carlo) / Monte Carlo.
    pub relative_difference: f64,
    /// (covariance - Monte Carlo) / standard error.
    pub z_score: f64,
    /// Relative change of the Monte Carlo rms from step dt to 2 dt, if checked.
    pub dt_relative_change: Option<f64>,
}

/// Covariance versus Monte Carlo at one (current, speed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Model.
    pub model: ModelKind,
    /// Current \[A\].
    pub current: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Delay treatment (the same in both computations).
    pub delay: Delay,
    /// Monte Carlo settings.
    pub options: McOptions,
    /// One row per output.
    pub rows: Vec<ComparisonRow>,
}

/// Runs both computations and compares them.
pub fn compare(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speed: f64,
    delay: Delay,
    opts: &McOptions,
) -> Result<Comparison, McError> {
    compare_with_progress(params, model, current, speed, delay, opts, &|_, _| {})
}

/// [`compare`] with the path progress of [`simulate_with_progress`].
pub fn compare_with_progress(
    params: &Parameters,
    model: ModelKind,
    current: f64,
    speed: f64,
    delay: Delay,
    opts: &McOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Comparison, McError> {
    let mc = simulate_with_progress(params, model, current, speed, delay, opts, progress)?;
    let cov = solve_point(
        params,
        model,
        current,
        speed,
        delay,
        &SolveOptions::default(),
    )?;
    let rows = mc
        .estimates
        .iter()
        .map(|e| {
            let c = cov.get(e.name).unwrap_or(f64::NAN);
            ComparisonRow {
                name: e.name,
                covariance: c,
                monte_carlo: e.rms,
                std_error: e.std_error,
                relative_difference: (c - e.rms) / e.rms,
                z_score: (c - e.rms) / e.std_error,
                dt_relative_change: e.rms_coarse.map(|r| (r - e.rms) / e.rms),
            }
        })
        .collect();
    Ok(Comparison {
        model,
        current,
        speed,
        delay,
        options: *opts,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Allowance for the equivalent-linearisation error: with 100 paths x 20 s (quarter car,
    /// 0 and 1.5 A, 5 and 20 m/s) |covariance - MC| / MC was at most 0.74 %, within 1.5
    /// standard errors (MODEL.md), so 1 % bounds what was measured.
    const LINEARISATION_ERROR: f64 = 0.01;

    /// Every rms of `c` agrees with the covariance result to four standard errors plus the
    /// measured equivalent-linearisation error.
    fn assert_within_linearisation_bound(c: &Comparison) {
        for r in &c.rows {
            let tol = 4.0 * r.std_error + LINEARISATION_ERROR * r.monte_carlo;
            assert!(
                (r.covariance - r.monte_carlo).abs() <= tol,
                "{}: covariance {} vs MC {} +- {}",
                r.name,
                r.covariance,
                r.monte_carlo,
                r.std_error
            );
        }
    }

    /// Small runs are cheap enough for `cargo test`; the bound is a few standard errors plus
    /// the equivalent-linearisation error measured with large runs (see MODEL.md).
    #[test]
    fn quarter_monte_carlo_agrees_with_covariance() {
        let p = Parameters::thesis();
        let opts = McOptions {
            paths: 8,
            seed: 7,
            dt: 4e-5,
            burn_in: 2.0,
            duration: 6.0,
            check_dt: true,
        };
        let c = compare(&p, ModelKind::Quarter, 1.0, 20.0, Delay::Exact, &opts).unwrap();
        assert_within_linearisation_bound(&c);
        for r in &c.rows {
            assert!(r.std_error > 0.0 && r.std_error < 0.2 * r.monte_carlo);
            assert!(r.dt_relative_change.unwrap().abs() < 0.01, "{r:?}");
        }
    }

    /// Half car with the exact delay: pitch acceleration differs by 58 % between the delay
    /// treatments at 20 m/s, so this also checks the exact-delay covariance (eq 3.20 with
    /// exp(F tau)) against a simulation with the delayed rear road.
    #[test]
    fn half_monte_carlo_agrees_with_exact_delay_covariance() {
        let p = Parameters::thesis();
        let opts = McOptions {
            paths: 6,
            seed: 5,
            dt: 4e-5,
            burn_in: 2.0,
            duration: 5.0,
            check_dt: false,
        };
        let c = compare(&p, ModelKind::Half, 1.0, 20.0, Delay::Exact, &opts).unwrap();
        assert_within_linearisation_bound(&c);
        let pitch = c
            .rows
            .iter()
            .find(|r| r.name == "pitch_acceleration")
            .unwrap();
        let neglected = solve_point(
            &p,
            ModelKind::Half,
            1.0,
            20.0,
            Delay::Neglected,
            &SolveOptions::default(),
        )
        .unwrap()
        .get("pitch_acceleration")
        .unwrap();
        assert!((neglected - pitch.monte_carlo).abs() > 8.0 * pitch.std_error);
    }

    #[test]
    fn same_seed_same_result_different_seed_different() {
        let p = Parameters::thesis();
        let opts = McOptions {
            paths: 2,
            seed: 3,
            dt: 1e-4,
            burn_in: 0.2,
            duration: 0.5,
            check_dt: false,
        };
        let a = simulate(&p, ModelKind::Half, 0.5, 15.0, Delay::Exact, &opts).unwrap();
        let b = simulate(&p, ModelKind::Half, 0.5, 15.0, Delay::Exact, &opts).unwrap();
        assert_eq!(a, b);
        let c = simulate(
            &p,
            ModelKind::Half,
            0.5,
            15.0,
            Delay::Exact,
            &McOptions { seed: 4, ..opts },
        )
        .unwrap();
        assert_ne!(a.estimates[0].rms, c.estimates[0].rms);
    }

    #[test]
    fn bad_options_are_errors() {
        let p = Parameters::thesis();
        let base = McOptions::default();
        for o in [
            McOptions { paths: 1, ..base },
            McOptions { dt: 0.0, ..base },
            McOptions {
                dt: f64::NAN,
                ..base
            },
            McOptions {
                duration: -1.0,
                ..base
            },
        ] {
            assert!(simulate(&p, ModelKind::Quarter, 1.0, 20.0, Delay::Exact, &o).is_err());
        }
        assert!(simulate(&p, ModelKind::Quarter, 0.3, 20.0, Delay::Exact, &base).is_err());
    }

    #[test]
    fn road_path_has_stationary_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let sigma = 0.02;
        let r = road_path(&mut rng, 9.0, sigma, 1e-3, 0.0, 2000.0);
        let var = r.h.iter().map(|x| x * x).sum::<f64>() / r.h.len() as f64;
        // 2000 s / (1/9 s correlation time): relative SE of the variance about 1.5 %.
        assert!((var / (sigma * sigma) - 1.0).abs() < 0.06, "{var}");
        assert!((r.at(0.5e-3, 1) - 0.5 * (r.h[0] + r.h[1])).abs() < 1e-15);
    }
}
