//! A family of cycles as a curve kind of the [tracer](crate::tracer), started at a Hopf
//! point or at a period doubling.
//!
//! Each step predicts along the unit tangent `(u', T', lambda')` and corrects with Newton
//! on the collocation equations, the phase condition `integral <u, v'> dt = 0` against
//! the predicted orbit `v`, and the arclength condition `<y - y_prev, tangent> = ds` in
//! the inner product `integral <u, v> dt + w_T T_a T_b + w_l lambda_a lambda_b` (AUTO's,
//! with the weights of [`CycleSettings`]). The new tangent solves the same Jacobian with
//! the arclength row as right-hand side; the monodromy matrix comes from that solve. Test
//! functions: the tangent's `lambda'` (LPC), `prod (mu + 1)` (PD), `prod (mu_i mu_j - 1)`
//! over the non-trivial multipliers (NS), and the rate of change of the amplitude (its
//! zero at no amplitude is the Hopf point that ends the family, see `ends`); a sign change
//! between two points is located by the tracer (Brent's method in the arclength from the
//! earlier point, each trial being a corrected cycle). No fold, period doubling or torus
//! bifurcation is read at a cycle without amplitude. A run that stops while the period
//! grows near a saddle says that it approaches a homoclinic orbit. The mesh is adapted to
//! the accepted cycles every `adapt_every` steps.

use crate::branch::{Branch, NamedValues, Point, Profile, SpecialKind, SpecialPoint};
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::input::{self, RunInputs};
use crate::problem::{DynProblem, ProblemInfo};
use crate::settings::{Direction, Settings};
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

use super::collocation::{Border, Discretisation, Time};
use super::doubling::period_doubled_start;
use super::ends::{
    has_no_amplitude, homoclinic_saddle, hopf_end, passes_through_zero_amplitude, shrink_test,
    HopfEnd,
};
use super::floquet::Multipliers;
use super::mesh::adapt_orbit;
use super::start::hopf_start;
use super::{CycleSettings, HopfPoint, PeriodDoublingPoint};

/// Continues the cycles born at `hopf` in the parameter `free` (the other parameters
/// fixed at `params`). Fails only when the run cannot start; a run that starts returns
/// the branch computed so far with the reason it stopped.
pub fn continue_cycles(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    hopf: &HopfPoint,
    settings: &Settings,
    cycle: &CycleSettings,
) -> Result<Branch, ContinuationError> {
    let n = problem.info().dim();
    if hopf.x.len() != n {
        return Err(ContinuationError::Dimension {
            what: "Hopf point state".into(),
            expected: n,
            found: hopf.x.len(),
        });
    }
    let disc = Discretisation::uniform(n, cycle.ntst, cycle.ncol);
    let mut tracer = Tracer::new(problem, params, free, hopf.parameter, disc, settings, cycle)?;
    let start = hopf_start(
        &mut tracer.eval,
        &tracer.disc,
        &hopf.x,
        hopf.parameter,
        hopf.frequency,
    )?;
    let start = tracer.start(start.y, start.tangent);
    let run = trace(&mut tracer, start, settings);
    Ok(assemble(&mut tracer, run))
}

/// Continues the period-doubled cycles born at the period-doubling point `pd` (a cycle
/// of a branch file with its profile) in the parameter `free`. The new branch has
/// `2 NTST` mesh intervals, the profile's mesh on each half period; `cycle.ntst` and
/// `cycle.ncol` are taken from the profile.
pub fn continue_period_doubled(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    pd: &PeriodDoublingPoint,
    settings: &Settings,
    cycle: &CycleSettings,
) -> Result<Branch, ContinuationError> {
    let n = problem.info().dim();
    let profile = &pd.profile;
    let ntst = profile.mesh.len().saturating_sub(1);
    let nodes = ntst * profile.ncol + 1;
    if ntst < 1
        || profile.ncol == 0
        || profile.x.len() != nodes
        || profile.x.iter().any(|x| x.len() != n)
    {
        return Err(ContinuationError::InconsistentProfile {
            mesh: profile.mesh.len(),
            ncol: profile.ncol,
            nodes: profile.x.len(),
            dim: n,
        });
    }
    let disc = Discretisation {
        n,
        mesh: profile.mesh.clone(),
        basis: super::basis::Basis::new(profile.ncol),
    };
    let doubled_settings = CycleSettings {
        ntst: 2 * ntst,
        ncol: profile.ncol,
        ..cycle.clone()
    };
    let mut tracer = Tracer::new(
        problem,
        params,
        free,
        pd.parameter,
        disc,
        settings,
        &doubled_settings,
    )?;
    let mut y = vec![0.0; tracer.disc.unknowns()];
    for (k, x) in profile.x.iter().enumerate() {
        y[k * n..(k + 1) * n].copy_from_slice(x);
    }
    y[tracer.disc.period_index()] = pd.period;
    y[tracer.disc.param_index()] = pd.parameter;
    let (doubled, y2, tangent) = period_doubled_start(&mut tracer.eval, &tracer.disc, &y)?;
    tracer.weights = doubled.node_weights();
    tracer.disc = doubled;
    let start = tracer.start(y2, tangent);
    let run = trace(&mut tracer, start, settings);
    Ok(assemble(&mut tracer, run))
}

/// A computed cycle with what the continuation needs about it.
#[derive(Clone, Debug)]
pub(crate) struct Cycle {
    y: Vec<f64>,
    mesh: Vec<f64>,
    tangent: Vec<f64>,
    multipliers: Option<Multipliers>,
}

/// A located special point: its kind, the cycle there and the test function's absolute
/// value at it, and at the end of the family the Hopf point it shrank onto.
pub(crate) struct Special {
    kind: SpecialKind,
    cycle: Cycle,
    residual: f64,
    hopf: Option<HopfEnd>,
}

/// Cycles of `x' = f(x, lambda)` by orthogonal collocation as a curve kind of the tracer.
pub(crate) struct Tracer<'a, P: ?Sized> {
    eval: Evaluator<'a, P>,
    disc: Discretisation,
    weights: Vec<f64>,
    /// Arclength weights of the period and the parameter.
    tail: [f64; 2],
    settings: &'a Settings,
    cycle: &'a CycleSettings,
}

/// The test functions of cycles, in the order of [`Tracer::test_value`], with the kind
/// of their zeros: fold (the tangent's parameter component), period doubling
/// (`prod (mu + 1)`), Neimark-Sacker (`prod (mu_i mu_j - 1)` over the non-trivial
/// multipliers) and the Hopf point that ends the family (the rate of change of the
/// amplitude, whose zeros at a finite amplitude are no special point).
const TESTS: [SpecialKind; 4] = [
    SpecialKind::LPC,
    SpecialKind::PD,
    SpecialKind::NS,
    SpecialKind::H,
];

impl<'a, P: DynProblem + ?Sized> Tracer<'a, P> {
    /// Checks the input and sets up the evaluator at `parameter`.
    fn new(
        problem: &'a P,
        params: &[f64],
        free: usize,
        parameter: f64,
        disc: Discretisation,
        settings: &'a Settings,
        cycle: &'a CycleSettings,
    ) -> Result<Self, ContinuationError> {
        let mut p = params.to_vec();
        if let Some(value) = p.get_mut(free) {
            *value = parameter;
        }
        let inputs = RunInputs {
            params: &p,
            free: &[free],
            state: None,
            settings,
            forced: false,
        };
        input::check(problem, &inputs)?;
        cycle.check()?;
        if settings.direction != Direction::Forward {
            return Err(ContinuationError::OneDirectionOnly {
                what: "a cycle family".into(),
            });
        }
        let weights = disc.node_weights();
        Ok(Tracer {
            eval: Evaluator::new(problem, &p, free),
            disc,
            weights,
            tail: [cycle.period_weight, cycle.parameter_weight],
            settings,
            cycle,
        })
    }

    fn arclength_border(&self, prev: &[f64], tangent: &[f64], ds: f64, y: &[f64]) -> Border {
        self.disc
            .arclength_border((&self.weights, self.tail), (prev, tangent, ds), y)
    }

    /// Newton from `prev + ds tangent` on the cycle with `<y - prev, tangent> = ds`.
    fn correct(&mut self, prev: &[f64], tangent: &[f64], ds: f64) -> Option<(Vec<f64>, usize)> {
        let mut y: Vec<f64> = prev.iter().zip(tangent).map(|(a, t)| a + ds * t).collect();
        let mut phase = Border {
            coefficients: self.disc.phase_coefficients(&y),
            rhs: 0.0,
        };
        let mut residual = vec![0.0; self.disc.unknowns() - 2];
        for iteration in 1..=self.settings.max_newton_iterations {
            phase.rhs = -dot(&phase.coefficients, &y);
            let arclength = self.arclength_border(prev, tangent, ds, &y);
            let system = self.disc.assemble(
                &mut self.eval,
                Time::Autonomous,
                &y,
                [&phase, &arclength],
                true,
            );
            let step = system.solve()?.x;
            for (a, d) in y.iter_mut().zip(&step) {
                *a += d;
            }
            let size = max_norm(&step);
            if !size.is_finite() {
                return None;
            }
            if size.min(size * size) <= self.settings.tolerance * (1.0 + max_norm(&y)) {
                self.disc
                    .residual(&mut self.eval, Time::Autonomous, &y, &mut residual);
                let borders = dot(&phase.coefficients, &y)
                    .abs()
                    .max(self.arclength_border(prev, tangent, ds, &y).rhs.abs());
                // The collocation residual is that of `u' = T f(u)`: divided by the period
                // (at least 1) it is the residual of `x' = f(x)` in the time of the flow,
                // which the tolerance bounds, however long the period.
                let (collocation, periodicity) = residual.split_at(residual.len() - self.disc.n);
                let period = y[self.disc.period_index()].abs().max(1.0);
                let size = (max_norm(collocation) / period).max(max_norm(periodicity));
                if size.max(borders) <= self.settings.residual_tolerance {
                    return Some((y, iteration));
                }
            }
        }
        None
    }

    /// The unit tangent at the cycle `y` (oriented along `previous`) and the multipliers.
    fn analyse(&mut self, y: &[f64], previous: &[f64]) -> Option<(Vec<f64>, Option<Multipliers>)> {
        let phase = Border {
            coefficients: self.disc.phase_coefficients(y),
            rhs: 0.0,
        };
        let mut arclength = self.arclength_border(previous, previous, 0.0, previous);
        arclength.rhs = 1.0;
        let system = self.disc.assemble(
            &mut self.eval,
            Time::Autonomous,
            y,
            [&phase, &arclength],
            false,
        );
        let solution = system.solve()?;
        let mut tangent = solution.x;
        let norm = self
            .disc
            .dot(&self.weights, self.tail, &tangent, &tangent)
            .sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        for t in &mut tangent {
            *t /= norm;
        }
        let multipliers = solution
            .monodromy
            .and_then(|m| Multipliers::from_monodromy(&m));
        Some((tangent, multipliers))
    }

    /// A corrected and analysed cycle at arclength `ds` from `from`.
    fn step(&mut self, from: &Cycle, ds: f64) -> Option<(Cycle, usize)> {
        let (y, iterations) = self.correct(&from.y, &from.tangent, ds)?;
        let (tangent, multipliers) = self.analyse(&y, &from.tangent)?;
        Some((
            Cycle {
                y,
                mesh: self.disc.mesh.clone(),
                tangent,
                multipliers,
            },
            iterations,
        ))
    }

    /// The start cycle `y0` with its unit tangent `tangent0` and its multipliers (from
    /// the Jacobian bordered by the start's own tangent: the start may be a Hopf point,
    /// where the tangent solve of a step is singular).
    fn start(&mut self, y0: Vec<f64>, tangent0: Vec<f64>) -> Cycle {
        let phase = Border {
            coefficients: self.disc.phase_coefficients(&tangent0),
            rhs: 0.0,
        };
        let arclength = self.arclength_border(&y0, &tangent0, 0.0, &y0);
        let multipliers = self
            .disc
            .assemble(
                &mut self.eval,
                Time::Autonomous,
                &y0,
                [&phase, &arclength],
                false,
            )
            .monodromy()
            .and_then(|m| Multipliers::from_monodromy(&m));
        Cycle {
            y: y0,
            mesh: self.disc.mesh.clone(),
            tangent: tangent0,
            multipliers,
        }
    }

    /// The stationary "cycle" at the Hopf point `end` (every node the equilibrium, period
    /// `2 pi / omega`), with the tangent `tangent`: where a family that shrinks ends.
    fn stationary(&mut self, end: &HopfEnd, tangent: &[f64]) -> Cycle {
        let n = self.disc.n;
        let mut y = vec![0.0; self.disc.unknowns()];
        for k in 0..self.disc.nodes() {
            y[k * n..(k + 1) * n].copy_from_slice(&end.x);
        }
        y[self.disc.period_index()] = 2.0 * std::f64::consts::PI / end.frequency;
        y[self.disc.param_index()] = end.parameter;
        let mut cycle = self.start(y, tangent.to_vec());
        cycle.tangent = tangent.to_vec();
        cycle
    }

    /// Adapts the mesh to the cycle `c` and carries `c` and its tangent over.
    fn adapt(&mut self, c: &mut Cycle) -> Result<(), String> {
        self.weights = adapt_orbit(&mut self.disc, self.tail, &mut c.y, &mut c.tangent)?;
        c.mesh = self.disc.mesh.clone();
        Ok(())
    }

    /// The derived quantities of a cycle with its discretisation (see
    /// [`cycle_quantities`]).
    fn describe(&self, c: &Cycle) -> (Discretisation, NamedValues) {
        let disc = Discretisation {
            n: self.disc.n,
            mesh: c.mesh.clone(),
            basis: self.disc.basis.clone(),
        };
        let mut p = self.eval.parameters().to_vec();
        p[self.eval.free()] = c.y[disc.param_index()];
        let values = cycle_quantities(self.eval.problem(), &p, &disc, &c.y);
        (disc, values)
    }

    /// Names of the derived quantities of a cycle (see [`cycle_quantities`]).
    fn derived_names(&self) -> Vec<String> {
        cycle_quantity_names(self.eval.problem().info())
    }
}

/// The derived quantities of the cycle `y` on `disc` at the parameters `params`: the
/// largest and smallest value of every variable and derived quantity along the orbit,
/// and its L2 norm, named by [`cycle_quantity_names`].
pub(crate) fn cycle_quantities<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    disc: &Discretisation,
    y: &[f64],
) -> NamedValues {
    let info = problem.info();
    let n = info.dim();
    let nd = info.derived.len();
    let (max, min) = extremes(disc, y, nd, &mut |u: &[f64], out: &mut [f64]| {
        problem.derived(u, params, out)
    });
    let mut values = Vec::with_capacity(2 * (n + nd) + 1);
    for v in 0..n + nd {
        values.push(max[v]);
        values.push(min[v]);
    }
    values.push(l2_norm(disc, y));
    NamedValues::from_names(&cycle_quantity_names(info), &values)
}

/// Names of the derived quantities of a cycle: `max_V` and `min_V` of every variable and
/// derived quantity `V`, then `l2_norm`.
pub(crate) fn cycle_quantity_names(info: &ProblemInfo) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for v in info.variables.iter().chain(&info.derived) {
        names.push(format!("max_{v}"));
        names.push(format!("min_{v}"));
    }
    names.push("l2_norm".into());
    names
}

impl<P: DynProblem + ?Sized> CurveSystem for Tracer<'_, P> {
    type Point = Cycle;
    type Special = Special;

    fn unknowns<'p>(&self, point: &'p Cycle) -> &'p [f64] {
        &point.y
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Cycle) -> &'p mut [f64] {
        &mut point.y
    }

    fn state<'p>(&self, point: &'p Cycle) -> &'p [f64] {
        &point.y[..self.disc.period_index()]
    }

    fn step(&mut self, from: &Cycle, ds: f64, _detail: Detail) -> Option<(Cycle, usize)> {
        // One solve gives the tangent and the multipliers together: every step is full.
        self.step(from, ds)
    }

    fn tangent_cosine(&self, a: &Cycle, b: &Cycle) -> f64 {
        self.disc
            .dot(&self.weights, self.tail, &a.tangent, &b.tangent)
    }

    fn distance(&self, a: &Cycle, b: &Cycle) -> f64 {
        let d: Vec<f64> = a.y.iter().zip(&b.y).map(|(x, y)| y - x).collect();
        self.disc.dot(&self.weights, self.tail, &d, &d).sqrt()
    }

    fn reversed(&self, point: &Cycle) -> Cycle {
        Cycle {
            tangent: point.tangent.iter().map(|t| -t).collect(),
            ..point.clone()
        }
    }

    fn limits(&self) -> Vec<Limit> {
        vec![
            Limit {
                component: self.disc.param_index(),
                min: self.settings.param_min,
                max: self.settings.param_max,
                stop: |bound| Stop::ParameterBound {
                    bound,
                    first_of_two: false,
                },
            },
            Limit {
                component: self.disc.period_index(),
                min: f64::NEG_INFINITY,
                max: self.cycle.max_period,
                stop: |bound| Stop::PeriodBound { bound },
            },
        ]
    }

    fn test_count(&self) -> usize {
        TESTS.len()
    }

    fn test_value(&self, test: usize, c: &Cycle) -> Option<f64> {
        match TESTS[test] {
            SpecialKind::LPC => Some(c.tangent[self.disc.param_index()]),
            SpecialKind::PD => c.multipliers.as_ref().map(|m| m.period_doubling_test()),
            SpecialKind::NS => c.multipliers.as_ref().and_then(|m| m.neimark_sacker_test()),
            _ => Some(shrink_test(&self.disc, &self.weights, &c.y, &c.tangent)),
        }
    }

    fn test_trusted(&self, test: usize, c: &Cycle) -> bool {
        match TESTS[test] {
            // A family along which the parameter does not move (a linear centre) has a
            // parameter component that is rounding noise: no fold is read from it.
            SpecialKind::LPC => c.tangent[self.disc.param_index()].abs() > FOLD_TEST_NOISE,
            // The start at a Hopf point has no amplitude: the test's sign is noise there.
            SpecialKind::H => !has_no_amplitude(&self.disc, &self.weights, &c.y),
            _ => trusted(c),
        }
    }

    fn special(&mut self, crossing: Crossing<Cycle>) -> Option<Special> {
        let kind = TESTS[crossing.test];
        let [a, b] = &crossing.ends;
        if kind == SpecialKind::H {
            // A zero at a finite amplitude is an extremum of the amplitude, no end.
            let end = hopf_end(
                &mut self.eval,
                &self.disc,
                &self.weights,
                [&a.y, &b.y],
                self.settings,
            )?;
            let cycle = self.stationary(&end, &crossing.point.tangent);
            return Some(Special {
                kind,
                cycle,
                residual: end.residual,
                hopf: Some(end),
            });
        }
        // Through the Hopf point the tangent's parameter component and the multipliers
        // change sign by the family's symmetry, not at a bifurcation of cycles.
        if !crossing.located || passes_through_zero_amplitude(&self.disc, &self.weights, &a.y, &b.y)
        {
            return None;
        }
        let residual = self.test_value(crossing.test, &crossing.point)?.abs();
        let genuine = crossing
            .point
            .multipliers
            .as_ref()
            .is_some_and(|m| match kind {
                // Not a neutral saddle cycle (real mu_i mu_j = 1).
                SpecialKind::NS => m.has_unit_complex_pair(EVENT_MULTIPLIER_TOLERANCE),
                // Not a sign change through a pole (a huge real multiplier changing sign).
                SpecialKind::PD => m.has_multiplier_near(-1.0, EVENT_MULTIPLIER_TOLERANCE),
                _ => true,
            });
        genuine.then_some(Special {
            kind,
            cycle: crossing.point,
            residual,
            hopf: None,
        })
    }

    fn special_kind(&self, special: &Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, cycle: Cycle, residual: f64) -> Special {
        Special {
            kind: SpecialKind::UZ,
            cycle,
            residual,
            hopf: None,
        }
    }

    fn ends_curve(&self, special: &Special) -> Option<(Stop, Cycle)> {
        let end = special.hopf.as_ref()?;
        let stop = Stop::HopfPoint {
            parameter: end.parameter,
            x: end.x.clone(),
            frequency: end.frequency,
        };
        Some((stop, special.cycle.clone()))
    }

    fn explain_stop(&mut self, last: &Cycle, stop: Stop) -> Stop {
        let ran_out = matches!(
            stop,
            Stop::StepUnderflow { .. }
                | Stop::MeshAdaptation { .. }
                | Stop::StepLimit { .. }
                | Stop::PeriodBound { .. }
        );
        let period = self.disc.period_index();
        // The tangent points the way the run went: its period component says whether the
        // period grew.
        if !(ran_out && last.tangent[period] > 0.0) || last.mesh != self.disc.mesh {
            return stop;
        }
        match homoclinic_saddle(&mut self.eval, &self.disc, &last.y, self.settings) {
            Some(saddle) => Stop::HomoclinicApproach {
                saddle,
                parameter: last.y[self.disc.param_index()],
                period: last.y[period],
                stopped_by: Box::new(stop),
            },
            None => stop,
        }
    }

    fn parameter_component(&self, _i: usize) -> usize {
        self.disc.param_index()
    }

    fn accept(&mut self, point: &mut Cycle, steps: usize) -> Result<(), Stop> {
        if self.cycle.adapt_every > 0 && steps % self.cycle.adapt_every == 0 {
            self.adapt(point)
                .map_err(|cause| Stop::MeshAdaptation { cause })?;
        }
        Ok(())
    }

    fn detects_closed_curves(&self) -> bool {
        // The unknowns are node values on a mesh that adapts: a distance between cycles on
        // different meshes says nothing.
        false
    }

    fn header(&self) -> Header {
        let mut settings = self.settings.to_json();
        settings["cycles"] = self.cycle.to_json();
        Header::new(
            self.eval.problem().info(),
            self.eval.parameters(),
            &[self.eval.free()],
            self.derived_names(),
            settings,
        )
    }

    fn record(&mut self, c: &Cycle, index: usize, last: bool) -> Point {
        let (disc, derived) = self.describe(c);
        let unstable = c.multipliers.as_ref().map_or(0, |m| m.unstable());
        let store_profile = index % self.cycle.profile_every == 0 || last;
        Point {
            index,
            parameter: c.y[disc.param_index()],
            x: c.y[..disc.n].to_vec(),
            derived,
            stable: trusted(c) && unstable == 0,
            unstable,
            period: Some(c.y[disc.period_index()]),
            multipliers: c.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: store_profile.then(|| profile(&disc, &c.y)),
            trivial_multiplier_error: c.multipliers.as_ref().and_then(|m| m.trivial_error()),
            multipliers_trusted: Some(trusted(c)),
            ..Point::default()
        }
    }

    fn record_special(&mut self, s: &Special, index: usize, label: String) -> SpecialPoint {
        let c = &s.cycle;
        let (disc, derived) = self.describe(c);
        let mut at = (c.y[disc.param_index()], c.y[..disc.n].to_vec());
        let (mut frequency, mut eigenvalues) = (None, Vec::new());
        if let Some(end) = &s.hopf {
            at = (end.parameter, end.x.clone());
            frequency = Some(end.frequency);
            eigenvalues = end.eigenvalues.iter().map(|e| [e.re, e.im]).collect();
        }
        SpecialPoint {
            frequency,
            eigenvalues,
            derived,
            period: Some(c.y[disc.period_index()]),
            multipliers: c.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: Some(profile(&disc, &c.y)),
            trivial_multiplier_error: c.multipliers.as_ref().and_then(|m| m.trivial_error()),
            multipliers_trusted: Some(trusted(c)),
            ..SpecialPoint::new(s.kind, label, index, at, s.residual)
        }
    }
}

/// The orbit `y` on the mesh of `disc`, as a branch file stores it.
pub(crate) fn profile(disc: &Discretisation, y: &[f64]) -> Profile {
    let n = disc.n;
    Profile {
        ncol: disc.ncol(),
        mesh: disc.mesh.clone(),
        t: (0..disc.nodes()).map(|k| disc.node_time(k)).collect(),
        x: (0..disc.nodes())
            .map(|k| y[k * n..(k + 1) * n].to_vec())
            .collect(),
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Multipliers count as accurate while the trivial one is within this of 1. Beyond it
/// the discretised variational equation itself has lost the trivial multiplier (seen on
/// cycles close to a homoclinic orbit, at NTST 60 and 150 alike, while the periodic QR
/// algorithm computes the discrete multipliers to rounding): PD and NS are not detected
/// and the cycle is not reported stable. Every point records the error
/// (`trivial_multiplier_error`) and the verdict (`multipliers_trusted`).
pub const MULTIPLIER_TRUST: f64 = 1e-3;

fn trusted(c: &Cycle) -> bool {
    c.multipliers
        .as_ref()
        .and_then(|m| m.trivial_error())
        .is_some_and(|e| e < MULTIPLIER_TRUST)
}

/// Below this the tangent's parameter component (of a unit tangent) is rounding noise.
pub(crate) const FOLD_TEST_NOISE: f64 = 1e-10;

/// A located PD (NS) point must have a multiplier within this of -1 (a complex pair this
/// close to the unit circle); otherwise the test function changed sign some other way.
pub(crate) const EVENT_MULTIPLIER_TOLERANCE: f64 = 1e-6;

/// Samples per mesh interval for the maxima and minima of the profile.
const EXTREMA_SAMPLES: usize = 32;

/// Largest and smallest value of each state component, then of each of the `nd` derived
/// quantities (`derived(u, out)`), along the piecewise polynomial, sampled at
/// `EXTREMA_SAMPLES` points per interval.
pub(crate) fn extremes(
    disc: &Discretisation,
    y: &[f64],
    nd: usize,
    derived: &mut dyn FnMut(&[f64], &mut [f64]),
) -> (Vec<f64>, Vec<f64>) {
    let n = disc.n;
    let mut max = vec![f64::NEG_INFINITY; n + nd];
    let mut min = vec![f64::INFINITY; n + nd];
    let mut u = vec![0.0; n + nd];
    for j in 0..disc.ntst() {
        for s in 0..EXTREMA_SAMPLES {
            let t = disc.mesh[j]
                + (disc.mesh[j + 1] - disc.mesh[j]) * s as f64 / EXTREMA_SAMPLES as f64;
            let (state, out) = u.split_at_mut(n);
            disc.state_at(y, t, state);
            derived(state, out);
            for c in 0..n + nd {
                max[c] = max[c].max(u[c]);
                min[c] = min[c].min(u[c]);
            }
        }
    }
    (max, min)
}

/// `sqrt(integral_0^1 |u(t)|^2 dt)` by Gauss quadrature on each interval (AUTO's L2 norm).
fn l2_norm(disc: &Discretisation, y: &[f64]) -> f64 {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let mut sum = 0.0;
    for j in 0..disc.ntst() {
        let h = disc.mesh[j + 1] - disc.mesh[j];
        for k in 0..m {
            let values = &disc.basis.values[k * q..(k + 1) * q];
            let mut norm2 = 0.0;
            for c in 0..n {
                let u: f64 = (0..q).map(|i| values[i] * y[(j * m + i) * n + c]).sum();
                norm2 += u * u;
            }
            sum += h * disc.basis.gauss_weights[k] * norm2;
        }
    }
    sum.sqrt()
}
