//! The eigenvalues of a large real matrix `A` nearest a real shift `s`, by shift-and-invert
//! Arnoldi with Krylov-Schur restarts on the operator `T = (A - s I)^{-1}`, given as a
//! solve.
//!
//! The iteration keeps a Krylov decomposition `T V = V H + v b^T` (`V` orthonormal, `m`
//! columns, `v` a unit vector orthogonal to them, `H` the `m x m` Rayleigh quotient). The
//! eigenvalues `theta` of `H` largest in modulus approximate those of `T`, whose
//! eigenvalues are `1 / (lambda - s)`: the `lambda` nearest `s`. A Ritz pair `(theta, V y)`
//! has the residual `|T V y - theta V y| = |b^T y|` (`|y| = 1`) and has converged when
//! that is at most `tolerance * |theta|`. A restart keeps the invariant subspace of `H`
//! that belongs to the wanted Ritz values (Stewart's Krylov-Schur restart in the form of a
//! general Krylov decomposition): its orthonormal basis `Q` (real: a complex pair
//! contributes the real and imaginary parts of its vector) gives `V <- V Q`,
//! `H <- Q^T H Q`, `b <- Q^T b`, and Arnoldi extends the basis from `v` again. The basis
//! of the subspace is taken from the Ritz vectors rather than from a reordered real Schur
//! form; it is exact up to rounding wherever the wanted Ritz values are not defective.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use nalgebra::{Complex, DMatrix};

/// Restarts allowed before the iteration gives up.
const MAX_RESTARTS: usize = 200;

/// Smallest basis: a few wanted eigenvalues still get room to converge.
const MIN_BASIS: usize = 20;

/// A Gram-Schmidt pass that leaves less than this fraction of a vector's length is
/// repeated ([`Basis::orthogonalise`]).
const REORTHOGONALISE: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A new basis vector shorter than this, relative to the vector it came from, means the
/// Krylov space is invariant: the basis is continued with a fresh vector.
const BREAKDOWN: f64 = 1e-12;

/// Why the eigenvalues were not found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ArnoldiError {
    /// A solve with `A - s I` gave a non-finite vector: `A - s I` is singular.
    #[error("A - s I is singular at the shift s = {shift}")]
    Singular {
        /// The shift.
        shift: f64,
    },
    /// Not every wanted Ritz pair met the residual test within the restarts allowed.
    #[error(
        "shift-invert Arnoldi: {converged} of {wanted} eigenvalues converged after \
         {restarts} restarts"
    )]
    NotConverged {
        /// Eigenvalues asked for.
        wanted: usize,
        /// Of them, those whose residual met the tolerance at the last restart.
        converged: usize,
        /// Restarts made.
        restarts: usize,
    },
    /// The dense eigenvalue problem of the Rayleigh quotient failed.
    #[error("the eigenvalues of the {size} x {size} Rayleigh quotient did not converge")]
    Projected {
        /// Its size.
        size: usize,
    },
}

/// The `k` eigenvalues (at least; `k + 1` where the `k`-th is one of a complex pair) of
/// the `n x n` matrix `A` nearest the real `shift`, nearest first, each with the residual
/// `|T x - theta x| <= tolerance * |theta|` of its Ritz pair on `T = (A - shift I)^{-1}`.
/// `solve` overwrites its argument `x` by `(A - shift I)^{-1} x` and returns `false` when
/// it cannot. `k` is capped at `n`.
pub fn nearest_eigenvalues(
    n: usize,
    k: usize,
    shift: f64,
    tolerance: f64,
    mut solve: impl FnMut(&mut [f64]) -> bool,
) -> Result<Vec<Complex<f64>>, ArnoldiError> {
    let k = k.min(n);
    if k == 0 {
        return Ok(Vec::new());
    }
    let m = (2 * k + 10).max(MIN_BASIS).min(n);
    let mut basis = Basis::new(n, m);
    // The decomposition: T V[.., ..p] = V[.., ..=p] b[..=p, ..p]; h is (m + 1) x m.
    let mut h = DMatrix::<f64>::zeros(m + 1, m);
    let mut fresh = Fresh::default();
    basis.set(0, &fresh.orthogonal_to(&basis, 0));
    let mut kept = 0;
    let mut converged = 0;
    for restart in 0..=MAX_RESTARTS {
        for j in kept..m {
            let mut w = basis.column(j).to_vec();
            if !solve(&mut w) || w.iter().any(|v| !v.is_finite()) {
                return Err(ArnoldiError::Singular { shift });
            }
            let before = norm(&w);
            let coefficients = basis.orthogonalise(&mut w, j + 1);
            for (i, c) in coefficients.iter().enumerate() {
                h[(i, j)] = *c;
            }
            let beta = norm(&w);
            if beta > BREAKDOWN * before {
                h[(j + 1, j)] = beta;
                w.iter_mut().for_each(|v| *v /= beta);
                basis.set(j + 1, &w);
            } else {
                // An invariant subspace: T V = V H exactly so far; go on from a new vector.
                h[(j + 1, j)] = 0.0;
                let next = if j + 1 < n {
                    fresh.orthogonal_to(&basis, j + 1)
                } else {
                    vec![0.0; n]
                };
                basis.set(j + 1, &next);
            }
        }
        let ritz = Ritz::of(&h, m)?;
        match ritz.accepted(k, tolerance, shift) {
            Ok(values) => return Ok(values),
            Err(count) => converged = count,
        }
        if restart == MAX_RESTARTS {
            break;
        }
        // Restarts happen only when m < n, so m >= 2k + 10 and the kept values leave
        // room for new vectors.
        let q = ritz.real_basis(&ritz.leading((k + m) / 2));
        kept = q.ncols();
        let rayleigh = q.transpose() * h.rows(0, m) * &q;
        let border = h.row(m) * &q;
        basis.rotate(&q);
        h.fill(0.0);
        h.view_mut((0, 0), (kept, kept)).copy_from(&rayleigh);
        h.view_mut((kept, 0), (1, kept)).copy_from(&border);
    }
    Err(ArnoldiError::NotConverged {
        wanted: k,
        converged,
        restarts: MAX_RESTARTS,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// The `m + 1` basis vectors of length `n`, column-major.
struct Basis {
    n: usize,
    columns: Vec<f64>,
}

impl Basis {
    fn new(n: usize, m: usize) -> Self {
        Basis {
            n,
            columns: vec![0.0; n * (m + 1)],
        }
    }

    fn column(&self, j: usize) -> &[f64] {
        &self.columns[j * self.n..(j + 1) * self.n]
    }

    fn set(&mut self, j: usize, v: &[f64]) {
        self.columns[j * self.n..(j + 1) * self.n].copy_from_slice(v);
    }

    /// The first `count` columns as an `n x count` matrix.
    fn leading(&self, count: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.columns[..count * self.n], self.n, count)
    }

    /// Makes `w` orthogonal to the first `count` columns and returns its coefficients on
    /// them: classical Gram-Schmidt as two matrix-vector products, repeated once where the
    /// pass shortened `w` below [`REORTHOGONALISE`] of its length (the criterion of
    /// Daniel, Gragg, Kaufman and Stewart, as ARPACK applies it): a shorter `w` has lost
    /// digits to cancellation and is not orthogonal to working precision.
    fn orthogonalise(&self, w: &mut [f64], count: usize) -> Vec<f64> {
        let basis = self.leading(count);
        let mut total = vec![0.0; count];
        let mut pass = Mat::<f64>::zeros(count, 1);
        let mut length = norm(w);
        let mut w = MatMut::from_column_major_slice_mut(w, self.n, 1);
        for _ in 0..2 {
            matmul(
                &mut pass,
                Accum::Replace,
                basis.transpose(),
                w.as_ref(),
                1.0,
                Par::Seq,
            );
            matmul(w.as_mut(), Accum::Add, basis, &pass, -1.0, Par::Seq);
            for (t, c) in total.iter_mut().zip(pass.col(0).iter()) {
                *t += c;
            }
            let after = w.as_ref().col(0).norm_l2();
            if after >= REORTHOGONALISE * length {
                break;
            }
            length = after;
        }
        total
    }

    /// `V[.., ..p] <- V[.., ..m] Q` and `V[.., p] <- V[.., m]` for the `m x p` matrix `Q`.
    fn rotate(&mut self, q: &DMatrix<f64>) {
        let (m, p) = q.shape();
        let n = self.n;
        let q = MatRef::from_column_major_slice(q.as_slice(), m, p);
        let mut rotated = vec![0.0; n * p];
        matmul(
            MatMut::from_column_major_slice_mut(&mut rotated, n, p),
            Accum::Replace,
            self.leading(m),
            q,
            1.0,
            Par::Seq,
        );
        let last = self.column(m).to_vec();
        self.columns[..n * p].copy_from_slice(&rotated);
        self.set(p, &last);
    }
}

/// Deterministic start and continuation vectors: uniform pseudo-random entries (a fixed
/// vector such as all ones would be orthogonal to every odd mode of a symmetric problem).
#[derive(Default)]
struct Fresh {
    state: u64,
}

impl Fresh {
    fn next(&mut self) -> f64 {
        // Knuth's MMIX linear congruential generator, top 53 bits.
        self.state = self
            .state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// A unit vector orthogonal to the first `count` columns of `basis`.
    fn orthogonal_to(&mut self, basis: &Basis, count: usize) -> Vec<f64> {
        loop {
            let mut v: Vec<f64> = (0..basis.n).map(|_| self.next()).collect();
            let before = norm(&v);
            basis.orthogonalise(&mut v, count);
            let after = norm(&v);
            if after > 1e-3 * before {
                v.iter_mut().for_each(|x| *x /= after);
                return v;
            }
        }
    }
}

/// Ritz values and vectors of the Rayleigh quotient, with their residuals.
struct Ritz {
    values: Vec<Complex<f64>>,
    /// Unit eigenvectors of the Rayleigh quotient, one per value.
    vectors: Vec<Vec<Complex<f64>>>,
    /// `|b^T y|` for each unit vector `y`.
    residual: Vec<f64>,
    /// Indices by decreasing `|theta|`.
    order: Vec<usize>,
}

impl Ritz {
    /// The Ritz pairs of the leading `m + 1` by `m` part of the decomposition `h` (the
    /// Rayleigh quotient over the border row).
    fn of(h: &DMatrix<f64>, m: usize) -> Result<Self, ArnoldiError> {
        let quotient = faer::Mat::<f64>::from_fn(m, m, |i, j| h[(i, j)]);
        let eigen = quotient
            .eigen()
            .map_err(|_| ArnoldiError::Projected { size: m })?;
        let (s, u) = (eigen.S().column_vector(), eigen.U());
        let mut values = Vec::with_capacity(m);
        let mut vectors = Vec::with_capacity(m);
        let mut residual = Vec::with_capacity(m);
        for i in 0..m {
            let value = Complex::new(s[i].re, s[i].im);
            let mut y: Vec<Complex<f64>> = (0..m)
                .map(|r| Complex::new(u[(r, i)].re, u[(r, i)].im))
                .collect();
            let length = y.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            y.iter_mut().for_each(|z| *z /= length);
            let r: Complex<f64> = (0..m).map(|j| y[j] * h[(m, j)]).sum();
            if !(value.re.is_finite() && value.im.is_finite() && length > 0.0) {
                return Err(ArnoldiError::Projected { size: m });
            }
            values.push(value);
            vectors.push(y);
            residual.push(r.norm());
        }
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| values[b].norm().total_cmp(&values[a].norm()));
        Ok(Ritz {
            values,
            vectors,
            residual,
            order,
        })
    }

    /// The eigenvalues of `A` (`shift + 1 / theta`) of the `k` leading Ritz values (with
    /// a partner left out of a complex pair) when each of them has converged (residual at
    /// most `tolerance |theta|`), else how many have.
    fn accepted(&self, k: usize, tolerance: f64, shift: f64) -> Result<Vec<Complex<f64>>, usize> {
        let wanted = self.leading(k);
        let converged = wanted
            .iter()
            .filter(|&&i| self.residual[i] <= tolerance * self.values[i].norm())
            .count();
        if converged < wanted.len() {
            return Err(converged);
        }
        Ok(wanted
            .iter()
            .map(|&i| Complex::new(shift, 0.0) + self.values[i].inv())
            .collect())
    }

    /// The index of the conjugate partner of the complex value `i`.
    fn partner(&self, i: usize) -> usize {
        let target = self.values[i].conj();
        (0..self.values.len())
            .filter(|&j| j != i)
            .min_by(|&a, &b| {
                (self.values[a] - target)
                    .norm()
                    .total_cmp(&(self.values[b] - target).norm())
            })
            .unwrap_or(i)
    }

    fn is_complex(&self, i: usize) -> bool {
        let z = self.values[i];
        z.im.abs() > 1e-12 * z.norm()
    }

    /// The `count` values of largest modulus, largest first, with the partner of a
    /// complex value that would be left out added after it.
    fn leading(&self, count: usize) -> Vec<usize> {
        let mut chosen: Vec<usize> = Vec::with_capacity(count + 1);
        for &i in &self.order {
            if chosen.len() >= count {
                break;
            }
            if chosen.contains(&i) {
                continue;
            }
            chosen.push(i);
            if self.is_complex(i) {
                let j = self.partner(i);
                if !chosen.contains(&j) {
                    chosen.push(j);
                }
            }
        }
        chosen
    }

    /// An orthonormal real basis (m x p) of the span of the Ritz vectors `chosen` (closed
    /// under conjugation): a real value gives its vector rotated to be real, a complex
    /// pair the real and imaginary parts of the vector of the value with `im > 0`.
    fn real_basis(&self, chosen: &[usize]) -> DMatrix<f64> {
        let m = self.vectors[0].len();
        let mut columns: Vec<Vec<f64>> = Vec::new();
        for &i in chosen {
            let y = &self.vectors[i];
            if self.is_complex(i) {
                if self.values[i].im > 0.0 {
                    columns.push(y.iter().map(|z| z.re).collect());
                    columns.push(y.iter().map(|z| z.im).collect());
                }
            } else {
                let largest = y
                    .iter()
                    .copied()
                    .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                    .unwrap_or(Complex::new(1.0, 0.0));
                let phase = largest.conj() / largest.norm();
                columns.push(y.iter().map(|z| (z * phase).re).collect());
            }
        }
        // Modified Gram-Schmidt, twice; a column that vanishes is dependent and dropped.
        let mut basis: Vec<Vec<f64>> = Vec::new();
        for mut c in columns {
            let before = norm(&c);
            for _ in 0..2 {
                for b in &basis {
                    let d = dot(b, &c);
                    c.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
                }
            }
            let after = norm(&c);
            if after > 1e-8 * before {
                c.iter_mut().for_each(|x| *x /= after);
                basis.push(c);
            }
        }
        DMatrix::from_fn(m, basis.len(), |r, c| basis[c][r])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigenvalues;
    use proptest::prelude::*;

    /// The dense LU of `a - shift I` as the solve of the iteration.
    fn dense_solve(a: &DMatrix<f64>, shift: f64) -> impl FnMut(&mut [f64]) -> bool {
        let n = a.nrows();
        let lu = (a - DMatrix::identity(n, n) * shift).lu();
        move |x: &mut [f64]| {
            let b = nalgebra::DVector::from_column_slice(x);
            match lu.solve(&b) {
                Some(y) => {
                    x.copy_from_slice(y.as_slice());
                    true
                }
                None => false,
            }
        }
    }

    /// Checks the found eigenvalues against every eigenvalue of `a` (dense QR): each found
    /// one is an eigenvalue to `1e-8` relative, and none left out is nearer the shift
    /// than a found one.
    fn check_against_dense(a: &DMatrix<f64>, k: usize, shift: f64) {
        let found = nearest_eigenvalues(a.nrows(), k, shift, 1e-12, dense_solve(a, shift)).unwrap();
        let k = k.min(a.nrows());
        assert!(found.len() == k || found.len() == k + 1, "{found:?}");
        let mut all = eigenvalues(a.as_slice(), a.nrows()).unwrap();
        let s = Complex::new(shift, 0.0);
        all.sort_by(|x, y| (x - s).norm().total_cmp(&(y - s).norm()));
        let scale = 1.0 + all.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for z in &found {
            let nearest = all
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-8 * scale, "{z} is no eigenvalue ({nearest:e})");
        }
        let farthest = found.iter().map(|z| (z - s).norm()).fold(0.0, f64::max);
        assert!(
            (all[found.len() - 1] - s).norm() >= farthest - 1e-8 * scale,
            "found {found:?}, nearest {:?}",
            &all[..found.len()]
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// Random real nonsymmetric matrices (complex pairs among their eigenvalues), sizes
        /// that need restarts and sizes below the basis size.
        #[test]
        fn the_eigenvalues_nearest_the_shift_are_those_of_the_dense_spectrum(
            n in 5usize..120,
            k in 1usize..8,
            shift in -0.5f64..0.5,
            seed in any::<u64>(),
        ) {
            let mut fresh = Fresh { state: seed };
            let a = DMatrix::from_fn(n, n, |_, _| fresh.next());
            check_against_dense(&a, k, shift);
        }
    }

    #[test]
    fn a_tridiagonal_laplacian_gives_its_closed_form_eigenvalues() {
        // -2 on the diagonal, 1 beside it: eigenvalues -4 sin^2(j pi / (2 (n + 1))).
        let n = 400;
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => -2.0,
            1 => 1.0,
            _ => 0.0,
        });
        let found = nearest_eigenvalues(n, 6, 0.0, 1e-12, dense_solve(&a, 0.0)).unwrap();
        for (j, z) in found.iter().enumerate() {
            let angle = (j + 1) as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0));
            let exact = -4.0 * angle.sin().powi(2);
            assert!(
                (z.re - exact).abs() < 1e-12 && z.im == 0.0,
                "{j}: {z} vs {exact}"
            );
        }
    }

    #[test]
    fn a_failed_solve_is_a_typed_error() {
        let err = nearest_eigenvalues(50, 3, 0.25, 1e-12, |_| false).unwrap_err();
        assert_eq!(err, ArnoldiError::Singular { shift: 0.25 });
        let err = nearest_eigenvalues(50, 3, 0.25, 1e-12, |x| {
            x[0] = f64::NAN;
            true
        })
        .unwrap_err();
        assert_eq!(err, ArnoldiError::Singular { shift: 0.25 });
    }

    #[test]
    fn eigenvalues_without_separation_are_a_typed_error() {
        // The cyclic shift: all 300 eigenvalues on the unit circle, equally far from the
        // shift 0, so no Ritz value is favoured and none converges within the restarts.
        let n = 300;
        let inverse_cycle = |x: &mut [f64]| {
            x.rotate_left(1);
            true
        };
        let err = nearest_eigenvalues(n, 4, 0.0, 1e-12, inverse_cycle).unwrap_err();
        assert!(
            matches!(
                err,
                ArnoldiError::NotConverged {
                    wanted: 4,
                    restarts: MAX_RESTARTS,
                    ..
                }
            ),
            "{err:?}"
        );
    }
}
