//! The linear algebra of the collocation system without a dense factorisation of it:
//! condensation of parameters (AUTO's scheme) and a structured elimination of the
//! reduced system.
//!
//! 1. Each interval's `m n` collocation equations involve its `(m - 1) n` interior node
//!    values, its two mesh-point values `X_j`, `X_{j+1}`, `T` and `lambda`. Gaussian
//!    elimination with partial pivoting of the interior columns inside the interval's
//!    block leaves `n` rows in `X_j, X_{j+1}, T, lambda` only; the bordering rows (phase,
//!    arclength) are reduced with the same pivot rows.
//! 2. The reduced rows form a block-bidiagonal system in `X_0 .. X_N`. The mesh values
//!    `X_1 .. X_{N-1}` are eliminated one after the other, each time with partial
//!    pivoting among the `2 n` rows that contain it, leaving `n` rows
//!    `P X_0 + Q X_N + E (T, lambda) = r`.
//! 3. Those rows, the periodicity `X_N - X_0` and the two borders form a dense system
//!    of size `2 n + 2`; back substitution recovers every node value.
//!
//! For the homogeneous variational problem the `n` rows that stage 1 leaves for interval
//! `j` read `A_j X_j + B_j X_{j+1} = 0`, so `-B_j^{-1} A_j` is the interval's transfer
//! matrix, and the monodromy matrix of the discretised variational equation is their
//! product. It is kept as its factors ([`Monodromy`]): the multipliers come from the
//! periodic QR algorithm on them, never from the product (AUTO's `-Q^{-1} P` of stage 2
//! is that product, and loses the trivial multiplier of a cycle near a saddle). Work and
//! storage grow linearly with `N`.

use nalgebra::{DMatrix, DVector};

use super::floquet::Monodromy;

/// The collocation Jacobian with its right-hand side, as assembled interval by interval.
#[derive(Clone, Debug)]
pub struct System {
    n: usize,
    m: usize,
    ntst: usize,
    /// Interval blocks, `m n` rows by `(m + 1) n + 3` columns, row-major. Columns:
    /// interior nodes `1..m`, node 0, node `m`, `T`, `lambda`, right-hand side.
    blocks: Vec<f64>,
    periodicity_rhs: Vec<f64>,
    borders: [Vec<f64>; 2],
    border_rhs: [f64; 2],
}

/// The state after stages 1 and 2.
struct Reduced {
    /// The final `n` rows `[P | Q | T lambda rhs]`.
    acc: Vec<f64>,
    /// Pivot rows of the elimination of `X_k`, `k = 1..N-1`.
    pivots: Vec<f64>,
    /// The bordering rows on `X_0 .. X_N, T, lambda, rhs` (only `X_0`, `X_N` nonzero).
    borders: [Vec<f64>; 2],
    /// The interval transfer matrices; `None` when one is singular.
    monodromy: Option<Monodromy>,
}

/// Rows of one interval block, for assembly.
pub struct Block<'a> {
    data: &'a mut [f64],
    width: usize,
}

impl Block<'_> {
    /// Row `r` of the block (`(m + 1) n + 3` entries).
    pub fn row(&mut self, r: usize) -> &mut [f64] {
        &mut self.data[r * self.width..(r + 1) * self.width]
    }
}

/// A solved system: the Newton step (or tangent) and the monodromy matrix.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The solution in the layout of the unknowns.
    pub x: Vec<f64>,
    /// The monodromy matrix as its interval factors, or `None` when a factor is singular.
    pub monodromy: Option<Monodromy>,
}

impl System {
    /// A zero system for dimension `n`, `m` collocation points and `ntst` intervals.
    pub fn new(n: usize, m: usize, ntst: usize) -> Self {
        let total = (ntst * m + 1) * n + 2;
        System {
            n,
            m,
            ntst,
            blocks: vec![0.0; ntst * m * n * Self::width(n, m)],
            periodicity_rhs: vec![0.0; n],
            borders: [vec![0.0; total], vec![0.0; total]],
            border_rhs: [0.0; 2],
        }
    }

    fn width(n: usize, m: usize) -> usize {
        (m + 1) * n + 3
    }

    /// First block column of local node `i` (`0..=m`) of an interval.
    pub fn local_column(n: usize, m: usize, i: usize) -> usize {
        match i {
            0 => (m - 1) * n,
            i if i == m => m * n,
            i => (i - 1) * n,
        }
    }

    /// Block column of `T`; `lambda` and the right-hand side follow.
    pub fn tail_column(n: usize, m: usize) -> usize {
        (m + 1) * n
    }

    /// The block of interval `j`.
    pub fn block_mut(&mut self, j: usize) -> Block<'_> {
        let width = Self::width(self.n, self.m);
        let size = self.m * self.n * width;
        Block {
            data: &mut self.blocks[j * size..(j + 1) * size],
            width,
        }
    }

    /// Right-hand side of the periodicity rows `u(1) - u(0)`.
    pub fn set_periodicity_rhs(&mut self, rhs: &[f64]) {
        self.periodicity_rhs.copy_from_slice(rhs);
    }

    /// Bordering row `r` (0 or 1).
    pub fn set_border(&mut self, r: usize, coefficients: &[f64], rhs: f64) {
        self.borders[r].copy_from_slice(coefficients);
        self.border_rhs[r] = rhs;
    }

    /// The whole system as a dense matrix and right-hand side, in the order of the
    /// unknowns. Only a test oracle and a benchmark baseline for [`System::solve`].
    pub fn to_dense(&self) -> (DMatrix<f64>, DVector<f64>) {
        let (n, m, ntst) = (self.n, self.m, self.ntst);
        let total = (ntst * m + 1) * n + 2;
        let width = Self::width(n, m);
        let mut a = DMatrix::zeros(total, total);
        let mut b = DVector::zeros(total);
        let tail = Self::tail_column(n, m);
        for j in 0..ntst {
            let block = &self.blocks[j * m * n * width..(j + 1) * m * n * width];
            for r in 0..m * n {
                let row = j * m * n + r;
                for i in 0..=m {
                    let col = Self::local_column(n, m, i);
                    for c in 0..n {
                        a[(row, (j * m + i) * n + c)] = block[r * width + col + c];
                    }
                }
                a[(row, total - 2)] = block[r * width + tail];
                a[(row, total - 1)] = block[r * width + tail + 1];
                b[row] = block[r * width + tail + 2];
            }
        }
        let end = ntst * m * n;
        for c in 0..n {
            a[(end + c, c)] = -1.0;
            a[(end + c, end + c)] = 1.0;
            b[end + c] = self.periodicity_rhs[c];
        }
        for r in 0..2 {
            for (col, v) in self.borders[r].iter().enumerate() {
                a[(total - 2 + r, col)] = *v;
            }
            b[total - 2 + r] = self.border_rhs[r];
        }
        (a, b)
    }

    /// Solves the system by condensation and structured elimination (module docs).
    /// `None` when a pivot vanishes or the final dense system is singular.
    pub fn solve(mut self) -> Option<Solution> {
        let reduced = self.reduce()?;
        let x = self.back_substitute(&reduced)?;
        Some(Solution {
            x,
            monodromy: reduced.monodromy,
        })
    }

    /// Only the monodromy matrix (stages 1 and 2), for a singular system such as the
    /// stationary solution at a Hopf point.
    pub fn monodromy(mut self) -> Option<Monodromy> {
        self.reduce()?.monodromy
    }

    /// The solution of the homogeneous linearised collocation equations (right-hand
    /// sides, `T` and `lambda` increments zero) with `u(0) = x0`, interval by interval:
    /// the node values, `N m + 1` of `n` each. Used for the eigenfunction of a Floquet
    /// multiplier; `None` if an interval's block is singular.
    pub fn propagate(&self, x0: &[f64]) -> Option<Vec<f64>> {
        let (n, m, ntst) = (self.n, self.m, self.ntst);
        let (r1, w1) = (m * n, Self::width(n, m));
        let mut nodes = vec![0.0; (ntst * m + 1) * n];
        nodes[..n].copy_from_slice(x0);
        for j in 0..ntst {
            let block = &self.blocks[j * r1 * w1..(j + 1) * r1 * w1];
            // Unknowns: interior nodes 1..m-1, then node m (block columns 0..(m-1)n and
            // m n..(m+1) n); node 0 is known.
            let a = DMatrix::from_fn(r1, r1, |r, c| {
                let col = if c < (m - 1) * n { c } else { c + n };
                block[r * w1 + col]
            });
            let left = &nodes[j * m * n..(j * m + 1) * n];
            let b = DVector::from_fn(r1, |r, _| {
                -(0..n)
                    .map(|c| block[r * w1 + (m - 1) * n + c] * left[c])
                    .sum::<f64>()
            });
            let z = a.lu().solve(&b)?;
            nodes[(j * m + 1) * n..((j + 1) * m + 1) * n].copy_from_slice(z.as_slice());
        }
        nodes.iter().all(|v| v.is_finite()).then_some(nodes)
    }

    /// Stages 1 and 2: condensation and elimination of the inner mesh values.
    fn reduce(&mut self) -> Option<Reduced> {
        let (n, m, ntst) = (self.n, self.m, self.ntst);
        let (k1, r1, w1) = ((m - 1) * n, m * n, Self::width(n, m));
        let total = (ntst * m + 1) * n + 2;
        // Reduced borders: columns X_0 .. X_N, T, lambda, rhs.
        let wr = (ntst + 1) * n + 3;
        let mut rb = [vec![0.0; wr], vec![0.0; wr]];
        for (r, reduced) in rb.iter_mut().enumerate() {
            for jj in 0..=ntst {
                reduced[jj * n..(jj + 1) * n]
                    .copy_from_slice(&self.borders[r][jj * m * n..(jj * m + 1) * n]);
            }
            reduced[wr - 3] = self.borders[r][total - 2];
            reduced[wr - 2] = self.borders[r][total - 1];
            reduced[wr - 1] = self.border_rhs[r];
        }
        // Stage 1: condensation of the interior nodes.
        let mut local = vec![0.0; w1];
        let mut transfers = Some(Vec::with_capacity(ntst));
        for j in 0..ntst {
            let block = &mut self.blocks[j * r1 * w1..(j + 1) * r1 * w1];
            if !eliminate(block, r1, w1, k1) {
                return None;
            }
            if let Some(list) = transfers.as_mut() {
                match transfer(block, n, w1, k1) {
                    Some(t) => list.push(t),
                    None => transfers = None,
                }
            }
            for (r, reduced) in rb.iter_mut().enumerate() {
                for i in 1..m {
                    local[(i - 1) * n..i * n]
                        .copy_from_slice(&self.borders[r][(j * m + i) * n..(j * m + i + 1) * n]);
                }
                local[k1..k1 + 2 * n].copy_from_slice(&reduced[j * n..(j + 2) * n]);
                local[k1 + 2 * n..].copy_from_slice(&reduced[wr - 3..]);
                reduce_row(&mut local, block, w1, k1);
                reduced[j * n..(j + 2) * n].copy_from_slice(&local[k1..k1 + 2 * n]);
                reduced[wr - 3..].copy_from_slice(&local[k1 + 2 * n..]);
            }
        }
        // Stage 2: elimination of X_1 .. X_{N-1}. acc rows: [X_0 | X_k | T lambda rhs].
        let wa = 2 * n + 3;
        let mut acc = vec![0.0; n * wa];
        for r in 0..n {
            acc[r * wa..(r + 1) * wa]
                .copy_from_slice(&self.blocks[(k1 + r) * w1 + k1..(k1 + r + 1) * w1]);
        }
        let w2 = 3 * n + 3;
        let mut pivots = vec![0.0; ntst.saturating_sub(1) * n * w2];
        let mut work = vec![0.0; 2 * n * w2];
        let mut local2 = vec![0.0; w2];
        for kk in 1..ntst {
            work.fill(0.0);
            for r in 0..n {
                let a = &acc[r * wa..(r + 1) * wa];
                let row = &mut work[r * w2..(r + 1) * w2];
                row[..n].copy_from_slice(&a[n..2 * n]);
                row[n..2 * n].copy_from_slice(&a[..n]);
                row[3 * n..].copy_from_slice(&a[2 * n..]);
                let b = &self.blocks[(kk * r1 + k1 + r) * w1 + k1..(kk * r1 + k1 + r + 1) * w1];
                let row = &mut work[(n + r) * w2..(n + r + 1) * w2];
                row[..n].copy_from_slice(&b[..n]);
                row[2 * n..3 * n].copy_from_slice(&b[n..2 * n]);
                row[3 * n..].copy_from_slice(&b[2 * n..]);
            }
            if !eliminate(&mut work, 2 * n, w2, n) {
                return None;
            }
            pivots[(kk - 1) * n * w2..kk * n * w2].copy_from_slice(&work[..n * w2]);
            for r in 0..n {
                let row = &work[(n + r) * w2..(n + r + 1) * w2];
                let a = &mut acc[r * wa..(r + 1) * wa];
                a[..n].copy_from_slice(&row[n..2 * n]);
                a[n..2 * n].copy_from_slice(&row[2 * n..3 * n]);
                a[2 * n..].copy_from_slice(&row[3 * n..]);
            }
            for reduced in rb.iter_mut() {
                local2[..n].copy_from_slice(&reduced[kk * n..(kk + 1) * n]);
                local2[n..2 * n].copy_from_slice(&reduced[..n]);
                local2[2 * n..3 * n].copy_from_slice(&reduced[(kk + 1) * n..(kk + 2) * n]);
                local2[3 * n..].copy_from_slice(&reduced[wr - 3..]);
                reduce_row(&mut local2, &work, w2, n);
                reduced[..n].copy_from_slice(&local2[n..2 * n]);
                reduced[(kk + 1) * n..(kk + 2) * n].copy_from_slice(&local2[2 * n..3 * n]);
                reduced[wr - 3..].copy_from_slice(&local2[3 * n..]);
            }
        }
        Some(Reduced {
            acc,
            pivots,
            borders: rb,
            monodromy: transfers.map(Monodromy::from_factors),
        })
    }

    /// Stage 3 and back substitution.
    fn back_substitute(&self, reduced: &Reduced) -> Option<Vec<f64>> {
        let (n, m, ntst) = (self.n, self.m, self.ntst);
        let (k1, r1, w1) = ((m - 1) * n, m * n, Self::width(n, m));
        let total = (ntst * m + 1) * n + 2;
        let (wa, w2, wr) = (2 * n + 3, 3 * n + 3, (ntst + 1) * n + 3);
        let (acc, pivots, rb) = (&reduced.acc, &reduced.pivots, &reduced.borders);
        // Stage 3: dense (2n + 2) system in X_0, X_N, T, lambda.
        let d = 2 * n + 2;
        let mut a = DMatrix::zeros(d, d);
        let mut b = DVector::zeros(d);
        for r in 0..n {
            for c in 0..d {
                a[(r, c)] = acc[r * wa + c];
            }
            b[r] = acc[r * wa + d];
            a[(n + r, r)] = -1.0;
            a[(n + r, n + r)] = 1.0;
            b[n + r] = self.periodicity_rhs[r];
        }
        for (r, reduced) in rb.iter().enumerate() {
            for c in 0..n {
                a[(2 * n + r, c)] = reduced[c];
                a[(2 * n + r, n + c)] = reduced[ntst * n + c];
            }
            a[(2 * n + r, 2 * n)] = reduced[wr - 3];
            a[(2 * n + r, 2 * n + 1)] = reduced[wr - 2];
            b[2 * n + r] = reduced[wr - 1];
        }
        let z = a.lu().solve(&b)?;
        if z.iter().any(|v| !v.is_finite()) {
            return None;
        }
        // Back substitution.
        let mut x = vec![0.0; total];
        let (period, lambda) = (z[2 * n], z[2 * n + 1]);
        x[total - 2] = period;
        x[total - 1] = lambda;
        let mut mesh_values = vec![0.0; (ntst + 1) * n];
        mesh_values[..n].copy_from_slice(&z.as_slice()[..n]);
        mesh_values[ntst * n..].copy_from_slice(&z.as_slice()[n..2 * n]);
        let mut known = vec![0.0; 2 * n + 2];
        for kk in (1..ntst).rev() {
            known[..n].copy_from_slice(&mesh_values[..n]);
            known[n..2 * n].copy_from_slice(&mesh_values[(kk + 1) * n..(kk + 2) * n]);
            known[2 * n] = period;
            known[2 * n + 1] = lambda;
            let u = &pivots[(kk - 1) * n * w2..kk * n * w2];
            back_solve(u, w2, n, &known, &mut mesh_values[kk * n..(kk + 1) * n]);
        }
        let mut interior = vec![0.0; k1];
        for j in 0..ntst {
            known[..2 * n].copy_from_slice(&mesh_values[j * n..(j + 2) * n]);
            known[2 * n] = period;
            known[2 * n + 1] = lambda;
            back_solve(
                &self.blocks[j * r1 * w1..(j + 1) * r1 * w1],
                w1,
                k1,
                &known,
                &mut interior,
            );
            x[j * m * n..(j * m + 1) * n].copy_from_slice(&mesh_values[j * n..(j + 1) * n]);
            x[(j * m + 1) * n..((j + 1) * m) * n].copy_from_slice(&interior);
        }
        x[ntst * m * n..(ntst * m + 1) * n].copy_from_slice(&mesh_values[ntst * n..]);
        Some(x)
    }
}

/// Gaussian elimination with partial pivoting of the first `k` columns of the row-major
/// `rows x width` matrix `a`, pivots chosen among all rows. Afterwards rows `0..k` are
/// upper triangular in those columns and rows `k..` are zero there. `false` if a pivot
/// column is zero or not finite.
fn eliminate(a: &mut [f64], rows: usize, width: usize, k: usize) -> bool {
    for c in 0..k {
        let mut pivot = c;
        let mut best = a[c * width + c].abs();
        for r in c + 1..rows {
            let v = a[r * width + c].abs();
            if v > best {
                pivot = r;
                best = v;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if pivot != c {
            for col in 0..width {
                a.swap(c * width + col, pivot * width + col);
            }
        }
        let p = a[c * width + c];
        for r in c + 1..rows {
            let factor = a[r * width + c] / p;
            if factor != 0.0 {
                a[r * width + c] = 0.0;
                for col in c + 1..width {
                    a[r * width + col] -= factor * a[c * width + col];
                }
            }
        }
    }
    true
}

/// Eliminates the first `k` entries of the row `v` with the pivot rows `0..k` of `u`.
fn reduce_row(v: &mut [f64], u: &[f64], width: usize, k: usize) {
    for c in 0..k {
        let factor = v[c] / u[c * width + c];
        if factor != 0.0 {
            for col in c..width {
                v[col] -= factor * u[c * width + col];
            }
        }
    }
}

/// Back substitution in the pivot rows `0..k` of `u`: the unknowns of columns `0..k`
/// from the known values of columns `k..width - 1` (the last column is the rhs).
fn back_solve(u: &[f64], width: usize, k: usize, known: &[f64], out: &mut [f64]) {
    for c in (0..k).rev() {
        let row = &u[c * width..(c + 1) * width];
        let mut s = row[width - 1];
        for c2 in c + 1..k {
            s -= row[c2] * out[c2];
        }
        for (col, v) in known.iter().enumerate() {
            s -= row[k + col] * v;
        }
        out[c] = s / row[c];
    }
}

/// The transfer matrix `-B^{-1} A` of one condensed interval block, whose last `n` rows
/// read `A X_j + B X_{j+1} + ... = r` after the interior nodes (columns `0..k1`) are
/// eliminated.
fn transfer(block: &[f64], n: usize, width: usize, k1: usize) -> Option<DMatrix<f64>> {
    let a = DMatrix::from_fn(n, n, |r, c| block[(k1 + r) * width + k1 + c]);
    let b = DMatrix::from_fn(n, n, |r, c| block[(k1 + r) * width + k1 + n + c]);
    b.lu()
        .solve(&(-a))
        .filter(|t| t.iter().all(|v| v.is_finite()))
}
