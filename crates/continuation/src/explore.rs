//! Exploration of a parameter range: every branch of equilibria that the seeds reach,
//! isolas (closed curves detached from the other branches) included.
//!
//! At `samples` parameter values (midpoints of equal cells of the range) deflated Newton
//! (`crate::deflation`) runs from `guesses` reproducible pseudo-random points of a box,
//! so that each root of a sample is found once; from the same guesses Newton with the
//! parameter free (`free_parameter_newton`) lands on curves wherever they pass, also on
//! curves narrower in the parameter than the sample spacing. The roots are then taken
//! sample by sample in increasing parameter order (fixed-parameter roots first): a root
//! that lies on a curve already traced is skipped, the others are continued both ways
//! ([`continue_branch`] with [`Direction::Both`]); a closed curve stops when it returns to
//! its start. A root lies on a curve when its distance in `(x, parameter)` to one of the
//! curve's segments is at most `merge_tolerance` times that segment's length (plus a
//! rounding allowance): between two accepted points the branch turns by at most
//! `max_angle` (0.15 rad), so a point of the branch is within about `0.02` segment
//! lengths of the chord, and the default `0.1` leaves a margin of five.
//!
//! The seed solves of all samples run in parallel, and the continuations run in parallel
//! rounds of `batch` roots; results are merged in sample and root order, so the outcome
//! does not depend on the number of threads.

use nalgebra::{DMatrix, DVector, Dyn};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::branch::Branch;
use crate::corrector::max_norm;
use crate::deflation::{find_roots, RootSearch};
use crate::equilibria::continue_branch;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::interrupt;
use crate::linalg::AugDim;
use crate::problem::{DynProblem, ProblemInfo};
use crate::settings::{Direction, Settings};

/// Options of [`explore`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExploreOptions {
    /// Number of parameter values at which roots are sought (default 20).
    pub samples: usize,
    /// Starting guesses per parameter value (default 40); the first is the centre of the
    /// box, the others uniform pseudo-random points of it.
    pub guesses: usize,
    /// Box of the guesses, `(low, high)` per state variable. Roots outside the box
    /// enlarged by its own size on every side (three times the box, same centre) are not
    /// continued.
    pub bounds: Vec<(f64, f64)>,
    /// Seed of the pseudo-random guesses (default 1); the same seed gives the same run.
    pub seed: u64,
    /// Deflated Newton options.
    pub search: RootSearch,
    /// Continuation settings; `param_min` and `param_max` are the range explored (both
    /// finite); the direction is always both ways, whatever `direction` says.
    pub settings: Settings,
    /// A root is on a traced curve when it is within this many segment lengths of one of
    /// the curve's segments (default 0.1).
    pub merge_tolerance: f64,
    /// Also run Newton with the parameter free from every guess (default true), which
    /// reaches curves narrower in the parameter than the sample spacing.
    pub free_parameter: bool,
    /// Continuations started together (default 2); the curves found do not depend on it.
    pub batch: usize,
    /// Worker threads; `None` runs in the current rayon pool (the global one, a thread
    /// per core, unless called inside `ThreadPool::install`).
    pub threads: Option<usize>,
}

impl ExploreOptions {
    /// Default options with the guess box `bounds` and the range `[min, max]`.
    pub fn new(bounds: Vec<(f64, f64)>, min: f64, max: f64) -> Self {
        ExploreOptions {
            samples: 20,
            guesses: 40,
            bounds,
            seed: 1,
            search: RootSearch::default(),
            settings: Settings {
                param_min: min,
                param_max: max,
                direction: Direction::Both,
                ..Settings::default()
            },
            merge_tolerance: 0.1,
            free_parameter: true,
            batch: 2,
            threads: None,
        }
    }
}

/// Kind of a traced curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveKind {
    /// A branch with two ends (parameter bounds, or another stop reason).
    Open,
    /// A closed curve: the continuation returned to its start (an isola when it is not
    /// connected to another branch).
    Closed,
}

/// The kind of a branch from its termination: closed when one of its runs returned to
/// its start.
pub fn curve_kind(branch: &Branch) -> CurveKind {
    if branch.termination.is_closed() {
        CurveKind::Closed
    } else {
        CurveKind::Open
    }
}

/// One distinct curve.
#[derive(Clone, Debug)]
pub struct ExploredCurve {
    /// The traced branch.
    pub branch: Branch,
    /// Open or closed.
    pub kind: CurveKind,
    /// The root it was continued from, `(x, parameter)`.
    pub seed: Vec<f64>,
}

/// Counts of an exploration.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ExploreStats {
    /// Parameter values sampled.
    pub samples: usize,
    /// Deflated Newton attempts (guesses, plus repeats after a success).
    pub attempts: usize,
    /// Distinct roots found, over all samples.
    pub roots: usize,
    /// Distinct roots of free-parameter Newton inside the range, over all samples.
    pub free_roots: usize,
    /// Roots outside the enlarged box, not continued.
    pub outside_box: usize,
    /// Roots on a curve already traced, not continued.
    pub on_known_curve: usize,
    /// Continuations dropped because their root was on a curve traced in the same round
    /// (wasted work of the parallel rounds).
    pub duplicates: usize,
    /// Roots from which the continuation could not start.
    pub start_failures: usize,
    /// Whether an interrupt ([`crate::interrupt`]) ended the search early; the curves
    /// found until then are kept.
    pub interrupted: bool,
}

/// Result of [`explore`].
#[derive(Clone, Debug)]
pub struct Exploration {
    /// The distinct curves, in the order they were found (by the parameter value of
    /// their seed, then root order).
    pub curves: Vec<ExploredCurve>,
    /// Counts.
    pub stats: ExploreStats,
}

/// Parameter values at the midpoints of `samples` equal cells of `[min, max]` (never on a
/// bound, where continuation would stop at once).
pub fn sample_values(min: f64, max: f64, samples: usize) -> Vec<f64> {
    let h = (max - min) / samples as f64;
    (0..samples).map(|k| min + (k as f64 + 0.5) * h).collect()
}

/// SplitMix64 (Steele, Lea, Flood 2014): a small, fast, reproducible generator; enough
/// for spreading guesses over a box.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` from the top 53 bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The `count` guesses of sample `k`: the box centre, then uniform points of the box from
/// a generator seeded by `(seed, k)`, so every sample has its own reproducible guesses.
pub fn guesses(bounds: &[(f64, f64)], count: usize, seed: u64, k: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64(seed ^ (k as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03));
    let centre: Vec<f64> = bounds.iter().map(|(lo, hi)| 0.5 * (lo + hi)).collect();
    let mut out = vec![centre];
    while out.len() < count {
        out.push(
            bounds
                .iter()
                .map(|(lo, hi)| lo + (hi - lo) * rng.next_f64())
                .collect(),
        );
    }
    out.truncate(count);
    out
}

/// Whether `y = (x, parameter)` lies on the polyline of `branch`: within `tolerance`
/// segment lengths of a segment, or within `1e-9 (1 + |y|)` of a point.
pub fn on_curve(branch: &Branch, y: &[f64], tolerance: f64) -> bool {
    let n = y.len() - 1;
    let point = |k: usize| -> Vec<f64> {
        let p = &branch.points[k];
        p.x.iter().copied().chain([p.parameter]).collect()
    };
    let rounding = 1e-9 * (1.0 + max_norm(y));
    match branch.points.len() {
        0 => return false,
        1 => {
            let a = point(0);
            return (0..=n).map(|i| (y[i] - a[i]).powi(2)).sum::<f64>().sqrt() <= rounding;
        }
        _ => {}
    }
    let mut a = point(0);
    for k in 1..branch.points.len() {
        let b = point(k);
        let (mut ab2, mut ay_ab) = (0.0, 0.0);
        for i in 0..=n {
            let d = b[i] - a[i];
            ab2 += d * d;
            ay_ab += (y[i] - a[i]) * d;
        }
        let t = if ab2 > 0.0 {
            (ay_ab / ab2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d2: f64 = (0..=n)
            .map(|i| (y[i] - a[i] - t * (b[i] - a[i])).powi(2))
            .sum();
        if d2.sqrt() <= tolerance * ab2.sqrt() + rounding {
            return true;
        }
        a = b;
    }
    false
}

fn check(info: &ProblemInfo, options: &ExploreOptions) -> Result<(), ContinuationError> {
    let s = &options.settings;
    let finite = |name: String, value: f64| {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ContinuationError::NonFinite { name, value })
        }
    };
    let range = |what: String, min: f64, max: f64| {
        finite(format!("the lower end of the {what}"), min)?;
        finite(format!("the upper end of the {what}"), max)?;
        if min < max {
            Ok(())
        } else {
            Err(ContinuationError::EmptyRange { what, min, max })
        }
    };
    let at_least_one = |name: &str, value: usize| {
        if value >= 1 {
            Ok(())
        } else {
            Err(ContinuationError::InvalidSetting {
                name: name.into(),
                value: value as f64,
                requirement: "at least 1".into(),
            })
        }
    };
    range("explored range".into(), s.param_min, s.param_max)?;
    at_least_one("samples", options.samples)?;
    at_least_one("guesses", options.guesses)?;
    if options.bounds.len() != info.dim() {
        return Err(ContinuationError::Dimension {
            what: "the guess box".into(),
            expected: info.dim(),
            found: options.bounds.len(),
        });
    }
    for (name, &(lo, hi)) in info.variables.iter().zip(&options.bounds) {
        range(format!("guess box of {name}"), lo, hi)?;
    }
    if options.merge_tolerance.is_nan() || options.merge_tolerance <= 0.0 {
        return Err(ContinuationError::InvalidSetting {
            name: "merge_tolerance".into(),
            value: options.merge_tolerance,
            requirement: "positive".into(),
        });
    }
    if let Some(threads) = options.threads {
        at_least_one("threads", threads)?;
    }
    at_least_one("batch", options.batch)?;
    s.check()
}

/// Finds the distinct curves of equilibria of `problem` in the parameter `free` over
/// `[options.settings.param_min, options.settings.param_max]`, the other parameters at
/// `params`. Errors only for unusable input; a root whose continuation cannot start is
/// counted in the statistics.
pub fn explore(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    options: &ExploreOptions,
) -> Result<Exploration, ContinuationError> {
    let info = problem.info();
    check(info, options)?;
    if params.len() != info.parameters.len() {
        return Err(ContinuationError::Dimension {
            what: "the parameter vector".into(),
            expected: info.parameters.len(),
            found: params.len(),
        });
    }
    if free >= params.len() {
        return Err(ContinuationError::ParameterIndex {
            what: "continuation parameter".into(),
            problem: info.name.clone(),
            index: free,
            count: params.len(),
        });
    }
    problem
        .validate(params)
        .map_err(|message| ContinuationError::ParametersRejected {
            problem: info.name.clone(),
            message,
        })?;
    crate::input::require_autonomous(problem, params)?;
    match options.threads {
        None => Ok(explore_in_pool(problem, params, free, options)),
        Some(threads) => rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| ContinuationError::ThreadPool {
                message: e.to_string(),
            })
            .map(|pool| pool.install(|| explore_in_pool(problem, params, free, options))),
    }
}

/// Newton on `f(x, lambda) = 0` with `lambda` free, from `y = (x, lambda)`:
/// minimal-norm steps `dy = -J^T (J J^T)^-1 f` with `J = [f_x f_lambda]`. From a guess
/// near a curve it lands on the curve wherever it passes, also between two samples, so a
/// curve narrower in the parameter than the sample spacing is still reached. Converged
/// like `crate::deflation::deflated_newton`; `None` otherwise.
pub(crate) fn free_parameter_newton<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    y: &[f64],
    settings: &Settings,
    max_iterations: usize,
    divergence: f64,
) -> Option<Vec<f64>> {
    let n = eval.dim();
    let m = n + 1;
    let mut y = y.to_vec();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * m];
    for _ in 0..max_iterations {
        eval.jacobian(&y, &mut f, &mut jac, n, m);
        let j = DMatrix::from_column_slice(n, m, &jac);
        let mut w = DVector::from_iterator(n, f.iter().map(|v| -v));
        Dyn::solve_in_place(&j * j.transpose(), &mut w)?;
        let dy = j.transpose() * w;
        if dy.iter().any(|v| !v.is_finite()) {
            return None;
        }
        for (yi, d) in y.iter_mut().zip(dy.iter()) {
            *yi += d;
        }
        if y.iter().any(|v| v.abs() > divergence) {
            return None;
        }
        if dy.amax() <= settings.tolerance * (1.0 + max_norm(&y)) {
            eval.residual(&y, &mut f);
            return (max_norm(&f) <= settings.residual_tolerance).then_some(y);
        }
    }
    None
}

/// The roots of one sample: deflated Newton at the sample's parameter value, then (when
/// asked) Newton with the parameter free from the same guesses.
struct SampleRoots {
    /// Distinct roots `(x, parameter)` at the sample value.
    fixed: Vec<Vec<f64>>,
    /// Distinct roots `(x, parameter)` of free-parameter Newton inside the range.
    free: Vec<Vec<f64>>,
    /// Deflated Newton attempts.
    attempts: usize,
}

fn sample_roots<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    k: usize,
    lambda: f64,
    options: &ExploreOptions,
) -> SampleRoots {
    let s = &options.settings;
    let g = guesses(&options.bounds, options.guesses, options.seed, k);
    let (roots, attempts) = find_roots(eval, lambda, &g, &options.search, s);
    let fixed = roots
        .into_iter()
        .map(|x| x.into_iter().chain([lambda]).collect())
        .collect();
    let mut free: Vec<Vec<f64>> = Vec::new();
    if options.free_parameter {
        for x in &g {
            let y0: Vec<f64> = x.iter().copied().chain([lambda]).collect();
            let Some(y) = free_parameter_newton(
                eval,
                &y0,
                s,
                options.search.max_iterations,
                options.search.divergence,
            ) else {
                continue;
            };
            let l = y[y.len() - 1];
            if !(l > s.param_min && l < s.param_max) {
                continue;
            }
            let scale = 1.0 + max_norm(&y);
            let tol = 1e3 * s.tolerance * scale;
            if !free
                .iter()
                .any(|r| r.iter().zip(&y).all(|(a, b)| (a - b).abs() <= tol))
            {
                free.push(y);
            }
        }
    }
    SampleRoots {
        fixed,
        free,
        attempts,
    }
}

fn explore_in_pool(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    options: &ExploreOptions,
) -> Exploration {
    let s = &options.settings;
    let lambdas = sample_values(s.param_min, s.param_max, options.samples);
    let mut stats = ExploreStats {
        samples: lambdas.len(),
        ..ExploreStats::default()
    };
    // Seeds: every sample in parallel, collected in sample order.
    let seeds: Vec<SampleRoots> = lambdas
        .par_iter()
        .enumerate()
        .map_init(
            || Evaluator::new(problem, params, free),
            |eval, (k, &lambda)| sample_roots(eval, k, lambda, options),
        )
        .collect();
    let inside = |y: &[f64]| {
        y.iter().zip(&options.bounds).all(|(v, (lo, hi))| {
            let w = hi - lo;
            *v >= lo - w && *v <= hi + w
        })
    };
    let settings = Settings {
        direction: Direction::Both,
        ..s.clone()
    };
    let batch = options.batch;
    let mut curves: Vec<ExploredCurve> = Vec::new();
    for sample in seeds {
        if interrupt::requested() {
            stats.interrupted = true;
            break;
        }
        stats.attempts += sample.attempts;
        stats.roots += sample.fixed.len();
        stats.free_roots += sample.free.len();
        let mut pending: Vec<Vec<f64>> = Vec::new();
        for y in sample.fixed.into_iter().chain(sample.free) {
            if inside(&y) {
                pending.push(y);
            } else {
                stats.outside_box += 1;
            }
        }
        // Rounds of `batch` continuations in parallel, merged in root order. A root is
        // accepted exactly when it is not on a curve accepted before it, so the curves do
        // not depend on `batch` (nor on the thread count); only the work does.
        let mut next = 0;
        while next < pending.len() && !interrupt::requested() {
            let mut round: Vec<&Vec<f64>> = Vec::new();
            while next < pending.len() && round.len() < batch {
                let y = &pending[next];
                next += 1;
                if curves
                    .iter()
                    .any(|c| on_curve(&c.branch, y, options.merge_tolerance))
                {
                    stats.on_known_curve += 1;
                } else {
                    round.push(y);
                }
            }
            let traced: Vec<Result<Branch, ContinuationError>> = round
                .par_iter()
                .map(|y| {
                    let n = y.len() - 1;
                    let mut p = params.to_vec();
                    p[free] = y[n];
                    continue_branch(problem, &p, free, &y[..n], &settings)
                })
                .collect();
            for (y, result) in round.into_iter().zip(traced) {
                let Ok(branch) = result else {
                    stats.start_failures += 1;
                    continue;
                };
                if curves
                    .iter()
                    .any(|c| on_curve(&c.branch, y, options.merge_tolerance))
                {
                    stats.duplicates += 1;
                    continue;
                }
                curves.push(ExploredCurve {
                    kind: curve_kind(&branch),
                    branch,
                    seed: y.clone(),
                });
            }
        }
    }
    Exploration { curves, stats }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};

    /// x' = (x^2 + mu^2 - 1)(x - mu - 3): the unit circle in (x, mu), an isola, and the
    /// line x = mu + 3, which is at distance 3/sqrt(2) > 1 from the origin, so the two
    /// never meet.
    struct CirclePlusLine(ProblemInfo);
    impl Problem for CirclePlusLine {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            f[0] = (x[0] * x[0] + p[0] * p[0] - 1.0) * (x[0] - p[0] - 3.0);
        }
    }

    fn problem() -> CirclePlusLine {
        CirclePlusLine(ProblemInfo {
            name: "circle-plus-line".into(),
            description: String::new(),
            variables: vec!["x".into()],
            parameters: vec![Parameter::new("mu", 0.0, "")],
            derived: vec![],
            start: vec![0.0],
        })
    }

    fn options() -> ExploreOptions {
        let mut o = ExploreOptions::new(vec![(-2.0, 3.0)], -2.0, 2.0);
        o.samples = 5;
        o.guesses = 8;
        o.settings.ds_max = 0.1;
        o
    }

    #[test]
    fn circle_and_line_are_found_once_each() {
        let problem = problem();
        let result = explore(&problem, &[0.0], 0, &options()).unwrap();
        let kinds: Vec<CurveKind> = result.curves.iter().map(|c| c.kind).collect();
        let mut sorted = kinds.clone();
        sorted.sort_by_key(|k| *k == CurveKind::Closed);
        assert_eq!(
            sorted,
            vec![CurveKind::Open, CurveKind::Closed],
            "{result:?}"
        );
        for c in &result.curves {
            for p in &c.branch.points {
                let (x, mu) = (p.x[0], p.parameter);
                let residual = match c.kind {
                    CurveKind::Closed => x * x + mu * mu - 1.0,
                    CurveKind::Open => x - mu - 3.0,
                };
                assert!(residual.abs() < 1e-9, "{x} {mu} {:?}", c.kind);
            }
        }
        assert!(result.stats.on_known_curve > 0, "{:?}", result.stats);
    }

    #[test]
    fn the_result_does_not_depend_on_the_thread_count() {
        let problem = problem();
        let mut one = options();
        one.threads = Some(1);
        let mut two = options();
        two.threads = Some(2);
        let a = explore(&problem, &[0.0], 0, &one).unwrap();
        let b = explore(&problem, &[0.0], 0, &two).unwrap();
        assert_eq!(a.stats, b.stats);
        assert_eq!(a.curves.len(), b.curves.len());
        for (u, v) in a.curves.iter().zip(&b.curves) {
            assert_eq!(u.branch.to_json(), v.branch.to_json());
        }
    }

    #[test]
    fn the_curves_do_not_depend_on_the_batch_size() {
        let problem = problem();
        let mut one = options();
        one.batch = 1;
        let mut five = options();
        five.batch = 5;
        let a = explore(&problem, &[0.0], 0, &one).unwrap();
        let b = explore(&problem, &[0.0], 0, &five).unwrap();
        assert_eq!(a.curves.len(), b.curves.len());
        for (u, v) in a.curves.iter().zip(&b.curves) {
            assert_eq!(u.branch.to_json(), v.branch.to_json());
        }
        assert_eq!(a.stats.duplicates, 0, "one at a time wastes nothing");
    }

    #[test]
    fn free_parameter_newton_lands_on_the_circle() {
        // From (x, mu) = (0.5, 0.1) the minimal-norm iteration moves normal to the circle.
        let problem = problem();
        let mut eval = Evaluator::new(&problem, &[0.0], 0);
        let y =
            free_parameter_newton(&mut eval, &[0.5, 0.1], &Settings::default(), 60, 1e6).unwrap();
        assert!((y[0].hypot(y[1]) - 1.0).abs() < 1e-12, "{y:?}");
    }

    #[test]
    fn points_of_the_traced_circle_are_on_it_and_nearby_points_are_not() {
        let problem = problem();
        let settings = Settings {
            ds_max: 0.1,
            param_min: -2.0,
            param_max: 2.0,
            direction: Direction::Both,
            ..Settings::default()
        };
        let branch = continue_branch(&problem, &[0.3], 0, &[0.95], &settings).unwrap();
        assert_eq!(curve_kind(&branch), CurveKind::Closed);
        for k in 0..40 {
            // Points of the exact circle, between and at the computed points.
            let t = 0.1 + k as f64 * std::f64::consts::TAU / 40.0;
            assert!(on_curve(&branch, &[t.cos(), t.sin()], 0.1));
            // 2 % off the circle is more than 0.1 segment lengths (segments <= 0.1).
            assert!(!on_curve(&branch, &[1.02 * t.cos(), 1.02 * t.sin()], 0.1));
        }
    }

    #[test]
    fn guesses_are_reproducible_inside_the_box_and_differ_by_sample() {
        let bounds = [(-1.0, 2.0), (5.0, 6.0)];
        let g = guesses(&bounds, 50, 7, 3);
        assert_eq!(g, guesses(&bounds, 50, 7, 3));
        assert_ne!(g, guesses(&bounds, 50, 7, 4));
        assert_ne!(g, guesses(&bounds, 50, 8, 3));
        assert_eq!(g[0], vec![0.5, 5.5]);
        for x in &g {
            assert!(x[0] >= -1.0 && x[0] < 2.0 && x[1] >= 5.0 && x[1] < 6.0);
        }
    }

    #[test]
    fn bad_options_are_named() {
        let problem = problem();
        let mut o = options();
        o.bounds = vec![(1.0, 1.0)];
        let e = explore(&problem, &[0.0], 0, &o).unwrap_err().to_string();
        assert!(e.contains("guess box"), "{e}");
        let mut o = options();
        o.settings.param_max = f64::INFINITY;
        let e = explore(&problem, &[0.0], 0, &o).unwrap_err().to_string();
        assert!(e.contains("range"), "{e}");
    }
}
