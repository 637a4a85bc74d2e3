//! The pseudo-arclength continuation of a cycle family from a Hopf point.
//!
//! Each step predicts along the unit tangent `(u', T', lambda')` and corrects with Newton
//! on the collocation equations, the phase condition `integral <u, v'> dt = 0` against
//! the predicted orbit `v`, and the arclength condition `<y - y_prev, tangent> = ds` in
//! the inner product `integral <u, v> dt + T_a T_b + lambda_a lambda_b` (AUTO's). The
//! new tangent solves the same Jacobian with the arclength row as right-hand side; the
//! monodromy matrix comes from that solve. Test functions: the tangent's `lambda'` (LPC),
//! `prod (mu + 1)` (PD), `prod (mu_i mu_j - 1)` over the non-trivial multipliers (NS); a
//! sign change between two points is located by Brent's method in the arclength from
//! the earlier point, each trial being a corrected cycle.

use crate::branch::{
    Branch, Labeler, NamedValues, Point, Profile, SpecialKind, SpecialPoint, Termination,
    BRANCH_SCHEMA,
};
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::events::brent;
use crate::problem::DynProblem;
use crate::settings::{Direction, Settings};
use crate::stepsize::{Rejection, StepSize};

use super::collocation::{Border, Discretisation};
use super::doubling::period_doubled_start;
use super::floquet::Multipliers;
use super::mesh::{adapted_mesh, interpolate};
use super::start::hopf_start;
use super::{CycleSettings, HopfPoint, PeriodDoublingPoint};

/// Continues the cycles born at `hopf` in the parameter `free` (the other parameters
/// fixed at `params`). Fails only when the run cannot start; a run that starts returns
/// the branch computed so far with the reason it stopped.
pub fn continue_cycles<P: DynProblem + ?Sized>(
    problem: &P,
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
    )
    .map_err(ContinuationError::InvalidInput)?;
    let run = tracer.run(start.y, start.tangent);
    Ok(tracer.assemble(run))
}

/// Continues the period-doubled cycles born at the period-doubling point `pd` (a cycle
/// of a branch file with its profile) in the parameter `free`. The new branch has
/// `2 NTST` mesh intervals, the profile's mesh on each half period; `cycle.ntst` and
/// `cycle.ncol` are taken from the profile.
pub fn continue_period_doubled<P: DynProblem + ?Sized>(
    problem: &P,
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
        return Err(ContinuationError::InvalidInput(format!(
            "the period-doubling profile is inconsistent: {} mesh points, {} collocation points, {} nodes of a {n}-dimensional state",
            profile.mesh.len(),
            profile.ncol,
            profile.x.len()
        )));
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
    let (doubled, y2, tangent) = period_doubled_start(&mut tracer.eval, &tracer.disc, &y)
        .map_err(ContinuationError::InvalidInput)?;
    tracer.weights = doubled.node_weights();
    tracer.disc = doubled;
    let run = tracer.run(y2, tangent);
    Ok(tracer.assemble(run))
}

/// A computed cycle with what the continuation needs about it.
#[derive(Clone, Debug)]
struct Cycle {
    y: Vec<f64>,
    mesh: Vec<f64>,
    tangent: Vec<f64>,
    multipliers: Option<Multipliers>,
}

/// A located special point.
struct Special {
    kind: SpecialKind,
    index: usize,
    cycle: Cycle,
    residual: f64,
}

struct Run {
    cycles: Vec<Cycle>,
    specials: Vec<Special>,
    reason: String,
}

struct Tracer<'a, P: ?Sized> {
    eval: Evaluator<'a, P>,
    disc: Discretisation,
    weights: Vec<f64>,
    settings: &'a Settings,
    cycle: &'a CycleSettings,
}

/// A test function changing sign between two cycles.
#[derive(Clone, Copy)]
enum Test {
    Fold,
    PeriodDoubling,
    NeimarkSacker,
    Parameter(f64),
    Period(f64),
}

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
        let info = problem.info();
        if params.len() != info.parameters.len() {
            return Err(ContinuationError::Dimension {
                what: "parameter vector".into(),
                expected: info.parameters.len(),
                found: params.len(),
            });
        }
        if free >= params.len() {
            return Err(ContinuationError::InvalidInput(format!(
                "free parameter index {free} is out of range"
            )));
        }
        settings
            .validate()
            .and_then(|_| cycle.validate())
            .map_err(ContinuationError::InvalidInput)?;
        if settings.direction != Direction::Forward {
            return Err(ContinuationError::InvalidInput(
                "a cycle family leaves its start point in one direction only; use direction forward"
                    .into(),
            ));
        }
        let mut p = params.to_vec();
        p[free] = parameter;
        problem
            .validate(&p)
            .map_err(ContinuationError::InvalidInput)?;
        let weights = disc.node_weights();
        Ok(Tracer {
            eval: Evaluator::new(problem, &p, free),
            disc,
            weights,
            settings,
            cycle,
        })
    }

    fn arclength_border(&self, prev: &[f64], tangent: &[f64], ds: f64, y: &[f64]) -> Border {
        let n = self.disc.n;
        let mut coefficients = tangent.to_vec();
        for (k, w) in self.weights.iter().enumerate() {
            for c in &mut coefficients[k * n..(k + 1) * n] {
                *c *= w;
            }
        }
        let value: f64 = coefficients
            .iter()
            .zip(y.iter().zip(prev))
            .map(|(c, (a, b))| c * (a - b))
            .sum();
        Border {
            coefficients,
            rhs: ds - value,
        }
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
            let system = self
                .disc
                .assemble(&mut self.eval, &y, [&phase, &arclength], true);
            let step = system.solve()?.x;
            for (a, d) in y.iter_mut().zip(&step) {
                *a += d;
            }
            let size = max_norm(&step);
            if !size.is_finite() {
                return None;
            }
            if size.min(size * size) <= self.settings.tolerance * (1.0 + max_norm(&y)) {
                self.disc.residual(&mut self.eval, &y, &mut residual);
                let borders = dot(&phase.coefficients, &y)
                    .abs()
                    .max(self.arclength_border(prev, tangent, ds, &y).rhs.abs());
                if max_norm(&residual).max(borders) <= self.settings.residual_tolerance {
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
        let system = self
            .disc
            .assemble(&mut self.eval, y, [&phase, &arclength], false);
        let solution = system.solve()?;
        let mut tangent = solution.x;
        let norm = self.disc.dot(&self.weights, &tangent, &tangent).sqrt();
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

    fn test(&self, test: Test, c: &Cycle) -> Option<f64> {
        let d = &self.disc;
        match test {
            Test::Fold => Some(c.tangent[d.param_index()]),
            Test::PeriodDoubling => c.multipliers.as_ref().map(|m| m.period_doubling_test()),
            Test::NeimarkSacker => c.multipliers.as_ref().and_then(|m| m.neimark_sacker_test()),
            Test::Parameter(bound) => Some(c.y[d.param_index()] - bound),
            Test::Period(bound) => Some(c.y[d.period_index()] - bound),
        }
    }

    /// The cycle between `a` and `b = step(a, ds)` where `test` vanishes, the test's
    /// absolute value there and its arclength from `a`.
    fn locate(&mut self, test: Test, a: &Cycle, b: &Cycle, ds: f64) -> Option<(Cycle, f64, f64)> {
        let (fa, fb) = (self.test(test, a)?, self.test(test, b)?);
        let tol = self.settings.event_tolerance * ds.abs();
        let s = brent(
            |s| {
                let (c, _) = self.step(a, s)?;
                self.test(test, &c)
            },
            0.0,
            ds,
            fa,
            fb,
            tol,
            60,
        )?;
        let (c, _) = self.step(a, s)?;
        let value = self.test(test, &c)?;
        Some((c, value.abs(), s))
    }

    fn run(&mut self, y0: Vec<f64>, tangent0: Vec<f64>) -> Run {
        let settings = self.settings;
        let stationary = {
            let phase = Border {
                coefficients: self.disc.phase_coefficients(&tangent0),
                rhs: 0.0,
            };
            let arclength = self.arclength_border(&y0, &tangent0, 0.0, &y0);
            self.disc
                .assemble(&mut self.eval, &y0, [&phase, &arclength], false)
                .monodromy()
                .and_then(|m| Multipliers::from_monodromy(&m))
        };
        let mut cycles = vec![Cycle {
            y: y0,
            mesh: self.disc.mesh.clone(),
            tangent: tangent0,
            multipliers: stationary,
        }];
        let mut specials: Vec<Special> = Vec::new();
        let mut step = StepSize::new(settings);
        let mut steps = 0;
        let reason = loop {
            if steps >= settings.max_steps {
                break format!("maximum number of steps ({}) reached", settings.max_steps);
            }
            let prev = cycles.last().expect("the start is a cycle").clone();
            let ds = step.get();
            let outcome = match self.step(&prev, ds) {
                Some((next, iterations)) => {
                    let cos = self.disc.dot(&self.weights, &prev.tangent, &next.tangent);
                    let angle = cos.clamp(-1.0, 1.0).acos();
                    if step.accepts(angle) {
                        Ok((next, iterations, angle))
                    } else {
                        Err(Rejection::Turn(angle))
                    }
                }
                None => Err(Rejection::Newton),
            };
            let (next, iterations, angle) = match outcome {
                Ok(accepted) => accepted,
                Err(rejection) => match step.halve(rejection) {
                    Ok(()) => continue,
                    Err(why) => {
                        break format!(
                            "{why} at {} = {}, period {}",
                            self.parameter_name(),
                            prev.y[self.disc.param_index()],
                            prev.y[self.disc.period_index()],
                        )
                    }
                },
            };
            steps += 1;
            let index = cycles.len() - 1;
            // Bounds: locate the crossing and end there.
            let lambda = next.y[self.disc.param_index()];
            let period = next.y[self.disc.period_index()];
            let bound = if lambda > settings.param_max {
                Some((
                    Test::Parameter(settings.param_max),
                    "parameter bound reached".to_string(),
                ))
            } else if lambda < settings.param_min {
                Some((
                    Test::Parameter(settings.param_min),
                    "parameter bound reached".to_string(),
                ))
            } else if period > self.cycle.max_period {
                Some((
                    Test::Period(self.cycle.max_period),
                    format!("period bound {} reached", self.cycle.max_period),
                ))
            } else {
                None
            };
            if let Some((test, why)) = bound {
                if let Some((end, _, s_end)) = self.locate(test, &prev, &next, ds) {
                    self.detect(&prev, &end, s_end, index, &mut specials);
                    cycles.push(end);
                    break why;
                }
                break format!("{why}; the crossing could not be located");
            }
            if max_norm(&next.y[..self.disc.period_index()]) > settings.state_bound {
                break format!("state bound {} exceeded", settings.state_bound);
            }
            self.detect(&prev, &next, ds, index, &mut specials);
            cycles.push(next);
            step.adapt(iterations, angle);
            if self.cycle.adapt_every > 0 && steps % self.cycle.adapt_every == 0 {
                if let Err(e) = self.adapt(cycles.last_mut().expect("just pushed")) {
                    break e;
                }
            }
        };
        Run {
            cycles,
            specials,
            reason,
        }
    }

    /// Detects and locates LPC, PD and NS between `a` and `b = step(a, ds)`.
    fn detect(&mut self, a: &Cycle, b: &Cycle, ds: f64, index: usize, specials: &mut Vec<Special>) {
        let mut found = Vec::new();
        for (test, kind) in [
            (Test::Fold, SpecialKind::LPC),
            (Test::PeriodDoubling, SpecialKind::PD),
            (Test::NeimarkSacker, SpecialKind::NS),
        ] {
            let (Some(fa), Some(fb)) = (self.test(test, a), self.test(test, b)) else {
                continue;
            };
            if kind != SpecialKind::LPC && !(trusted(a) && trusted(b)) {
                continue;
            }
            if fa == 0.0 || fb == 0.0 || fa.signum() == fb.signum() {
                continue;
            }
            let Some((cycle, residual, s)) = self.locate(test, a, b, ds) else {
                continue;
            };
            let genuine = cycle.multipliers.as_ref().is_some_and(|m| match kind {
                // Not a neutral saddle cycle (real mu_i mu_j = 1).
                SpecialKind::NS => m.has_unit_complex_pair(EVENT_MULTIPLIER_TOLERANCE),
                // Not a sign change through a pole (a huge real multiplier changing sign).
                SpecialKind::PD => m.has_multiplier_near(-1.0, EVENT_MULTIPLIER_TOLERANCE),
                _ => true,
            });
            if !genuine {
                continue;
            }
            found.push((
                s,
                Special {
                    kind,
                    index,
                    cycle,
                    residual,
                },
            ));
        }
        found.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(std::cmp::Ordering::Equal));
        specials.extend(found.into_iter().map(|(_, s)| s));
    }

    /// Adapts the mesh to the cycle `c` and carries `c` and its tangent over.
    fn adapt(&mut self, c: &mut Cycle) -> Result<(), String> {
        let mesh = adapted_mesh(&self.disc, &c.y)?;
        let y = interpolate(&self.disc, &c.y, &mesh);
        let mut tangent = interpolate(&self.disc, &c.tangent, &mesh);
        self.disc.mesh = mesh;
        self.weights = self.disc.node_weights();
        let norm = self.disc.dot(&self.weights, &tangent, &tangent).sqrt();
        for t in &mut tangent {
            *t /= norm;
        }
        c.y = y;
        c.tangent = tangent;
        c.mesh = self.disc.mesh.clone();
        Ok(())
    }

    fn parameter_name(&self) -> String {
        let info = self.eval.problem().info();
        info.parameters[self.eval.free()].name.clone()
    }

    /// The branch file of a run.
    fn assemble(&mut self, run: Run) -> Branch {
        let info = self.eval.problem().info().clone();
        let n = info.dim();
        let mut derived_names: Vec<String> = Vec::new();
        for v in info.variables.iter().chain(&info.derived) {
            derived_names.push(format!("max_{v}"));
            derived_names.push(format!("min_{v}"));
        }
        derived_names.push("l2_norm".into());
        let problem = self.eval.problem();
        let (base, free) = (self.eval.parameters().to_vec(), self.eval.free());
        derived_names.push("trivial_multiplier_error".into());
        let basis = self.disc.basis.clone();
        let last = run.cycles.len() - 1;
        let describe = |c: &Cycle| {
            let disc = Discretisation {
                n,
                mesh: c.mesh.clone(),
                basis: basis.clone(),
            };
            let mut values = Vec::with_capacity(derived_names.len());
            let mut p = base.clone();
            p[free] = c.y[disc.param_index()];
            let nd = info.derived.len();
            let (max, min) = extremes(&disc, &c.y, nd, &mut |u: &[f64], out: &mut [f64]| {
                problem.derived(u, &p, out)
            });
            for v in 0..n + nd {
                values.push(max[v]);
                values.push(min[v]);
            }
            values.push(l2_norm(&disc, &c.y));
            let mut derived = NamedValues::from_names(&derived_names, &values);
            // Omitted (JSON has no NaN) when the multipliers could not be computed.
            if let Some(m) = &c.multipliers {
                derived
                    .0
                    .push((derived_names[values.len()].clone(), m.trivial_error()));
            }
            (disc, derived)
        };
        let profile = |disc: &Discretisation, y: &[f64]| Profile {
            ncol: disc.ncol(),
            mesh: disc.mesh.clone(),
            t: (0..disc.nodes()).map(|k| disc.node_time(k)).collect(),
            x: (0..disc.nodes())
                .map(|k| y[k * n..(k + 1) * n].to_vec())
                .collect(),
        };
        let points = run
            .cycles
            .iter()
            .enumerate()
            .map(|(index, c)| {
                let (disc, derived) = describe(c);
                let unstable = c.multipliers.as_ref().map_or(0, |m| m.unstable());
                Point {
                    index,
                    parameter: c.y[disc.param_index()],
                    x: c.y[..n].to_vec(),
                    derived,
                    stable: trusted(c) && unstable == 0,
                    unstable,
                    eigenvalues: Vec::new(),
                    parameters: None,
                    period: Some(c.y[disc.period_index()]),
                    multipliers: c.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
                    profile: (index % self.cycle.profile_every == 0 || index == last)
                        .then(|| profile(&disc, &c.y)),
                }
            })
            .collect();
        let mut labels = Labeler::default();
        let special_points = run
            .specials
            .iter()
            .map(|s| {
                let (disc, derived) = describe(&s.cycle);
                SpecialPoint {
                    kind: s.kind,
                    label: labels.next(s.kind),
                    index: s.index,
                    parameter: s.cycle.y[disc.param_index()],
                    x: s.cycle.y[..n].to_vec(),
                    derived,
                    residual: s.residual,
                    normal_form: NamedValues::default(),
                    frequency: None,
                    eigenvalues: Vec::new(),
                    parameters: None,
                    period: Some(s.cycle.y[disc.period_index()]),
                    multipliers: s
                        .cycle
                        .multipliers
                        .as_ref()
                        .map_or(Vec::new(), |m| m.pairs()),
                    profile: Some(profile(&disc, &s.cycle.y)),
                }
            })
            .collect();
        let params = self.eval.parameters().to_vec();
        let mut settings = self.settings.to_json();
        settings["cycles"] = self.cycle.to_json();
        Branch {
            schema: BRANCH_SCHEMA.into(),
            problem: info.name.clone(),
            variables: info.variables.clone(),
            derived: derived_names,
            parameters: NamedValues(
                info.parameters
                    .iter()
                    .zip(params)
                    .map(|(p, v)| (p.name.clone(), v))
                    .collect(),
            ),
            continuation_parameter: info.parameters[self.eval.free()].name.clone(),
            continuation_parameters: None,
            settings,
            points,
            special_points,
            termination: Termination {
                reason: run.reason,
                steps: run.cycles.len() - 1,
            },
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Multipliers count as accurate while the trivial one is within this of 1. Beyond it
/// the discretised variational equation itself has lost the trivial multiplier (seen on
/// cycles close to a homoclinic orbit, at NTST 60 and 150 alike, while the periodic QR
/// algorithm computes the discrete multipliers to rounding): PD and NS are not detected
/// and the cycle is not reported stable. The error is in every point's
/// `trivial_multiplier_error`.
const MULTIPLIER_TRUST: f64 = 1e-3;

fn trusted(c: &Cycle) -> bool {
    c.multipliers
        .as_ref()
        .is_some_and(|m| m.trivial_error() < MULTIPLIER_TRUST)
}

/// A located PD (NS) point must have a multiplier within this of -1 (a complex pair this
/// close to the unit circle); otherwise the test function changed sign some other way.
const EVENT_MULTIPLIER_TOLERANCE: f64 = 1e-6;

/// Samples per mesh interval for the maxima and minima of the profile.
const EXTREMA_SAMPLES: usize = 32;

/// Largest and smallest value of each state component, then of each of the `nd` derived
/// quantities (`derived(u, out)`), along the piecewise polynomial, sampled at
/// `EXTREMA_SAMPLES` points per interval.
fn extremes(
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
