//! First and second Lyapunov coefficients at a Hopf point by the normalisation method
//! (Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., sections 3.5 and 8.3;
//! Kuznetsov 1999, "Numerical normalization techniques for all codim 2 bifurcations of
//! equilibria in ODEs"): the centre manifold `x = H(w, w̄) = sum eta_jk w^j w̄^k` and the
//! Poincaré normal form `w' = i omega w + c1 w^2 w̄ + c2 w^3 w̄^2 + ...` are solved
//! order by order from the invariance equation `A H + F(H) = H_w w' + H_w̄ w̄'`, where
//! `F(x) = sum_m D^m f[x, ..., x] / m!` (`m = 2..5`). For each monomial `w^j w̄^k`:
//!
//! `(i omega (j - k) - A) eta_jk = Phi_jk - nu_jk`,
//!
//! with `Phi_jk` the `w^j w̄^k` coefficient of `F(H)` (computed generically, from every
//! multiset of lower monomials, so no hand-expanded term list) and `nu_jk` the
//! normal-form terms: `nu_21 = c1 q`, `nu_31 = 2 c1 eta_20`, `nu_22 = (c1 + c̄1) eta_11`,
//! `nu_32 = c2 q + (2 c1 + c̄1) eta_21`. Solvability with `<p, eta_21> = 0` gives
//! `c1 = <p, Phi_21>` and `c2 = <p, Phi_32>`; then `l1 = Re c1 / omega` and (where
//! `Re c1 = 0`, at a GH point) `l2 = Re c2 / omega`.
//!
//! Normalisation: `A q = i omega q`, `<q, q> = 1`, `<p, q> = 1` as for the engine's `l1`
//! (so `l1` agrees with [`crate::normal_form::first_lyapunov_coefficient`]). For
//! `z' = i omega z + c z|z|^2 + d z|z|^4` in `x + i y = z` this gives `l1 = 2 Re c /
//! omega` and `l2 = 4 Re d / omega` (`x = w q + c.c.` with `q = (1, -i)/sqrt 2` means
//! `z = sqrt 2 w`). `l2 < 0`: the cycle born at the subcritical side folds into a
//! stable one (Kuznetsov, section 8.3).

use std::collections::HashMap;

use nalgebra::{Complex, DMatrix, DVector};
use num_dual::{Dual, Dual64};

use crate::linalg::complex_null_vectors;
use crate::problem::{Dual5, DynProblem};

type C64 = Complex<f64>;

/// `D^m f(x)[u1, ..., um]` for `m <= 5` real or complex directions, by [`Dual5`].
struct Forms<'a, P: ?Sized> {
    problem: &'a P,
    x: Vec<f64>,
    p: Vec<Dual5>,
    dx: Vec<Dual5>,
    df: Vec<Dual5>,
}

fn seed(v: f64, s: [f64; 5]) -> Dual5 {
    let d1 = Dual64::new(v, s[0]);
    let d2 = Dual::new(d1, Dual64::from(s[1]));
    let d3 = Dual::new(d2, Dual::<Dual64>::from(s[2]));
    let d4 = Dual::new(d3, Dual::<Dual<Dual64>>::from(s[3]));
    Dual::new(d4, Dual::<Dual<Dual<Dual64>>>::from(s[4]))
}

/// The mixed partial in the first `m` seeds.
fn mixed(d: &Dual5, m: usize) -> f64 {
    match m {
        1 => d.re.re.re.re.eps,
        2 => d.re.re.re.eps.eps,
        3 => d.re.re.eps.eps.eps,
        4 => d.re.eps.eps.eps.eps,
        _ => d.eps.eps.eps.eps.eps,
    }
}

impl<'a, P: DynProblem + ?Sized> Forms<'a, P> {
    fn new(problem: &'a P, x: &[f64], params: &[f64]) -> Self {
        let n = x.len();
        Forms {
            problem,
            x: x.to_vec(),
            p: params.iter().map(|&v| seed(v, [0.0; 5])).collect(),
            dx: vec![seed(0.0, [0.0; 5]); n],
            df: vec![seed(0.0, [0.0; 5]); n],
        }
    }

    fn real(&mut self, dirs: &[Vec<f64>]) -> Vec<f64> {
        let m = dirs.len();
        for i in 0..self.x.len() {
            let mut s = [0.0; 5];
            for (k, d) in dirs.iter().enumerate() {
                s[k] = d[i];
            }
            self.dx[i] = seed(self.x[i], s);
        }
        self.problem.rhs_dual5(&self.dx, &self.p, &mut self.df);
        self.df.iter().map(|d| mixed(d, m)).collect()
    }

    /// The multilinear form at complex arguments, expanded into real and imaginary parts.
    fn complex(&mut self, args: &[&[C64]]) -> Vec<C64> {
        let m = args.len();
        let n = self.x.len();
        let mut out = vec![C64::new(0.0, 0.0); n];
        for mask in 0..(1u32 << m) {
            let dirs: Vec<Vec<f64>> = args
                .iter()
                .enumerate()
                .map(|(k, a)| {
                    a.iter()
                        .map(|z| if mask & (1 << k) != 0 { z.im } else { z.re })
                        .collect()
                })
                .collect();
            if dirs.iter().any(|d| d.iter().all(|&v| v == 0.0)) {
                continue;
            }
            let factor = C64::new(0.0, 1.0).powu(mask.count_ones());
            for (o, v) in out.iter_mut().zip(self.real(&dirs)) {
                *o += factor * v;
            }
        }
        out
    }
}

/// Taylor coefficients `eta_jk` of the centre manifold, `eta_kj = conj(eta_jk)`.
struct Manifold(HashMap<(usize, usize), Vec<C64>>);

impl Manifold {
    fn get(&self, j: usize, k: usize) -> Option<Vec<C64>> {
        self.0.get(&(j, k)).cloned().or_else(|| {
            self.0
                .get(&(k, j))
                .map(|v| v.iter().map(|z| z.conj()).collect())
        })
    }

    /// Every monomial known (either way round) with exponents within `(j, k)`.
    fn monomials(&self, j: usize, k: usize) -> Vec<((usize, usize), Vec<C64>)> {
        let mut out = Vec::new();
        for a in 0..=j {
            for b in 0..=k {
                if a + b > 0 && (a, b) != (j, k) {
                    if let Some(v) = self.get(a, b) {
                        out.push(((a, b), v));
                    }
                }
            }
        }
        out
    }
}

/// Multisets (non-decreasing index lists) of at least two monomials summing to `rest`.
fn multisets(
    degrees: &[(usize, usize)],
    rest: (usize, usize),
    start: usize,
    current: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    if rest == (0, 0) {
        if current.len() >= 2 {
            out.push(current.clone());
        }
        return;
    }
    for (i, &(a, b)) in degrees.iter().enumerate().skip(start) {
        if a <= rest.0 && b <= rest.1 && current.len() < 5 {
            current.push(i);
            multisets(degrees, (rest.0 - a, rest.1 - b), i, current, out);
            current.pop();
        }
    }
}

/// `Phi_jk`: the `w^j w̄^k` coefficient of `F(H)`. An ordered `m`-tuple of monomials
/// contributes `D^m f[...] / m!`; a multiset stands for `m! / prod(mult!)` tuples.
fn phi<P: DynProblem + ?Sized>(
    forms: &mut Forms<P>,
    manifold: &Manifold,
    j: usize,
    k: usize,
) -> Vec<C64> {
    let known = manifold.monomials(j, k);
    let degrees: Vec<(usize, usize)> = known.iter().map(|(d, _)| *d).collect();
    let mut sets = Vec::new();
    multisets(&degrees, (j, k), 0, &mut Vec::new(), &mut sets);
    let mut out = vec![C64::new(0.0, 0.0); forms.x.len()];
    for set in sets {
        let mut weight = 1.0;
        let mut run = 1.0;
        for w in 1..set.len() {
            if set[w] == set[w - 1] {
                run += 1.0;
                weight *= run;
            } else {
                run = 1.0;
            }
        }
        let args: Vec<&[C64]> = set.iter().map(|&i| known[i].1.as_slice()).collect();
        for (o, v) in out.iter_mut().zip(forms.complex(&args)) {
            *o += v / weight;
        }
    }
    out
}

/// Solves `(i omega s - A) eta = rhs`.
fn solve(a: &DMatrix<C64>, omega: f64, s: f64, rhs: &[C64]) -> Option<Vec<C64>> {
    let n = a.nrows();
    let m = DMatrix::<C64>::identity(n, n) * C64::new(0.0, omega * s) - a;
    let x = m.lu().solve(&DVector::from_column_slice(rhs))?;
    x.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then(|| x.iter().copied().collect())
}

fn inner(p: &[C64], v: &[C64]) -> C64 {
    p.iter().zip(v).map(|(a, b)| a.conj() * b).sum()
}

/// First and second Lyapunov coefficients `(l1, l2)` at the Hopf point `x` (parameters
/// `params`, `f_x = fx` column-major, critical frequency `omega`); `l2` is meaningful
/// where `l1 = 0`. `None` if the eigenvectors or a linear solve fail.
pub fn lyapunov_coefficients<P: DynProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    params: &[f64],
    fx: &[f64],
    omega: f64,
) -> Option<(f64, f64)> {
    let n = x.len();
    let a = DMatrix::from_column_slice(n, n, fx).map(C64::from);
    let iw = C64::new(0.0, omega);
    let (q, p) = complex_null_vectors(&(&a - DMatrix::<C64>::identity(n, n) * iw))?;
    let pq = p.dotc(&q);
    if pq.norm() < 1e-12 {
        return None;
    }
    let p: Vec<C64> = p.iter().map(|z| z / pq.conj()).collect();
    let q: Vec<C64> = q.iter().copied().collect();
    let mut forms = Forms::new(problem, x, params);
    let mut h = Manifold(HashMap::new());
    h.0.insert((1, 0), q.clone());
    for (j, k) in [(2, 0), (1, 1), (3, 0)] {
        let rhs = phi(&mut forms, &h, j, k);
        let eta = solve(&a, omega, j as f64 - k as f64, &rhs)?;
        h.0.insert((j, k), eta);
    }
    let phi21 = phi(&mut forms, &h, 2, 1);
    let c1 = inner(&p, &phi21);
    // eta_21 from the bordered system [[i omega - A, q], [p^H, 0]], so <p, eta_21> = 0.
    let mut bordered = DMatrix::<C64>::zeros(n + 1, n + 1);
    bordered
        .view_mut((0, 0), (n, n))
        .copy_from(&(DMatrix::<C64>::identity(n, n) * iw - &a));
    for i in 0..n {
        bordered[(i, n)] = q[i];
        bordered[(n, i)] = p[i].conj();
    }
    let rhs = DVector::from_iterator(
        n + 1,
        phi21
            .iter()
            .zip(&q)
            .map(|(f, qi)| f - c1 * qi)
            .chain([C64::new(0.0, 0.0)]),
    );
    let eta21 = bordered.lu().solve(&rhs)?;
    h.0.insert((2, 1), eta21.rows(0, n).iter().copied().collect());
    let eta20 = h.get(2, 0)?;
    let eta11 = h.get(1, 1)?;
    let rhs31: Vec<C64> = phi(&mut forms, &h, 3, 1)
        .iter()
        .zip(&eta20)
        .map(|(f, e)| f - c1 * 2.0 * e)
        .collect();
    let eta31 = solve(&a, omega, 2.0, &rhs31)?;
    let rhs22: Vec<C64> = phi(&mut forms, &h, 2, 2)
        .iter()
        .zip(&eta11)
        .map(|(f, e)| f - (c1 + c1.conj()) * e)
        .collect();
    let eta22 = solve(&a, omega, 0.0, &rhs22)?;
    h.0.insert((3, 1), eta31);
    h.0.insert((2, 2), eta22);
    let c2 = inner(&p, &phi(&mut forms, &h, 3, 2));
    let (l1, l2) = (c1.re / omega, c2.re / omega);
    (l1.is_finite() && l2.is_finite()).then_some((l1, l2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Evaluator;
    use crate::normal_form::first_lyapunov_coefficient;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// The Bautin normal form `z' = (beta1 + i omega) z + (beta2 + i d) z|z|^2 + s z|z|^4`
    /// in `x + i y = z`, seen through the near-identity change of coordinates
    /// `x = y + Q(y)`, `Q(y) = (a y0^2, b y0 y1)`: `y' = (I + DQ(y))^-1 f(y + Q(y))`. The
    /// change adds quadratic, cubic, ... terms but leaves the linear part, and so `q`,
    /// and the normal-form coefficients `l1 = 2 beta2 / omega`, `l2 = 4 s / omega` (at
    /// `l1 = 0`) unchanged.
    struct Bautin(ProblemInfo, [f64; 5]);
    impl Problem for Bautin {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, y: &[S], p: &[S], f: &mut [S]) {
            let [omega, d, s, a, b] = self.1;
            let (x0, x1) = (y[0] + y[0] * y[0] * a, y[1] + y[0] * y[1] * b);
            let r2 = x0 * x0 + x1 * x1;
            let re = p[0] + p[1] * r2 + r2 * r2 * s;
            let im = r2 * d + omega;
            let g0 = re * x0 - im * x1;
            let g1 = im * x0 + re * x1;
            // (I + DQ)^-1 with DQ = [[2 a y0, 0], [b y1, b y0]].
            let m00 = y[0] * (2.0 * a) + 1.0;
            let m11 = y[0] * b + 1.0;
            let m10 = y[1] * b;
            f[0] = g0 / m00;
            f[1] = (g1 - m10 * f[0]) / m11;
        }
    }

    fn bautin(params: [f64; 5]) -> Bautin {
        Bautin(
            ProblemInfo {
                name: "bautin".into(),
                description: String::new(),
                variables: vec!["x".into(), "y".into()],
                parameters: vec![
                    Parameter::new("beta1", 0.0, ""),
                    Parameter::new("beta2", 0.0, ""),
                ],
                derived: vec![],
                start: vec![0.0, 0.0],
            },
            params,
        )
    }

    #[test]
    fn l2_of_the_bautin_normal_form_in_curved_coordinates() {
        for (omega, d, s, a, b) in [
            (1.0, 0.0, -1.0, 0.0, 0.0),
            (1.0, 0.0, 1.0, 0.7, -0.4),
            (2.0, 0.8, -0.5, 0.3, 1.1),
        ] {
            let problem = bautin([omega, d, s, a, b]);
            let fx = [0.0, omega, -omega, 0.0];
            let (l1, l2) =
                lyapunov_coefficients(&problem, &[0.0, 0.0], &[0.0, 0.0], &fx, omega).unwrap();
            assert!(l1.abs() < 1e-12, "{omega} {d} {s} {a} {b}: l1 = {l1}");
            let expected = 4.0 * s / omega;
            assert!(
                (l2 - expected).abs() < 1e-10,
                "{omega} {d} {s} {a} {b}: l2 = {l2}, expected {expected}"
            );
        }
    }

    #[test]
    fn l1_agrees_with_the_engine_formula_away_from_gh() {
        for (beta2, a, b) in [(-0.6, 0.5, 0.2), (1.3, -0.8, 0.9)] {
            let problem = bautin([1.5, 0.4, -1.0, a, b]);
            let fx = [0.0, 1.5, -1.5, 0.0];
            let (l1, _) =
                lyapunov_coefficients(&problem, &[0.0, 0.0], &[0.0, beta2], &fx, 1.5).unwrap();
            let mut eval = Evaluator::new(&problem, &[0.0, beta2], 0);
            let engine = first_lyapunov_coefficient(&mut eval, &[0.0, 0.0, 0.0], &fx, 1.5).unwrap();
            assert!(
                (l1 - engine).abs() < 1e-12 && (l1 - 2.0 * beta2 / 1.5).abs() < 1e-12,
                "{l1} {engine}"
            );
        }
    }
}
