//! The start of a homoclinic curve from a long-period cycle: the saddle the cycle lingers
//! near, the orbit shifted in time so that its slow passage near the saddle is split
//! between the two ends, and cut to the part farther than a small distance from the
//! saddle.

use crate::branch::Profile;
use crate::corrector::{max_norm, solve_equilibrium};
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::Settings;

use super::super::collocation::Discretisation;
use super::super::ends::homoclinic_saddle;
use super::super::{profile_discretisation, CycleSettings};

/// The orbit's ends lie this fraction of its extent (the largest range of a component)
/// from the saddle, in the max-norm.
pub const END_DISTANCE: f64 = 1e-4;

/// Bisections that place an end of the truncated orbit at [`END_DISTANCE`].
const END_BISECTIONS: usize = 60;

/// Newton iterations allowed to find the equilibrium a cycle passes closest to.
const EQUILIBRIUM_ITERATIONS: usize = 20;

/// A cycle of a family near a homoclinic orbit, from which the homoclinic curve starts.
#[derive(Clone, Debug, PartialEq)]
pub struct LongPeriodCycle {
    /// The cycle on its collocation mesh.
    pub profile: Profile,
    /// Its period.
    pub period: f64,
    /// The value of the curve's first continuation parameter at the cycle.
    pub parameter: f64,
}

/// The truncated orbit a curve starts from (not yet corrected).
pub(super) struct Truncated {
    /// Its discretisation on `[0, 1]`.
    pub disc: Discretisation,
    /// The unknowns `(u, x0, p1, p2)`.
    pub y: Vec<f64>,
    /// The length `2T` of the interval.
    pub time: f64,
    /// The ends' distance from the saddle.
    pub end_distance: f64,
}

/// The truncated orbit of `start` at the parameters `params` (free ones `free`): the saddle
/// by [`homoclinic_saddle`], the ends where the orbit leaves and reaches the
/// [`END_DISTANCE`] neighbourhood of the saddle, on a uniform mesh of `cycle.ntst`
/// intervals (the cycle's own mesh points would show in the error estimate of a mesh
/// adapted to the cycle's piecewise polynomial).
pub(super) fn truncate(
    problem: &dyn DynProblem,
    params: &[f64],
    free: [usize; 2],
    start: &LongPeriodCycle,
    settings: &Settings,
    cycle: &CycleSettings,
) -> Result<Truncated, ContinuationError> {
    let n = problem.info().dim();
    let source = profile_discretisation(&start.profile, n)?;
    let mut yc: Vec<f64> = start.profile.x.iter().flatten().copied().collect();
    yc.extend([start.period, start.parameter]);
    let mut eval = Evaluator::new(problem, params, free[0]);
    let extent = extent(&source, &yc);
    let bound = END_DISTANCE * extent;
    let saddle = match homoclinic_saddle(&mut eval, &source, &yc, settings) {
        Some(saddle) => saddle,
        None => {
            return Err(ContinuationError::NoSaddleNear {
                distance: closest_equilibrium(&mut eval, &source, &yc, settings),
                bound,
            })
        }
    };
    let distance = |t: f64| {
        let mut u = vec![0.0; n];
        source.state_at(&yc, t.rem_euclid(1.0), &mut u);
        max_norm(
            &u.iter()
                .zip(&saddle)
                .map(|(a, b)| a - b)
                .collect::<Vec<_>>(),
        )
    };
    let nodes = source.nodes() - 1;
    let (closest, closest_distance) = (0..nodes)
        .map(|k| (k, distance(source.node_time(k))))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a profile has nodes");
    if closest_distance >= bound {
        return Err(ContinuationError::NoSaddleNear {
            distance: closest_distance,
            bound,
        });
    }
    // The first node on either side of the closest one outside the neighbourhood, then
    // the crossing between it and its neighbour by bisection.
    let t_closest = source.node_time(closest);
    let crossing = |forward: bool| -> Option<f64> {
        let mut inside = t_closest;
        for step in 1..=nodes {
            let k = if forward {
                (closest + step) % nodes
            } else {
                (closest + nodes - step % nodes) % nodes
            };
            let mut t = source.node_time(k);
            // Unwrapped so that time runs from `inside` the way we walk.
            if forward && t <= inside {
                t += 1.0;
            }
            if !forward && t >= inside {
                t -= 1.0;
            }
            if distance(t) > bound {
                let (mut a, mut b) = (inside, t);
                for _ in 0..END_BISECTIONS {
                    let mid = 0.5 * (a + b);
                    if distance(mid) > bound {
                        b = mid;
                    } else {
                        a = mid;
                    }
                }
                return Some(a);
            }
            inside = t;
        }
        None
    };
    let (Some(t_start), Some(t_end)) = (crossing(true), crossing(false)) else {
        return Err(ContinuationError::NoSaddleNear {
            distance: closest_distance,
            bound,
        });
    };
    let span = (t_end - t_start).rem_euclid(1.0);
    let sample = |disc: &Discretisation| -> Vec<f64> {
        let mut y = vec![0.0; disc.nodes() * n];
        for k in 0..disc.nodes() {
            let t = t_start + span * disc.node_time(k);
            source.state_at(&yc, t.rem_euclid(1.0), &mut y[k * n..(k + 1) * n]);
        }
        y
    };
    let disc = Discretisation::uniform(n, cycle.ntst, cycle.ncol);
    let mut y = sample(&disc);
    y.extend_from_slice(&saddle);
    y.extend([params[free[0]], params[free[1]]]);
    Ok(Truncated {
        disc,
        y,
        time: span * start.period,
        end_distance: bound,
    })
}

/// The largest range of a component over the nodes of the cycle `y`.
fn extent(disc: &Discretisation, y: &[f64]) -> f64 {
    let n = disc.n;
    (0..n)
        .map(|c| {
            let values = (0..disc.nodes()).map(|k| y[k * n + c]);
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            hi - lo
        })
        .fold(0.0, f64::max)
}

/// The closest approach (max-norm over the nodes) of the cycle `y` to the equilibrium
/// Newton finds from its slowest node; infinity when there is none.
fn closest_equilibrium(
    eval: &mut Evaluator<dyn DynProblem + '_>,
    disc: &Discretisation,
    y: &[f64],
    settings: &Settings,
) -> f64 {
    let n = disc.n;
    let parameter = y[disc.param_index()];
    let mut f = vec![0.0; n];
    let mut ext = vec![0.0; n + 1];
    ext[n] = parameter;
    let slowest = (0..disc.nodes())
        .map(|k| {
            ext[..n].copy_from_slice(&y[k * n..(k + 1) * n]);
            eval.residual(&ext, &mut f);
            (k, max_norm(&f))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |s| s.0);
    let guess = &y[slowest * n..(slowest + 1) * n];
    let Ok(x) = solve_equilibrium(eval, guess, parameter, settings, EQUILIBRIUM_ITERATIONS) else {
        return f64::INFINITY;
    };
    (0..disc.nodes())
        .map(|k| {
            let d: Vec<f64> = y[k * n..(k + 1) * n]
                .iter()
                .zip(&x)
                .map(|(a, b)| a - b)
                .collect();
            max_norm(&d)
        })
        .fold(f64::INFINITY, f64::min)
}
