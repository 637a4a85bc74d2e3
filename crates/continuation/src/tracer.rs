//! The one pseudo-arclength continuation loop, over any [`CurveSystem`].
//!
//! A curve kind (equilibria, fold and Hopf curves, cycles, ...) implements [`CurveSystem`]:
//! how a point is corrected at an arclength step from the last one and what it knows about
//! itself (tangent, stability, test functions), which unknowns are bounded, what a zero of
//! a test function is, what happens after a point is accepted (border updates, mesh
//! adaptation), and what a point records in the branch file. The tracer owns everything
//! else: the step control (`stepsize`), the location of bounds and of the zeros
//! of test functions by Brent's method on corrected points, the user functions (`UZ`
//! points at given parameter values and at the zeros of the problem's events), the stop
//! criteria (step limit, bounds, state bound, closed curve, a special point asked for),
//! the runs in both directions and their join, and the assembly of the [`Branch`]. A new
//! curve kind is a new implementation, never a new loop.

use std::collections::HashMap;

use crate::branch::{
    Branch, BranchKind, Labeler, NamedValues, Point, SpecialKind, SpecialPoint, UserFunction,
    BRANCH_SCHEMA,
};
use crate::corrector::max_norm;
use crate::events::brent;
use crate::interrupt;
use crate::problem::ProblemInfo;
use crate::progress;
use crate::settings::{Direction, Settings};
use crate::special_kind::StopAt;
use crate::stepsize::StepSize;
use crate::termination::{End, Side, StepFailure, Stop, Termination};

/// Brent iterations allowed to locate a bound or a zero of a test function.
const LOCATION_ITERATIONS: usize = 100;

/// How much of a point's analysis the tracer needs from a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// The corrected point alone (a trial while locating a bound): its tangent and
    /// analysis may be left as the predictor's where computing them costs.
    Position,
    /// What test function `k` needs (locating its zero).
    Test(usize),
    /// Everything a point records: stability and every test function.
    Full,
}

/// A component of the unknowns that is bounded: crossing a bound ends the run exactly on it.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    /// Index in the unknowns.
    pub component: usize,
    /// Lower bound (may be `-inf`).
    pub min: f64,
    /// Upper bound (may be `+inf`).
    pub max: f64,
    /// The stop reason at the bound crossed.
    pub stop: fn(f64) -> Stop,
}

/// A sign change of a test function over one step, as handed to [`CurveSystem::special`].
#[derive(Clone, Debug)]
pub struct Crossing<P> {
    /// Which test function.
    pub test: usize,
    /// Its value at the start of the step.
    pub before: f64,
    /// Its value at the end of the step.
    pub after: f64,
    /// The point where it vanishes or, when `located` is false, the end of the step nearer
    /// to the zero.
    pub point: P,
    /// Whether Brent's method converged onto the zero.
    pub located: bool,
    /// The two ends of the step, the earlier first.
    pub ends: [P; 2],
}

/// The names and fixed values a branch file records about its run.
#[derive(Clone, Debug)]
pub struct Header {
    /// The problem's name.
    pub problem: String,
    /// The branch kind a file records (`None` where its fields tell it).
    pub kind: Option<BranchKind>,
    /// State variable names.
    pub variables: Vec<String>,
    /// Names of the derived quantities of every point.
    pub derived: Vec<String>,
    /// Every parameter's value at the start.
    pub parameters: NamedValues,
    /// The continuation parameters, one or two.
    pub continuation_parameters: Vec<String>,
    /// The settings of the run, as JSON.
    pub settings: serde_json::Value,
}

impl Header {
    /// The header of a run of the problem `info` at parameters `params`, continued in the
    /// parameters with indices `free`, whose points record `derived`.
    pub fn new(
        info: &ProblemInfo,
        params: &[f64],
        free: &[usize],
        derived: Vec<String>,
        settings: serde_json::Value,
    ) -> Self {
        Header {
            problem: info.name.clone(),
            kind: None,
            variables: info.variables.clone(),
            derived,
            parameters: NamedValues(
                info.parameters
                    .iter()
                    .zip(params)
                    .map(|(p, v)| (p.name.clone(), *v))
                    .collect(),
            ),
            continuation_parameters: free
                .iter()
                .map(|&k| info.parameters[k].name.clone())
                .collect(),
            settings,
        }
    }
}

/// A curve kind: the extended system whose solution set is the curve, and what its points
/// know and record. The tracer calls these methods; see the module documentation.
pub trait CurveSystem {
    /// A corrected point of the curve with its unit tangent and its analysis.
    type Point: Clone;
    /// What a located special point carries until it is recorded.
    type Special;

    /// The unknowns of a point (state, parameters, further unknowns).
    fn unknowns<'p>(&self, point: &'p Self::Point) -> &'p [f64];
    /// The unknowns, to place a point exactly on a bound.
    fn unknowns_mut<'p>(&self, point: &'p mut Self::Point) -> &'p mut [f64];
    /// The part of the unknowns the state bound applies to.
    fn state<'p>(&self, point: &'p Self::Point) -> &'p [f64];
    /// The point at arclength `ds` from `from` (predictor along `from`'s tangent, then the
    /// corrector), its tangent oriented along `from`'s, analysed as far as `detail` asks,
    /// and the Newton iterations it took; `None` when the corrector or the tangent fails.
    fn step(&mut self, from: &Self::Point, ds: f64, detail: Detail)
        -> Option<(Self::Point, usize)>;
    /// Cosine of the angle between the unit tangents of two points.
    fn tangent_cosine(&self, a: &Self::Point, b: &Self::Point) -> f64;
    /// Whether the ends of a step agree with the test functions (true by default): false
    /// when they differ in a way only a special point explains and no test function
    /// changes sign between them, as when the corrector lands on the other arm of a fold
    /// sharper than the step. Such a step is retried smaller while it is longer than
    /// [`GUARDED_STEP`] of `ds_max` (below that it is accepted: a branch point changes the
    /// stability with no sign change of the tests).
    fn consistent_step(&self, _from: &Self::Point, _to: &Self::Point) -> bool {
        true
    }
    /// Distance between two points in the norm of the arclength (Euclidean by default).
    fn distance(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        self.unknowns(a)
            .iter()
            .zip(self.unknowns(b))
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    }
    /// The same point, traversed the other way.
    fn reversed(&self, point: &Self::Point) -> Self::Point;
    /// The bounded unknowns.
    fn limits(&self) -> Vec<Limit>;
    /// Number of test functions.
    fn test_count(&self) -> usize;
    /// Test function `test` at a point: `None` where it is undefined or disabled.
    fn test_value(&self, test: usize, point: &Self::Point) -> Option<f64>;
    /// Whether a sign change of test `test` may be read at this accepted point: `false`
    /// where the test's inputs are not to be trusted (a value at rounding level, inaccurate
    /// multipliers). Used at the ends of a step only; the location trials between them
    /// approach the zero, where the value is small by design.
    fn test_trusted(&self, _test: usize, _point: &Self::Point) -> bool {
        true
    }
    /// The special point at a sign change of a test function, or `None` when it is no
    /// bifurcation (a pole, a neutral saddle, an unlocated zero the kind does not report).
    fn special(&mut self, crossing: Crossing<Self::Point>) -> Option<Self::Special>;
    /// How far [`special`](Self::special) needs the located point at a zero of test
    /// `test` analysed (`Full` by default): the last location trial is handed over as it
    /// is when it was analysed so far, instead of being computed again.
    fn special_detail(&self, _test: usize) -> Detail {
        Detail::Full
    }
    /// The kind of a special point.
    fn special_kind(&self, special: &Self::Special) -> SpecialKind;
    /// The `UZ` point at `point`, a located zero of a user function (fully analysed),
    /// with `residual` the function's size there.
    fn user_special(&mut self, point: Self::Point, residual: f64) -> Self::Special;
    /// Index in the unknowns of continuation parameter `i` (0 the first, 1 the second).
    fn parameter_component(&self, i: usize) -> usize;
    /// Names of the problem's events this kind evaluates at its points (none by default).
    fn event_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// The values of the events named by [`event_names`](Self::event_names) at a point.
    fn event_values(&self, _point: &Self::Point) -> Option<Vec<f64>> {
        None
    }
    /// Called for every accepted point while the run goes on (after the stop tests): adapt
    /// borders or the mesh to it. An error ends the run with the point kept.
    fn accept(&mut self, _point: &mut Self::Point, _steps: usize) -> Result<(), Stop> {
        Ok(())
    }
    /// The stop reason and the point the run ends on when `special` ends the curve (a
    /// family of cycles ends at the Hopf point it shrinks onto); `None` (the default) for
    /// a special point the run goes on past.
    fn ends_curve(&self, _special: &Self::Special) -> Option<(Stop, Self::Point)> {
        None
    }
    /// Why the run stopped, as the curve kind explains it at the run's last point `last`:
    /// `stop` itself by default (a family of cycles adds that it approaches a homoclinic
    /// orbit).
    fn explain_stop(&mut self, _last: &Self::Point, stop: Stop) -> Stop {
        stop
    }
    /// Resets what the backward run changed before the forward run leaves `start`.
    fn restart(&mut self, _start: &Self::Point) {}
    /// Whether a return to the start ends the run as a closed curve.
    fn detects_closed_curves(&self) -> bool {
        true
    }
    /// The header of the branch file.
    fn header(&self) -> Header;
    /// The branch file's record of the point at `index` (`last`: the end of the branch).
    fn record(&mut self, point: &Self::Point, index: usize, last: bool) -> Point;
    /// The branch file's record of a special point after the point `index`, as `label`.
    fn record_special(
        &mut self,
        special: &Self::Special,
        index: usize,
        label: String,
    ) -> SpecialPoint;
}

/// A located special point of a run, after the computed point `index`.
#[derive(Clone, Debug)]
pub struct Located<Q> {
    /// Index of the computed point before it.
    pub index: usize,
    /// What the curve kind found.
    pub special: Q,
    /// The user function whose zero it is (`UZ` points only).
    pub user: Option<UserFunction>,
}

/// The points of a run (or of two runs joined), its special points and its ends.
#[derive(Clone, Debug)]
pub struct Run<P, Q> {
    /// Points in branch order.
    pub points: Vec<P>,
    /// Special points in branch order.
    pub specials: Vec<Located<Q>>,
    /// How each direction ended, backward first.
    pub ends: Vec<End>,
}

impl<P, Q> Run<P, Q> {
    /// Whether the run returned to its start.
    pub fn is_closed(&self) -> bool {
        self.ends.iter().any(|e| e.stop == Stop::ClosedCurve)
    }

    /// Puts `point` before the first point, with `special` (if any) located at it.
    pub fn prepend(&mut self, point: P, special: Option<Q>) {
        self.points.insert(0, point);
        for s in &mut self.specials {
            s.index += 1;
        }
        if let Some(special) = special {
            self.specials.insert(
                0,
                Located {
                    index: 0,
                    special,
                    user: None,
                },
            );
        }
    }
}

/// Traces the curve from `start` in the settings' direction: along `start`'s tangent
/// (`Forward`), against it (`Backward`), or both, joined through `start` (the backward
/// half first; a backward run that closes the curve is the whole curve).
pub fn trace<S: CurveSystem>(
    sys: &mut S,
    start: S::Point,
    settings: &Settings,
) -> Run<S::Point, S::Special> {
    match settings.direction {
        Direction::Forward => trace_side(sys, start, Side::Forward, settings),
        Direction::Backward => {
            let start = sys.reversed(&start);
            trace_side(sys, start, Side::Backward, settings)
        }
        Direction::Both => {
            let backward = sys.reversed(&start);
            let backward = trace_side(sys, backward, Side::Backward, settings);
            if backward.is_closed() {
                return backward;
            }
            sys.restart(&start);
            let forward = trace_side(sys, start, Side::Forward, settings);
            join(backward, forward)
        }
    }
}

/// Joins a backward and a forward run from the same start into one run ordered from the
/// backward end (the shared start once).
pub fn join<P, Q>(backward: Run<P, Q>, forward: Run<P, Q>) -> Run<P, Q> {
    let lb = backward.points.len();
    let mut points: Vec<P> = backward.points.into_iter().rev().collect();
    points.pop();
    let mut specials: Vec<Located<Q>> = backward
        .specials
        .into_iter()
        .rev()
        .map(|mut s| {
            s.index = lb - 2 - s.index;
            s
        })
        .collect();
    points.extend(forward.points);
    specials.extend(forward.specials.into_iter().map(|mut s| {
        s.index += lb - 1;
        s
    }));
    let mut ends = backward.ends;
    ends.extend(forward.ends);
    Run {
        points,
        specials,
        ends,
    }
}

/// The branch file of a run: the header, every point and special point as the curve kind
/// records them (special points labelled per kind in branch order), and the termination.
pub fn assemble<S: CurveSystem>(sys: &mut S, run: Run<S::Point, S::Special>) -> Branch {
    let header = sys.header();
    let last = run.points.len().saturating_sub(1);
    let points = run
        .points
        .iter()
        .enumerate()
        .map(|(index, p)| sys.record(p, index, index == last))
        .collect();
    let mut labels = Labeler::default();
    let special_points = run
        .specials
        .iter()
        .map(|s| {
            let record = sys.record_special(&s.special, s.index, String::new());
            let label = labels.next(record.kind);
            SpecialPoint {
                label,
                user: s.user.clone(),
                ..record
            }
        })
        .collect();
    let two = header.continuation_parameters.len() == 2;
    Branch {
        schema: BRANCH_SCHEMA.into(),
        problem: header.problem,
        kind: header.kind,
        variables: header.variables,
        derived: header.derived,
        parameters: header.parameters,
        continuation_parameter: header.continuation_parameters[0].clone(),
        continuation_parameters: two.then_some(header.continuation_parameters),
        settings: header.settings,
        points,
        special_points,
        termination: Termination::from_ends(run.ends),
        model: None,
    }
}

/// One direction of a curve from `start` along its tangent; `side` names it in the
/// termination record.
pub fn trace_side<S: CurveSystem>(
    sys: &mut S,
    start: S::Point,
    side: Side,
    settings: &Settings,
) -> Run<S::Point, S::Special> {
    let limits = sys.limits();
    let tests = sys.test_count();
    let users = user_functions(sys, settings);
    let mut met: HashMap<SpecialKind, usize> = HashMap::new();
    let keep_points = !settings.stop_at.is_empty();
    let closes = sys.detects_closed_curves();
    let mut points = vec![start];
    let mut specials = Vec::new();
    let mut step = StepSize::new(settings);
    let mut arclength = 0.0;
    let mut steps = 0;
    let stop = loop {
        if steps >= settings.max_steps {
            break Stop::StepLimit {
                max_steps: settings.max_steps,
            };
        }
        if interrupt::requested() {
            break Stop::Interrupted;
        }
        let prev = points.last().expect("a run has its start point");
        // One step: retry smaller until Newton converges and the curve turns little. The
        // corrected point lies at arclength ds along the tangent, so the secant to it makes
        // the angle acos(ds / |secant|) with the tangent: a point far from the predictor
        // (a jump over a fold pair or onto another branch) is rejected like a sharp turn,
        // whatever the tangent there.
        let accepted = loop {
            let ds = step.get();
            let failure = match sys.step(prev, ds, Detail::Full) {
                Some((next, iterations)) => {
                    let turn = sys.tangent_cosine(prev, &next).clamp(-1.0, 1.0).acos();
                    let secant = (ds / sys.distance(prev, &next)).clamp(-1.0, 1.0).acos();
                    let angle = turn.max(secant);
                    if !step.accepts(angle) {
                        StepFailure::Turn { angle }
                    } else if ds > GUARDED_STEP * settings.ds_max
                        && !sys.consistent_step(prev, &next)
                    {
                        StepFailure::Inconsistent
                    } else {
                        break Ok((next, iterations, angle));
                    }
                }
                None => StepFailure::Newton,
            };
            if let Err(stop) = step.halve(failure) {
                break Err(stop);
            }
        };
        let (mut next, iterations, angle) = match accepted {
            Ok(accepted) => accepted,
            Err(stop) => break stop,
        };
        steps += 1;
        progress::accept();
        let mut ds_taken = step.get();

        // Bounds: end exactly on the (last) bound crossed.
        let mut ends_here = None;
        for limit in &limits {
            let c = limit.component;
            let value = sys.unknowns(&next)[c];
            let bound = if value > limit.max {
                limit.max
            } else if value < limit.min {
                limit.min
            } else {
                continue;
            };
            let before = sys.unknowns(prev)[c] - bound;
            let on_bound = |sys: &S, p: &S::Point| Some(sys.unknowns(p)[c] - bound);
            let crossing = (before, value - bound);
            let located = locate(
                sys,
                prev,
                ds_taken,
                crossing,
                (Detail::Position, Detail::Full),
                settings,
                on_bound,
            );
            if let Some((s, mut at)) = located {
                sys.unknowns_mut(&mut at)[c] = bound;
                next = at;
                ds_taken = s;
            }
            ends_here = Some((limit.stop)(bound));
        }

        // Special points: sign changes of the test functions over the step, in arclength order.
        let mut found = Vec::new();
        for test in 0..tests {
            let (Some(before), Some(after)) =
                (sys.test_value(test, prev), sys.test_value(test, &next))
            else {
                continue;
            };
            let changes_sign = before * after < 0.0;
            if !(changes_sign && sys.test_trusted(test, prev) && sys.test_trusted(test, &next)) {
                continue;
            }
            let value = |sys: &S, p: &S::Point| sys.test_value(test, p);
            // A point the run may end on is recorded, so analysed in full.
            let needed = if keep_points {
                Detail::Full
            } else {
                sys.special_detail(test)
            };
            let located = locate(
                sys,
                prev,
                ds_taken,
                (before, after),
                (Detail::Test(test), needed),
                settings,
                value,
            );
            let (s, point, located) = match located {
                Some((s, point)) => (s, point, true),
                None if before.abs() <= after.abs() => (0.0, prev.clone(), false),
                None => (ds_taken, next.clone(), false),
            };
            let kept = keep_points.then(|| point.clone());
            let crossing = Crossing {
                test,
                before,
                after,
                point,
                located,
                ends: [prev.clone(), next.clone()],
            };
            if let Some(special) = sys.special(crossing) {
                found.push(Found {
                    s,
                    special,
                    user: None,
                    point: kept,
                });
            }
        }
        for (function, test) in &users {
            let value = |sys: &S, p: &S::Point| test.value(sys, p);
            let (Some(before), Some(after)) = (value(sys, prev), value(sys, &next)) else {
                continue;
            };
            // A zero exactly at the end of the step counts here, not again at the next.
            if before == 0.0 || before * after > 0.0 {
                continue;
            }
            let crossing = (before, after);
            let located = locate(
                sys,
                prev,
                ds_taken,
                crossing,
                (Detail::Position, Detail::Full),
                settings,
                value,
            );
            let (s, mut point) = match located {
                Some(located) => located,
                None if before.abs() <= after.abs() => (0.0, prev.clone()),
                None => (ds_taken, next.clone()),
            };
            let residual = value(sys, &point).map_or(f64::NAN, f64::abs);
            if let UserTest::Component { component, value } = *test {
                sys.unknowns_mut(&mut point)[component] = value;
            }
            let kept = keep_points.then(|| point.clone());
            found.push(Found {
                s,
                special: sys.user_special(point, residual),
                user: Some(function.clone()),
                point: kept,
            });
        }
        found.sort_by(|a, b| a.s.total_cmp(&b.s));
        // A special point that ends the curve, or the one asked for, ends the run: it
        // becomes the last point, and what lies beyond it on this step is dropped.
        let mut asked = None;
        for (k, f) in found.iter_mut().enumerate() {
            if let Some((stop, point)) = sys.ends_curve(&f.special) {
                asked = Some((k, stop, f.s, point));
                break;
            }
            let kind = sys.special_kind(&f.special);
            let count = met.entry(kind).or_insert(0);
            *count += 1;
            let at = StopAt {
                kind,
                count: *count,
            };
            if settings.stop_at.contains(&at) {
                asked = f
                    .point
                    .take()
                    .map(|point| (k, Stop::SpecialPoint { at }, f.s, point));
                break;
            }
        }
        if let Some((k, stop, s, point)) = asked {
            found.truncate(k + 1);
            ends_here = Some(stop);
            next = point;
            ds_taken = s;
        }
        let index = points.len() - 1;
        specials.extend(found.into_iter().map(|f| Located {
            index,
            special: f.special,
            user: f.user,
        }));

        arclength += ds_taken;
        let near_start = closes
            && steps >= 4
            && arclength > 2.0 * ds_taken
            && sys.tangent_cosine(&next, &points[0]) > 0.9
            && segment_distance(
                sys.unknowns(prev),
                sys.unknowns(&next),
                sys.unknowns(&points[0]),
            ) < 0.1 * ds_taken;
        let beyond_state_bound = max_norm(sys.state(&next)) > settings.state_bound;
        points.push(next);
        if let Some(stop) = ends_here {
            break stop;
        }
        if beyond_state_bound {
            break Stop::StateBound {
                bound: settings.state_bound,
            };
        }
        if near_start {
            break Stop::ClosedCurve;
        }
        if let Err(stop) = sys.accept(points.last_mut().expect("just pushed"), steps) {
            break stop;
        }
        step.adapt(iterations, angle);
    };
    let stop = sys.explain_stop(points.last().expect("a run has its start point"), stop);
    Run {
        points,
        specials,
        ends: vec![End { side, steps, stop }],
    }
}

/// A special point found on a step, before it is recorded.
struct Found<P, Q> {
    /// Arclength from the start of the step.
    s: f64,
    /// What the curve kind found.
    special: Q,
    /// The user function whose zero it is.
    user: Option<UserFunction>,
    /// The point itself, kept when the run may stop there.
    point: Option<P>,
}

/// How the tracer evaluates a user function.
#[derive(Clone, Copy, Debug)]
enum UserTest {
    /// Unknown `component` minus `value`.
    Component { component: usize, value: f64 },
    /// Event `index` of the problem.
    Event(usize),
}

impl UserTest {
    /// The function's value at `point`.
    fn value<S: CurveSystem>(&self, sys: &S, point: &S::Point) -> Option<f64> {
        match *self {
            UserTest::Component { component, value } => {
                Some(sys.unknowns(point)[component] - value)
            }
            UserTest::Event(e) => sys.event_values(point).map(|v| v[e]),
        }
    }
}

/// The user functions of a run: the settings' parameter values (of the curve's
/// continuation parameters; the input check refuses others) and the problem's events.
fn user_functions<S: CurveSystem>(sys: &S, settings: &Settings) -> Vec<(UserFunction, UserTest)> {
    let mut users = Vec::new();
    if !settings.at.is_empty() {
        let names = sys.header().continuation_parameters;
        for at in &settings.at {
            if let Some(i) = names.iter().position(|n| *n == at.parameter) {
                let function = UserFunction::ParameterValue {
                    parameter: at.parameter.clone(),
                    value: at.value,
                };
                let test = UserTest::Component {
                    component: sys.parameter_component(i),
                    value: at.value,
                };
                users.push((function, test));
            }
        }
    }
    for (e, name) in sys.event_names().into_iter().enumerate() {
        users.push((UserFunction::Event { name }, UserTest::Event(e)));
    }
    users
}

/// The corrected point at arclength `s` from `from`, nudged by `tol` either way when the
/// point itself cannot be computed (a trial exactly on a branch point makes the bordered
/// matrix singular there), with the arclength it was found at.
fn trial<S: CurveSystem>(
    sys: &mut S,
    from: &S::Point,
    s: f64,
    tol: f64,
    detail: Detail,
) -> Option<(f64, S::Point)> {
    [s, s + tol, s - tol]
        .into_iter()
        .find_map(|s| sys.step(from, s, detail).map(|(p, _)| (s, p)))
}

/// The zero of `value` along the step of length `ds` from `from`, by Brent's method on
/// corrected points (`before` and `after` are the values at both ends; trials analysed as
/// far as `detail` asks), with the point there analysed as far as `needed` asks (the last
/// trial when it lies at the zero and `needed` is `detail`) and its arclength from `from`.
/// Steps longer than this fraction of `ds_max` are retried smaller when their ends are not
/// [consistent](CurveSystem::consistent_step).
pub(crate) const GUARDED_STEP: f64 = 1.0 / 1024.0;

fn locate<S: CurveSystem>(
    sys: &mut S,
    from: &S::Point,
    ds: f64,
    (before, after): (f64, f64),
    (detail, needed): (Detail, Detail),
    settings: &Settings,
    value: impl Fn(&S, &S::Point) -> Option<f64>,
) -> Option<(f64, S::Point)> {
    let tol = settings.event_tolerance * ds;
    let mut last: Option<(f64, f64, S::Point)> = None;
    let root = brent(
        |s| {
            let (at, point) = trial(sys, from, s, tol, detail)?;
            let v = value(sys, &point)?;
            last = Some((s, at, point));
            Some(v)
        },
        0.0,
        ds,
        before,
        after,
        tol,
        LOCATION_ITERATIONS,
    )?;
    match last {
        Some((s, at, point)) if s == root && detail == needed => Some((at, point)),
        _ => trial(sys, from, root, tol, needed),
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
