//! The 1:1 slow flow at the thesis parameters reproduces the limit points printed in
//! section 4.4 (`halfcar::reproduce::thesis::FIG4_3`) on a curve detached from the
//! small-amplitude branch (an isola).
//!
//! The engine's continuation is not used here: a small pseudo-arclength loop written in the
//! test follows the curve, and a Newton solve on the fold system `f = 0, J v = 0, v.v0 = 1`
//! locates each limit point.

#![allow(clippy::needless_range_loop)]

use continuation::DynProblem;
use halfcar::reproduce::thesis::{FIG4_3, FIG4_4_SIGMA1, FIG4_5_SIGMA1};
use halfcar::{Case, HalfCar};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

type V5 = SVector<f64, 5>;
/// `(sigma1, a1, a2)` of a point on a curve.
type CurvePoint = (f64, f64, f64);

/// `f` and the 4x5 Jacobian with respect to `(x, sigma)` at `y = (x, sigma)`.
fn eval(problem: &HalfCar, p: &[f64], y: &V5) -> (SVector<f64, 4>, SMatrix<f64, 4, 5>) {
    let mut f = SVector::<f64, 4>::zeros();
    let mut jac = SMatrix::<f64, 4, 5>::zeros();
    for j in 0..5 {
        let xd: Vec<Dual64> = (0..4)
            .map(|i| Dual64::new(y[i], if i == j { 1.0 } else { 0.0 }))
            .collect();
        let mut pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
        pd[0] = Dual64::new(y[4], if j == 4 { 1.0 } else { 0.0 });
        let mut fd = vec![Dual64::from(0.0); 4];
        problem.rhs_dual(&xd, &pd, &mut fd);
        for i in 0..4 {
            f[i] = fd[i].re;
            jac[(i, j)] = fd[i].eps;
        }
    }
    (f, jac)
}

/// Unit tangent of the solution curve, oriented along `previous`.
fn tangent(jac: &SMatrix<f64, 4, 5>, previous: &V5) -> V5 {
    let mut a = SMatrix::<f64, 5, 5>::zeros();
    a.fixed_view_mut::<4, 5>(0, 0).copy_from(jac);
    a.set_row(4, &previous.transpose());
    let mut rhs = V5::zeros();
    rhs[4] = 1.0;
    let t = a.lu().solve(&rhs).expect("regular bordered matrix");
    t.normalize()
}

/// Newton on `f(y) = 0` with the pseudo-arclength condition `t.(y - y_pred) = 0`.
fn correct(problem: &HalfCar, p: &[f64], mut y: V5, t: &V5) -> Option<V5> {
    let y_pred = y;
    for _ in 0..20 {
        let (f, jac) = eval(problem, p, &y);
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        a.fixed_view_mut::<4, 5>(0, 0).copy_from(&jac);
        a.set_row(4, &t.transpose());
        let mut r = V5::zeros();
        r.fixed_rows_mut::<4>(0).copy_from(&f);
        r[4] = t.dot(&(y - y_pred));
        let dy = a.lu().solve(&(-r))?;
        y += dy;
        if dy.norm() < 1e-13 {
            return Some(y);
        }
    }
    None
}

/// Newton on the fold system in `(x, sigma, v)`; the Jacobian by central differences.
fn locate_fold(problem: &HalfCar, p: &[f64], y: &V5, v0: &SVector<f64, 4>) -> V5 {
    let residual = |z: &SVector<f64, 9>| -> SVector<f64, 9> {
        let y = V5::from_iterator(z.iter().take(5).copied());
        let v = SVector::<f64, 4>::from_iterator(z.iter().skip(5).copied());
        let (f, jac) = eval(problem, p, &y);
        let jx = jac.fixed_view::<4, 4>(0, 0).into_owned();
        let jv = jx * v;
        let mut r = SVector::<f64, 9>::zeros();
        r.fixed_rows_mut::<4>(0).copy_from(&f);
        r.fixed_rows_mut::<4>(4).copy_from(&jv);
        r[8] = v.dot(v0) - 1.0;
        r
    };
    let mut z = SVector::<f64, 9>::zeros();
    z.fixed_rows_mut::<5>(0).copy_from(y);
    z.fixed_rows_mut::<4>(5).copy_from(v0);
    for _ in 0..30 {
        let r = residual(&z);
        let mut jac = SMatrix::<f64, 9, 9>::zeros();
        for j in 0..9 {
            let h = 1e-7 * (1.0 + z[j].abs());
            let (mut zp, mut zm) = (z, z);
            zp[j] += h;
            zm[j] -= h;
            jac.set_column(j, &((residual(&zp) - residual(&zm)) / (2.0 * h)));
        }
        let dz = jac.lu().solve(&(-r)).expect("regular fold system");
        z += dz;
        if dz.norm() < 1e-12 {
            break;
        }
    }
    assert!(residual(&z).norm() < 1e-10, "fold Newton did not converge");
    V5::from_iterator(z.iter().take(5).copied())
}

#[test]
fn one_to_one_isola_has_the_printed_limit_points() {
    let problem = HalfCar::new(Case::OneToOne);
    let p = problem.info().default_parameters();
    // Seeds on the isola: Newton at sigma = -58.55 from points on the circle a1 = 0.53.
    let mut start = None;
    for k in 0..36 {
        let g = k as f64 * std::f64::consts::TAU / 36.0;
        let guess = V5::new(0.53 * g.cos(), 0.53 * g.sin(), 0.0, 0.0, -58.55);
        let mut t = V5::zeros();
        t[4] = 1.0;
        // Fixed sigma: the arclength row with t = e_sigma pins sigma.
        if let Some(y) = correct(&problem, &p, guess, &t) {
            if y[0].hypot(y[1]) > 0.3 {
                start = Some(y);
                break;
            }
        }
    }
    let y0 = start.expect("no seed on the isola");
    eprintln!("isola seed (p1, q1, p2, q2, sigma): {:?}", y0.as_slice());
    // Pseudo-arclength around the curve until it closes.
    let (_, jac) = eval(&problem, &p, &y0);
    let mut t = tangent(&jac, &V5::new(0.0, 0.0, 0.0, 0.0, 1.0));
    let mut y = y0;
    let ds = 2e-3;
    let mut folds = Vec::new();
    let mut closed = false;
    let mut stability = Vec::new();
    for step in 0..20000 {
        let y_new = correct(&problem, &p, y + t * ds, &t).expect("corrector failed");
        let (_, jac) = eval(&problem, &p, &y_new);
        let t_new = tangent(&jac, &t);
        if t[4] * t_new[4] < 0.0 {
            let v0 = SVector::<f64, 4>::from_iterator(t_new.iter().take(4).copied()).normalize();
            folds.push(locate_fold(&problem, &p, &y_new, &v0));
        }
        let jx = jac.fixed_view::<4, 4>(0, 0).into_owned();
        let re = jx
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        stability.push((y_new[4], y_new[0].hypot(y_new[1]), re < 0.0));
        y = y_new;
        t = t_new;
        if step > 10 && (y - y0).norm() < 0.5 * ds {
            closed = true;
            break;
        }
    }
    assert!(
        closed,
        "the curve through the seed did not close: not an isola?"
    );
    let stable: Vec<_> = stability.iter().filter(|s| s.2).collect();
    let range = |k: usize| {
        stable
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                let v = if k == 0 { s.0 } else { s.1 };
                (lo.min(v), hi.max(v))
            })
    };
    eprintln!(
        "isola: {} points (ds = {ds}), {} stable; stable sigma range {:?}, a1 range {:?}",
        stability.len(),
        stable.len(),
        range(0),
        range(1)
    );
    // With the sign of (4.10) corrected the whole isola is unstable: on it the net front
    // damping B2/2 + 3 B3 a1^2/8 is ~0, so d(a1')/d(a1) = -(B2/2 + 9 B3 a1^2/8) ~ +5 > 0
    // (negative cubic damping wins above a1 = 0.53). The printed sign makes it look stable.
    assert!(
        stable.is_empty(),
        "stable points on the isola: {}",
        stable.len()
    );
    assert_eq!(folds.len(), 2, "limit points found: {folds:?}");
    let mut lps: Vec<(f64, f64, f64)> = folds
        .iter()
        .map(|y| (y[4], y[0].hypot(y[1]), y[2].hypot(y[3])))
        .collect();
    lps.sort_by(|a, b| a.0.total_cmp(&b.0));
    eprintln!("limit points (sigma, a1, a2): {lps:?}");
    let printed = FIG4_3.map(|p| (p.parameter, p.a1.unwrap(), p.a2.unwrap()));
    for ((s, a1, a2), (ps, pa1, pa2)) in lps.iter().zip(printed) {
        assert!((s - ps).abs() < 0.005, "sigma {s} vs printed {ps}");
        assert!((a1 - pa1).abs() < 0.0005, "a1 {a1} vs printed {pa1}");
        assert!((a2 - pa2).abs() < 0.000005, "a2 {a2} vs printed {pa2}");
    }
}

/// Follows the branch of `case` in `sigma1` (parameter 0) from the zero-state solution at
/// `from` towards `to` by pseudo-arclength; returns the point of largest `a1` and the folds.
fn trace_sigma1(
    case: Case,
    set: &[(&str, f64)],
    from: f64,
    to: f64,
) -> (CurvePoint, Vec<CurvePoint>) {
    let problem = HalfCar::new(case);
    let info = problem.info();
    let mut p = info.default_parameters();
    for (name, value) in set {
        p[info.parameter_index(name).unwrap()] = *value;
    }
    let mut pin = V5::zeros();
    pin[4] = 1.0;
    let mut y = correct(&problem, &p, V5::new(0.0, 0.0, 0.0, 0.0, from), &pin).unwrap();
    let (_, jac) = eval(&problem, &p, &y);
    let dir = if to > from { 1.0 } else { -1.0 };
    let mut t = tangent(&jac, &(pin * dir));
    let mut best = (from, 0.0, 0.0);
    let mut folds = Vec::new();
    let mut ds = 0.02;
    for _ in 0..200_000 {
        let Some(y_new) = correct(&problem, &p, y + t * ds, &t) else {
            ds *= 0.5;
            assert!(ds > 1e-8, "step size underflow at {y:?}");
            continue;
        };
        ds = (ds * 1.5).min(0.02);
        let (_, jac) = eval(&problem, &p, &y_new);
        let t_new = tangent(&jac, &t);
        let (a1, a2) = (y_new[0].hypot(y_new[1]), y_new[2].hypot(y_new[3]));
        if a1 > best.1 {
            best = (y_new[4], a1, a2);
        }
        if t[4] * t_new[4] < 0.0 {
            let v0 = SVector::<f64, 4>::from_iterator(t_new.iter().take(4).copied()).normalize();
            let f = locate_fold(&problem, &p, &y_new, &v0);
            folds.push((f[4], f[0].hypot(f[1]), f[2].hypot(f[3])));
        }
        y = y_new;
        t = t_new;
        if (y[4] - to) * dir > 0.0 {
            break;
        }
    }
    (best, folds)
}

#[test]
fn one_to_three_maxima_are_near_the_printed_points() {
    // The "maxima" of figs. 4.4(a) and 4.5(a) (`sigma1`, `a1`). The thesis notes say these are points near the maxima; the maxima are at the upper folds.
    for (case, printed) in [
        (Case::OneToThreePrimary, &FIG4_4_SIGMA1[0]),
        (Case::OneToThreeSuperharmonic, &FIG4_5_SIGMA1[0]),
    ] {
        let printed = (printed.parameter, printed.a1.unwrap());
        let (best, folds) = trace_sigma1(case, &[], 10.0, -40.0);
        eprintln!("{case:?}: max a1 at {best:?}; folds (sigma1, a1, a2) {folds:?}");
        assert_eq!(folds.len(), 2, "{case:?}: an S-shaped curve has two folds");
        assert!(
            (best.0 - printed.0).abs() < 0.1,
            "{case:?}: {best:?} vs {printed:?}"
        );
        assert!(
            (best.1 - printed.1).abs() < 0.01 * printed.1,
            "{case:?}: {best:?} vs {printed:?}"
        );
    }
}
