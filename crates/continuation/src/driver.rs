//! The continuation driver: Newton onto the branch, then pseudo-arclength steps with
//! step-size control (Newton effort and the angle between successive tangents), stability
//! at every point, detection and location of special points, stop criteria, and the
//! assembly of the [`Branch`] that is written to JSON.

use nalgebra::{Complex, Const, DMatrix, DefaultAllocator, Dyn};

use crate::branch::{
    complex_pairs, Branch, Labeler, NamedValues, Point, SpecialKind, SpecialPoint, Termination,
    BRANCH_SCHEMA,
};
use crate::corrector::{max_norm, solve_equilibrium, Analysis, ExtVector, Kernel};
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::events::{brent, Event};
use crate::fold::refine_fold;
use crate::linalg::{count_unstable, real_null_vectors, smallest_singular_value, AugDim, Storage};
use crate::normal_form::{first_lyapunov_coefficient, fold_coefficient};
use crate::problem::DynProblem;
use crate::settings::{Direction, Settings};
use crate::stepsize::{Rejection, StepSize};

/// Newton iterations allowed when converging onto the branch from the start guess.
const START_ITERATIONS: usize = 50;

/// Traces the branch of equilibria through the start guess `start` (a state vector) at
/// parameters `params`, with parameter index `free` as the continuation parameter.
///
/// Errors only when the run cannot start (bad input, Newton fails from the guess). Once
/// started, the branch computed so far is always returned, with the stop reason in
/// `termination`.
pub fn continue_branch<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    start: &[f64],
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    check_inputs(problem, params, free, start, settings)?;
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
        return Err(ContinuationError::InvalidInput(format!(
            "continuation parameter index {free} is out of range (problem '{}' has {} parameters)",
            info.name,
            params.len()
        )));
    }
    let norm = tangent.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(ContinuationError::InvalidInput(format!(
            "the tangent {tangent:?} has no direction"
        )));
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
pub fn continue_branch_from<P: DynProblem + ?Sized>(
    problem: &P,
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
pub fn continue_branch_through<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    center: &[f64],
    tangent: &[f64],
    offset: f64,
    special: (SpecialKind, f64),
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    if !(offset.is_finite() && offset > 0.0) {
        return Err(ContinuationError::InvalidInput(format!(
            "the offset {offset} from the centre point must be positive"
        )));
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
    let info = problem.info();
    let dimension = |what: &str, expected: usize, found: usize| {
        if expected == found {
            Ok(())
        } else {
            Err(ContinuationError::Dimension {
                what: what.into(),
                expected,
                found,
            })
        }
    };
    dimension("the parameter vector", info.parameters.len(), params.len())?;
    dimension("the start vector", info.dim(), start.len())?;
    if info.dim() == 0 {
        return Err(ContinuationError::InvalidInput(format!(
            "problem '{}' has no state variables",
            info.name
        )));
    }
    if free >= params.len() {
        return Err(ContinuationError::InvalidInput(format!(
            "continuation parameter index {free} is out of range (problem '{}' has {} parameters)",
            info.name,
            params.len()
        )));
    }
    for (p, v) in info.parameters.iter().zip(params) {
        if !v.is_finite() {
            return Err(ContinuationError::InvalidInput(format!(
                "parameter {} = {v} is not finite",
                p.name
            )));
        }
    }
    for (name, v) in info.variables.iter().zip(start) {
        if !v.is_finite() {
            return Err(ContinuationError::InvalidInput(format!(
                "start value {name} = {v} is not finite"
            )));
        }
    }
    settings
        .validate()
        .map_err(ContinuationError::InvalidInput)?;
    let lambda = params[free];
    if lambda < settings.param_min || lambda > settings.param_max {
        return Err(ContinuationError::InvalidInput(format!(
            "start value {} = {lambda} lies outside the bounds [{}, {}]",
            info.parameters[free].name, settings.param_min, settings.param_max
        )));
    }
    problem
        .validate(params)
        .map_err(ContinuationError::InvalidInput)
}

/// Accepted points of one run, stored flat (no allocation per point): `m = n + 1` entries
/// of `y` and `n` eigenvalues per point (`NaN` where they failed).
struct Points {
    m: usize,
    ys: Vec<f64>,
    eigenvalues: Vec<Complex<f64>>,
}

impl Points {
    fn new(m: usize) -> Self {
        Points {
            m,
            ys: Vec::new(),
            eigenvalues: Vec::new(),
        }
    }

    fn push(&mut self, y: &[f64], eigenvalues: &[Complex<f64>]) {
        self.ys.extend_from_slice(y);
        if eigenvalues.len() == self.m - 1 {
            self.eigenvalues.extend_from_slice(eigenvalues);
        } else {
            let nan = Complex::new(f64::NAN, f64::NAN);
            self.eigenvalues
                .extend(std::iter::repeat_n(nan, self.m - 1));
        }
    }

    fn len(&self) -> usize {
        self.ys.len() / self.m
    }

    fn y(&self, i: usize) -> &[f64] {
        &self.ys[i * self.m..(i + 1) * self.m]
    }

    fn eigenvalues(&self, i: usize) -> &[Complex<f64>] {
        let n = self.m - 1;
        let ev = &self.eigenvalues[i * n..(i + 1) * n];
        if ev.iter().any(|z| z.re.is_nan()) {
            &[]
        } else {
            ev
        }
    }

    /// The points in reverse order, without the first one (the shared start).
    fn reversed_without_start(&self) -> Points {
        let mut out = Points::new(self.m);
        for i in (1..self.len()).rev() {
            out.ys.extend_from_slice(self.y(i));
            let n = self.m - 1;
            out.eigenvalues
                .extend_from_slice(&self.eigenvalues[i * n..(i + 1) * n]);
        }
        out
    }

    fn append(&mut self, other: Points) {
        self.ys.extend(other.ys);
        self.eigenvalues.extend(other.eigenvalues);
    }
}

/// A located special point of one run, between points `index` and `index + 1` at
/// fraction `fraction` of that step.
#[derive(Clone)]
struct RawSpecial {
    kind: SpecialKind,
    index: usize,
    fraction: f64,
    y: Vec<f64>,
    eigenvalues: Vec<Complex<f64>>,
    residual: f64,
    normal_form: Vec<(String, f64)>,
    frequency: Option<f64>,
}

/// One run in one direction.
struct Run {
    points: Points,
    specials: Vec<RawSpecial>,
    reason: String,
    closed: bool,
    steps: usize,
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
    let n = problem.info().dim();
    let mut eval = Evaluator::new(problem, params, free);
    let mut kernel = Kernel::<D>::new(n);
    if let Start::Through {
        center,
        tangent,
        offset,
        special,
    } = start
    {
        let runs = through(
            &mut eval,
            &mut kernel,
            center,
            tangent,
            offset,
            special,
            settings,
        )?;
        return Ok(assemble(&mut eval, joined(runs, settings), settings));
    }
    let (y0, forward) = match start {
        Start::Guess(start) => {
            let lambda0 = params[free];
            let x0 = solve_equilibrium(&mut eval, start, lambda0, settings, START_ITERATIONS)
                .map_err(
                    |(iterations, residual)| ContinuationError::StartNotConverged {
                        iterations,
                        residual,
                    },
                )?;
            let y0: Vec<f64> = x0.iter().copied().chain([lambda0]).collect();
            let y0 = kernel.vector(&y0);
            let mut e_lambda = kernel.zeros();
            e_lambda[n] = 1.0;
            let ones = kernel.vector(&vec![1.0 / ((n + 1) as f64).sqrt(); n + 1]);
            let an0 = kernel
                .analyze(&mut eval, &y0, &e_lambda, true)
                .or_else(|| kernel.analyze(&mut eval, &y0, &ones, true))
                .ok_or(ContinuationError::SingularStart)?;
            let forward = oriented(&an0);
            (y0, forward)
        }
        Start::Oriented { y0, tangent } => {
            let guess = kernel.vector(y0);
            let tangent = kernel.vector(tangent);
            let start_settings = Settings {
                max_newton_iterations: settings.max_newton_iterations.max(START_ITERATIONS),
                ..settings.clone()
            };
            let mut y = kernel.zeros();
            if kernel
                .correct(&mut eval, &mut y, &guess, &tangent, 0.0, &start_settings)
                .is_none()
            {
                let mut f = vec![0.0; n];
                eval.residual(y.as_slice(), &mut f);
                return Err(ContinuationError::StartNotConverged {
                    iterations: start_settings.max_newton_iterations,
                    residual: max_norm(&f),
                });
            }
            let forward = kernel
                .analyze(&mut eval, &y, &tangent, true)
                .ok_or(ContinuationError::SingularStart)?;
            (y, forward)
        }
        Start::Through { .. } => unreachable!("handled above"),
    };

    let runs: Vec<Run> = match settings.direction {
        Direction::Forward => vec![trace(&mut eval, &mut kernel, &y0, &forward, settings)],
        Direction::Backward => vec![trace(
            &mut eval,
            &mut kernel,
            &y0,
            &reversed(&forward),
            settings,
        )],
        Direction::Both => {
            let backward = trace(&mut eval, &mut kernel, &y0, &reversed(&forward), settings);
            if backward.closed {
                vec![backward]
            } else {
                let forward = trace(&mut eval, &mut kernel, &y0, &forward, settings);
                vec![backward, forward]
            }
        }
    };
    Ok(assemble(&mut eval, joined(runs, settings), settings))
}

/// One run, or a backward and a forward run joined.
fn joined(runs: Vec<Run>, settings: &Settings) -> Run {
    if runs.len() == 2 {
        let mut it = runs.into_iter();
        let (b, f) = (it.next().unwrap(), it.next().unwrap());
        join(b, f)
    } else {
        let mut run = runs.into_iter().next().unwrap();
        if settings.direction == Direction::Both {
            run.reason = format!("backward: {}", run.reason);
        }
        run
    }
}

/// The runs of a [`Start::Through`]: each half traced from its offset start away from the
/// centre, with the centre prepended (and recorded as the special point on the forward
/// half, or on the only one).
fn through<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    center: &[f64],
    tangent: &[f64],
    offset: f64,
    (kind, residual): (SpecialKind, f64),
    settings: &Settings,
) -> Result<Vec<Run>, ContinuationError>
where
    DefaultAllocator: Storage<D>,
{
    let n = center.len() - 1;
    let c = kernel.vector(center);
    let t = kernel.vector(tangent);
    let start_settings = Settings {
        max_newton_iterations: settings.max_newton_iterations.max(START_ITERATIONS),
        ..settings.clone()
    };
    let mut half = |sign: f64| -> Result<Run, ContinuationError> {
        let ts = &t * sign;
        let mut y = kernel.zeros();
        if kernel
            .correct(eval, &mut y, &c, &ts, offset, &start_settings)
            .is_none()
        {
            let mut f = vec![0.0; n];
            eval.residual(y.as_slice(), &mut f);
            return Err(ContinuationError::StartNotConverged {
                iterations: start_settings.max_newton_iterations,
                residual: max_norm(&f),
            });
        }
        let an = kernel
            .analyze(eval, &y, &ts, true)
            .ok_or(ContinuationError::SingularStart)?;
        Ok(trace(eval, kernel, &y, &an, settings))
    };
    let runs = match settings.direction {
        Direction::Forward => vec![half(1.0)?],
        Direction::Backward => vec![half(-1.0)?],
        Direction::Both => vec![half(-1.0)?, half(1.0)?],
    };
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    eval.jacobian(center, &mut f, &mut jac, n, n);
    let eigenvalues = crate::linalg::eigenvalues(&jac, n).unwrap_or_default();
    let special = RawSpecial {
        kind,
        index: 0,
        fraction: 0.0,
        y: center.to_vec(),
        eigenvalues: eigenvalues.clone(),
        residual,
        normal_form: Vec::new(),
        frequency: None,
    };
    let last = runs.len() - 1;
    Ok(runs
        .into_iter()
        .enumerate()
        .map(|(i, run)| {
            let mut points = Points::new(n + 1);
            points.push(center, &eigenvalues);
            points.append(run.points);
            let mut specials: Vec<RawSpecial> =
                (i == last).then(|| special.clone()).into_iter().collect();
            specials.extend(run.specials.into_iter().map(|mut s| {
                s.index += 1;
                s
            }));
            Run {
                points,
                specials,
                ..run
            }
        })
        .collect())
}

/// The start analysis for the opposite direction.
fn reversed<D: AugDim>(an: &Analysis<D>) -> Analysis<D>
where
    DefaultAllocator: Storage<D>,
{
    let mut an = an.clone();
    an.tangent.neg_mut();
    an.bp_test = -an.bp_test;
    an
}

/// Orients the start analysis forward: the parameter increases along the tangent (a
/// tangent with zero parameter component is kept as it is).
fn oriented<D: AugDim>(an: &Analysis<D>) -> Analysis<D>
where
    DefaultAllocator: Storage<D>,
{
    if an.fold_test() < 0.0 {
        reversed(an)
    } else {
        an.clone()
    }
}

fn trace<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    y0: &ExtVector<D>,
    an0: &Analysis<D>,
    settings: &Settings,
) -> Run
where
    DefaultAllocator: Storage<D>,
{
    let n = y0.len() - 1;
    let mut y = y0.clone();
    let mut an = an0.clone();
    let t_start = an.tangent.clone();
    let mut points = Points::new(n + 1);
    points.push(y.as_slice(), &an.eigenvalues);
    let mut specials = Vec::new();
    let mut step = StepSize::new(settings);
    let mut y_new = kernel.zeros();
    let mut arclength = 0.0;
    let mut steps = 0;
    let (reason, closed) = loop {
        if steps >= settings.max_steps {
            break (
                format!("maximum number of steps reached ({})", settings.max_steps),
                false,
            );
        }
        // One step: retry smaller until Newton converges and the tangent turns little.
        let accepted = loop {
            let ds = step.get();
            let trial = kernel
                .correct(eval, &mut y_new, &y, &an.tangent, ds, settings)
                .and_then(|iterations| {
                    let an_new = kernel.analyze(eval, &y_new, &an.tangent, true)?;
                    Some((iterations, an_new))
                });
            let rejection = match trial {
                Some((iterations, an_new)) => {
                    let angle = an.tangent.dot(&an_new.tangent).clamp(-1.0, 1.0).acos();
                    if step.accepts(angle) {
                        break Ok((iterations, angle, an_new));
                    }
                    Rejection::Turn(angle)
                }
                None => Rejection::Newton,
            };
            if let Err(reason) = step.halve(rejection) {
                break Err(reason);
            }
        };
        let (iterations, angle, mut an_new) = match accepted {
            Ok(v) => v,
            Err(reason) => break (reason, false),
        };
        let ds = step.get();
        steps += 1;
        let mut ds_taken = ds;

        // Parameter bound: end exactly on it and keep only the events before it.
        let lambda_new = y_new[n];
        let bound = if lambda_new > settings.param_max {
            Some(settings.param_max)
        } else if lambda_new < settings.param_min {
            Some(settings.param_min)
        } else {
            None
        };
        if let Some(bound) = bound {
            let f0 = y[n] - bound;
            let f1 = lambda_new - bound;
            if let Some((s, yb, ab)) = locate(
                eval,
                kernel,
                &y,
                &an.tangent,
                ds,
                f0,
                f1,
                settings,
                false,
                |yy, _| Some(yy[n] - bound),
            ) {
                y_new = yb;
                an_new = ab;
                y_new[n] = bound;
                ds_taken = s;
            }
        }

        specials.extend(detect(
            eval,
            kernel,
            &y,
            &an,
            &y_new,
            &an_new,
            ds_taken,
            points.len() - 1,
            settings,
        ));
        arclength += ds_taken;
        let previous = y.clone();
        y.copy_from(&y_new);
        an = an_new;
        points.push(y.as_slice(), &an.eigenvalues);

        if let Some(bound) = bound {
            break (format!("parameter bound reached ({bound})"), false);
        }
        if max_norm(&y.as_slice()[..n]) > settings.state_bound {
            break (
                format!("state bound exceeded (|x| > {})", settings.state_bound),
                false,
            );
        }
        let near_start = steps >= 4
            && arclength > 2.0 * ds_taken
            && an.tangent.dot(&t_start) > 0.9
            && segment_distance(previous.as_slice(), y.as_slice(), y0.as_slice()) < 0.1 * ds_taken;
        if near_start {
            break (
                "closed curve: the branch returned to its start".to_owned(),
                true,
            );
        }

        step.adapt(iterations, angle);
    };
    Run {
        points,
        specials,
        reason,
        closed,
        steps,
    }
}

/// Distance from `p` to the segment `[a, b]` when its projection falls inside the
/// segment, infinity otherwise.
pub(crate) fn segment_distance(a: &[f64], b: &[f64], p: &[f64]) -> f64 {
    let ab: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let ap: Vec<f64> = a.iter().zip(p).map(|(x, y)| y - x).collect();
    let len2: f64 = ab.iter().map(|v| v * v).sum();
    if len2 == 0.0 {
        return f64::INFINITY;
    }
    let s = ab.iter().zip(&ap).map(|(u, v)| u * v).sum::<f64>() / len2;
    if !(0.0..=1.0).contains(&s) {
        return f64::INFINITY;
    }
    ab.iter()
        .zip(&ap)
        .map(|(u, v)| (v - s * u).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Brent's method on a test function along the step from `y` (tangent `t`, length `ds`).
/// Eigenvalues are computed at the trials only if `needs_eigenvalues` (the Hopf test).
/// Returns the arclength, the corrected point and its analysis (with eigenvalues).
#[allow(clippy::too_many_arguments)]
fn locate<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    y: &ExtVector<D>,
    t: &ExtVector<D>,
    ds: f64,
    f0: f64,
    f1: f64,
    settings: &Settings,
    needs_eigenvalues: bool,
    test: impl Fn(&ExtVector<D>, &Analysis<D>) -> Option<f64>,
) -> Option<(f64, ExtVector<D>, Analysis<D>)>
where
    DefaultAllocator: Storage<D>,
{
    let tol = settings.event_tolerance * ds;
    let mut ys = kernel.zeros();
    // A trial that lands exactly on a singular point (a branch point makes the bordered
    // matrix singular there) is nudged by the location tolerance.
    let mut trial = |s: f64, with_eigenvalues: bool| {
        [s, s + tol, s - tol].into_iter().find_map(|s| {
            kernel.correct(eval, &mut ys, y, t, s, settings)?;
            let an = kernel.analyze(eval, &ys, t, with_eigenvalues)?;
            let value = test(&ys, &an)?;
            Some((s, ys.clone(), an, value))
        })
    };
    let s = brent(
        |s| trial(s, needs_eigenvalues).map(|r| r.3),
        0.0,
        ds,
        f0,
        f1,
        tol,
        200,
    )?;
    trial(s, true).map(|(s, ys, an, _)| (s, ys, an))
}

/// Detects sign changes of the enabled test functions over one step and locates them.
#[allow(clippy::too_many_arguments)]
fn detect<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    y: &ExtVector<D>,
    an: &Analysis<D>,
    y_new: &ExtVector<D>,
    an_new: &Analysis<D>,
    ds: f64,
    index: usize,
    settings: &Settings,
) -> Vec<RawSpecial>
where
    DefaultAllocator: Storage<D>,
{
    let mut found = Vec::new();
    let mut candidates: Vec<(Event, f64, f64)> = Vec::new();
    if settings.detect.fold {
        candidates.push((Event::Fold, an.fold_test(), an_new.fold_test()));
    }
    if settings.detect.branch_point {
        candidates.push((Event::BranchPoint, an.bp_test, an_new.bp_test));
    }
    if settings.detect.hopf {
        if let (Some(a), Some(b)) = (an.hopf_test(), an_new.hopf_test()) {
            candidates.push((Event::Hopf, a, b));
        }
    }
    for (event, f0, f1) in candidates {
        if f0 * f1 >= 0.0 || f0.is_nan() || f1.is_nan() {
            continue;
        }
        let test = |_: &ExtVector<D>, a: &Analysis<D>| match event {
            Event::Fold => Some(a.fold_test()),
            Event::BranchPoint => Some(a.bp_test),
            Event::Hopf => a.hopf_test(),
        };
        let located = locate(
            eval,
            kernel,
            y,
            &an.tangent,
            ds,
            f0,
            f1,
            settings,
            event == Event::Hopf,
            test,
        );
        // If location fails, report the end of the step nearer to the root.
        let (s, ys, an_s) = located.unwrap_or_else(|| {
            if f0.abs() <= f1.abs() {
                (0.0, y.clone(), an.clone())
            } else {
                (ds, y_new.clone(), an_new.clone())
            }
        });
        let fraction = if ds > 0.0 { s / ds } else { 0.0 };
        let special = match event {
            Event::Fold => fold_point(eval, kernel, &ys, &an_s, index, fraction, settings),
            Event::BranchPoint => branch_point(eval, &ys, an_s, index, fraction),
            Event::Hopf => hopf_point(eval, kernel, &ys, an_s, index, fraction),
        };
        found.push(special);
    }
    found.sort_by(|a, b| {
        a.fraction
            .partial_cmp(&b.fraction)
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    found
}

fn residual_norm<P: DynProblem + ?Sized>(eval: &mut Evaluator<P>, y: &[f64]) -> f64 {
    let mut f = vec![0.0; eval.dim()];
    eval.residual(y, &mut f);
    max_norm(&f)
}

fn fold_point<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    ys: &ExtVector<D>,
    an: &Analysis<D>,
    index: usize,
    fraction: f64,
    settings: &Settings,
) -> RawSpecial
where
    DefaultAllocator: Storage<D>,
{
    let n = ys.len() - 1;
    let tangent_x: Vec<f64> = an.tangent.as_slice()[..n].to_vec();
    let scale = 1.0 + ys.amax();
    let refined = refine_fold(eval, ys.as_slice(), settings.tolerance, 20).filter(|fp| {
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
            let fx = DMatrix::from_column_slice(n, n, kernel.last_fx());
            let (q, p) = match real_null_vectors(&fx) {
                Some((q, p)) => (q.as_slice().to_vec(), p.as_slice().to_vec()),
                None => (tangent_x.clone(), tangent_x.clone()),
            };
            let pq: f64 = p.iter().zip(&q).map(|(a, b)| a * b).sum();
            let p = p.iter().map(|v| v / pq).collect();
            let residual = residual_norm(eval, ys.as_slice()).max(an.fold_test().abs());
            (ys.as_slice().to_vec(), q, p, residual)
        }
    };
    if q.iter().zip(&tangent_x).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
        q.iter_mut().for_each(|v| *v = -*v);
        p.iter_mut().for_each(|v| *v = -*v);
    }
    let a = fold_coefficient(eval, &y, &q, &p);
    let yv = kernel.vector(&y);
    let eigen = kernel
        .analyze(eval, &yv, &an.tangent, true)
        .map(|a| a.eigenvalues)
        .unwrap_or_else(|| an.eigenvalues.clone());
    RawSpecial {
        kind: SpecialKind::LP,
        index,
        fraction,
        y,
        eigenvalues: eigen,
        residual,
        normal_form: vec![("a".into(), a)],
        frequency: None,
    }
}

fn branch_point<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    ys: &ExtVector<D>,
    an: Analysis<D>,
    index: usize,
    fraction: f64,
) -> RawSpecial
where
    DefaultAllocator: Storage<D>,
{
    let n = ys.len() - 1;
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * (n + 1)];
    eval.jacobian(ys.as_slice(), &mut f, &mut jac, n, n + 1);
    let sigma = smallest_singular_value(&DMatrix::from_column_slice(n, n + 1, &jac).transpose())
        .unwrap_or(f64::NAN);
    RawSpecial {
        kind: SpecialKind::BP,
        index,
        fraction,
        y: ys.as_slice().to_vec(),
        eigenvalues: an.eigenvalues,
        residual: max_norm(&f).max(sigma),
        normal_form: Vec::new(),
        frequency: None,
    }
}

fn hopf_point<P: DynProblem + ?Sized, D: AugDim>(
    eval: &mut Evaluator<P>,
    kernel: &mut Kernel<D>,
    ys: &ExtVector<D>,
    an: Analysis<D>,
    index: usize,
    fraction: f64,
) -> RawSpecial
where
    DefaultAllocator: Storage<D>,
{
    let ev = &an.eigenvalues;
    // The pair whose sum vanishes.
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
    let residual = residual_norm(eval, ys.as_slice()).max(0.5 * (li + lj).norm());
    // A complex pair on the imaginary axis is a Hopf point; a real pair +-mu is a neutral
    // saddle, not a bifurcation, and carries no frequency or normal form.
    let (kind, frequency, normal_form) = if complex_pair {
        let omega = li.im.abs();
        let l1 = first_lyapunov_coefficient(eval, ys.as_slice(), kernel.last_fx(), omega);
        let normal_form = l1.map(|l| vec![("l1".to_owned(), l)]).unwrap_or_default();
        (SpecialKind::H, Some(omega), normal_form)
    } else {
        (SpecialKind::NSE, None, Vec::new())
    };
    RawSpecial {
        kind,
        index,
        fraction,
        y: ys.as_slice().to_vec(),
        eigenvalues: an.eigenvalues,
        residual,
        normal_form,
        frequency,
    }
}

/// Joins a backward and a forward run from the same start into one branch in order of
/// increasing arclength from the backward end.
fn join(backward: Run, forward: Run) -> Run {
    let lb = backward.points.len();
    let mut points = backward.points.reversed_without_start();
    let mut specials: Vec<RawSpecial> = backward
        .specials
        .into_iter()
        .rev()
        .map(|mut s| {
            s.index = lb - 2 - s.index;
            s.fraction = 1.0 - s.fraction;
            s
        })
        .collect();
    points.append(forward.points);
    specials.extend(forward.specials.into_iter().map(|mut s| {
        s.index += lb - 1;
        s
    }));
    Run {
        points,
        specials,
        reason: format!("backward: {}; forward: {}", backward.reason, forward.reason),
        closed: false,
        steps: backward.steps + forward.steps,
    }
}

fn assemble<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    run: Run,
    settings: &Settings,
) -> Branch {
    let info = eval.problem().info().clone();
    let n = info.dim();
    let free = eval.free();
    let mut derived_buf = vec![0.0; info.derived.len()];
    let mut derived = |eval: &mut Evaluator<P>, y: &[f64]| {
        eval.derived(y, &mut derived_buf);
        NamedValues::from_names(&info.derived, &derived_buf)
    };
    let points = (0..run.points.len())
        .map(|index| {
            let (y, ev) = (run.points.y(index), run.points.eigenvalues(index));
            let unstable = count_unstable(ev);
            Point {
                index,
                parameter: y[n],
                x: y[..n].to_vec(),
                derived: derived(eval, y),
                stable: !ev.is_empty() && unstable == 0,
                unstable,
                eigenvalues: complex_pairs(ev),
                parameters: None,
                period: None,
                multipliers: Vec::new(),
                profile: None,
            }
        })
        .collect();
    let mut labels = Labeler::default();
    let special_points = run
        .specials
        .iter()
        .map(|s| SpecialPoint {
            kind: s.kind,
            label: labels.next(s.kind),
            index: s.index,
            parameter: s.y[n],
            x: s.y[..n].to_vec(),
            derived: derived(eval, &s.y),
            residual: s.residual,
            normal_form: NamedValues(s.normal_form.clone()),
            frequency: s.frequency,
            eigenvalues: complex_pairs(&s.eigenvalues),
            parameters: None,
            period: None,
            multipliers: Vec::new(),
            profile: None,
        })
        .collect();
    let params = eval.parameters().to_vec();
    Branch {
        schema: BRANCH_SCHEMA.into(),
        problem: info.name.clone(),
        variables: info.variables.clone(),
        derived: info.derived.clone(),
        parameters: NamedValues(
            info.parameters
                .iter()
                .zip(params)
                .map(|(p, v)| (p.name.clone(), v))
                .collect(),
        ),
        continuation_parameter: info.parameters[free].name.clone(),
        continuation_parameters: None,
        settings: settings.to_json(),
        points,
        special_points,
        termination: Termination {
            reason: run.reason,
            steps: run.steps,
        },
    }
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
