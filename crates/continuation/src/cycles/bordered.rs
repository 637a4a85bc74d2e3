//! The minimally augmented systems of the folds, period doublings and Neimark-Sacker
//! bifurcations of cycles in two parameters (Govaerts, Kuznetsov and Dhooge 2005; as in
//! MATCONT), on the collocation discretisation of [`super::collocation`].
//!
//! A point of such a curve is `y = (u, T, p1, p2)` (and `kappa` on a Neimark-Sacker
//! curve): the node values of the orbit, its period and the two parameters. It solves the
//! collocation and periodicity equations `G(y) = 0`, the integral phase condition and one
//! or two scalar equations read off a bordered linear system
//! `[[L, B], [C^T, 0]] [V; G] = [0; I]`:
//!
//! - fold (LPC): `L = G_(u,T)`, the Jacobian of the collocation, periodicity and phase
//!   equations in the orbit and the period, singular exactly at a fold of cycles; `g = G`
//!   (one border);
//! - period doubling (PD): `L` the collocation of the variational equation
//!   `v' = T f_x(u(t)) v` with the anti-periodic condition `v(1) + v(0) = 0`, singular
//!   exactly where a multiplier is `-1`; `g = G`;
//! - Neimark-Sacker (NS): `L` the variational equation collocated over two periods with
//!   `v_2(0) = v_1(1)` and `v_2(1) - 2 kappa v_1(1) + v_1(0) = 0`, which has a
//!   two-dimensional kernel exactly where the monodromy matrix has the multipliers
//!   `kappa +- i sqrt(1 - kappa^2)` (or, for `|kappa| > 1`, a real pair `mu`, `1/mu`: a
//!   neutral saddle cycle); two borders, and two of the four entries of the `2 x 2` block
//!   `G` as equations, as on the Hopf curve of equilibria.
//!
//! The gradients are exact: `G_ij,y = -w_i^T (L_y) v_j` with `w_i` from the transposed
//! system, and `(f_x)_y v` from hyper-dual second derivatives of `f` at every collocation
//! point. The bordered systems and the Newton matrix of the curve (collocation,
//! periodicity, phase, the equations' gradients and the arclength row) are assembled as
//! sparse matrices and factored by faer's sparse LU (left-looking, for the dense bordering
//! rows), whose transposed solve gives `w`. The borders are replaced by the current null
//! vectors after every accepted point.

use nalgebra::DMatrix;

use crate::codim2::eval2::Eval2;
use crate::problem::DynProblem;

use super::collocation::Discretisation;
use super::sparse_system::{SparseSolver, Triplets};

/// The bifurcation of cycles a curve in two parameters follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CycleBifurcation {
    /// A fold (limit point) of cycles, `LPC`.
    Fold,
    /// A period doubling (flip), `PD`.
    PeriodDoubling,
    /// A Neimark-Sacker (torus) bifurcation, `NS`: multipliers `e^(+-i theta)`.
    NeimarkSacker,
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

/// The collocation rows of `v' - T f_x(u) v` in the node columns, from row `row0` and
/// column `col0` on.
fn push_collocation(
    t: &mut Triplets,
    disc: &Discretisation,
    samples: &Samples,
    period: f64,
    (row0, col0): (usize, usize),
) {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for k in 0..m {
            let s = j * m + k;
            let values = &disc.basis.values[k * q..(k + 1) * q];
            let derivatives = &disc.basis.derivatives[k * q..(k + 1) * q];
            for c in 0..n {
                let row = row0 + s * n + c;
                for i in 0..q {
                    for c2 in 0..n {
                        let mut a = -period * values[i] * samples.jac(s, c, c2);
                        if c2 == c {
                            a += derivatives[i] / h;
                        }
                        t.push(row, col0 + (j * m + i) * n + c2, a);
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

impl CycleBifurcation {
    /// Unknowns of a curve point beyond `(u, T, p1, p2)`: `kappa = cos theta` of the
    /// critical multipliers `e^(+-i theta)` on a Neimark-Sacker curve.
    pub fn extra_unknowns(self) -> usize {
        match self {
            CycleBifurcation::NeimarkSacker => 1,
            _ => 0,
        }
    }

    /// Dimension of the null space of the singular operator, and so the number of border
    /// columns and rows: 2 for a Neimark-Sacker curve (the real and imaginary parts of
    /// the critical eigenfunction), 1 otherwise.
    pub fn borders(self) -> usize {
        match self {
            CycleBifurcation::NeimarkSacker => 2,
            _ => 1,
        }
    }
}

/// The operator that is singular at the bifurcation, at the curve point `y` (`N` the
/// node unknowns): `G_(u,T)` with the phase row `phase` (fold, `N + 1` square), `L` with
/// `v(1) + v(0) = 0` (period doubling, `N` square), or, for a Neimark-Sacker point, the
/// variational equation collocated over two periods, `v_2(0) = v_1(1)` and
/// `v_2(1) - 2 kappa v_1(1) + v_1(0) = 0` (`2 N` square): singular exactly where
/// `M^2 - 2 kappa M + I` is, `M` the monodromy matrix.
fn push_operator(
    t: &mut Triplets,
    kind: CycleBifurcation,
    disc: &Discretisation,
    samples: &Samples,
    y: &[f64],
    phase: &[f64],
) {
    let (n, nodes) = (disc.n, disc.nodes() * disc.n);
    let period = y[nodes];
    push_collocation(t, disc, samples, period, (0, 0));
    match kind {
        CycleBifurcation::Fold => {
            push_boundary(t, disc, -1.0);
            for s in 0..nodes - n {
                t.push(s, nodes, -samples.f[s]);
            }
            for (i, &a) in phase[..nodes].iter().enumerate() {
                t.push(nodes, i, a);
            }
        }
        CycleBifurcation::PeriodDoubling => push_boundary(t, disc, 1.0),
        CycleBifurcation::NeimarkSacker => {
            let kappa = y[nodes + 3];
            let colloc = nodes - n;
            push_collocation(t, disc, samples, period, (colloc, nodes));
            for c in 0..n {
                let (continuity, boundary) = (2 * colloc + c, 2 * colloc + n + c);
                t.push(continuity, nodes + c, 1.0);
                t.push(continuity, colloc + c, -1.0);
                t.push(boundary, 2 * nodes - n + c, 1.0);
                t.push(boundary, colloc + c, -2.0 * kappa);
                t.push(boundary, c, 1.0);
            }
        }
    }
}

/// Size of the singular operator of `kind` on the mesh of `disc`.
pub(crate) fn operator_size(kind: CycleBifurcation, disc: &Discretisation) -> usize {
    let nodes = disc.nodes() * disc.n;
    match kind {
        CycleBifurcation::Fold => nodes + 1,
        CycleBifurcation::PeriodDoubling => nodes,
        CycleBifurcation::NeimarkSacker => 2 * nodes,
    }
}

/// A set of vectors (null vectors, borders).
pub(crate) type Vectors = Vec<Vec<f64>>;

/// The block `G` of the bordered system at a point, with the null vectors and the
/// gradients of its entries.
pub(crate) struct TestFunction {
    /// The entries `G_ij` (row-major, `k x k` for `k` borders), zero on the curve.
    pub g: Vec<f64>,
    /// `d G_ij / dy` over the curve's unknowns, in the order of `g`.
    pub gradients: Vec<Vec<f64>>,
    /// Approximate right null vectors of the singular operator (the next borders `c`).
    pub v: Vec<Vec<f64>>,
    /// Approximate left null vectors (the next borders `b`).
    pub w: Vec<Vec<f64>>,
}

/// The bordered systems of one curve, with their factorisations.
pub(crate) struct Bordered {
    kind: CycleBifurcation,
    /// The border columns `b_j` (over the operator's rows).
    pub b: Vec<Vec<f64>>,
    /// The border rows `c_i` (over the operator's columns).
    pub c: Vec<Vec<f64>>,
    /// The entries of `G` that are the curve's equations (one for a fold or period
    /// doubling; on a Neimark-Sacker curve the two of the four whose gradients are the
    /// most independent, chosen again at every step).
    selected: Vec<usize>,
    bordered: SparseSolver,
    newton: SparseSolver,
}

impl Bordered {
    /// The systems of `kind` with the border columns `b` and rows `c`.
    pub fn new(kind: CycleBifurcation, b: Vec<Vec<f64>>, c: Vec<Vec<f64>>) -> Self {
        let selected = match kind {
            CycleBifurcation::NeimarkSacker => vec![0, 3],
            _ => vec![0],
        };
        Bordered {
            kind,
            b,
            c,
            selected,
            bordered: SparseSolver::default(),
            newton: SparseSolver::default(),
        }
    }

    /// Approximate right and left null spaces of the singular operator at `y`, `k`
    /// orthonormal vectors each for `k` borders, by two steps of block inverse iteration,
    /// to start the borders with; `None` when the operator cannot be factored.
    pub fn null_vectors<P: DynProblem + ?Sized>(
        kind: CycleBifurcation,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        phase: &[f64],
    ) -> Option<(Vectors, Vectors)> {
        let samples = Samples::at(eval, disc, y);
        let size = operator_size(kind, disc);
        let mut t = Triplets::new(size);
        push_operator(&mut t, kind, disc, &samples, y, phase);
        let mut solver = SparseSolver::default();
        if !solver.factor(t) {
            return None;
        }
        let start: Vec<Vec<f64>> = (0..kind.borders())
            .map(|j| {
                (0..size)
                    .map(|i| 1.0 + 0.1 * ((i * (j + 1)) as f64).sin())
                    .collect()
            })
            .collect();
        let (mut v, mut w) = (start.clone(), start);
        for _ in 0..2 {
            for x in &mut v {
                if !solver.solve(x) {
                    return None;
                }
            }
            for x in &mut w {
                if !solver.solve_transpose(x) {
                    return None;
                }
            }
            orthonormalise(&mut v)?;
            orthonormalise(&mut w)?;
        }
        Some((v, w))
    }

    /// `G`, its gradients and the null vectors at the curve point `y` with the samples
    /// `samples` and the phase row `phase`.
    pub fn test_function<P: DynProblem + ?Sized>(
        &mut self,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        phase: &[f64],
    ) -> Option<TestFunction> {
        let size = operator_size(self.kind, disc);
        let k = self.kind.borders();
        let mut t = Triplets::new(size + k);
        push_operator(&mut t, self.kind, disc, samples, y, phase);
        // Every entry of the borders, zero or not, so that the structure repeats.
        for (j, b) in self.b.iter().enumerate() {
            for (r, &value) in b.iter().enumerate() {
                t.push(r, size + j, value);
            }
        }
        for (i, c) in self.c.iter().enumerate() {
            for (col, &value) in c.iter().enumerate() {
                t.push(size + i, col, value);
            }
        }
        if !self.bordered.factor(t) {
            return None;
        }
        let mut g = vec![0.0; k * k];
        let (mut v, mut w) = (Vec::with_capacity(k), Vec::with_capacity(k));
        for j in 0..k {
            let mut x = vec![0.0; size + k];
            x[size + j] = 1.0;
            let mut z = x.clone();
            if !(self.bordered.solve(&mut x) && self.bordered.solve_transpose(&mut z)) {
                return None;
            }
            for i in 0..k {
                g[i * k + j] = x[size + i];
            }
            x.truncate(size);
            z.truncate(size);
            v.push(x);
            w.push(z);
        }
        let mut gradients = Vec::with_capacity(k * k);
        for wi in &w {
            for vj in &v {
                gradients.push(self.gradient(eval, disc, y, samples, vj, wi));
            }
        }
        Some(TestFunction { g, gradients, v, w })
    }

    /// The curve's equations at a point: the selected entries of `G` with their
    /// gradients.
    pub fn equations<'t>(&self, test: &'t TestFunction) -> Vec<(f64, &'t [f64])> {
        self.selected
            .iter()
            .map(|&e| (test.g[e], test.gradients[e].as_slice()))
            .collect()
    }

    /// On a Neimark-Sacker curve, selects the two entries of `G` whose unit gradients
    /// span the largest area (the best conditioned pair of equations).
    pub fn select(&mut self, test: &TestFunction) {
        if self.kind != CycleBifurcation::NeimarkSacker {
            return;
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut best = (0.0, self.selected.clone());
        for a in 0..4 {
            for b in a + 1..4 {
                let (ga, gb) = (&test.gradients[a], &test.gradients[b]);
                let (aa, bb, ab) = (dot(ga, ga), dot(gb, gb), dot(ga, gb));
                if aa > 0.0 && bb > 0.0 {
                    let area = 1.0 - ab * ab / (aa * bb);
                    if area > best.0 {
                        best = (area, vec![a, b]);
                    }
                }
            }
        }
        self.selected = best.1;
    }

    /// Replaces the borders by the null vectors of `test`'s point, orthonormalised.
    pub fn update(&mut self, v: &[Vec<f64>], w: &[Vec<f64>]) {
        let (mut v, mut w) = (v.to_vec(), w.to_vec());
        if orthonormalise(&mut v).is_some() && orthonormalise(&mut w).is_some() {
            self.c = v;
            self.b = w;
        }
    }

    /// `dG_ij/dy = -w_i^T (M_y) v_j`: the collocation rows of the operator depend on `y`
    /// through `f_x(u(t))`, `T` and the parameters, a fold's also through its `T` column
    /// `-f`, a Neimark-Sacker operator's boundary rows through `kappa`.
    fn gradient<P: DynProblem + ?Sized>(
        &self,
        eval: &mut Eval2<P>,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        v: &[f64],
        w: &[f64],
    ) -> Vec<f64> {
        let (n, nodes) = (disc.n, disc.nodes() * disc.n);
        let mut dh = vec![0.0; nodes + 3 + self.kind.extra_unknowns()];
        match self.kind {
            CycleBifurcation::Fold => {
                collocation_gradient(eval, disc, y, samples, (v, w), v[nodes], &mut dh)
            }
            CycleBifurcation::PeriodDoubling => {
                collocation_gradient(eval, disc, y, samples, (v, w), 0.0, &mut dh)
            }
            CycleBifurcation::NeimarkSacker => {
                let colloc = nodes - n;
                for block in 0..2 {
                    let vb = &v[block * nodes..(block + 1) * nodes];
                    let wb = &w[block * colloc..(block + 1) * colloc];
                    collocation_gradient(eval, disc, y, samples, (vb, wb), 0.0, &mut dh);
                }
                // d/dkappa of w . (-2 kappa v_1(1)) on the boundary rows.
                dh[nodes + 3] = (0..n)
                    .map(|c| -2.0 * w[2 * colloc + n + c] * v[colloc + c])
                    .sum();
            }
        }
        for d in &mut dh {
            *d = -*d;
        }
        dh
    }

    /// Solves the Newton system of the curve at `y`: collocation and periodicity rows with
    /// the residual of `samples`, the phase row `phase` (value `phase . u`), the rows of
    /// the curve's `equations` (values and gradients) and the last row `last` with the
    /// residual `last_residual`. Returns the correction; with `rhs` given, solves for
    /// that right-hand side instead.
    #[allow(clippy::too_many_arguments)]
    pub fn newton_step(
        &mut self,
        disc: &Discretisation,
        y: &[f64],
        samples: &Samples,
        phase: &[f64],
        equations: &[(f64, &[f64])],
        last: &[f64],
        rhs: Option<Vec<f64>>,
        last_residual: f64,
    ) -> Option<Vec<f64>> {
        let n = disc.n;
        let nodes = disc.nodes() * n;
        let dim = nodes + 3 + self.kind.extra_unknowns();
        let period = y[nodes];
        let mut t = Triplets::new(dim);
        push_collocation(&mut t, disc, samples, period, (0, 0));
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
        for (e, (_, gradient)) in equations.iter().enumerate() {
            dense_row(&mut t, nodes + 1 + e, gradient);
        }
        dense_row(&mut t, dim - 1, last);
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
                r.extend(equations.iter().map(|(g, _)| -g));
                r.push(-last_residual);
                r
            }
        };
        (self.newton.solve(&mut x) && x.iter().all(|v| v.is_finite())).then_some(x)
    }
}

/// Adds to `dh` the gradient over `(u, T, p1, p2)` of `h = sum_s w_s . (v' - T f_x v -
/// v_T f)(t_s)` over the collocation points, for the node values `v` and the collocation
/// rows' weights `w` (`v_T` the period component of a fold's null vector, else 0).
fn collocation_gradient<P: DynProblem + ?Sized>(
    eval: &mut Eval2<P>,
    disc: &Discretisation,
    y: &[f64],
    samples: &Samples,
    (v, w): (&[f64], &[f64]),
    v_period: f64,
    dh: &mut [f64],
) {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let nodes = disc.nodes() * n;
    let period = y[nodes];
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
}

/// Scales `v` to unit Euclidean length; `None` for a zero or non-finite vector.
fn normalise(v: &mut [f64]) -> Option<()> {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    for x in v.iter_mut() {
        *x /= norm;
    }
    Some(())
}

/// Orthonormalises the vectors in order (Gram-Schmidt, twice); `None` when they are
/// dependent or not finite.
fn orthonormalise(vectors: &mut [Vec<f64>]) -> Option<()> {
    for i in 0..vectors.len() {
        for _ in 0..2 {
            for j in 0..i {
                let (done, rest) = vectors.split_at_mut(i);
                let d: f64 = done[j].iter().zip(&rest[0]).map(|(a, b)| a * b).sum();
                for (x, y) in rest[0].iter_mut().zip(&done[j]) {
                    *x -= d * y;
                }
            }
        }
        normalise(&mut vectors[i])?;
    }
    Some(())
}
