//! Normal-form coefficients at codimension-one points, with Kuznetsov's normalisation
//! (Elements of Applied Bifurcation Theory, 3rd ed., sections 3.5, 5.4 and 10.2):
//!
//! - fold (LP): `f_x q = 0`, `f_x^T p = 0`, `<q, q> = 1`, `<p, q> = 1`; the restriction to
//!   the centre manifold is `xi' = a xi^2 + ...` with `a = 1/2 <p, B(q, q)>`. The sign of
//!   `a` depends on the orientation of `q`; here `q` points along the branch's direction of
//!   travel at the fold.
//! - Hopf (H): `f_x q = i omega q`, `f_x^T p = -i omega p`, `<q, q> = 1`, `<p, q> = 1` with
//!   `<u, v> = u^H v`; the first Lyapunov coefficient
//!   `l1 = 1/(2 omega) Re[<p, C(q,q,q̄)> - 2 <p, B(q, A^{-1} B(q,q̄))>
//!   + <p, B(q̄, (2 i omega - A)^{-1} B(q,q))>]`; `l1 < 0` is supercritical (stable cycles),
//!   `l1 > 0` subcritical. For `z' = (beta + i omega) z + c z|z|^2` written in `x + i y = z`
//!   this gives `l1 = 2 Re(c) / omega`.
//!
//! `B` and `C` are the second and third derivatives of `f` in `x`, evaluated exactly with
//! hyper-dual numbers and extended to complex arguments by multilinearity.

use nalgebra::{Complex, DMatrix, DVector};

use crate::eval::Evaluator;
use crate::linalg::complex_null_vectors;
use crate::problem::DynProblem;

type C64 = Complex<f64>;

/// `B(u, v)` for complex `u`, `v` (state directions, `n` entries).
fn bilinear<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    u: &[C64],
    v: &[C64],
) -> Vec<C64> {
    let n = eval.dim();
    let parts = |w: &[C64], imag: bool| -> Vec<f64> {
        w.iter()
            .map(|z| if imag { z.im } else { z.re })
            .chain([0.0])
            .collect()
    };
    let mut out = vec![C64::new(0.0, 0.0); n];
    let mut tmp = vec![0.0; n];
    for (iu, iv) in [(false, false), (false, true), (true, false), (true, true)] {
        let factor = match (iu, iv) {
            (false, false) => C64::new(1.0, 0.0),
            (true, true) => C64::new(-1.0, 0.0),
            _ => C64::new(0.0, 1.0),
        };
        let (uu, vv) = (parts(u, iu), parts(v, iv));
        if uu.iter().all(|&c| c == 0.0) || vv.iter().all(|&c| c == 0.0) {
            continue;
        }
        eval.second(y, &uu, &vv, &mut tmp);
        for (o, t) in out.iter_mut().zip(&tmp) {
            *o += factor * t;
        }
    }
    out
}

/// `C(u, v, w)` for complex state directions.
fn trilinear<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    u: &[C64],
    v: &[C64],
    w: &[C64],
) -> Vec<C64> {
    let n = eval.dim();
    let parts = |z: &[C64], imag: bool| -> Vec<f64> {
        z.iter()
            .map(|c| if imag { c.im } else { c.re })
            .chain([0.0])
            .collect()
    };
    let i = C64::new(0.0, 1.0);
    let mut out = vec![C64::new(0.0, 0.0); n];
    let mut tmp = vec![0.0; n];
    for mask in 0..8u32 {
        let (iu, iv, iw) = (mask & 1 != 0, mask & 2 != 0, mask & 4 != 0);
        let factor = i.powu(mask.count_ones());
        let (uu, vv, ww) = (parts(u, iu), parts(v, iv), parts(w, iw));
        if [&uu, &vv, &ww].iter().any(|d| d.iter().all(|&c| c == 0.0)) {
            continue;
        }
        eval.third(y, &uu, &vv, &ww, &mut tmp);
        for (o, t) in out.iter_mut().zip(&tmp) {
            *o += factor * t;
        }
    }
    out
}

fn inner(p: &DVector<C64>, v: &[C64]) -> C64 {
    p.iter().zip(v).map(|(a, b)| a.conj() * b).sum()
}

/// Fold coefficient `a = 1/2 <p, B(q, q)>` for real unit `q` and `p` with `<p, q> = 1`.
pub fn fold_coefficient<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    q: &[f64],
    p: &[f64],
) -> f64 {
    let n = eval.dim();
    let qe: Vec<f64> = q.iter().copied().chain([0.0]).collect();
    let mut b = vec![0.0; n];
    eval.second(y, &qe, &qe, &mut b);
    0.5 * p.iter().zip(&b).map(|(a, c)| a * c).sum::<f64>()
}

/// First Lyapunov coefficient at a Hopf point `y` with `f_x = fx` (column-major `n x n`)
/// and critical frequency `omega > 0`. `None` if the eigenvectors or the linear solves fail.
pub fn first_lyapunov_coefficient<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    fx: &[f64],
    omega: f64,
) -> Option<f64> {
    let n = eval.dim();
    let a = DMatrix::from_column_slice(n, n, fx).map(C64::from);
    let iw = C64::new(0.0, omega);
    let shifted = &a - DMatrix::<C64>::identity(n, n) * iw;
    let (q, p) = complex_null_vectors(&shifted)?;
    // <q, q> = 1 already (unit singular vector); scale p so that <p, q> = 1.
    let pq = p.dotc(&q);
    if pq.norm() < 1e-12 {
        return None;
    }
    let p = p.map(|z| z / pq.conj());
    let q: Vec<C64> = q.iter().copied().collect();
    let qbar: Vec<C64> = q.iter().map(|z| z.conj()).collect();

    let c_qqqbar = trilinear(eval, y, &q, &q, &qbar);
    let b_qqbar = bilinear(eval, y, &q, &qbar);
    let b_qq = bilinear(eval, y, &q, &q);

    let h11 = a.clone().lu().solve(&DVector::from_vec(b_qqbar))?;
    let two_iw = DMatrix::<C64>::identity(n, n) * (iw * 2.0) - &a;
    let h20 = two_iw.lu().solve(&DVector::from_vec(b_qq))?;

    let h11: Vec<C64> = h11.iter().copied().collect();
    let h20: Vec<C64> = h20.iter().copied().collect();
    let b_q_h11 = bilinear(eval, y, &q, &h11);
    let b_qbar_h20 = bilinear(eval, y, &qbar, &h20);

    let value = inner(&p, &c_qqqbar) - inner(&p, &b_q_h11) * 2.0 + inner(&p, &b_qbar_h20);
    let l1 = value.re / (2.0 * omega);
    l1.is_finite().then_some(l1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// Hopf normal form with quadratic terms that the l1 formula must cancel out:
    /// x' = beta x - omega y + s x r^2 + k x^2, y' = omega x + beta y + s y r^2.
    struct StuartLandau(ProblemInfo);
    impl Problem for StuartLandau {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let (u, v) = (x[0], x[1]);
            let (beta, omega, s) = (p[0], p[1], p[2]);
            let r2 = u * u + v * v;
            f[0] = beta * u - omega * v + s * u * r2;
            f[1] = omega * u + beta * v + s * v * r2;
        }
    }

    fn stuart_landau() -> StuartLandau {
        StuartLandau(ProblemInfo {
            name: "stuart-landau".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![
                Parameter::new("beta", 0.0, ""),
                Parameter::new("omega", 1.0, ""),
                Parameter::new("s", -1.0, ""),
            ],
            derived: vec![],
            start: vec![0.0, 0.0],
        })
    }

    #[test]
    fn lyapunov_coefficient_of_the_hopf_normal_form_is_two_s_over_omega() {
        let problem = stuart_landau();
        for (omega, s) in [(1.0, -1.0), (2.5, 0.7), (0.3, -2.0)] {
            let mut eval = Evaluator::new(&problem, &[0.0, omega, s], 0);
            let fx = [0.0, omega, -omega, 0.0];
            let l1 = first_lyapunov_coefficient(&mut eval, &[0.0, 0.0, 0.0], &fx, omega).unwrap();
            assert!(
                (l1 - 2.0 * s / omega).abs() < 1e-12,
                "omega {omega}, s {s}: {l1}"
            );
        }
    }

    /// x' = lambda + x^2 y-independent fold plus a stable y.
    struct Saddle(ProblemInfo);
    impl Problem for Saddle {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] + x[0] * x[0] * 3.0;
            f[1] = -x[1];
        }
    }

    #[test]
    fn fold_coefficient_of_the_saddle_node_normal_form() {
        let problem = Saddle(ProblemInfo {
            name: "saddle".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![0.0, 0.0],
        });
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        // B(q, q) = (6 q0^2, 0); q = p = e_x gives a = 3.
        let a = fold_coefficient(&mut eval, &[0.0, 0.0, 0.0], &[1.0, 0.0], &[1.0, 0.0]);
        assert!((a - 3.0).abs() < 1e-14);
    }
}
