//! The start of the fold curve of cycles at a generalised Hopf (Bautin) point `GH` of a
//! Hopf curve, where the first Lyapunov coefficient `l1` vanishes.
//!
//! Near `GH` the radial normal form is `r' = r (beta + l1 r^2 + l2 r^4)`: on the side of the
//! Hopf curve where `l1 l2 < 0` the cycles born at the Hopf point fold at `r^2 = -l1 /
//! (2 l2)`, and those folds form the curve, which ends at `GH`. The start follows the Hopf
//! curve a few short steps from `GH` each way, takes the nearest Hopf point on that side
//! (its `l1` computed there), continues its cycles in the parameter that crosses the Hopf
//! curve until their first fold, and continues that fold in both parameters: every step
//! is an existing, checked computation, and the curve's run towards `GH` ends there
//! (stop `zero_amplitude`).

use crate::branch::{Branch, SpecialKind};
use crate::codim2::continue_hopf_curve;
use crate::codim2::lyapunov::lyapunov_coefficients;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::{Direction, Settings};
use crate::special_kind::StopAt;

use super::bifurcation_curve::continue_cycle_bifurcation_curve;
use super::trace::continue_cycles;
use super::{CycleBifurcation, CycleBifurcationPoint, CycleSettings, HopfPoint};

/// Steps along the Hopf curve from `GH` each way, at most.
const HOPF_STEPS: usize = 4;

/// A generalised Hopf point of a Hopf curve.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneralisedHopfPoint {
    /// The equilibrium.
    pub x: Vec<f64>,
    /// Angular frequency of the critical pair.
    pub frequency: f64,
    /// The second Lyapunov coefficient there.
    pub l2: f64,
}

/// Continues the fold curve of cycles that ends at the generalised Hopf point `gh` (the
/// parameters `params` at it) in the parameters `free`, the second bounded by `bounds2`.
pub fn fold_curve_from_generalised_hopf(
    problem: &dyn DynProblem,
    params: &[f64],
    free: [usize; 2],
    gh: &GeneralisedHopfPoint,
    settings: &Settings,
    cycle: &CycleSettings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
    let fail = |why: &str| ContinuationError::GeneralisedHopfStart { why: why.into() };
    if !(gh.l2.is_finite() && gh.l2 != 0.0) {
        return Err(fail("its second Lyapunov coefficient is zero or unknown"));
    }
    let step = settings.ds.abs().min(settings.ds_max);
    let near = Settings {
        direction: Direction::Both,
        max_steps: HOPF_STEPS,
        ds: step,
        ds_max: step,
        at: Vec::new(),
        stop_at: Vec::new(),
        ..settings.clone()
    };
    let hopf = continue_hopf_curve(
        problem,
        params,
        free[0],
        free[1],
        &gh.x,
        gh.frequency,
        &near,
        bounds2,
    )?;
    let at_gh = [params[free[0]], params[free[1]]];
    let distance = |p: &[f64; 2]| (p[0] - at_gh[0]).hypot(p[1] - at_gh[1]);
    let mut candidates: Vec<(f64, Vec<f64>, Vec<f64>, f64)> = Vec::new();
    for point in &hopf.points {
        let both = [point.parameter, point_second(point, problem, free[1])];
        let d = distance(&both);
        if !d.is_finite() || d <= f64::EPSILON * (1.0 + at_gh[0].abs() + at_gh[1].abs()) {
            continue;
        }
        let mut p = params.to_vec();
        p[free[0]] = both[0];
        p[free[1]] = both[1];
        let Some(omega) = critical_frequency(&point.eigenvalues) else {
            continue;
        };
        let n = point.x.len();
        let mut eval = Evaluator::new(problem, &p, free[0]);
        let y: Vec<f64> = point.x.iter().copied().chain([both[0]]).collect();
        let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * (n + 1)]);
        eval.jacobian(&y, &mut f, &mut jac, n, n + 1);
        let Some((l1, _)) = lyapunov_coefficients(problem, &point.x, &p, &jac[..n * n], omega)
        else {
            continue;
        };
        if l1 * gh.l2 < 0.0 {
            candidates.push((d, p, point.x.clone(), omega));
        }
    }
    let (_, p, x, omega) = candidates
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .ok_or_else(|| fail("no Hopf point near it has l1 l2 < 0, where cycles fold"))?;
    // The Hopf curve's direction there: its cycles are continued in the parameter it
    // crosses more steeply.
    let across = if (p[free[0]] - at_gh[0]).abs() <= (p[free[1]] - at_gh[1]).abs() {
        0
    } else {
        1
    };
    let (min, max) = if across == 0 {
        (settings.param_min, settings.param_max)
    } else {
        bounds2
    };
    let family = Settings {
        direction: Direction::Forward,
        param_min: min,
        param_max: max,
        at: Vec::new(),
        stop_at: vec![StopAt {
            kind: SpecialKind::LPC,
            count: 1,
        }],
        ..settings.clone()
    };
    let hopf_point = HopfPoint {
        x,
        parameter: p[free[across]],
        frequency: omega,
    };
    let cycles = continue_cycles(problem, &p, free[across], &hopf_point, &family, cycle)?;
    let lpc = cycles
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::LPC)
        .ok_or_else(|| {
            fail("the cycles of the nearest Hopf point on the folding side do not fold")
        })?;
    let mut p_lpc = p;
    p_lpc[free[across]] = lpc.parameter;
    let start = CycleBifurcationPoint {
        kind: CycleBifurcation::Fold,
        profile: lpc
            .profile
            .clone()
            .ok_or_else(|| fail("the fold of cycles has no profile"))?,
        period: lpc
            .period
            .ok_or_else(|| fail("the fold of cycles has no period"))?,
        parameter: p_lpc[free[0]],
    };
    continue_cycle_bifurcation_curve(problem, &p_lpc, free, &start, settings, cycle, bounds2)
}

/// The second parameter of a point of a codim-2 branch.
fn point_second(point: &crate::branch::Point, problem: &dyn DynProblem, free2: usize) -> f64 {
    let name = &problem.info().parameters[free2].name;
    point
        .parameters
        .as_ref()
        .and_then(|both| both.get(name))
        .unwrap_or(f64::NAN)
}

/// The frequency of the eigenvalue pair nearest the imaginary axis (`None` without a
/// complex pair).
fn critical_frequency(eigenvalues: &[[f64; 2]]) -> Option<f64> {
    eigenvalues
        .iter()
        .filter(|e| e[1] > 0.0)
        .min_by(|a, b| a[0].abs().total_cmp(&b[0].abs()))
        .map(|e| e[1])
}
