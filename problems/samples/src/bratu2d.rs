//! The Bratu problem `u_xx + u_yy + lambda e^u = 0` on the unit square, `u = 0` on its
//! boundary, discretised by the 5-point stencil on an `n x n` interior grid: a system
//! with a sparse Jacobian whose LU fills in (unlike the 1-D problem's), for large-system
//! continuation.

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};

/// The 2-D Bratu problem on the `n x n` interior grid points `(i h, j h)`,
/// `h = 1/(n+1)`, unknown `u_{i,j}` at index `(i - 1) + n (j - 1)`:
/// `u_{i,j}' = u_{i-1,j} + u_{i+1,j} + u_{i,j-1} + u_{i,j+1} - 4 u_{i,j} + h^2 lambda
/// e^{u_{i,j}}`, zero outside the grid.
///
/// As for [`crate::Bratu1d`], the equations are those of `u_t = Laplacian u + lambda e^u`
/// times `h^2`. The continuum fold is `lambda* = 6.808124423` (the discrete folds tend to
/// it with order 2). Derived: `max_u`.
pub struct Bratu2d {
    info: ProblemInfo,
    side: usize,
    h2: f64,
}

impl Bratu2d {
    /// The family's name on the command line; a size is given as `bratu-2d:n=200` (an
    /// `n x n` grid).
    pub const FAMILY: &'static str = "bratu-2d";
    /// Grid points per side when none is given.
    pub const DEFAULT_SIZE: usize = 50;

    /// The problem on the `n x n` interior grid (`n^2` unknowns), named
    /// `bratu-2d:n=<n>`.
    pub fn new(n: usize) -> Self {
        let h = 1.0 / (n as f64 + 1.0);
        Bratu2d {
            info: ProblemInfo {
                name: format!("{}:n={n}", Self::FAMILY),
                description: format!(
                    "2-D Bratu problem u_xx + u_yy + lambda e^u = 0 on the unit square, u = 0 \
                     on the boundary, 5-point stencil on the n x n = {n} x {n} interior grid \
                     (h = 1/(n+1), unknown u_ij at i + n j), equations times h^2; the \
                     discrete fold tends to lambda = 6.808124423 as n grows (grid size: \
                     bratu-2d:n=N)"
                ),
                variables: (1..=n)
                    .flat_map(|j| (1..=n).map(move |i| format!("u{i}_{j}")))
                    .collect(),
                parameters: vec![Parameter::new("lambda", 0.0, "Frank-Kamenetskii parameter")],
                derived: vec!["max_u".to_owned()],
                start: vec![0.0; n * n],
            },
            side: n,
            h2: h * h,
        }
    }

    /// The unknowns that the equation of unknown `k` reads: itself and its grid
    /// neighbours.
    fn stencil(&self, k: usize) -> impl Iterator<Item = usize> {
        let n = self.side;
        let (i, j) = (k % n, k / n);
        [
            Some(k),
            (i > 0).then(|| k - 1),
            (i + 1 < n).then(|| k + 1),
            (j > 0).then(|| k - n),
            (j + 1 < n).then(|| k + n),
        ]
        .into_iter()
        .flatten()
    }
}

impl Default for Bratu2d {
    fn default() -> Self {
        Self::new(Self::DEFAULT_SIZE)
    }
}

impl Problem for Bratu2d {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, u: &[S], p: &[S], f: &mut [S]) {
        let source = p[0] * self.h2;
        for (k, out) in f.iter_mut().enumerate() {
            let mut sum = u[k] * -5.0;
            for neighbour in self.stencil(k) {
                sum += u[neighbour];
            }
            *out = sum + source * u[k].exp();
        }
    }

    fn derived(&self, u: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }

    fn jacobian_pattern(&self) -> Option<Pattern> {
        let reads: Vec<Vec<usize>> = (0..self.info.dim())
            .map(|k| self.stencil(k).collect())
            .collect();
        Some(Pattern::from_rows(self.info.dim(), &reads).expect("neighbours on the grid"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuation::eval::Evaluator;

    #[test]
    fn the_declared_pattern_is_the_jacobians() {
        let n = 4;
        let problem = Bratu2d::new(n);
        let dim = n * n;
        let pattern = Problem::jacobian_pattern(&problem).unwrap();
        let mut eval = Evaluator::new(&problem, &[1.3], 0);
        let y: Vec<f64> = (0..=dim).map(|i| 0.05 * i as f64 + 0.3).collect();
        let (mut f, mut jac) = (vec![0.0; dim], vec![0.0; dim * dim]);
        eval.jacobian(&y, &mut f, &mut jac, dim, dim);
        for j in 0..dim {
            for i in 0..dim {
                let declared = pattern.column(j).contains(&i);
                assert_eq!(jac[j * dim + i] != 0.0, declared, "entry ({i}, {j})");
            }
        }
        assert_eq!(pattern.nnz(), 5 * dim - 4 * n);
        assert_eq!(problem.info.name, "bratu-2d:n=4");
        assert_eq!(problem.info.variables[n + 1], "u2_2");
    }
}
