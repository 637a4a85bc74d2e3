//! The derived quantities of a forced response: the amplitude of each variable's first
//! harmonic at the forcing frequency, its largest absolute value along the orbit, and the
//! amplitudes and phases of the harmonics the problem declares ([`ResponseHarmonic`]) at
//! multiples of the forcing frequency.

use std::f64::consts::TAU;

use crate::cycles::collocation::Discretisation;
use crate::cycles::trace::extremes;
use crate::problem::ResponseHarmonic;

/// Names of the quantities [`describe`] computes, for the variables `variables` and the
/// declared harmonics `declared`: `h1_<v>` (first-harmonic amplitude) for each variable,
/// then `max_abs_<v>` for each, then each declared harmonic's amplitude under its name,
/// then its phase as `<name>_phase` (radians: the harmonic is `A cos(k w t - phase)`, `w`
/// the forcing frequency and `t = 0` the forcing's phase origin, so that `(A cos phase, A
/// sin phase)` are the coefficients of `cos(k w t)` and `sin(k w t)`).
pub(super) fn names(variables: &[String], declared: &[ResponseHarmonic]) -> Vec<String> {
    let first = variables.iter().map(|v| format!("h1_{v}"));
    let peak = variables.iter().map(|v| format!("max_abs_{v}"));
    let extra = declared.iter().map(|h| h.name.clone());
    let phases = declared.iter().map(|h| format!("{}_phase", h.name));
    first.chain(peak).chain(extra).chain(phases).collect()
}

/// The quantities of [`names`] for the orbit `y` on `disc`, in that order.
pub(super) fn describe(
    disc: &Discretisation,
    y: &[f64],
    declared: &[ResponseHarmonic],
) -> Vec<f64> {
    let mut values: Vec<f64> = harmonic(disc, y, 1)
        .iter()
        .map(|(p, q)| p.hypot(*q))
        .collect();
    let (max, min) = extremes(disc, y, 0, &mut |_: &[f64], _: &mut [f64]| {});
    values.extend(max.iter().zip(&min).map(|(a, b)| a.abs().max(b.abs())));
    let declared: Vec<(f64, f64)> = declared
        .iter()
        .map(|h| harmonic(disc, y, h.multiple)[h.variable])
        .collect();
    values.extend(declared.iter().map(|(p, q)| p.hypot(*q)));
    values.extend(declared.iter().map(|(p, q)| q.atan2(*p)));
    values
}

/// The coefficients `(p, q)` of `u_c(s) ~ p cos(2 pi k s) + q sin(2 pi k s)` on `[0, 1]`
/// for each component `c`, `p = 2 integral_0^1 u_c cos(2 pi k s) ds` and `q` likewise with
/// the sine: the part of `x_c(t)` at `k` times the forcing frequency `w = 2 pi / T`
/// (`s = t / T`), with amplitude `sqrt(p^2 + q^2)` and phase `atan2(q, p)`. Gauss
/// quadrature on each mesh interval at the collocation points (exact for the polynomial
/// pieces up to the quadrature's order times the trigonometric weight's resolution).
pub(super) fn harmonic(disc: &Discretisation, y: &[f64], k: usize) -> Vec<(f64, f64)> {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let mut cosine = vec![0.0; n];
    let mut sine = vec![0.0; n];
    let frequency = TAU * k as f64;
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for i in 0..m {
            let s = disc.mesh[j] + h * disc.basis.gauss[i];
            let w = h * disc.basis.gauss_weights[i];
            let (sin, cos) = (frequency * s).sin_cos();
            let values = &disc.basis.values[i * q..(i + 1) * q];
            for c in 0..n {
                let u: f64 = (0..q).map(|l| values[l] * y[(j * m + l) * n + c]).sum();
                cosine[c] += w * u * cos;
                sine[c] += w * u * sin;
            }
        }
    }
    cosine
        .iter()
        .zip(&sine)
        .map(|(a, b)| (2.0 * a, 2.0 * b))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x(s) = 0.5 + 0.3 cos(2 pi 3 s) - 0.7 sin(2 pi 3 s) + 0.2 sin(2 pi 9 s)` in component 1
    /// of 2 (component 0 zero), sampled at the nodes: each harmonic is recovered to the
    /// interpolation error of the piecewise polynomials (measured 3.8e-8 at k = 9), and the others are absent.
    #[test]
    fn harmonic_k_recovers_the_coefficients_of_a_trigonometric_polynomial() {
        let disc = Discretisation::uniform(2, 60, 5);
        let mut y = vec![0.0; disc.unknowns()];
        let tau = TAU;
        for k in 0..disc.nodes() {
            let s = disc.node_time(k);
            y[2 * k + 1] = 0.5 + 0.3 * (3.0 * tau * s).cos() - 0.7 * (3.0 * tau * s).sin()
                + 0.2 * (9.0 * tau * s).sin();
        }
        let close =
            |(p, q): (f64, f64), (a, b): (f64, f64)| (p - a).abs() < 1e-7 && (q - b).abs() < 1e-7;
        for (k, want) in [
            (1, (0.0, 0.0)),
            (3, (0.3, -0.7)),
            (5, (0.0, 0.0)),
            (9, (0.0, 0.2)),
        ] {
            let got = harmonic(&disc, &y, k);
            assert!(close(got[1], want), "k = {k}: {:?} vs {want:?}", got[1]);
            assert!(close(got[0], (0.0, 0.0)), "k = {k}: {:?}", got[0]);
        }
        let declared = [ResponseHarmonic {
            name: "a".into(),
            variable: 1,
            multiple: 3,
        }];
        let names = names(&["x".into(), "v".into()], &declared);
        assert_eq!(
            names,
            ["h1_x", "h1_v", "max_abs_x", "max_abs_v", "a", "a_phase"]
        );
        let values = describe(&disc, &y, &declared);
        assert!(
            (values[4] - 0.3f64.hypot(0.7)).abs() < 1e-7,
            "{}",
            values[4]
        );
        // 0.3 cos - 0.7 sin = A cos(3 w t - phase), phase = atan2(-0.7, 0.3).
        assert!(
            (values[5] - (-0.7f64).atan2(0.3)).abs() < 1e-6,
            "{}",
            values[5]
        );
    }
}
