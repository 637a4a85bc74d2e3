//! Pseudo-arclength continuation of a curve `G(z) = 0`, `G: R^(m+1) -> R^m`, given by a
//! [`CurveSystem`], with step control (Newton effort and tangent angle), bounds on both
//! parameters, closed-curve detection, and detection and location of the zeros of the
//! system's test functions (Brent's method in the arclength of the step, every trial
//! being a corrected point of the curve).

use nalgebra::{Complex, DMatrix, DVector};

use crate::branch::SpecialKind;
use crate::corrector::max_norm;
use crate::driver::segment_distance;
use crate::events::brent;
use crate::settings::Settings;
use crate::stepsize::{Rejection, StepSize};

/// A defining system of a codim-2 curve in `z = (x, p1, p2, extra...)`.
pub(crate) trait CurveSystem {
    /// State dimension `n`: `z[n]`, `z[n + 1]` are the two parameters.
    fn state_dim(&self) -> usize;
    /// `G(z)` into `res`; with `jac`, also `G_z` (`m x (m + 1)`). `false` when the
    /// bordered systems are singular or a value is not finite.
    fn evaluate(&mut self, z: &[f64], res: &mut [f64], jac: Option<&mut DMatrix<f64>>) -> bool;
    /// Adapts the borders to the point `z` of the curve (the curve does not change).
    fn update_borders(&mut self, z: &[f64]) -> bool;
    /// Number of test functions.
    fn test_count(&self) -> usize;
    /// Eigenvalues of `f_x` and the test function values at `z` (`None` where a test is
    /// undefined, e.g. `l1` on the neutral-saddle part of a Hopf curve).
    fn analyze(&mut self, z: &[f64]) -> (Vec<Complex<f64>>, Vec<Option<f64>>);
    /// The special point at a located zero `z` of test `test`, or `None` if the zero is
    /// not a bifurcation (e.g. a neutral saddle instead of a zero-Hopf point).
    fn special(&mut self, test: usize, z: &[f64], eigenvalues: &[Complex<f64>]) -> Option<Found>;
}

/// What a system reports at a located zero of a test function.
pub(crate) struct Found {
    pub kind: SpecialKind,
    pub normal_form: Vec<(String, f64)>,
    pub frequency: Option<f64>,
}

/// A located special point of a curve.
pub(crate) struct RawSpecial {
    pub kind: SpecialKind,
    /// Index of the computed point before it.
    pub index: usize,
    pub z: Vec<f64>,
    pub eigenvalues: Vec<Complex<f64>>,
    pub residual: f64,
    pub normal_form: Vec<(String, f64)>,
    pub frequency: Option<f64>,
}

/// Bounds of a curve run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

/// One direction of a curve.
pub(crate) struct Run {
    pub points: Vec<(Vec<f64>, Vec<Complex<f64>>)>,
    pub specials: Vec<RawSpecial>,
    pub reason: String,
    pub steps: usize,
}

/// Newton buffers of the corrector.
struct Work {
    res: Vec<f64>,
    jac: DMatrix<f64>,
}

impl Work {
    fn new(m: usize) -> Self {
        Work {
            res: vec![0.0; m],
            jac: DMatrix::zeros(m, m + 1),
        }
    }
}

/// Pseudo-arclength corrector: Newton on `[G(z); t.(z - z0) - s] = 0` from `z0 + s t`.
/// Returns the point and the iterations used.
fn correct<S: CurveSystem>(
    sys: &mut S,
    work: &mut Work,
    z0: &[f64],
    t: &[f64],
    s: f64,
    settings: &Settings,
) -> Option<(Vec<f64>, usize)> {
    let big_n = z0.len();
    let m = big_n - 1;
    let mut z: Vec<f64> = z0.iter().zip(t).map(|(a, b)| a + s * b).collect();
    for it in 1..=settings.max_newton_iterations {
        if !sys.evaluate(&z, &mut work.res, Some(&mut work.jac)) {
            return None;
        }
        let mut a = DMatrix::zeros(big_n, big_n);
        a.view_mut((0, 0), (m, big_n)).copy_from(&work.jac);
        let mut constraint = -s;
        for j in 0..big_n {
            a[(m, j)] = t[j];
            constraint += t[j] * (z[j] - z0[j]);
        }
        let rhs = DVector::from_iterator(big_n, work.res.iter().map(|r| -r).chain([-constraint]));
        let dz = a.lu().solve(&rhs)?;
        let step = dz.amax();
        if !step.is_finite() {
            return None;
        }
        for (zi, d) in z.iter_mut().zip(dz.iter()) {
            *zi += d;
        }
        if step.min(step * step) <= settings.tolerance * (1.0 + max_norm(&z)) {
            if !sys.evaluate(&z, &mut work.res, None) {
                return None;
            }
            if max_norm(&work.res) <= settings.residual_tolerance {
                return Some((z, it));
            }
        }
    }
    None
}

/// Unit tangent at `z`: the null vector of `G_z`, oriented along `reference`.
fn tangent<S: CurveSystem>(
    sys: &mut S,
    work: &mut Work,
    z: &[f64],
    reference: &[f64],
) -> Option<Vec<f64>> {
    let big_n = z.len();
    let m = big_n - 1;
    if !sys.evaluate(z, &mut work.res, Some(&mut work.jac)) {
        return None;
    }
    let mut a = DMatrix::zeros(big_n, big_n);
    a.view_mut((0, 0), (m, big_n)).copy_from(&work.jac);
    for j in 0..big_n {
        a[(m, j)] = reference[j];
    }
    let mut rhs = DVector::zeros(big_n);
    rhs[m] = 1.0;
    let t = a.lu().solve(&rhs)?;
    let norm = t.norm();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    let sign = if t.dot(&DVector::from_column_slice(reference)) < 0.0 {
        -1.0
    } else {
        1.0
    };
    Some(t.iter().map(|v| sign * v / norm).collect())
}

/// Unit tangent at the start point without a reference: the right singular vector of
/// `G_z` for its zero singular value, oriented so that `orient . t >= 0`.
pub(crate) fn initial_tangent<S: CurveSystem>(
    sys: &mut S,
    z: &[f64],
    orient: &[f64],
) -> Option<Vec<f64>> {
    let big_n = z.len();
    let m = big_n - 1;
    let mut work = Work::new(m);
    if !sys.evaluate(z, &mut work.res, Some(&mut work.jac)) {
        return None;
    }
    // Pad with a zero row to a square matrix; its smallest singular vector spans the null
    // space of G_z.
    let mut a = DMatrix::zeros(big_n, big_n);
    a.view_mut((0, 0), (m, big_n)).copy_from(&work.jac);
    let svd = a.try_svd(false, true, f64::EPSILON, 1000)?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let t: Vec<f64> = svd.v_t?.row(k).iter().copied().collect();
    let dot: f64 = t.iter().zip(orient).map(|(a, b)| a * b).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    // Refine against itself: one solve with the bordered Jacobian removes SVD rounding.
    tangent(sys, &mut work, z, &t).map(|t| t.iter().map(|v| sign * v).collect())
}

/// Root of `value(z(s))` for `s` in `[0, ds]`, with `z(s)` the corrected point at arclength
/// `s` from `z0` along `t`; `f0`, `f1` are the values at the ends.
#[allow(clippy::too_many_arguments)]
fn locate<S: CurveSystem, F: FnMut(&mut S, &[f64]) -> Option<f64>>(
    sys: &mut S,
    work: &mut Work,
    z0: &[f64],
    t: &[f64],
    ds: f64,
    f0: f64,
    f1: f64,
    settings: &Settings,
    mut value: F,
) -> Option<(f64, Vec<f64>)> {
    let mut last: Option<(f64, Vec<f64>)> = None;
    let s = brent(
        |s| {
            let (z, _) = correct(sys, work, z0, t, s, settings)?;
            let v = value(sys, &z)?;
            last = Some((s, z));
            Some(v)
        },
        0.0,
        ds,
        f0,
        f1,
        settings.event_tolerance * ds,
        80,
    )?;
    match last {
        Some((sl, z)) if sl == s => Some((s, z)),
        _ => correct(sys, work, z0, t, s, settings).map(|(z, _)| (s, z)),
    }
}

/// Traces the curve from `z0` (on the curve, borders set) along the unit tangent `t0`.
pub(crate) fn trace<S: CurveSystem>(
    sys: &mut S,
    z0: &[f64],
    t0: &[f64],
    settings: &Settings,
    bounds: Bounds,
) -> Run {
    let big_n = z0.len();
    let n = sys.state_dim();
    let mut work = Work::new(big_n - 1);
    let mut z = z0.to_vec();
    let mut t = t0.to_vec();
    let (ev, mut tests) = sys.analyze(&z);
    let mut points = vec![(z.clone(), ev)];
    let mut specials = Vec::new();
    let mut step = StepSize::new(settings);
    let mut arclength = 0.0;
    let mut steps = 0;
    let reason = loop {
        if steps >= settings.max_steps {
            break format!("maximum number of steps reached ({})", settings.max_steps);
        }
        let accepted = loop {
            let ds = step.get();
            let trial =
                correct(sys, &mut work, &z, &t, ds, settings).and_then(|(z_new, iterations)| {
                    let t_new = tangent(sys, &mut work, &z_new, &t)?;
                    Some((z_new, t_new, iterations))
                });
            let rejection = match trial {
                Some((z_new, t_new, iterations)) => {
                    let dot: f64 = t.iter().zip(&t_new).map(|(a, b)| a * b).sum();
                    let angle = dot.clamp(-1.0, 1.0).acos();
                    if step.accepts(angle) {
                        break Ok((z_new, t_new, iterations, angle));
                    }
                    Rejection::Turn(angle)
                }
                None => Rejection::Newton,
            };
            if let Err(reason) = step.halve(rejection) {
                break Err(reason);
            }
        };
        let (mut z_new, mut t_new, iterations, angle) = match accepted {
            Ok(v) => v,
            Err(reason) => break reason,
        };
        let ds = step.get();
        steps += 1;
        let mut ds_taken = ds;

        // Parameter bounds: end exactly on the first one crossed.
        let mut bound_hit = None;
        for k in 0..2 {
            let (old, new) = (z[n + k], z_new[n + k]);
            let bound = if new > bounds.hi[k] {
                bounds.hi[k]
            } else if new < bounds.lo[k] {
                bounds.lo[k]
            } else {
                continue;
            };
            if let Some((s, zb)) = locate(
                sys,
                &mut work,
                &z,
                &t,
                ds_taken,
                old - bound,
                new - bound,
                settings,
                |_, zz| Some(zz[n + k] - bound),
            ) {
                if let Some(tb) = tangent(sys, &mut work, &zb, &t) {
                    z_new = zb;
                    z_new[n + k] = bound;
                    t_new = tb;
                    ds_taken = s;
                }
            }
            bound_hit = Some((k, bound));
        }

        let (ev_new, tests_new) = sys.analyze(&z_new);
        for k in 0..sys.test_count() {
            let (Some(f0), Some(f1)) = (tests[k], tests_new[k]) else {
                continue;
            };
            if f0 == 0.0 || f0.signum() == f1.signum() {
                continue;
            }
            let located = locate(
                sys,
                &mut work,
                &z,
                &t,
                ds_taken,
                f0,
                f1,
                settings,
                |s, zz| s.analyze(zz).1[k],
            );
            let Some((_, zs)) = located else { continue };
            let (evs, ts) = sys.analyze(&zs);
            // A sign change through a pole (not a zero) is rejected.
            let value = ts[k].map_or(f64::INFINITY, f64::abs);
            if value > 1e-4 * f0.abs().max(f1.abs()) {
                continue;
            }
            if let Some(found) = sys.special(k, &zs, &evs) {
                sys.evaluate(&zs, &mut work.res, None);
                specials.push(RawSpecial {
                    kind: found.kind,
                    index: points.len() - 1,
                    residual: max_norm(&work.res),
                    z: zs,
                    eigenvalues: evs,
                    normal_form: found.normal_form,
                    frequency: found.frequency,
                });
            }
        }
        if !sys.update_borders(&z_new) {
            points.push((z_new, ev_new));
            break "the bordered system became singular".to_owned();
        }
        arclength += ds_taken;
        let previous = std::mem::replace(&mut z, z_new);
        t = t_new;
        tests = tests_new;
        points.push((z.clone(), ev_new));

        if let Some((k, bound)) = bound_hit {
            let which = if k == 0 { "first" } else { "second" };
            break format!("{which} parameter bound reached ({bound})");
        }
        if max_norm(&z[..n]) > settings.state_bound {
            break format!("state bound exceeded (|x| > {})", settings.state_bound);
        }
        let t_start_dot: f64 = t.iter().zip(t0).map(|(a, b)| a * b).sum();
        if steps >= 4
            && arclength > 2.0 * ds_taken
            && t_start_dot > 0.9
            && segment_distance(&previous, &z, z0) < 0.1 * ds_taken
        {
            break "closed curve: the curve returned to its start".to_owned();
        }
        step.adapt(iterations, angle);
    };
    Run {
        points,
        specials,
        reason,
        steps,
    }
}

/// Joins a backward and a forward run from the same start into one run ordered from the
/// backward end.
pub(crate) fn join(backward: Run, forward: Run) -> Run {
    let lb = backward.points.len();
    let mut points: Vec<_> = backward.points.into_iter().rev().collect();
    points.pop();
    let mut specials: Vec<RawSpecial> = backward
        .specials
        .into_iter()
        .rev()
        .map(|mut s| {
            s.index = lb - 2 - s.index;
            s
        })
        .collect();
    points.extend(forward.points);
    specials.extend(forward.specials.into_iter().map(|mut s| {
        s.index += lb - 1;
        s
    }));
    Run {
        points,
        specials,
        reason: format!("backward: {}; forward: {}", backward.reason, forward.reason),
        steps: backward.steps + forward.steps,
    }
}

/// Newton from the guess `z_guess` onto the curve in the hyperplane through the guess
/// normal to the approximate tangent there (then, if that fails, with the second or the
/// first parameter held fixed). Returns the point, or the residual max-norm at the guess.
pub(crate) fn start_point<S: CurveSystem>(
    sys: &mut S,
    z_guess: &[f64],
    settings: &Settings,
) -> Result<Vec<f64>, f64> {
    let big_n = z_guess.len();
    let n = sys.state_dim();
    let mut work = Work::new(big_n - 1);
    let newton = Settings {
        max_newton_iterations: settings.max_newton_iterations.max(20),
        ..settings.clone()
    };
    let mut normals = Vec::new();
    if let Some(t) = initial_tangent(sys, z_guess, &vec![0.0; big_n]) {
        normals.push(t);
    }
    for fixed in [n + 1, n] {
        let mut e = vec![0.0; big_n];
        e[fixed] = 1.0;
        normals.push(e);
    }
    for normal in normals {
        if let Some((z, _)) = correct(sys, &mut work, z_guess, &normal, 0.0, &newton) {
            return Ok(z);
        }
    }
    if sys.evaluate(z_guess, &mut work.res, None) {
        Err(max_norm(&work.res))
    } else {
        Err(f64::NAN)
    }
}
