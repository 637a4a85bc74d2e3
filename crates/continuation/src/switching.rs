//! Branch switching at a simple branch point (BP) of equilibria, as in AUTO and MATCONT.
//!
//! At a BP `y* = (x*, lambda*)` the `n x (n + 1)` Jacobian `F_y` has rank `n - 1`: its null
//! space is spanned by `phi1` (the tangent of the known branch) and `phi2`, and its left
//! null vector `psi` (`psi^T F_y = 0`) is unique. Every branch through `y*` has a tangent
//! `a phi1 + b phi2` whose coefficients solve the algebraic bifurcation equation
//! `c11 a^2 + 2 c12 a b + c22 b^2 = 0` with `c_ij = psi^T F_yy[phi_i, phi_j]` (Kuznetsov,
//! Elements of Applied Bifurcation Theory, sec. 10.2; Doedel's AUTO notes). At a simple BP
//! the quadratic form is indefinite and has two real root directions: one is the known
//! branch, the other is the new one.
//!
//! Because a BP found by the test-function zero is only as accurate as the corrector (about
//! `1e-9`), it is first refined by Newton on the regular extended system
//! `F(y) + beta psi = 0`, `F_y(y)^T psi = 0`, `|psi|^2 = 1` in the unknowns
//! `(y, beta, psi)` (`2n + 2` equations; `beta = 0` at a BP), whose Jacobian is
//! non-singular at a simple BP. The second derivatives come from [`Evaluator::second`].

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::branch::{Branch, SpecialKind};
use crate::corrector::max_norm;
use crate::equilibria::continue_branch_through;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::Settings;

/// Newton iterations allowed when refining a branch point.
const REFINE_ITERATIONS: usize = 20;

/// A refined branch point cannot have moved farther than this (relative to `1 + |y|`)
/// from its estimate; a larger move means Newton went to another solution.
const MAX_REFINE_MOVE: f64 = 1e-2;

/// `F_y` counts as rank-deficient at a branch-point estimate when its smallest singular
/// value is below this (relative to `1 + max |F_y|`); a BP located by the test-function
/// zero to the corrector tolerance is far inside it.
const RANK_TOLERANCE: f64 = 1e-6;

/// A new-branch tangent whose parameter component is below this (unit tangent) counts as
/// orthogonal to the parameter axis, as at a pitchfork.
const VERTICAL: f64 = 1e-6;

/// A branch point refined on the extended system.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    /// Extended state `(x, lambda)` at the branch point.
    pub y: Vec<f64>,
    /// Left null vector of `F_y`, unit length.
    pub psi: Vec<f64>,
    /// Max-norm of the extended system's residual at `y`.
    pub residual: f64,
    /// Newton iterations used.
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "a diagnostic the unit tests read")
    )]
    pub iterations: usize,
}

/// The data of a branch switch: the branch point and both branches' tangents there.
#[derive(Clone, Debug)]
pub struct Switch {
    /// Extended state at the branch point (refined, unless the refinement failed).
    pub y: Vec<f64>,
    /// Whether `y` comes from Newton on the extended system.
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "a diagnostic the unit tests read")
    )]
    pub refined: bool,
    /// Residual at `y`: of the extended system if refined, else `max(|F|, sigma)` with
    /// `sigma` the second-smallest singular value of `F_y` padded square (zero at a BP).
    pub residual: f64,
    /// Unit tangent of the new branch at `y`, oriented so that the parameter increases
    /// along it (or, when the new branch is orthogonal to the parameter axis, so that its
    /// largest state component is positive).
    pub direction: Vec<f64>,
}

/// The secant through the computed points of `branch` around its point `index` (the
/// special point's `index`: the points `index` and `index + 1`, or `index - 1` and `index`
/// at the end), in the extended space `(x, parameter)`: an approximate tangent of the
/// branch there, good enough to tell the known branch from the new one at a branch point.
/// `None` if the branch has fewer than two points.
pub fn secant_tangent(branch: &Branch, index: usize) -> Option<Vec<f64>> {
    let len = branch.points.len();
    if len < 2 {
        return None;
    }
    let i = index.min(len - 2);
    let (a, b) = (&branch.points[i], &branch.points[i + 1]);
    Some(
        b.x.iter()
            .zip(&a.x)
            .map(|(u, v)| u - v)
            .chain([b.parameter - a.parameter])
            .collect(),
    )
}

/// `F(y)` and `F_y(y)` (`n x (n + 1)`).
fn jacobian<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
) -> (Vec<f64>, DMatrix<f64>) {
    let n = eval.dim();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * (n + 1)];
    eval.jacobian(y, &mut f, &mut jac, n, n + 1);
    (f, DMatrix::from_column_slice(n, n + 1, &jac))
}

/// The Hessian of `psi^T F` at `y`: entry `(j, k)` is `psi^T F_yy[e_j, e_k]`.
fn weighted_hessian<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    psi: &[f64],
) -> DMatrix<f64> {
    let m = y.len();
    let mut h = DMatrix::zeros(m, m);
    let mut second = vec![0.0; m - 1];
    let (mut ej, mut ek) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..m {
        ej[j] = 1.0;
        for k in j..m {
            ek[k] = 1.0;
            eval.second(y, &ej, &ek, &mut second);
            let v: f64 = psi.iter().zip(&second).map(|(a, b)| a * b).sum();
            h[(j, k)] = v;
            h[(k, j)] = v;
            ek[k] = 0.0;
        }
        ej[j] = 0.0;
    }
    h
}

/// Unit left null vector of the `n x (n + 1)` matrix `fy` (its smallest left singular
/// vector).
fn left_null_vector(fy: &DMatrix<f64>) -> Option<DVector<f64>> {
    let svd = fy.clone().try_svd(true, false, f64::EPSILON, 1000)?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some(svd.u?.column(k).into_owned())
}

/// Orthonormal basis of the two-dimensional (approximate) null space of the `n x (n + 1)`
/// matrix `fy`: the right singular vectors of its two smallest singular values, and the
/// larger of those two values (zero when `fy` has rank `n - 1`).
fn null_space(fy: &DMatrix<f64>) -> Option<([DVector<f64>; 2], f64)> {
    let (n, m) = fy.shape();
    // Padding with a zero row makes the matrix square, so the SVD returns all of V.
    let mut square = DMatrix::zeros(m, m);
    square.view_mut((0, 0), (n, m)).copy_from(fy);
    let svd = square.try_svd(false, true, f64::EPSILON, 1000)?;
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
    let v_t = svd.v_t?;
    Some((
        [v_t.row(order[0]).transpose(), v_t.row(order[1]).transpose()],
        svd.singular_values[order[1]],
    ))
}

/// Refines an approximate branch point `y0` by Newton on the extended system
/// `F(y) + beta psi = 0`, `F_y^T psi = 0`, `(|psi|^2 - 1) / 2 = 0`. `None` if Newton does
/// not converge (to `tolerance (1 + |z|)` in the max-norm of the step) in
/// `max_iterations`, e.g. because `y0` is not near a simple branch point.
pub fn refine_branch_point<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y0: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> Option<BranchPoint> {
    let n = eval.dim();
    let m = n + 1;
    let size = 2 * n + 2;
    let mut y = y0.to_vec();
    let (_, fy) = jacobian(eval, &y);
    let mut psi: Vec<f64> = left_null_vector(&fy)?.iter().copied().collect();
    let mut beta = 0.0;
    let residual = |f: &[f64], fy: &DMatrix<f64>, psi: &[f64], beta: f64| {
        let psi_v = DVector::from_column_slice(psi);
        let g1 = max_norm(
            &f.iter()
                .zip(psi)
                .map(|(a, b)| a + beta * b)
                .collect::<Vec<_>>(),
        );
        let g2 = (fy.transpose() * &psi_v).amax();
        let g3 = 0.5 * (psi_v.norm_squared() - 1.0);
        g1.max(g2).max(g3.abs())
    };
    for iteration in 1..=max_iterations {
        let (f, fy) = jacobian(eval, &y);
        let h = weighted_hessian(eval, &y, &psi);
        let psi_v = DVector::from_column_slice(&psi);
        let mut jac = DMatrix::zeros(size, size);
        jac.view_mut((0, 0), (n, m)).copy_from(&fy);
        jac.view_mut((0, m), (n, 1)).copy_from(&psi_v);
        for i in 0..n {
            jac[(i, m + 1 + i)] = beta;
        }
        jac.view_mut((n, 0), (m, m)).copy_from(&h);
        jac.view_mut((n, m + 1), (m, n)).copy_from(&fy.transpose());
        jac.view_mut((size - 1, m + 1), (1, n))
            .copy_from(&psi_v.transpose());
        let g2 = fy.transpose() * &psi_v;
        let mut rhs = DVector::zeros(size);
        for i in 0..n {
            rhs[i] = -(f[i] + beta * psi[i]);
        }
        for i in 0..m {
            rhs[n + i] = -g2[i];
        }
        rhs[size - 1] = -0.5 * (psi_v.norm_squared() - 1.0);
        let step = jac.lu().solve(&rhs)?;
        if step.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (yi, d) in y.iter_mut().zip(step.rows(0, m).iter()) {
            *yi += d;
        }
        beta += step[m];
        for (p, d) in psi.iter_mut().zip(step.rows(m + 1, n).iter()) {
            *p += d;
        }
        let scale = 1.0 + max_norm(&y).max(beta.abs()).max(max_norm(&psi));
        if step.amax() <= tolerance * scale {
            let (f, fy) = jacobian(eval, &y);
            let residual = residual(&f, &fy, &psi, beta).max(beta.abs());
            let norm = psi.iter().map(|v| v * v).sum::<f64>().sqrt();
            psi.iter_mut().for_each(|v| *v /= norm);
            return Some(BranchPoint {
                y,
                psi,
                residual,
                iterations: iteration,
            });
        }
    }
    None
}

/// The error of a failed singular value decomposition of `F_y`.
fn svd_failed() -> ContinuationError {
    ContinuationError::DecompositionFailed {
        what: "singular value decomposition of F_y at the branch point".into(),
    }
}

/// The switching data at the branch point estimate `y_bp` of the branch with approximate
/// tangent `known_tangent` (`n + 1` entries each; the tangent only decides which root of the
/// bifurcation equation is the known branch). With `refine`, the point is first refined
/// by [`refine_branch_point`] (kept only if Newton converges nearby).
pub fn switch_data<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y_bp: &[f64],
    known_tangent: &[f64],
    tolerance: f64,
    refine: bool,
) -> Result<Switch, ContinuationError> {
    let m = eval.dim() + 1;
    for (what, v) in [
        ("the branch point", y_bp),
        ("the known tangent", known_tangent),
    ] {
        if v.len() != m {
            return Err(ContinuationError::Dimension {
                what: what.into(),
                expected: m,
                found: v.len(),
            });
        }
        if let Some((i, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(ContinuationError::NonFinite {
                name: format!("entry {i} of {what}"),
                value,
            });
        }
    }
    let refined = refine
        .then(|| refine_branch_point(eval, y_bp, tolerance, REFINE_ITERATIONS))
        .flatten()
        .filter(|bp| {
            let moved =
                bp.y.iter()
                    .zip(y_bp)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            moved <= MAX_REFINE_MOVE * (1.0 + max_norm(y_bp))
        });
    let (y, psi, refined_residual) = match refined {
        Some(bp) => (bp.y, DVector::from_vec(bp.psi), Some(bp.residual)),
        None => {
            let (_, fy) = jacobian(eval, y_bp);
            let psi = left_null_vector(&fy).ok_or_else(svd_failed)?;
            (y_bp.to_vec(), psi, None)
        }
    };
    let (f, fy) = jacobian(eval, &y);
    let ([v1, v2], sigma) = null_space(&fy).ok_or_else(svd_failed)?;
    if sigma > RANK_TOLERANCE * (1.0 + fy.amax()) {
        return Err(ContinuationError::BranchPointFullRank { y, sigma });
    }
    // phi1: the known tangent projected onto the null space; phi2 completes the basis.
    let t = DVector::from_column_slice(known_tangent);
    let (a1, a2) = (v1.dot(&t), v2.dot(&t));
    let norm = a1.hypot(a2);
    if norm < 0.5 * t.norm() {
        return Err(ContinuationError::TangentOffBranch {
            projection: norm,
            norm: t.norm(),
        });
    }
    let phi1 = (&v1 * a1 + &v2 * a2) / norm;
    let phi2 = (&v2 * a1 - &v1 * a2) / norm;
    let h = weighted_hessian(eval, &y, psi.as_slice());
    let c11 = phi1.dot(&(&h * &phi1));
    let c12 = phi1.dot(&(&h * &phi2));
    let c22 = phi2.dot(&(&h * &phi2));
    // Roots of the indefinite form: in its eigenbasis l1 u^2 + l2 w^2 = 0 with l1 > 0 > l2,
    // so (u, w) = (sqrt(-l2), +-sqrt(l1)).
    let eig = SymmetricEigen::new(nalgebra::Matrix2::new(c11, c12, c12, c22));
    let (i_pos, i_neg) = if eig.eigenvalues[0] >= eig.eigenvalues[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let (l1, l2) = (eig.eigenvalues[i_pos], eig.eigenvalues[i_neg]);
    let scale = l1.abs().max(l2.abs());
    if !(l1 > 1e-10 * scale && l2 < -1e-10 * scale) {
        return Err(ContinuationError::BranchPointDegenerate {
            coefficients: [c11, c12, c22],
        });
    }
    let (e1, e2) = (
        eig.eigenvectors.column(i_pos).into_owned(),
        eig.eigenvectors.column(i_neg).into_owned(),
    );
    let roots = [1.0, -1.0].map(|s| {
        let ab = e1 * (-l2).sqrt() + e2 * (s * l1.sqrt());
        let ab = ab / ab.norm();
        (ab[0], ab[1])
    });
    // The new branch is the root farther from phi1 = (1, 0), i.e. with the smaller |a|.
    let (a, b) = if roots[0].0.abs() <= roots[1].0.abs() {
        roots[0]
    } else {
        roots[1]
    };
    let mut d = &phi1 * a + &phi2 * b;
    d /= d.norm();
    let lambda = d[m - 1];
    let flip = if lambda.abs() > VERTICAL {
        lambda < 0.0
    } else {
        let largest = d.rows(0, m - 1).iamax();
        d[largest] < 0.0
    };
    if flip {
        d.neg_mut();
    }
    Ok(Switch {
        y,
        refined: refined_residual.is_some(),
        residual: refined_residual.unwrap_or_else(|| max_norm(&f).max(sigma)),
        direction: d.iter().copied().collect(),
    })
}

/// Traces the second branch through the branch point estimate `y_bp` of the branch with
/// approximate tangent `known_tangent`, with parameter index `free` as continuation
/// parameter.
///
/// The point is refined and the new branch's tangent `d` computed by `switch_data`; each
/// half of the new branch starts at `y_bp +- h d`, `h = ds / 2`, corrected in the
/// hyperplane orthogonal to `d`, and is traced away from the branch point by the normal
/// equilibria tracer (`continue_branch_through`): along `d` (`Forward`), against `d` (`Backward`),
/// or both joined through the branch point (`Both`), which the branch contains as a point
/// and as its special point `BP`. Forward is the way the parameter increases along the
/// new branch (see `Switch::direction`).
pub fn switch_branch(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    y_bp: &[f64],
    known_tangent: &[f64],
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    settings.check()?;
    if free >= params.len() {
        return Err(ContinuationError::ParameterIndex {
            what: "continuation parameter".into(),
            problem: problem.info().name.clone(),
            index: free,
            count: params.len(),
        });
    }
    let mut eval = Evaluator::new(problem, params, free);
    let switch = switch_data(&mut eval, y_bp, known_tangent, settings.tolerance, true)?;
    let h = 0.5 * settings.ds.abs().clamp(settings.ds_min, settings.ds_max);
    continue_branch_through(
        problem,
        params,
        free,
        &switch.y,
        &switch.direction,
        h,
        (SpecialKind::BP, switch.residual),
        settings,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equilibria::continue_branch;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};
    use crate::settings::Direction;

    fn info(name: &str, variables: &[&str], start: Vec<f64>) -> ProblemInfo {
        ProblemInfo {
            name: name.into(),
            description: String::new(),
            variables: variables.iter().map(|v| v.to_string()).collect(),
            parameters: vec![Parameter::new("lambda", -1.0, "")],
            derived: vec![],
            start,
        }
    }

    /// `x' = lambda x - x^3`: trivial branch `x = 0`, BP at 0, new branch `x^2 = lambda`.
    struct Pitchfork(ProblemInfo);
    impl Problem for Pitchfork {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] - x[0] * x[0] * x[0];
        }
    }

    /// `x' = lambda x - x^2`: trivial branch `x = 0`, BP at 0, new branch `x = lambda`.
    struct Transcritical(ProblemInfo);
    impl Problem for Transcritical {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] - x[0] * x[0];
        }
    }

    const THETA: f64 = 0.5;
    const X0: [f64; 2] = [0.3, -0.2];
    const C: [f64; 2] = [0.7, 0.4];

    /// A transcritical bifurcation in rotated, sheared coordinates, so that neither branch
    /// is aligned with an axis: with `z = (a, b)`, `g(z) = (lambda a - a^2, -b + a^2)` has
    /// the branches `z = 0` and `z = (lambda, lambda^2)` crossing at `lambda = 0`. The
    /// change of variables `x = X0 + lambda C + R z` (rotation `R` by `THETA`) at fixed
    /// `lambda` gives `x' = R z' = f(x, lambda) := R g(R^T (x - X0 - lambda C))`, so the
    /// branches of `f` are `x = X0 + lambda C` and `x = X0 + lambda C + R (lambda, lambda^2)`,
    /// and the eigenvalues of `f_x` are those of `g_z`: `(lambda, -1)` on the first and
    /// `(-lambda, -1)` on the second (`g_z = [[lambda - 2a, 0], [2a, -1]]`).
    struct Rotated(ProblemInfo);
    impl Problem for Rotated {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let (c, s) = (THETA.cos(), THETA.sin());
            let l = p[0];
            let u = x[0] - l * C[0] - X0[0];
            let v = x[1] - l * C[1] - X0[1];
            let a = u * c + v * s;
            let b = v * c - u * s;
            let g1 = l * a - a * a;
            let g2 = a * a - b;
            f[0] = g1 * c - g2 * s;
            f[1] = g1 * s + g2 * c;
        }
    }

    /// The second branch of [`Rotated`] at `lambda`.
    fn rotated_second_branch(l: f64) -> [f64; 2] {
        let (c, s) = (THETA.cos(), THETA.sin());
        let (a, b) = (l, l * l);
        [
            X0[0] + l * C[0] + a * c - b * s,
            X0[1] + l * C[1] + a * s + b * c,
        ]
    }

    fn settings(direction: Direction) -> Settings {
        Settings {
            param_min: -1.0,
            param_max: 1.0,
            direction,
            ..Settings::default()
        }
    }

    /// The primary branch from `lambda = -1`, its located BP and the secant tangent there.
    fn primary<P: DynProblem>(problem: &P) -> (Branch, Vec<f64>, Vec<f64>) {
        let branch = continue_branch(
            problem,
            &[-1.0],
            0,
            &problem.info().start,
            &settings(Direction::Forward),
        )
        .unwrap();
        let bp = branch
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BP)
            .expect("the primary branch has a BP");
        let y: Vec<f64> = bp.x.iter().copied().chain([bp.parameter]).collect();
        let t = secant_tangent(&branch, bp.index).unwrap();
        (branch.clone(), y, t)
    }

    fn bp_count(branch: &Branch) -> usize {
        branch
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::BP && s.parameter.abs() < 1e-8)
            .count()
    }

    #[test]
    fn pitchfork_second_branch_is_the_stable_parabola_both_ways() {
        let problem = Pitchfork(info("pitchfork", &["x"], vec![0.0]));
        let (_, y, t) = primary(&problem);
        let branch =
            switch_branch(&problem, &[-1.0], 0, &y, &t, &settings(Direction::Both)).unwrap();
        // Both halves x = +-sqrt(lambda), each up to the bound lambda = 1.
        let first = &branch.points[0];
        let last = branch.points.last().unwrap();
        assert!((first.x[0] + 1.0).abs() < 1e-9 && (first.parameter - 1.0).abs() < 1e-12);
        assert!((last.x[0] - 1.0).abs() < 1e-9 && (last.parameter - 1.0).abs() < 1e-12);
        for p in &branch.points {
            assert!((p.x[0] * p.x[0] - p.parameter).abs() < 1e-9, "{p:?}");
            // f_x = lambda - 3 x^2 = -2 lambda < 0: stable.
            assert!(p.stable && p.unstable == 0, "{p:?}");
        }
        assert_eq!(bp_count(&branch), 1, "{:?}", branch.special_points);
        assert!(branch
            .termination
            .reason
            .contains("backward: parameter bound"));
    }

    #[test]
    fn transcritical_second_branch_is_the_diagonal_with_exchanged_stability() {
        let problem = Transcritical(info("transcritical", &["x"], vec![0.0]));
        let (_, y, t) = primary(&problem);
        let mut eval = Evaluator::new(&problem, &[-1.0], 0);
        let switch = switch_data(&mut eval, &y, &t, 1e-12, true).unwrap();
        let s = 0.5f64.sqrt();
        assert!((switch.direction[0] - s).abs() < 1e-12 && (switch.direction[1] - s).abs() < 1e-12);
        for direction in [Direction::Forward, Direction::Backward, Direction::Both] {
            let branch = switch_branch(&problem, &[-1.0], 0, &y, &t, &settings(direction)).unwrap();
            for p in &branch.points {
                assert!((p.x[0] - p.parameter).abs() < 1e-9, "{p:?}");
                // f_x = lambda - 2 x = -lambda.
                if p.parameter.abs() > 1e-6 {
                    assert_eq!(p.stable, p.parameter > 0.0, "{p:?}");
                }
            }
            assert_eq!(bp_count(&branch), 1, "{direction:?}");
            let (lo, hi) = (
                branch.points[0].parameter,
                branch.points.last().unwrap().parameter,
            );
            match direction {
                Direction::Forward => assert!(lo.abs() < 1e-14 && hi == 1.0),
                Direction::Backward => assert!(lo.abs() < 1e-14 && hi == -1.0),
                Direction::Both => assert!(lo == -1.0 && hi == 1.0),
            }
        }
    }

    #[test]
    fn rotated_second_branch_matches_the_closed_form() {
        let start = vec![X0[0] - C[0], X0[1] - C[1]];
        let problem = Rotated(info("rotated", &["x1", "x2"], start));
        let (primary, y, t) = primary(&problem);
        for p in &primary.points {
            let dev = (p.x[0] - X0[0] - p.parameter * C[0]).abs()
                + (p.x[1] - X0[1] - p.parameter * C[1]).abs();
            assert!(dev < 1e-9);
        }
        // The located BP is refined onto the exact one, (X0, 0).
        let mut eval = Evaluator::new(&problem, &[-1.0], 0);
        let switch = switch_data(&mut eval, &y, &t, 1e-12, true).unwrap();
        assert!(switch.refined && distance(&switch.y, &[X0[0], X0[1], 0.0]) < 1e-15);
        assert!(distance(&switch.direction, &rotated_direction()) < 1e-14);
        // From the located BP and from one 1e-9 off (a test-function zero's accuracy).
        let off: Vec<f64> = y
            .iter()
            .zip([1e-9, -1e-9, 1e-9])
            .map(|(a, b)| a + b)
            .collect();
        for estimate in [&y, &off] {
            let branch = switch_branch(
                &problem,
                &[-1.0],
                0,
                estimate,
                &t,
                &settings(Direction::Both),
            )
            .unwrap();
            assert!(branch.points.len() > 20);
            for p in &branch.points {
                let x = rotated_second_branch(p.parameter);
                assert!(
                    (p.x[0] - x[0]).abs() < 1e-9 && (p.x[1] - x[1]).abs() < 1e-9,
                    "{p:?}"
                );
                if p.parameter.abs() > 1e-6 {
                    assert_eq!(p.stable, p.parameter > 0.0, "{p:?}");
                }
            }
            assert_eq!(branch.points[0].parameter, -1.0);
            assert_eq!(branch.points.last().unwrap().parameter, 1.0);
            assert_eq!(bp_count(&branch), 1);
            let bp = &branch.special_points[0];
            assert!(
                distance(&bp.x, &X0) < 1e-15 && bp.parameter.abs() < 1e-15,
                "{bp:?}"
            );
        }
    }

    /// The new branch's unit tangent at the BP of [`Rotated`]: `d/dlambda` of
    /// `(X0 + lambda C + R (lambda, lambda^2), lambda)` at 0 is `(C + R e1, 1)`.
    fn rotated_direction() -> Vec<f64> {
        let v = [C[0] + THETA.cos(), C[1] + THETA.sin(), 1.0];
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        v.iter().map(|a| a / norm).collect()
    }

    fn distance(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn refinement_removes_the_location_error_of_the_branch_point() {
        let problem = Rotated(info("rotated", &["x1", "x2"], vec![0.0, 0.0]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let exact = [X0[0], X0[1], 0.0];
        // A BP estimate off by 1e-9 in every component, as from the test-function zero.
        let estimate = [X0[0] + 1e-9, X0[1] - 1e-9, 1e-9];
        let bp = refine_branch_point(&mut eval, &estimate, 1e-13, 20).unwrap();
        assert!(distance(&bp.y, &exact) < 1e-15, "{:?}", bp.y);
        assert!(bp.iterations <= 3 && bp.residual < 1e-15, "{bp:?}");
        // At the BP g_z = diag(0, -1) and g_lambda = 0, so the range of
        // F_y = R [g_z R^T | -g_z R^T C] is spanned by R e2 and psi = +-R e1.
        let (c, s) = (THETA.cos(), THETA.sin());
        assert!(
            (bp.psi[1] * c - bp.psi[0] * s).abs() < 1e-15,
            "{:?}",
            bp.psi
        );

        let known = [C[0], C[1], 1.0];
        let exact_d = rotated_direction();
        let refined = switch_data(&mut eval, &estimate, &known, 1e-13, true).unwrap();
        let raw = switch_data(&mut eval, &estimate, &known, 1e-13, false).unwrap();
        assert!(refined.refined && !raw.refined);
        let e_refined = distance(&refined.direction, &exact_d);
        let e_raw = distance(&raw.direction, &exact_d);
        assert!(e_refined < 1e-14, "refined direction error {e_refined:e}");
        assert!(
            e_raw > 1e-11 && e_raw < 1e-8,
            "unrefined direction error {e_raw:e}"
        );
    }

    /// `x' = lambda^2 x - x^3`: all of `F_y` and `F_yy` vanish at the origin, where three
    /// branches (`x = 0`, `x = +-lambda`) cross: not a simple branch point.
    struct Degenerate(ProblemInfo);
    impl Problem for Degenerate {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * p[0] * x[0] - x[0] * x[0] * x[0];
        }
    }

    #[test]
    fn a_degenerate_branch_point_is_refused() {
        let problem = Degenerate(info("degenerate", &["x"], vec![0.0]));
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let err = switch_data(&mut eval, &[0.0, 0.0], &[0.0, 1.0], 1e-12, true).unwrap_err();
        assert!(
            err.to_string().contains("no two distinct real roots"),
            "{err}"
        );
    }

    #[test]
    fn a_regular_point_is_not_a_branch_point() {
        let problem = Transcritical(info("transcritical", &["x"], vec![0.0]));
        let mut eval = Evaluator::new(&problem, &[-1.0], 0);
        // On the trivial branch at lambda = -0.5, F_y = [-0.5, 0] has rank 1 = n: the null
        // space is one-dimensional and the known tangent (0, 1) fills it.
        let err = switch_data(&mut eval, &[0.0, -0.5], &[0.0, 1.0], 1e-12, true).unwrap_err();
        assert!(err.to_string().contains("full rank"), "{err}");
        let err = switch_data(&mut eval, &[0.0], &[0.0, 1.0], 1e-12, true).unwrap_err();
        assert!(matches!(err, ContinuationError::Dimension { .. }));
    }
}
