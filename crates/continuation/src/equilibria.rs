//! Branches of equilibria of `x' = f(x, lambda)` in one parameter, as a curve kind of the
//! [tracer](crate::tracer): the start (Newton onto the branch from a guess, from a point
//! and a tangent, or through a singular point), the pseudo-arclength corrector with
//! stability at every point, the test functions of folds, branch points and Hopf points,
//! and what their zeros are (folds refined on the minimally augmented system, with normal
//! forms).

use nalgebra::{Complex, Const, DMatrix, DefaultAllocator, Dyn};

use crate::branch::{complex_pairs, Branch, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::corrector::{
    max_norm, solve_equilibrium, Analysis, EquilibriumFailure, ExtVector, Kernel,
};
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::fold::refine_fold;
use crate::input::{self, RunInputs};
use crate::linalg::{count_unstable, real_null_vectors, smallest_singular_value, AugDim, Storage};
use crate::normal_form::{first_lyapunov_coefficient, fold_coefficient};
use crate::problem::DynProblem;
use crate::settings::{Arclength, Direction, LinearAlgebra, Settings};
use crate::sparse_equilibria::run_sparse;
use crate::termination::{Side, Stop};
use crate::tracer::{
    assemble, join, trace, trace_side, Crossing, CurveSystem, Detail, Header, Limit, Run,
};

/// Newton iterations allowed when converging onto the branch from the start guess.
const START_ITERATIONS: usize = 50;

/// Traces the branch of equilibria through the start guess `start` (a state vector) at
/// parameters `params`, with parameter index `free` as the continuation parameter.
///
/// Errors only when the run cannot start (bad input, Newton fails from the guess). Once
/// started, the branch computed so far is always returned, with the stop reason in
/// `termination`.
pub fn continue_branch(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    start: &[f64],
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    check_inputs(problem, params, free, start, settings)?;
    let n = problem.info().dim();
    if let Some(pattern) = problem.jacobian_pattern() {
        if pattern.dim() != n {
            return Err(ContinuationError::Dimension {
                what: "the declared Jacobian pattern".into(),
                expected: n,
                found: pattern.dim(),
            });
        }
        if settings.linear_algebra.sparse(n, Some(&pattern)) {
            return run_sparse(problem, params, free, start, pattern, settings);
        }
    } else if settings.linear_algebra == LinearAlgebra::Sparse {
        return Err(ContinuationError::NoSparsityPattern {
            problem: problem.info().name.clone(),
        });
    }
    dispatch(problem, params, free, Start::Guess(start), settings)
}

/// Runs with the kernel of the extended dimension `n + 1`: stack matrices up to
/// `n + 1 = 9`, heap above.
fn dispatch<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    start: Start,
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    if settings.arclength != Arclength::Euclidean {
        return Err(ContinuationError::SparseOnly {
            arclength: settings.arclength.name().into(),
        });
    }
    macro_rules! by_dimension {
        ($($m:literal),*) => {
            match problem.info().dim() + 1 {
                $($m => run::<P, Const<$m>>(problem, params, free, start, settings),)*
                _ => run::<P, Dyn>(problem, params, free, start, settings),
            }
        };
    }
    by_dimension!(2, 3, 4, 5, 6, 7, 8, 9)
}

/// Checks a start point `(x, lambda)` and a tangent (`what` names them in errors) and
/// returns the unit tangent and the parameters with `lambda` in place of `params[free]`.
fn point_and_tangent<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    (what, point): (&str, &[f64]),
    tangent: &[f64],
    settings: &Settings,
) -> Result<(Vec<f64>, Vec<f64>), ContinuationError> {
    let info = problem.info();
    let n = info.dim();
    for (what, v) in [(what, point), ("the tangent", tangent)] {
        if v.len() != n + 1 {
            return Err(ContinuationError::Dimension {
                what: what.into(),
                expected: n + 1,
                found: v.len(),
            });
        }
    }
    if free >= params.len() {
        return Err(ContinuationError::ParameterIndex {
            what: "continuation parameter".into(),
            problem: info.name.clone(),
            index: free,
            count: params.len(),
        });
    }
    let norm = tangent.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(ContinuationError::NoDirection {
            what: "the tangent".into(),
            vector: tangent.to_vec(),
        });
    }
    let mut params = params.to_vec();
    params[free] = point[n];
    check_inputs(problem, &params, free, &point[..n], settings)?;
    Ok((tangent.iter().map(|v| v / norm).collect(), params))
}

/// Traces the branch of equilibria through a given point `y0 = (x, lambda)` (`n + 1`
/// entries, `lambda` the value of parameter `free`; `params[free]` is ignored), oriented
/// by `tangent` (`n + 1` entries, any length): `Direction::Forward` follows the branch
/// along `tangent`, `Backward` against it, `Both` both ways joined (the half against
/// `tangent` first), whatever the sign of the parameter's change.
///
/// `y0` need not lie exactly on the branch: Newton first corrects it within the
/// hyperplane through `y0` orthogonal to `tangent` (the pseudo-arclength corrector with
/// step zero). This starts a run where the tangent of the parameter alone cannot tell the
/// way, e.g. on the second branch at a branch point. Errors as [`continue_branch`].
pub fn continue_branch_from(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    y0: &[f64],
    tangent: &[f64],
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    let point = ("the start point (x, lambda)", y0);
    let (tangent, params) = point_and_tangent(problem, params, free, point, tangent, settings)?;
    let start = Start::Oriented {
        y0,
        tangent: &tangent,
    };
    dispatch(problem, &params, free, start, settings)
}

/// Traces the branch that passes through a singular point `center = (x, lambda)` (e.g. a
/// branch point, where no tangent can be computed) with unit tangent `tangent` there.
///
/// The two halves start at `center +- offset tangent`, corrected in the hyperplanes
/// orthogonal to `tangent`, and are traced away from `center`: `Direction::Forward` the
/// half along `tangent`, `Backward` the one against it, `Both` both joined through `center`
/// (the half against `tangent` first). `center` is a point of the branch and is recorded
/// as a special point of kind `kind` with residual `residual` (the caller located it).
#[allow(clippy::too_many_arguments)]
pub fn continue_branch_through(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    center: &[f64],
    tangent: &[f64],
    offset: f64,
    special: (SpecialKind, f64),
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    if !(offset.is_finite() && offset > 0.0) {
        return Err(ContinuationError::InvalidValue {
            name: "the offset from the centre point".into(),
            value: offset,
            requirement: "positive".into(),
        });
    }
    let point = ("the centre point (x, lambda)", center);
    let (tangent, params) = point_and_tangent(problem, params, free, point, tangent, settings)?;
    let start = Start::Through {
        center,
        tangent: &tangent,
        offset,
        special,
    };
    dispatch(problem, &params, free, start, settings)
}

/// How a run starts.
#[derive(Clone, Copy)]
enum Start<'a> {
    /// A state guess at fixed parameter; forward is the way the parameter increases.
    Guess(&'a [f64]),
    /// A point near the branch and a unit tangent; forward is along the tangent.
    Oriented { y0: &'a [f64], tangent: &'a [f64] },
    /// A singular point of the branch, its unit tangent, the offset of the halves' starts
    /// and the special point recorded at the centre; forward is along the tangent.
    Through {
        center: &'a [f64],
        tangent: &'a [f64],
        offset: f64,
        special: (SpecialKind, f64),
    },
}

fn check_inputs<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    start: &[f64],
    settings: &Settings,
) -> Result<(), ContinuationError> {
    let inputs = RunInputs {
        params,
        free: &[free],
        state: Some(("the start vector", start)),
        settings,
        forced: false,
    };
    input::check(problem, &inputs)?;
    let lambda = params[free];
    if lambda < settings.param_min || lambda > settings.param_max {
        return Err(ContinuationError::StartOutsideBounds {
            name: problem.info().parameters[free].name.clone(),
            value: lambda,
            min: settings.param_min,
            max: settings.param_max,
        });
    }
    Ok(())
}

/// Test functions of equilibria, in the order of [`Equilibria::test_value`].
const FOLD: usize = 0;
const BRANCH_POINT: usize = 1;
const HOPF: usize = 2;

/// A corrected point of a branch of equilibria, `y = (x, lambda)`, with its analysis and
/// the values of the enabled test functions.
#[derive(Clone, Debug)]
pub(crate) struct EquilibriumPoint<D: AugDim>
where
    DefaultAllocator: Storage<D>,
{
    y: ExtVector<D>,
    analysis: Analysis<D>,
    tests: [Option<f64>; 3],
}

/// A located special point of a branch of equilibria.
#[derive(Clone, Debug)]
pub(crate) struct EquilibriumSpecial {
    kind: SpecialKind,
    y: Vec<f64>,
    eigenvalues: Vec<Complex<f64>>,
    residual: f64,
    normal_form: Vec<(String, f64)>,
    frequency: Option<f64>,
}

/// Equilibria `f(x, lambda) = 0` as a curve kind of the tracer: the pseudo-arclength
/// corrector on `[f(y); t.(y - y0) - ds] = 0` with the stack kernel of extended dimension
/// `D = n + 1`, stability from the eigenvalues of `f_x`, and the test functions of folds
/// (the tangent's parameter component), branch points (`det [f_y; t^T]`) and Hopf points
/// or neutral saddles (the bialternate product).
pub(crate) struct Equilibria<'a, P: ?Sized, D: AugDim>
where
    DefaultAllocator: Storage<D>,
{
    eval: Evaluator<'a, P>,
    kernel: Kernel<D>,
    settings: Settings,
}

impl<'a, P: DynProblem + ?Sized, D: AugDim> Equilibria<'a, P, D>
where
    DefaultAllocator: Storage<D>,
{
    fn new(problem: &'a P, params: &[f64], free: usize, settings: &Settings) -> Self {
        Equilibria {
            eval: Evaluator::new(problem, params, free),
            kernel: Kernel::<D>::new(problem.info().dim()),
            settings: settings.clone(),
        }
    }

    fn n(&self) -> usize {
        self.eval.dim()
    }

    /// The point `y` with its analysis and the enabled test functions.
    fn point(&self, y: ExtVector<D>, analysis: Analysis<D>) -> EquilibriumPoint<D> {
        let detect = self.settings.detect;
        let tests = [
            detect.fold.then(|| analysis.fold_test()),
            detect.branch_point.then_some(analysis.bp_test),
            if detect.hopf {
                analysis.hopf_test()
            } else {
                None
            },
        ];
        EquilibriumPoint { y, analysis, tests }
    }

    /// The point `y`, analysed with its tangent oriented along `reference`.
    fn analysed(
        &mut self,
        y: ExtVector<D>,
        reference: &ExtVector<D>,
    ) -> Option<EquilibriumPoint<D>> {
        let analysis = self.kernel.analyze(&mut self.eval, &y, reference, true)?;
        Some(self.point(y, analysis))
    }

    /// Newton from `guess` onto the branch within the hyperplane through `guess` normal
    /// to `normal` (the corrector with step zero), with more iterations than a step.
    fn corrected_start(
        &mut self,
        guess: &ExtVector<D>,
        normal: &ExtVector<D>,
        offset: f64,
    ) -> Result<EquilibriumPoint<D>, ContinuationError> {
        let start_settings = Settings {
            max_newton_iterations: self.settings.max_newton_iterations.max(START_ITERATIONS),
            ..self.settings.clone()
        };
        let mut y = self.kernel.zeros();
        if self
            .kernel
            .correct(
                &mut self.eval,
                &mut y,
                guess,
                normal,
                offset,
                &start_settings,
            )
            .is_none()
        {
            return Err(ContinuationError::StartNotConverged {
                iterations: start_settings.max_newton_iterations,
                residual: self.residual(y.as_slice()),
            });
        }
        self.analysed(y, normal)
            .ok_or(ContinuationError::SingularStart)
    }

    /// The start of a run from a state guess at fixed parameter, oriented so that the
    /// parameter increases along its tangent (a tangent with zero parameter component is
    /// kept as it is).
    fn start_from_guess(
        &mut self,
        start: &[f64],
    ) -> Result<EquilibriumPoint<D>, ContinuationError> {
        let n = self.n();
        let lambda0 = self.eval.parameters()[self.eval.free()];
        let x0 = solve_equilibrium(
            &mut self.eval,
            start,
            lambda0,
            &self.settings,
            START_ITERATIONS,
        )
        .map_err(|failure| match failure {
            EquilibriumFailure::NotConverged {
                iterations,
                residual,
            } => ContinuationError::StartNotConverged {
                iterations,
                residual,
            },
            EquilibriumFailure::Singular {
                iteration,
                residual,
            } => ContinuationError::StartSingularJacobian {
                iteration,
                residual,
            },
        })?;
        let y0: Vec<f64> = x0.iter().copied().chain([lambda0]).collect();
        let y0 = self.kernel.vector(&y0);
        let mut e_lambda = self.kernel.zeros();
        e_lambda[n] = 1.0;
        let ones = self
            .kernel
            .vector(&vec![1.0 / ((n + 1) as f64).sqrt(); n + 1]);
        let start = self
            .analysed(y0.clone(), &e_lambda)
            .or_else(|| self.analysed(y0, &ones))
            .ok_or(ContinuationError::SingularStart)?;
        Ok(if start.analysis.fold_test() < 0.0 {
            self.reversed(&start)
        } else {
            start
        })
    }

    /// The runs of a [`Start::Through`]: each half traced from its offset start away from
    /// the centre, with the centre put first (and recorded as the special point on the
    /// forward half, or on the only one), joined when there are two.
    fn through(
        &mut self,
        center: &[f64],
        tangent: &[f64],
        offset: f64,
        (kind, residual): (SpecialKind, f64),
    ) -> Result<Run<EquilibriumPoint<D>, EquilibriumSpecial>, ContinuationError> {
        let c = self.kernel.vector(center);
        let t = self.kernel.vector(tangent);
        let settings = self.settings.clone();
        let sides = match settings.direction {
            Direction::Forward => vec![Side::Forward],
            Direction::Backward => vec![Side::Backward],
            Direction::Both => vec![Side::Backward, Side::Forward],
        };
        let mut halves = Vec::new();
        for side in sides {
            let ts = match side {
                Side::Forward => t.clone(),
                Side::Backward => -&t,
            };
            let start = self.corrected_start(&c, &ts, offset)?;
            halves.push(trace_side(self, start, side, &settings));
        }
        let eigenvalues = {
            let fx = self.jacobian_x(center);
            crate::linalg::eigenvalues(&fx, self.n()).unwrap_or_default()
        };
        let centre = EquilibriumPoint {
            y: c,
            analysis: Analysis {
                tangent: t,
                bp_test: 0.0,
                eigenvalues: eigenvalues.clone(),
            },
            tests: [None; 3],
        };
        let special = EquilibriumSpecial {
            kind,
            y: center.to_vec(),
            eigenvalues,
            residual,
            normal_form: Vec::new(),
            frequency: None,
        };
        let last = halves.len() - 1;
        for (i, half) in halves.iter_mut().enumerate() {
            half.prepend(centre.clone(), (i == last).then(|| special.clone()));
        }
        let forward = halves.pop().expect("at least one half");
        Ok(match halves.pop() {
            Some(backward) => join(backward, forward),
            None => forward,
        })
    }

    fn residual(&mut self, y: &[f64]) -> f64 {
        let mut f = vec![0.0; self.n()];
        self.eval.residual(y, &mut f);
        max_norm(&f)
    }

    /// `f_x` at `y`, column-major `n x n`.
    fn jacobian_x(&mut self, y: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut f = vec![0.0; n];
        let mut jac = vec![0.0; n * n];
        self.eval.jacobian(y, &mut f, &mut jac, n, n);
        jac
    }

    fn derived(&mut self, y: &[f64]) -> NamedValues {
        let info = self.eval.problem().info();
        let mut values = vec![0.0; info.derived.len()];
        self.eval.derived(y, &mut values);
        NamedValues::from_names(&info.derived, &values)
    }

    /// The fold at `point`: refined by Newton on the minimally augmented system, with
    /// its normal-form coefficient `a` (null vectors oriented along the direction of travel).
    fn fold_point(&mut self, point: &EquilibriumPoint<D>) -> EquilibriumSpecial {
        let ys = &point.y;
        let n = self.n();
        let tangent_x: Vec<f64> = point.analysis.tangent.as_slice()[..n].to_vec();
        let scale = 1.0 + ys.amax();
        let refined = refine_fold(&mut self.eval, ys.as_slice(), self.settings.tolerance, 20)
            .filter(|fp| {
                let moved =
                    fp.y.iter()
                        .zip(ys.iter())
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                moved <= 1e-6 * scale
            });
        let (y, mut q, mut p, residual) = match refined {
            Some(fp) => (fp.y, fp.q, fp.p, fp.residual),
            None => {
                // Keep the Brent location; null vectors from the SVD of f_x there.
                let fx = DMatrix::from_column_slice(n, n, &self.jacobian_x(ys.as_slice()));
                let (q, p) = match real_null_vectors(&fx) {
                    Some((q, p)) => (q.as_slice().to_vec(), p.as_slice().to_vec()),
                    None => (tangent_x.clone(), tangent_x.clone()),
                };
                let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
                let p = p.iter().map(|v| v / pq).collect();
                let residual = self
                    .residual(ys.as_slice())
                    .max(point.analysis.fold_test().abs());
                (ys.as_slice().to_vec(), q, p, residual)
            }
        };
        if q.iter().zip(&tangent_x).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            q.iter_mut().for_each(|v| *v = -*v);
            p.iter_mut().for_each(|v| *v = -*v);
        }
        let a = fold_coefficient(&mut self.eval, &y, &q, &p);
        let yv = self.kernel.vector(&y);
        let eigenvalues = self
            .kernel
            .analyze(&mut self.eval, &yv, &point.analysis.tangent, true)
            .map(|a| a.eigenvalues)
            .unwrap_or_else(|| point.analysis.eigenvalues.clone());
        EquilibriumSpecial {
            kind: SpecialKind::LP,
            y,
            eigenvalues,
            residual,
            normal_form: vec![("a".into(), a)],
            frequency: None,
        }
    }

    /// The branch point at `point`, with the smallest singular value of `f_y` in its
    /// residual.
    fn branch_point(&mut self, point: EquilibriumPoint<D>) -> EquilibriumSpecial {
        let n = self.n();
        let mut f = vec![0.0; n];
        let mut jac = vec![0.0; n * (n + 1)];
        self.eval
            .jacobian(point.y.as_slice(), &mut f, &mut jac, n, n + 1);
        let sigma =
            smallest_singular_value(&DMatrix::from_column_slice(n, n + 1, &jac).transpose())
                .unwrap_or(f64::NAN);
        EquilibriumSpecial {
            kind: SpecialKind::BP,
            y: point.y.as_slice().to_vec(),
            eigenvalues: point.analysis.eigenvalues,
            residual: max_norm(&f).max(sigma),
            normal_form: Vec::new(),
            frequency: None,
        }
    }

    /// The zero of the bialternate product at `point`: a Hopf point with `l1` when the
    /// pair whose sum vanishes is complex, a neutral saddle (no bifurcation, no frequency
    /// or normal form) when it is real.
    fn hopf_point(&mut self, point: EquilibriumPoint<D>) -> EquilibriumSpecial {
        let ev = &point.analysis.eigenvalues;
        let mut best = (0, 1, f64::INFINITY);
        for i in 0..ev.len() {
            for j in i + 1..ev.len() {
                let s = (ev[i] + ev[j]).norm();
                if s < best.2 {
                    best = (i, j, s);
                }
            }
        }
        let (li, lj) = (ev[best.0], ev[best.1]);
        let scale = 1.0 + li.norm();
        let complex_pair = li.im.abs() > 1e-8 * scale && (li - lj.conj()).norm() < 1e-6 * scale;
        let y = point.y.as_slice();
        let residual = self.residual(y).max(0.5 * (li + lj).norm());
        let (kind, frequency, normal_form) = if complex_pair {
            let omega = li.im.abs();
            let fx = self.jacobian_x(y);
            let l1 = first_lyapunov_coefficient(&mut self.eval, y, &fx, omega);
            let normal_form = l1.map(|l| vec![("l1".to_owned(), l)]).unwrap_or_default();
            (SpecialKind::H, Some(omega), normal_form)
        } else {
            (SpecialKind::NSE, None, Vec::new())
        };
        EquilibriumSpecial {
            kind,
            y: y.to_vec(),
            eigenvalues: point.analysis.eigenvalues,
            residual,
            normal_form,
            frequency,
        }
    }
}

impl<P: DynProblem + ?Sized, D: AugDim> CurveSystem for Equilibria<'_, P, D>
where
    DefaultAllocator: Storage<D>,
{
    type Point = EquilibriumPoint<D>;
    type Special = EquilibriumSpecial;

    fn unknowns<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        point.y.as_slice()
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Self::Point) -> &'p mut [f64] {
        point.y.as_mut_slice()
    }

    fn state<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        &point.y.as_slice()[..self.n()]
    }

    fn step(
        &mut self,
        from: &Self::Point,
        ds: f64,
        detail: Detail,
    ) -> Option<(Self::Point, usize)> {
        let mut y = self.kernel.zeros();
        let tangent = &from.analysis.tangent;
        let iterations =
            self.kernel
                .correct(&mut self.eval, &mut y, &from.y, tangent, ds, &self.settings)?;
        let eigenvalues = matches!(detail, Detail::Full | Detail::Test(HOPF));
        let analysis = self
            .kernel
            .analyze(&mut self.eval, &y, tangent, eigenvalues)?;
        Some((self.point(y, analysis), iterations))
    }

    fn tangent_cosine(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        a.analysis.tangent.dot(&b.analysis.tangent)
    }

    fn reversed(&self, point: &Self::Point) -> Self::Point {
        let mut analysis = point.analysis.clone();
        analysis.tangent.neg_mut();
        analysis.bp_test = -analysis.bp_test;
        self.point(point.y.clone(), analysis)
    }

    fn limits(&self) -> Vec<Limit> {
        vec![Limit {
            component: self.n(),
            min: self.settings.param_min,
            max: self.settings.param_max,
            stop: |bound| Stop::ParameterBound {
                bound,
                first_of_two: false,
            },
        }]
    }

    fn test_count(&self) -> usize {
        3
    }

    fn test_value(&self, test: usize, point: &Self::Point) -> Option<f64> {
        point.tests[test]
    }

    fn test_trusted(&self, test: usize, point: &Self::Point) -> bool {
        test != HOPF || point.analysis.hopf_test_trusted()
    }

    fn special(&mut self, crossing: Crossing<Self::Point>) -> Option<Self::Special> {
        // A zero that Brent's method could not pin down is reported at the end of the
        // step nearer to it.
        Some(match crossing.test {
            FOLD => self.fold_point(&crossing.point),
            BRANCH_POINT => self.branch_point(crossing.point),
            _ => self.hopf_point(crossing.point),
        })
    }

    fn special_detail(&self, test: usize) -> Detail {
        // A fold is refined and analysed anew; a Hopf test's trials carry the eigenvalues
        // already; a branch point records the trial's eigenvalues.
        match test {
            FOLD | HOPF => Detail::Test(test),
            _ => Detail::Full,
        }
    }

    fn special_kind(&self, special: &Self::Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, point: Self::Point, residual: f64) -> Self::Special {
        EquilibriumSpecial {
            kind: SpecialKind::UZ,
            y: point.y.as_slice().to_vec(),
            eigenvalues: point.analysis.eigenvalues,
            residual,
            normal_form: Vec::new(),
            frequency: None,
        }
    }

    fn parameter_component(&self, _i: usize) -> usize {
        self.n()
    }

    fn event_names(&self) -> Vec<String> {
        self.eval.problem().events().to_vec()
    }

    fn event_values(&self, point: &Self::Point) -> Option<Vec<f64>> {
        Some(self.eval.event_values(point.y.as_slice()))
    }

    fn header(&self) -> Header {
        let info = self.eval.problem().info();
        Header::new(
            info,
            self.eval.parameters(),
            &[self.eval.free()],
            info.derived.clone(),
            self.settings.to_json(),
        )
    }

    fn record(&mut self, point: &Self::Point, index: usize, _last: bool) -> Point {
        let n = self.n();
        let y = point.y.as_slice();
        let ev = &point.analysis.eigenvalues;
        let unstable = count_unstable(ev);
        Point {
            index,
            parameter: y[n],
            x: y[..n].to_vec(),
            derived: self.derived(y),
            stable: !ev.is_empty() && unstable == 0,
            unstable,
            eigenvalues: complex_pairs(ev),
            ..Point::default()
        }
    }

    fn record_special(
        &mut self,
        special: &Self::Special,
        index: usize,
        label: String,
    ) -> SpecialPoint {
        let n = self.n();
        let at = (special.y[n], special.y[..n].to_vec());
        SpecialPoint {
            derived: self.derived(&special.y),
            normal_form: NamedValues(special.normal_form.clone()),
            frequency: special.frequency,
            eigenvalues: complex_pairs(&special.eigenvalues),
            ..SpecialPoint::new(special.kind, label, index, at, special.residual)
        }
    }
}

fn run<P: DynProblem + ?Sized, D: AugDim>(
    problem: &P,
    params: &[f64],
    free: usize,
    start: Start,
    settings: &Settings,
) -> Result<Branch, ContinuationError>
where
    DefaultAllocator: Storage<D>,
{
    let mut sys = Equilibria::<P, D>::new(problem, params, free, settings);
    let run = match start {
        Start::Guess(x) => {
            let start = sys.start_from_guess(x)?;
            trace(&mut sys, start, settings)
        }
        Start::Oriented { y0, tangent } => {
            let guess = sys.kernel.vector(y0);
            let tangent = sys.kernel.vector(tangent);
            let start = sys.corrected_start(&guess, &tangent, 0.0)?;
            trace(&mut sys, start, settings)
        }
        Start::Through {
            center,
            tangent,
            offset,
            special,
        } => sys.through(center, tangent, offset, special)?,
    };
    Ok(assemble(&mut sys, run))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// `x' = lambda x - x^2`: branches `x = 0` and `x = lambda`, crossing at a BP at 0.
    struct Transcritical(ProblemInfo);
    impl Problem for Transcritical {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = p[0] * x[0] - x[0] * x[0];
        }
    }

    #[test]
    fn a_run_from_a_point_follows_the_given_tangent() {
        let problem = Transcritical(ProblemInfo {
            name: "transcritical".into(),
            description: String::new(),
            variables: vec!["x".into()],
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![0.0],
        });
        let settings = |direction| Settings {
            param_min: -1.0,
            param_max: 1.0,
            direction,
            ..Settings::default()
        };
        // Off the branch x = lambda; the correction stays on x + lambda = 1.001, so the
        // first point is x = lambda = 0.5005. Along (-1, -1) the parameter decreases.
        let y0 = [0.501, 0.5];
        let t = [-1.0, -1.0];
        let forward =
            continue_branch_from(&problem, &[7.0], 0, &y0, &t, &settings(Direction::Forward))
                .unwrap();
        assert!((forward.points[0].x[0] - 0.5005).abs() < 1e-12);
        assert!((forward.points[0].parameter - 0.5005).abs() < 1e-12);
        assert!(forward
            .points
            .windows(2)
            .all(|w| w[1].parameter < w[0].parameter));
        assert!(forward
            .points
            .iter()
            .all(|p| (p.x[0] - p.parameter).abs() < 1e-9));
        assert_eq!(forward.points.last().unwrap().parameter, -1.0);
        let bp: Vec<_> = forward
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::BP)
            .collect();
        assert!(bp.len() == 1 && bp[0].parameter.abs() < 1e-8, "{bp:?}");
        // The branch file records the given start's parameter value, not params[free].
        assert_eq!(forward.parameters.get("lambda"), Some(y0[1]));

        let backward =
            continue_branch_from(&problem, &[0.0], 0, &y0, &t, &settings(Direction::Backward))
                .unwrap();
        assert_eq!(backward.points.last().unwrap().parameter, 1.0);
        let both =
            continue_branch_from(&problem, &[0.0], 0, &y0, &t, &settings(Direction::Both)).unwrap();
        assert_eq!(both.points[0].parameter, 1.0);
        assert_eq!(both.points.last().unwrap().parameter, -1.0);
        let err = continue_branch_from(
            &problem,
            &[0.0],
            0,
            &y0,
            &[0.0, 0.0],
            &settings(Direction::Both),
        )
        .unwrap_err();
        assert!(err.to_string().contains("no direction"));
    }
}
