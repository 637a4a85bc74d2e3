//! The derived quantities of a forced response: the amplitude of each variable's first
//! harmonic at the forcing frequency and the largest absolute value along the orbit.

use std::f64::consts::PI;

use crate::cycles::collocation::Discretisation;
use crate::cycles::trace::extremes;

/// Names of the quantities [`describe`] computes, for the variables `variables`:
/// `h1_<v>` (first-harmonic amplitude) for each, then `max_abs_<v>` for each.
pub(super) fn names(variables: &[String]) -> Vec<String> {
    let first = variables.iter().map(|v| format!("h1_{v}"));
    let peak = variables.iter().map(|v| format!("max_abs_{v}"));
    first.chain(peak).collect()
}

/// The quantities of [`names`] for the orbit `y` on `disc`, in that order.
pub(super) fn describe(disc: &Discretisation, y: &[f64]) -> Vec<f64> {
    let mut values = first_harmonic_amplitudes(disc, y);
    let (max, min) = extremes(disc, y, 0, &mut |_: &[f64], _: &mut [f64]| {});
    values.extend(max.iter().zip(&min).map(|(a, b)| a.abs().max(b.abs())));
    values
}

/// `2 |integral_0^1 u_c(s) e^(-2 pi i s) ds|` for each component `c`: the amplitude `A`
/// of `A cos(w t + phi)`, the part of `x_c(t)` at the forcing frequency `w = 2 pi / T`.
/// Gauss quadrature on each mesh interval at the collocation points.
pub(super) fn first_harmonic_amplitudes(disc: &Discretisation, y: &[f64]) -> Vec<f64> {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let mut cosine = vec![0.0; n];
    let mut sine = vec![0.0; n];
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for k in 0..m {
            let s = disc.mesh[j] + h * disc.basis.gauss[k];
            let w = h * disc.basis.gauss_weights[k];
            let (sin, cos) = (2.0 * PI * s).sin_cos();
            let values = &disc.basis.values[k * q..(k + 1) * q];
            for c in 0..n {
                let u: f64 = (0..q).map(|i| values[i] * y[(j * m + i) * n + c]).sum();
                cosine[c] += w * u * cos;
                sine[c] += w * u * sin;
            }
        }
    }
    cosine
        .iter()
        .zip(&sine)
        .map(|(a, b)| 2.0 * a.hypot(*b))
        .collect()
}
