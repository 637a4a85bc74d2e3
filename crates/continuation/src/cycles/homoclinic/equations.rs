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
