//! The minimally augmented systems of the folds and period doublings of cycles in two
//! parameters (Govaerts, Kuznetsov and Dhooge 2005; as in MATCONT), on the collocation
//! discretisation of [`super::collocation`].
//!
//! A point of such a curve is `y = (u, T, p1, p2)`: the node values of the orbit, its
//! period and the two parameters. It solves the collocation and periodicity equations
//! `G(y) = 0`, the integral phase condition and one scalar equation `g(y) = 0` read off
//! a bordered linear system:
//!
//! - fold (LPC): `[[G_(u,T), b], [c^T, 0]] [v; g] = [0; 1]`, where `G_(u,T)` is the
//!   Jacobian of the collocation, periodicity and phase equations in the orbit and the
//!   period, singular exactly at a fold of cycles;
//! - period doubling (PD): `[[L, b], [c^T, 0]] [v; g] = [0; 1]`, where `L` is the
//!   collocation of the variational equation `v' = T f_x(u(t)) v` with the
//!   anti-periodic condition `v(1) + v(0) = 0`, singular exactly where a multiplier is
//!   `-1`.
//!
//! Its gradient is exact: `g_y = -w^T (M_y) v` with `w` from the transposed system, and
//! `(f_x)_y v` from hyper-dual second derivatives of `f` at every collocation point.
//! Both systems and the Newton matrix of the curve (collocation, periodicity, phase,
//! `g_y` and the arclength row) are assembled as sparse matrices and factored by faer's
//! sparse LU (left-looking, for the dense bordering rows), whose transposed solve gives
//! `w`. The borders `b`, `c` are replaced by the current `w`, `v` after every accepted
//! point.

use nalgebra::DMatrix;

use crate::codim2::eval2::Eval2;
use crate::problem::DynProblem;
use crate::sparse_lu::{SparseLu, Variant};

use super::collocation::Discretisation;

/// The bifurcation of cycles a curve in two parameters follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CycleBifurcation {
    /// A fold (limit point) of cycles, `LPC`.
    Fold,
    /// A period doubling (flip), `PD`.
    PeriodDoubling,
}

/// `f` and its Jacobian `[f_x | f_p1 | f_p2]` at every collocation point of an orbit, with
/// the collocation residual there.
pub(crate) struct Samples {
    n: usize,
    /// `(u(t_jk), p1, p2)` at every collocation point, `n + 2` values each.
    z: Vec<f64>,
    /// Column-major `n x (n + 2)` Jacobian at every collocation point.
    jac: Vec<f64>,
    /// `f` at every collocation point.
    f: Vec<f64>,
    /// The collocation residual `u' - T f` at every collocation point, then the
    /// periodicity residual `u(1) - u(0)`.
    residual: Vec<f64>,
}

impl Samples {
    /// The samples of the curve point `y = (u, T, p1, p2)`.
    pub fn at<P: DynProblem + ?Sized>(
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
    ) -> Self {
        let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
        let points = disc.ntst() * m;
        let nodes = disc.nodes() * n;
        let period = y[nodes];
        let mut samples = Samples {
            n,
            z: vec![0.0; points * (n + 2)],
            jac: vec![0.0; points * n * (n + 2)],
            f: vec![0.0; points * n],
            residual: vec![0.0; points * n + n],
        };
        let mut jac = DMatrix::zeros(n, n + 2);
        let mut du = vec![0.0; n];
        for j in 0..disc.ntst() {
            let h = disc.mesh[j + 1] - disc.mesh[j];
            for k in 0..m {
                let s = j * m + k;
                let values = &disc.basis.values[k * q..(k + 1) * q];
                let derivatives = &disc.basis.derivatives[k * q..(k + 1) * q];
                let z = &mut samples.z[s * (n + 2)..(s + 1) * (n + 2)];
                z[n] = y[nodes + 1];
                z[n + 1] = y[nodes + 2];
                du.fill(0.0);
                for i in 0..q {
                    for c in 0..n {
                        let u = y[(j * m + i) * n + c];
                        z[c] += values[i] * u;
                        du[c] += derivatives[i] / h * u;
                    }
                }
                let f = &mut samples.f[s * n..(s + 1) * n];
                eval.jacobian(z, f, &mut jac);
                samples.jac[s * n * (n + 2)..(s + 1) * n * (n + 2)].copy_from_slice(jac.as_slice());
                for c in 0..n {
                    samples.residual[s * n + c] = du[c] - period * f[c];
                }
            }
        }
        let end = points * n;
        for c in 0..n {
            samples.residual[end + c] = y[end + c] - y[c];
        }
        samples
    }

    /// `d f_c / d z_l` at collocation point `s` (`l < n`: state, `n`, `n + 1`: the
    /// parameters).
    fn jac(&self, s: usize, c: usize, l: usize) -> f64 {
        self.jac[s * self.n * (self.n + 2) + l * self.n + c]
    }

    /// The collocation and periodicity residual.
    pub fn residual(&self) -> &[f64] {
        &self.residual
    }
}

/// A square sparse matrix collected entry by entry (repeated entries add up).
pub(crate) struct Triplets {
    dim: usize,
    /// `(column, row)` of every entry, in the order pushed.
    keys: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl Triplets {
    fn new(dim: usize) -> Self {
        Triplets {
            dim,
            keys: Vec::new(),
            values: Vec::new(),
        }
    }

    fn push(&mut self, row: usize, col: usize, value: f64) {
        self.keys.push((col, row));
        self.values.push(value);
    }
}

/// The compressed-column structure of a [`Triplets`] sequence and where each pushed entry
/// goes in its values.
struct Structure {
    keys: Vec<(usize, usize)>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Position in the compressed values of every pushed entry.
    slot: Vec<usize>,
}

impl Structure {
    fn of(matrix: &Triplets) -> Self {
        let mut order: Vec<usize> = (0..matrix.keys.len()).collect();
        order.sort_unstable_by_key(|&i| matrix.keys[i]);
        let mut col_ptr = vec![0; matrix.dim + 1];
        let mut row_idx = Vec::with_capacity(order.len());
        let mut slot = vec![0; order.len()];
        let mut last = None;
        for &i in &order {
            let (col, row) = matrix.keys[i];
            if last != Some((col, row)) {
                row_idx.push(row);
                col_ptr[col + 1] += 1;
                last = Some((col, row));
            }
            slot[i] = row_idx.len() - 1;
        }
        for c in 0..matrix.dim {
            col_ptr[c + 1] += col_ptr[c];
        }
        Structure {
            keys: matrix.keys.clone(),
            col_ptr,
            row_idx,
            slot,
        }
    }
}

/// A sparse LU that keeps its symbolic analysis, and the map from pushed entries to its
/// compressed values, while the sequence of pushed entries repeats (every assembly of a
/// curve's matrices pushes the same entries in the same order, zeros included).
#[derive(Default)]
pub(crate) struct SparseSolver {
    analysed: Option<(Structure, SparseLu)>,
    values: Vec<f64>,
}

impl SparseSolver {
    /// Factors `matrix`; `false` when the analysis or a pivot fails.
    fn factor(&mut self, matrix: Triplets) -> bool {
        let same = self
            .analysed
            .as_ref()
            .is_some_and(|(structure, _)| structure.keys == matrix.keys);
        if !same {
            let structure = Structure::of(&matrix);
            let Some(lu) = SparseLu::new(
                matrix.dim,
                &structure.col_ptr,
                &structure.row_idx,
                Variant::Simplicial,
            ) else {
                self.analysed = None;
                return false;
            };
            self.analysed = Some((structure, lu));
        }
        let (structure, lu) = self.analysed.as_mut().expect("analysed above");
        self.values.clear();
        self.values.resize(structure.row_idx.len(), 0.0);
        for (&k, v) in structure.slot.iter().zip(&matrix.values) {
            self.values[k] += v;
        }
        lu.factor(&structure.col_ptr, &structure.row_idx, &self.values)
    }

    fn solve(&mut self, b: &mut [f64]) -> bool {
        self.analysed.as_mut().is_some_and(|(_, lu)| lu.solve(b))
    }

    fn solve_transpose(&mut self, b: &mut [f64]) -> bool {
        self.analysed
            .as_mut()
            .is_some_and(|(_, lu)| lu.solve_transpose(b))
    }
}

/// The collocation rows of `v' - T f_x(u) v` in the node columns.
fn push_collocation(t: &mut Triplets, disc: &Discretisation, samples: &Samples, period: f64) {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for k in 0..m {
            let s = j * m + k;
            let values = &disc.basis.values[k * q..(k + 1) * q];
            let derivatives = &disc.basis.derivatives[k * q..(k + 1) * q];
            for c in 0..n {
                let row = s * n + c;
                for i in 0..q {
                    for c2 in 0..n {
                        let mut a = -period * values[i] * samples.jac(s, c, c2);
                        if c2 == c {
                            a += derivatives[i] / h;
                        }
                        t.push(row, (j * m + i) * n + c2, a);
                    }
                }
            }
        }
    }
}

/// Rows `end..end + n` of the boundary condition `v(1) + sign v(0)`.
fn push_boundary(t: &mut Triplets, disc: &Discretisation, sign: f64) {
    let n = disc.n;
    let end = disc.ntst() * disc.ncol() * n;
    for c in 0..n {
        t.push(end + c, end + c, 1.0);
        t.push(end + c, c, sign);
    }
}

/// The operator that is singular at the bifurcation: `G_(u,T)` with the phase row `phase`
/// (fold, `N + 1` square) or `L` (period doubling, `N` square), `N` the node unknowns.
fn push_operator(
    t: &mut Triplets,
    kind: CycleBifurcation,
    disc: &Discretisation,
    samples: &Samples,
    period: f64,
    phase: &[f64],
) {
    push_collocation(t, disc, samples, period);
    let nodes = disc.nodes() * disc.n;
    match kind {
        CycleBifurcation::Fold => {
            push_boundary(t, disc, -1.0);
            for s in 0..nodes - disc.n {
                t.push(s, nodes, -samples.f[s]);
            }
            for (i, &a) in phase[..nodes].iter().enumerate() {
                t.push(nodes, i, a);
            }
        }
        CycleBifurcation::PeriodDoubling => push_boundary(t, disc, 1.0),
    }
}

/// Size of the singular operator of `kind` on the mesh of `disc`.
pub(crate) fn operator_size(kind: CycleBifurcation, disc: &Discretisation) -> usize {
    let nodes = disc.nodes() * disc.n;
    match kind {
        CycleBifurcation::Fold => nodes + 1,
        CycleBifurcation::PeriodDoubling => nodes,
    }
}

/// The test function `g` at a point, with the null vectors and the gradient.
pub(crate) struct TestFunction {
    /// `g`, zero on the curve.
    pub g: f64,
    /// Right null vector (approximate) `v` of the singular operator.
    pub v: Vec<f64>,
    /// Left null vector (approximate) `w`.
    pub w: Vec<f64>,
    /// `g_y` over the curve's unknowns `(u, T, p1, p2)`.
    pub gradient: Vec<f64>,
}

/// The bordered systems of one curve, with their factorisations.
pub(crate) struct Bordered {
    kind: CycleBifurcation,
    /// The borders: `b` (a column over the operator's rows), `c` (a row over its columns).
    pub b: Vec<f64>,
    /// See `b`.
    pub c: Vec<f64>,
    bordered: SparseSolver,
    newton: SparseSolver,
}

impl Bordered {
    /// The systems of `kind` with the borders `b` and `c`.
    pub fn new(kind: CycleBifurcation, b: Vec<f64>, c: Vec<f64>) -> Self {
        Bordered {
            kind,
            b,
            c,
            bordered: SparseSolver::default(),
            newton: SparseSolver::default(),
        }
    }

    /// Approximate right and left null vectors of the singular operator at `y` by two
    /// steps of inverse iteration each (unit length), to start the borders with; `None`
    /// when the operator cannot be factored.
    pub fn null_vectors<P: DynProblem + ?Sized>(
        kind: CycleBifurcation,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        phase: &[f64],
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let samples = Samples::at(eval, disc, y);
        let size = operator_size(kind, disc);
        let mut t = Triplets::new(size);
        push_operator(
            &mut t,
            kind,
            disc,
            &samples,
            y[disc.nodes() * disc.n],
            phase,
        );
        let mut solver = SparseSolver::default();
        if !solver.factor(t) {
            return None;
        }
        let start: Vec<f64> = (0..size).map(|i| 1.0 + 0.1 * (i as f64).sin()).collect();
        let (mut v, mut w) = (start.clone(), start);
        for _ in 0..2 {
            if !(solver.solve(&mut v) && solver.solve_transpose(&mut w)) {
                return None;
            }
            normalise(&mut v)?;
            normalise(&mut w)?;
        }
        Some((v, w))
    }

    /// `g`, `v`, `w` and `g_y` at the curve point `y` with the samples `samples` and the
    /// phase row `phase`.
    pub fn test_function<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        phase: &[f64],
    ) -> Option<TestFunction> {
        let size = operator_size(self.kind, disc);
        let period = y[disc.nodes() * disc.n];
        let mut t = Triplets::new(size + 1);
        push_operator(&mut t, self.kind, disc, samples, period, phase);
        // Every entry of the borders, zero or not, so that the structure repeats.
        for (r, &b) in self.b.iter().enumerate() {
            t.push(r, size, b);
        }
        for (col, &c) in self.c.iter().enumerate() {
            t.push(size, col, c);
        }
        if !self.bordered.factor(t) {
            return None;
        }
        let mut v = vec![0.0; size + 1];
        v[size] = 1.0;
        let mut w = v.clone();
        if !(self.bordered.solve(&mut v) && self.bordered.solve_transpose(&mut w)) {
            return None;
        }
        let g = v[size];
        v.truncate(size);
        w.truncate(size);
        let gradient = self.gradient(eval, disc, y, samples, &v, &w);
        Some(TestFunction { g, v, w, gradient })
    }

    /// `g_y = -w^T (M_y) v`: only the collocation rows of the operator depend on `y`.
    fn gradient<P: DynProblem + ?Sized>(
        &self,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        v: &[f64],
        w: &[f64],
    ) -> Vec<f64> {
        let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
        let nodes = disc.nodes() * n;
        let period = y[nodes];
        // The period component of v enters a fold's operator through the column -f.
        let v_period = match self.kind {
            CycleBifurcation::Fold => v[nodes],
            CycleBifurcation::PeriodDoubling => 0.0,
        };
        let mut dh = vec![0.0; nodes + 3];
        let mut vs = vec![0.0; n];
        let mut second = DMatrix::zeros(n, n + 2);
        let mut dz = vec![0.0; n + 2];
        for j in 0..disc.ntst() {
            for k in 0..m {
                let s = j * m + k;
                let values = &disc.basis.values[k * q..(k + 1) * q];
                vs.fill(0.0);
                for i in 0..q {
                    for c in 0..n {
                        vs[c] += values[i] * v[(j * m + i) * n + c];
                    }
                }
                let ws = &w[s * n..(s + 1) * n];
                let z = &samples.z[s * (n + 2)..(s + 1) * (n + 2)];
                eval.jacobian_times_derivative(z, &vs, &mut second);
                // h_s = w_s . (v' - T f_x v - v_T f) at this collocation point.
                let mut fx_v = 0.0;
                for l in 0..n + 2 {
                    let mut a = 0.0;
                    let mut b = 0.0;
                    for c in 0..n {
                        a += ws[c] * second[(c, l)];
                        b += ws[c] * samples.jac(s, c, l);
                    }
                    dz[l] = -period * a - v_period * b;
                    if l < n {
                        fx_v += b * vs[l];
                    }
                }
                dh[nodes] -= fx_v;
                for i in 0..q {
                    for c in 0..n {
                        dh[(j * m + i) * n + c] += values[i] * dz[c];
                    }
                }
                dh[nodes + 1] += dz[n];
                dh[nodes + 2] += dz[n + 1];
            }
        }
        for d in &mut dh {
            *d = -*d;
        }
        dh
    }

    /// Solves the Newton system of the curve at `y`: collocation and periodicity rows with
    /// the residual of `samples`, the phase row `phase` (value `phase . u`), the row of
    /// `g` and the last row `last` with the residual `last_residual`. Returns the
    /// correction; with `rhs` given, solves for that right-hand side instead.
    #[allow(clippy::too_many_arguments)]
    pub fn newton_step(
        &mut self,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        phase: &[f64],
        test: &TestFunction,
        last: &[f64],
        rhs: Option<Vec<f64>>,
        last_residual: f64,
    ) -> Option<Vec<f64>> {
        let n = disc.n;
        let nodes = disc.nodes() * n;
        let dim = nodes + 3;
        let period = y[nodes];
        let mut t = Triplets::new(dim);
        push_collocation(&mut t, disc, samples, period);
        push_boundary(&mut t, disc, -1.0);
        let colloc = nodes - n;
        for s in 0..colloc {
            let (point, c) = (s / n, s % n);
            t.push(s, nodes, -samples.f[s]);
            t.push(s, nodes + 1, -period * samples.jac(point, c, n));
            t.push(s, nodes + 2, -period * samples.jac(point, c, n + 1));
        }
        // Every entry of the dense rows, zero or not, so that the structure repeats.
        let dense_row = |t: &mut Triplets, row: usize, coefficients: &[f64]| {
            for (i, &a) in coefficients.iter().enumerate() {
                t.push(row, i, a);
            }
        };
        dense_row(&mut t, nodes, &phase[..nodes]);
        dense_row(&mut t, nodes + 1, &test.gradient);
        dense_row(&mut t, nodes + 2, last);
        if !self.newton.factor(t) {
            return None;
        }
        let mut x = match rhs {
            Some(rhs) => rhs,
            None => {
                let mut r: Vec<f64> = samples.residual().iter().map(|v| -v).collect();
                r.push(
                    -phase[..nodes]
                        .iter()
                        .zip(y)
                        .map(|(a, b)| a * b)
                        .sum::<f64>(),
                );
                r.push(-test.g);
                r.push(-last_residual);
                r
            }
        };
        (self.newton.solve(&mut x) && x.iter().all(|v| v.is_finite())).then_some(x)
    }
}

/// Scales `v` to unit Euclidean length; `None` for a zero or non-finite vector.
pub(crate) fn normalise(v: &mut [f64]) -> Option<()> {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    for x in v.iter_mut() {
        *x /= norm;
    }
    Some(())
}
