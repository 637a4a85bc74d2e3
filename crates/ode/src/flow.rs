//! The recording of a flow `x' = f(t, x)` (autonomous or forced): integrate over `[0, time]`, sample the
//! last `record` time units, and measure the period of the final oscillation from the upward
//! crossings of a variable's mean (each located on the cubic Hermite interpolant between two
//! samples).

use std::fmt;

use crate::{DormandPrince, OdeError, OdeOptions, OdeStats};

/// Largest number of variables [`integrate_flow`] handles (the state lives on the stack).
pub const MAX_VARIABLES: usize = 16;

/// The recorded part of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowRecord {
    /// Sample times.
    pub t: Vec<f64>,
    /// State at each sample.
    pub x: Vec<Vec<f64>>,
    /// `f(x)` at each sample (for the Hermite interpolation of crossings).
    pub dx: Vec<Vec<f64>>,
    /// Integrator work.
    pub stats: OdeStats,
}

/// Why a flow could not be recorded.
#[derive(Clone, Debug, PartialEq)]
pub enum FlowError {
    /// The system has no variables or more than [`MAX_VARIABLES`].
    Dimension(usize),
    /// The integration failed before the recording window.
    BeforeWindow(OdeError),
    /// The integration failed inside the recording window.
    InWindow(OdeError),
}

impl fmt::Display for FlowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FlowError::Dimension(n) => write!(
                f,
                "the flow integrator handles systems of 1 to {MAX_VARIABLES} variables, not {n}"
            ),
            FlowError::BeforeWindow(e) => write!(f, "integration before the recording window: {e}"),
            FlowError::InWindow(e) => write!(f, "integration in the recording window: {e}"),
        }
    }
}

impl std::error::Error for FlowError {}

/// Integrates `x' = rhs(t, x)` from `x0` at `t = 0` over `[0, time]` and samples the last `record` time
/// units at `samples` equal intervals (`samples + 1` samples, both ends included).
pub fn integrate_flow<F>(
    rhs: F,
    x0: &[f64],
    time: f64,
    record: f64,
    samples: usize,
    options: OdeOptions,
) -> Result<FlowRecord, FlowError>
where
    F: Fn(f64, &[f64], &mut [f64]),
{
    macro_rules! dispatch {
        ($($n:literal),*) => {
            match x0.len() {
                $($n => run_fixed::<$n, F>(rhs, x0, time, record, samples, options),)*
                n => Err(FlowError::Dimension(n)),
            }
        };
    }
    dispatch!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16)
}

fn run_fixed<const N: usize, F>(
    rhs: F,
    x0: &[f64],
    time: f64,
    record: f64,
    samples: usize,
    options: OdeOptions,
) -> Result<FlowRecord, FlowError>
where
    F: Fn(f64, &[f64], &mut [f64]),
{
    let mut f = |t: f64, x: &[f64; N], dx: &mut [f64; N]| rhs(t, x, dx);
    let mut solver = DormandPrince::<N>::new(options);
    let mut t = 0.0;
    let mut x = [0.0; N];
    x.copy_from_slice(x0);
    let t_record = time - record;
    solver
        .advance(&mut f, &mut t, &mut x, t_record)
        .map_err(FlowError::BeforeWindow)?;
    let mut out = FlowRecord {
        t: Vec::with_capacity(samples + 1),
        x: Vec::with_capacity(samples + 1),
        dx: Vec::with_capacity(samples + 1),
        stats: OdeStats::default(),
    };
    for k in 0..=samples {
        let target = t_record + record * k as f64 / samples as f64;
        solver
            .advance(&mut f, &mut t, &mut x, target)
            .map_err(FlowError::InWindow)?;
        let mut dx = [0.0; N];
        rhs(t, &x, &mut dx);
        out.t.push(t);
        out.x.push(x.to_vec());
        out.dx.push(dx.to_vec());
    }
    out.stats = solver.stats();
    Ok(out)
}

/// Times at which variable `var` crosses its mean over the record upwards, each located
/// by the root of the cubic Hermite interpolant between two samples. Empty when the
/// variable is constant to rounding (an equilibrium has no crossings).
pub fn upward_crossings(record: &FlowRecord, var: usize) -> Vec<f64> {
    let values = record.x.iter().map(|x| x[var]);
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.clone().fold(f64::NEG_INFINITY, f64::max);
    if hi - lo <= 1e-9 * (1.0 + hi.abs().max(lo.abs())) {
        return Vec::new();
    }
    let level = values.sum::<f64>() / record.x.len() as f64;
    let mut times = Vec::new();
    for k in 1..record.t.len() {
        let (y0, y1) = (record.x[k - 1][var] - level, record.x[k][var] - level);
        if !(y0 < 0.0 && y1 >= 0.0) {
            continue;
        }
        let (t0, h) = (record.t[k - 1], record.t[k] - record.t[k - 1]);
        let (d0, d1) = (record.dx[k - 1][var] * h, record.dx[k][var] * h);
        let hermite = |s: f64| {
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * y0
                + (s3 - 2.0 * s2 + s) * d0
                + (-2.0 * s3 + 3.0 * s2) * y1
                + (s3 - s2) * d1
        };
        let (mut a, mut b) = (0.0, 1.0);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if hermite(m) < 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        times.push(t0 + h * 0.5 * (a + b));
    }
    times
}

/// The mean spacing of successive crossings (the period), with the largest deviation of
/// a single spacing from it; `None` with fewer than two crossings.
pub fn period_estimate(crossings: &[f64]) -> Option<(f64, f64)> {
    if crossings.len() < 2 {
        return None;
    }
    let count = (crossings.len() - 1) as f64;
    let period = (crossings[crossings.len() - 1] - crossings[0]) / count;
    let spread = crossings
        .windows(2)
        .map(|w| ((w[1] - w[0]) - period).abs())
        .fold(0.0, f64::max);
    Some((period, spread))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The harmonic oscillator x'' = -w^2 x has period 2 pi / w and amplitude |x0|.
    #[test]
    fn crossings_give_the_period_of_a_harmonic_oscillator() {
        let w = 1.7;
        let t: Vec<f64> = (0..=400).map(|k| k as f64 * 0.05).collect();
        let record = FlowRecord {
            x: t.iter()
                .map(|t| vec![(w * t).cos(), -w * (w * t).sin()])
                .collect(),
            dx: t
                .iter()
                .map(|t| vec![-w * (w * t).sin(), -w * w * (w * t).cos()])
                .collect(),
            t,
            stats: OdeStats::default(),
        };
        let (period, spread) = period_estimate(&upward_crossings(&record, 0)).unwrap();
        // The level is the sample mean, not exactly 0, which shifts all crossings alike.
        assert!(
            (period - std::f64::consts::TAU / w).abs() < 1e-6,
            "{period}"
        );
        assert!(spread < 1e-4, "{spread}");
    }

    #[test]
    fn no_crossings_no_period() {
        assert!(period_estimate(&[1.0]).is_none());
    }

    /// Integrating the oscillator itself records its period and amplitude.
    #[test]
    fn an_integrated_oscillator_has_its_period_and_amplitude() {
        let w = 2.0;
        let rhs = |_t: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -w * w * x[0];
        };
        let record =
            integrate_flow(rhs, &[1.5, 0.0], 30.0, 10.0, 2000, OdeOptions::default()).unwrap();
        assert_eq!(record.t.len(), 2001);
        assert!((record.t[0] - 20.0).abs() < 1e-12 && (record.t[2000] - 30.0).abs() < 1e-12);
        let (period, _) = period_estimate(&upward_crossings(&record, 0)).unwrap();
        assert!((period - std::f64::consts::PI).abs() < 1e-6, "{period}");
        let hi = record
            .x
            .iter()
            .map(|x| x[0])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((hi - 1.5).abs() < 1e-4, "{hi}");
    }

    #[test]
    fn an_unsupported_dimension_is_named() {
        let e = integrate_flow(|_, _, _| {}, &[0.0; 17], 1.0, 1.0, 2, OdeOptions::default())
            .unwrap_err();
        assert_eq!(e, FlowError::Dimension(17));
        assert!(e.to_string().contains("not 17"), "{e}");
    }
}
