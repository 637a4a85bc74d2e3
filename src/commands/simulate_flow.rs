//! `bifurcar simulate --slow-flow`: direct time integration of a problem's own equations
//! `x' = f(x, p)` (for the half cars: the slow flow, not the equations of motion), with the
//! range of every variable and the period of the final oscillation. Starting on a computed
//! limit cycle, the run must stay on it with the cycle's period: an independent check of
//! the collocation.

use anyhow::{bail, Result};
use continuation::DynProblem;
use halfcar::ode::{DormandPrince, OdeOptions, OdeStats};
use serde_json::{json, Map, Value};

use crate::assign::{parameters, start_state};
use crate::numbers::shown;
use crate::simulation::{ode_options, parameter_object, write_json, Args};

/// The recorded part of a run.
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

/// Integrates `x' = f(x, p)` from `x0` over `[0, time]` and samples the last `record`
/// time units at `samples` equal intervals.
pub fn integrate_flow(
    problem: &dyn DynProblem,
    p: &[f64],
    x0: &[f64],
    time: f64,
    record: f64,
    samples: usize,
    options: OdeOptions,
) -> Result<FlowRecord> {
    macro_rules! dispatch {
        ($($n:literal),*) => {
            match x0.len() {
                $($n => run_fixed::<$n>(problem, p, x0, time, record, samples, options),)*
                n => bail!("--slow-flow integrates systems of 1 to 16 variables, not {n}"),
            }
        };
    }
    dispatch!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16)
}

fn run_fixed<const N: usize>(
    problem: &dyn DynProblem,
    p: &[f64],
    x0: &[f64],
    time: f64,
    record: f64,
    samples: usize,
    options: OdeOptions,
) -> Result<FlowRecord> {
    let mut rhs = |_t: f64, x: &[f64; N], dx: &mut [f64; N]| problem.rhs_f64(x, p, dx);
    let mut solver = DormandPrince::<N>::new(options);
    let mut t = 0.0;
    let mut x = [0.0; N];
    x.copy_from_slice(x0);
    let t_record = time - record;
    solver
        .advance(&mut rhs, &mut t, &mut x, t_record)
        .map_err(|e| anyhow::anyhow!("integration before the recording window: {e}"))?;
    let mut out = FlowRecord {
        t: Vec::with_capacity(samples + 1),
        x: Vec::with_capacity(samples + 1),
        dx: Vec::with_capacity(samples + 1),
        stats: OdeStats::default(),
    };
    for k in 0..=samples {
        let target = t_record + record * k as f64 / samples as f64;
        solver
            .advance(&mut rhs, &mut t, &mut x, target)
            .map_err(|e| anyhow::anyhow!("integration in the recording window: {e}"))?;
        let mut dx = [0.0; N];
        problem.rhs_f64(&x, p, &mut dx);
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

/// Runs `simulate --slow-flow`: writes the JSON and prints ranges and period to stderr.
pub fn run(args: &Args) -> Result<()> {
    let problem = crate::registry::resolve(&args.problem)?;
    let info = problem.info();
    let p = parameters(info, &args.sets)?;
    problem.validate(&p).map_err(anyhow::Error::msg)?;
    let x0 = start_state(info, &args.starts)?;
    let time = args.time;
    if !(time.is_finite() && time > 0.0) {
        bail!("--time {} must be a positive number", shown(time));
    }
    let record = args.record_time.unwrap_or(time / 4.0);
    if !(record.is_finite() && record > 0.0 && record <= time) {
        bail!(
            "--record-time {} must be positive and at most --time {}",
            shown(record),
            shown(time)
        );
    }
    if args.samples < 2 {
        bail!("--samples {} must be at least 2", args.samples);
    }
    let options = ode_options(args.rtol, args.atol)?;
    let rec = integrate_flow(
        problem.as_ref(),
        &p,
        &x0,
        time,
        record,
        args.samples,
        options,
    )?;
    let crossings = upward_crossings(&rec, 0);
    let period = period_estimate(&crossings);
    let mut ranges = Map::new();
    let mut series = Map::new();
    series.insert("t".into(), json!(rec.t));
    let mut text = format!("{}: t = {time}", info.name);
    for (i, name) in info.variables.iter().enumerate() {
        let values: Vec<f64> = rec.x.iter().map(|x| x[i]).collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ranges.insert(name.clone(), json!({"min": lo, "max": hi}));
        text.push_str(&format!(", {name} in [{lo:.6}, {hi:.6}]"));
        series.insert(name.clone(), json!(values));
    }
    match period {
        Some((t, spread)) => text.push_str(&format!(
            ", period {t:.8} (from {} crossings of {}, spread {spread:.1e})",
            crossings.len(),
            info.variables[0]
        )),
        None => text.push_str(", no oscillation in the recording window"),
    }
    eprintln!("{text}");
    let start: Map<String, Value> = info
        .variables
        .iter()
        .zip(&x0)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let value = json!({
        "schema": "bifurcar.flow/1",
        "problem": info.name,
        "parameters": parameter_object(problem.as_ref(), &p),
        "equations": "the problem's own right-hand side x' = f(x, p)",
        "variables": info.variables,
        "initial_state": start,
        "time": time,
        "record_time": record,
        "ranges": ranges,
        "period": period.map(|(t, _)| t),
        "period_spread": period.map(|(_, s)| s),
        "crossings": crossings,
        "final_state": rec.x.last(),
        "time_series": series,
        "integrator": {
            "method": "Dormand-Prince 5(4)",
            "rtol": options.rtol,
            "atol": options.atol,
            "accepted_steps": rec.stats.accepted,
            "rejected_steps": rec.stats.rejected,
            "evaluations": rec.stats.evaluations,
        },
    });
    write_json(args.out.as_deref(), &value)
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
}
