//! Floquet multipliers of a harmonic-balance response by Hill's method.
//!
//! A perturbation `e^(s t) p(t)` with `p` of the response's period `P` solves the
//! variational equation when `s p + p' = f_x(t) p`; on the retained harmonics that is the
//! eigenvalue problem of the Hill matrix `-R_c = G - D(nu)` (the Jacobian of the
//! harmonic-balance residual in the coefficients, negated). Its spectrum holds each
//! Floquet exponent `s` with its copies `s + i k nu`, accurate near the centre of the
//! truncation. The `n` physical exponents are taken with the smallest `|Im s|`, counted
//! by a rule that keeps conjugate pairs together: real ones count once, a pair
//! `Re s +- i Im s` with `0 < Im s < nu / 2` twice, and an exponent on `Im s = nu / 2` (a
//! negative real multiplier, whose copy is its own conjugate) once. The multipliers are
//! `exp(s P)`.

use nalgebra::{Complex, DMatrix};

use crate::cycles::floquet::Multipliers;
use crate::linalg::eigenvalues;

/// Exponents whose imaginary part is within this fraction of `nu` of `0` (of `nu / 2`)
/// count as real (as on the half-frequency line): far above the eigenvalues' rounding
/// error, far below any resolved frequency.
const LINE_TOLERANCE: f64 = 1e-7;

/// How an exponent of the Hill spectrum counts among the `n` physical ones.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Line {
    /// On the real axis: one positive real multiplier.
    Real,
    /// Strictly between the lines: the exponent and its conjugate, a complex pair.
    Pair,
    /// On `Im s = nu / 2`: one negative real multiplier.
    Half,
}

/// The `n` multipliers of the response of period `period` (fundamental frequency
/// `nu = 2 pi / period`) from its Hill matrix `hill` (square, `n (2 H + 1)`); `None` when
/// the eigenvalues fail or the central exponents do not count up to `n`.
pub(super) fn multipliers(hill: &DMatrix<f64>, n: usize, period: f64) -> Option<Multipliers> {
    let exponents = eigenvalues(hill.as_slice(), hill.nrows()).ok()?;
    let nu = 2.0 * std::f64::consts::PI / period;
    let tol = LINE_TOLERANCE * nu;
    let mut central: Vec<(Complex<f64>, Line)> = exponents
        .into_iter()
        .filter_map(|s| {
            let line = if s.im.abs() <= tol {
                Line::Real
            } else if (s.im - 0.5 * nu).abs() <= tol {
                Line::Half
            } else if s.im > 0.0 && s.im < 0.5 * nu {
                Line::Pair
            } else {
                return None;
            };
            Some((s, line))
        })
        .collect();
    central.sort_by(|a, b| a.0.im.abs().total_cmp(&b.0.im.abs()));
    let mut values = Vec::with_capacity(n);
    for (s, line) in central {
        if values.len() == n {
            break;
        }
        match line {
            Line::Real => values.push(Complex::new((s.re * period).exp(), 0.0)),
            Line::Half => values.push(Complex::new(-(s.re * period).exp(), 0.0)),
            Line::Pair if values.len() + 2 <= n => {
                let mu = (s * period).exp();
                values.push(mu);
                values.push(mu.conj());
            }
            Line::Pair => return None,
        }
    }
    (values.len() == n)
        .then(|| Multipliers::of_response(values))
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hill matrix of a constant `n x n` Jacobian `a`: block diagonal in the
    /// harmonics, `a` on the mean and `[[a, -k nu], [k nu, a]]` on harmonic `k`.
    fn constant_hill(a: &DMatrix<f64>, harmonics: usize, nu: f64) -> DMatrix<f64> {
        let n = a.nrows();
        let m = n * (2 * harmonics + 1);
        let mut hill = DMatrix::zeros(m, m);
        for block in 0..2 * harmonics + 1 {
            hill.view_mut((block * n, block * n), (n, n)).copy_from(a);
        }
        for k in 1..=harmonics {
            let (ca, cb) = ((2 * k - 1) * n, 2 * k * n);
            for i in 0..n {
                // -D(nu): a_k' row gets -k nu b_k, b_k' row +k nu a_k.
                hill[(ca + i, cb + i)] = -(k as f64) * nu;
                hill[(cb + i, ca + i)] = k as f64 * nu;
            }
        }
        hill
    }

    /// For a constant Jacobian the multipliers are the eigenvalues of `exp(a P)`: a
    /// complex pair, two real ones, two negative real ones (exponents on `nu / 2`).
    #[test]
    fn constant_jacobians_give_the_exponential() {
        let period = 2.0;
        let nu = std::f64::consts::PI;
        let cases: Vec<(DMatrix<f64>, Vec<Complex<f64>>)> = vec![
            (
                DMatrix::from_row_slice(2, 2, &[-0.1, 1.2, -1.2, -0.1]),
                vec![
                    (Complex::new(-0.1, 1.2) * period).exp(),
                    (Complex::new(-0.1, -1.2) * period).exp(),
                ],
            ),
            (
                DMatrix::from_row_slice(2, 2, &[-0.3, 0.0, 0.0, 0.2]),
                vec![
                    Complex::new((0.2f64 * period).exp(), 0.0),
                    Complex::new((-0.3f64 * period).exp(), 0.0),
                ],
            ),
            (
                // Exponents -0.1 +- i nu/2 and -0.4 +- i nu/2: both multipliers negative.
                DMatrix::from_row_slice(
                    4,
                    4,
                    &[
                        -0.1,
                        0.5 * nu,
                        0.0,
                        0.0,
                        -0.5 * nu,
                        -0.1,
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                        -0.4,
                        0.5 * nu,
                        0.0,
                        0.0,
                        -0.5 * nu,
                        -0.4,
                    ],
                ),
                vec![
                    Complex::new(-(-0.1f64 * period).exp(), 0.0),
                    Complex::new(-(-0.4f64 * period).exp(), 0.0),
                ],
            ),
        ];
        for (a, expected) in cases {
            let hill = constant_hill(&a, 4, nu);
            let got = multipliers(&hill, a.nrows(), period).unwrap();
            let mut expected = Multipliers::of_response(expected).unwrap().values;
            if a.nrows() == 4 {
                // The degenerate pairs count twice: each negative multiplier is double.
                expected = vec![expected[0], expected[0], expected[1], expected[1]];
            }
            assert_eq!(got.values.len(), expected.len());
            for (g, e) in got.values.iter().zip(&expected) {
                assert!((g - e).norm() < 1e-12, "{g} vs {e}");
            }
        }
    }
}
