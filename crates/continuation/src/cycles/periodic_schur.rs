//! Eigenvalues of a product of square matrices `A_K ... A_2 A_1` without forming it: the
//! periodic QR algorithm (Bojanczyk, Golub and Van Dooren 1992; Hench and Laub 1994).
//!
//! Orthogonal changes of basis `Z_j` bring the factors to periodic Hessenberg-triangular
//! form, `Z_j^T A_j Z_{j-1}` upper triangular for `j < K` and upper Hessenberg for `j = K`
//! (`Z_K = Z_0`), and implicit double-shift Francis steps on the product, each chased
//! through every factor, drive the Hessenberg factor to quasi-triangular form. Every
//! transformation is orthogonal and acts on one factor at a time, so the eigenvalues are
//! exact for factors perturbed by rounding relative to each factor's own norm.
//!
//! This matters for Floquet multipliers: the monodromy matrix of a cycle that passes
//! close to a saddle has entries of order `e^(lambda_u T)` while its trivial multiplier
//! is 1, and the eigenvalues of the explicit product lose that multiplier entirely (the
//! "Q^-1 P" of condensation is the same product). Each interval's transfer matrix is
//! mild, and the periodic algorithm never multiplies them out.

use nalgebra::{Complex, DMatrix, DVector};

use crate::linalg::eigenvalues_from_trace;

/// Francis steps allowed per eigenvalue before the iteration is declared failed.
const MAX_STEPS_PER_EIGENVALUE: usize = 60;

/// The eigenvalues of `factors[K-1] * ... * factors[0]` (`factors[0]` applied first), in
/// no particular order. `None` when the factors are not square of one size, contain a
/// non-finite entry, or the iteration does not converge.
pub fn product_eigenvalues(factors: &[DMatrix<f64>]) -> Option<Vec<Complex<f64>>> {
    let n = factors.first()?.nrows();
    if factors
        .iter()
        .any(|a| a.nrows() != n || a.ncols() != n || a.iter().any(|v| !v.is_finite()))
    {
        return None;
    }
    let mut a = factors.to_vec();
    let last = a.len() - 1;
    // Periodic Hessenberg-triangular form.
    for j in 0..last {
        let (head, tail) = a.split_at_mut(j + 1);
        triangularise(&mut head[j], &mut tail[0], 0, n);
    }
    for c in 0..n.saturating_sub(2) {
        let x = DVector::from_fn(n - c - 1, |i, _| a[last][(c + 1 + i, c)]);
        if let Some(v) = householder(&x) {
            reflect_rows(&mut a[last], &v, c + 1);
            chase(&mut a, &v, c + 1);
        }
        for r in c + 2..n {
            a[last][(r, c)] = 0.0;
        }
    }
    // Deflation from the bottom, Francis steps on the unreduced window.
    let mut values = Vec::with_capacity(n);
    let mut hi = n;
    let mut steps = 0;
    while hi > 0 {
        let h = &mut a[last];
        let mut lo = hi - 1;
        while lo > 0 {
            let scale = h[(lo - 1, lo - 1)].abs() + h[(lo, lo)].abs();
            let scale = if scale > 0.0 { scale } else { h.norm() };
            if h[(lo, lo - 1)].abs() <= f64::EPSILON * scale {
                h[(lo, lo - 1)] = 0.0;
                break;
            }
            lo -= 1;
        }
        let size = hi - lo;
        if size == 1 {
            let r = block_product(&a[..last], lo, 1);
            values.push(Complex::new(a[last][(lo, lo)] * r[(0, 0)], 0.0));
            hi = lo;
            steps = 0;
            continue;
        }
        if size == 2 {
            // A 2 x 2 block is accepted as a complex pair only when its discriminant is
            // negative beyond rounding; real eigenvalues are split by single-shift steps
            // until the block decouples, because the explicit 2 x 2 product of a
            // strongly non-normal product cannot tell a real pair from a complex one.
            let block = Block2::of(&a, lo);
            if block.clearly_complex() || steps >= MAX_STEPS_PER_EIGENVALUE {
                values.extend(block.eigenvalues());
                hi = lo;
                steps = 0;
            } else {
                steps += 1;
                single_shift_step(&mut a, lo, block.shift());
            }
            continue;
        }
        steps += 1;
        if steps > MAX_STEPS_PER_EIGENVALUE {
            return None;
        }
        francis_step(&mut a, lo, hi - 1, steps % 10 == 0);
    }
    Some(values)
}

/// One implicit double-shift step on the window `lo..=hi` (at least 3 rows).
fn francis_step(a: &mut [DMatrix<f64>], lo: usize, hi: usize, exceptional: bool) {
    let last = a.len() - 1;
    // Blocks of the triangular product R = A_{K-1} ... A_1 on the leading 2 x 2 and the
    // trailing 3 x 3 of the window: for upper triangular factors a diagonal block of the
    // product is the product of the blocks.
    let lead = block_product(&a[..last], lo, 2);
    let trail = block_product(&a[..last], hi - 2, 3);
    let h = &a[last];
    // Trailing 2 x 2 of the product M = H R (H Hessenberg): its trace and determinant.
    let m = |i: usize, j: usize| {
        (0..3)
            .map(|l| h[(hi - 1 + i, hi - 2 + l)] * trail[(l, 1 + j)])
            .sum::<f64>()
    };
    let (s, t) = if exceptional {
        let w =
            (h[(hi, hi - 1)] * trail[(1, 1)]).abs() + (h[(hi - 1, hi - 2)] * trail[(0, 0)]).abs();
        (1.5 * w, w * w)
    } else {
        (m(0, 0) + m(1, 1), m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0))
    };
    // First column of (M - s1)(M - s2) on the window: M^2 e1 - s M e1 + t e1.
    let v1 = [lead[(0, 0)] * h[(lo, lo)], lead[(0, 0)] * h[(lo + 1, lo)]];
    let w = [
        lead[(0, 0)] * v1[0] + lead[(0, 1)] * v1[1],
        lead[(1, 1)] * v1[1],
    ];
    let mv1 = [
        h[(lo, lo)] * w[0] + h[(lo, lo + 1)] * w[1],
        h[(lo + 1, lo)] * w[0] + h[(lo + 1, lo + 1)] * w[1],
        h[(lo + 2, lo + 1)] * w[1],
    ];
    let x = DVector::from_vec(vec![mv1[0] - s * v1[0] + t, mv1[1] - s * v1[1], mv1[2]]);
    let scale = x.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return;
    }
    if let Some(v) = householder(&(x / scale)) {
        reflect_rows(&mut a[last], &v, lo);
        chase(a, &v, lo);
    }
    for c in lo..hi - 1 {
        let rows = (hi - c).min(3);
        let x = DVector::from_fn(rows, |i, _| a[last][(c + 1 + i, c)]);
        if let Some(v) = householder(&x) {
            reflect_rows(&mut a[last], &v, c + 1);
            chase(a, &v, c + 1);
        }
        for r in c + 2..=hi {
            a[last][(r, c)] = 0.0;
        }
    }
}

/// One implicit single-shift step with the real shift `shift` on the 2 x 2 window at
/// `lo`.
fn single_shift_step(a: &mut [DMatrix<f64>], lo: usize, shift: f64) {
    let last = a.len() - 1;
    let r00 = block_product(&a[..last], lo, 1)[(0, 0)];
    let h = &a[last];
    let x = DVector::from_vec(vec![r00 * h[(lo, lo)] - shift, r00 * h[(lo + 1, lo)]]);
    let scale = x.amax();
    if !(scale.is_finite() && scale > 0.0) {
        return;
    }
    if let Some(v) = householder(&(x / scale)) {
        reflect_rows(&mut a[last], &v, lo);
        chase(a, &v, lo);
    }
}

/// The product's decoupled 2 x 2 diagonal block at `lo`, with what is known about the
/// rounding error of its trace.
struct Block2 {
    trace: f64,
    /// From the factors (products of diagonals and one 2 x 2 determinant), not from the
    /// product's entries: it keeps the smaller of two very different real eigenvalues.
    det: f64,
    /// The bottom-right entry of the product.
    corner: f64,
    /// Rounding error bound of `trace`.
    trace_error: f64,
}

impl Block2 {
    fn of(a: &[DMatrix<f64>], lo: usize) -> Self {
        let last = a.len() - 1;
        let r = block_product(&a[..last], lo, 2);
        let h = a[last].view((lo, lo), (2, 2));
        let terms = [
            h[(0, 0)] * r[(0, 0)],
            h[(1, 0)] * r[(0, 1)],
            h[(1, 1)] * r[(1, 1)],
        ];
        Block2 {
            trace: terms.iter().sum(),
            det: (h[(0, 0)] * h[(1, 1)] - h[(0, 1)] * h[(1, 0)]) * r[(0, 0)] * r[(1, 1)],
            corner: terms[1] + terms[2],
            trace_error: 8.0
                * a.len() as f64
                * f64::EPSILON
                * terms.iter().map(|t| t.abs()).sum::<f64>(),
        }
    }

    /// `(trace / 2)^2 - det`.
    fn discriminant(&self) -> f64 {
        0.25 * self.trace * self.trace - self.det
    }

    fn clearly_complex(&self) -> bool {
        let e = self.trace_error;
        self.discriminant() < -(0.5 * self.trace.abs() * e + e * e)
    }

    /// The real eigenvalue estimate closer to the bottom-right entry (Wilkinson's shift).
    fn shift(&self) -> f64 {
        let root = self.discriminant().max(0.0).sqrt();
        let (l1, l2) = (0.5 * self.trace + root, 0.5 * self.trace - root);
        if (l1 - self.corner).abs() < (l2 - self.corner).abs() {
            l1
        } else {
            l2
        }
    }

    fn eigenvalues(&self) -> [Complex<f64>; 2] {
        eigenvalues_from_trace(self.trace, self.det, self.discriminant())
    }
}

/// The product of the diagonal blocks `start..start + size` (`size <= 3`) of upper
/// triangular factors, in the order of application (the identity for no factors).
fn block_product(factors: &[DMatrix<f64>], start: usize, size: usize) -> DMatrix<f64> {
    let mut p = [[0.0; 3]; 3];
    for (i, row) in p.iter_mut().enumerate().take(size) {
        row[i] = 1.0;
    }
    for f in factors {
        // p <- f p, both upper triangular: row i, column j needs i <= k <= j.
        let mut next = [[0.0; 3]; 3];
        for i in 0..size {
            for j in i..size {
                next[i][j] = (i..=j).map(|k| f[(start + i, start + k)] * p[k][j]).sum();
            }
        }
        p = next;
    }
    DMatrix::from_fn(size, size, |i, j| p[i][j])
}

/// Applies the reflector `v` (from the right, on columns `c0..`) to the first factor and
/// restores the triangular form of every factor but the last, each restoring rotation
/// passing on to the next factor's columns.
fn chase(a: &mut [DMatrix<f64>], v: &DVector<f64>, c0: usize) {
    reflect_columns(&mut a[0], v, c0);
    let len = v.len();
    for j in 0..a.len() - 1 {
        let (head, tail) = a.split_at_mut(j + 1);
        triangularise(&mut head[j], &mut tail[0], c0, len);
    }
}

/// Makes the diagonal block `c0..c0 + len` of `m` upper triangular by Householder
/// reflectors applied to those rows from the left (`m <- Q^T m`), each applied to the
/// same columns of `next` from the right (`next <- next Q`). The entries below the block
/// are assumed zero.
fn triangularise(m: &mut DMatrix<f64>, next: &mut DMatrix<f64>, c0: usize, len: usize) {
    for k in 0..len.saturating_sub(1) {
        let c = c0 + k;
        let x = DVector::from_fn(len - k, |i, _| m[(c + i, c)]);
        if let Some(v) = householder(&x) {
            reflect_rows(m, &v, c);
            reflect_columns(next, &v, c);
        }
        for r in c + 1..c0 + len {
            m[(r, c)] = 0.0;
        }
    }
}

/// The Householder vector `v` with `(I - 2 v v^T / v^T v) x = -+|x| e1`; `None` when `x`
/// already is a multiple of `e1`.
fn householder(x: &DVector<f64>) -> Option<DVector<f64>> {
    let tail = x.rows(1, x.len() - 1).norm();
    if tail == 0.0 {
        return None;
    }
    let norm = x.norm();
    let mut v = x.clone();
    v[0] += norm.copysign(x[0]);
    Some(v)
}

/// `m[r0.., :] <- P m[r0.., :]` for the reflector `P` of `v`.
fn reflect_rows(m: &mut DMatrix<f64>, v: &DVector<f64>, r0: usize) {
    let beta = 2.0 / v.norm_squared();
    let w = m.rows(r0, v.len()).tr_mul(v) * beta;
    m.rows_mut(r0, v.len()).ger(-1.0, v, &w, 1.0);
}

/// `m[:, c0..] <- m[:, c0..] P` for the reflector `P` of `v`.
fn reflect_columns(m: &mut DMatrix<f64>, v: &DVector<f64>, c0: usize) {
    let beta = 2.0 / v.norm_squared();
    let w = m.columns(c0, v.len()) * v * beta;
    m.columns_mut(c0, v.len()).ger(-1.0, &w, v, 1.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    use crate::linalg::eigenvalues;

    /// A deterministic pseudo-random number in (-1, 1).
    fn noise(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random(n: usize, seed: &mut u64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| noise(seed))
    }

    fn orthogonal(n: usize, seed: &mut u64) -> DMatrix<f64> {
        random(n, seed).qr().q()
    }

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)));
        v
    }

    /// Factors `A_j = U_j T_j U_{j-1}^T` (`U_K = U_0`) with upper triangular `T_j` of
    /// diagonal `d_i^(1/K)` and random strictly upper parts: the product is
    /// `U_0 (T_K ... T_1) U_0^T`, with eigenvalues exactly `d_i`, and strongly non-normal.
    fn rotated_triangular(d: &[f64], k: usize, seed: &mut u64) -> Vec<DMatrix<f64>> {
        let n = d.len();
        let u: Vec<DMatrix<f64>> = (0..k).map(|_| orthogonal(n, seed)).collect();
        (0..k)
            .map(|j| {
                let mut t = DMatrix::from_fn(n, n, |r, c| if r < c { noise(seed) } else { 0.0 });
                for i in 0..n {
                    let sign = if j == 0 { d[i].signum() } else { 1.0 };
                    t[(i, i)] = sign * d[i].abs().powf(1.0 / k as f64);
                }
                &u[(j + 1) % k] * t * u[j].transpose()
            })
            .collect()
    }

    #[test]
    fn a_single_factor_gives_its_eigenvalues() {
        let mut seed = 7;
        for n in 1..7 {
            let m = random(n, &mut seed);
            let expected = sorted(eigenvalues(m.as_slice(), n).unwrap());
            let got = sorted(product_eigenvalues(std::slice::from_ref(&m)).unwrap());
            for (g, e) in got.iter().zip(&expected) {
                assert!(
                    (g - e).norm() < 1e-12 * (1.0 + e.norm()),
                    "{got:?} {expected:?}"
                );
            }
        }
    }

    #[test]
    fn widely_spread_eigenvalues_of_a_long_non_normal_product_are_exact() {
        // Multipliers e^20, 1, e^-20, -e^-40 over 60 factors: the product has entries of
        // order e^20 and more, so its explicit eigenvalues carry absolute errors far above
        // the two small ones; the periodic algorithm keeps every one to relative accuracy.
        let d = [20f64.exp(), 1.0, (-20f64).exp(), -(-40f64).exp()];
        let mut seed = 11;
        let factors = rotated_triangular(&d, 60, &mut seed);
        let got = sorted(product_eigenvalues(&factors).unwrap());
        for (g, e) in got.iter().zip(&d) {
            assert!(
                (g.re - e).abs() < 1e-9 * e.abs() && g.im.abs() < 1e-9 * e.abs(),
                "{got:?} vs {d:?}"
            );
        }
    }

    #[test]
    fn a_rotation_split_into_factors_gives_its_complex_pair() {
        // Rotations by theta / K scaled by r^(1/K) in a 2-plane, beside a contraction.
        let (theta, r, k) = (2.3f64, 0.8f64, 25);
        let mut seed = 3;
        let u = orthogonal(3, &mut seed);
        let step = theta / k as f64;
        let f = r.powf(1.0 / k as f64);
        let g = 0.5f64.powf(1.0 / k as f64);
        let local = DMatrix::from_row_slice(
            3,
            3,
            &[
                f * step.cos(),
                -f * step.sin(),
                0.0,
                f * step.sin(),
                f * step.cos(),
                0.0,
                0.0,
                0.0,
                g,
            ],
        );
        let factor = &u * local * u.transpose();
        let got = sorted(product_eigenvalues(&vec![factor; k]).unwrap());
        let expected = [
            Complex::from_polar(r, theta),
            Complex::from_polar(r, -theta),
            Complex::new(0.5, 0.0),
        ];
        for (g, e) in got.iter().zip(&expected) {
            assert!((g - e).norm() < 1e-13, "{got:?} vs {expected:?}");
        }
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(product_eigenvalues(&[]).is_none());
        let mut m = DMatrix::identity(2, 2);
        m[(0, 1)] = f64::NAN;
        assert!(product_eigenvalues(&[m]).is_none());
        assert!(product_eigenvalues(&[DMatrix::identity(2, 2), DMatrix::identity(3, 3)]).is_none());
    }

    proptest! {
        /// For a few well-conditioned factors the explicit product is accurate, and both
        /// give the same eigenvalues (as a characteristic polynomial check: every computed
        /// eigenvalue makes `M - mu I` singular to rounding).
        #[test]
        fn agrees_with_the_explicit_product(n in 1usize..7, k in 1usize..5, seed in 0u64..1000) {
            let mut s = seed;
            let factors: Vec<DMatrix<f64>> = (0..k)
                .map(|_| DMatrix::identity(n, n) + random(n, &mut s) * 0.4)
                .collect();
            let product = factors.iter().fold(DMatrix::identity(n, n), |p, f| f * p);
            let got = product_eigenvalues(&factors).unwrap();
            prop_assert_eq!(got.len(), n);
            let scale = product.norm();
            for mu in &got {
                let shifted = product.map(|v| Complex::new(v, 0.0))
                    - DMatrix::<Complex<f64>>::identity(n, n) * *mu;
                let smallest = shifted.svd(false, false).singular_values.min();
                prop_assert!(smallest < 1e-10 * scale, "mu = {}: sigma_min = {}", mu, smallest);
            }
            // The product of the eigenvalues is the determinant.
            let det: Complex<f64> = got.iter().product();
            let expected: f64 = factors.iter().map(|f| f.determinant()).product();
            prop_assert!((det.re - expected).abs() < 1e-9 * (1.0 + expected.abs()) && det.im.abs() < 1e-9 * (1.0 + expected.abs()));
        }
    }
}
