//! Direct time integration of the eps-ordered equations of motion (4.3)-(4.4) and the
//! extraction of the harmonic amplitudes that the slow flows predict.

use std::f64::consts::TAU;
use std::fmt;

use crate::{validate_parameters, Case, EomCoefficients};
use ode::{DormandPrince, OdeError, OdeOptions, OdeStats};

/// The non-dimensional equations of motion in the ordering of the multiple-scales analysis,
/// state `y = [z1, z1', z2, z2']` with `' = d/dtau`:
///
/// ```text
/// z1'' + z1 + eps N1(z, z') = g F sin(W tau)
/// z2'' + w2^2 z2 + eps N2(z, z') = g F sin(W tau - phi)
/// ```
///
/// `N1, N2` are the `B1..B14` terms of (4.3)-(4.4); `g = eps` for the primary cases (soft
/// forcing) and `g = 1` for the superharmonic case (hard forcing). The frequencies follow the
/// resonance conditions: 1:1 `W = 1 + eps sigma`, `w2^2 = 1 + eps ((omega2/omega1)^2 - 1)`
/// (the physical ratio at `eps = 1`); 1:3 primary `W = 1 + eps sigma1`,
/// `w2 = 3 + eps sigma2`; superharmonic `W = (1 + eps sigma1)/3`, `w2 = 3 - eps sigma2`.
/// At `eps = 1` the 1:1 system is exactly (4.3)-(4.4); the 1:3 systems impose
/// `omega2 = 3 omega1` as the thesis does.
#[derive(Clone, Debug)]
pub struct EquationsOfMotion {
    case: Case,
    coefficients: EomCoefficients<f64>,
}

impl EquationsOfMotion {
    /// The equations of `case` for the parameter vector `p` (checked with
    /// [`validate_parameters`]).
    pub fn new(case: Case, p: &[f64]) -> Result<Self, SimulateError> {
        validate_parameters(case, p).map_err(SimulateError::Parameters)?;
        let coefficients = EomCoefficients::new(case, p);
        if coefficients.omega == 0.0 {
            return Err(SimulateError::Options(
                "the forcing frequency W is zero for these parameters".into(),
            ));
        }
        Ok(EquationsOfMotion { case, coefficients })
    }

    /// The resonance case.
    pub fn case(&self) -> Case {
        self.case
    }

    /// Forcing frequency `W` (may be negative for large negative detunings at `eps = 1`).
    pub fn forcing_frequency(&self) -> f64 {
        self.coefficients.omega
    }

    /// Forcing period `2 pi / |W|`.
    pub fn period(&self) -> f64 {
        TAU / self.coefficients.omega.abs()
    }

    /// `w2^2`, the rear linear coefficient used.
    pub fn rear_frequency_squared(&self) -> f64 {
        self.coefficients.w2sq
    }

    /// Writes `y'` for the state `y = [z1, z1', z2, z2']` at time `tau` (the equations of
    /// [`EomCoefficients::rhs`], in `f64`).
    #[inline]
    pub fn rhs(&self, tau: f64, y: &[f64; 4], dy: &mut [f64; 4]) {
        self.coefficients.rhs(tau, y, dy);
    }
}

/// Why a simulation could not be run or finished.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulateError {
    /// A parameter is not physical (message names it).
    Parameters(String),
    /// The options are inconsistent (message says which).
    Options(String),
    /// The integrator failed (for example the response blew up).
    Ode(OdeError),
}

impl fmt::Display for SimulateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulateError::Parameters(m) | SimulateError::Options(m) => f.write_str(m),
            SimulateError::Ode(e) => write!(f, "time integration failed: {e}"),
        }
    }
}

impl std::error::Error for SimulateError {}

impl From<OdeError> for SimulateError {
    fn from(e: OdeError) -> Self {
        SimulateError::Ode(e)
    }
}

/// Harmonic amplitudes of the two modes at their response frequencies, in the slow-flow
/// convention `z_i ~ p_i cos(w_i tau) + q_i sin(w_i tau)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Amplitudes {
    /// Cosine coefficient of mode 1.
    pub p1: f64,
    /// Sine coefficient of mode 1.
    pub q1: f64,
    /// Cosine coefficient of mode 2.
    pub p2: f64,
    /// Sine coefficient of mode 2.
    pub q2: f64,
}

impl Amplitudes {
    /// `[p1, q1, p2, q2]`, comparable with a slow-flow state.
    pub fn x(&self) -> [f64; 4] {
        [self.p1, self.q1, self.p2, self.q2]
    }
    /// Amplitude of mode 1, `sqrt(p1^2 + q1^2)`.
    pub fn a1(&self) -> f64 {
        self.p1.hypot(self.q1)
    }
    /// Amplitude of mode 2, `sqrt(p2^2 + q2^2)`.
    pub fn a2(&self) -> f64 {
        self.p2.hypot(self.q2)
    }
}

/// Fourier coefficients `(p, q)` of `z(t) ~ p cos(w t) + q sin(w t)` from samples taken
/// uniformly over a whole number of periods of the signal (the rectangle rule, which is
/// exact for the harmonics of that period below half the sample count).
pub fn fourier(t: &[f64], z: &[f64], w: f64) -> (f64, f64) {
    let n = t.len().min(z.len());
    if n == 0 {
        return (0.0, 0.0);
    }
    let (mut p, mut q) = (0.0, 0.0);
    for (ti, zi) in t.iter().zip(z) {
        let (s, c) = (w * ti).sin_cos();
        p += zi * c;
        q += zi * s;
    }
    (2.0 * p / n as f64, 2.0 * q / n as f64)
}

/// Harmonic amplitudes of a sampled response of `case` with parameters `p`: `states` are
/// `[z1, z1', z2, z2']` at the uniform sample times `t`, which must span whole forcing
/// periods (end point excluded). Mode `i` is projected at its response frequency
/// ([`Case::response_frequencies`]).
pub fn amplitudes(case: Case, p: &[f64], t: &[f64], states: &[[f64; 4]]) -> Amplitudes {
    let (w1, w2) = case.response_frequencies(p);
    let z1: Vec<f64> = states.iter().map(|y| y[0]).collect();
    let z2: Vec<f64> = states.iter().map(|y| y[2]).collect();
    let (p1, q1) = fourier(t, &z1, w1);
    let (p2, q2) = fourier(t, &z2, w2);
    Amplitudes { p1, q1, p2, q2 }
}

/// The state `[z1, z1', z2, z2']` at time `tau` of the first-order response that
/// corresponds to the slow-flow state `x = [p1, q1, p2, q2]`: the free parts
/// `p_i cos(w_i tau) + q_i sin(w_i tau)` plus, in the superharmonic case, the forced
/// order-one parts `F sin(W tau)/(1 - W^2)` and `F sin(W tau - phi)/(w2^2 - W^2)`.
pub fn initial_state(case: Case, p: &[f64], x: &[f64; 4], tau: f64) -> [f64; 4] {
    let (w1, w2) = case.response_frequencies(p);
    let (s1, c1) = (w1 * tau).sin_cos();
    let (s2, c2) = (w2 * tau).sin_cos();
    let mut y = [
        x[0] * c1 + x[1] * s1,
        w1 * (-x[0] * s1 + x[1] * c1),
        x[2] * c2 + x[3] * s2,
        w2 * (-x[2] * s2 + x[3] * c2),
    ];
    if case == Case::OneToThreeSuperharmonic {
        if let Ok(eom) = EquationsOfMotion::new(case, p) {
            let w = eom.coefficients.omega;
            let force = eom.coefficients.force;
            let phi = p[case.detunings() + 13];
            let l1 = force / (1.0 - w * w);
            let l2 = force / (eom.coefficients.w2sq - w * w);
            y[0] += l1 * (w * tau).sin();
            y[1] += l1 * w * (w * tau).cos();
            y[2] += l2 * (w * tau - phi).sin();
            y[3] += l2 * w * (w * tau - phi).cos();
        }
    }
    y
}

/// Lengths and resolution of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationOptions {
    /// Total length in forcing periods (default 200).
    pub periods: usize,
    /// Number of final periods the amplitudes are averaged over (default 10); the same
    /// number of periods before them gives the drift estimate when `periods` allows.
    pub average_periods: usize,
    /// Number of final periods whose time series is kept in [`Simulation::t`] (default 10).
    pub record_periods: usize,
    /// Samples per forcing period for averaging and recording (default 64).
    pub samples_per_period: usize,
    /// Integrator tolerances.
    pub ode: OdeOptions,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            periods: 200,
            average_periods: 10,
            record_periods: 10,
            samples_per_period: 64,
            ode: OdeOptions::default(),
        }
    }
}

impl SimulationOptions {
    fn check(&self) -> Result<(), SimulateError> {
        let bad = |m: &str| Err(SimulateError::Options(m.to_owned()));
        if self.periods == 0 {
            return bad("the number of periods must be at least 1");
        }
        if self.average_periods == 0 || self.average_periods > self.periods {
            return bad("the averaging window must be between 1 period and the run length");
        }
        if self.record_periods > self.periods {
            return bad("cannot record more periods than are simulated");
        }
        if self.samples_per_period < 32 {
            return bad("at least 32 samples per period are needed to resolve the 9th harmonic");
        }
        if !(self.ode.rtol > 0.0 && self.ode.atol > 0.0) {
            return bad("the integrator tolerances must be positive");
        }
        Ok(())
    }
}

/// The result of [`simulate()`].
#[derive(Clone, Debug)]
pub struct Simulation {
    /// Forcing frequency `W`.
    pub forcing_frequency: f64,
    /// Response frequencies of modes 1 and 2.
    pub response_frequencies: [f64; 2],
    /// Forcing period `2 pi / |W|`.
    pub period: f64,
    /// Recorded sample times (the last `record_periods` periods).
    pub t: Vec<f64>,
    /// Recorded states `[z1, z1', z2, z2']`.
    pub y: Vec<[f64; 4]>,
    /// Amplitudes over the last `average_periods` periods.
    pub amplitudes: Amplitudes,
    /// Euclidean change of `[p1, q1, p2, q2]` between the last window and the one before,
    /// when the run is long enough to have both (a steady state has a small drift).
    pub drift: Option<f64>,
    /// Final time.
    pub final_time: f64,
    /// Final state.
    pub final_state: [f64; 4],
    /// Integrator work.
    pub stats: OdeStats,
}

/// Integrates the equations of motion of `case` ([`EquationsOfMotion`]) with parameters
/// `p` from the state `y0` at `tau = 0` over `options.periods` forcing periods and extracts
/// the harmonic amplitudes over the final periods.
pub fn simulate(
    case: Case,
    p: &[f64],
    y0: [f64; 4],
    options: &SimulationOptions,
) -> Result<Simulation, SimulateError> {
    options.check()?;
    if !y0.iter().all(|v| v.is_finite()) {
        return Err(SimulateError::Options(
            "the initial state is not finite".into(),
        ));
    }
    let eom = EquationsOfMotion::new(case, p)?;
    let period = eom.period();
    let n = options.samples_per_period;
    let dt = period / n as f64;
    let window = options.average_periods;
    let sampled = options
        .periods
        .min(2 * window)
        .max(window)
        .max(options.record_periods);
    let first_sampled = options.periods - sampled;
    let mut solver = DormandPrince::new(options.ode);
    let mut rhs = |t: f64, y: &[f64; 4], dy: &mut [f64; 4]| eom.rhs(t, y, dy);
    let mut t = 0.0;
    let mut y = y0;
    solver.advance(&mut rhs, &mut t, &mut y, first_sampled as f64 * period)?;
    let total = sampled * n;
    let mut ts = Vec::with_capacity(total);
    let mut ys = Vec::with_capacity(total);
    for k in 0..total {
        let tk = (first_sampled * n + k) as f64 * dt;
        solver.advance(&mut rhs, &mut t, &mut y, tk)?;
        ts.push(tk);
        ys.push(y);
    }
    solver.advance(&mut rhs, &mut t, &mut y, options.periods as f64 * period)?;
    let last = total - window * n;
    let amps = amplitudes(case, p, &ts[last..], &ys[last..]);
    let drift = if last >= window * n {
        let prev = amplitudes(
            case,
            p,
            &ts[last - window * n..last],
            &ys[last - window * n..last],
        );
        let (a, b) = (amps.x(), prev.x());
        Some(
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt(),
        )
    } else {
        None
    };
    let keep = options.record_periods * n;
    let (rt, ry) = (ts.split_off(total - keep), ys.split_off(total - keep));
    let (w1, w2) = case.response_frequencies(p);
    Ok(Simulation {
        forcing_frequency: eom.coefficients.omega,
        response_frequencies: [w1, w2],
        period,
        t: rt,
        y: ry,
        amplitudes: amps,
        drift,
        final_time: t,
        final_state: y,
        stats: solver.stats(),
    })
}

/// Settings of a slow frequency sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// Number of parameter values from `min` to `max` (each direction; default 41).
    pub steps: usize,
    /// Simulation at each value; `periods` are integrated per step starting from the
    /// previous step's end state (default: 200 periods, amplitudes over the last 10).
    pub simulation: SimulationOptions,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            steps: 41,
            simulation: SimulationOptions {
                record_periods: 0,
                ..SimulationOptions::default()
            },
        }
    }
}

/// One step of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepStep {
    /// `true` on the way up (min to max), `false` on the way down.
    pub up: bool,
    /// Value of the swept parameter.
    pub value: f64,
    /// Amplitudes reached at the end of the step.
    pub amplitudes: Amplitudes,
    /// Drift between the last two averaging windows, if measured.
    pub drift: Option<f64>,
}

/// A slow sweep of parameter `index` of `p` from `min` to `max` and back, each step
/// integrating whole forcing periods from the previous end state (so the forcing phase is
/// continuous), starting from `y0`. Where the slow flow has coexisting stable equilibria the
/// two directions end on different branches, and the jumps show where the limit points are.
pub fn sweep(
    case: Case,
    p: &[f64],
    index: usize,
    min: f64,
    max: f64,
    y0: [f64; 4],
    options: &SweepOptions,
) -> Result<Vec<SweepStep>, SimulateError> {
    sweep_with_progress(case, p, index, min, max, y0, options, |_, _, _| {})
}

/// [`sweep()`] that calls `progress(done, total, step)` after each step (for a progress
/// display).
#[allow(clippy::too_many_arguments)]
pub fn sweep_with_progress(
    case: Case,
    p: &[f64],
    index: usize,
    min: f64,
    max: f64,
    y0: [f64; 4],
    options: &SweepOptions,
    mut progress: impl FnMut(usize, usize, &SweepStep),
) -> Result<Vec<SweepStep>, SimulateError> {
    if index >= case.n_parameters() {
        return Err(SimulateError::Options(format!(
            "parameter index {index} out of range"
        )));
    }
    if !(min.is_finite() && max.is_finite()) || min >= max {
        return Err(SimulateError::Options(format!(
            "the sweep range must be finite with min < max (got {min} .. {max})"
        )));
    }
    if options.steps < 2 {
        return Err(SimulateError::Options(
            "a sweep needs at least 2 steps".into(),
        ));
    }
    let mut values: Vec<(bool, f64)> = (0..options.steps)
        .map(|k| {
            (
                true,
                min + (max - min) * k as f64 / (options.steps - 1) as f64,
            )
        })
        .collect();
    values.extend((0..options.steps).map(|k| {
        (
            false,
            max - (max - min) * k as f64 / (options.steps - 1) as f64,
        )
    }));
    let mut q = p.to_vec();
    let mut y = y0;
    let mut out = Vec::with_capacity(values.len());
    let total = values.len();
    for (up, value) in values {
        q[index] = value;
        let sim = simulate(case, &q, y, &options.simulation)?;
        y = sim.final_state;
        let step = SweepStep {
            up,
            value,
            amplitudes: sim.amplitudes,
            drift: sim.drift,
        };
        out.push(step);
        progress(out.len(), total, &step);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Coefficients, HalfCar};
    use continuation::Problem;

    fn defaults(case: Case) -> Vec<f64> {
        Problem::info(&HalfCar::new(case)).default_parameters()
    }

    #[test]
    fn fourier_projection_separates_harmonics() {
        let w = 0.8;
        let n = 64 * 3;
        let period = TAU / w;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 3.0 * period / n as f64).collect();
        let z: Vec<f64> = t
            .iter()
            .map(|&t| 0.3 * (w * t).cos() - 0.7 * (w * t).sin() + 0.5 * (3.0 * w * t).sin() + 0.1)
            .collect();
        let (p, q) = fourier(&t, &z, w);
        assert!(
            (p - 0.3).abs() < 1e-13 && (q + 0.7).abs() < 1e-13,
            "{p} {q}"
        );
        let (p3, q3) = fourier(&t, &z, 3.0 * w);
        assert!(p3.abs() < 1e-13 && (q3 - 0.5).abs() < 1e-13, "{p3} {q3}");
    }

    #[test]
    fn equations_of_motion_scale_the_coefficients_by_eps() {
        let case = Case::OneToOne;
        let mut p = defaults(case);
        p[0] = -10.0;
        p[case.eps_index()] = 0.01;
        let eom = EquationsOfMotion::new(case, &p).unwrap();
        let c = Coefficients::<f64>::from_physical(&p[1..15]);
        let y = [0.1, -0.2, 0.05, 0.3];
        let tau = 1.7;
        let mut dy = [0.0; 4];
        eom.rhs(tau, &y, &mut dy);
        let b = c.b.map(|v| v * 0.01);
        let w = 1.0 - 0.1;
        let want1 = -y[0]
            - (b[1] * y[0].powi(3)
                + b[2] * y[1]
                + b[3] * y[1].powi(3)
                + b[4] * y[2]
                + b[5] * y[2].powi(3)
                + b[6] * y[3]
                + b[7] * y[3].powi(3))
            + 0.01 * c.force * (w * tau).sin();
        assert!((dy[1] - want1).abs() < 1e-15, "{} {want1}", dy[1]);
        assert_eq!(dy[0], y[1]);
        assert!((eom.forcing_frequency() - w).abs() < 1e-15);
        assert_eq!(eom.rear_frequency_squared(), 1.0);
        // 1:3 cases impose w2 = 3 +- eps sigma2.
        let mut p3 = defaults(Case::OneToThreePrimary);
        p3[1] = 2.0;
        p3[Case::OneToThreePrimary.eps_index()] = 0.01;
        let e3 = EquationsOfMotion::new(Case::OneToThreePrimary, &p3).unwrap();
        assert!((e3.rear_frequency_squared() - 3.02f64.powi(2)).abs() < 1e-12);
        let e3s = EquationsOfMotion::new(Case::OneToThreeSuperharmonic, &p3).unwrap();
        assert!((e3s.rear_frequency_squared() - 2.98f64.powi(2)).abs() < 1e-12);
    }

    #[test]
    fn linear_steady_state_matches_the_exact_response() {
        // No cubic terms and no coupling (I = M a b): z1'' + eps B2 z1' + z1 = eps F sin(W t),
        // whose steady state is Im(H e^{iWt}) with H = eps F / (1 - W^2 + i eps B2 W).
        let case = Case::OneToOne;
        let mut p = defaults(case);
        let o = 1;
        p[0] = -20.0;
        p[o + 1] = p[o] * p[o + 2] * p[o + 3];
        for k in [6, 7, 10, 11] {
            p[o + k] = 0.0;
        }
        p[o + 12] = 1.0;
        let eps = 0.01;
        p[case.eps_index()] = eps;
        let c = Coefficients::<f64>::from_physical(&p[o..o + 14]);
        let w = 1.0 + eps * p[0];
        let (re, im) = (1.0 - w * w, eps * c.b[2] * w);
        let den = re * re + im * im;
        let (h_re, h_im) = (eps * re / den, -eps * im / den);
        let options = SimulationOptions {
            periods: 150,
            average_periods: 4,
            record_periods: 2,
            ..SimulationOptions::default()
        };
        let sim = simulate(case, &p, [0.0; 4], &options).unwrap();
        let a = sim.amplitudes;
        let scale = h_re.hypot(h_im);
        assert!((a.p1 - h_im).abs() < 1e-6 * scale, "{} vs {h_im}", a.p1);
        assert!((a.q1 - h_re).abs() < 1e-6 * scale, "{} vs {h_re}", a.q1);
        assert!(sim.drift.unwrap() < 1e-6 * scale);
        assert_eq!(sim.t.len(), 2 * 64);
        assert!((sim.final_time - 150.0 * sim.period).abs() < 1e-9);
    }

    #[test]
    fn initial_state_velocity_is_the_derivative() {
        for case in Case::ALL {
            let mut p = defaults(case);
            p[case.eps_index()] = 0.01;
            let x = [0.2, -0.1, 0.01, 0.03];
            let (t, h) = (0.9, 1e-6);
            let y = initial_state(case, &p, &x, t);
            let (yp, ym) = (
                initial_state(case, &p, &x, t + h),
                initial_state(case, &p, &x, t - h),
            );
            for k in [0, 2] {
                let d = (yp[k] - ym[k]) / (2.0 * h);
                assert!(
                    (d - y[k + 1]).abs() < 1e-6,
                    "{case:?} {k}: {d} vs {}",
                    y[k + 1]
                );
            }
        }
    }

    #[test]
    fn bad_options_and_parameters_are_errors() {
        let case = Case::OneToThreePrimary;
        let p = defaults(case);
        let bad = |o: SimulationOptions| simulate(case, &p, [0.0; 4], &o).unwrap_err();
        let d = SimulationOptions::default();
        assert!(matches!(
            bad(SimulationOptions { periods: 0, ..d }),
            SimulateError::Options(_)
        ));
        assert!(matches!(
            bad(SimulationOptions {
                average_periods: 500,
                ..d
            }),
            SimulateError::Options(_)
        ));
        let mut q = p.clone();
        q[2] = -1.0; // M
        let e = simulate(case, &q, [0.0; 4], &d).unwrap_err();
        assert!(e.to_string().contains("parameter M = -1"), "{e}");
        let e = simulate(case, &p, [f64::NAN, 0.0, 0.0, 0.0], &d).unwrap_err();
        assert!(e.to_string().contains("not finite"));
        let s = SweepOptions::default();
        assert!(sweep(case, &p, 0, 1.0, 0.0, [0.0; 4], &s).is_err());
        assert!(sweep(case, &p, 99, 0.0, 1.0, [0.0; 4], &s).is_err());
    }

    #[test]
    fn blow_up_is_reported() {
        // At eps = 1 with a big kick the negative cubic damping runs away.
        let case = Case::OneToOne;
        let p = defaults(case);
        let e = simulate(
            case,
            &p,
            [0.0, 5.0, 0.0, 0.0],
            &SimulationOptions::default(),
        );
        assert!(matches!(e, Err(SimulateError::Ode(_))), "{e:?}");
    }
}
