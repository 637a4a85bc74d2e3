//! The Brusselator with diffusion on `(0, 1)`, discretised by the 3-point stencil: a
//! reaction-diffusion system of any size whose homogeneous state loses stability to
//! Hopf (oscillating) and Turing (stationary pattern) modes, for large-system
//! continuation.

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};

/// The 1-D Brusselator on `n` interior grid points `x_i = i h`, `h = 1/(n+1)`, the two
/// species interleaved (`u1, v1, u2, v2, ...`, so `f_x` has bandwidth 2):
///
/// `u_i' = (Dx / l^2) (u_{i-1} - 2 u_i + u_{i+1}) / h^2 + A - (B + 1) u_i + u_i^2 v_i`,
/// `v_i' = (Dy / l^2) (v_{i-1} - 2 v_i + v_{i+1}) / h^2 + B u_i - u_i^2 v_i`,
///
/// with the homogeneous values `u = A`, `v = B / A` at both ends (`l` the domain's length,
/// the interval rescaled to `(0, 1)`). The homogeneous state `(A, B / A)` is an
/// equilibrium of the discrete system for every `B`; on the `k`-th eigenvector
/// `sin(k pi x_i)` of the discrete Laplacian (eigenvalue `-kappa_k`,
/// `kappa_k = 4 sin^2(k pi h / 2) / h^2`) its Jacobian is
/// `[[B - 1 - dx kappa_k, A^2], [-B, -A^2 - dy kappa_k]]`, `dx = Dx / l^2`,
/// `dy = Dy / l^2`. Derived: `max_u`, `min_u`.
pub struct Brusselator1d {
    info: ProblemInfo,
    inv_h2: f64,
}

impl Brusselator1d {
    /// The family's name on the command line; a size is given as `brusselator-1d:n=100`.
    pub const FAMILY: &'static str = "brusselator-1d";
    /// Grid size when none is given.
    pub const DEFAULT_SIZE: usize = 100;

    /// The problem on `n >= 1` interior points (`2 n` unknowns), named
    /// `brusselator-1d:n=<n>`, at the homogeneous state of `B = 1`.
    pub fn new(n: usize) -> Self {
        let h = 1.0 / (n as f64 + 1.0);
        let (a, b) = (2.0, 1.0);
        Brusselator1d {
            info: ProblemInfo {
                name: format!("{}:n={n}", Self::FAMILY),
                description: format!(
                    "1-D Brusselator with diffusion, u_t = Dx/l^2 u_xx + A - (B+1) u + u^2 v, \
                     v_t = Dy/l^2 v_xx + B u - u^2 v on (0, 1), u = A and v = B/A at both \
                     ends, 3-point stencil on n = {n} interior points (h = 1/(n+1)), u and v \
                     interleaved; the homogeneous state has Hopf points at \
                     B = 1 + A^2 + (dx + dy) kappa_k and Turing points at \
                     B = (1 + dx kappa_k)(A^2 + dy kappa_k)/(dy kappa_k) (grid size: \
                     brusselator-1d:n=N)"
                ),
                variables: (1..=n)
                    .flat_map(|i| [format!("u{i}"), format!("v{i}")])
                    .collect(),
                parameters: vec![
                    Parameter::new("A", a, "feed concentration"),
                    Parameter::new("B", b, "second reactant concentration"),
                    Parameter::new("Dx", 0.008, "diffusivity of u"),
                    Parameter::new("Dy", 0.004, "diffusivity of v"),
                    Parameter::new("l", 0.3, "length of the domain"),
                ],
                derived: vec!["max_u".to_owned(), "min_u".to_owned()],
                start: (0..n).flat_map(|_| [a, b / a]).collect(),
            },
            inv_h2: 1.0 / (h * h),
        }
    }
}

impl Default for Brusselator1d {
    fn default() -> Self {
        Self::new(Self::DEFAULT_SIZE)
    }
}

impl Problem for Brusselator1d {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, y: &[S], p: &[S], f: &mut [S]) {
        let n = y.len() / 2;
        let (a, b, dx, dy, l) = (p[0], p[1], p[2], p[3], p[4]);
        let scale = (l * l).recip() * self.inv_h2;
        let (cu, cv) = (dx * scale, dy * scale);
        let (u_end, v_end) = (a, b / a);
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (u_left, v_left) = if i > 0 {
                (y[2 * i - 2], y[2 * i - 1])
            } else {
                (u_end, v_end)
            };
            let (u_right, v_right) = if i + 1 < n {
                (y[2 * i + 2], y[2 * i + 3])
            } else {
                (u_end, v_end)
            };
            let reaction = u * u * v;
            f[2 * i] = cu * (u_left + u_right - u * 2.0) + a - (b + 1.0) * u + reaction;
            f[2 * i + 1] = cv * (v_left + v_right - v * 2.0) + b * u - reaction;
        }
    }

    fn derived(&self, y: &[f64], _p: &[f64], out: &mut [f64]) {
        let u = y.iter().step_by(2).copied();
        out[0] = u.clone().fold(f64::NEG_INFINITY, f64::max);
        out[1] = u.fold(f64::INFINITY, f64::min);
    }

    fn jacobian_pattern(&self) -> Option<Pattern> {
        let dim = self.info.dim();
        let reads: Vec<Vec<usize>> = (0..dim)
            .map(|r| {
                // Row r reads its species at the neighbours and both species at its point.
                let point = r & !1;
                let mut cols = vec![point, point + 1];
                if r >= 2 {
                    cols.push(r - 2);
                }
                if r + 2 < dim {
                    cols.push(r + 2);
                }
                cols
            })
            .collect();
        Some(Pattern::from_rows(dim, &reads).expect("columns within the dimension"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuation::eval::Evaluator;

    #[test]
    fn the_declared_pattern_is_the_jacobians_and_the_homogeneous_state_an_equilibrium() {
        let n = 6;
        let problem = Brusselator1d::new(n);
        let pattern = Problem::jacobian_pattern(&problem).unwrap();
        let params = problem.info.default_parameters();
        let mut eval = Evaluator::new(&problem, &params, 1);
        let dim = 2 * n;
        let y: Vec<f64> = (0..dim)
            .map(|i| 0.7 + 0.1 * i as f64)
            .chain([params[1]])
            .collect();
        let (mut f, mut jac) = (vec![0.0; dim], vec![0.0; dim * dim]);
        eval.jacobian(&y, &mut f, &mut jac, dim, dim);
        for j in 0..dim {
            for i in 0..dim {
                let declared = pattern.column(j).contains(&i);
                assert_eq!(jac[j * dim + i] != 0.0, declared, "entry ({i}, {j})");
            }
        }
        let start: Vec<f64> = problem.info.start.iter().copied().chain([1.0]).collect();
        eval.residual(&start, &mut f);
        assert!(f.iter().all(|v| v.abs() < 1e-12), "{f:?}");
        assert_eq!(problem.info.name, "brusselator-1d:n=6");
    }
}
