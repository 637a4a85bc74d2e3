//! The saddle of a homoclinic orbit: its eigenvalues, the bases of its left invariant
//! subspaces that the projection boundary conditions use, and the saddle quantity.
//!
//! The spectral projector `P_s` onto the stable subspace `E^s` along the unstable one
//! `E^u` of `A = f_x(x0)` is `(I - sign(A)) / 2`, with the matrix sign function computed
//! by Newton's iteration `X <- (c X + (c X)^(-1)) / 2` (determinant scaling `c`), which
//! converges quadratically for a hyperbolic `A`. A vector `v` lies in `E^u` exactly when
//! `P_s v = 0`, that is when it is orthogonal to the row space of `P_s`: the left stable
//! subspace, whose orthonormal basis is read off the singular value decomposition of
//! `P_s`. Likewise for `E^s` with `P_u = I - P_s`.
//!
//! The bases are recomputed from `A` at every Newton iterate instead of being continued
//! as solutions of Riccati equations (HomCont, MATCONT): the boundary conditions
//! `Q^T (x(0) - x0) = 0` depend on the subspace only, not on the basis chosen for it
//! (another orthonormal basis `Q R` gives the same equations multiplied by the invertible
//! `R^T`), so no orientation along the curve is needed, and the subspace of a hyperbolic
//! saddle is smooth in `(x0, p)`. With `P_s = U S Q^T` (its singular value decomposition,
//! rank `r`), `Q^T = S^-1 U^T P_s`: the Newton matrix differentiates `S^-1 U^T P_s(x0, p)
//! v` with `U, S` held at the iterate, whose zero set near it is that of `P_s v`, and the
//! spectral projector is smooth in `A`, so its derivative is taken by central differences
//! of `P_s(f_x(x0 +- h, p +- h))` (see `equations`).

use nalgebra::{Complex, DMatrix};

use crate::branch::SpecialKind;

use crate::linalg::eigenvalues;

/// Newton iterations allowed for the matrix sign function.
const SIGN_ITERATIONS: usize = 100;

/// The sign iteration has converged when a step changes `X` by less than this relative
/// to `|X|` (Frobenius norms).
const SIGN_TOLERANCE: f64 = 1e-13;

/// The saddle at one point of the curve.
#[derive(Clone, Debug)]
pub(crate) struct Saddle {
    /// Eigenvalues of `f_x(x0)`, by decreasing real part.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Orthonormal basis (rows) of the left stable subspace: `x(0) - x0` in `E^u`.
    pub left_stable: Vec<Vec<f64>>,
    /// Orthonormal basis (rows) of the left unstable subspace: `x(1) - x0` in `E^s`.
    pub left_unstable: Vec<Vec<f64>>,
    /// `S^-1 U^T` of the stable projector's decomposition: `left_stable` is this times
    /// `P_s`.
    pub stable_map: DMatrix<f64>,
    /// The same for the unstable projector.
    pub unstable_map: DMatrix<f64>,
}

impl Saddle {
    /// The saddle with Jacobian `a`; `None` when `a` is not hyperbolic with eigenvalues of
    /// both signs of the real part, or the sign iteration fails.
    pub fn of(a: &DMatrix<f64>) -> Option<Saddle> {
        let n = a.nrows();
        let eigenvalues = eigenvalues(a.as_slice(), n).ok()?;
        let unstable = eigenvalues.iter().filter(|l| l.re > 0.0).count();
        let stable = eigenvalues.iter().filter(|l| l.re < 0.0).count();
        if unstable == 0 || stable == 0 || unstable + stable != n {
            return None;
        }
        let (p_stable, p_unstable) = projectors(a)?;
        let (left_stable, stable_map) = row_basis(&p_stable, stable)?;
        let (left_unstable, unstable_map) = row_basis(&p_unstable, unstable)?;
        Some(Saddle {
            left_stable,
            left_unstable,
            stable_map,
            unstable_map,
            eigenvalues,
        })
    }

    /// The saddle quantity: the real parts of the leading unstable and the leading stable
    /// eigenvalue (those nearest the imaginary axis) added; zero at a neutral saddle.
    pub fn saddle_quantity(&self) -> f64 {
        let unstable = self
            .eigenvalues
            .iter()
            .filter(|l| l.re > 0.0)
            .map(|l| l.re)
            .fold(f64::INFINITY, f64::min);
        let stable = self
            .eigenvalues
            .iter()
            .filter(|l| l.re < 0.0)
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        unstable + stable
    }

    /// The kind of a zero of the saddle quantity here: `NSS` when the leading unstable and
    /// stable eigenvalues are real, `NSF` when one of them is a complex pair, `NFF` when
    /// both are (HomCont's neutral saddle, saddle-focus and bi-focus).
    pub fn neutral_kind(&self) -> SpecialKind {
        let leading = |unstable: bool| {
            self.eigenvalues
                .iter()
                .filter(|l| (l.re > 0.0) == unstable && l.re != 0.0)
                .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
                .is_some_and(|l| l.im != 0.0)
        };
        match (leading(true), leading(false)) {
            (false, false) => SpecialKind::NSS,
            (true, true) => SpecialKind::NFF,
            _ => SpecialKind::NSF,
        }
    }

    /// The product of the eigenvalues, `det f_x(x0)`: it changes sign where a real
    /// eigenvalue passes through zero.
    pub fn determinant(&self) -> f64 {
        self.eigenvalues
            .iter()
            .fold(nalgebra::Complex::new(1.0, 0.0), |p, l| p * l)
            .re
    }

    /// The numbers of stable and unstable eigenvalues.
    pub fn split(&self) -> (usize, usize) {
        (self.left_stable.len(), self.left_unstable.len())
    }

    /// The smallest `|Re lambda|` relative to the largest `|lambda|`: how far the saddle
    /// is from losing hyperbolicity.
    pub fn hyperbolicity(&self) -> f64 {
        let smallest = self
            .eigenvalues
            .iter()
            .map(|l| l.re.abs())
            .fold(f64::INFINITY, f64::min);
        let largest = self
            .eigenvalues
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        smallest / largest.max(f64::MIN_POSITIVE)
    }
}

/// The spectral projectors `(P_s, P_u)` of a hyperbolic `a` onto its stable and unstable
/// subspaces; `None` when the sign iteration does not converge.
pub(crate) fn projectors(a: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let sign = sign(a)?;
    let identity = DMatrix::<f64>::identity(a.nrows(), a.nrows());
    Some(((&identity - &sign) * 0.5, (&identity + &sign) * 0.5))
}

/// `sign(a)` by the scaled Newton iteration; `None` when it does not converge.
fn sign(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut x = a.clone();
    for _ in 0..SIGN_ITERATIONS {
        let inverse = x.clone().try_inverse()?;
        let det = x.determinant().abs();
        let c = if det.is_finite() && det > 0.0 {
            det.powf(-1.0 / n as f64)
        } else {
            1.0
        };
        let next = (&x * c + inverse / c) * 0.5;
        let change = (&next - &x).norm();
        x = next;
        if !change.is_finite() {
            return None;
        }
        if change <= SIGN_TOLERANCE * x.norm() {
            return Some(x);
        }
    }
    None
}

/// An orthonormal basis (as rows) of the row space of the projector `p` of rank `rank`:
/// the right singular vectors `Q^T` of its `rank` largest singular values, with the map
/// `S^-1 U^T` that gives them from `p`.
fn row_basis(p: &DMatrix<f64>, rank: usize) -> Option<(Vec<Vec<f64>>, DMatrix<f64>)> {
    let svd = p.clone().svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let top = &order[..rank];
    let basis = top
        .iter()
        .map(|&i| v_t.row(i).iter().copied().collect())
        .collect();
    let mut map = DMatrix::zeros(rank, p.nrows());
    for (r, &i) in top.iter().enumerate() {
        let s = svd.singular_values[i];
        for c in 0..p.nrows() {
            map[(r, c)] = u[(c, i)] / s;
        }
    }
    Some((basis, map))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bases_annihilate_the_other_subspace_and_the_saddle_quantity_is_the_leading_sum() {
        // A = V diag(2, -0.5, -3) V^(-1) with a non-orthogonal V: E^u = span v1,
        // E^s = span(v2, v3).
        let v = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 0.5, 1.0, 1.0, 0.0, 0.3, 1.0]);
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, -0.5, -3.0]));
        let a = &v * d * v.clone().try_inverse().unwrap();
        let saddle = Saddle::of(&a).unwrap();
        assert_eq!(saddle.left_stable.len(), 2);
        assert_eq!(saddle.left_unstable.len(), 1);
        let dot = |q: &[f64], k: usize| (0..3).map(|i| q[i] * v[(i, k)]).sum::<f64>();
        for q in &saddle.left_stable {
            assert!(dot(q, 0).abs() < 1e-12, "{q:?}");
        }
        for q in &saddle.left_unstable {
            assert!(dot(q, 1).abs() < 1e-12 && dot(q, 2).abs() < 1e-12, "{q:?}");
        }
        assert!((saddle.saddle_quantity() - 1.5).abs() < 1e-12);
        assert!((saddle.hyperbolicity() - 0.5 / 3.0).abs() < 1e-12);
        // A node is no saddle.
        assert!(Saddle::of(&DMatrix::from_diagonal_element(3, 3, -1.0)).is_none());
    }

    /// The block-diagonal matrix of the unstable `1`, a real `r` and the pair `re +- i im`.
    fn blocks(r: f64, re: f64, im: f64) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(4, 4);
        a[(0, 0)] = 1.0;
        a[(1, 1)] = r;
        a[(2, 2)] = re;
        a[(3, 3)] = re;
        a[(2, 3)] = im;
        a[(3, 2)] = -im;
        a
    }

    #[test]
    fn a_neutral_saddle_is_named_by_whether_its_leading_eigenvalues_are_complex() {
        // Leading stable eigenvalue the real -1 (nearer the axis than -2 +- 5i).
        assert_eq!(
            Saddle::of(&blocks(-1.0, -2.0, 5.0)).unwrap().neutral_kind(),
            SpecialKind::NSS
        );
        // Leading stable eigenvalues the pair -1 +- 5i (nearer than the real -2).
        assert_eq!(
            Saddle::of(&blocks(-2.0, -1.0, 5.0)).unwrap().neutral_kind(),
            SpecialKind::NSF
        );
        // Both leading eigenvalues complex pairs.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 3.0, 0.0, 0.0, -3.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 2.0, 0.0, 0.0, -2.0, -1.0,
            ],
        );
        assert_eq!(Saddle::of(&a).unwrap().neutral_kind(), SpecialKind::NFF);
    }
}
