//! Small dense linear algebra on top of nalgebra: the dimension bound of the generic
//! (stack-allocated for small systems) Newton kernels, guarded eigenvalues, and complex
//! null vectors.
//!
//! nalgebra 0.35's non-symmetric Schur iteration can loop forever on some matrices
//! (companion matrices among them), so [`eigenvalues`] never calls it unbounded: it uses
//! `Schur::try_new` with an iteration cap, retries after an orthogonal similarity, and
//! falls back to faer's eigenvalue solver.

use nalgebra::{
    Complex, Const, DMatrix, DVector, DefaultAllocator, Dim, DimMin, Dyn, OMatrix, OVector, Schur,
};

/// Dimension of the extended (bordered) system: `Const<M>` for small systems (matrices on
/// the stack), `Dyn` otherwise; each knows how to solve its dense systems.
pub trait AugDim: Dim + DimMin<Self, Output = Self> {
    /// Factors `a` (partial-pivoting LU) and solves `a x = b` in place. Returns `det(a)`,
    /// or `None` when `a` is singular.
    fn solve_in_place(a: OMatrix<f64, Self, Self>, b: &mut OVector<f64, Self>) -> Option<f64>
    where
        DefaultAllocator: Storage<Self>;
}

impl<const M: usize> AugDim for Const<M>
where
    Const<M>: DimMin<Const<M>, Output = Const<M>>,
{
    fn solve_in_place(a: OMatrix<f64, Self, Self>, b: &mut OVector<f64, Self>) -> Option<f64> {
        nalgebra_solve(a, b)
    }
}

impl AugDim for Dyn {
    fn solve_in_place(a: DMatrix<f64>, b: &mut DVector<f64>) -> Option<f64> {
        #[cfg(feature = "lapack")]
        if a.nrows() >= LAPACK_MIN_DIM {
            return lapack_solve(a, b);
        }
        nalgebra_solve(a, b)
    }
}

/// Dense systems at least this large go to LAPACK when the `lapack` feature is on; below
/// it nalgebra's LU is faster (measured with `cargo bench -p continuation --features
/// lapack --bench lu`, see README).
#[cfg(feature = "lapack")]
pub const LAPACK_MIN_DIM: usize = 96;

fn nalgebra_solve<D: Dim + DimMin<D, Output = D>>(
    a: OMatrix<f64, D, D>,
    b: &mut OVector<f64, D>,
) -> Option<f64>
where
    DefaultAllocator: Storage<D>,
{
    let lu = nalgebra::LU::new(a);
    lu.solve_mut(b).then(|| lu.determinant())
}

/// LU solve by LAPACK (`dgetrf`/`dgetrs` through nalgebra-lapack); the determinant from
/// the diagonal of U and the pivot sign.
#[cfg(feature = "lapack")]
pub fn lapack_solve(a: DMatrix<f64>, b: &mut DVector<f64>) -> Option<f64> {
    let lu = nalgebra_lapack::LU::new(a);
    let u = lu.u();
    let mut det: f64 = u.diagonal().iter().product();
    for (i, &p) in lu.permutation_indices().iter().enumerate() {
        if p as usize != i + 1 {
            det = -det;
        }
    }
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut rhs = DMatrix::from_column_slice(b.len(), 1, b.as_slice());
    if !lu.solve_mut(&mut rhs) {
        return None;
    }
    b.copy_from_slice(rhs.as_slice());
    Some(det)
}

/// Re-export so the generic kernels can name their allocator bound in one place.
pub use nalgebra::allocator::Allocator;

/// Marker used in where-clauses: the allocator can build `D`-vectors and `D x D` matrices.
pub trait Storage<D: Dim>: Allocator<D, D> + Allocator<D> {}
impl<D: Dim> Storage<D> for DefaultAllocator where DefaultAllocator: Allocator<D, D> + Allocator<D> {}

/// Why eigenvalues could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "eigenvalue computation failed for a {0}x{0} matrix (non-finite entries or no convergence)"
)]
pub struct EigenError(pub usize);

/// Eigenvalues of the `n x n` column-major matrix `a`, sorted by decreasing real part
/// (then decreasing imaginary part). Closed form for `n <= 2`; from
/// [`FAER_EIGEN_MIN_DIM`] on faer first; otherwise (or if faer fails) nalgebra's Schur form
/// with a bounded iteration count, one retry after a fixed orthogonal similarity, then
/// faer.
pub fn eigenvalues(a: &[f64], n: usize) -> Result<Vec<Complex<f64>>, EigenError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(EigenError(n));
    }
    let mut ev = match n {
        0 => Vec::new(),
        1 => vec![Complex::new(a[0], 0.0)],
        2 => eigenvalues_2x2(a[0], a[2], a[1], a[3]).to_vec(),
        _ => eigenvalues_general(&DMatrix::from_column_slice(n, n, a))?,
    };
    sort_eigenvalues(&mut ev);
    Ok(ev)
}

pub(crate) fn sort_eigenvalues(ev: &mut [Complex<f64>]) {
    ev.sort_by(|x, y| {
        y.re.partial_cmp(&x.re)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(y.im.partial_cmp(&x.im).unwrap_or(std::cmp::Ordering::Equal))
    });
}

/// Eigenvalues of `[[a, b], [c, d]]` without cancellation in the real case.
fn eigenvalues_2x2(a: f64, b: f64, c: f64, d: f64) -> [Complex<f64>; 2] {
    let half_diff = 0.5 * (a - d);
    eigenvalues_from_trace(a + d, a * d - b * c, half_diff * half_diff + b * c)
}

/// Eigenvalues of a 2 x 2 matrix from its trace, determinant and discriminant
/// `(trace / 2)^2 - det` (each computed however is most accurate for the caller): the
/// smaller real one as `det` over the larger, without cancellation.
pub(crate) fn eigenvalues_from_trace(trace: f64, det: f64, disc: f64) -> [Complex<f64>; 2] {
    let mean = 0.5 * trace;
    if disc >= 0.0 {
        let s = disc.sqrt();
        let l1 = mean + s.copysign(mean);
        let l2 = if l1 != 0.0 { det / l1 } else { mean - s };
        [Complex::new(l1, 0.0), Complex::new(l2, 0.0)]
    } else {
        let w = (-disc).sqrt();
        [Complex::new(mean, w), Complex::new(mean, -w)]
    }
}

fn eigenvalues_general(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigenError> {
    let n = m.nrows();
    if n >= FAER_EIGEN_MIN_DIM {
        if let Some(ev) = faer_eigenvalues(m) {
            return Ok(ev);
        }
    }
    let max_iter = 100 * n.max(10);
    if let Some(schur) = Schur::try_new(m.clone(), f64::EPSILON, max_iter) {
        return Ok(schur.complex_eigenvalues().iter().copied().collect());
    }
    // A fixed Householder similarity changes the iteration's path, not the spectrum.
    let v = DVector::from_fn(n, |i, _| 1.0 + 0.37 * (i as f64 + 1.0).sin());
    let q = DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / v.norm_squared());
    if let Some(schur) = Schur::try_new(&q * m * &q, f64::EPSILON, max_iter) {
        return Ok(schur.complex_eigenvalues().iter().copied().collect());
    }
    faer_eigenvalues(m).ok_or(EigenError(n))
}

/// From this dimension on, dense eigenvalues are computed by faer first (nalgebra's Schur
/// form is the fallback): measured by `cargo bench -p continuation --bench eigen`, nalgebra
/// takes 2.0, 8.6 and 49 us at n = 4, 8, 16 against faer's 4.7, 18 and 95 us, and 5.0 ms
/// at n = 44 (the Hill matrix of harmonic balance at H = 5 on 4 states) against faer's
/// 0.15 ms.
pub const FAER_EIGEN_MIN_DIM: usize = 32;

/// The eigenvalues of `m` by faer; `None` if its iteration fails.
fn faer_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = m.nrows();
    let fm = faer::Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)]);
    fm.eigenvalues()
        .ok()
        .map(|ev| ev.iter().map(|z| Complex::new(z.re, z.im)).collect())
}

/// Counts eigenvalues with positive real part, treating `|re| <= 1e-12 (1 + |lambda|)`
/// as zero (on the imaginary axis to rounding).
pub fn count_unstable(ev: &[Complex<f64>]) -> usize {
    ev.iter()
        .filter(|z| z.re > 1e-12 * (1.0 + z.norm()))
        .count()
}

/// A complex column vector.
pub type ComplexVector = DVector<Complex<f64>>;

/// Right and left null vectors `(q, p)` of a square complex matrix `m` that is singular
/// to rounding: `m q ~ 0`, `p^H m ~ 0`, `|q| = |p| = 1`. From the singular value
/// decomposition (bounded iteration); `None` if it does not converge.
pub fn complex_null_vectors(m: &DMatrix<Complex<f64>>) -> Option<(ComplexVector, ComplexVector)> {
    let svd = m.clone().try_svd(true, true, f64::EPSILON, 1000)?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.partial_cmp(b.1).unwrap_or(std::cmp::Ordering::Equal))?;
    let u = svd.u?;
    let v_t = svd.v_t?;
    let q = v_t.row(k).transpose().map(|z| z.conj());
    let p = u.column(k).into_owned();
    Some((q, p))
}

/// Right and left null vectors of a real square matrix singular to rounding, unit length.
pub fn real_null_vectors(m: &DMatrix<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
    let svd = m.clone().try_svd(true, true, f64::EPSILON, 1000)?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.partial_cmp(b.1).unwrap_or(std::cmp::Ordering::Equal))?;
    let q = svd.v_t?.row(k).transpose();
    let p = svd.u?.column(k).into_owned();
    Some((q, p))
}

/// Smallest singular value of a real matrix (any shape); `None` if the SVD fails.
pub fn smallest_singular_value(m: &DMatrix<f64>) -> Option<f64> {
    let svd = m.clone().try_svd(false, false, f64::EPSILON, 1000)?;
    svd.singular_values.iter().copied().reduce(f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn companion(roots: &[f64]) -> Vec<f64> {
        // Monic polynomial coefficients from the roots, then the companion matrix.
        let n = roots.len();
        let mut c = vec![1.0];
        for &r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i] += ci;
                next[i + 1] -= r * ci;
            }
            c = next;
        }
        let mut m = DMatrix::zeros(n, n);
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        for i in 0..n {
            m[(i, n - 1)] = -c[n - i];
        }
        m.as_slice().to_vec()
    }

    #[test]
    fn companion_matrices_terminate_with_their_roots() {
        // Companion matrices are where nalgebra 0.35's unguarded Schur loops forever.
        let cases: [&[f64]; 4] = [
            &[1.0, 2.0, 3.0],
            &[-1.0, -1.0, 2.0, 0.5],
            &[0.0, 0.0, 0.0, 1.0, -1.0],
            &[3.0, -2.0, 1.0, 0.25, -0.5, 4.0],
        ];
        for roots in cases {
            let n = roots.len();
            let ev = eigenvalues(&companion(roots), n).unwrap();
            let mut sorted = roots.to_vec();
            sorted.sort_by(|a, b| b.partial_cmp(a).unwrap());
            for (z, r) in ev.iter().zip(&sorted) {
                assert!(
                    (z.re - r).abs() < 1e-4 && z.im.abs() < 1e-4,
                    "{ev:?} vs {roots:?}"
                );
            }
        }
    }

    #[test]
    fn two_by_two_closed_form_matches_rotation_and_cancellation_cases() {
        let ev = eigenvalues(&[0.5, -2.0, 2.0, 0.5], 2).unwrap();
        assert_eq!(ev, vec![Complex::new(0.5, 2.0), Complex::new(0.5, -2.0)]);
        // Eigenvalues 1e8 and 1e-8: the small one must keep full relative accuracy.
        let ev = eigenvalues(&[1e8, 0.0, 1.0, 1e-8], 2).unwrap();
        assert!((ev[1].re - 1e-8).abs() < 1e-22);
    }

    #[test]
    fn non_finite_matrix_is_an_error_not_a_hang() {
        assert_eq!(eigenvalues(&[f64::NAN; 9], 3), Err(EigenError(3)));
    }

    proptest! {
        #[test]
        fn trace_and_determinant_are_preserved(entries in proptest::collection::vec(-5.0f64..5.0, 16)) {
            let ev = eigenvalues(&entries, 4).unwrap();
            let m = DMatrix::from_column_slice(4, 4, &entries);
            let sum: Complex<f64> = ev.iter().sum();
            let prod: Complex<f64> = ev.iter().product();
            prop_assert!((sum.re - m.trace()).abs() < 1e-9 * (1.0 + m.norm()));
            prop_assert!(sum.im.abs() < 1e-9 * (1.0 + m.norm()));
            let det = m.determinant();
            prop_assert!((prod.re - det).abs() < 1e-8 * (1.0 + m.norm().powi(4)));
        }

        #[test]
        fn rank_two_plus_identity_terminates(a in proptest::collection::vec(-1.0f64..1.0, 10), c in -3.0f64..3.0) {
            let u = DMatrix::from_column_slice(5, 1, &a[..5]);
            let v = DMatrix::from_column_slice(5, 1, &a[5..]);
            let m = &u * v.transpose() + &v * u.transpose() + DMatrix::identity(5, 5) * c;
            let ev = eigenvalues(m.as_slice(), 5).unwrap();
            prop_assert_eq!(ev.len(), 5);
            let sum: f64 = ev.iter().map(|z| z.re).sum();
            prop_assert!((sum - m.trace()).abs() < 1e-9);
        }
    }

    #[cfg(feature = "lapack")]
    #[test]
    fn lapack_and_nalgebra_solves_agree_on_a_large_system() {
        let n = 150;
        let a = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 17) as f64 / 17.0 + if i == j { 3.0 } else { 0.0 }
        });
        let b = DVector::from_fn(n, |i, _| (i as f64).sin());
        let mut x_lapack = b.clone();
        let det_lapack = lapack_solve(a.clone(), &mut x_lapack).unwrap();
        let mut x_nalgebra = b.clone();
        let det_nalgebra = nalgebra_solve(a.clone(), &mut x_nalgebra).unwrap();
        assert!((&x_lapack - &x_nalgebra).amax() < 1e-12);
        assert!(((det_lapack - det_nalgebra) / det_nalgebra).abs() < 1e-10);
        assert!((&a * &x_lapack - &b).amax() < 1e-12);
    }

    #[test]
    fn null_vectors_of_singular_matrices() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let (q, p) = real_null_vectors(&m).unwrap();
        assert!((&m * &q).norm() < 1e-14 && (m.transpose() * &p).norm() < 1e-14);
        let i = Complex::new(0.0, 1.0);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]).map(Complex::from);
        let m = a - DMatrix::identity(2, 2) * i;
        let (q, p) = complex_null_vectors(&m).unwrap();
        assert!((&m * &q).norm() < 1e-14);
        assert!((m.adjoint() * &p).norm() < 1e-14);
    }
}
