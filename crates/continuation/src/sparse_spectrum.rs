//! Stability of large sparse systems: the eigenvalues of `f_x` of largest real part, from
//! shift-and-invert [Arnoldi](crate::arnoldi) on faer's sparse LU of `f_x - s I`, with the
//! window of eigenvalues widened until it decides how many lie in the right half-plane.
//!
//! The shift is `s = 0` (the imaginary axis), or [`FALLBACK_SHIFT`] times the largest entry
//! of `f_x` right of it when `f_x` itself is singular to rounding (exactly at a fold). The
//! `window` eigenvalues nearest the shift are those of largest real part among the
//! eigenvalues within the disc they span around it; an eigenvalue with a positive real
//! part outside that disc (far up the imaginary axis) is not seen. The window is doubled
//! while every eigenvalue found has a positive real part, since then the disc may hold
//! no stable eigenvalue at all and the count is open.

use nalgebra::Complex;

use crate::arnoldi::{nearest_eigenvalues, ArnoldiError};
use crate::linalg::count_unstable;
use crate::sparse_lu::{SparseLu, Variant};
use crate::sparsity::Pattern;

/// Residual tolerance of the Ritz pairs of `(f_x - s I)^{-1}`, relative to the Ritz value.
pub const EIGENVALUE_TOLERANCE: f64 = 1e-12;

/// The shift used where `f_x` is singular, relative to the largest entry of `f_x`.
pub const FALLBACK_SHIFT: f64 = 1e-8;

/// The eigenvalues of `f_x` nearest the imaginary axis at a point, and the window asked for.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Spectrum {
    /// At least `window` eigenvalues, nearest the shift first.
    pub eigenvalues: Vec<Complex<f64>>,
    /// How many eigenvalues were asked for.
    pub window: usize,
}

impl Spectrum {
    /// Eigenvalues with a positive real part.
    pub fn unstable(&self) -> usize {
        count_unstable(&self.eigenvalues)
    }
}

/// The sparse matrix `f_x - s I` (structure: `f_x`'s pattern with the diagonal) and the
/// symbolic analysis of its LU, done once.
pub(crate) struct ShiftedJacobian {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// Position in `values` of each entry of `f_x` in the pattern's order.
    from_pattern: Vec<usize>,
    /// Position in `values` of each diagonal entry.
    diagonal: Vec<usize>,
    lu: SparseLu,
    /// The shift and the entries of `f_x` of the last successful factorisation.
    factored: Option<(f64, Vec<f64>)>,
}

impl ShiftedJacobian {
    /// The structure for `f_x` of pattern `pattern`; `None` when the symbolic analysis
    /// fails (out of memory).
    pub fn new(pattern: &Pattern) -> Option<Self> {
        let n = pattern.dim();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(pattern.nnz() + n);
        let mut from_pattern = Vec::with_capacity(pattern.nnz());
        let mut diagonal = Vec::with_capacity(n);
        col_ptr.push(0);
        for j in 0..n {
            let rows = pattern.column(j);
            let mut placed = false;
            for &i in rows {
                if !placed && i >= j {
                    if i > j {
                        diagonal.push(row_idx.len());
                        row_idx.push(j);
                    }
                    placed = true;
                }
                if i == j {
                    diagonal.push(row_idx.len());
                }
                from_pattern.push(row_idx.len());
                row_idx.push(i);
            }
            if !placed {
                diagonal.push(row_idx.len());
                row_idx.push(j);
            }
            col_ptr.push(row_idx.len());
        }
        let lu = SparseLu::new(n, &col_ptr, &row_idx, Variant::Automatic)?;
        Some(ShiftedJacobian {
            n,
            values: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            from_pattern,
            diagonal,
            lu,
            factored: None,
        })
    }

    /// Factors `f_x - shift I` for the entries `fx` of `f_x` in the pattern's order,
    /// unless the last factorisation was of the same matrix; `false` when it fails.
    pub fn factor(&mut self, fx: &[f64], shift: f64) -> bool {
        if let Some((s, values)) = &self.factored {
            if *s == shift && values.as_slice() == fx {
                return true;
            }
        }
        self.factored = None;
        self.values.fill(0.0);
        for (&at, &v) in self.from_pattern.iter().zip(fx) {
            self.values[at] = v;
        }
        for &at in &self.diagonal {
            self.values[at] -= shift;
        }
        let ok = self.lu.factor(&self.col_ptr, &self.row_idx, &self.values);
        if ok {
            self.factored = Some((shift, fx.to_vec()));
        }
        ok
    }

    /// Solves `(f_x - shift I) x = b` in place with the last factorisation; `false` when
    /// `x` is not finite.
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        self.lu.solve(b)
    }

    /// At least `window` eigenvalues of `f_x` (entries `fx` in the pattern's order)
    /// nearest the shift `shift`.
    fn nearest(
        &mut self,
        fx: &[f64],
        window: usize,
        shift: f64,
    ) -> Result<Vec<Complex<f64>>, ArnoldiError> {
        if !self.factor(fx, shift) {
            return Err(ArnoldiError::Singular { shift });
        }
        let lu = &mut self.lu;
        nearest_eigenvalues(self.n, window, shift, EIGENVALUE_TOLERANCE, |x| lu.solve(x))
    }

    /// The spectrum of `f_x` (entries `fx`) near the imaginary axis: `window` eigenvalues
    /// or more, the window doubled while all found have a positive real part (up to `n`).
    pub fn spectrum(&mut self, fx: &[f64], window: usize) -> Result<Spectrum, ArnoldiError> {
        let mut window = window.clamp(1, self.n.max(1));
        loop {
            let eigenvalues = match self.nearest(fx, window, 0.0) {
                Err(ArnoldiError::Singular { .. }) => {
                    let scale = fx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    self.nearest(fx, window, FALLBACK_SHIFT * scale.max(1.0))?
                }
                other => other?,
            };
            let spectrum = Spectrum {
                eigenvalues,
                window,
            };
            if spectrum.unstable() < spectrum.eigenvalues.len() || window >= self.n {
                return Ok(spectrum);
            }
            window = (2 * window).min(self.n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigenvalues;

    /// `f_x` of a pattern with entries `value(i, j)`, in the pattern's order, and dense.
    fn entries(pattern: &Pattern, value: impl Fn(usize, usize) -> f64) -> (Vec<f64>, Vec<f64>) {
        let n = pattern.dim();
        let mut sparse = Vec::new();
        let mut dense = vec![0.0; n * n];
        for j in 0..n {
            for &i in pattern.column(j) {
                sparse.push(value(i, j));
                dense[i + j * n] = value(i, j);
            }
        }
        (sparse, dense)
    }

    #[test]
    fn the_leading_eigenvalues_match_the_dense_spectrum_with_missing_diagonals() {
        // A pentadiagonal pattern without its diagonal; its eigenvalues include complex
        // pairs on both sides of the imaginary axis.
        let n = 150;
        let mut reads = vec![Vec::new(); n];
        for (i, row) in reads.iter_mut().enumerate() {
            for j in [i.wrapping_sub(2), i.wrapping_sub(1), i + 1, i + 2] {
                if j < n {
                    row.push(j);
                }
            }
        }
        let pattern = Pattern::from_rows(n, &reads).unwrap();
        // Entries from the golden-ratio sequence: no structure that makes f_x singular.
        let value =
            |i: usize, j: usize| ((i * 7919 + j * 104_729) as f64 * 0.618_034).fract() - 0.5;
        let (fx, dense) = entries(&pattern, value);
        let mut shifted = ShiftedJacobian::new(&pattern).unwrap();
        let spectrum = shifted.spectrum(&fx, 6).unwrap();
        let all = eigenvalues(&dense, n).unwrap();
        let mut by_distance = all.clone();
        by_distance.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        let found = &spectrum.eigenvalues;
        for z in found {
            let nearest = all
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-10, "{z}: {nearest:e}");
        }
        let radius = found.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let inside = by_distance
            .iter()
            .filter(|z| z.norm() < radius - 1e-10)
            .count();
        assert!(
            inside <= found.len(),
            "{inside} eigenvalues in the disc, found {found:?}"
        );
        assert!(spectrum.unstable() < found.len(), "{found:?}");
        assert!(found.iter().any(|z| z.im != 0.0), "{found:?}");
        assert!(all.iter().any(|z| z.re > 0.0) && all.iter().any(|z| z.re < 0.0));
    }

    #[test]
    fn the_window_widens_until_a_stable_eigenvalue_is_found() {
        // Diagonal 1, 2, ..., 10 (unstable), then -100, -101, ... (stable): nearest zero
        // come the ten unstable ones, so a window of 2 must widen to 16 to see a stable one.
        let n = 60;
        let pattern = Pattern::banded(n, 0, 0);
        let value = |i: usize, _| {
            if i < 10 {
                i as f64 + 1.0
            } else {
                -100.0 - i as f64
            }
        };
        let (fx, _) = entries(&pattern, value);
        let mut shifted = ShiftedJacobian::new(&pattern).unwrap();
        let spectrum = shifted.spectrum(&fx, 2).unwrap();
        assert_eq!(spectrum.window, 16);
        assert_eq!(spectrum.unstable(), 10);
        assert!(spectrum.eigenvalues.iter().any(|z| z.re < 0.0));
    }

    #[test]
    fn a_singular_jacobian_still_gives_its_eigenvalues() {
        // The path graph's Laplacian with a zero row sum: singular, eigenvalue 0 simple.
        let n = 40;
        let pattern = Pattern::banded(n, 1, 1);
        let value = |i: usize, j: usize| match (i.abs_diff(j), i == 0 || i == n - 1) {
            (0, true) => -1.0,
            (0, false) => -2.0,
            _ => 1.0,
        };
        let (fx, _) = entries(&pattern, value);
        let mut shifted = ShiftedJacobian::new(&pattern).unwrap();
        let spectrum = shifted.spectrum(&fx, 3).unwrap();
        // Eigenvalues -4 sin^2(j pi / (2 n)), j = 0, 1, 2.
        for (j, z) in spectrum.eigenvalues.iter().enumerate() {
            let exact = -4.0
                * (j as f64 * std::f64::consts::PI / (2.0 * n as f64))
                    .sin()
                    .powi(2);
            assert!(
                (z.re - exact).abs() < 1e-12 && z.im == 0.0,
                "{j}: {z} vs {exact}"
            );
        }
        assert_eq!(spectrum.unstable(), 0);
    }
}
