//! Floquet multipliers of a periodic orbit from the monodromy matrix of the condensed
//! collocation system, stability, and the test functions of the cycle bifurcations.

use nalgebra::{Complex, DMatrix};

use super::periodic_schur::product_eigenvalues;
use crate::branch::complex_pairs;
use crate::linalg::eigenvalues;

/// The monodromy matrix of a discretised cycle as the product of its interval transfer
/// matrices, `factors[N-1] ... factors[0]`, never multiplied out for the multipliers.
#[derive(Clone, Debug, PartialEq)]
pub struct Monodromy {
    factors: Vec<DMatrix<f64>>,
}

impl Monodromy {
    /// The product of `factors`, the first applied first. All must be `n x n`, `n >= 1`.
    pub fn from_factors(factors: Vec<DMatrix<f64>>) -> Self {
        Monodromy { factors }
    }

    /// The dimension `n`.
    pub fn dim(&self) -> usize {
        self.factors.first().map_or(0, |f| f.nrows())
    }

    /// The product itself (for an eigenvector; its eigenvalues are less accurate than
    /// [`Multipliers::from_monodromy`]'s).
    pub fn matrix(&self) -> DMatrix<f64> {
        let n = self.dim();
        self.factors
            .iter()
            .fold(DMatrix::identity(n, n), |p, f| f * p)
    }
}

/// The multipliers of one orbit, with the trivial one identified on a cycle of an
/// autonomous system.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers {
    /// All `n` multipliers, sorted by decreasing real part.
    pub values: Vec<Complex<f64>>,
    /// Index of the multiplier closest to 1 (the trivial multiplier of an autonomous
    /// system, 1 up to the discretisation error); `None` for the response of a forced
    /// system, which has no trivial multiplier.
    pub trivial: Option<usize>,
}

impl Multipliers {
    /// The eigenvalues of the monodromy matrix, by the periodic QR algorithm on its
    /// factors (the eigenvalues of the explicit product if that fails to converge),
    /// sorted by decreasing real part; `None` if any is not finite.
    pub fn from_monodromy(monodromy: &Monodromy) -> Option<Self> {
        let mut multipliers = Self::without_trivial(monodromy)?;
        let values = &multipliers.values;
        multipliers.trivial = (0..values.len()).min_by(|&a, &b| {
            let da = (values[a] - 1.0).norm();
            let db = (values[b] - 1.0).norm();
            da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
        });
        multipliers.trivial.is_some().then_some(multipliers)
    }

    /// The multipliers of a forced response (none of them trivial), computed and sorted
    /// as by [`from_monodromy`](Self::from_monodromy).
    pub fn without_trivial(monodromy: &Monodromy) -> Option<Self> {
        let values = match product_eigenvalues(&monodromy.factors) {
            Some(values) => values,
            None => eigenvalues(monodromy.matrix().as_slice(), monodromy.dim()).ok()?,
        };
        Self::of_response(values)
    }

    /// The multipliers `values` of a forced response computed another way (harmonic
    /// balance), sorted as by [`from_monodromy`](Self::from_monodromy); `None` if any is
    /// not finite.
    pub fn of_response(mut values: Vec<Complex<f64>>) -> Option<Self> {
        if values
            .iter()
            .any(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            return None;
        }
        values.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
        Some(Multipliers {
            values,
            trivial: None,
        })
    }

    /// `|mu_trivial - 1|`, a measure of the discretisation error (`None` without a
    /// trivial multiplier).
    pub fn trivial_error(&self) -> Option<f64> {
        self.trivial.map(|k| (self.values[k] - 1.0).norm())
    }

    /// The non-trivial multipliers (all of them for a forced response).
    pub fn nontrivial(&self) -> impl Iterator<Item = Complex<f64>> + '_ {
        self.values
            .iter()
            .enumerate()
            .filter(move |(i, _)| Some(*i) != self.trivial)
            .map(|(_, v)| *v)
    }

    /// Number of non-trivial multipliers outside the unit circle.
    pub fn unstable(&self) -> usize {
        self.nontrivial().filter(|mu| mu.norm() > 1.0).count()
    }

    /// Period-doubling test `Re prod (mu_i + 1)`: changes sign when a real multiplier
    /// crosses -1 (complex pairs contribute `|mu + 1|^2 > 0`).
    pub fn period_doubling_test(&self) -> f64 {
        self.values
            .iter()
            .fold(Complex::new(1.0, 0.0), |p, mu| p * (mu + 1.0))
            .re
    }

    /// Neimark-Sacker test `Re prod_{i<j} (mu_i mu_j - 1)` over the non-trivial
    /// multipliers: changes sign when a complex pair crosses the unit circle (and at
    /// neutral saddle cycles, real `mu_i mu_j = 1`, which the caller discards). `None`
    /// with fewer than two non-trivial multipliers.
    pub fn neimark_sacker_test(&self) -> Option<f64> {
        let mus: Vec<Complex<f64>> = self.nontrivial().collect();
        if mus.len() < 2 {
            return None;
        }
        let mut p = Complex::new(1.0, 0.0);
        for i in 0..mus.len() {
            for j in i + 1..mus.len() {
                p *= mus[i] * mus[j] - 1.0;
            }
        }
        Some(p.re)
    }

    /// Whether a complex pair lies on the unit circle within `tol` (a true
    /// Neimark-Sacker point rather than a neutral saddle cycle).
    pub fn has_unit_complex_pair(&self, tol: f64) -> bool {
        self.nontrivial()
            .any(|mu| mu.im.abs() > tol && (mu.norm() - 1.0).abs() < tol.max(1e-6))
    }

    /// Whether a multiplier lies within `tol` of `value`.
    pub fn has_multiplier_near(&self, value: f64, tol: f64) -> bool {
        self.values.iter().any(|mu| (mu - value).norm() < tol)
    }

    /// The multipliers as `[re, im]` pairs.
    pub fn pairs(&self) -> Vec<[f64; 2]> {
        complex_pairs(&self.values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The multipliers of one explicit column-major `n x n` matrix.
    fn of(m: &[f64], n: usize) -> Option<Multipliers> {
        Multipliers::from_monodromy(&Monodromy::from_factors(vec![DMatrix::from_column_slice(
            n, n, m,
        )]))
    }

    #[test]
    fn test_functions_change_sign_where_multipliers_cross() {
        // Diagonal monodromy diag(1, -0.9, 0.5): stable, PD test positive.
        let m = |a: f64| [1.0, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, 0.5];
        let before = of(&m(-0.9), 3).unwrap();
        let after = of(&m(-1.1), 3).unwrap();
        assert_eq!(
            before.values[before.trivial.unwrap()],
            Complex::new(1.0, 0.0)
        );
        assert!(before.period_doubling_test() > 0.0 && after.period_doubling_test() < 0.0);
        assert_eq!((before.unstable(), after.unstable()), (0, 1));
        // A rotation by 1 rad scaled by r beside the trivial multiplier: NS at r = 1.
        let rot = |r: f64| {
            let (c, s) = (r * 1f64.cos(), r * 1f64.sin());
            [1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c]
        };
        let inside = of(&rot(0.95), 3).unwrap();
        let outside = of(&rot(1.05), 3).unwrap();
        let (a, b) = (
            inside.neimark_sacker_test().unwrap(),
            outside.neimark_sacker_test().unwrap(),
        );
        assert!(a < 0.0 && b > 0.0, "{a} {b}");
        assert!(of(&rot(1.0), 3).unwrap().has_unit_complex_pair(1e-9));
        assert!(inside.period_doubling_test() > 0.0);
        // A huge real multiplier changing sign flips the PD test without any -1.
        let pole = |a: f64| [1.0, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, 0.5];
        let (a, b) = (of(&pole(1e9), 3).unwrap(), of(&pole(-1e9), 3).unwrap());
        assert!(a.period_doubling_test() > 0.0 && b.period_doubling_test() < 0.0);
        assert!(!b.has_multiplier_near(-1.0, 1e-6));
        assert!(of(&m(-1.0), 3).unwrap().has_multiplier_near(-1.0, 1e-12));
    }
}
