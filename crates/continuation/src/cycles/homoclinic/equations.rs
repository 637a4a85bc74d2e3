//! The equations of a point of a homoclinic curve and their Newton matrix: collocation of
//! `u' = 2T f(u, p)`, the saddle `f(x0, p) = 0`, the projection boundary conditions, the
//! integral phase condition and a last row given by the caller (arclength, or a fixed
//! parameter at the start).

use nalgebra::DMatrix;

use crate::codim2::eval2::Eval2;
use crate::corrector::max_norm;
use crate::problem::DynProblem;

use super::super::collocation::Discretisation;
use super::super::sparse_system::Triplets;
use super::saddle::{projectors, Saddle};

/// Relative step of the central differences of the spectral projectors.
const PROJECTOR_STEP: f64 = 1e-6;

/// The linearised equations at an iterate: the Newton matrix, the residual and the
/// saddle.
pub(super) struct Linearised {
    pub matrix: Triplets,
    pub residual: Vec<f64>,
    pub saddle: Saddle,
    /// The largest collocation residual (in the flow's time), of `f(x0)`, of the
    /// boundary conditions and of the phase condition.
    pub size: f64,
}

/// The equations at `y` (orbit on `disc` over the time `time`) with the phase condition
/// against `reference` and the last row `last` with the value `last_value`; `None` where
/// the saddle is not hyperbolic.
pub(super) fn linearise(
    eval: &mut Eval2<dyn DynProblem + '_>,
    disc: &Discretisation,
    time: f64,
    y: &[f64],
    reference: &[f64],
    last: &[f64],
    last_value: f64,
) -> Option<Linearised> {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let nodes = disc.nodes() * n;
    let dim = nodes + n + 2;
    let (col_x0, col_p) = (nodes, nodes + n);
    let mut t = Triplets::new(dim);
    let mut residual = vec![0.0; dim];
    let mut z = vec![0.0; n + 2];
    let mut f = vec![0.0; n];
    let mut jac = DMatrix::zeros(n, n + 2);
    let mut du = vec![0.0; n];
    let mut collocation = 0.0f64;
    z[n] = y[col_p];
    z[n + 1] = y[col_p + 1];
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for k in 0..m {
            let s = j * m + k;
            let values = &disc.basis.values[k * q..(k + 1) * q];
            let derivatives = &disc.basis.derivatives[k * q..(k + 1) * q];
            z[..n].fill(0.0);
            du.fill(0.0);
            for i in 0..q {
                for c in 0..n {
                    let u = y[(j * m + i) * n + c];
                    z[c] += values[i] * u;
                    du[c] += derivatives[i] / h * u;
                }
            }
            eval.jacobian(&z, &mut f, &mut jac);
            for c in 0..n {
                let row = s * n + c;
                residual[row] = du[c] - time * f[c];
                collocation = collocation.max(residual[row].abs());
                for i in 0..q {
                    for c2 in 0..n {
                        let mut a = -time * values[i] * jac[(c, c2)];
                        if c2 == c {
                            a += derivatives[i] / h;
                        }
                        t.push(row, (j * m + i) * n + c2, a);
                    }
                }
                t.push(row, col_p, -time * jac[(c, n)]);
                t.push(row, col_p + 1, -time * jac[(c, n + 1)]);
            }
        }
    }
    // The saddle: f(x0, p) = 0.
    let row0 = disc.ntst() * m * n;
    eval.jacobian(&y[col_x0..], &mut f, &mut jac);
    for c in 0..n {
        residual[row0 + c] = f[c];
        for c2 in 0..n {
            t.push(row0 + c, col_x0 + c2, jac[(c, c2)]);
        }
        t.push(row0 + c, col_p, jac[(c, n)]);
        t.push(row0 + c, col_p + 1, jac[(c, n + 1)]);
    }
    let saddle = Saddle::of(&jac.columns(0, n).into_owned())?;
    // Projection boundary conditions at both ends.
    let end = (disc.nodes() - 1) * n;
    basis_derivative(eval, &saddle, y, (col_x0, end), row0 + n, &mut t)?;
    let mut row = row0 + n;
    let mut boundary = 0.0f64;
    for (basis, node) in [(&saddle.left_stable, 0), (&saddle.left_unstable, end)] {
        for b in basis {
            let mut value = 0.0;
            for c in 0..n {
                value += b[c] * (y[node + c] - y[col_x0 + c]);
                t.push(row, node + c, b[c]);
                t.push(row, col_x0 + c, -b[c]);
            }
            residual[row] = value;
            boundary = boundary.max(value.abs());
            row += 1;
        }
    }
    // The phase condition against the reference orbit, then the last row; every
    // entry of the dense rows, zero or not, so that the structure repeats.
    let phase = disc.phase_coefficients(reference);
    let mut value = 0.0;
    for i in 0..dim {
        let a = if i < nodes { phase[i] } else { 0.0 };
        if i < nodes {
            value += a * (y[i] - reference[i]);
        }
        t.push(row, i, a);
    }
    residual[row] = value;
    for (i, &a) in last.iter().enumerate() {
        t.push(dim - 1, i, a);
    }
    residual[dim - 1] = last_value;
    let size = (collocation / time.max(1.0))
        .max(max_norm(&f))
        .max(boundary)
        .max(value.abs());
    Some(Linearised {
        matrix: t,
        residual,
        saddle,
        size,
    })
}

/// The derivative of the boundary conditions' bases in `(x0, p)`, pushed into the rows
/// from `first_row` (the stable basis's rows, then the unstable one's, as `linearise` orders
/// them): for the condition `S^-1 U^T P_s v`, `v = u(0) - x0` (and `P_u` with `u(1) - x0`),
/// the column of `z_k` gains `S^-1 U^T (dP_s / dz_k) v`, by central differences of the
/// projectors of `f_x` at `z +- h e_k`, `z = (x0, p)`; `(col_x0, end)` are the columns of
/// `x0` and of `u(1)`.
fn basis_derivative(
    eval: &mut Eval2<dyn DynProblem + '_>,
    saddle: &Saddle,
    y: &[f64],
    (col_x0, end): (usize, usize),
    first_row: usize,
    t: &mut Triplets,
) -> Option<()> {
    let n = saddle.eigenvalues.len();
    let z0 = &y[col_x0..col_x0 + n + 2];
    let v0: Vec<f64> = (0..n).map(|c| y[c] - z0[c]).collect();
    let v1: Vec<f64> = (0..n).map(|c| y[end + c] - z0[c]).collect();
    let mut f = vec![0.0; n];
    let mut jac = DMatrix::zeros(n, n + 2);
    let mut at = |z: &[f64]| {
        eval.jacobian(z, &mut f, &mut jac);
        projectors(&jac.columns(0, n).into_owned())
    };
    for k in 0..n + 2 {
        let h = PROJECTOR_STEP * (1.0 + z0[k].abs());
        let mut z = z0.to_vec();
        z[k] = z0[k] + h;
        let (sp, up) = at(&z)?;
        z[k] = z0[k] - h;
        let (sm, um) = at(&z)?;
        let ds = (sp - sm) / (2.0 * h) * nalgebra::DVector::from_column_slice(&v0);
        let du = (up - um) / (2.0 * h) * nalgebra::DVector::from_column_slice(&v1);
        let stable = &saddle.stable_map * ds;
        let unstable = &saddle.unstable_map * du;
        for (r, value) in stable.iter().chain(unstable.iter()).enumerate() {
            t.push(first_row + r, col_x0 + k, *value);
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Problem, ProblemInfo, Scalar};

    /// `x' = A(p) x + (x1^2, 0, 0)` with a non-normal `A(p)` whose subspaces turn with `p`:
    /// the origin is a saddle for the parameters used.
    struct Turning(ProblemInfo);

    impl Problem for Turning {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] + x[1] + x[0] * x[0];
            f[1] = (p[1] + 1.0) * x[0] - x[1] + x[2] * 0.3;
            f[2] = p[1] * x[1] - x[2] * 2.0 + x[0] * x[1];
        }
    }

    /// The boundary-condition rows of the Newton matrix in the columns of `x0` and `p`
    /// equal central differences of the conditions `S^-1 U^T P(x0, p) (u_end - x0)` (the
    /// maps `S^-1 U^T` held at the point, as the equations hold them), the bases'
    /// derivative included.
    #[test]
    fn the_boundary_rows_are_the_derivative_of_the_projected_ends() {
        let problem = Turning(
            ProblemInfo::builder("turning")
                .variable("x", 0.0)
                .variable("y", 0.0)
                .variable("z", 0.0)
                .parameter("a", 0.5, "")
                .parameter("b", 0.2, "")
                .build()
                .unwrap(),
        );
        let params = [0.5, 0.2];
        let n = 3;
        let disc = Discretisation::uniform(n, 4, 2);
        let nodes = disc.nodes() * n;
        let mut y: Vec<f64> = (0..nodes + n + 2)
            .map(|i| 0.01 * ((i as f64) * 0.7).sin())
            .collect();
        y[nodes + n] = params[0];
        y[nodes + n + 1] = params[1];
        let reference = y.clone();
        let last = vec![0.0; y.len()];
        let mut eval = Eval2::new(&problem as &dyn DynProblem, &params, 0, 1);
        let lin = linearise(&mut eval, &disc, 3.0, &y, &reference, &last, 0.0).unwrap();
        let matrix = lin.matrix.to_dense();
        let saddle = lin.saddle;
        let (stable, unstable) = (saddle.stable_map.nrows(), saddle.unstable_map.nrows());
        assert_eq!((stable, unstable), (2, 1));
        let first = disc.ntst() * disc.ncol() * n + n;
        let end = (disc.nodes() - 1) * n;
        // The conditions as functions of (x0, p), the ends u(0), u(1) fixed.
        let conditions = |z: &[f64]| -> Vec<f64> {
            let mut f = vec![0.0; n];
            let mut jac = DMatrix::zeros(n, n + 2);
            let mut e = Eval2::new(&problem as &dyn DynProblem, &params, 0, 1);
            e.jacobian(z, &mut f, &mut jac);
            let (ps, pu) = projectors(&jac.columns(0, n).into_owned()).unwrap();
            let v0 = nalgebra::DVector::from_iterator(n, (0..n).map(|c| y[c] - z[c]));
            let v1 = nalgebra::DVector::from_iterator(n, (0..n).map(|c| y[end + c] - z[c]));
            let a = &saddle.stable_map * ps * v0;
            let b = &saddle.unstable_map * pu * v1;
            a.iter().chain(b.iter()).copied().collect()
        };
        let z0 = y[nodes..].to_vec();
        let h = 1e-5;
        for k in 0..n + 2 {
            let (mut zp, mut zm) = (z0.clone(), z0.clone());
            zp[k] += h;
            zm[k] -= h;
            let (gp, gm) = (conditions(&zp), conditions(&zm));
            for r in 0..stable + unstable {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                let entry = matrix[(first + r, nodes + k)];
                assert!(
                    (entry - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "row {r}, column {k}: {entry} against {fd}"
                );
            }
        }
    }
}
