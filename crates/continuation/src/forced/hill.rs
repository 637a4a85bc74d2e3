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
//!
//! The full spectrum costs a dense eigenvalue problem of size `n (2 H + 1)` at every
//! point, while only the `n` central exponents are wanted. [`central_multipliers`] finds
//! them first by shift-invert subspace iteration at `s = 0`: the central copy of an
//! exponent is its copy nearest the real axis, so where the exponents' real parts are
//! small beside `nu / 2` the `n` eigenvalues of the Hill matrix nearest `0` are the
//! central ones and span a real invariant subspace, which the iteration converges to at
//! the rate `|s_n| / |s_(n+1)|` (started from the previous point's subspace, a few
//! iterations). The subspace is accepted when its residual is at rounding level and each
//! of its `n` Ritz values is central; otherwise (a strongly damped mode, a negative
//! multiplier, whose two copies `Re s +- i nu / 2` are equally near `0`, slow
//! convergence) the dense spectrum decides as before.

use nalgebra::{Complex, DMatrix, DMatrixView};

use crate::cycles::floquet::Multipliers;
use crate::linalg::eigenvalues;

/// Exponents whose imaginary part is within this fraction of `nu` of `0` (of `nu / 2`)
/// count as real (as on the half-frequency line): far above the eigenvalues' rounding
/// error, far below any resolved frequency.
const LINE_TOLERANCE: f64 = 1e-7;

/// Subspace iterations allowed before the dense spectrum decides.
const SUBSPACE_ITERATIONS: usize = 12;

/// The subspace is invariant when `|H V - V (V^T H V)|_F` is at most this times
/// `|H|_F`: rounding level for the Hill matrices of harmonic balance.
const SUBSPACE_RESIDUAL: f64 = 1e-13;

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
    physical(exponents, n, period)
}

/// The multipliers of [`multipliers`] and a basis of the central invariant subspace of
/// the Hill matrix `-jacobian` (`m x m`, `m = n (2 H + 1)`), by shift-invert subspace
/// iteration from `start` (the previous point's basis, or the constant harmonic's
/// coordinates); `solve` overwrites the columns of `x` by `(-jacobian)^-1 x` and returns
/// `false` when it cannot. Where the subspace is not accepted (see the module's note) the dense
/// spectrum of the Hill matrix gives the multipliers, and the basis is `None`.
pub(super) fn central_multipliers(
    jacobian: DMatrixView<'_, f64>,
    n: usize,
    period: f64,
    start: Option<&DMatrix<f64>>,
    solve: impl FnMut(&mut DMatrix<f64>) -> bool,
) -> (Option<Multipliers>, Option<DMatrix<f64>>) {
    if let Some((multipliers, basis)) = subspace(jacobian, n, period, start, solve) {
        return (Some(multipliers), Some(basis));
    }
    let hill = -jacobian.clone_owned();
    (multipliers(&hill, n, period), None)
}

/// The shift-invert subspace iteration of [`central_multipliers`]; `None` where it is
/// not accepted.
fn subspace(
    jacobian: DMatrixView<'_, f64>,
    n: usize,
    period: f64,
    start: Option<&DMatrix<f64>>,
    mut solve: impl FnMut(&mut DMatrix<f64>) -> bool,
) -> Option<(Multipliers, DMatrix<f64>)> {
    let m = jacobian.nrows();
    if n == 0 || m < n {
        return None;
    }
    let mut basis = match start {
        Some(b) if b.shape() == (m, n) => b.clone(),
        _ => constant_harmonic(m, n),
    };
    orthonormalise(&mut basis)?;
    let scale = jacobian.norm();
    for _ in 0..SUBSPACE_ITERATIONS {
        if !solve(&mut basis) {
            return None;
        }
        orthonormalise(&mut basis)?;
        // H V = -J V and the Rayleigh quotient B = V^T H V.
        let image = -(jacobian * &basis);
        let quotient = basis.transpose() * &image;
        let residual = (image - &basis * &quotient).norm();
        if !residual.is_finite() {
            return None;
        }
        if residual <= SUBSPACE_RESIDUAL * scale {
            let ritz = eigenvalues(quotient.as_slice(), n).ok()?;
            let nu = 2.0 * std::f64::consts::PI / period;
            let tol = LINE_TOLERANCE * nu;
            // Every Ritz value must be a central exponent off the half-frequency line.
            let central = ritz.iter().all(|s| s.im.abs() < 0.5 * nu - tol);
            return central
                .then(|| physical(ritz, n, period))
                .flatten()
                .map(|multipliers| (multipliers, basis));
        }
    }
    None
}

/// The coordinates of the constant harmonic (the first `n` unknowns), each with a small
/// share of every other unknown so that no eigenvector of the Hill matrix is missed.
fn constant_harmonic(m: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(m, n, |r, c| {
        let share = 1e-2 * (1.0 + ((r * n + c) as f64 * 0.618_033_988_749_895).fract());
        if r == c {
            1.0
        } else {
            share
        }
    })
}

/// Orthonormalises the columns of `basis` in place (Gram-Schmidt applied twice);
/// `None` when they are (numerically) dependent.
fn orthonormalise(basis: &mut DMatrix<f64>) -> Option<()> {
    let m = basis.nrows();
    let data = basis.as_mut_slice();
    for c in 0..data.len() / m.max(1) {
        let (done, rest) = data.split_at_mut(c * m);
        let column = &mut rest[..m];
        for _ in 0..2 {
            for previous in done.chunks_exact(m) {
                let projection: f64 = previous.iter().zip(column.iter()).map(|(a, b)| a * b).sum();
                for (x, p) in column.iter_mut().zip(previous) {
                    *x -= projection * p;
                }
            }
        }
        let norm = column.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        column.iter_mut().for_each(|x| *x /= norm);
    }
    Some(())
}

/// The `n` physical multipliers over `period` from the Hill exponents `exponents` (the
/// whole spectrum, or the Ritz values of the central subspace) by the counting rule of
/// the module.
fn physical(exponents: Vec<Complex<f64>>, n: usize, period: f64) -> Option<Multipliers> {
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

#[cfg(test)]
mod subspace_tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::eval::Evaluator;
    use crate::forced::galerkin::Galerkin;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// The damped Mathieu equation `x'' + 0.1 x' + (1 + 0.4 cos(w t)) x = 0`, period
    /// `2 pi / w`: its Hill matrix is the Jacobian of the harmonic-balance equations.
    struct Mathieu(ProblemInfo);

    impl Problem for Mathieu {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            self.rhs_at(x, S::from(0.0), p, f);
        }
        fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
            f[0] = x[1];
            f[1] = -x[1] * 0.1 - x[0] * ((p[0] * t).cos() * 0.4 + 1.0);
        }
        fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
            Some(p[0].recip() * (2.0 * PI))
        }
    }

    /// The Jacobian of the harmonic-balance equations in the coefficients at `w`.
    fn jacobian(w: f64, harmonics: usize) -> (DMatrix<f64>, f64) {
        let problem = Mathieu(ProblemInfo {
            name: "mathieu".into(),
            description: String::new(),
            variables: vec!["x".into(), "v".into()],
            parameters: vec![Parameter::new("w", w, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        });
        let mut eval = Evaluator::new(&problem, &[w], 0);
        let mut galerkin = Galerkin::new(2, harmonics, 1);
        let mut z = vec![0.0; galerkin.unknowns()];
        z[galerkin.unknowns() - 1] = w;
        let lin = galerkin.linearise(&mut eval, &z).unwrap();
        let m = galerkin.aft.coefficients();
        (lin.matrix.view((0, 0), (m, m)).clone_owned(), lin.period)
    }

    /// Where the subspace is accepted its multipliers are the dense spectrum's to 1e-12;
    /// in the first instability tongue (`w` near 2: negative real multipliers) it is not
    /// accepted and the dense spectrum decides; a warm start from the previous `w`
    /// reaches the same multipliers.
    #[test]
    fn the_central_subspace_gives_the_dense_spectrums_multipliers() {
        let mut accepted = 0;
        let mut rejected_in_tongue = 0;
        let mut previous: Option<DMatrix<f64>> = None;
        for k in 0..40 {
            let w = 0.6 + 0.04 * k as f64;
            let (jacobian, period) = jacobian(w, 6);
            let dense = multipliers(&(-&jacobian), 2, period).unwrap();
            let lu = (-&jacobian).lu();
            let solve = |x: &mut DMatrix<f64>| lu.solve_mut(x);
            let (got, basis) =
                central_multipliers(jacobian.as_view(), 2, period, previous.as_ref(), solve);
            let got = got.unwrap();
            for (g, d) in got.values.iter().zip(&dense.values) {
                assert!((g - d).norm() < 1e-11, "w {w}: {g} vs {d}");
            }
            let negative = dense.values.iter().all(|m| m.re < 0.0 && m.im == 0.0);
            match &basis {
                Some(_) => accepted += 1,
                None if negative => rejected_in_tongue += 1,
                None => {}
            }
            previous = basis.or(previous);
        }
        assert!(accepted >= 3, "accepted at {accepted} of 40");
        assert!(rejected_in_tongue >= 1, "the tongue was not met");
    }
}
