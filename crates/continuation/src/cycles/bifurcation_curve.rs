//! The curve of folds (LPC), period doublings (PD) or Neimark-Sacker bifurcations (NS) of
//! cycles in two parameters, as a curve kind of the [tracer](crate::tracer), on the
//! minimally augmented systems of [`super::bordered`].
//!
//! Each step predicts along the unit tangent of `y = (u, T, p1, p2)` (with `kappa` on a
//! Neimark-Sacker curve) and corrects with Newton on the collocation and periodicity
//! equations, the phase condition against the predicted orbit, the curve's one or two
//! bordered equations and the arclength condition, in the inner product of a cycle
//! family with the period weight and the parameter weight on both parameters (and on
//! `kappa`). The mesh is adapted to the cycle every `adapt_every` steps as for a cycle
//! family (the null vectors, not all node values, are then computed again on the new
//! mesh). Every point records its
//! cycle as a cycle family does (extremes, L2 norm, multipliers, profile every k-th point,
//! and `kappa` on a Neimark-Sacker curve); `stable` and `unstable` refer to the multipliers
//! other than the trivial one and the critical ones (`+1` at a fold, `-1` at a period
//! doubling, the pair `kappa +- i sqrt(1 - kappa^2)` at a Neimark-Sacker point), which lie
//! on the unit circle only to Newton's tolerance. Where `|kappa| > 1` a Neimark-Sacker
//! curve continues as a curve of neutral saddle cycles (real multipliers `mu`, `1/mu`). A
//! curve whose cycles shrink onto an equilibrium (a fold curve of cycles at a generalised
//! Hopf point) ends there.
//!
//! Codimension-two points are zeros of test functions (see `tests`), located by the
//! tracer: fold-flip (`LPPD`) and fold-Neimark-Sacker (`LPNS`) on a fold curve; fold-flip,
//! 1:2 resonance (`R2`) and flip-Neimark-Sacker (`PDNS`) on a period-doubling curve; 1:1
//! and 1:2 resonances (`R1`, `R2`: `kappa = +-1`), `LPNS` and `PDNS` on a Neimark-Sacker
//! curve. A zero of a test function of the multipliers is kept only where they show it (a
//! multiplier within 1e-6 of `-1` or `+1`, a complex pair on the unit circle), not at a
//! pole or a neutral saddle pair. The cusp of cycles and the generalised period doubling
//! need normal-form coefficients of cycles and are not detected.

use nalgebra::Complex;

use crate::branch::{Branch, BranchKind, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::codim2::eval2::Eval2;
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::input::{self, RunInputs};
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

use super::bordered::{Bordered, CycleBifurcation, Samples};
use super::collocation::{Border, Discretisation, Time};
use super::ends::{has_no_amplitude, passes_through_zero_amplitude};
use super::floquet::Multipliers;
use super::mesh::{adapted_mesh, interpolate};
use super::trace::{
    cycle_quantities, cycle_quantity_names, profile, EVENT_MULTIPLIER_TOLERANCE, MULTIPLIER_TRUST,
};
use super::{CycleBifurcationPoint, CycleSettings};

/// Continues the fold or period-doubling curve of cycles through `start` (an `LPC` or a
/// `PD` of a cycle branch in the parameter `free1`, with its profile) in `free1` and
/// `free2`, the second bounded by `bounds2`. Fails only when the run cannot start.
#[allow(clippy::too_many_arguments)]
pub fn continue_cycle_bifurcation_curve(
    problem: &dyn DynProblem,
    params: &[f64],
    free: [usize; 2],
    start: &CycleBifurcationPoint,
    settings: &Settings,
    cycle: &CycleSettings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
    let n = problem.info().dim();
    let disc = start.discretisation(n)?;
    let mut p = params.to_vec();
    p[free[0]] = start.parameter;
    let inputs = RunInputs {
        params: &p,
        free: &free,
        state: None,
        settings,
        forced: false,
    };
    input::check(problem, &inputs)?;
    cycle.check()?;
    let nodes = disc.nodes() * n;
    let unknowns = nodes + 3 + start.kind.extra_unknowns();
    let mut y0 = vec![0.0; unknowns];
    for (k, x) in start.profile.x.iter().enumerate() {
        y0[k * n..(k + 1) * n].copy_from_slice(x);
    }
    y0[nodes] = start.period;
    y0[nodes + 1] = start.parameter;
    y0[nodes + 2] = p[free[1]];
    if start.kind == CycleBifurcation::NeimarkSacker {
        y0[nodes + 3] = critical_kappa(problem, &p, free[0], &disc, &y0)
            .ok_or(ContinuationError::SingularStart)?;
    }
    let mut eval = Eval2::new(problem, &p, free[0], free[1]);
    let phase = disc.phase_coefficients(&y0);
    let (v, w) = Bordered::null_vectors(start.kind, &mut eval, &disc, &y0, &phase)
        .ok_or(ContinuationError::SingularStart)?;
    let weights = disc.node_weights();
    let w_p = cycle.parameter_weight;
    let mut curve = Curve {
        problem,
        params: p,
        free,
        eval,
        kind: start.kind,
        bordered: Bordered::new(start.kind, w, v),
        disc,
        weights,
        tail: [cycle.period_weight, w_p, w_p, w_p][..3 + start.kind.extra_unknowns()].to_vec(),
        settings,
        cycle,
        bounds2,
        previous: None,
    };
    // Onto the curve with the second parameter fixed, then its tangent.
    let mut fixed = vec![0.0; unknowns];
    fixed[nodes + 2] = 1.0;
    let p2 = y0[nodes + 2];
    let start_residual = max_norm(Samples::at(&mut curve.eval, &curve.disc, &y0).residual());
    let (y0, samples, test, _) = curve.newton(y0, &fixed, &|y| y[nodes + 2] - p2).ok_or(
        ContinuationError::StartNotConverged {
            iterations: settings.max_newton_iterations,
            residual: start_residual,
        },
    )?;
    let mut t0 = curve
        .tangent(&y0, &samples, &test, &fixed)
        .ok_or(ContinuationError::SingularStart)?;
    // Forward: the first parameter increases (the second where the curve is tangent to
    // p1 = const).
    let lead = if t0[nodes + 1].abs() > 1e-8 {
        t0[nodes + 1]
    } else {
        t0[nodes + 2]
    };
    if lead < 0.0 {
        t0.iter_mut().for_each(|t| *t = -*t);
    }
    let start = curve.point(y0, t0, test.v, test.w);
    curve.bordered.update(&start.v, &start.w);
    curve.previous = Some(start.y.clone());
    let run = trace(&mut curve, start, settings);
    Ok(assemble(&mut curve, run))
}

/// A corrected point of the curve with its mesh, unit tangent, null vectors and
/// multipliers.
#[derive(Clone, Debug)]
pub(crate) struct CurvePoint {
    y: Vec<f64>,
    mesh: Vec<f64>,
    tangent: Vec<f64>,
    /// Right null vectors of the singular operator (the next borders `c`).
    v: Vec<Vec<f64>>,
    /// Left null vectors (the next borders `b`).
    w: Vec<Vec<f64>>,
    multipliers: Option<Multipliers>,
}

/// A located codimension-two point or a user point (`UZ`) on the curve.
pub(crate) struct Special {
    kind: SpecialKind,
    point: CurvePoint,
    residual: f64,
}

/// The codimension-two points a curve of `kind` detects, in the order of its test
/// functions, read off the multipliers other than the trivial and the critical ones: on a
/// fold curve `prod (mu + 1)` (fold-flip) and `prod_{i<j} (mu_i mu_j - 1)`
/// (fold-Neimark-Sacker); on a period-doubling curve `prod (mu - 1)` (fold-flip),
/// `prod (mu + 1)` (1:2 resonance) and `prod_{i<j} (mu_i mu_j - 1)`
/// (flip-Neimark-Sacker); on a Neimark-Sacker curve `kappa - 1` (1:1 resonance),
/// `kappa + 1` (1:2 resonance), `prod (mu - 1)` (fold-Neimark-Sacker) and `prod (mu + 1)`
/// (flip-Neimark-Sacker).
fn tests(kind: CycleBifurcation) -> &'static [SpecialKind] {
    match kind {
        CycleBifurcation::Fold => &[SpecialKind::LPPD, SpecialKind::LPNS],
        CycleBifurcation::PeriodDoubling => {
            &[SpecialKind::LPPD, SpecialKind::R2, SpecialKind::PDNS]
        }
        CycleBifurcation::NeimarkSacker => &[
            SpecialKind::R1,
            SpecialKind::R2,
            SpecialKind::LPNS,
            SpecialKind::PDNS,
        ],
    }
}

/// What a test function of a curve measures.
enum Test {
    /// `kappa - shift` (strong resonances on a Neimark-Sacker curve).
    Kappa(f64),
    /// `Re prod (mu + shift)` over the non-critical multipliers, zero where one of them is
    /// `-shift`.
    Multiplier(f64),
    /// `Re prod_{i<j} (mu_i mu_j - 1)` over the non-critical multipliers, zero where a
    /// pair reaches the unit circle.
    Pair,
}

/// The test function of `special` on a curve of `kind`.
fn test_of(kind: CycleBifurcation, special: SpecialKind) -> Test {
    use CycleBifurcation::*;
    match (kind, special) {
        (NeimarkSacker, SpecialKind::R1) => Test::Kappa(1.0),
        (NeimarkSacker, SpecialKind::R2) => Test::Kappa(-1.0),
        (Fold, SpecialKind::LPPD) | (PeriodDoubling, SpecialKind::R2) => Test::Multiplier(1.0),
        (NeimarkSacker, SpecialKind::PDNS) => Test::Multiplier(1.0),
        (PeriodDoubling, SpecialKind::LPPD) | (NeimarkSacker, SpecialKind::LPNS) => {
            Test::Multiplier(-1.0)
        }
        _ => Test::Pair,
    }
}

/// The multipliers of the cycle `y` (its first `N + 2` unknowns: nodes, period, first
/// parameter) at the parameters `params`, from the condensed collocation system.
fn cycle_multipliers(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    disc: &Discretisation,
    y: &[f64],
) -> Option<Multipliers> {
    let nodes = disc.nodes() * disc.n;
    let mut eval = Evaluator::new(problem, params, free);
    let cycle = &y[..nodes + 2];
    let phase = Border {
        coefficients: disc.phase_coefficients(cycle),
        rhs: 0.0,
    };
    let mut e_period = vec![0.0; nodes + 2];
    e_period[nodes] = 1.0;
    let period = Border {
        coefficients: e_period,
        rhs: 0.0,
    };
    disc.assemble(&mut eval, Time::Autonomous, cycle, [&phase, &period], false)
        .monodromy()
        .and_then(|m| Multipliers::from_monodromy(&m))
}

/// `kappa = Re mu / |mu|` of the non-trivial complex multiplier nearest the unit circle
/// of the cycle `y`: the start of a Neimark-Sacker curve.
fn critical_kappa(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    disc: &Discretisation,
    y: &[f64],
) -> Option<f64> {
    let m = cycle_multipliers(problem, params, free, disc, y)?;
    m.nontrivial()
        .filter(|mu| mu.im > 0.0)
        .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
        .map(|mu| mu.re / mu.norm())
}

/// `Re prod (mu + shift)`.
fn shifted_product(mus: &[Complex<f64>], shift: f64) -> f64 {
    mus.iter()
        .fold(Complex::new(1.0, 0.0), |p, mu| p * (mu + shift))
        .re
}

/// `Re prod_{i<j} (mu_i mu_j - 1)`; `None` with fewer than two multipliers.
fn pair_product(mus: &[Complex<f64>]) -> Option<f64> {
    if mus.len() < 2 {
        return None;
    }
    let mut p = Complex::new(1.0, 0.0);
    for i in 0..mus.len() {
        for j in i + 1..mus.len() {
            p *= mus[i] * mus[j] - 1.0;
        }
    }
    Some(p.re)
}

/// The curve kind: the problem with both parameters free, the fixed mesh, the borders.
struct Curve<'a> {
    problem: &'a dyn DynProblem,
    params: Vec<f64>,
    free: [usize; 2],
    eval: Eval2<'a, dyn DynProblem + 'a>,
    kind: CycleBifurcation,
    bordered: Bordered,
    disc: Discretisation,
    weights: Vec<f64>,
    /// Arclength weights of the period, the two parameters (and `kappa`).
    tail: Vec<f64>,
    settings: &'a Settings,
    cycle: &'a CycleSettings,
    bounds2: (f64, f64),
    /// The last accepted point's unknowns: a step from it through a cycle without
    /// amplitude ends the curve.
    previous: Option<Vec<f64>>,
}

impl Curve<'_> {
    fn nodes(&self) -> usize {
        self.disc.nodes() * self.disc.n
    }

    /// `<a, b>` in the arclength's inner product.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        let (n, nodes) = (self.disc.n, self.nodes());
        let mut sum = 0.0;
        for (k, w) in self.weights.iter().enumerate() {
            let range = k * n..(k + 1) * n;
            sum += w * a[range.clone()]
                .iter()
                .zip(&b[range])
                .map(|(x, y)| x * y)
                .sum::<f64>();
        }
        sum + self
            .tail
            .iter()
            .enumerate()
            .map(|(i, w)| w * a[nodes + i] * b[nodes + i])
            .sum::<f64>()
    }

    /// The coefficients of `<., t>` in the arclength's inner product.
    fn weighted(&self, t: &[f64]) -> Vec<f64> {
        let (n, nodes) = (self.disc.n, self.nodes());
        let mut c = t.to_vec();
        for (k, w) in self.weights.iter().enumerate() {
            c[k * n..(k + 1) * n].iter_mut().for_each(|x| *x *= w);
        }
        for (i, w) in self.tail.iter().enumerate() {
            c[nodes + i] *= w;
        }
        c
    }

    /// Newton from `y` on the curve's equations with the last row `last . dy` and the
    /// last equation's residual `last_residual(y)`. Returns the point with its samples,
    /// test function and the iterations taken.
    fn newton(
        &mut self,
        mut y: Vec<f64>,
        last: &[f64],
        last_residual: &dyn Fn(&[f64]) -> f64,
    ) -> Option<(Vec<f64>, Samples, super::bordered::TestFunction, usize)> {
        let nodes = self.nodes();
        let n = self.disc.n;
        let phase = self.disc.phase_coefficients(&y);
        let phase_residual =
            |y: &[f64]| -> f64 { phase[..nodes].iter().zip(y).map(|(a, b)| a * b).sum() };
        let mut step = f64::INFINITY;
        for iteration in 0..=self.settings.max_newton_iterations {
            let samples = Samples::at(&mut self.eval, &self.disc, &y);
            let test =
                self.bordered
                    .test_function(&mut self.eval, &self.disc, &y, &samples, &phase)?;
            if iteration == 0 {
                // Each step chooses its equations from G (a Neimark-Sacker curve's pair).
                self.bordered.select(&test);
            }
            let equations = self.bordered.equations(&test);
            let equations_size = equations.iter().fold(0.0f64, |m, (g, _)| m.max(g.abs()));
            if step.min(step * step) <= self.settings.tolerance * (1.0 + max_norm(&y)) {
                // The collocation residual divided by the period (at least 1) is that of
                // x' = f(x) in the flow's time, as for a cycle family.
                let (collocation, periodicity) = samples.residual().split_at(nodes - n);
                let period = y[nodes].abs().max(1.0);
                let size = (max_norm(collocation) / period)
                    .max(max_norm(periodicity))
                    .max(phase_residual(&y).abs())
                    .max(equations_size)
                    .max(last_residual(&y).abs());
                if size <= self.settings.residual_tolerance {
                    return Some((y, samples, test, iteration));
                }
            }
            if iteration == self.settings.max_newton_iterations {
                return None;
            }
            let d = self.bordered.newton_step(
                &self.disc,
                &y,
                &samples,
                &phase,
                &equations,
                last,
                None,
                last_residual(&y),
            )?;
            for (a, b) in y.iter_mut().zip(&d) {
                *a += b;
            }
            step = max_norm(&d);
            if !step.is_finite() {
                return None;
            }
        }
        None
    }

    /// The unit tangent at `y` with `<t, orient> = 1` for the row `orient`.
    fn tangent(
        &mut self,
        y: &[f64],
        samples: &Samples,
        test: &super::bordered::TestFunction,
        orient: &[f64],
    ) -> Option<Vec<f64>> {
        let phase = self.disc.phase_coefficients(y);
        let mut rhs = vec![0.0; y.len()];
        rhs[y.len() - 1] = 1.0;
        let equations = self.bordered.equations(test);
        let mut t = self.bordered.newton_step(
            &self.disc,
            y,
            samples,
            &phase,
            &equations,
            orient,
            Some(rhs),
            0.0,
        )?;
        let norm = self.dot(&t, &t).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        t.iter_mut().for_each(|x| *x /= norm);
        Some(t)
    }

    /// The parameters at the curve point `y`.
    fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let nodes = self.nodes();
        let mut p = self.params.clone();
        p[self.free[0]] = y[nodes + 1];
        p[self.free[1]] = y[nodes + 2];
        p
    }

    /// A point with its multipliers (of the collocation's condensed monodromy matrix).
    fn point(
        &mut self,
        y: Vec<f64>,
        tangent: Vec<f64>,
        v: Vec<Vec<f64>>,
        w: Vec<Vec<f64>>,
    ) -> CurvePoint {
        let p = self.parameters_at(&y);
        let multipliers = cycle_multipliers(self.problem, &p, self.free[0], &self.disc, &y);
        CurvePoint {
            y,
            mesh: self.disc.mesh.clone(),
            tangent,
            v,
            w,
            multipliers,
        }
    }

    /// The multipliers other than the trivial one and the critical ones: the nearest to
    /// `+1` on a fold curve, to `-1` on a period-doubling curve, the two nearest to the
    /// roots of `mu^2 - 2 kappa mu + 1` on a Neimark-Sacker curve.
    fn noncritical(&self, m: &Multipliers, y: &[f64]) -> Vec<Complex<f64>> {
        let targets = match self.kind {
            CycleBifurcation::Fold => vec![Complex::new(1.0, 0.0)],
            CycleBifurcation::PeriodDoubling => vec![Complex::new(-1.0, 0.0)],
            CycleBifurcation::NeimarkSacker => {
                let kappa = Complex::new(y[self.nodes() + 3], 0.0);
                let root = (kappa * kappa - 1.0).sqrt();
                vec![kappa + root, kappa - root]
            }
        };
        let mut rest: Vec<_> = m.nontrivial().collect();
        for target in targets {
            if let Some(k) = (0..rest.len()).min_by(|&a, &b| {
                (rest[a] - target)
                    .norm()
                    .total_cmp(&(rest[b] - target).norm())
            }) {
                rest.remove(k);
            }
        }
        rest
    }

    fn trusted(point: &CurvePoint) -> bool {
        point
            .multipliers
            .as_ref()
            .and_then(|m| m.trivial_error())
            .is_some_and(|e| e < MULTIPLIER_TRUST)
    }

    fn both_parameters(&self, y: &[f64]) -> NamedValues {
        let info = self.problem.info();
        let nodes = self.nodes();
        NamedValues(vec![
            (info.parameters[self.free[0]].name.clone(), y[nodes + 1]),
            (info.parameters[self.free[1]].name.clone(), y[nodes + 2]),
        ])
    }

    /// The discretisation a point was computed on.
    fn disc_of(&self, point: &CurvePoint) -> Discretisation {
        Discretisation {
            n: self.disc.n,
            mesh: point.mesh.clone(),
            basis: self.disc.basis.clone(),
        }
    }

    /// Adapts the mesh to the point's cycle (as a cycle family does) and carries the
    /// point over: its unknowns and tangent interpolated, its null vectors computed again
    /// on the new mesh (they are not all node values) and the borders set to them.
    fn adapt(&mut self, point: &mut CurvePoint) -> Result<(), String> {
        let nodes = self.nodes();
        let mesh = adapted_mesh(&self.disc, &point.y)?;
        let carry = |disc: &Discretisation, v: &[f64]| {
            let mut out = interpolate(disc, v, &mesh);
            out[nodes..].copy_from_slice(&v[nodes..]);
            out
        };
        let y = carry(&self.disc, &point.y);
        let mut tangent = carry(&self.disc, &point.tangent);
        let mut disc = self.disc.clone();
        disc.mesh = mesh.clone();
        let phase = disc.phase_coefficients(&y);
        let (v, w) = Bordered::null_vectors(self.kind, &mut self.eval, &disc, &y, &phase)
            .ok_or("the bifurcation's operator is singular on the adapted mesh")?;
        self.disc = disc;
        self.weights = self.disc.node_weights();
        let norm = self.dot(&tangent, &tangent).sqrt();
        tangent.iter_mut().for_each(|t| *t /= norm);
        self.bordered.update(&v, &w);
        point.y = y;
        point.tangent = tangent;
        point.mesh = mesh;
        point.v = v;
        point.w = w;
        Ok(())
    }

    /// The cycle's derived quantities and, on a Neimark-Sacker curve, `kappa`.
    fn quantities(&self, point: &CurvePoint) -> NamedValues {
        let y = &point.y;
        let disc = self.disc_of(point);
        let mut values = cycle_quantities(self.problem, &self.parameters_at(y), &disc, y);
        if self.kind == CycleBifurcation::NeimarkSacker {
            values.0.push(("kappa".into(), y[self.nodes() + 3]));
        }
        values
    }

    /// Names of [`quantities`](Self::quantities).
    fn quantity_names(&self) -> Vec<String> {
        let mut names = cycle_quantity_names(self.problem.info());
        if self.kind == CycleBifurcation::NeimarkSacker {
            names.push("kappa".into());
        }
        names
    }
}

impl CurveSystem for Curve<'_> {
    type Point = CurvePoint;
    type Special = Special;

    fn unknowns<'p>(&self, point: &'p CurvePoint) -> &'p [f64] {
        &point.y
    }

    fn unknowns_mut<'p>(&self, point: &'p mut CurvePoint) -> &'p mut [f64] {
        &mut point.y
    }

    fn state<'p>(&self, point: &'p CurvePoint) -> &'p [f64] {
        &point.y[..self.nodes()]
    }

    fn step(&mut self, from: &CurvePoint, ds: f64, _detail: Detail) -> Option<(CurvePoint, usize)> {
        let y: Vec<f64> = from
            .y
            .iter()
            .zip(&from.tangent)
            .map(|(a, t)| a + ds * t)
            .collect();
        let arclength = self.weighted(&from.tangent);
        let prev = from.y.clone();
        let residual = {
            let arclength = arclength.clone();
            move |y: &[f64]| -> f64 {
                arclength
                    .iter()
                    .zip(y.iter().zip(&prev))
                    .map(|(c, (a, b))| c * (a - b))
                    .sum::<f64>()
                    - ds
            }
        };
        let (y, samples, test, iterations) = self.newton(y, &arclength, &residual)?;
        let tangent = self.tangent(&y, &samples, &test, &arclength)?;
        Some((self.point(y, tangent, test.v, test.w), iterations.max(1)))
    }

    fn tangent_cosine(&self, a: &CurvePoint, b: &CurvePoint) -> f64 {
        self.dot(&a.tangent, &b.tangent)
    }

    fn distance(&self, a: &CurvePoint, b: &CurvePoint) -> f64 {
        let d: Vec<f64> = a.y.iter().zip(&b.y).map(|(x, y)| y - x).collect();
        self.dot(&d, &d).sqrt()
    }

    fn reversed(&self, point: &CurvePoint) -> CurvePoint {
        CurvePoint {
            tangent: point.tangent.iter().map(|t| -t).collect(),
            ..point.clone()
        }
    }

    fn limits(&self) -> Vec<Limit> {
        let nodes = self.nodes();
        vec![
            Limit {
                component: nodes + 1,
                min: self.settings.param_min,
                max: self.settings.param_max,
                stop: |bound| Stop::ParameterBound {
                    bound,
                    first_of_two: true,
                },
            },
            Limit {
                component: nodes + 2,
                min: self.bounds2.0,
                max: self.bounds2.1,
                stop: |bound| Stop::SecondParameterBound { bound },
            },
            Limit {
                component: nodes,
                min: f64::NEG_INFINITY,
                max: self.cycle.max_period,
                stop: |bound| Stop::PeriodBound { bound },
            },
        ]
    }

    fn test_count(&self) -> usize {
        tests(self.kind).len()
    }

    fn test_value(&self, test: usize, point: &CurvePoint) -> Option<f64> {
        match test_of(self.kind, tests(self.kind)[test]) {
            Test::Kappa(shift) => Some(point.y[self.nodes() + 3] - shift),
            Test::Multiplier(shift) => {
                let mus = self.noncritical(point.multipliers.as_ref()?, &point.y);
                Some(shifted_product(&mus, shift))
            }
            Test::Pair => pair_product(&self.noncritical(point.multipliers.as_ref()?, &point.y)),
        }
    }

    fn test_trusted(&self, test: usize, point: &CurvePoint) -> bool {
        matches!(test_of(self.kind, tests(self.kind)[test]), Test::Kappa(_)) || Self::trusted(point)
    }

    fn special(&mut self, crossing: Crossing<CurvePoint>) -> Option<Special> {
        if !crossing.located {
            return None;
        }
        let kind = tests(self.kind)[crossing.test];
        let point = crossing.point;
        // A sign change through a pole or at a neutral saddle pair (real mu_i mu_j = 1)
        // is no bifurcation: the multipliers must show it.
        let genuine = match test_of(self.kind, kind) {
            Test::Kappa(_) => true,
            Test::Multiplier(shift) => self
                .noncritical(point.multipliers.as_ref()?, &point.y)
                .iter()
                .any(|mu| (mu + shift).norm() < EVENT_MULTIPLIER_TOLERANCE),
            Test::Pair => self
                .noncritical(point.multipliers.as_ref()?, &point.y)
                .iter()
                .any(|mu| {
                    mu.im.abs() > EVENT_MULTIPLIER_TOLERANCE
                        && (mu.norm() - 1.0).abs() < EVENT_MULTIPLIER_TOLERANCE
                }),
        };
        let residual = self.test_value(crossing.test, &point)?.abs();
        genuine.then_some(Special {
            kind,
            point,
            residual,
        })
    }

    fn special_kind(&self, special: &Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, point: CurvePoint, residual: f64) -> Special {
        Special {
            kind: SpecialKind::UZ,
            point,
            residual,
        }
    }

    fn parameter_component(&self, i: usize) -> usize {
        self.nodes() + 1 + i
    }

    fn accept(&mut self, point: &mut CurvePoint, steps: usize) -> Result<(), Stop> {
        self.bordered.update(&point.v, &point.w);
        let shrank = has_no_amplitude(&self.disc, &self.weights, &point.y)
            || self.previous.as_ref().is_some_and(|prev| {
                passes_through_zero_amplitude(&self.disc, &self.weights, prev, &point.y)
            });
        if shrank {
            return Err(Stop::ZeroAmplitude);
        }
        if self.cycle.adapt_every > 0 && steps % self.cycle.adapt_every == 0 {
            self.adapt(point)
                .map_err(|cause| Stop::MeshAdaptation { cause })?;
        }
        self.previous = Some(point.y.clone());
        Ok(())
    }

    fn restart(&mut self, start: &CurvePoint) {
        self.disc.mesh = start.mesh.clone();
        self.weights = self.disc.node_weights();
        self.bordered.update(&start.v, &start.w);
        self.previous = Some(start.y.clone());
    }

    fn detects_closed_curves(&self) -> bool {
        // The unknowns are node values on a mesh that adapts: a distance between points
        // on different meshes says nothing.
        false
    }

    fn header(&self) -> Header {
        let mut settings = self.settings.to_json();
        settings["cycles"] = self.cycle.to_json();
        let finite = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        settings["param2_min"] = finite(self.bounds2.0);
        settings["param2_max"] = finite(self.bounds2.1);
        let mut header = Header::new(
            self.problem.info(),
            &self.params,
            &self.free,
            self.quantity_names(),
            settings,
        );
        header.kind = Some(match self.kind {
            CycleBifurcation::Fold => BranchKind::CycleFolds,
            CycleBifurcation::PeriodDoubling => BranchKind::CyclePeriodDoublings,
            CycleBifurcation::NeimarkSacker => BranchKind::CycleNeimarkSackers,
        });
        header
    }

    fn record(&mut self, point: &CurvePoint, index: usize, last: bool) -> Point {
        let y = &point.y;
        let nodes = self.nodes();
        let unstable = point.multipliers.as_ref().map_or(0, |m| {
            self.noncritical(m, y)
                .iter()
                .filter(|mu| mu.norm() > 1.0)
                .count()
        });
        let trusted = Self::trusted(point);
        let store_profile = index % self.cycle.profile_every == 0 || last;
        Point {
            index,
            parameter: y[nodes + 1],
            x: y[..self.disc.n].to_vec(),
            derived: self.quantities(point),
            stable: trusted && unstable == 0,
            unstable,
            parameters: Some(self.both_parameters(y)),
            period: Some(y[nodes]),
            multipliers: point.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: store_profile.then(|| profile(&self.disc_of(point), y)),
            trivial_multiplier_error: point.multipliers.as_ref().and_then(|m| m.trivial_error()),
            multipliers_trusted: Some(trusted),
            ..Point::default()
        }
    }

    fn record_special(&mut self, s: &Special, index: usize, label: String) -> SpecialPoint {
        let y = &s.point.y;
        let nodes = self.nodes();
        let m = s.point.multipliers.as_ref();
        SpecialPoint {
            derived: self.quantities(&s.point),
            parameters: Some(self.both_parameters(y)),
            period: Some(y[nodes]),
            multipliers: m.map_or(Vec::new(), |m| m.pairs()),
            profile: Some(profile(&self.disc_of(&s.point), y)),
            trivial_multiplier_error: m.and_then(|m| m.trivial_error()),
            multipliers_trusted: Some(Self::trusted(&s.point)),
            ..SpecialPoint::new(
                s.kind,
                label,
                index,
                (y[nodes + 1], y[..self.disc.n].to_vec()),
                s.residual,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::api::test_problems::{bautin, twisted};
    use crate::api::{Equilibria, FromPoint};
    use crate::branch::{Branch, SpecialKind};
    use crate::problem::{Problem, ProblemInfo, Scalar};
    use crate::settings::Direction;
    use crate::termination::Stop;

    /// A problem `base` (Bautin or the twisted bundle) with a decoupled pair
    /// `w1' = (p0 - c) w1 + w2`, `w2' = b w1 + (p0 - c) w2`, `b = b0 + b1 p1`, whose
    /// multipliers on a cycle of period `2 pi` are `e^(2 pi (p0 - c)) e^(+-2 pi sqrt b)`:
    /// for `b = -nu^2 < 0` the pair `e^(+-2 pi i nu)` (`kappa = cos 2 pi nu`), on the unit
    /// circle where the first parameter is `c`; for `b > 0` a real pair (`kappa = cosh 2
    /// pi sqrt b`).
    struct WithTorusPair<B> {
        base: B,
        info: ProblemInfo,
        c: f64,
        b: [f64; 2],
    }

    impl<B: Problem> WithTorusPair<B> {
        fn new(base: B, c: f64, b: [f64; 2]) -> Self {
            let mut builder = ProblemInfo::builder(&format!("{}-torus", base.info().name));
            for v in &base.info().variables {
                builder = builder.variable(v, 0.0);
            }
            builder = builder.variable("w1", 0.0).variable("w2", 0.0);
            for p in &base.info().parameters {
                builder = builder.parameter(&p.name, p.default, "");
            }
            let info = builder.build().unwrap();
            WithTorusPair { base, info, c, b }
        }
    }

    impl<B: Problem> Problem for WithTorusPair<B> {
        fn info(&self) -> &ProblemInfo {
            &self.info
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let k = self.base.info().dim();
            self.base.rhs(&x[..k], p, &mut f[..k]);
            let (w1, w2) = (x[k], x[k + 1]);
            let growth = p[0] - S::from(self.c);
            let b = p[1] * S::from(self.b[1]) + S::from(self.b[0]);
            f[k] = growth * w1 + w2;
            f[k + 1] = b * w1 + growth * w2;
        }
    }

    /// The cycle family from the Hopf point `hopf` of the equilibria of `problem` in
    /// `param` within `bounds` (at most 200 steps).
    fn family(
        problem: &dyn crate::problem::DynProblem,
        param: &str,
        (min, max): (f64, f64),
        hopf: &str,
    ) -> Branch {
        let equilibria = Equilibria::new(problem, param)
            .bounds(min, max)
            .run()
            .unwrap();
        FromPoint::new(problem, &equilibria, hopf)
            .bounds(min, max)
            .max_steps(200)
            .cycles()
            .unwrap()
    }

    /// Both parameters of every point of a codim-2 branch.
    fn parameters(curve: &Branch, names: [&str; 2]) -> Vec<(f64, f64)> {
        curve
            .points
            .iter()
            .map(|p| {
                let both = p.parameters.as_ref().unwrap();
                (both.get(names[0]).unwrap(), both.get(names[1]).unwrap())
            })
            .collect()
    }

    #[test]
    fn the_bautin_fold_curve_of_cycles_is_beta1_equal_to_minus_beta2_squared_over_4() {
        let problem = bautin();
        let cycles = family(&problem, "beta1", (-0.5, 0.5), "H1");
        let lpc = cycles.special_point("LPC1").unwrap();
        assert!((lpc.parameter + 0.25).abs() < 1e-8, "{}", lpc.parameter);
        let curve = FromPoint::new(&problem, &cycles, "LPC1")
            .bounds(-2.0, 0.0)
            .bounds2(0.3, 2.0)
            .direction(Direction::Both)
            .tolerance(1e-10)
            .curve("beta2")
            .unwrap();
        let points = parameters(&curve, ["beta1", "beta2"]);
        assert!(points.len() > 10, "{}", points.len());
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        assert!(lo < 0.31 && hi > 1.99, "beta2 from {lo} to {hi}");
        for (point, &(beta1, beta2)) in curve.points.iter().zip(&points) {
            assert!(
                (beta1 + beta2 * beta2 / 4.0).abs() < 1e-8,
                "beta1 {beta1}, beta2 {beta2}"
            );
            // The folding cycle is the circle r^2 = beta2 / 2 of period 2 pi.
            let r = point.derived.get("max_x").unwrap();
            assert!((r - (beta2 / 2.0).sqrt()).abs() < 1e-6, "{r} at {beta2}");
            assert!((point.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-8);
        }
        // Without a bound the curve runs into the generalised Hopf point beta = 0, where
        // its cycles shrink onto the origin, and ends there.
        let to_gh = FromPoint::new(&problem, &cycles, "LPC1")
            .bounds(-2.0, 0.0)
            .max_steps(500)
            .curve("beta2")
            .unwrap();
        assert_eq!(to_gh.termination.ends[0].stop, Stop::ZeroAmplitude);
        let last = to_gh.points.last().unwrap();
        let both = last.parameters.as_ref().unwrap();
        assert!(both.get("beta2").unwrap().abs() < 0.01, "{both:?}");
        assert!(last.derived.get("max_x").unwrap() < 0.1, "{last:?}");
    }

    #[test]
    fn the_bautin_fold_curve_of_cycles_starts_at_the_generalised_hopf_point_too() {
        let problem = bautin();
        let equilibria = Equilibria::new(&problem, "beta1")
            .bounds(-0.5, 0.5)
            .run()
            .unwrap();
        // The Hopf curve beta1 = 0 in (beta2, beta1), with GH at beta2 = 0, l2 = -4.
        let hopf = FromPoint::new(&problem, &equilibria, "H1")
            .parameter("beta2")
            .bounds(-1.0, 1.0)
            .direction(Direction::Both)
            .curve("beta1")
            .unwrap();
        let gh = hopf.special_point("GH1").unwrap();
        assert!(gh.parameter.abs() < 1e-8);
        let curve = FromPoint::new(&problem, &hopf, "GH1")
            .parameter("beta1")
            .bounds(-2.0, 0.5)
            .bounds2(-1.0, 2.0)
            .direction(Direction::Both)
            .curve("beta2")
            .unwrap();
        assert_eq!(curve.kind, Some(crate::branch::BranchKind::CycleFolds));
        let points = parameters(&curve, ["beta1", "beta2"]);
        for &(beta1, beta2) in &points {
            assert!(
                (beta1 + beta2 * beta2 / 4.0).abs() < 1e-8,
                "beta1 {beta1}, beta2 {beta2}"
            );
        }
        // From next to GH (the run towards it ends there) to the bound beta2 = 2.
        let stops: Vec<&Stop> = curve.termination.ends.iter().map(|e| &e.stop).collect();
        assert!(stops.contains(&&Stop::ZeroAmplitude), "{stops:?}");
        assert!(points.iter().any(|p| p.1 < 0.01), "{points:?}");
        assert!(
            points.iter().any(|p| (p.1 - 2.0).abs() < 1e-9),
            "{points:?}"
        );
    }

    #[test]
    fn the_period_doubling_curve_of_the_twisted_bundle_is_a_equal_to_mu_plus_sqrt_mu() {
        let problem = twisted();
        let cycles = family(&problem, "mu", (-0.05, 0.1), "H1");
        assert_eq!(cycles.special_points_of(SpecialKind::PD).count(), 1);
        let curve = FromPoint::new(&problem, &cycles, "PD1")
            .bounds(0.01, 0.3)
            .bounds2(0.0, 1.0)
            .direction(Direction::Both)
            .curve("a")
            .unwrap();
        let points = parameters(&curve, ["mu", "a"]);
        assert!(points.len() > 10, "{}", points.len());
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.0), hi.max(p.0))
            });
        assert!(lo < 0.0101 && hi > 0.2999, "mu from {lo} to {hi}");
        for &(mu, a) in &points {
            assert!((a - mu - mu.sqrt()).abs() < 1e-8, "mu {mu}, a {a}");
        }
    }

    #[test]
    fn a_fold_neimark_sacker_point_on_the_bautin_fold_curve_where_the_torus_pair_is_critical() {
        // On the fold curve beta1 = -beta2^2 / 4 the pair is critical at beta1 = -0.1. The
        // origin has a Hopf point of the pair there (H1) and Bautin's at beta1 = 0 (H2).
        let problem = WithTorusPair::new(bautin(), -0.1, [-0.09, 0.0]);
        let cycles = family(&problem, "beta1", (-0.5, 0.5), "H2");
        let curve = FromPoint::new(&problem, &cycles, "LPC1")
            .bounds(-2.0, 0.0)
            .bounds2(0.3, 2.0)
            .direction(Direction::Both)
            .curve("beta2")
            .unwrap();
        let found: Vec<_> = curve.special_points.iter().map(|s| s.kind).collect();
        assert_eq!(found, [SpecialKind::LPNS], "{:?}", curve.special_points);
        let lpns = &curve.special_points[0];
        let both = lpns.parameters.as_ref().unwrap();
        assert!((both.get("beta1").unwrap() + 0.1).abs() < 1e-8, "{both:?}");
        assert!(
            (both.get("beta2").unwrap() - 0.4f64.sqrt()).abs() < 1e-7,
            "{both:?}"
        );
    }

    #[test]
    fn a_flip_neimark_sacker_point_on_the_period_doubling_curve_where_the_torus_pair_is_critical() {
        // On the curve a = mu + sqrt(mu) the pair is critical at mu = 0.1.
        let problem = WithTorusPair::new(twisted(), 0.1, [-0.09, 0.0]);
        let cycles = family(&problem, "mu", (-0.05, 0.09), "H1");
        let curve = FromPoint::new(&problem, &cycles, "PD1")
            .bounds(0.01, 0.3)
            .bounds2(0.0, 1.0)
            .direction(Direction::Both)
            .curve("a")
            .unwrap();
        let found: Vec<_> = curve.special_points.iter().map(|s| s.kind).collect();
        assert_eq!(found, [SpecialKind::PDNS], "{:?}", curve.special_points);
        let pdns = &curve.special_points[0];
        let both = pdns.parameters.as_ref().unwrap();
        assert!((both.get("mu").unwrap() - 0.1).abs() < 1e-8, "{both:?}");
        assert!(
            (both.get("a").unwrap() - 0.1 - 0.1f64.sqrt()).abs() < 1e-8,
            "{both:?}"
        );
    }

    #[test]
    fn the_neimark_sacker_curve_of_the_torus_pair_and_its_codimension_two_points() {
        // On the Bautin cycles (period 2 pi) the pair's multipliers are
        // e^(2 pi (beta1 + 0.1)) e^(+-2 pi sqrt(beta2 - 1.5)): the NS curve is
        // beta1 = -0.1 with kappa = cos(2 pi sqrt(1.5 - beta2)), a 1:1 resonance at
        // beta2 = 1.5 beyond which kappa = cosh(2 pi sqrt(beta2 - 1.5)) (neutral saddle
        // cycles), and where the small cycles fold (beta2 = 2 sqrt 0.1) a
        // fold-Neimark-Sacker point. The origin has the pair's Hopf point (H1) at
        // beta1 = -0.1 and Bautin's (H2) at 0.
        let problem = WithTorusPair::new(bautin(), -0.1, [-1.5, 1.0]);
        let cycles = family(&problem, "beta1", (-0.5, 0.5), "H2");
        let ns = cycles.special_point("NS1").unwrap();
        assert!((ns.parameter + 0.1).abs() < 1e-8, "{}", ns.parameter);
        let curve = FromPoint::new(&problem, &cycles, "NS1")
            .bounds(-1.0, 0.5)
            .bounds2(0.3, 2.0)
            .direction(Direction::Both)
            .curve("beta2")
            .unwrap();
        assert_eq!(
            curve.kind,
            Some(crate::branch::BranchKind::CycleNeimarkSackers)
        );
        assert!(curve.points.len() > 10);
        let tau = 2.0 * std::f64::consts::PI;
        for (point, (beta1, beta2)) in curve
            .points
            .iter()
            .zip(parameters(&curve, ["beta1", "beta2"]))
        {
            let kappa = point.derived.get("kappa").unwrap();
            let b = beta2 - 1.5;
            let expected = if b < 0.0 {
                (tau * (-b).sqrt()).cos()
            } else {
                (tau * b.sqrt()).cosh()
            };
            assert!((beta1 + 0.1).abs() < 1e-8, "beta1 {beta1} at beta2 {beta2}");
            assert!(
                (kappa - expected).abs() < 1e-7 * expected.abs().max(1.0),
                "kappa {kappa} vs {expected}"
            );
        }
        let at = |kind: SpecialKind| {
            let s = curve
                .special_points
                .iter()
                .find(|s| s.kind == kind)
                .unwrap_or_else(|| panic!("no {kind}: {:?}", curve.special_points));
            let both = s.parameters.as_ref().unwrap();
            (both.get("beta1").unwrap(), both.get("beta2").unwrap())
        };
        let (b1, b2) = at(SpecialKind::R1);
        assert!(
            (b1 + 0.1).abs() < 1e-8 && (b2 - 1.5).abs() < 1e-7,
            "R1 at {b1}, {b2}"
        );
        let (b1, b2) = at(SpecialKind::LPNS);
        assert!(
            (b1 + 0.1).abs() < 1e-8 && (b2 - 2.0 * 0.1f64.sqrt()).abs() < 1e-7,
            "LPNS at {b1}, {b2}"
        );
    }

    /// The Bautin normal form in the coordinates `X = x`, `Y = y + 2 x^2` (`x, y` Bautin's):
    /// the same bifurcation set, with cycles far from circles.
    struct Sheared(crate::api::test_problems::Bautin);

    impl Problem for Sheared {
        fn info(&self) -> &ProblemInfo {
            &self.0 .0
        }
        fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
            let (u, v) = (x[0], x[1] - x[0] * x[0] * 2.0);
            let mut g = [S::from(0.0); 2];
            self.0.rhs(&[u, v], p, &mut g);
            f[0] = g[0];
            f[1] = g[1] + u * g[0] * 4.0;
        }
    }

    #[test]
    fn the_fold_curve_of_cycles_is_coordinate_free_on_an_adapted_mesh() {
        let problem = Sheared(bautin());
        let cycles = family(&problem, "beta1", (-0.5, 0.5), "H1");
        let curve = FromPoint::new(&problem, &cycles, "LPC1")
            .bounds(-2.0, 0.0)
            .bounds2(0.3, 2.0)
            .direction(Direction::Both)
            .curve("beta2")
            .unwrap();
        let points = parameters(&curve, ["beta1", "beta2"]);
        assert!(points.len() > 10);
        for &(beta1, beta2) in &points {
            assert!(
                (beta1 + beta2 * beta2 / 4.0).abs() < 1e-8,
                "beta1 {beta1}, beta2 {beta2}"
            );
        }
        // The mesh followed the cycles: the ends' meshes differ from the start's, and are
        // not uniform.
        let start = &cycles
            .special_point("LPC1")
            .unwrap()
            .profile
            .as_ref()
            .unwrap()
            .mesh;
        for end in [curve.points.first().unwrap(), curve.points.last().unwrap()] {
            let mesh = &end.profile.as_ref().unwrap().mesh;
            let moved = mesh
                .iter()
                .zip(start)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(moved > 1e-5, "{moved}");
            let widths: Vec<f64> = mesh.windows(2).map(|w| w[1] - w[0]).collect();
            let (lo, hi) = widths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &w| {
                (lo.min(w), hi.max(w))
            });
            assert!(hi > 1.1 * lo, "mesh widths from {lo} to {hi}");
        }
    }
}
