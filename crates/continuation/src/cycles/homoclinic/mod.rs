//! Homoclinic orbits to a saddle in two parameters, as a curve kind of the
//! [tracer](crate::tracer) (HomCont's and MATCONT's formulation, Champneys, Kuznetsov and
//! Sandstede 1996; Beyn 1990).
//!
//! The orbit is computed on a truncated interval of fixed length `2T`, time rescaled to
//! `t in [0, 1]`: `u' = 2T f(u, p1, p2)` collocated as a cycle is
//! ([`super::collocation`]). A point is `y = (u, x0, p1, p2)`: the node values of the
//! orbit, the saddle and the two parameters. Its equations are the collocation equations,
//! `f(x0, p) = 0`, the projection boundary conditions (`u(0) - x0` in the unstable
//! subspace and `u(1) - x0` in the stable subspace of `f_x(x0)`, as orthogonality to the
//! bases of the left stable and left unstable subspaces, see `saddle`), the integral phase
//! condition `integral <u - u_prev, u_prev'> dt = 0` against the previous point's orbit
//! (the truncated problem is nearly invariant under time shifts) and the pseudo-arclength
//! condition: a one-dimensional solution set in `(p1, p2)`. The start (`start`) cuts a
//! long-period cycle of a family near the saddle. The truncation error of the
//! parameters decays like `exp(-2 mu T)` with `mu` the leading rates of the saddle.
//!
//! The Newton matrix (`equations`) is assembled as a sparse matrix and factored by faer's
//! sparse LU as for the curves of cycle bifurcations; its entries are exact (dual numbers)
//! except for the derivative of the subspace bases, taken by central differences of the
//! spectral projectors (see `saddle`; without it the null vector was 0.17 rad off the curve
//! where the orbit's ends lie 1.5e-3 from the half car's saddle, and the steps collapsed).
//! The mesh is adapted to the orbit at the start (uniform before it) and then every
//! `adapt_every` steps of the cycle settings, as a cycle family's is: far along a curve the
//! orbit changes its shape, and on a mesh kept from the start the half car's curve was off
//! by 1.4 in `sigma1` with 20 intervals.
//!
//! Codimension-two points: the neutral saddle (`NSS`; `NSF`, `NFF` where one or both
//! leading eigenvalues are complex pairs), where the saddle quantity (the leading unstable
//! and stable eigenvalues' real parts added) vanishes, located by the tracer, and the
//! saddle-node homoclinic point (`SNH`), where `det f_x(x0)` changes sign (a real
//! eigenvalue through zero), located and the curve's end. The curve also ends
//! with a typed reason where the saddle nears non-hyperbolicity otherwise (a complex
//! pair nears the imaginary axis: a Hopf point of the saddle; a step across it is
//! refused) and where the orbit's ends leave the saddle's neighbourhood.

mod bogdanov_takens;
mod equations;
mod saddle;
mod start;

pub use bogdanov_takens::continue_homoclinic_from_bogdanov_takens;
pub use start::LongPeriodCycle;

use nalgebra::DMatrix;

use crate::branch::{Branch, BranchKind, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::codim2::eval2::Eval2;
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::input::{self, RunInputs};
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

use super::collocation::Discretisation;
use super::mesh::{adapted_open_mesh, interpolate};
use super::sparse_system::SparseSolver;
use super::trace::{cycle_quantities, cycle_quantity_names, profile};
use super::CycleSettings;
use saddle::Saddle;

/// The curve ends where the smallest `|Re lambda|` of the saddle falls below this
/// fraction of its largest `|lambda|`.
pub const HYPERBOLICITY: f64 = 1e-4;

/// The codimension-two points of the curve, in the order of its test functions: the
/// neutral saddle (the saddle quantity) and the saddle-node homoclinic point (`det
/// f_x(x0)`).
const TESTS: [SpecialKind; 2] = [SpecialKind::NSS, SpecialKind::SNH];

/// Mesh adaptations at the start, each followed by a correction on the new mesh.
const START_ADAPTATIONS: usize = 3;

/// The curve ends where an end of the orbit lies farther from the saddle than this many
/// times the start's distance.
pub const ENDS_LEAVE: f64 = 100.0;

/// Continues the homoclinic orbit to a saddle that the long-period cycle `start` (of a
/// family in the parameter `free[0]`) lies near, in `free[0]` and `free[1]` (the second
/// bounded by `bounds2`). Fails when the cycle has no saddle near it or the truncated
/// orbit cannot be corrected.
pub fn continue_homoclinic(
    problem: &dyn DynProblem,
    params: &[f64],
    free: [usize; 2],
    start: &LongPeriodCycle,
    settings: &Settings,
    cycle: &CycleSettings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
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
    let truncated = start::truncate(problem, &p, free, start, settings, cycle)?;
    let n = truncated.disc.n;
    let weights = truncated.disc.node_weights();
    let mut curve = Curve {
        problem,
        params: p,
        free,
        eval: Eval2::new(problem, params, free[0], free[1]),
        disc: truncated.disc,
        weights,
        time: truncated.time,
        settings,
        cycle,
        bounds2,
        solver: SparseSolver::default(),
        ends_bound: ENDS_LEAVE * truncated.end_distance,
    };
    let y0 = truncated.y;
    let nodes = curve.nodes();
    let p2 = nodes + n + 1;
    let mut fixed = vec![0.0; y0.len()];
    fixed[p2] = 1.0;
    let value = y0[p2];
    let reference = y0.clone();
    let not_converged = || ContinuationError::StartNotConverged {
        iterations: settings.max_newton_iterations,
        residual: f64::NAN,
    };
    let (mut y0, _, _) = curve
        .newton(y0, &reference, &fixed, &|y| y[p2] - value)
        .ok_or_else(not_converged)?;
    // The mesh adapted to the corrected orbit, which is corrected again on it.
    for _ in 0..START_ADAPTATIONS {
        let mesh =
            adapted_open_mesh(&curve.disc, &y0).map_err(|_| ContinuationError::SingularStart)?;
        let mut y = interpolate(&curve.disc, &y0, &mesh);
        y[nodes..].copy_from_slice(&y0[nodes..]);
        curve.disc.mesh = mesh;
        curve.weights = curve.disc.node_weights();
        let reference = y.clone();
        y0 = curve
            .newton(y, &reference, &fixed, &|y| y[p2] - value)
            .ok_or_else(not_converged)?
            .0;
    }
    let mut t0 = curve
        .tangent(&y0, &y0, &fixed)
        .ok_or(ContinuationError::SingularStart)?;
    // Forward: the first parameter increases (the second where the curve is tangent to
    // p1 = const).
    let lead = if t0[nodes + n].abs() > 1e-8 {
        t0[nodes + n]
    } else {
        t0[p2]
    };
    if lead < 0.0 {
        t0.iter_mut().for_each(|t| *t = -*t);
    }
    let saddle = curve
        .saddle_at(&y0)
        .ok_or(ContinuationError::SingularStart)?;
    let start = HomoclinicPoint {
        y: y0,
        mesh: curve.disc.mesh.clone(),
        tangent: t0,
        saddle,
    };
    let run = trace(&mut curve, start, settings);
    Ok(assemble(&mut curve, run))
}

/// A corrected point of the curve with its unit tangent and its saddle.
#[derive(Clone, Debug)]
pub(crate) struct HomoclinicPoint {
    y: Vec<f64>,
    /// The mesh the orbit's node values are on.
    mesh: Vec<f64>,
    tangent: Vec<f64>,
    saddle: Saddle,
}

/// A located neutral saddle or user point on the curve.
pub(crate) struct Special {
    kind: SpecialKind,
    point: HomoclinicPoint,
    residual: f64,
}

/// The curve kind: the problem with both parameters free, the fixed mesh and time.
struct Curve<'a> {
    problem: &'a dyn DynProblem,
    params: Vec<f64>,
    free: [usize; 2],
    eval: Eval2<'a, dyn DynProblem + 'a>,
    disc: Discretisation,
    weights: Vec<f64>,
    /// The length `2T` of the truncated interval.
    time: f64,
    settings: &'a Settings,
    cycle: &'a CycleSettings,
    bounds2: (f64, f64),
    solver: SparseSolver,
    /// The largest distance of the orbit's ends from the saddle before the curve ends.
    ends_bound: f64,
}

impl Curve<'_> {
    /// Number of node unknowns `(N m + 1) n`.
    fn nodes(&self) -> usize {
        self.disc.nodes() * self.disc.n
    }

    /// `<a, b>`: `integral <u_a, u_b> dt + <x0_a, x0_b> + w_p (p1 p1 + p2 p2)`.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        self.weighted(a).iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// The coefficients of `<., t>`.
    fn weighted(&self, t: &[f64]) -> Vec<f64> {
        let (n, nodes) = (self.disc.n, self.nodes());
        let mut c = t.to_vec();
        for (k, w) in self.weights.iter().enumerate() {
            c[k * n..(k + 1) * n].iter_mut().for_each(|x| *x *= w);
        }
        for x in &mut c[nodes + n..] {
            *x *= self.cycle.parameter_weight;
        }
        c
    }

    /// The discretisation of `point`'s orbit (its own mesh).
    fn disc_of(&self, point: &HomoclinicPoint) -> Discretisation {
        Discretisation {
            n: self.disc.n,
            mesh: point.mesh.clone(),
            basis: self.disc.basis.clone(),
        }
    }

    /// Adapts the mesh to `point`'s orbit, carries the orbit and the unit tangent over (the
    /// saddle and the parameters are not node values) and corrects the orbit on the new mesh.
    fn adapt(&mut self, point: &mut HomoclinicPoint) -> Result<(), String> {
        let nodes = self.nodes();
        let mesh = adapted_open_mesh(&self.disc, &point.y)?;
        let carry = |v: &[f64]| {
            let mut w = interpolate(&self.disc, v, &mesh);
            w[nodes..].copy_from_slice(&v[nodes..]);
            w
        };
        let interpolated = carry(&point.y);
        point.tangent = carry(&point.tangent);
        self.disc.mesh = mesh.clone();
        point.mesh = mesh;
        self.weights = self.disc.node_weights();
        let norm = self.dot(&point.tangent, &point.tangent).sqrt();
        point.tangent.iter_mut().for_each(|t| *t /= norm);
        // Corrected on the new mesh with the second parameter fixed: the point recorded and
        // the next step's start then solve the new mesh's equations, not an interpolation.
        let p2 = nodes + self.disc.n + 1;
        let mut fixed = vec![0.0; interpolated.len()];
        fixed[p2] = 1.0;
        let value = interpolated[p2];
        let (y, saddle, _) = self
            .newton(interpolated.clone(), &interpolated, &fixed, &|y| {
                y[p2] - value
            })
            .ok_or("Newton failed on the adapted mesh")?;
        point.y = y;
        point.saddle = saddle;
        Ok(())
    }

    /// The saddle `f_x(x0)` of the point `y`.
    fn saddle_at(&mut self, y: &[f64]) -> Option<Saddle> {
        let (n, nodes) = (self.disc.n, self.nodes());
        let mut f = vec![0.0; n];
        let mut jac = DMatrix::zeros(n, n + 2);
        self.eval.jacobian(&y[nodes..], &mut f, &mut jac);
        Saddle::of(&jac.columns(0, n).into_owned())
    }

    /// Newton from `y` on the curve's equations, the phase condition against `reference`
    /// and the last row `last . dy` with the last equation's value `last_value(y)`.
    /// Returns the point, its saddle and the iterations taken.
    fn newton(
        &mut self,
        mut y: Vec<f64>,
        reference: &[f64],
        last: &[f64],
        last_value: &dyn Fn(&[f64]) -> f64,
    ) -> Option<(Vec<f64>, Saddle, usize)> {
        let mut step = f64::INFINITY;
        for iteration in 0..=self.settings.max_newton_iterations {
            let system = equations::linearise(
                &mut self.eval,
                &self.disc,
                self.time,
                &y,
                reference,
                last,
                last_value(&y),
            )?;
            let converged = step.min(step * step) <= self.settings.tolerance * (1.0 + max_norm(&y))
                && system.size.max(last_value(&y).abs()) <= self.settings.residual_tolerance;
            if converged {
                return Some((y, system.saddle, iteration));
            }
            if iteration == self.settings.max_newton_iterations
                || !self.solver.factor(system.matrix)
            {
                return None;
            }
            let mut d: Vec<f64> = system.residual.iter().map(|r| -r).collect();
            if !self.solver.solve(&mut d) {
                return None;
            }
            for (a, b) in y.iter_mut().zip(&d) {
                *a += b;
            }
            step = max_norm(&d);
        }
        None
    }

    /// The unit tangent at `y` (phase condition against `reference`) with `<t, orient> =
    /// 1` for the row `orient`.
    fn tangent(&mut self, y: &[f64], reference: &[f64], orient: &[f64]) -> Option<Vec<f64>> {
        let system = equations::linearise(
            &mut self.eval,
            &self.disc,
            self.time,
            y,
            reference,
            orient,
            0.0,
        )?;
        if !self.solver.factor(system.matrix) {
            return None;
        }
        let mut t = vec![0.0; y.len()];
        t[y.len() - 1] = 1.0;
        if !self.solver.solve(&mut t) {
            return None;
        }
        let norm = self.dot(&t, &t).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        t.iter_mut().for_each(|x| *x /= norm);
        Some(t)
    }

    /// The parameters at the curve point `y`.
    fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let at = self.nodes() + self.disc.n;
        let mut p = self.params.clone();
        p[self.free[0]] = y[at];
        p[self.free[1]] = y[at + 1];
        p
    }

    fn both_parameters(&self, y: &[f64]) -> NamedValues {
        let info = self.problem.info();
        let at = self.nodes() + self.disc.n;
        NamedValues(vec![
            (info.parameters[self.free[0]].name.clone(), y[at]),
            (info.parameters[self.free[1]].name.clone(), y[at + 1]),
        ])
    }

    /// The larger distance (max-norm) of the orbit's two ends from the saddle.
    fn end_distance(&self, y: &[f64]) -> f64 {
        let (n, nodes) = (self.disc.n, self.nodes());
        let x0 = &y[nodes..nodes + n];
        [0, nodes - n]
            .iter()
            .map(|&k| {
                max_norm(
                    &y[k..k + n]
                        .iter()
                        .zip(x0)
                        .map(|(u, s)| u - s)
                        .collect::<Vec<_>>(),
                )
            })
            .fold(0.0, f64::max)
    }

    /// The orbit's derived quantities (as a cycle's), the saddle quantity and the ends'
    /// distance from the saddle.
    fn quantities(&self, point: &HomoclinicPoint) -> NamedValues {
        let y = &point.y;
        let disc = self.disc_of(point);
        let mut values = cycle_quantities(self.problem, &self.parameters_at(y), &disc, y);
        values
            .0
            .push(("saddle_quantity".into(), point.saddle.saddle_quantity()));
        values.0.push(("end_distance".into(), self.end_distance(y)));
        values
    }

    fn eigenvalues(point: &HomoclinicPoint) -> Vec<[f64; 2]> {
        point
            .saddle
            .eigenvalues
            .iter()
            .map(|l| [l.re, l.im])
            .collect()
    }
}

impl CurveSystem for Curve<'_> {
    type Point = HomoclinicPoint;
    type Special = Special;

    fn unknowns<'p>(&self, point: &'p HomoclinicPoint) -> &'p [f64] {
        &point.y
    }

    fn unknowns_mut<'p>(&self, point: &'p mut HomoclinicPoint) -> &'p mut [f64] {
        &mut point.y
    }

    fn state<'p>(&self, point: &'p HomoclinicPoint) -> &'p [f64] {
        &point.y[..self.nodes() + self.disc.n]
    }

    fn step(
        &mut self,
        from: &HomoclinicPoint,
        ds: f64,
        _detail: Detail,
    ) -> Option<(HomoclinicPoint, usize)> {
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
        let (y, saddle, iterations) = self.newton(y, &from.y, &arclength, &residual)?;
        // A complex pair across the imaginary axis changes the boundary conditions with
        // no test function changing sign: such a step is refused (the curve then ends at
        // the hyperbolicity bound).
        let same_determinant_sign = saddle.determinant() * from.saddle.determinant() > 0.0;
        if saddle.split() != from.saddle.split() && same_determinant_sign {
            return None;
        }
        let tangent = self.tangent(&y, &from.y, &arclength)?;
        let mesh = self.disc.mesh.clone();
        Some((
            HomoclinicPoint {
                y,
                mesh,
                tangent,
                saddle,
            },
            iterations.max(1),
        ))
    }

    fn tangent_cosine(&self, a: &HomoclinicPoint, b: &HomoclinicPoint) -> f64 {
        self.dot(&a.tangent, &b.tangent)
    }

    fn distance(&self, a: &HomoclinicPoint, b: &HomoclinicPoint) -> f64 {
        let d: Vec<f64> = a.y.iter().zip(&b.y).map(|(x, y)| y - x).collect();
        self.dot(&d, &d).sqrt()
    }

    fn reversed(&self, point: &HomoclinicPoint) -> HomoclinicPoint {
        HomoclinicPoint {
            tangent: point.tangent.iter().map(|t| -t).collect(),
            ..point.clone()
        }
    }

    fn limits(&self) -> Vec<Limit> {
        let at = self.nodes() + self.disc.n;
        vec![
            Limit {
                component: at,
                min: self.settings.param_min,
                max: self.settings.param_max,
                stop: |bound| Stop::ParameterBound {
                    bound,
                    first_of_two: true,
                },
            },
            Limit {
                component: at + 1,
                min: self.bounds2.0,
                max: self.bounds2.1,
                stop: |bound| Stop::SecondParameterBound { bound },
            },
        ]
    }

    fn test_count(&self) -> usize {
        TESTS.len()
    }

    fn test_value(&self, test: usize, point: &HomoclinicPoint) -> Option<f64> {
        Some(match TESTS[test] {
            SpecialKind::NSS => point.saddle.saddle_quantity(),
            _ => point.saddle.determinant(),
        })
    }

    fn special(&mut self, crossing: Crossing<HomoclinicPoint>) -> Option<Special> {
        let kind = TESTS[crossing.test];
        // A neutral saddle is reported where it is located; the curve ends at a
        // saddle-node homoclinic point even where it is not.
        if !crossing.located && kind == SpecialKind::NSS {
            return None;
        }
        let residual = self.test_value(crossing.test, &crossing.point)?.abs();
        let kind = if kind == SpecialKind::NSS {
            crossing.point.saddle.neutral_kind()
        } else {
            kind
        };
        Some(Special {
            kind,
            point: crossing.point,
            residual,
        })
    }

    fn ends_curve(&self, special: &Special) -> Option<(Stop, HomoclinicPoint)> {
        (special.kind == SpecialKind::SNH).then(|| {
            (
                Stop::SaddleNotHyperbolic {
                    hyperbolicity: special.point.saddle.hyperbolicity(),
                    bound: HYPERBOLICITY,
                },
                special.point.clone(),
            )
        })
    }

    fn special_kind(&self, special: &Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, point: HomoclinicPoint, residual: f64) -> Special {
        Special {
            kind: SpecialKind::UZ,
            point,
            residual,
        }
    }

    fn parameter_component(&self, i: usize) -> usize {
        self.nodes() + self.disc.n + i
    }

    fn accept(&mut self, point: &mut HomoclinicPoint, steps: usize) -> Result<(), Stop> {
        let hyperbolicity = point.saddle.hyperbolicity();
        if hyperbolicity < HYPERBOLICITY {
            return Err(Stop::SaddleNotHyperbolic {
                hyperbolicity,
                bound: HYPERBOLICITY,
            });
        }
        let distance = self.end_distance(&point.y);
        if distance > self.ends_bound {
            return Err(Stop::HomoclinicEndsLeft {
                distance,
                bound: self.ends_bound,
            });
        }
        if self.cycle.adapt_every > 0 && steps % self.cycle.adapt_every == 0 {
            self.adapt(point)
                .map_err(|cause| Stop::MeshAdaptation { cause })?;
        }
        Ok(())
    }

    fn restart(&mut self, start: &HomoclinicPoint) {
        self.disc.mesh = start.mesh.clone();
        self.weights = self.disc.node_weights();
    }

    fn detects_closed_curves(&self) -> bool {
        false
    }

    fn header(&self) -> Header {
        let mut settings = self.settings.to_json();
        settings["cycles"] = self.cycle.to_json();
        settings["truncation_time"] = serde_json::json!(self.time);
        let finite = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        settings["param2_min"] = finite(self.bounds2.0);
        settings["param2_max"] = finite(self.bounds2.1);
        let mut names = cycle_quantity_names(self.problem.info());
        names.push("saddle_quantity".into());
        names.push("end_distance".into());
        let mut header = Header::new(
            self.problem.info(),
            &self.params,
            &self.free,
            names,
            settings,
        );
        header.kind = Some(BranchKind::Homoclinic);
        header
    }

    fn record(&mut self, point: &HomoclinicPoint, index: usize, last: bool) -> Point {
        let y = &point.y;
        let (n, nodes) = (self.disc.n, self.nodes());
        let unstable = point.saddle.left_unstable.len();
        let store_profile = index % self.cycle.profile_every == 0 || last;
        Point {
            index,
            parameter: y[nodes + n],
            x: y[nodes..nodes + n].to_vec(),
            derived: self.quantities(point),
            stable: false,
            unstable,
            eigenvalues: Self::eigenvalues(point),
            parameters: Some(self.both_parameters(y)),
            profile: store_profile.then(|| profile(&self.disc_of(point), y)),
            ..Point::default()
        }
    }

    fn record_special(&mut self, s: &Special, index: usize, label: String) -> SpecialPoint {
        let y = &s.point.y;
        let (n, nodes) = (self.disc.n, self.nodes());
        SpecialPoint {
            derived: self.quantities(&s.point),
            parameters: Some(self.both_parameters(y)),
            eigenvalues: Self::eigenvalues(&s.point),
            profile: Some(profile(&self.disc_of(&s.point), y)),
            ..SpecialPoint::new(
                s.kind,
                label,
                index,
                (y[nodes + n], y[nodes..nodes + n].to_vec()),
                s.residual,
            )
        }
    }
}

#[cfg(test)]
mod tests;
