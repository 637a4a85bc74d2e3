//! Normal-form coefficients at codimension-two points of equilibria, with Kuznetsov's
//! normalisation (Elements of Applied Bifurcation Theory, 3rd ed., section 8.7;
//! Kuznetsov 1999, "Numerical normalization techniques for all codim 2 bifurcations of
//! equilibria in ODEs"), as in MATCONT. `A = f_x`; `B`, `C` are the second and third
//! derivatives of `f` in `x`, evaluated exactly with hyper-dual numbers.
//!
//! - cusp (CP): `A q = 0`, `A^T p = 0`, `<q, q> = 1`, `<p, q> = 1`, and `<p, B(q, q)> = 0`;
//!   on the centre manifold `xi' = beta1 + beta2 xi + c xi^3 + ...` with
//!   `c = 1/6 <p, C(q, q, q) + 3 B(q, h2)>`, `h2 = -A^INV B(q, q)` (the solution with
//!   `<q, h2> = 0`). For `x' = mu + lambda x - x^3` this is `c = -1`.
//! - Bogdanov-Takens (BT): `A q0 = 0`, `A q1 = q0`, `A^T p1 = 0`, `A^T p0 = p1`,
//!   `<q0, q0> = 1`, `<q0, q1> = 0`, `<p0, q0> = <p1, q1> = 1`, `<p0, q1> = <p1, q0> = 0`;
//!   the normal form `w0' = w1`, `w1' = a w0^2 + b w0 w1` has
//!   `a = 1/2 <p1, B(q0, q0)>` and `b = <p0, B(q0, q0)> + <p1, B(q0, q1)>`. The pair
//!   `(q0, q1)` is fixed up to a common sign, which flips both `a` and `b`; it is chosen so
//!   that `a >= 0`, so that the sign of `b` tells the two unfoldings apart.

use nalgebra::{DMatrix, DVector};

use crate::eval::Evaluator;
use crate::problem::DynProblem;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `B(u, v)`: second derivative of `f` in the state directions `u`, `v`.
fn b2<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    u: &[f64],
    v: &[f64],
) -> Vec<f64> {
    let n = eval.dim();
    let ext = |w: &[f64]| -> Vec<f64> { w.iter().copied().chain([0.0]).collect() };
    let mut out = vec![0.0; n];
    eval.second(y, &ext(u), &ext(v), &mut out);
    out
}

/// `C(u, u, u)` for a state direction `u`.
fn c3<P: DynProblem + ?Sized>(eval: &mut Evaluator<P>, y: &[f64], u: &[f64]) -> Vec<f64> {
    let n = eval.dim();
    let ue: Vec<f64> = u.iter().copied().chain([0.0]).collect();
    let mut out = vec![0.0; n];
    eval.third(y, &ue, &ue, &ue, &mut out);
    out
}

/// Solves `[[M, col], [row^T, 0]] [x; s] = [rhs; 0]` and returns `x`.
fn bordered_solve(m: &DMatrix<f64>, col: &[f64], row: &[f64], rhs: &[f64]) -> Option<Vec<f64>> {
    let n = m.nrows();
    let mut big = DMatrix::zeros(n + 1, n + 1);
    big.view_mut((0, 0), (n, n)).copy_from(m);
    for i in 0..n {
        big[(i, n)] = col[i];
        big[(n, i)] = row[i];
    }
    let r = DVector::from_iterator(n + 1, rhs.iter().copied().chain([0.0]));
    let x = big.lu().solve(&r)?;
    let out: Vec<f64> = x.iter().take(n).copied().collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// Cusp coefficient `c` at a cusp `y` with `f_x = fx` (column-major), from approximate
/// right and left null vectors `v`, `w` of `fx`.
pub fn cusp_coefficient<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    fx: &[f64],
    v: &[f64],
    w: &[f64],
) -> Option<f64> {
    let n = eval.dim();
    let a = DMatrix::from_column_slice(n, n, fx);
    let norm = dot(v, v).sqrt();
    let q: Vec<f64> = v.iter().map(|x| x / norm).collect();
    let wq = dot(w, &q);
    if wq.abs() < 1e-300 {
        return None;
    }
    let p: Vec<f64> = w.iter().map(|x| x / wq).collect();
    let bqq = b2(eval, y, &q, &q);
    let minus_bqq: Vec<f64> = bqq.iter().map(|x| -x).collect();
    let h2 = bordered_solve(&a, &p, &q, &minus_bqq)?;
    let cqqq = c3(eval, y, &q);
    let bqh = b2(eval, y, &q, &h2);
    let value: Vec<f64> = cqqq.iter().zip(&bqh).map(|(c, b)| c + 3.0 * b).collect();
    let c = dot(&p, &value) / 6.0;
    c.is_finite().then_some(c)
}

/// Bogdanov-Takens coefficients `(a, b)` at a BT point `y` with `f_x = fx`, from
/// approximate right and left null vectors `v`, `w` of `fx`.
pub fn bogdanov_takens_coefficients<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    fx: &[f64],
    v: &[f64],
    w: &[f64],
) -> Option<(f64, f64)> {
    let n = eval.dim();
    let a = DMatrix::from_column_slice(n, n, fx);
    let at = a.transpose();
    let norm = dot(v, v).sqrt();
    let mut q0: Vec<f64> = v.iter().map(|x| x / norm).collect();
    let wn = dot(w, w).sqrt();
    let mut p1: Vec<f64> = w.iter().map(|x| x / wn).collect();
    // A q1 = q0 with <q0, q1> = 0 (q0 lies in the range of A at a BT point).
    let q1 = bordered_solve(&a, &p1, &q0, &q0)?;
    let scale = dot(&p1, &q1);
    if scale.abs() < 1e-300 {
        return None;
    }
    p1.iter_mut().for_each(|x| *x /= scale);
    // A^T p0 = p1 with <p0, q1> = 0; then <p0, q0> = <p0, A q1> = <p1, q1> = 1.
    let p0 = bordered_solve(&at, &q0, &q1, &p1)?;
    let mut q1 = q1;
    let mut p0 = p0;
    let b00 = b2(eval, y, &q0, &q0);
    let mut a_coef = 0.5 * dot(&p1, &b00);
    if a_coef < 0.0 {
        // (q0, q1) -> -(q0, q1) keeps every normalisation with (p0, p1) -> -(p0, p1).
        for v in [&mut q0, &mut q1, &mut p0, &mut p1] {
            v.iter_mut().for_each(|x| *x = -*x);
        }
        a_coef = -a_coef;
    }
    let b00 = b2(eval, y, &q0, &q0);
    let b01 = b2(eval, y, &q0, &q1);
    let b_coef = dot(&p0, &b00) + dot(&p1, &b01);
    (a_coef.is_finite() && b_coef.is_finite()).then_some((a_coef, b_coef))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// A linear change of coordinates x = T u of the BT normal form
    /// u0' = u1, u1' = a u0^2 + b u0 u1 (T = [[1, 0], [0, 1]] or a shear-and-scale):
    /// f(x) = T g(T^-1 x). With T orthogonal the normalisation <q0, q0> = 1, <q0, q1> = 0
    /// gives q0 = T e0, q1 = T e1 and the coefficients a, b back exactly.
    struct RotatedBt(ProblemInfo, [f64; 4]);
    impl Problem for RotatedBt {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let [c, s, a, b] = self.1;
            // u = T^T x with T = [[c, -s], [s, c]].
            let u0 = x[0] * c + x[1] * s;
            let u1 = x[1] * c - x[0] * s;
            let g0 = u1 + p[0];
            let g1 = u0 * u0 * a + u0 * u1 * b;
            f[0] = g0 * c - g1 * s;
            f[1] = g0 * s + g1 * c;
        }
    }

    fn info2() -> ProblemInfo {
        ProblemInfo {
            name: "t".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![Parameter::new("beta", 0.0, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        }
    }

    #[test]
    fn bt_coefficients_of_a_rotated_normal_form() {
        for (angle, a, b) in [(0.0, 1.0, -1.0), (0.7, 2.5, 0.3), (-2.0, -1.5, 2.0)] {
            let (c, s) = (f64::cos(angle), f64::sin(angle));
            let problem = RotatedBt(info2(), [c, s, a, b]);
            let mut eval = Evaluator::new(&problem, &[0.0], 0);
            // f_x = T [[0, 1], [0, 0]] T^T, column-major.
            let t = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
            let j = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
            let fx = &t * j * t.transpose();
            // Null vectors of arbitrary length, as they come from a bordered solve.
            let v = [2.0 * c, 2.0 * s];
            let w = [-0.5 * s, 0.5 * c];
            let (ac, bc) =
                bogdanov_takens_coefficients(&mut eval, &[0.0, 0.0, 0.0], fx.as_slice(), &v, &w)
                    .unwrap();
            // a >= 0 by the sign convention: (a, b) -> (|a|, sign(a) b).
            assert!((ac - a.abs()).abs() < 1e-12, "{angle}: a {ac}");
            assert!((bc - b * a.signum()).abs() < 1e-12, "{angle}: b {bc}");
        }
    }

    /// x' = mu + k x^3 + m x y, y' = -y + x^2. The centre manifold is y = x^2 + O(x^3),
    /// so x' = mu + (k + m) x^3 + ...: the cusp coefficient is c = k + m, the m part
    /// coming through the term 3 B(q, h2) (q = p = e_x, h2 = (0, 2), B(q, h2) = (2 m, 0)).
    struct Cusp2(ProblemInfo, f64, f64);
    impl Problem for Cusp2 {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] + x[0] * x[0] * x[0] * self.1 + x[0] * x[1] * self.2;
            f[1] = x[0] * x[0] - x[1];
        }
    }

    #[test]
    fn cusp_coefficient_of_a_planar_cusp() {
        for (k, m) in [(-1.0, 0.0), (2.0, 3.0)] {
            let problem = Cusp2(info2(), k, m);
            let mut eval = Evaluator::new(&problem, &[0.0], 0);
            let fx = [0.0, 0.0, 0.0, -1.0];
            let c = cusp_coefficient(&mut eval, &[0.0, 0.0, 0.0], &fx, &[1.0, 0.0], &[1.0, 0.0])
                .unwrap();
            assert!((c - (k + m)).abs() < 1e-12, "{k} {m}: {c}");
        }
    }
}
