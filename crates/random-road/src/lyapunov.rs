//! Continuous Lyapunov equations `F P + P F^T + W = 0` by Bartels-Stewart on a real Schur form,
//! a guarded real Schur decomposition, a dense Kronecker reference solver and the matrix
//! exponential.
//!
//! The Schur form comes from nalgebra 0.35, whose Francis iteration can fail to converge on some
//! matrices (a known upstream bug): it is always called with a bounded iteration count, and on
//! failure retried after a deterministic pseudo-random orthogonal similarity (up to
//! [`SCHUR_RETRIES`] times). Every factorisation is checked (`|U T U^T - F|` small, `T`
//! quasi-triangular) before use. (faer 0.24 keeps its real Schur routine crate-private, so it
//! is not used here.)

use nalgebra::{DMatrix, SMatrix, SVector};

/// Number of orthogonal-similarity retries after a non-converged Schur iteration.
pub const SCHUR_RETRIES: usize = 4;

/// Linear-algebra failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// The Schur iteration did not converge within its bound, even after the retries.
    #[error("real Schur decomposition did not converge ({0}x{0} matrix)")]
    SchurNoConvergence(usize),
    /// `lambda_i + lambda_j = 0` for two eigenvalues: the equation has no unique solution.
    #[error("Lyapunov/Sylvester operator is singular (eigenvalues summing to zero)")]
    Singular,
    /// A matrix with a NaN or infinite entry.
    #[error("matrix has non-finite entries")]
    NonFinite,
    /// Wrong shapes.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
}

/// Real Schur form `F = U T U^T`, `U` orthogonal, `T` upper quasi-triangular.
#[derive(Clone, Debug)]
pub struct RealSchur {
    /// Orthogonal factor.
    pub u: DMatrix<f64>,
    /// Quasi-triangular factor.
    pub t: DMatrix<f64>,
    /// Diagonal blocks as (start, size), size 1 or 2.
    pub blocks: Vec<(usize, usize)>,
    /// How many retries (orthogonal similarities) were needed; 0 normally.
    pub retries: usize,
}

/// Deterministic xorshift generator used for the retry similarities.
fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

/// A pseudo-random orthogonal matrix (QR of a uniform random matrix).
fn random_orthogonal(n: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let m = DMatrix::from_fn(n, n, |_, _| xorshift(&mut s));
    m.qr().q()
}

fn blocks_of(t: &DMatrix<f64>) -> Option<Vec<(usize, usize)>> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let sub = if i + 1 < n { t[(i + 1, i)] } else { 0.0 };
        if sub != 0.0 {
            // A 2x2 block may not be followed by another non-zero subdiagonal.
            if i + 2 < n && t[(i + 2, i + 1)] != 0.0 {
                return None;
            }
            blocks.push((i, 2));
            i += 2;
        } else {
            blocks.push((i, 1));
            i += 1;
        }
    }
    Some(blocks)
}

/// Zeroes negligible subdiagonal entries and everything below the subdiagonal.
fn clean(t: &mut DMatrix<f64>) {
    let n = t.nrows();
    for j in 0..n {
        for i in j + 2..n {
            t[(i, j)] = 0.0;
        }
        if j + 1 < n {
            let scale = t[(j, j)].abs() + t[(j + 1, j + 1)].abs();
            if t[(j + 1, j)].abs() <= 4.0 * f64::EPSILON * scale.max(f64::MIN_POSITIVE) {
                t[(j + 1, j)] = 0.0;
            }
        }
    }
}

impl RealSchur {
    /// Guarded real Schur decomposition of the square matrix `f`.
    pub fn new(f: &DMatrix<f64>) -> Result<Self, LinalgError> {
        let n = f.nrows();
        if f.ncols() != n {
            return Err(LinalgError::Dimension(format!(
                "{}x{} is not square",
                n,
                f.ncols()
            )));
        }
        if f.iter().any(|x| !x.is_finite()) {
            return Err(LinalgError::NonFinite);
        }
        let norm = f.norm().max(f64::MIN_POSITIVE);
        let max_iter = 60 * n.max(2);
        for retry in 0..=SCHUR_RETRIES {
            let (q, m) = if retry == 0 {
                (None, f.clone())
            } else {
                let q = random_orthogonal(n, retry as u64);
                let m = q.transpose() * f * &q;
                (Some(q), m)
            };
            let Some(s) = nalgebra::Schur::try_new(m, f64::EPSILON, max_iter) else {
                continue;
            };
            let (u0, mut t) = s.unpack();
            clean(&mut t);
            let u = match q {
                Some(q) => q * u0,
                None => u0,
            };
            let Some(blocks) = blocks_of(&t) else {
                continue;
            };
            let err = (&u * &t * u.transpose() - f).norm();
            if err.is_nan() || err > 1e-10 * norm {
                continue;
            }
            return Ok(RealSchur {
                u,
                t,
                blocks,
                retries: retry,
            });
        }
        Err(LinalgError::SchurNoConvergence(n))
    }

    /// Eigenvalues (re, im) from the diagonal blocks.
    pub fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let t = &self.t;
        let mut out = Vec::with_capacity(t.nrows());
        for &(i, s) in &self.blocks {
            if s == 1 {
                out.push((t[(i, i)], 0.0));
            } else {
                let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
                let tr = 0.5 * (a + d);
                let disc = 0.25 * (a - d) * (a - d) + b * c;
                if disc >= 0.0 {
                    out.push((tr + disc.sqrt(), 0.0));
                    out.push((tr - disc.sqrt(), 0.0));
                } else {
                    out.push((tr, (-disc).sqrt()));
                    out.push((tr, -(-disc).sqrt()));
                }
            }
        }
        out
    }

    /// Largest real part of the eigenvalues (negative for a stable matrix).
    pub fn spectral_abscissa(&self) -> f64 {
        self.eigenvalues()
            .iter()
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Solves `F X + X F^T + W = 0` (any square `W`, not necessarily symmetric).
    pub fn solve_lyapunov(&self, w: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
        let n = self.t.nrows();
        if w.nrows() != n || w.ncols() != n {
            return Err(LinalgError::Dimension(format!(
                "W is {}x{}, F is {n}x{n}",
                w.nrows(),
                w.ncols()
            )));
        }
        let c = -(self.u.transpose() * w * &self.u);
        let x = solve_quasi_triangular(&self.t, &self.blocks, &c)?;
        Ok(&self.u * x * self.u.transpose())
    }
}

/// Solves `T X + X T^T = C` for upper quasi-triangular `T` with the given diagonal blocks.
fn solve_quasi_triangular(
    t: &DMatrix<f64>,
    blocks: &[(usize, usize)],
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LinalgError> {
    let n = t.nrows();
    let mut x = DMatrix::<f64>::zeros(n, n);
    for &(i0, p) in blocks.iter().rev() {
        let i1 = i0 + p;
        for &(j0, q) in blocks.iter().rev() {
            let j1 = j0 + q;
            // Right-hand side R = C_ij - sum_{k >= i1} T_ik X_kj - sum_{l >= j1} X_il T_jl^T.
            let mut r = [0.0f64; 4];
            for a in 0..p {
                for b in 0..q {
                    let (ri, sj) = (i0 + a, j0 + b);
                    let mut v = c[(ri, sj)];
                    for k in i1..n {
                        v -= t[(ri, k)] * x[(k, sj)];
                    }
                    for l in j1..n {
                        v -= x[(ri, l)] * t[(sj, l)];
                    }
                    r[a + p * b] = v;
                }
            }
            // (I_q (x) T_ii + T_jj (x) I_p) vec X = vec R, column-major vec.
            let m = p * q;
            let mut k = [[0.0f64; 4]; 4];
            for b in 0..q {
                for a in 0..p {
                    let row = a + p * b;
                    for a2 in 0..p {
                        k[row][a2 + p * b] += t[(i0 + a, i0 + a2)];
                    }
                    for b2 in 0..q {
                        k[row][a + p * b2] += t[(j0 + b, j0 + b2)];
                    }
                }
            }
            let sol = small_solve(&k, &r, m)?;
            for a in 0..p {
                for b in 0..q {
                    x[(i0 + a, j0 + b)] = sol[a + p * b];
                }
            }
        }
    }
    Ok(x)
}

/// Solves the `m x m` system `k s = r` (`m` = 1, 2 or 4: the sizes of a block pair) by
/// nalgebra's LU with partial pivoting; singular when a pivot is at most `1e-14` times the
/// largest entry of `k`.
fn small_solve(k: &[[f64; 4]; 4], r: &[f64; 4], m: usize) -> Result<[f64; 4], LinalgError> {
    // One arm per size, with nalgebra's stack matrices of that size.
    macro_rules! solve {
        ($n:literal) => {{
            let a = SMatrix::<f64, $n, $n>::from_fn(|i, j| k[i][j]);
            let b = SVector::<f64, $n>::from_fn(|i, _| r[i]);
            let tiny = a.amax() * 1e-14;
            let lu = a.lu();
            if lu
                .u()
                .diagonal()
                .iter()
                .any(|p| p.is_nan() || p.abs() <= tiny)
            {
                return Err(LinalgError::Singular);
            }
            let x = lu.solve(&b).ok_or(LinalgError::Singular)?;
            let mut s = [0.0f64; 4];
            s[..$n].copy_from_slice(x.as_slice());
            Ok(s)
        }};
    }
    match m {
        1 => solve!(1),
        2 => solve!(2),
        4 => solve!(4),
        _ => Err(LinalgError::Dimension(format!(
            "a block pair of Bartels-Stewart has 1, 2 or 4 unknowns, not {m}"
        ))),
    }
}

/// Solves `F P + P F^T + W = 0` by Bartels-Stewart; returns `P`.
pub fn lyapunov(f: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    RealSchur::new(f)?.solve_lyapunov(w)
}

/// Reference solver: dense Kronecker form `(I (x) F + F (x) I) vec P = -vec W` (small n only).
pub fn lyapunov_kronecker(f: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    let n = f.nrows();
    if f.ncols() != n || w.nrows() != n || w.ncols() != n {
        return Err(LinalgError::Dimension("F and W must be n x n".into()));
    }
    let id = DMatrix::<f64>::identity(n, n);
    let k = id.kronecker(f) + f.kronecker(&id);
    let rhs = -nalgebra::DVector::from_column_slice(w.as_slice());
    let sol = k.lu().solve(&rhs).ok_or(LinalgError::Singular)?;
    Ok(DMatrix::from_column_slice(n, n, sol.as_slice()))
}

/// Relative residual `|F P + P F^T + W|_F / max(|W|_F, |F|_F |P|_F)`.
pub fn lyapunov_residual(f: &DMatrix<f64>, p: &DMatrix<f64>, w: &DMatrix<f64>) -> f64 {
    let r = f * p + p * f.transpose() + w;
    let scale = w.norm().max(f.norm() * p.norm()).max(f64::MIN_POSITIVE);
    r.norm() / scale
}

/// Matrix exponential `e^A` by scaling and squaring with the degree-13 Pade approximant
/// (Higham 2005).
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, LinalgError> {
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::Dimension("expm needs a square matrix".into()));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(LinalgError::NonFinite);
    }
    let norm1 = (0..n)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm1 > THETA13 {
        (norm1 / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let a = a / 2f64.powi(s);
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_inner = &a6 * (&a6 * B[13] + &a4 * B[11] + &a2 * B[9]);
    let u = &a * (u_inner + &a6 * B[7] + &a4 * B[5] + &a2 * B[3] + &id * B[1]);
    let v = &a6 * (&a6 * B[12] + &a4 * B[10] + &a2 * B[8])
        + &a6 * B[6]
        + &a4 * B[4]
        + &a2 * B[2]
        + &id * B[0];
    let mut r = (&v - &u)
        .lu()
        .solve(&(&v + &u))
        .ok_or(LinalgError::Singular)?;
    for _ in 0..s {
        r = &r * &r;
    }
    if r.iter().any(|x| !x.is_finite()) {
        return Err(LinalgError::NonFinite);
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng_matrix(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1;
        DMatrix::from_fn(n, n, |_, _| 2.0 * xorshift(&mut s))
    }

    /// A random stable matrix: random A shifted so its spectral abscissa is -margin.
    fn random_stable(n: usize, seed: u64) -> DMatrix<f64> {
        let a = rng_matrix(n, seed) * 3.0;
        let s = RealSchur::new(&a).unwrap();
        let shift = s.spectral_abscissa() + 0.1 + 0.05 * (seed % 7) as f64;
        a - DMatrix::identity(n, n) * shift
    }

    #[test]
    fn random_stable_matrices_small_residual_and_psd() {
        for n in [1usize, 2, 3, 5, 7, 10, 14, 20] {
            for seed in 1..=25u64 {
                let f = random_stable(n, seed * 31 + n as u64);
                let b = rng_matrix(n, seed + 1000);
                let w = &b * b.transpose();
                let p = lyapunov(&f, &w).unwrap();
                let res = lyapunov_residual(&f, &p, &w);
                assert!(res < 1e-12, "n={n} seed={seed} residual {res}");
                assert!((&p - p.transpose()).norm() <= 1e-10 * p.norm());
                let min_eig = p.clone().symmetric_eigen().eigenvalues.min();
                assert!(min_eig > -1e-9 * p.norm(), "P not PSD: {min_eig}");
            }
        }
    }

    #[test]
    fn agrees_with_kronecker_dense_solve() {
        for n in 1..=7usize {
            for seed in 1..=10u64 {
                let f = random_stable(n, seed + 77);
                // Non-symmetric W too: the general Sylvester form is used for cross terms.
                let w = rng_matrix(n, seed + 500);
                let p = lyapunov(&f, &w).unwrap();
                let pk = lyapunov_kronecker(&f, &w).unwrap();
                let rel = (&p - &pk).norm() / pk.norm();
                assert!(rel < 1e-10, "n={n} seed={seed}: rel diff {rel}");
            }
        }
    }

    #[test]
    fn scalar_case_is_exact() {
        let f = DMatrix::from_element(1, 1, -2.0);
        let w = DMatrix::from_element(1, 1, 3.0);
        let p = lyapunov(&f, &w).unwrap();
        assert!((p[(0, 0)] - 0.75).abs() < 1e-15);
    }

    #[test]
    fn companion_matrix_does_not_hang() {
        // Companion matrices are among those that make an unbounded nalgebra 0.35 Schur loop.
        for n in [4usize, 6, 8, 12] {
            // Polynomial with roots -1, -2, ..., -n.
            let mut coeffs = vec![1.0f64];
            for r in 1..=n {
                let mut next = vec![0.0; coeffs.len() + 1];
                for (i, c) in coeffs.iter().enumerate() {
                    next[i] += c * r as f64;
                    next[i + 1] += c;
                }
                coeffs = next;
            }
            let mut f = DMatrix::<f64>::zeros(n, n);
            for i in 1..n {
                f[(i, i - 1)] = 1.0;
            }
            for i in 0..n {
                f[(i, n - 1)] = -coeffs[i];
            }
            match RealSchur::new(&f) {
                Ok(s) => {
                    let mut re: Vec<f64> = s.eigenvalues().iter().map(|e| e.0).collect();
                    re.sort_by(|a, b| b.total_cmp(a));
                    assert!((re[0] + 1.0).abs() < 1e-6 * n as f64, "{re:?}");
                    let w = DMatrix::identity(n, n);
                    let p = s.solve_lyapunov(&w).unwrap();
                    assert!(lyapunov_residual(&f, &p, &w) < 1e-9);
                }
                Err(e) => assert_eq!(e, LinalgError::SchurNoConvergence(n)),
            }
        }
    }

    #[test]
    fn rank_two_plus_identity_matrices() {
        // rank-2 + c I matrices, the other reported hang family.
        for seed in 1..=30u64 {
            let n = 8;
            let u = rng_matrix(n, seed);
            let mut r2 = DMatrix::<f64>::zeros(n, n);
            for k in 0..2 {
                r2 += u.column(k) * u.column(k + 2).transpose();
            }
            let f = r2 - DMatrix::identity(n, n) * 5.0;
            if let Ok(s) = RealSchur::new(&f) {
                let w = DMatrix::identity(n, n);
                if s.spectral_abscissa() < 0.0 {
                    let p = s.solve_lyapunov(&w).unwrap();
                    assert!(lyapunov_residual(&f, &p, &w) < 1e-10);
                }
            }
        }
    }

    #[test]
    fn singular_operator_is_an_error_not_a_panic() {
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]); // +-i: lambda_1 + lambda_2 = 0
        let w = DMatrix::identity(2, 2);
        assert!(lyapunov(&f, &w).is_err());
        let mut bad = DMatrix::identity(3, 3);
        bad[(0, 1)] = f64::NAN;
        assert_eq!(RealSchur::new(&bad).unwrap_err(), LinalgError::NonFinite);
    }

    #[test]
    fn expm_matches_known_cases() {
        // Rotation generator: exp([[0, t], [-t, 0]]) = [[cos, sin], [-sin, cos]].
        let t = 2.7;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, t, -t, 0.0]);
        let e = expm(&a).unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[t.cos(), t.sin(), -t.sin(), t.cos()]);
        assert!((e - want).norm() < 1e-13);
        // Semigroup property on a stiff random stable matrix with large norm.
        let f = random_stable(9, 5) * 40.0;
        let e1 = expm(&(&f * 0.3)).unwrap();
        let e2 = expm(&(&f * 0.6)).unwrap();
        assert!((&e1 * &e1 - &e2).norm() <= 1e-10 * e2.norm().max(1e-300) + 1e-14);
        // Jordan block: exp([[l, 1], [0, l]]) = e^l [[1, 1], [0, 1]].
        let j = DMatrix::from_row_slice(2, 2, &[-3.0, 1.0, 0.0, -3.0]);
        let ej = expm(&j).unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]) * (-3.0f64).exp();
        assert!((ej - want).norm() < 1e-15);
    }
}
