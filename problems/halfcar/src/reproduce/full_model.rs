//! The equations of motion themselves beside the slow flows: for every open curve of a run,
//! and every closed curve carrying a point the thesis prints, the periodic response of the
//! eps-ordered equations of motion ([`HalfCarEom`]) started from the leading-order
//! response ([`initial_state`]) of a point of the slow-flow curve, corrected by Newton and
//! continued over the run's range by collocation on a fixed mesh, at each eps of the case's
//! [`eps_ladder`]. The responses' folds (`LPC`) and torus points (`NS`) are matched to the
//! slow flow's limit points (`LP`) and Hopf points (`H`), with the measured order of
//! convergence as eps halves ([`Convergence`]), and the eps at which the thesis's points
//! are off by 1% is predicted from the measured errors and checked by one more
//! continuation ([`OnePercent`]).

use continuation::cycles::CycleSettings;
use continuation::{
    continue_forced_from, Branch, ContinuationError, Direction, ForcedSettings, Settings,
    SpecialKind, SpecialPoint,
};
use rayon::prelude::*;

use super::search::{problem_of, Curve};
use super::thesis::RunSpec;
use super::ReproduceError;
use crate::{initial_state, Case, HalfCarEom};

/// The eps at which the equations of motion are continued, each twice the one before.
/// The 1:3 cases have large second-order coefficients (their upper folds move by about
/// 800 eps to 4000 eps in sigma1), the 1:1 isola's first-order regime ends near eps = 1e-5
/// (its balance is between the tiny forcing and the nearly vanishing net damping), so
/// each case has its own ladder inside its first-order regime.
pub fn eps_ladder(case: Case) -> [f64; 3] {
    match case {
        Case::OneToOne => [5e-7, 1e-6, 2e-6],
        Case::OneToThreePrimary => [1.25e-4, 2.5e-4, 5e-4],
        Case::OneToThreeSuperharmonic => [6.25e-5, 1.25e-4, 2.5e-4],
    }
}

/// Collocation mesh intervals of the responses (the superharmonic case's rear response is
/// at 9 times the forcing frequency; NTST 40 and 80 put its folds within 1e-8 of each
/// other in sigma1).
pub const NTST: usize = 40;
/// Collocation points per interval.
pub const NCOL: usize = 4;
/// Continuation steps per direction (a response curve over a run's range takes a few
/// hundred).
pub const MAX_STEPS: usize = 4000;
/// Start points tried per curve, in order of their distance from the curve's special
/// points, before the curve is reported as not started.
const START_ATTEMPTS: usize = 4;
/// The relative difference from the slow flow that [`OnePercent`] looks for.
pub const ONE_PERCENT: f64 = 0.01;

/// The response of the equations of motion continued from one slow-flow curve at one eps.
#[derive(Clone, Debug)]
pub struct Response {
    /// The slow-flow curve's number (from 1).
    pub curve: usize,
    /// The small parameter.
    pub eps: f64,
    /// The slow-flow point it started from (its index on the curve).
    pub start: usize,
    /// That point's parameter value.
    pub start_parameter: f64,
    /// The forced-response branch.
    pub branch: Branch,
    /// Its branch file name, for the responses drawn ([`response_file`]).
    pub file: Option<String>,
}

/// A curve or eps at which the equations of motion could not be started.
#[derive(Clone, Debug)]
pub struct ResponseFailure {
    /// The slow-flow curve's number (from 1).
    pub curve: usize,
    /// The small parameter.
    pub eps: f64,
    /// The engine's error at the last start point tried.
    pub error: String,
}

/// `(parameter, a1, a2)` of a point.
pub type Coordinates = [f64; 3];

/// The names of [`Coordinates`] after the parameter.
pub const AMPLITUDES: [&str; 2] = ["a1", "a2"];

/// A special point of a response matched to one of the slow flow.
#[derive(Clone, Debug)]
pub struct Matched {
    /// Its label on the response branch (`LPC1`, `NS1`, ...).
    pub label: String,
    /// Where it is.
    pub at: Coordinates,
    /// For a torus point, the frequency in the slow time `eps tau` that its multipliers'
    /// angle `theta` gives: `theta / (eps T)`, `T` the forcing period.
    pub slow_frequency: Option<f64>,
}

/// A limit point or Hopf point of a slow-flow curve and its counterparts on the responses
/// at each eps of the ladder.
#[derive(Clone, Debug)]
pub struct Convergence {
    /// The slow-flow curve's number (from 1).
    pub curve: usize,
    /// Its label on the slow-flow curve (`LP1`, `H1`, ...).
    pub label: String,
    /// `LP` or `H`.
    pub kind: SpecialKind,
    /// Where the slow flow has it.
    pub slow: Coordinates,
    /// The Hopf point's frequency (slow time).
    pub slow_frequency: Option<f64>,
    /// The counterpart at each eps of the ladder (`None`: none found).
    pub full: Vec<Option<Matched>>,
}

impl Convergence {
    /// `|full - slow|` of coordinate `c` at each eps.
    pub fn errors(&self, c: usize) -> Vec<Option<f64>> {
        self.full
            .iter()
            .map(|m| m.as_ref().map(|m| (m.at[c] - self.slow[c]).abs()))
            .collect()
    }

    /// `|full - slow| / |slow|` of coordinate `c` at each eps.
    pub fn relative_errors(&self, c: usize) -> Vec<Option<f64>> {
        let scale = self.slow[c].abs();
        self.errors(c)
            .into_iter()
            .map(|e| e.map(|e| e / scale))
            .collect()
    }

    /// The measured orders `log2(e(2 eps) / e(eps))` of coordinate `c` between successive
    /// eps of the ladder.
    pub fn orders(&self, c: usize) -> Vec<Option<f64>> {
        orders(&self.errors(c))
    }

    /// The same for the torus point's slow frequency.
    pub fn frequency_orders(&self) -> Vec<Option<f64>> {
        let Some(want) = self.slow_frequency else {
            return Vec::new();
        };
        let errors: Vec<Option<f64>> = self
            .full
            .iter()
            .map(|m| Some((m.as_ref()?.slow_frequency? - want).abs()))
            .collect();
        orders(&errors)
    }
}

/// `log2(e[k+1] / e[k])` for successive errors of a ladder whose eps double.
fn orders(errors: &[Option<f64>]) -> Vec<Option<f64>> {
    errors
        .windows(2)
        .map(|w| match (w[0], w[1]) {
            (Some(a), Some(b)) if a > 0.0 && b > 0.0 => Some((b / a).log2()),
            _ => None,
        })
        .collect()
}

/// The eps at which the thesis's points of a run are off by 1%: predicted from the largest
/// relative difference at the smallest eps and the order measured from the two smallest,
/// then measured by continuing the responses at that eps.
#[derive(Clone, Debug)]
pub struct OnePercent {
    /// The slow-flow point whose coordinate is off soonest.
    pub point: String,
    /// Which coordinate (the free parameter's name, `a1` or `a2`).
    pub coordinate: String,
    /// The predicted eps.
    pub eps: f64,
    /// The largest relative difference over the matched points at that eps, as measured
    /// (`None`: the responses could not be continued there).
    pub measured: Option<f64>,
    /// Which point and coordinate give the measured value.
    pub measured_at: String,
}

/// The equations of motion's responses of one run and what they show.
#[derive(Clone, Debug)]
pub struct FullModel {
    /// The eps of the ladder.
    pub eps: [f64; 3],
    /// The responses at each eps, curve by curve.
    pub responses: Vec<Response>,
    /// The curves or eps at which no response started.
    pub failures: Vec<ResponseFailure>,
    /// The slow-flow limit and Hopf points and their counterparts.
    pub points: Vec<Convergence>,
    /// Where the run's points are off by 1% (`None` when it has no matched point).
    pub one_percent: Option<OnePercent>,
}

impl FullModel {
    /// The responses at the largest eps of the ladder, the ones drawn and written, with
    /// their file names.
    pub fn drawn(&self) -> impl Iterator<Item = (&str, &Response)> {
        self.responses
            .iter()
            .filter_map(|r| Some((r.file.as_deref()?, r)))
    }
}

/// Branch file name of the response from curve `k` (from 0) of `spec` at the largest eps.
pub fn response_file(spec: &RunSpec, k: usize) -> String {
    format!("{}-curve{}-eom.json", spec.id, k + 1)
}

/// Whether the responses of curve `curve` are traced: every open curve, and closed curves
/// on which the thesis prints a point (the 1:1 isola of fig. 4.3).
fn traced(spec: &RunSpec, curve: &Curve) -> bool {
    !curve.is_closed() || carries_printed_point(spec, curve)
}

/// Whether a printed limit point of `spec` is within 0.5% (in the parameter) of a limit
/// point of `curve` with the printed amplitudes within 2%.
fn carries_printed_point(spec: &RunSpec, curve: &Curve) -> bool {
    spec.printed.iter().any(|printed| {
        curve.branch.special_points.iter().any(|sp| {
            let near = |got: Option<f64>, want: Option<f64>| match (got, want) {
                (Some(g), Some(w)) => (g - w).abs() <= 0.02 * w.abs(),
                _ => true,
            };
            sp.kind == SpecialKind::LP
                && (sp.parameter - printed.parameter).abs() <= 5e-3 * printed.parameter.abs()
                && near(sp.derived.get("a1"), printed.a1)
                && near(sp.derived.get("a2"), printed.a2)
        })
    })
}

/// The limit and Hopf points of a slow-flow curve (not the neutral saddles).
fn slow_special_points(curve: &Curve) -> impl Iterator<Item = &SpecialPoint> {
    curve
        .branch
        .special_points
        .iter()
        .filter(|sp| matches!(sp.kind, SpecialKind::LP | SpecialKind::H))
}

/// Indices of the points of `curve` to start from, best first: inside the run's range by
/// at least 2% of it, farthest in the parameter from every limit and Hopf point (where
/// the leading order is a good guess), at least 10 points apart.
fn start_candidates(spec: &RunSpec, curve: &Curve) -> Vec<usize> {
    let margin = 0.02 * (spec.max - spec.min);
    let specials: Vec<f64> = slow_special_points(curve).map(|sp| sp.parameter).collect();
    let distance = |sigma: f64| {
        specials
            .iter()
            .map(|s| (sigma - s).abs())
            .fold(f64::INFINITY, f64::min)
    };
    let points = &curve.branch.points;
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| {
            let sigma = points[i].parameter;
            sigma > spec.min + margin && sigma < spec.max - margin
        })
        .collect();
    order.sort_by(|&a, &b| {
        distance(points[b].parameter)
            .total_cmp(&distance(points[a].parameter))
            .then(a.cmp(&b))
    });
    let mut picks: Vec<usize> = Vec::new();
    for i in order {
        if picks.iter().all(|&j| i.abs_diff(j) >= 10) {
            picks.push(i);
            if picks.len() == START_ATTEMPTS {
                break;
            }
        }
    }
    picks
}

/// The continuation options of the responses of `spec`.
fn settings(spec: &RunSpec) -> (Settings, ForcedSettings) {
    let settings = Settings {
        param_min: spec.min,
        param_max: spec.max,
        direction: Direction::Both,
        max_steps: MAX_STEPS,
        ..Settings::default()
    };
    let forced = ForcedSettings {
        collocation: CycleSettings {
            ntst: NTST,
            ncol: NCOL,
            // A fixed mesh, so that a response curve that closes ends as a closed curve.
            adapt_every: 0,
            profile_every: 50,
            ..CycleSettings::default()
        },
        ..ForcedSettings::default()
    };
    (settings, forced)
}

/// A run's problem data: its parameter values (the fixed ones set) and the free
/// parameter's index.
struct RunParameters<'a> {
    spec: &'a RunSpec,
    params: Vec<f64>,
    free: usize,
}

impl RunParameters<'_> {
    /// The response of the equations of motion at `eps` from the slow-flow point `index`
    /// of `curve`.
    fn respond(&self, curve: &Curve, index: usize, eps: f64) -> Result<Branch, ContinuationError> {
        let case = self.spec.case;
        let problem = HalfCarEom::new(case);
        let point = &curve.branch.points[index];
        let mut params = self.params.clone();
        params[self.free] = point.parameter;
        params[case.eps_index()] = eps;
        let x = [point.x[0], point.x[1], point.x[2], point.x[3]];
        let p = params.clone();
        let orbit = move |t: f64, y: &mut [f64]| y.copy_from_slice(&initial_state(case, &p, &x, t));
        let (settings, forced) = settings(self.spec);
        continue_forced_from(&problem, &params, self.free, &orbit, &settings, &forced)
    }

    /// The response from the first start candidate of curve `k` that converges.
    fn respond_from_curve(
        &self,
        k: usize,
        curve: &Curve,
        eps: f64,
    ) -> Result<Response, ResponseFailure> {
        let mut error = String::from("the curve has no point inside the run's range");
        for index in start_candidates(self.spec, curve) {
            match self.respond(curve, index, eps) {
                Ok(branch) => {
                    return Ok(Response {
                        curve: k + 1,
                        eps,
                        start: index,
                        start_parameter: curve.branch.points[index].parameter,
                        branch,
                        file: None,
                    })
                }
                Err(e) => error = e.to_string(),
            }
        }
        Err(ResponseFailure {
            curve: k + 1,
            eps,
            error,
        })
    }

    /// The responses of the curves `which` (indices from 0) at each of `ladder`, in
    /// parallel.
    fn responses(
        &self,
        curves: &[Curve],
        which: &[usize],
        ladder: &[f64],
    ) -> (Vec<Response>, Vec<ResponseFailure>) {
        let jobs: Vec<(usize, f64)> = which
            .iter()
            .flat_map(|&k| ladder.iter().map(move |&eps| (k, eps)))
            .collect();
        let results: Vec<Result<Response, ResponseFailure>> = jobs
            .par_iter()
            .map(|&(k, eps)| self.respond_from_curve(k, &curves[k], eps))
            .collect();
        let mut responses = Vec::new();
        let mut failures = Vec::new();
        for result in results {
            match result {
                Ok(r) => responses.push(r),
                Err(f) => failures.push(f),
            }
        }
        (responses, failures)
    }
}

/// The response's special point of kind `kind` nearest the slow-flow point `slow` (in the
/// parameter relative to the run's range and the amplitudes relative to their value),
/// if within a tenth of the run's range in the parameter and 10% in `a1`.
fn nearest_counterpart(
    spec: &RunSpec,
    response: &Response,
    kind: SpecialKind,
    slow: &Coordinates,
) -> Option<Matched> {
    let width = spec.max - spec.min;
    let at = |sp: &SpecialPoint| -> Option<Coordinates> {
        Some([
            sp.parameter,
            sp.derived.get(AMPLITUDES[0])?,
            sp.derived.get(AMPLITUDES[1])?,
        ])
    };
    let distance = |c: &Coordinates| {
        ((c[0] - slow[0]) / width).hypot((c[1] - slow[1]) / slow[1].abs().max(1e-12))
    };
    response
        .branch
        .special_points
        .iter()
        .filter(|sp| sp.kind == kind)
        .filter_map(|sp| Some((sp, at(sp)?)))
        .filter(|(_, c)| {
            (c[0] - slow[0]).abs() <= 0.1 * width && (c[1] - slow[1]).abs() <= 0.1 * slow[1].abs()
        })
        .min_by(|a, b| distance(&a.1).total_cmp(&distance(&b.1)))
        .map(|(sp, c)| Matched {
            label: sp.label.clone(),
            at: c,
            slow_frequency: torus_slow_frequency(sp, response.eps),
        })
}

/// For a torus point: `theta / (eps T)`, `theta` the angle of its multiplier pair nearest
/// the unit circle (in the upper half plane) and `T` the forcing period. On a response of
/// the equations of motion that the slow flow's Hopf point becomes, `theta` is the angle
/// the slow flow's oscillation turns in one forcing period, `eps omega T` in the slow time
/// `eps tau`.
fn torus_slow_frequency(sp: &SpecialPoint, eps: f64) -> Option<f64> {
    if sp.kind != SpecialKind::NS {
        return None;
    }
    let period = sp.period?;
    let pair = sp
        .multipliers
        .iter()
        .filter(|m| m[1] > 0.0)
        .min_by(|a, b| {
            let off = |m: &[f64; 2]| (m[0].hypot(m[1]) - 1.0).abs();
            off(a).total_cmp(&off(b))
        })?;
    Some(pair[1].atan2(pair[0]) / (eps * period))
}

/// Leaves each special point of a response matched to one slow-flow point at most, the
/// nearest in the parameter (two limit points of a small isola can be nearest the same
/// fold when the response's other fold was not located).
fn unique_matches(points: &mut [Convergence], at: usize) {
    for i in 0..points.len() {
        for j in i + 1..points.len() {
            if points[i].curve != points[j].curve {
                continue;
            }
            let (Some(a), Some(b)) = (&points[i].full[at], &points[j].full[at]) else {
                continue;
            };
            if a.label != b.label {
                continue;
            }
            let far = |p: &Convergence, m: &Matched| (m.at[0] - p.slow[0]).abs();
            if far(&points[i], a) <= far(&points[j], b) {
                points[j].full[at] = None;
            } else {
                points[i].full[at] = None;
            }
        }
    }
}

/// The slow-flow points of the traced curves, each matched on the responses of its curve.
fn convergence(
    spec: &RunSpec,
    curves: &[Curve],
    responses: &[Response],
    ladder: &[f64],
) -> Vec<Convergence> {
    let mut points = Vec::new();
    for (k, curve) in curves.iter().enumerate() {
        if !traced(spec, curve) {
            continue;
        }
        for sp in slow_special_points(curve) {
            let (Some(a1), Some(a2)) =
                (sp.derived.get(AMPLITUDES[0]), sp.derived.get(AMPLITUDES[1]))
            else {
                continue;
            };
            let slow = [sp.parameter, a1, a2];
            let kind = match sp.kind {
                SpecialKind::H => SpecialKind::NS,
                _ => SpecialKind::LPC,
            };
            let full = ladder
                .iter()
                .map(|&eps| {
                    let response = responses
                        .iter()
                        .find(|r| r.curve == k + 1 && r.eps == eps)?;
                    nearest_counterpart(spec, response, kind, &slow)
                })
                .collect();
            points.push(Convergence {
                curve: k + 1,
                label: sp.label.clone(),
                kind: sp.kind,
                slow,
                slow_frequency: sp.frequency,
                full,
            });
        }
    }
    for at in 0..ladder.len() {
        unique_matches(&mut points, at);
    }
    points
}

/// The largest relative difference over `points` at ladder position `at`: `(value, point,
/// coordinate)`.
fn largest_relative_error(points: &[Convergence], at: usize) -> Option<(f64, usize, usize)> {
    let mut worst: Option<(f64, usize, usize)> = None;
    for (i, p) in points.iter().enumerate() {
        for c in 0..3 {
            if let Some(Some(e)) = p.relative_errors(c).get(at) {
                if worst.is_none_or(|w| *e > w.0) {
                    worst = Some((*e, i, c));
                }
            }
        }
    }
    worst
}

/// The coordinate's name: the free parameter, `a1` or `a2`.
pub fn coordinate_name(spec: &RunSpec, c: usize) -> &str {
    if c == 0 {
        spec.free
    } else {
        AMPLITUDES[c - 1]
    }
}

/// The predicted eps at which `points` are off by [`ONE_PERCENT`]: for each point and
/// coordinate, `eps_1 (0.01 / r_1)^(1 / p)` with `r_1` the relative difference at the
/// smallest eps and `p` the order between the two smallest; the smallest of these.
fn predicted_one_percent(points: &[Convergence], ladder: &[f64]) -> Option<(f64, usize, usize)> {
    let mut best: Option<(f64, usize, usize)> = None;
    for (i, p) in points.iter().enumerate() {
        for c in 0..3 {
            let relative = p.relative_errors(c);
            let orders = p.orders(c);
            let (Some(Some(r)), Some(Some(order))) = (relative.first(), orders.first()) else {
                continue;
            };
            if *r <= 0.0 || *order <= 0.0 {
                continue;
            }
            let eps = ladder[0] * (ONE_PERCENT / r).powf(1.0 / order);
            if best.is_none_or(|b| eps < b.0) {
                best = Some((eps, i, c));
            }
        }
    }
    best
}

/// Traces the equations of motion's responses of the curves of `spec` at every eps of its
/// ladder, matches the slow flow's limit and Hopf points, and predicts and measures where
/// they are off by 1%.
pub fn trace_responses(spec: &RunSpec, curves: &[Curve]) -> Result<FullModel, ReproduceError> {
    let (_, params, free) = problem_of(spec)?;
    let run = RunParameters { spec, params, free };
    let ladder = eps_ladder(spec.case);
    let which: Vec<usize> = (0..curves.len())
        .filter(|&k| traced(spec, &curves[k]))
        .collect();
    let (mut responses, failures) = run.responses(curves, &which, &ladder);
    for r in &mut responses {
        if r.eps == ladder[2] {
            r.file = Some(response_file(spec, r.curve - 1));
        }
    }
    let points = convergence(spec, curves, &responses, &ladder);
    let one_percent = predicted_one_percent(&points, &ladder).map(|(eps, i, c)| {
        let mut with_points: Vec<usize> = points.iter().map(|p| p.curve - 1).collect();
        with_points.dedup();
        let (at_eps, _) = run.responses(curves, &with_points, &[eps]);
        let measured_points = convergence(spec, curves, &at_eps, &[eps]);
        let measured = largest_relative_error(&measured_points, 0);
        OnePercent {
            point: format!("curve {} {}", points[i].curve, points[i].label),
            coordinate: coordinate_name(spec, c).to_owned(),
            eps,
            measured: measured.map(|m| m.0),
            measured_at: measured.map_or(String::new(), |(_, j, c)| {
                format!(
                    "curve {} {} ({})",
                    measured_points[j].curve,
                    measured_points[j].label,
                    coordinate_name(spec, c)
                )
            }),
        }
    });
    Ok(FullModel {
        eps: ladder,
        responses,
        failures,
        points,
        one_percent,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_of_errors_that_halve_are_one() {
        let got = orders(&[Some(1e-3), Some(2e-3), Some(4.4e-3), None]);
        assert!((got[0].unwrap() - 1.0).abs() < 1e-12);
        assert!((got[1].unwrap() - 2.2f64.log2()).abs() < 1e-12);
        assert_eq!(got[2], None);
    }

    /// A point of curve 1 whose counterparts at `eps` are off by `shift(eps)`.
    fn point(
        label: &str,
        slow: Coordinates,
        ladder: &[f64],
        shift: impl Fn(f64) -> Coordinates,
    ) -> Convergence {
        Convergence {
            curve: 1,
            label: label.into(),
            kind: SpecialKind::LP,
            slow,
            slow_frequency: None,
            full: ladder
                .iter()
                .map(|&eps| {
                    let d = shift(eps);
                    Some(Matched {
                        label: "LPC1".into(),
                        at: [slow[0] + d[0], slow[1] + d[1], slow[2] + d[2]],
                        slow_frequency: None,
                    })
                })
                .collect(),
        }
    }

    #[test]
    fn the_one_percent_eps_follows_from_first_order_errors() {
        let ladder = [1e-4, 2e-4, 4e-4];
        // Relative errors 10 eps in the parameter, 50 eps in a1, 5 eps in a2: a1 reaches 1%
        // first, at eps = 2e-4.
        let points = [point("LP1", [-10.0, 0.5, 0.01], &ladder, |e| {
            [-100.0 * e, 25.0 * e, 0.05 * e]
        })];
        let (eps, i, c) = predicted_one_percent(&points, &ladder).unwrap();
        assert!(
            (eps - 2e-4).abs() < 1e-15 && i == 0 && c == 1,
            "{eps} {i} {c}"
        );
        let (worst, _, c) = largest_relative_error(&points, 2).unwrap();
        assert!((worst - 0.02).abs() < 1e-12 && c == 1, "{worst}");
    }

    #[test]
    fn a_fold_matched_to_two_limit_points_stays_with_the_nearer() {
        let ladder = [1e-4];
        let mut points = [
            point("LP1", [-10.0, 0.5, 0.01], &ladder, |_| [0.01, 0.0, 0.0]),
            point("LP2", [-9.0, 0.5, 0.01], &ladder, |_| [-0.99, 0.0, 0.0]),
        ];
        unique_matches(&mut points, 0);
        assert!(points[0].full[0].is_some() && points[1].full[0].is_none());
    }

    #[test]
    fn every_ladder_doubles() {
        for case in Case::ALL {
            let l = eps_ladder(case);
            assert!(l[0] > 0.0 && l[1] == 2.0 * l[0] && l[2] == 2.0 * l[1]);
        }
    }
}
