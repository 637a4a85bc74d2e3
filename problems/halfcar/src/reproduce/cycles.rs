//! The periodic orbits of the slow flows: from every Hopf point on a traced curve, the family
//! of limit cycles (orthogonal collocation, [`continuation::continue_cycles`]), with an
//! independent check by direct time integration of the slow flow from a computed stable
//! cycle, and where the flow goes just past the end of the family.
//!
//! An equilibrium of a slow flow is a periodic vehicle response; a limit cycle of the slow
//! flow is an amplitude-modulated (quasi-periodic) response whose envelope repeats with the
//! cycle's period.

use std::time::Instant;

use continuation::cycles::{CycleSettings, HopfPoint};
use continuation::{continue_cycles, Branch, DynProblem, Point, Settings, SpecialKind};
use ode::flow::{integrate_flow, period_estimate, upward_crossings, FlowRecord};
use ode::OdeOptions;

use super::search::{cycle_file, problem_of, Curve};
use super::thesis::RunSpec;
use super::ReproduceError;

/// Mesh intervals of the half-car cycles: the near-homoclinic end of the family needs more
/// than AUTO's default 20 (with 20, spurious folds of 1e-6 in the parameter appear).
pub const NTST: usize = 60;
/// The family is followed until its period reaches this (it ends in a homoclinic orbit,
/// where the period grows without bound).
pub const MAX_PERIOD: f64 = 30.0;
/// Periods integrated before the recorded window of the time-integration check.
pub const CHECK_PERIODS: f64 = 40.0;
/// Periods in the recorded window of the check.
pub const CHECK_RECORD: f64 = 10.0;
/// Samples per period in the recorded window.
const CHECK_SAMPLES: usize = 400;
/// Relative tolerance of the time-integration check.
pub const CHECK_RTOL: f64 = 1e-11;
/// Slow time over which the flow is integrated past the end of the family.
pub const BEYOND_TIME: f64 = 3000.0;

/// A cycle family traced from one Hopf point.
#[derive(Clone, Debug)]
pub struct CycleFamily {
    /// Number (from 1) of the equilibrium curve the Hopf point lies on.
    pub curve: usize,
    /// Label of the Hopf point on that curve (`H1`, ...).
    pub hopf: String,
    /// The cycle branch.
    pub branch: Branch,
    /// File name of the branch.
    pub file: String,
    /// Wall-clock time of the continuation.
    pub seconds: f64,
    /// The time-integration check of one stable cycle, when the family has one.
    pub check: Option<FlowCheck>,
    /// Where the flow goes just past the end of the family.
    pub beyond: Option<Beyond>,
}

/// A Hopf point from which no cycle family could be started.
#[derive(Clone, Debug)]
pub struct CycleFailure {
    /// Number (from 1) of the equilibrium curve.
    pub curve: usize,
    /// Label of the Hopf point.
    pub hopf: String,
    /// Why.
    pub error: String,
}

/// The attractor reached by integrating the slow flow from the last cycle's orbit at a
/// parameter value past the end of the family.
#[derive(Clone, Debug)]
pub struct Beyond {
    /// The parameter value (half the family's parameter range past its end).
    pub parameter: f64,
    /// Length of the integration.
    pub time: f64,
    /// Front amplitude at the end.
    pub a1: f64,
    /// Rear amplitude at the end.
    pub a2: f64,
    /// Whether the final window still oscillates (a period was measured).
    pub oscillating: bool,
    /// The equilibrium curve (number from 1) nearest the final state at that parameter,
    /// with the distance in (p1, q1, p2, q2).
    pub nearest: Option<(usize, f64)>,
}

/// A computed cycle compared with a direct integration of the slow flow started on it.
#[derive(Clone, Debug)]
pub struct FlowCheck {
    /// Index of the checked point on the cycle branch.
    pub index: usize,
    /// Its parameter value.
    pub parameter: f64,
    /// The collocation period.
    pub period: f64,
    /// The period measured from upward crossings of the first variable in the recording
    /// window.
    pub measured_period: f64,
    /// Largest deviation of one crossing interval from the measured period.
    pub spread: f64,
    /// Largest difference between the integrated and the collocation maxima and minima of
    /// the state variables over the window.
    pub range_error: f64,
    /// Number of periods integrated in all.
    pub periods: f64,
}

/// Whether the engine judged a cycle's multipliers accurate (the trivial one within
/// [`continuation::cycles::MULTIPLIER_TRUST`] of 1).
pub fn trusted(point: &Point) -> bool {
    point.multipliers_trusted == Some(true)
}

/// The cycle families from every Hopf point of `curves` (the curves of run `spec`), and the
/// Hopf points from which no family could start.
pub fn trace_families(
    spec: &RunSpec,
    curves: &[Curve],
) -> Result<(Vec<CycleFamily>, Vec<CycleFailure>), ReproduceError> {
    let (problem, base, free) = problem_of(spec)?;
    let mut families = Vec::new();
    let mut failures = Vec::new();
    for (k, curve) in curves.iter().enumerate() {
        let branch = &curve.branch;
        let mut params = base.clone();
        for sp in &branch.special_points {
            let (SpecialKind::H, Some(frequency)) = (sp.kind, sp.frequency) else {
                continue;
            };
            params[free] = sp.parameter;
            let hopf = HopfPoint {
                x: sp.x.clone(),
                parameter: sp.parameter,
                frequency,
            };
            let settings = Settings {
                param_min: spec.min,
                param_max: spec.max,
                ..Settings::default()
            };
            let cycle = CycleSettings {
                ntst: NTST,
                max_period: MAX_PERIOD,
                profile_every: 4,
                ..CycleSettings::default()
            };
            let started = Instant::now();
            match continue_cycles(&problem, &params, free, &hopf, &settings, &cycle) {
                Ok(cycles) => {
                    let seconds = started.elapsed().as_secs_f64();
                    let check = check_by_integration(&problem, &params, free, &cycles);
                    let beyond = past_the_end(&problem, &params, free, &cycles, curves);
                    families.push(CycleFamily {
                        curve: k + 1,
                        hopf: sp.label.clone(),
                        file: cycle_file(spec, k, &sp.label),
                        branch: cycles,
                        seconds,
                        check,
                        beyond,
                    });
                }
                Err(e) => failures.push(CycleFailure {
                    curve: k + 1,
                    hopf: sp.label.clone(),
                    error: e.to_string(),
                }),
            }
        }
    }
    Ok((families, failures))
}

/// Integrates the slow flow at parameters `p` from `x0`.
fn flow(
    problem: &dyn DynProblem,
    p: &[f64],
    x0: &[f64],
    time: f64,
    record: f64,
    samples: usize,
    options: OdeOptions,
) -> Option<FlowRecord> {
    integrate_flow(
        |_t, x, dx| problem.rhs_f64(x, p, dx),
        x0,
        time,
        record,
        samples,
        options,
    )
    .ok()
}

/// Integrates the slow flow from the stored profile of the stable, accurately computed
/// cycle with the longest period and compares period and ranges.
fn check_by_integration(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    cycles: &Branch,
) -> Option<FlowCheck> {
    let (index, point) = cycles
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.stable && trusted(p) && p.profile.is_some() && p.period.is_some())
        .max_by(|a, b| a.1.period.partial_cmp(&b.1.period).unwrap())?;
    let period = point.period?;
    let start = &point.profile.as_ref()?.x[0];
    let mut p = params.to_vec();
    p[free] = point.parameter;
    let options = OdeOptions {
        rtol: CHECK_RTOL,
        atol: 1e-14,
        ..Default::default()
    };
    let total = (CHECK_PERIODS + CHECK_RECORD) * period;
    let record = flow(
        problem,
        &p,
        start,
        total,
        CHECK_RECORD * period,
        CHECK_SAMPLES * CHECK_RECORD as usize,
        options,
    )?;
    let (measured_period, spread) = period_estimate(&upward_crossings(&record, 0))?;
    let mut range_error: f64 = 0.0;
    for (i, name) in cycles.variables.iter().enumerate() {
        let values = record.x.iter().map(|x| x[i]);
        let hi = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let lo = values.fold(f64::INFINITY, f64::min);
        let max = point.derived.get(&format!("max_{name}"))?;
        let min = point.derived.get(&format!("min_{name}"))?;
        range_error = range_error.max((hi - max).abs()).max((lo - min).abs());
    }
    Some(FlowCheck {
        index,
        parameter: point.parameter,
        period,
        measured_period,
        spread,
        range_error,
        periods: CHECK_PERIODS + CHECK_RECORD,
    })
}

/// Integrates the slow flow from the last cycle's orbit at a parameter value half the
/// family's range past its end, and finds the equilibrium curve the final state lies on.
fn past_the_end(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    cycles: &Branch,
    curves: &[Curve],
) -> Option<Beyond> {
    let (first, last) = (cycles.points.first()?, cycles.points.last()?);
    let start = &last.profile.as_ref()?.x[0];
    let parameter = last.parameter + 0.5 * (last.parameter - first.parameter);
    let mut p = params.to_vec();
    p[free] = parameter;
    let record = flow(
        problem,
        &p,
        start,
        BEYOND_TIME,
        50.0,
        5000,
        OdeOptions::default(),
    )?;
    let x = record.x.last()?.clone();
    let oscillating = period_estimate(&upward_crossings(&record, 0)).is_some();
    let mut nearest: Option<(usize, f64)> = None;
    for (k, curve) in curves.iter().enumerate() {
        for w in curve.branch.points.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if (a.parameter - parameter) * (b.parameter - parameter) > 0.0
                || a.parameter == b.parameter
            {
                continue;
            }
            let s = (parameter - a.parameter) / (b.parameter - a.parameter);
            let distance =
                a.x.iter()
                    .zip(&b.x)
                    .zip(&x)
                    .map(|((xa, xb), xf)| (xa + s * (xb - xa) - xf).powi(2))
                    .sum::<f64>()
                    .sqrt();
            if nearest.is_none_or(|(_, d)| distance < d) {
                nearest = Some((k + 1, distance));
            }
        }
    }
    Some(Beyond {
        parameter,
        time: BEYOND_TIME,
        a1: x[0].hypot(x[1]),
        a2: x[2].hypot(x[3]),
        oscillating,
        nearest,
    })
}
