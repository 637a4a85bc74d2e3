//! Where a cycle family ends: at a Hopf point, where it shrinks onto an equilibrium, or
//! at a homoclinic orbit, where its period grows without bound near a saddle.
//!
//! - The size of a cycle is its amplitude `A = (integral |u - u_mean|^2 dt)^(1/2)` about
//!   its mean `u_mean = integral u dt`. Along the family `d/ds A^2 / 2 = integral <u -
//!   u_mean, u_s> dt` ([`shrink_test`]) vanishes where the amplitude is extremal. A family
//!   that runs into a Hopf point passes through `A = 0` (`u - u_H = a v + O(a^2)` with `a`
//!   changing sign, the orbit of amplitude `-a` being that of `a` shifted by half a
//!   period), so the test changes sign there with `a`; at an extremum of the amplitude
//!   it changes sign too, but at a cycle of finite size. [`hopf_end`] tells the two
//!   apart without a cycle at the Hopf point itself, a branch point of the collocation
//!   equations where Newton does not converge: the deviations of the two cycles of the
//!   step point opposite ways, and the equilibrium at their centre, followed to where
//!   its Jacobian has eigenvalues `+- i omega`, has `omega` near `2 pi / T`.
//! - Near a homoclinic orbit to a saddle the cycle spends almost all of its period near
//!   the saddle ([`homoclinic_saddle`]): the saddle is found by Newton from the slowest
//!   node of the orbit, and the fraction of the period spent near it is measured.

use std::f64::consts::PI;

use nalgebra::Complex;

use crate::corrector::{max_norm, solve_equilibrium};
use crate::eval::Evaluator;
use crate::linalg::eigenvalues;
use crate::problem::DynProblem;
use crate::settings::Settings;

use super::collocation::Discretisation;

/// A cycle whose deviation from its mean is below this in the max-norm, relative to `1 +
/// |u_mean|`, has no amplitude (the stationary start at a Hopf point): the sign of the
/// shrink test there is rounding noise.
pub const ZERO_AMPLITUDE: f64 = 1e-10;

/// The cycle next to the Hopf point a family passed through must have a period within
/// this fraction of `2 pi / omega` (the period differs by `O(eps^2)` at amplitude `eps`).
const HOPF_PERIOD_TOLERANCE: f64 = 0.1;

/// The Hopf point is located where the critical pair's real part is below this times
/// its imaginary part.
const HOPF_REAL_PART: f64 = 1e-12;

/// First secant step, relative to `1 + |lambda|`.
const SECANT_START: f64 = 1e-6;

/// Secant iterations allowed to locate the Hopf point.
const SECANT_ITERATIONS: usize = 30;

/// Newton iterations allowed to polish an equilibrium.
const EQUILIBRIUM_ITERATIONS: usize = 20;

/// A cycle is near a homoclinic orbit when it spends at least this fraction of its
/// period within [`SADDLE_NEIGHBOURHOOD`] of a saddle.
const HOMOCLINIC_TIME_FRACTION: f64 = 0.9;

/// The neighbourhood of the saddle: this fraction of the orbit's extent (the largest
/// range of a component) in the max-norm.
const SADDLE_NEIGHBOURHOOD: f64 = 0.01;

/// The mean `integral_0^1 u dt` of the cycle `y` (node weights `weights`).
pub fn mean(disc: &Discretisation, weights: &[f64], y: &[f64]) -> Vec<f64> {
    let n = disc.n;
    let mut mean = vec![0.0; n];
    for (k, w) in weights.iter().enumerate() {
        for (m, u) in mean.iter_mut().zip(&y[k * n..(k + 1) * n]) {
            *m += w * u;
        }
    }
    mean
}

/// The largest deviation of a node value of `y` from `mean`, in the max-norm.
pub fn max_deviation(disc: &Discretisation, y: &[f64], mean: &[f64]) -> f64 {
    let n = disc.n;
    (0..disc.nodes())
        .flat_map(|k| y[k * n..(k + 1) * n].iter().zip(mean).map(|(u, m)| u - m))
        .fold(0.0, |a: f64, d| a.max(d.abs()))
}

/// Whether the cycle `y` has no amplitude (see [`ZERO_AMPLITUDE`]).
pub fn has_no_amplitude(disc: &Discretisation, weights: &[f64], y: &[f64]) -> bool {
    let mean = mean(disc, weights, y);
    max_deviation(disc, y, &mean) <= ZERO_AMPLITUDE * (1.0 + max_norm(&mean))
}

/// `integral <u - u_mean, u_s> dt` at the cycle `y` with the tangent `tangent`: half the
/// rate of change of the squared amplitude along the family.
pub fn shrink_test(disc: &Discretisation, weights: &[f64], y: &[f64], tangent: &[f64]) -> f64 {
    let n = disc.n;
    let mean = mean(disc, weights, y);
    let mut sum = 0.0;
    for (k, w) in weights.iter().enumerate() {
        let (u, t) = (&y[k * n..(k + 1) * n], &tangent[k * n..(k + 1) * n]);
        sum += w * u
            .iter()
            .zip(&mean)
            .zip(t)
            .map(|((u, m), t)| (u - m) * t)
            .sum::<f64>();
    }
    sum
}

/// The Hopf point a family ended at.
#[derive(Clone, Debug, PartialEq)]
pub struct HopfEnd {
    /// The equilibrium.
    pub x: Vec<f64>,
    /// The continuation parameter.
    pub parameter: f64,
    /// The frequency `omega` of the critical pair.
    pub frequency: f64,
    /// Eigenvalues of `f_x` at the equilibrium.
    pub eigenvalues: Vec<Complex<f64>>,
    /// `|alpha|` of the critical pair `alpha +- i omega` there.
    pub residual: f64,
}

/// Whether the family passed through a cycle without amplitude between the cycles `a`
/// and `b` (on the same mesh): their deviations from their means point opposite ways,
/// `integral <a - a_mean, b - b_mean> dt < 0`, as on either side of a Hopf point (an
/// orbit of amplitude `-eps` is that of `eps` half a period on). Between two cycles of
/// the family on either side of an extremum of a finite amplitude the deviations are
/// nearly the same.
pub fn passes_through_zero_amplitude(
    disc: &Discretisation,
    weights: &[f64],
    a: &[f64],
    b: &[f64],
) -> bool {
    let n = disc.n;
    let (ma, mb) = (mean(disc, weights, a), mean(disc, weights, b));
    let mut sum = 0.0;
    for (k, w) in weights.iter().enumerate() {
        let (u, v) = (&a[k * n..(k + 1) * n], &b[k * n..(k + 1) * n]);
        for c in 0..n {
            sum += w * (u[c] - ma[c]) * (v[c] - mb[c]);
        }
    }
    sum < 0.0
}

/// The Hopf point the family passed through between the cycles `a` and `b` (see
/// [`passes_through_zero_amplitude`]), or `None` when it did not. From the cycle of the
/// two with the smaller amplitude, the equilibrium near its mean whose Jacobian has a
/// pair `alpha +- i omega` with `omega` near `2 pi / T` is followed in the parameter
/// until `alpha = 0` (secant method on `alpha`); the cycle's period must be `2 pi /
/// omega` to [`HOPF_PERIOD_TOLERANCE`] and its orbit must surround the equilibrium.
pub fn hopf_end<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    disc: &Discretisation,
    weights: &[f64],
    [a, b]: [&[f64]; 2],
    settings: &Settings,
) -> Option<HopfEnd> {
    if !passes_through_zero_amplitude(disc, weights, a, b) {
        return None;
    }
    let amplitude = |y: &[f64]| max_deviation(disc, y, &mean(disc, weights, y));
    let near = if amplitude(a) <= amplitude(b) { a } else { b };
    let (period, parameter) = (near[disc.period_index()], near[disc.param_index()]);
    let centre = mean(disc, weights, near);
    let end = hopf_point_near(eval, &centre, parameter, 2.0 * PI / period, settings)?;
    let period_matches = (end.frequency * period / (2.0 * PI) - 1.0).abs() <= HOPF_PERIOD_TOLERANCE;
    let surrounded = max_norm(
        &centre
            .iter()
            .zip(&end.x)
            .map(|(c, x)| c - x)
            .collect::<Vec<f64>>(),
    ) <= amplitude(near);
    (period_matches && surrounded).then_some(end)
}

/// The Hopf point near the equilibrium `x` at `parameter`, following the eigenvalue pair
/// with imaginary part nearest `omega` by the secant method on its real part; `None`
/// when an equilibrium or the eigenvalues fail or the iteration does not converge.
fn hopf_point_near<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    x: &[f64],
    parameter: f64,
    omega: f64,
    settings: &Settings,
) -> Option<HopfEnd> {
    let mut at = |x: &[f64], lambda: f64, omega: f64| {
        let x = solve_equilibrium(eval, x, lambda, settings, EQUILIBRIUM_ITERATIONS).ok()?;
        let eigenvalues = jacobian_eigenvalues(eval, &x, lambda)?;
        let pair = eigenvalues
            .iter()
            .filter(|e| e.im > 0.0)
            .min_by(|a, b| (a.im - omega).abs().total_cmp(&(b.im - omega).abs()))
            .copied()?;
        Some((x, eigenvalues, pair))
    };
    let (mut l0, mut l1) = (
        parameter,
        parameter + SECANT_START * (1.0 + parameter.abs()),
    );
    let (x0, _, p0) = at(x, l0, omega)?;
    let (mut x1, mut ev1, mut p1) = at(&x0, l1, p0.im)?;
    let mut a0 = p0.re;
    for _ in 0..SECANT_ITERATIONS {
        if p1.re.abs() <= HOPF_REAL_PART * p1.im {
            return Some(HopfEnd {
                x: x1,
                parameter: l1,
                frequency: p1.im,
                eigenvalues: ev1,
                residual: p1.re.abs(),
            });
        }
        if p1.re == a0 {
            return None;
        }
        let l2 = l1 - p1.re * (l1 - l0) / (p1.re - a0);
        let (x2, ev2, p2) = at(&x1, l2, p1.im)?;
        (l0, a0) = (l1, p1.re);
        (l1, x1, ev1, p1) = (l2, x2, ev2, p2);
    }
    None
}

/// The saddle the cycle `y` spends at least [`HOMOCLINIC_TIME_FRACTION`] of its period
/// near, or `None`. The candidate is the equilibrium Newton finds from the node where
/// `|f|` is smallest; it must have eigenvalues of both signs of the real part.
pub fn homoclinic_saddle<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    disc: &Discretisation,
    y: &[f64],
    settings: &Settings,
) -> Option<Vec<f64>> {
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
        .min_by(|a, b| a.1.total_cmp(&b.1))?
        .0;
    let guess = &y[slowest * n..(slowest + 1) * n];
    let saddle =
        solve_equilibrium(eval, guess, parameter, settings, EQUILIBRIUM_ITERATIONS).ok()?;
    let eigenvalues = jacobian_eigenvalues(eval, &saddle, parameter)?;
    let is_saddle =
        eigenvalues.iter().any(|e| e.re > 0.0) && eigenvalues.iter().any(|e| e.re < 0.0);
    if !is_saddle {
        return None;
    }
    let extent = (0..n)
        .map(|c| {
            let values = (0..disc.nodes()).map(|k| y[k * n + c]);
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            hi - lo
        })
        .fold(0.0, f64::max);
    let radius = SADDLE_NEIGHBOURHOOD * extent;
    let near = |k: usize| {
        y[k * n..(k + 1) * n]
            .iter()
            .zip(&saddle)
            .all(|(u, s)| (u - s).abs() <= radius)
    };
    // Time near the saddle, interval by interval: an interval counts when both its mesh
    // points are near (the mesh concentrates where the orbit moves fast, so intervals
    // near the saddle are long and the count is coarse only at the two transitions).
    let m = disc.ncol();
    let time_near: f64 = (0..disc.ntst())
        .filter(|&j| near(j * m) && near((j + 1) * m))
        .map(|j| disc.mesh[j + 1] - disc.mesh[j])
        .sum();
    (time_near >= HOMOCLINIC_TIME_FRACTION).then_some(saddle)
}

/// Eigenvalues of `f_x` at `(x, parameter)`.
fn jacobian_eigenvalues<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    x: &[f64],
    parameter: f64,
) -> Option<Vec<Complex<f64>>> {
    let n = x.len();
    let ext: Vec<f64> = x.iter().copied().chain([parameter]).collect();
    let mut f = vec![0.0; n];
    let mut fx = vec![0.0; n * n];
    eval.jacobian(&ext, &mut f, &mut fx, n, n);
    eigenvalues(&fx, n).ok()
}
