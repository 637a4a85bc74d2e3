//! The homoclinic curve from a Bogdanov-Takens point, reached through the cycles: near a
//! BT point the Hopf curve and the homoclinic curve both emanate from it, and the family of
//! cycles born at a Hopf point close to BT ends in the homoclinic orbit (Kuznetsov,
//! Elements, section 8.4). So the second parameter is moved off the BT point a little,
//! the equilibria are continued in the first parameter to the Hopf point there, its cycle
//! family is followed until the period is long and the orbit lingers near the saddle, and
//! the homoclinic curve starts from that cycle ([`super::continue_homoclinic`]).
//!
//! No asymptotic predictor (the BT normal form's `sech^2` orbit) is used: every stage is a
//! corrected solution of the full system, so the start does not depend on the accuracy of
//! an expansion, and a failure names the stage.

use crate::branch::{Branch, SpecialKind};
use crate::cycles::{continue_cycles, CycleSettings, HopfPoint};
use crate::equilibria::continue_branch;
use crate::error::ContinuationError;
use crate::problem::DynProblem;
use crate::settings::{Direction, Settings};

use super::LongPeriodCycle;

/// Offsets of the second parameter tried, relative to `1 + |p2|`, each with both signs:
/// the Hopf curve leaves the BT point on one side only.
const OFFSETS: [f64; 3] = [1e-2, 1e-3, 1e-1];

/// The cycle family is followed until its period reaches this many times the period at
/// its Hopf point (when the cycle settings give no bound of their own).
const PERIOD_FACTOR: f64 = 25.0;

/// Steps of the equilibria's continuation to the Hopf point, each way.
const EQUILIBRIUM_STEPS: usize = 400;

/// Continues the homoclinic curve that emanates from the Bogdanov-Takens point `x` at
/// `params` in `free[0]` and `free[1]` (the second bounded by `bounds2`), started from a
/// long-period cycle of the family of a nearby Hopf point. Fails with
/// [`ContinuationError::NoHomoclinicNearBogdanovTakens`] when no offset of the second
/// parameter gives a Hopf point whose cycles approach a homoclinic orbit.
pub fn continue_homoclinic_from_bogdanov_takens(
    problem: &dyn DynProblem,
    params: &[f64],
    free: [usize; 2],
    x: &[f64],
    settings: &Settings,
    cycle: &CycleSettings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
    let mut tried = Vec::new();
    for scale in OFFSETS {
        for sign in [1.0, -1.0] {
            let mut p = params.to_vec();
            p[free[1]] += sign * scale * (1.0 + params[free[1]].abs());
            if p[free[1]] < bounds2.0 || p[free[1]] > bounds2.1 {
                continue;
            }
            // The equilibria start a little off the BT value of the first parameter too:
            // in the normal form the Hopf point lies exactly there, and a run does not
            // test its own start.
            let mut why = Vec::new();
            for sign1 in [-1.0, 1.0] {
                let mut q = p.clone();
                q[free[0]] += sign1 * scale * scale * (1.0 + params[free[0]].abs());
                match long_period_cycle(problem, &q, free[0], x, settings, cycle) {
                    Ok(start) => {
                        q[free[0]] = start.parameter;
                        return super::continue_homoclinic(
                            problem, &q, free, &start, settings, cycle, bounds2,
                        );
                    }
                    Err(e) => why.push(format!(
                        "from {} = {:.6e}, {e}",
                        name(problem, free[0]),
                        q[free[0]]
                    )),
                }
            }
            tried.push(format!(
                "at {} = {:.6e}: {}",
                name(problem, free[1]),
                p[free[1]],
                why.join(", ")
            ));
        }
    }
    Err(ContinuationError::NoHomoclinicNearBogdanovTakens {
        tried: tried.join("; "),
    })
}

/// The parameter's name.
fn name(problem: &dyn DynProblem, i: usize) -> String {
    problem.info().parameters[i].name.clone()
}

/// At the parameters `p` (the second offset from the BT point), the Hopf point nearest
/// the BT state `x` on the equilibria continued in `free` from `x`, and the last cycle of
/// its family when the family approaches a homoclinic orbit.
fn long_period_cycle(
    problem: &dyn DynProblem,
    p: &[f64],
    free: usize,
    x: &[f64],
    settings: &Settings,
    cycle: &CycleSettings,
) -> Result<LongPeriodCycle, String> {
    let equilibria_settings = Settings {
        direction: Direction::Both,
        max_steps: EQUILIBRIUM_STEPS,
        at: Vec::new(),
        stop_at: Vec::new(),
        ..settings.clone()
    };
    let equilibria = continue_branch(problem, p, free, x, &equilibria_settings)
        .map_err(|e| format!("the equilibria: {e}"))?;
    let distance = |y: &[f64]| y.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
    let hopf = equilibria
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::H && s.frequency.is_some())
        .min_by(|a, b| distance(&a.x).total_cmp(&distance(&b.x)))
        .ok_or("no Hopf point on the equilibria")?;
    let frequency = hopf.frequency.expect("filtered on a frequency");
    let max_period = if cycle.max_period.is_finite() {
        cycle.max_period
    } else {
        PERIOD_FACTOR * std::f64::consts::TAU / frequency
    };
    let cycle_settings = CycleSettings {
        max_period,
        ..cycle.clone()
    };
    let mut at_hopf = p.to_vec();
    at_hopf[free] = hopf.parameter;
    let start = HopfPoint {
        x: hopf.x.clone(),
        parameter: hopf.parameter,
        frequency,
    };
    let cycles_settings = Settings {
        at: Vec::new(),
        stop_at: Vec::new(),
        direction: Direction::Forward,
        ..settings.clone()
    };
    let family = continue_cycles(
        problem,
        &at_hopf,
        free,
        &start,
        &cycles_settings,
        &cycle_settings,
    )
    .map_err(|e| {
        format!(
            "the cycles from the Hopf point at {:.6e}: {e}",
            hopf.parameter
        )
    })?;
    if !family.termination.approaches_homoclinic() {
        return Err(format!(
            "the cycles from the Hopf point at {:.6e} do not approach a homoclinic orbit ({})",
            hopf.parameter, family.termination.reason
        ));
    }
    let last = family.points.last().ok_or("an empty cycle family")?;
    Ok(LongPeriodCycle {
        profile: last
            .profile
            .clone()
            .ok_or("the last cycle has no profile")?,
        period: last.period.ok_or("the last point is no cycle")?,
        parameter: last.parameter,
    })
}
