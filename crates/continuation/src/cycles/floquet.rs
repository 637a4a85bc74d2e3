//! Floquet multipliers of a periodic orbit from the monodromy matrix of the condensed
//! collocation system, stability, and the test functions of the cycle bifurcations.

use nalgebra::Complex;

use crate::linalg::eigenvalues;

/// The multipliers of one orbit, with the trivial one identified.
#[derive(Clone, Debug, PartialEq)]
pub struct Multipliers {
    /// All `n` multipliers, sorted by decreasing real part.
    pub values: Vec<Complex<f64>>,
    /// Index of the multiplier closest to 1 (the trivial multiplier of an autonomous
    /// system, 1 up to the discretisation error).
    pub trivial: usize,
}

impl Multipliers {
    /// The eigenvalues of the column-major `n x n` monodromy matrix.
    pub fn from_monodromy(monodromy: &[f64], n: usize) -> Option<Self> {
        let values = eigenvalues(monodromy, n).ok()?;
        let trivial = (0..values.len()).min_by(|&a, &b| {
            let da = (values[a] - 1.0).norm();
            let db = (values[b] - 1.0).norm();
            da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
        })?;
        Some(Multipliers { values, trivial })
    }

    /// `|mu_trivial - 1|`, a measure of the discretisation error.
    pub fn trivial_error(&self) -> f64 {
        (self.values[self.trivial] - 1.0).norm()
    }

    /// The non-trivial multipliers.
    pub fn nontrivial(&self) -> impl Iterator<Item = Complex<f64>> + '_ {
        self.values
            .iter()
            .enumerate()
            .filter(move |(i, _)| *i != self.trivial)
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
        self.values.iter().map(|z| [z.re, z.im]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_functions_change_sign_where_multipliers_cross() {
        // Diagonal monodromy diag(1, -0.9, 0.5): stable, PD test positive.
        let m = |a: f64| [1.0, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, 0.5];
        let before = Multipliers::from_monodromy(&m(-0.9), 3).unwrap();
        let after = Multipliers::from_monodromy(&m(-1.1), 3).unwrap();
        assert_eq!(before.values[before.trivial], Complex::new(1.0, 0.0));
        assert!(before.period_doubling_test() > 0.0 && after.period_doubling_test() < 0.0);
        assert_eq!((before.unstable(), after.unstable()), (0, 1));
        // A rotation by 1 rad scaled by r beside the trivial multiplier: NS at r = 1.
        let rot = |r: f64| {
            let (c, s) = (r * 1f64.cos(), r * 1f64.sin());
            [1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c]
        };
        let inside = Multipliers::from_monodromy(&rot(0.95), 3).unwrap();
        let outside = Multipliers::from_monodromy(&rot(1.05), 3).unwrap();
        let (a, b) = (
            inside.neimark_sacker_test().unwrap(),
            outside.neimark_sacker_test().unwrap(),
        );
        assert!(a < 0.0 && b > 0.0, "{a} {b}");
        assert!(Multipliers::from_monodromy(&rot(1.0), 3)
            .unwrap()
            .has_unit_complex_pair(1e-9));
        assert!(inside.period_doubling_test() > 0.0);
        // A huge real multiplier changing sign flips the PD test without any -1.
        let pole = |a: f64| [1.0, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, 0.5];
        let (a, b) = (
            Multipliers::from_monodromy(&pole(1e9), 3).unwrap(),
            Multipliers::from_monodromy(&pole(-1e9), 3).unwrap(),
        );
        assert!(a.period_doubling_test() > 0.0 && b.period_doubling_test() < 0.0);
        assert!(!b.has_multiplier_near(-1.0, 1e-6));
        assert!(Multipliers::from_monodromy(&m(-1.0), 3)
            .unwrap()
            .has_multiplier_near(-1.0, 1e-12));
    }
}
