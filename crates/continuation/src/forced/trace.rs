//! The forced response as a curve kind of the [tracer](crate::tracer).
//!
//! The unknowns are those of a cycle, `(u, T, lambda)`: the node values of the orbit on
//! `[0, 1]`, the period and the parameter. In place of the cycles' phase condition the
//! first bordering row is `T - T(lambda) = 0` (coefficients `1` at `T`, `-T'(lambda)` at
//! `lambda`): the forcing fixes both the period and the phase. Each step predicts along
//! the unit tangent and corrects by Newton with the arclength row as the second border;
//! the tangent solves the same Jacobian with the arclength row along the previous
//! tangent as right-hand side, and its condensation gives the monodromy matrix. None of
//! the multipliers is trivial: all `n` count for stability. Test functions as for cycles:
//! the tangent's `lambda'` (LPC), `Re prod (mu + 1)` (PD), `Re prod (mu_i mu_j - 1)`
//! (NS).

use crate::branch::{Branch, BranchKind, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::corrector::max_norm;
use crate::cycles::collocation::{Border, Discretisation, Time};
use crate::cycles::floquet::Multipliers;
use crate::cycles::mesh::adapt_orbit;
use crate::cycles::trace::profile;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

use super::start::{integrated_response, sampled_response};
use super::{detection, harmonics};
use super::{ForcedSettings, Initial, START_NEWTON_ITERATIONS};

/// Arclength weights of the period and the parameter of a forced response: both count
/// fully (the period is the forcing's, a function of the parameter, so it cannot grow
/// without the parameter moving as cycle periods do near a homoclinic orbit).
const ARCLENGTH_TAIL: [f64; 2] = [1.0, 1.0];

/// Continues by collocation the response of the forced problem of `eval` (checked by
/// [`super::continue_forced`]) whose forcing period at the start is `period`, from the
/// first response `initial` gives.
pub(super) fn continue_collocation<P: DynProblem + ?Sized>(
    eval: Evaluator<'_, P>,
    period: f64,
    initial: Initial,
    settings: &Settings,
    forced: &ForcedSettings,
) -> Result<Branch, ContinuationError> {
    let info = eval.problem().info();
    let lambda = eval.parameters()[eval.free()];
    let disc =
        Discretisation::uniform(info.dim(), forced.collocation.ntst, forced.collocation.ncol);
    let y = match initial {
        Initial::Integrate(x0) => {
            integrated_response(&eval, &disc, x0, (lambda, period), forced.transient_periods)?
        }
        Initial::Orbit(orbit) => sampled_response(&disc, orbit, (lambda, period)),
    };
    let weights = disc.node_weights();
    let mut response = Response {
        eval,
        disc,
        weights,
        settings,
        forced,
    };
    let start = response.start(y, matches!(initial, Initial::Orbit(_)))?;
    let run = trace(&mut response, start, settings);
    Ok(assemble(&mut response, run))
}

/// A computed response with what the continuation needs about it.
#[derive(Clone, Debug)]
pub(crate) struct Orbit {
    y: Vec<f64>,
    mesh: Vec<f64>,
    tangent: Vec<f64>,
    multipliers: Option<Multipliers>,
}

/// A located special point: its kind, the response there and the test function's
/// absolute value at it.
pub(crate) struct Special {
    kind: SpecialKind,
    orbit: Orbit,
    residual: f64,
}

/// Forced responses by orthogonal collocation as a curve kind of the tracer.
pub(crate) struct Response<'a, P: ?Sized> {
    eval: Evaluator<'a, P>,
    disc: Discretisation,
    weights: Vec<f64>,
    settings: &'a Settings,
    forced: &'a ForcedSettings,
}

impl<P: DynProblem + ?Sized> Response<'_, P> {
    /// The row `T - T(lambda) = 0` at `y`: with `newton`, its right-hand side is minus
    /// its residual, otherwise zero. `None` where the forcing period is not positive and
    /// finite.
    fn period_border(&mut self, y: &[f64], newton: bool) -> Option<Border> {
        let (pi, li) = (self.disc.period_index(), self.disc.param_index());
        let (period, slope) = self.eval.forcing_period(y[li])?;
        if !(period.is_finite() && period > 0.0 && slope.is_finite()) {
            return None;
        }
        let mut coefficients = vec![0.0; self.disc.unknowns()];
        coefficients[pi] = 1.0;
        coefficients[li] = -slope;
        let rhs = if newton { period - y[pi] } else { 0.0 };
        Some(Border { coefficients, rhs })
    }

    /// Newton from `y` on the collocation equations, the period row and the row
    /// `second` gives at each iterate; the converged unknowns and the iterations taken.
    fn newton(
        &mut self,
        mut y: Vec<f64>,
        second: &dyn Fn(&Discretisation, &[f64]) -> Border,
        iterations: usize,
    ) -> Option<(Vec<f64>, usize)> {
        let mut residual = vec![0.0; self.disc.unknowns() - 2];
        for iteration in 1..=iterations {
            let period = self.period_border(&y, true)?;
            let other = second(&self.disc, &y);
            let step = self
                .disc
                .assemble(&mut self.eval, Time::Forced, &y, [&period, &other], true)
                .solve()?
                .x;
            for (a, d) in y.iter_mut().zip(&step) {
                *a += d;
            }
            let size = max_norm(&step);
            if !size.is_finite() {
                return None;
            }
            if size.min(size * size) <= self.settings.tolerance * (1.0 + max_norm(&y)) {
                self.disc
                    .residual(&mut self.eval, Time::Forced, &y, &mut residual);
                let borders = self
                    .period_border(&y, true)?
                    .rhs
                    .abs()
                    .max(second(&self.disc, &y).rhs.abs());
                if max_norm(&residual).max(borders) <= self.settings.residual_tolerance {
                    return Some((y, iteration));
                }
            }
        }
        None
    }

    /// The unit tangent at `y` with the Jacobian bordered by `second` (right-hand side
    /// 1 in that row), and the multipliers.
    fn analyse(&mut self, y: &[f64], second: &Border) -> Option<(Vec<f64>, Option<Multipliers>)> {
        let period = self.period_border(y, false)?;
        let solution = self
            .disc
            .assemble(&mut self.eval, Time::Forced, y, [&period, second], false)
            .solve()?;
        let mut tangent = solution.x;
        let norm = self
            .disc
            .dot(&self.weights, ARCLENGTH_TAIL, &tangent, &tangent)
            .sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        for t in &mut tangent {
            *t /= norm;
        }
        let multipliers = solution
            .monodromy
            .and_then(|m| Multipliers::without_trivial(&m));
        Some((tangent, multipliers))
    }

    /// The first response: the integrated (or, with `given`, the given) orbit `y0`
    /// corrected at its parameter, with its unit tangent oriented so that the parameter
    /// increases. A given orbit that does not converge at its parameter is corrected
    /// once more with the parameter free, on the hyperplane through `y0` normal to the
    /// curve's direction at `y0` (the null vector of the Jacobian there): a slow-flow
    /// fold starts a response whose own fold lies `O(eps)` away in the parameter and the
    /// amplitude, where no response may exist at the fold's parameter, while that
    /// hyperplane crosses the curve near its fold.
    fn start(&mut self, y0: Vec<f64>, given: bool) -> Result<Orbit, ContinuationError> {
        let li = self.disc.param_index();
        let lambda = y0[li];
        let unknowns = self.disc.unknowns();
        let fixed = move |_: &Discretisation, y: &[f64]| {
            let mut coefficients = vec![0.0; unknowns];
            coefficients[li] = 1.0;
            Border {
                coefficients,
                rhs: lambda - y[li],
            }
        };
        let corrected = match self.newton(y0.clone(), &fixed, START_NEWTON_ITERATIONS) {
            Some((y, _)) => Some((fixed(&self.disc, &y), y)),
            None if given => self.fold_start(&y0),
            None => None,
        };
        let Some((mut along, y)) = corrected else {
            let mut residual = vec![0.0; unknowns - 2];
            self.disc
                .residual(&mut self.eval, Time::Forced, &y0, &mut residual);
            let residual = max_norm(&residual);
            return Err(if given {
                ContinuationError::ForcedOrbitNotConverged { residual }
            } else {
                ContinuationError::ForcedStartNotConverged {
                    periods: self.forced.transient_periods,
                    residual,
                }
            });
        };
        along.rhs = 1.0;
        let (mut tangent, multipliers) = self
            .analyse(&y, &along)
            .ok_or(ContinuationError::SingularStart)?;
        if tangent[li] < 0.0 {
            tangent.iter_mut().for_each(|t| *t = -*t);
        }
        Ok(Orbit {
            y,
            mesh: self.disc.mesh.clone(),
            tangent,
            multipliers,
        })
    }

    /// The start of [`start`](Self::start) with the parameter free: the curve's direction
    /// at `y0` (the Jacobian bordered by the orbit's own shape, `y0` without period and
    /// parameter), then Newton on the hyperplane through `y0` normal to it. The row of
    /// that hyperplane and the corrected orbit, or `None`.
    fn fold_start(&mut self, y0: &[f64]) -> Option<(Border, Vec<f64>)> {
        let mut shape = y0.to_vec();
        shape[self.disc.period_index()..].fill(0.0);
        let mut size =
            self.disc
                .arclength_border((&self.weights, ARCLENGTH_TAIL), (y0, &shape, 0.0), y0);
        size.rhs = 1.0;
        let (direction, _) = self.analyse(y0, &size)?;
        let weights = self.weights.clone();
        let normal = |disc: &Discretisation, y: &[f64]| {
            disc.arclength_border((&weights, ARCLENGTH_TAIL), (y0, &direction, 0.0), y)
        };
        let (y, _) = self.newton(y0.to_vec(), &normal, START_NEWTON_ITERATIONS)?;
        Some((normal(&self.disc, &y), y))
    }

    /// A corrected and analysed response at arclength `ds` from `from`.
    fn step(&mut self, from: &Orbit, ds: f64) -> Option<(Orbit, usize)> {
        let guess: Vec<f64> = from
            .y
            .iter()
            .zip(&from.tangent)
            .map(|(a, t)| a + ds * t)
            .collect();
        let weights = self.weights.clone();
        let arclength = |disc: &Discretisation, y: &[f64]| {
            disc.arclength_border((&weights, ARCLENGTH_TAIL), (&from.y, &from.tangent, ds), y)
        };
        let (y, iterations) =
            self.newton(guess, &arclength, self.settings.max_newton_iterations)?;
        let mut along = self.disc.arclength_border(
            (&self.weights, ARCLENGTH_TAIL),
            (&from.tangent, &from.tangent, 0.0),
            &from.tangent,
        );
        along.rhs = 1.0;
        let (tangent, multipliers) = self.analyse(&y, &along)?;
        Some((
            Orbit {
                y,
                mesh: self.disc.mesh.clone(),
                tangent,
                multipliers,
            },
            iterations,
        ))
    }

    /// The discretisation an orbit was computed on.
    fn disc_of(&self, o: &Orbit) -> Discretisation {
        Discretisation {
            n: self.disc.n,
            mesh: o.mesh.clone(),
            basis: self.disc.basis.clone(),
        }
    }

    /// The derived quantities of an orbit with its discretisation.
    fn describe(&self, o: &Orbit) -> (Discretisation, NamedValues) {
        let disc = self.disc_of(o);
        let problem = self.eval.problem();
        let declared = problem.response_harmonics();
        let values = harmonics::describe(&disc, &o.y, declared);
        let names = harmonics::names(&problem.info().variables, declared);
        (disc, NamedValues::from_names(&names, &values))
    }
}

impl<P: DynProblem + ?Sized> CurveSystem for Response<'_, P> {
    type Point = Orbit;
    type Special = Special;

    fn unknowns<'p>(&self, point: &'p Orbit) -> &'p [f64] {
        &point.y
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Orbit) -> &'p mut [f64] {
        &mut point.y
    }

    fn state<'p>(&self, point: &'p Orbit) -> &'p [f64] {
        &point.y[..self.disc.period_index()]
    }

    fn step(&mut self, from: &Orbit, ds: f64, _detail: Detail) -> Option<(Orbit, usize)> {
        // One solve gives the tangent and the multipliers together: every step is full.
        self.step(from, ds)
    }

    fn consistent_step(&self, from: &Orbit, to: &Orbit) -> bool {
        let li = self.disc.param_index();
        !detection::unexplained_stability_change(
            (from.tangent[li], from.multipliers.as_ref()),
            (to.tangent[li], to.multipliers.as_ref()),
        )
    }

    fn tangent_cosine(&self, a: &Orbit, b: &Orbit) -> f64 {
        self.disc
            .dot(&self.weights, ARCLENGTH_TAIL, &a.tangent, &b.tangent)
    }

    fn distance(&self, a: &Orbit, b: &Orbit) -> f64 {
        let d: Vec<f64> = a.y.iter().zip(&b.y).map(|(x, y)| y - x).collect();
        self.disc.dot(&self.weights, ARCLENGTH_TAIL, &d, &d).sqrt()
    }

    fn reversed(&self, point: &Orbit) -> Orbit {
        Orbit {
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
                max: self.forced.collocation.max_period,
                stop: |bound| Stop::PeriodBound { bound },
            },
        ]
    }

    fn test_count(&self) -> usize {
        detection::TESTS.len()
    }

    fn test_value(&self, test: usize, o: &Orbit) -> Option<f64> {
        let slope = o.tangent[self.disc.param_index()];
        detection::value(test, slope, o.multipliers.as_ref())
    }

    fn test_trusted(&self, test: usize, o: &Orbit) -> bool {
        let slope = o.tangent[self.disc.param_index()];
        detection::trusted(test, slope, o.multipliers.as_ref())
    }

    fn special(&mut self, crossing: Crossing<Orbit>) -> Option<Special> {
        if !crossing.located {
            return None;
        }
        let residual = self.test_value(crossing.test, &crossing.point)?.abs();
        let genuine = detection::genuine(crossing.test, crossing.point.multipliers.as_ref());
        genuine.then_some(Special {
            kind: detection::TESTS[crossing.test],
            orbit: crossing.point,
            residual,
        })
    }

    fn special_kind(&self, special: &Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, orbit: Orbit, residual: f64) -> Special {
        Special {
            kind: SpecialKind::UZ,
            orbit,
            residual,
        }
    }

    fn parameter_component(&self, _i: usize) -> usize {
        self.disc.param_index()
    }

    fn accept(&mut self, point: &mut Orbit, steps: usize) -> Result<(), Stop> {
        let every = self.forced.collocation.adapt_every;
        if every > 0 && steps % every == 0 {
            self.weights = adapt_orbit(
                &mut self.disc,
                ARCLENGTH_TAIL,
                &mut point.y,
                &mut point.tangent,
            )
            .map_err(|cause| Stop::MeshAdaptation { cause })?;
            point.mesh = self.disc.mesh.clone();
        }
        Ok(())
    }

    fn restart(&mut self, start: &Orbit) {
        // The backward half may have adapted the mesh: the forward half starts on the
        // start's own.
        self.disc.mesh = start.mesh.clone();
        self.weights = self.disc.node_weights();
    }

    fn detects_closed_curves(&self) -> bool {
        // Node values on one fixed mesh are comparable; on a mesh that adapts, a distance
        // between orbits on different meshes says nothing.
        self.forced.collocation.adapt_every == 0
    }

    fn header(&self) -> Header {
        let mut settings = self.settings.to_json();
        settings["forced"] = self.forced.to_json();
        let info = self.eval.problem().info();
        Header {
            kind: Some(BranchKind::Forced),
            ..Header::new(
                info,
                self.eval.parameters(),
                &[self.eval.free()],
                harmonics::names(&info.variables, self.eval.problem().response_harmonics()),
                settings,
            )
        }
    }

    fn record(&mut self, o: &Orbit, index: usize, last: bool) -> Point {
        let (disc, derived) = self.describe(o);
        let unstable = o.multipliers.as_ref().map_or(0, |m| m.unstable());
        let store_profile = index % self.forced.collocation.profile_every == 0 || last;
        Point {
            index,
            parameter: o.y[disc.param_index()],
            x: o.y[..disc.n].to_vec(),
            derived,
            stable: o.multipliers.is_some() && unstable == 0,
            unstable,
            period: Some(o.y[disc.period_index()]),
            multipliers: o.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: store_profile.then(|| profile(&disc, &o.y)),
            ..Point::default()
        }
    }

    fn record_special(&mut self, s: &Special, index: usize, label: String) -> SpecialPoint {
        let o = &s.orbit;
        let (disc, derived) = self.describe(o);
        let at = (o.y[disc.param_index()], o.y[..disc.n].to_vec());
        SpecialPoint {
            derived,
            period: Some(o.y[disc.period_index()]),
            multipliers: o.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: Some(profile(&disc, &o.y)),
            ..SpecialPoint::new(s.kind, label, index, at, s.residual)
        }
    }
}
