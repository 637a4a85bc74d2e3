//! The Swift-Hohenberg equation `u_t = r u - (1 + d_xx)^2 u + nu u^2 - u^3` on `(0, L)`,
//! `u = u_xx = 0` at both ends, discretised by finite differences: the classic model of
//! pattern formation whose localised states snake, for large-system continuation.

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};

/// The 1-D Swift-Hohenberg equation on `n` interior grid points `x_i = i h`,
/// `h = L/(n+1)`: with `D` the 3-point second difference (`u_0 = u_{n+1} = 0`),
/// `u' = (r - 1) u - 2 D u - D (D u) + nu u^2 - u^3`. `D D` is the 5-point fourth
/// difference with the ghost values `u_{-1} = -u_1`, `u_{n+2} = -u_n` of `u_xx = 0`.
///
/// The trivial state `u = 0` has the eigenvalues `r - (1 - kappa_k)^2` on the modes
/// `sin(k pi x / L)`, `kappa_k = 4 sin^2(k pi h / (2 L)) / h^2`: a branch point at each
/// `r = (1 - kappa_k)^2`. Derived: `max_u`, `l2_norm` (`sqrt(h sum u_i^2)`).
pub struct SwiftHohenberg1d {
    info: ProblemInfo,
    points: usize,
}

impl SwiftHohenberg1d {
    /// The family's name on the command line; a size is given as
    /// `swift-hohenberg-1d:n=400`.
    pub const FAMILY: &'static str = "swift-hohenberg-1d";
    /// Grid size when none is given.
    pub const DEFAULT_SIZE: usize = 200;

    /// The problem on `n >= 1` interior points, named `swift-hohenberg-1d:n=<n>`, at
    /// `r = -0.1`, `nu = 1.6`, `L = 16 pi` (eight critical wavelengths).
    pub fn new(n: usize) -> Self {
        SwiftHohenberg1d {
            info: ProblemInfo {
                name: format!("{}:n={n}", Self::FAMILY),
                description: format!(
                    "1-D Swift-Hohenberg equation u_t = r u - (1 + d_xx)^2 u + nu u^2 - u^3 on \
                     (0, L), u = u_xx = 0 at both ends, finite differences on n = {n} interior \
                     points (h = L/(n+1)); branch points of u = 0 at r = (1 - kappa_k)^2, \
                     kappa_k = 4 sin^2(k pi h / (2 L)) / h^2 (grid size: \
                     swift-hohenberg-1d:n=N)"
                ),
                variables: (1..=n).map(|i| format!("u{i}")).collect(),
                parameters: vec![
                    Parameter::new("r", -0.1, "distance from onset"),
                    Parameter::new("nu", 1.6, "quadratic coefficient"),
                    Parameter::new("L", 16.0 * std::f64::consts::PI, "length of the domain"),
                ],
                derived: vec!["max_u".to_owned(), "l2_norm".to_owned()],
                start: vec![0.0; n],
            },
            points: n,
        }
    }

    /// `D v` with zero ends, times `inv_h2`.
    fn second_difference<S: Scalar>(v: &[S], inv_h2: S, out: &mut [S]) {
        let n = v.len();
        let zero = S::from(0.0);
        for i in 0..n {
            let left = if i > 0 { v[i - 1] } else { zero };
            let right = if i + 1 < n { v[i + 1] } else { zero };
            out[i] = (left + right - v[i] * 2.0) * inv_h2;
        }
    }
}

impl Default for SwiftHohenberg1d {
    fn default() -> Self {
        Self::new(Self::DEFAULT_SIZE)
    }
}

impl Problem for SwiftHohenberg1d {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, u: &[S], p: &[S], f: &mut [S]) {
        let (r, nu, length) = (p[0], p[1], p[2]);
        let h = length / (self.points as f64 + 1.0);
        let inv_h2 = (h * h).recip();
        let mut du = vec![S::from(0.0); u.len()];
        Self::second_difference(u, inv_h2, &mut du);
        Self::second_difference(&du, inv_h2, f);
        for ((out, &x), &d) in f.iter_mut().zip(u).zip(&du) {
            *out = (r - 1.0) * x - d * 2.0 - *out + nu * x * x - x * x * x;
        }
    }

    fn derived(&self, u: &[f64], p: &[f64], out: &mut [f64]) {
        let h = p[2] / (self.points as f64 + 1.0);
        out[0] = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        out[1] = (h * u.iter().map(|x| x * x).sum::<f64>()).sqrt();
    }

    fn jacobian_pattern(&self) -> Option<Pattern> {
        Some(Pattern::banded(self.info.dim(), 2, 2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuation::eval::Evaluator;

    /// The Jacobian at `u = 0` is `(r - 1) I - 2 D - D^2` with `D` the second-difference
    /// matrix: pentadiagonal, the declared pattern, with the ghost-value corner entries.
    #[test]
    fn the_jacobian_at_zero_is_the_linear_operator() {
        let n = 7;
        let problem = SwiftHohenberg1d::new(n);
        let p = problem.info.default_parameters();
        let h = p[2] / (n as f64 + 1.0);
        let d = 1.0 / (h * h);
        let mut eval = Evaluator::new(&problem, &p, 0);
        let y: Vec<f64> = vec![0.0; n].into_iter().chain([p[0]]).collect();
        let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
        eval.jacobian(&y, &mut f, &mut jac, n, n);
        let pattern = Problem::jacobian_pattern(&problem).unwrap();
        for j in 0..n {
            for i in 0..n {
                let offset = i.abs_diff(j);
                let end = i == 0 || i == n - 1;
                let expected = match offset {
                    0 => p[0] - 1.0 + 4.0 * d - d * d * if end { 5.0 } else { 6.0 },
                    1 => -2.0 * d + 4.0 * d * d,
                    2 => -d * d,
                    _ => 0.0,
                };
                let got = jac[j * n + i];
                assert!(
                    (got - expected).abs() < 1e-9 * d * d,
                    "({i}, {j}): {got} vs {expected}"
                );
                assert_eq!(pattern.column(j).contains(&i), offset <= 2);
            }
        }
    }
}
