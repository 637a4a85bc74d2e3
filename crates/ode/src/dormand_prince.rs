//! Adaptive explicit Runge-Kutta integration with the Dormand-Prince 5(4) pair.
//!
//! The fifth-order solution is propagated (local extrapolation), the embedded fourth-order
//! solution gives the error estimate, and the first-same-as-last property saves one
//! evaluation per accepted step. The state is a fixed-size array `[f64; N]`, so a step
//! allocates nothing.

use std::fmt;

/// Tolerances and limits of the adaptive integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdeOptions {
    /// Relative tolerance per component (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance per component (default 1e-12).
    pub atol: f64,
    /// Largest step size (default infinity).
    pub h_max: f64,
    /// Largest number of steps (accepted + rejected) per [`DormandPrince::advance`] call
    /// (default 10^8).
    pub max_steps: u64,
}

impl Default for OdeOptions {
    fn default() -> Self {
        OdeOptions {
            rtol: 1e-9,
            atol: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 100_000_000,
        }
    }
}

/// Why an integration stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum OdeError {
    /// The step size fell below the resolution of `t`.
    StepSizeUnderflow {
        /// Time at which it happened.
        t: f64,
    },
    /// The right-hand side produced a NaN or infinity (the solution blew up).
    NonFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// More than `max_steps` steps were needed.
    TooManySteps {
        /// Time reached.
        t: f64,
    },
}

impl fmt::Display for OdeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OdeError::StepSizeUnderflow { t } => write!(f, "step size underflow at t = {t}"),
            OdeError::NonFinite { t } => {
                write!(f, "the solution became non-finite at t = {t} (it blew up)")
            }
            OdeError::TooManySteps { t } => write!(f, "too many steps, stopped at t = {t}"),
        }
    }
}

impl std::error::Error for OdeError {}

/// Counters of an integrator's work.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OdeStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand side evaluations.
    pub evaluations: u64,
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One Dormand-Prince step of size `h` from `(t, y)` with `k1 = f(t, y)` given.
/// Returns the fifth-order solution, `f` at it (the next step's `k1`) and the local error
/// estimate vector (fifth minus fourth order solution).
pub fn step<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N], [f64; N])
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let mut tmp = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    let mut k5 = [0.0; N];
    let mut k6 = [0.0; N];
    let mut k7 = [0.0; N];
    for i in 0..N {
        tmp[i] = y[i] + h * A21 * k1[i];
    }
    f(t + C2 * h, &tmp, &mut k2);
    for i in 0..N {
        tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
    }
    f(t + C3 * h, &tmp, &mut k3);
    for i in 0..N {
        tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
    }
    f(t + C4 * h, &tmp, &mut k4);
    for i in 0..N {
        tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
    }
    f(t + C5 * h, &tmp, &mut k5);
    for i in 0..N {
        tmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
    }
    f(t + h, &tmp, &mut k6);
    let mut y_new = [0.0; N];
    for i in 0..N {
        y_new[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
    }
    f(t + h, &y_new, &mut k7);
    let mut err = [0.0; N];
    for i in 0..N {
        err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
    }
    (y_new, k7, err)
}

/// Adaptive Dormand-Prince 5(4) integrator that keeps its step size (and the FSAL
/// derivative) between calls to [`advance`](Self::advance), so integrating to many output
/// times in a row costs little more than one long integration.
#[derive(Clone, Debug)]
pub struct DormandPrince<const N: usize> {
    options: OdeOptions,
    h: Option<f64>,
    k1: Option<(f64, [f64; N], [f64; N])>,
    stats: OdeStats,
}

impl<const N: usize> DormandPrince<N> {
    /// A fresh integrator (the first step size is chosen automatically).
    pub fn new(options: OdeOptions) -> Self {
        DormandPrince {
            options,
            h: None,
            k1: None,
            stats: OdeStats::default(),
        }
    }

    /// Work done so far.
    pub fn stats(&self) -> OdeStats {
        self.stats
    }

    /// The step size the next step will try, once one has been chosen.
    pub fn step_size(&self) -> Option<f64> {
        self.h
    }

    fn error_norm(&self, y: &[f64; N], y_new: &[f64; N], err: &[f64; N]) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            let scale = self.options.atol + self.options.rtol * y[i].abs().max(y_new[i].abs());
            let e = err[i] / scale;
            sum += e * e;
        }
        (sum / N as f64).sqrt()
    }

    /// Initial step size by the usual heuristic (Hairer, Norsett & Wanner, II.4).
    fn initial_step<F>(&mut self, f: &mut F, t: f64, y: &[f64; N], k1: &[f64; N], dir: f64) -> f64
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        let o = &self.options;
        let (mut d0, mut d1) = (0.0f64, 0.0f64);
        for i in 0..N {
            let sc = o.atol + o.rtol * y[i].abs();
            d0 += (y[i] / sc).powi(2);
            d1 += (k1[i] / sc).powi(2);
        }
        let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let mut y1 = [0.0; N];
        for i in 0..N {
            y1[i] = y[i] + dir * h0 * k1[i];
        }
        let mut k2 = [0.0; N];
        f(t + dir * h0, &y1, &mut k2);
        self.stats.evaluations += 1;
        let mut d2 = 0.0f64;
        for i in 0..N {
            let sc = o.atol + o.rtol * y[i].abs();
            d2 += ((k2[i] - k1[i]) / sc).powi(2);
        }
        let d2 = (d2 / N as f64).sqrt() / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 5.0)
        };
        (100.0 * h0).min(h1).min(o.h_max)
    }

    /// Integrates `y' = f(t, y)` from `*t` to `t_end` (which may lie before `*t`), updating
    /// `t` and `y` in place. On error, `t` and `y` hold the last accepted state.
    pub fn advance<F>(
        &mut self,
        f: &mut F,
        t: &mut f64,
        y: &mut [f64; N],
        t_end: f64,
    ) -> Result<(), OdeError>
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        if *t == t_end {
            return Ok(());
        }
        let dir = if t_end > *t { 1.0 } else { -1.0 };
        let mut k1 = match self.k1 {
            Some((tk, yk, k)) if tk == *t && yk == *y => k,
            _ => {
                let mut k = [0.0; N];
                f(*t, y, &mut k);
                self.stats.evaluations += 1;
                k
            }
        };
        if !k1.iter().all(|v| v.is_finite()) {
            return Err(OdeError::NonFinite { t: *t });
        }
        let mut h = match self.h {
            Some(h) => h.abs().min(self.options.h_max),
            None => self.initial_step(f, *t, y, &k1, dir),
        };
        let mut steps = 0u64;
        loop {
            let remaining = (t_end - *t) * dir;
            if remaining <= 0.0 {
                break;
            }
            let last = h >= remaining;
            let h_try = if last { remaining } else { h };
            if h_try <= f64::EPSILON * t.abs().max(1.0) * 4.0 && !last {
                return Err(OdeError::StepSizeUnderflow { t: *t });
            }
            steps += 1;
            if steps > self.options.max_steps {
                return Err(OdeError::TooManySteps { t: *t });
            }
            let (y_new, k_new, err) = step(f, *t, y, &k1, dir * h_try);
            self.stats.evaluations += 6;
            let norm = self.error_norm(y, &y_new, &err);
            if !norm.is_finite() {
                // Non-finite trial: shrink hard; give up if the state itself is blowing up.
                if h_try < 1e-12 * t.abs().max(1.0) {
                    return Err(OdeError::NonFinite { t: *t });
                }
                self.stats.rejected += 1;
                h = h_try * 0.1;
                continue;
            }
            if norm <= 1.0 {
                self.stats.accepted += 1;
                *t = if last { t_end } else { *t + dir * h_try };
                *y = y_new;
                k1 = k_new;
                let factor = if norm == 0.0 {
                    5.0
                } else {
                    (0.9 * norm.powf(-0.2)).clamp(0.2, 5.0)
                };
                // Keep the controller's step, not the shortened last one.
                let h_next = (h_try * factor).min(self.options.h_max);
                h = if last { h.max(h_next) } else { h_next };
            } else {
                self.stats.rejected += 1;
                h = h_try * (0.9 * norm.powf(-0.2)).clamp(0.1, 1.0);
            }
        }
        self.h = Some(h);
        self.k1 = Some((*t, *y, k1));
        Ok(())
    }
}

/// Integrates `y' = f(t, y)` from `(t0, y0)` to `t1` with a fresh integrator; returns the
/// state at `t1` and the work counters.
pub fn integrate<const N: usize, F>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    options: OdeOptions,
) -> Result<([f64; N], OdeStats), OdeError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let mut solver = DormandPrince::new(options);
    let mut t = t0;
    let mut y = y0;
    solver.advance(&mut f, &mut t, &mut y, t1)?;
    Ok((y, solver.stats()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }

    #[test]
    fn harmonic_oscillator_over_many_periods() {
        let t1 = 20.0 * std::f64::consts::TAU + 1.0;
        let (y, stats) = integrate(oscillator, 0.0, [1.0, 0.0], t1, OdeOptions::default()).unwrap();
        assert!((y[0] - t1.cos()).abs() < 1e-7, "{y:?}");
        assert!((y[1] + t1.sin()).abs() < 1e-7, "{y:?}");
        assert!(stats.accepted > 100 && stats.evaluations >= 6 * stats.accepted);
    }

    #[test]
    fn exponential_decay_forward_and_backward() {
        let opts = OdeOptions::default();
        let (y, _) = integrate(
            |_t, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -2.0 * y[0],
            0.0,
            [3.0],
            2.0,
            opts,
        )
        .unwrap();
        let exact = 3.0 * (-4.0f64).exp();
        assert!(
            (y[0] - exact).abs() < 1e-9 * 3.0 + 1e-11,
            "{} vs {exact}",
            y[0]
        );
        // and back to t = 0
        let (y0, _) = integrate(
            |_t, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -2.0 * y[0],
            2.0,
            y,
            0.0,
            opts,
        )
        .unwrap();
        assert!((y0[0] - 3.0).abs() < 1e-6, "{}", y0[0]);
    }

    #[test]
    fn time_dependent_right_hand_side() {
        // y' = cos t, y(0) = 0  =>  y = sin t
        let (y, _) = integrate(
            |t, _y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = t.cos(),
            0.0,
            [0.0],
            5.0,
            OdeOptions::default(),
        )
        .unwrap();
        assert!((y[0] - 5.0f64.sin()).abs() < 1e-9);
    }

    #[test]
    fn fixed_step_global_error_is_fifth_order() {
        // y' = y, y(0) = 1 on [0, 1] with n equal steps.
        let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0];
        let mut errors = Vec::new();
        for n in [8usize, 16, 32] {
            let h = 1.0 / n as f64;
            let mut y = [1.0];
            let mut k1 = [1.0];
            for i in 0..n {
                let (y_new, k_new, _) = step(&mut f, i as f64 * h, &y, &k1, h);
                y = y_new;
                k1 = k_new;
            }
            errors.push((y[0] - 1.0f64.exp()).abs());
        }
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (4.6..5.6).contains(&order),
                "observed order {order}, errors {errors:?}"
            );
        }
    }

    #[test]
    fn embedded_error_estimate_is_fifth_power_of_h() {
        // The local error estimate of the 4th-order embedded solution scales like h^5.
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| oscillator(0.0, y, dy);
        let y = [1.0, 0.0];
        let k1 = [0.0, -1.0];
        let e = |h: f64, f: &mut _| {
            let (_, _, err) = step(f, 0.0, &y, &k1, h);
            err[0].hypot(err[1])
        };
        let (e1, e2) = (e(0.2, &mut f), e(0.1, &mut f));
        let order = (e1 / e2).log2();
        assert!((4.5..5.5).contains(&order), "estimate order {order}");
    }

    #[test]
    fn tighter_tolerance_gives_smaller_error_and_more_steps() {
        let t1 = 10.0;
        let mut last = (f64::INFINITY, 0u64);
        for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let opts = OdeOptions {
                rtol,
                atol: rtol * 1e-3,
                ..OdeOptions::default()
            };
            let (y, stats) = integrate(oscillator, 0.0, [1.0, 0.0], t1, opts).unwrap();
            let err = (y[0] - t1.cos()).hypot(y[1] + t1.sin());
            assert!(err < 100.0 * rtol, "rtol {rtol}: error {err}");
            assert!(
                err < last.0 && stats.accepted > last.1,
                "rtol {rtol}: {err} {stats:?}"
            );
            last = (err, stats.accepted);
        }
    }

    #[test]
    fn output_times_do_not_change_the_result_much() {
        let mut solver = DormandPrince::new(OdeOptions::default());
        let (mut t, mut y) = (0.0, [1.0, 0.0]);
        for k in 1..=100 {
            solver
                .advance(&mut oscillator, &mut t, &mut y, k as f64 * 0.1)
                .unwrap();
            assert_eq!(t, k as f64 * 0.1);
        }
        assert!((y[0] - 10.0f64.cos()).abs() < 1e-8);
    }

    #[test]
    fn blow_up_is_reported_not_hidden() {
        // y' = y^2, y(0) = 1 blows up at t = 1.
        let r = integrate(
            |_t, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = y[0] * y[0],
            0.0,
            [1.0],
            2.0,
            OdeOptions::default(),
        );
        let err = r.unwrap_err();
        match err {
            OdeError::StepSizeUnderflow { t } | OdeError::NonFinite { t } => {
                assert!((t - 1.0).abs() < 1e-2, "stopped at {t}")
            }
            OdeError::TooManySteps { .. } => panic!("unexpected {err}"),
        }
    }
}
