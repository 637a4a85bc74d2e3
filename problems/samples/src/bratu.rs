//! The Bratu problem `u'' + lambda e^u = 0` on `(0, 1)`, `u(0) = u(1) = 0`, discretised
//! by the 3-point stencil on `n` interior points: a system of any size with a
//! tridiagonal Jacobian, for large-system continuation.

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};

/// The 1-D Bratu problem on `n` interior grid points `x_i = i h`, `h = 1/(n+1)`:
/// `u_i' = u_{i-1} - 2 u_i + u_{i+1} + h^2 lambda e^{u_i}`, `u_0 = u_{n+1} = 0`.
///
/// The equations are those of `u_t = u_xx + lambda e^u` multiplied by `h^2` (time
/// rescaled by `h^2`): the same equilibria and stability, eigenvalues `h^2` times the
/// semi-discrete PDE's, and residuals whose rounding does not grow like `(n + 1)^2`.
/// Derived: `max_u = max_i u_i`.
pub struct Bratu1d {
    info: ProblemInfo,
    h2: f64,
}

impl Bratu1d {
    /// The family's name on the command line; a size is given as `bratu-1d:n=200`.
    pub const FAMILY: &'static str = "bratu-1d";
    /// Grid size when none is given.
    pub const DEFAULT_SIZE: usize = 100;

    /// The problem on `n >= 1` interior points, named `bratu-1d:n=<n>`.
    pub fn new(n: usize) -> Self {
        let h = 1.0 / (n as f64 + 1.0);
        Bratu1d {
            info: ProblemInfo {
                name: format!("{}:n={n}", Self::FAMILY),
                description: format!(
                    "1-D Bratu problem u'' + lambda e^u = 0, u(0) = u(1) = 0, 3-point stencil \
                     on n = {n} interior points (h = 1/(n+1)), equations times h^2; the \
                     discrete fold tends to lambda = 3.513830719 as n grows (grid size: \
                     bratu-1d:n=N)"
                ),
                variables: (1..=n).map(|i| format!("u{i}")).collect(),
                parameters: vec![Parameter::new("lambda", 0.0, "Frank-Kamenetskii parameter")],
                derived: vec!["max_u".to_owned()],
                start: vec![0.0; n],
            },
            h2: h * h,
        }
    }
}

impl Default for Bratu1d {
    fn default() -> Self {
        Self::new(Self::DEFAULT_SIZE)
    }
}

impl Problem for Bratu1d {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, u: &[S], p: &[S], f: &mut [S]) {
        let n = u.len();
        let source = p[0] * self.h2;
        let zero = S::from(0.0);
        for i in 0..n {
            let left = if i > 0 { u[i - 1] } else { zero };
            let right = if i + 1 < n { u[i + 1] } else { zero };
            f[i] = left + right - u[i] * 2.0 + source * u[i].exp();
        }
    }

    fn derived(&self, u: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }

    fn jacobian_pattern(&self) -> Option<Pattern> {
        Some(Pattern::banded(self.info.dim(), 1, 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuation::eval::Evaluator;

    #[test]
    fn the_declared_pattern_holds_every_non_zero_of_the_jacobian() {
        let n = 7;
        let problem = Bratu1d::new(n);
        let pattern = Problem::jacobian_pattern(&problem).unwrap();
        let mut eval = Evaluator::new(&problem, &[1.3], 0);
        let y: Vec<f64> = (0..=n).map(|i| 0.1 * i as f64 + 0.3).collect();
        let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
        eval.jacobian(&y, &mut f, &mut jac, n, n);
        for j in 0..n {
            for i in 0..n {
                let declared = pattern.column(j).contains(&i);
                assert_eq!(jac[j * n + i] != 0.0, declared, "entry ({i}, {j})");
            }
        }
        assert_eq!(problem.info.name, "bratu-1d:n=7");
    }
}
