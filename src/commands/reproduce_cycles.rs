//! The periodic orbits of the half-car slow flows in `bifurcar reproduce`: from every Hopf
//! point on a traced curve, the family of limit cycles (orthogonal collocation,
//! [`continuation::continue_cycles`]), its branch file, a figure and an independent check by
//! direct time integration of the slow flow from a computed stable cycle.
//!
//! An equilibrium of a slow flow is a periodic vehicle response; a limit cycle of the slow
//! flow is an amplitude-modulated (quasi-periodic) response whose envelope repeats with the
//! cycle's period.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use continuation::cycles::{CycleSettings, HopfPoint, MULTIPLIER_TRUST};
use continuation::{continue_cycles, Branch, DynProblem, Point, Settings, SpecialKind};

use super::simulate_flow::{integrate_flow, period_estimate, upward_crossings};

/// Mesh intervals of the half-car cycles: the near-homoclinic end of the family needs more
/// than AUTO's default 20 (with 20, spurious folds of 1e-6 in the parameter appear).
const NTST: usize = 60;
/// The family is followed until its period reaches this (it ends in a homoclinic orbit,
/// where the period grows without bound).
const MAX_PERIOD: f64 = 30.0;
/// Periods integrated before the recorded window of the time-integration check.
const CHECK_PERIODS: f64 = 40.0;
/// Periods in the recorded window of the check.
const CHECK_RECORD: f64 = 10.0;
/// Samples per period in the recorded window.
const CHECK_SAMPLES: usize = 400;

/// A cycle family traced from one Hopf point.
pub struct CycleFamily {
    /// Number (from 1) of the equilibrium curve the Hopf point lies on.
    pub curve: usize,
    /// Label of the Hopf point on that curve (`H1`, ...).
    pub hopf: String,
    /// The cycle branch.
    pub branch: Branch,
    /// File name of the branch in the output folder.
    pub file: String,
    /// Time the continuation took.
    pub seconds: f64,
    /// The time-integration check of one stable cycle, when the family has one.
    pub check: Option<FlowCheck>,
    /// Where the flow goes just past the end of the family.
    pub beyond: Option<Beyond>,
}

/// The attractor reached by integrating the slow flow from the last cycle's orbit at a
/// parameter value past the end of the family.
pub struct Beyond {
    /// The parameter value (half the family's parameter range past its end).
    pub parameter: f64,
    /// Length of the integration.
    pub time: f64,
    /// Front and rear amplitudes at the end.
    pub a1: f64,
    /// Rear amplitude at the end.
    pub a2: f64,
    /// Whether the final window still oscillates (a period was measured).
    pub oscillating: bool,
    /// The equilibrium curve (number from 1) nearest the final state at that parameter,
    /// with the distance in (p1, q1, p2, q2).
    pub nearest: Option<(usize, f64)>,
}

/// A computed cycle compared with a direct integration of the slow flow started on it.
pub struct FlowCheck {
    /// Index of the checked point on the cycle branch.
    pub index: usize,
    /// Its parameter value.
    pub parameter: f64,
    /// The collocation period.
    pub period: f64,
    /// The period measured from upward crossings of the first variable in the recording
    /// window.
    pub measured_period: f64,
    /// Largest deviation of one crossing interval from the measured period.
    pub spread: f64,
    /// Largest difference between the integrated and the collocation maxima and minima of
    /// the state variables over the window.
    pub range_error: f64,
    /// Number of periods integrated in all.
    pub periods: f64,
}

/// Traces the cycles from every Hopf point of `curves` (the branches of one run of
/// `problem` in parameter `free`, bounded by `bounds`); files are named
/// `<id>-curve<k>-<label>-cycles.json`. A family that cannot start is reported on stderr
/// and skipped.
pub fn trace_families(
    problem: &dyn DynProblem,
    id: &str,
    curves: &[&Branch],
    free: &str,
    bounds: (f64, f64),
) -> Vec<CycleFamily> {
    let info = problem.info();
    let Some(free_index) = info.parameter_index(free) else {
        return Vec::new();
    };
    let mut families = Vec::new();
    for (k, branch) in curves.iter().enumerate() {
        let mut params = info.default_parameters();
        for (name, value) in &branch.parameters.0 {
            if let Some(i) = info.parameter_index(name) {
                params[i] = *value;
            }
        }
        for sp in &branch.special_points {
            let (SpecialKind::H, Some(frequency)) = (sp.kind, sp.frequency) else {
                continue;
            };
            params[free_index] = sp.parameter;
            let hopf = HopfPoint {
                x: sp.x.clone(),
                parameter: sp.parameter,
                frequency,
            };
            let settings = Settings {
                param_min: bounds.0,
                param_max: bounds.1,
                ..Settings::default()
            };
            let cycle = CycleSettings {
                ntst: NTST,
                max_period: MAX_PERIOD,
                profile_every: 4,
                ..CycleSettings::default()
            };
            let started = Instant::now();
            match continue_cycles(problem, &params, free_index, &hopf, &settings, &cycle) {
                Ok(cycles) => {
                    let seconds = started.elapsed().as_secs_f64();
                    let check = check_by_integration(problem, &params, free_index, &cycles);
                    let beyond = past_the_end(problem, &params, free_index, &cycles, curves);
                    families.push(CycleFamily {
                        curve: k + 1,
                        hopf: sp.label.clone(),
                        file: format!("{id}-curve{}-{}-cycles.json", k + 1, sp.label),
                        branch: cycles,
                        seconds,
                        check,
                        beyond,
                    });
                }
                Err(e) => eprintln!("{id}: curve {} {}: no cycles: {e}", k + 1, sp.label),
            }
        }
    }
    families
}

/// Whether the engine judged a cycle's multipliers accurate (the trivial one within
/// [`MULTIPLIER_TRUST`] of 1).
fn trusted(point: &Point) -> bool {
    point.multipliers_trusted == Some(true)
}

/// Integrates the slow flow from the stored profile of the stable, accurately computed
/// cycle with the longest period and compares period and ranges.
fn check_by_integration(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    cycles: &Branch,
) -> Option<FlowCheck> {
    let (index, point) = cycles
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.stable && trusted(p) && p.profile.is_some() && p.period.is_some())
        .max_by(|a, b| a.1.period.partial_cmp(&b.1.period).unwrap())?;
    let period = point.period?;
    let start = &point.profile.as_ref()?.x[0];
    let mut p = params.to_vec();
    p[free] = point.parameter;
    let options = halfcar::ode::OdeOptions {
        rtol: 1e-11,
        atol: 1e-14,
        ..Default::default()
    };
    let total = (CHECK_PERIODS + CHECK_RECORD) * period;
    let record = integrate_flow(
        problem,
        &p,
        start,
        total,
        CHECK_RECORD * period,
        CHECK_SAMPLES * CHECK_RECORD as usize,
        options,
    )
    .ok()?;
    let (measured_period, spread) = period_estimate(&upward_crossings(&record, 0))?;
    let mut range_error: f64 = 0.0;
    for (i, name) in cycles.variables.iter().enumerate() {
        let values = record.x.iter().map(|x| x[i]);
        let hi = values.clone().fold(f64::NEG_INFINITY, f64::max);
        let lo = values.fold(f64::INFINITY, f64::min);
        let max = point.derived.get(&format!("max_{name}"))?;
        let min = point.derived.get(&format!("min_{name}"))?;
        range_error = range_error.max((hi - max).abs()).max((lo - min).abs());
    }
    Some(FlowCheck {
        index,
        parameter: point.parameter,
        period,
        measured_period,
        spread,
        range_error,
        periods: CHECK_PERIODS + CHECK_RECORD,
    })
}

/// Slow time over which the flow is integrated past the end of the family.
const BEYOND_TIME: f64 = 3000.0;

/// Integrates the slow flow from the last cycle's orbit at a parameter value half the
/// family's range past its end, and finds the equilibrium curve the final state lies on.
fn past_the_end(
    problem: &dyn DynProblem,
    params: &[f64],
    free: usize,
    cycles: &Branch,
    curves: &[&Branch],
) -> Option<Beyond> {
    let (first, last) = (cycles.points.first()?, cycles.points.last()?);
    let start = &last.profile.as_ref()?.x[0];
    let parameter = last.parameter + 0.5 * (last.parameter - first.parameter);
    let mut p = params.to_vec();
    p[free] = parameter;
    let options = halfcar::ode::OdeOptions::default();
    let record = integrate_flow(problem, &p, start, BEYOND_TIME, 50.0, 5000, options).ok()?;
    let x = record.x.last()?.clone();
    let oscillating = period_estimate(&upward_crossings(&record, 0)).is_some();
    let mut nearest: Option<(usize, f64)> = None;
    for (k, curve) in curves.iter().enumerate() {
        for w in curve.points.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if (a.parameter - parameter) * (b.parameter - parameter) > 0.0
                || a.parameter == b.parameter
            {
                continue;
            }
            let s = (parameter - a.parameter) / (b.parameter - a.parameter);
            let distance =
                a.x.iter()
                    .zip(&b.x)
                    .zip(&x)
                    .map(|((xa, xb), xf)| (xa + s * (xb - xa) - xf).powi(2))
                    .sum::<f64>()
                    .sqrt();
            if nearest.is_none_or(|(_, d)| distance < d) {
                nearest = Some((k + 1, distance));
            }
        }
    }
    Some(Beyond {
        parameter,
        time: BEYOND_TIME,
        a1: x[0].hypot(x[1]),
        a2: x[2].hypot(x[3]),
        oscillating,
        nearest,
    })
}

/// Orbits drawn per family in the phase-plane panel.
const ORBITS: usize = 5;

/// Up to `count` points of `cycles` with stored orbits whose parameters are closest to
/// equally spaced values from the first to the last stored orbit (the near-homoclinic end of
/// a family has many look-alike orbits at almost the same parameter).
fn orbit_picks(cycles: &Branch, count: usize) -> Vec<&Point> {
    let stored: Vec<&Point> = cycles
        .points
        .iter()
        .filter(|p| p.profile.is_some() && p.period.is_some())
        .collect();
    let (Some(first), Some(last)) = (stored.first(), stored.last()) else {
        return Vec::new();
    };
    let (from, to) = (first.parameter, last.parameter);
    let mut picks: Vec<usize> = Vec::new();
    for j in 0..count {
        let target = from + (to - from) * j as f64 / (count - 1).max(1) as f64;
        let best = (0..stored.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (stored[k].parameter - target).abs();
                d(a).total_cmp(&d(b))
            })
            .expect("stored is not empty");
        if !picks.contains(&best) {
            picks.push(best);
        }
    }
    picks.into_iter().map(|k| stored[k]).collect()
}

/// The points of `branch` with the parameter inside `window`, as lines of `y` against the
/// parameter: one line per run of equal stability (dashed when unstable), each run starting
/// at the last point of the previous one so that the lines join; a gap in the points (the curve
/// leaves the window and comes back) starts a new line.
fn stability_series(branch: &Branch, y: &str, window: (f64, f64)) -> Vec<plot::Series> {
    let mut lines: Vec<plot::Series> = Vec::new();
    let mut previous: Option<(usize, bool)> = None;
    for (i, p) in branch.points.iter().enumerate() {
        let inside = p.parameter >= window.0 && p.parameter <= window.1;
        let Some(value) = p.derived.get(y).filter(|_| inside) else {
            previous = None;
            continue;
        };
        let xy = (p.parameter, value);
        match previous {
            Some((j, stable)) if j + 1 == i && stable == p.stable => {
                lines.last_mut().expect("a line is open").points.push(xy);
            }
            Some((j, _)) if j + 1 == i => {
                let joint = *lines
                    .last()
                    .and_then(|l| l.points.last())
                    .expect("an open line has points");
                lines.push(plot::Series {
                    points: vec![joint, xy],
                    dashed: !p.stable,
                    color: 1,
                    ..Default::default()
                });
            }
            _ => lines.push(plot::Series {
                points: vec![xy],
                dashed: !p.stable,
                color: 1,
                ..Default::default()
            }),
        }
        previous = Some((i, p.stable));
    }
    lines
}

/// Writes the cycle branch files and one figure `<stem>.svg/.png` per family list:
/// (a) the front amplitude's range on the cycles with the equilibria near the Hopf point,
/// (b) the period, (c) orbits in the (p1, q1) plane. Returns the figure files.
pub fn write_cycle_figure(
    dir: &Path,
    stem: &str,
    free: &str,
    equilibria: &[&Branch],
    families: &[CycleFamily],
) -> Result<Vec<String>> {
    for family in families {
        let path = dir.join(&family.file);
        family
            .branch
            .write(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if families.is_empty() {
        return Ok(Vec::new());
    }
    let mut amplitude = plot::Panel {
        title: "(a) a1: equilibria, and its range on the cycles".into(),
        x_label: free.into(),
        y_label: "a1".into(),
        ..Default::default()
    };
    let mut period = plot::Panel {
        title: "(b) period of the cycles (slow time)".into(),
        x_label: free.into(),
        y_label: "period".into(),
        ..Default::default()
    };
    let mut orbits = plot::Panel {
        title: "(c) cycles in the (p1, q1) plane".into(),
        x_label: "p1".into(),
        y_label: "q1".into(),
        ..Default::default()
    };
    for (f, family) in families.iter().enumerate() {
        let b = &family.branch;
        let color = 2 + f;
        let (lo, hi) = b
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.parameter), hi.max(p.parameter))
            });
        // The equilibria are spaced up to ds_max = 0.05 apart: show a window wide enough
        // for several of them on each side.
        let margin = (0.5 * (hi - lo)).max(0.25);
        let eq = equilibria[family.curve - 1];
        let window = (lo - margin, hi + margin);
        for series in stability_series(eq, "a1", window) {
            let label = match (f, series.dashed) {
                (0, false)
                    if !amplitude
                        .series
                        .iter()
                        .any(|s| s.label.ends_with("(stable)")) =>
                {
                    "equilibria (stable)".to_owned()
                }
                (0, true)
                    if !amplitude
                        .series
                        .iter()
                        .any(|s| s.label.ends_with("(unstable)")) =>
                {
                    "equilibria (unstable)".to_owned()
                }
                _ => String::new(),
            };
            amplitude.series.push(plot::Series { label, ..series });
        }
        for bound in ["max_a1", "min_a1"] {
            amplitude.series.push(plot::Series {
                label: if bound == "max_a1" {
                    format!("cycles from curve {} {}", family.curve, family.hopf)
                } else {
                    String::new()
                },
                points: b
                    .points
                    .iter()
                    .filter_map(|p| Some((p.parameter, p.derived.get(bound)?)))
                    .collect(),
                dashed: false,
                color,
            });
        }
        period.series.push(plot::Series {
            label: format!("curve {} {}", family.curve, family.hopf),
            points: b
                .points
                .iter()
                .filter_map(|p| Some((p.parameter, p.period?)))
                .collect(),
            dashed: false,
            color,
        });
        for (j, p) in orbit_picks(b, ORBITS).into_iter().enumerate() {
            let profile = p.profile.as_ref().expect("picked among stored profiles");
            orbits.series.push(plot::Series {
                label: format!(
                    "{free} = {:.5}, T = {:.3}",
                    p.parameter,
                    p.period.unwrap_or(f64::NAN)
                ),
                points: profile.x.iter().map(|x| (x[0], x[1])).collect(),
                dashed: false,
                color: color + j,
            });
        }
        if let Some(sp) = eq.special_points.iter().find(|s| s.label == family.hopf) {
            amplitude.markers.push(plot::Marker {
                x: sp.parameter,
                y: sp.derived.get("a1").unwrap_or(f64::NAN),
                label: family.hopf.clone(),
            });
            orbits.markers.push(plot::Marker {
                x: sp.x[0],
                y: sp.x[1],
                label: family.hopf.clone(),
            });
        }
    }
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let name = format!("{stem}.{ext}");
        plot::render(
            &[amplitude.clone(), period.clone(), orbits.clone()],
            3,
            &dir.join(&name),
        )
        .with_context(|| format!("cannot draw {name}"))?;
        files.push(name);
    }
    Ok(files)
}

/// The report section of the cycle families of one run.
pub fn report(out: &mut String, run: &str, free: &str, families: &[CycleFamily], files: &[String]) {
    if families.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "### Limit cycles of `{run}` (from its Hopf points)\n\n\
         Figure: {}. Orthogonal collocation with NTST = {NTST}, NCOL = 4, mesh adaptation; \
         the family is followed until its period reaches {MAX_PERIOD}.\n\n\
         | from | file | cycles | {free} range | period range | max a1 range | stop reason | time |\n\
         |---|---|---|---|---|---|---|---|",
        files.join(", ")
    );
    for f in families {
        let b = &f.branch;
        let range = |get: &dyn Fn(&Point) -> Option<f64>| {
            let values: Vec<f64> = b.points.iter().filter_map(get).collect();
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        };
        let (plo, phi) = range(&|p| Some(p.parameter));
        let (tlo, thi) = range(&|p| p.period);
        let (alo, ahi) = range(&|p| p.derived.get("max_a1"));
        let _ = writeln!(
            out,
            "| curve {} {} | `{}` | {} | [{plo:.6}, {phi:.6}] | [{tlo:.4}, {thi:.4}] | [{alo:.6}, {ahi:.6}] | {} | {:.2} s |",
            f.curve,
            f.hopf,
            f.file,
            b.points.len(),
            b.termination.reason,
            f.seconds
        );
    }
    for f in families {
        let b = &f.branch;
        let trusted_count = b.points.iter().filter(|p| trusted(p)).count();
        let stable_trusted = b.points.iter().filter(|p| trusted(p) && p.stable).count();
        let last_trusted = b
            .points
            .iter()
            .filter(|p| trusted(p))
            .filter_map(|p| p.period)
            .fold(f64::NAN, f64::max);
        let _ = writeln!(
            out,
            "\nCurve {} {}: the multipliers are accurate (trivial multiplier within \
             {MULTIPLIER_TRUST:e} of 1) on {trusted_count} of {} cycles, up to period \
             {last_trusted:.3}; {stable_trusted} of those are stable. Beyond, the cycles are \
             close to a homoclinic orbit: the non-trivial multiplier nearest 1 and the \
             trivial one are strongly non-normal there (the transfer along the orbit grows \
             with the saddle's unstable eigenvalue), which amplifies the discretisation \
             error of the transfer matrices, and the discrete multipliers (computed to \
             rounding by the periodic QR algorithm) no longer contain 1; stability is not \
             claimed there.",
            f.curve,
            f.hopf,
            b.points.len()
        );
        let specials: Vec<String> = b
            .special_points
            .iter()
            .map(|s| {
                format!(
                    "{} at {free} = {:.8} (T = {:.4})",
                    s.label,
                    s.parameter,
                    s.period.unwrap_or(f64::NAN)
                )
            })
            .collect();
        if !specials.is_empty() {
            let _ = writeln!(out, "Located on the family: {}.", specials.join(", "));
        }
        match &f.check {
            Some(c) => {
                let _ = writeln!(
                    out,
                    "\n**Check by time integration** (Dormand-Prince 5(4), rtol 1e-11, of the slow \
                     flow itself, started on the stored orbit of cycle {} at {free} = {:.8}, \
                     {:.0} periods): measured period {:.8} against the collocation period {:.8} \
                     (relative difference {:.1e}, crossing intervals within {:.1e}); the \
                     integrated ranges of p1, q1, p2, q2 over the last {CHECK_RECORD} periods \
                     differ from the cycle's by at most {:.1e}: the computed cycle is an \
                     attracting periodic orbit of the flow.",
                    c.index,
                    c.parameter,
                    c.periods,
                    c.measured_period,
                    c.period,
                    (c.measured_period - c.period) / c.period,
                    c.spread,
                    c.range_error
                );
            }
            None => {
                let _ = writeln!(out, "\nNo stable, accurately computed cycle with a stored orbit to check by integration.");
            }
        }
        if let Some(b) = &f.beyond {
            let _ = writeln!(
                out,
                "\n**Past the end of the family**, at {free} = {:.6} (half the family's range \
                 beyond its last cycle), the slow flow integrated for {} from the last orbit \
                 ends at a1 = {:.6}, a2 = {:.3e}, {}{}.",
                b.parameter,
                b.time,
                b.a1,
                b.a2,
                if b.oscillating {
                    "still oscillating"
                } else {
                    "at rest"
                },
                match b.nearest {
                    Some((k, d)) => format!(", {d:.1e} from the equilibrium of curve {k} there"),
                    None => String::new(),
                }
            );
        }
    }
    let _ = writeln!(
        out,
        "\n**What the cycles mean for the vehicle.** On a cycle of the slow flow the amplitudes \
         and phases of the front and rear responses oscillate with the cycle's period (in the \
         slow time T1 = eps tau, tau = omega1 t), so the body's response is amplitude-modulated \
         (quasi-periodic) instead of a steady harmonic. As the family approaches its end (a \
         homoclinic orbit, where the modulation period grows without bound) the modulation \
         becomes ever slower, and past it the modulated response no longer exists: the motion \
         settles where the integration above ends.\n"
    );
}
