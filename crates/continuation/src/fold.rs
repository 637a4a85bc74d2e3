//! The minimally augmented fold system (Govaerts; as in MATCONT): unknowns
//! `y = (x, lambda)`, equations `f(x, lambda) = 0` and `g(x, lambda) = 0`, where `g` is the
//! last component of the solution of the bordered system
//! `[[f_x, b], [c^T, 0]] [v; g] = [0; 1]`. `g` vanishes exactly where `f_x` is singular, and
//! the extended system stays `(n + 1) x (n + 1)` and well conditioned at the fold. Its
//! derivative is `g_y = -w^T (f_x)_y v` with `w` from the transposed bordered system; the
//! second derivatives come from hyper-dual numbers, so Newton converges quadratically.

use nalgebra::{DMatrix, DVector};

use crate::corrector::max_norm;
use crate::eval::Evaluator;
use crate::linalg::real_null_vectors;
use crate::problem::DynProblem;

/// A fold located on the minimally augmented system.
#[derive(Clone, Debug)]
pub struct FoldPoint {
    /// Extended state `(x, lambda)` at the fold.
    pub y: Vec<f64>,
    /// Right null vector of `f_x`, unit length.
    pub q: Vec<f64>,
    /// Left null vector of `f_x`, scaled so that `p . q = 1`.
    pub p: Vec<f64>,
    /// Max-norm of `(f, g)` at `y`.
    pub residual: f64,
}

struct Bordered {
    v: DVector<f64>,
    w: DVector<f64>,
    g: f64,
}

/// Solves both bordered systems at `y` with borders `b` (right) and `c` (left).
fn bordered<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    b: &DVector<f64>,
    c: &DVector<f64>,
    f: &mut [f64],
    jac: &mut [f64],
) -> Option<Bordered> {
    let n = eval.dim();
    let m = n + 1;
    eval.jacobian(y, f, jac, n, m);
    let mut border = DMatrix::zeros(m, m);
    for j in 0..n {
        for i in 0..n {
            border[(i, j)] = jac[j * n + i];
        }
        border[(j, n)] = c[j];
        border[(n, j)] = b[j];
    }
    let mut rhs = DVector::zeros(m);
    rhs[n] = 1.0;
    let vg = border.clone().lu().solve(&rhs)?;
    let wh = border.transpose().lu().solve(&rhs)?;
    Some(Bordered {
        v: vg.rows(0, n).into_owned(),
        w: wh.rows(0, n).into_owned(),
        g: vg[n],
    })
}

/// Refines an approximate fold `y0` by Newton on the minimally augmented system.
/// `None` if the borders cannot be built or Newton does not converge in `max_iterations`.
pub fn refine_fold<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y0: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> Option<FoldPoint> {
    let n = eval.dim();
    let m = n + 1;
    let mut y = y0.to_vec();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * m];
    eval.jacobian(&y, &mut f, &mut jac, n, n);
    let (b, c) = real_null_vectors(&DMatrix::from_column_slice(n, n, &jac[..n * n]))?;
    let mut second = vec![0.0; n];
    let mut unit = vec![0.0; m];
    for _ in 0..max_iterations {
        let sys = bordered(eval, &y, &b, &c, &mut f, &mut jac)?;
        let mut newton = DMatrix::zeros(m, m);
        for j in 0..m {
            for i in 0..n {
                newton[(i, j)] = jac[j * n + i];
            }
        }
        let v_ext: Vec<f64> = sys.v.iter().copied().chain([0.0]).collect();
        for k in 0..m {
            unit.fill(0.0);
            unit[k] = 1.0;
            eval.second(&y, &v_ext, &unit, &mut second);
            newton[(n, k)] = -sys.w.iter().zip(&second).map(|(a, b)| a * b).sum::<f64>();
        }
        let rhs = DVector::from_iterator(m, f.iter().map(|v| -v).chain([-sys.g]));
        let step = newton.lu().solve(&rhs)?;
        if step.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (yi, d) in y.iter_mut().zip(step.iter()) {
            *yi += d;
        }
        if step.amax() <= tolerance * (1.0 + max_norm(&y)) {
            let sys = bordered(eval, &y, &b, &c, &mut f, &mut jac)?;
            let residual = max_norm(&f).max(sys.g.abs());
            let q_norm = sys.v.norm();
            let q: Vec<f64> = sys.v.iter().map(|v| v / q_norm).collect();
            let wq: f64 = sys.w.iter().zip(&q).map(|(a, b)| a * b).sum();
            if wq.abs() < 1e-300 {
                return None;
            }
            let p: Vec<f64> = sys.w.iter().map(|w| w / wq).collect();
            return Some(FoldPoint { y, q, p, residual });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// x' = lambda - x^2, y' = -y + x: fold at lambda = 0, x = 0.
    struct Fold(ProblemInfo);
    impl Problem for Fold {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] - x[0] * x[0];
            f[1] = x[0] - x[1];
        }
    }

    #[test]
    fn newton_on_the_augmented_system_lands_on_the_fold() {
        let problem = Fold(ProblemInfo {
            name: "fold".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        });
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let fold = refine_fold(&mut eval, &[0.05, 0.04, 0.01], 1e-12, 20).unwrap();
        assert!(fold.y.iter().all(|v| v.abs() < 1e-12), "{:?}", fold.y);
        assert!(fold.residual < 1e-14);
        // q is along (1, 1)/sqrt 2; p along (1, 0) with p.q = 1.
        assert!((fold.q[0].abs() - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((fold.p[0] * fold.q[0] - 1.0).abs() < 1e-12 && fold.p[1].abs() < 1e-12);
    }
}
