//! The figures as panels ([`plot::Panel`]): for each thesis figure the computed curves of
//! its runs (stable solid, unstable dashed, each curve in its own colour, special points
//! other than neutral saddles marked) over the equations of motion's responses from them
//! (black), with enlarged panels of the isolas; for each run with cycles, the cycle
//! families; and for each run with a homoclinic curve, its plane.

use continuation::{Branch, Point, SpecialKind};
use plot::{Marker, Panel, PlotError, Series};

use super::cycles::CycleFamily;
use super::full_model::FullModel;
use super::search::Curve;
use super::thesis::FigureSpec;
use super::two_parameter::{self, TwoParameter};
use super::RunResult;

pub use plot::{Figure, FORMATS};

/// Derived quantity `name` of point `k` of `branch` (NaN when missing).
pub(super) fn derived(branch: &Branch, k: usize, name: &str) -> f64 {
    branch.quantity(&branch.points[k], name).unwrap_or(f64::NAN)
}

/// A curve's name in legends and tables.
pub(super) fn curve_name(k: usize, curve: &Curve) -> String {
    format!(
        "curve {}{}",
        k + 1,
        if curve.is_closed() { " (isola)" } else { "" }
    )
}

/// A panel of the curves `which` (indices into `curves`) with `y` against `free`, each
/// curve in its own colour (the same in every panel of the figure), special points other
/// than neutral saddles marked (prefixed by the curve number when the run has several),
/// and the drawn responses of `full` from those curves in black beneath them.
fn curves_panel(
    (curves, full): (&[Curve], &FullModel),
    which: &[usize],
    free: &str,
    y: &str,
    title: String,
    with_markers: &dyn Fn(usize) -> bool,
) -> Result<Panel, PlotError> {
    let names: Vec<String> = which.iter().map(|&k| curve_name(k, &curves[k])).collect();
    let named: Vec<(&str, &Branch)> = names
        .iter()
        .zip(which)
        .map(|(n, &k)| (n.as_str(), &curves[k].branch))
        .collect();
    let mut panel = plot::branch_panel(&named, free, y)?;
    panel.title = title;
    let palette = plot::PALETTE.len() - 1;
    for series in &mut panel.series {
        if series.color != 0 && which.len() <= palette {
            series.color = plot::curve_color(which[series.color - 1]);
        }
    }
    let mut markers = Vec::new();
    for &k in which {
        if !with_markers(k) {
            continue;
        }
        for sp in &curves[k].branch.special_points {
            if sp.kind == SpecialKind::NSE {
                continue;
            }
            let Some(value) = sp.derived.get(y) else {
                continue;
            };
            let label = if curves.len() > 1 {
                format!("c{} {}", k + 1, sp.label)
            } else {
                sp.label.clone()
            };
            markers.push(Marker {
                x: sp.parameter,
                y: value,
                label,
            });
        }
    }
    panel.markers = markers;
    // Beneath the slow-flow curves, so that the equations of motion show where they differ.
    let mut beneath = Vec::new();
    for (_, response) in full.drawn() {
        if !which.contains(&(response.curve - 1)) {
            continue;
        }
        let window = (f64::NEG_INFINITY, f64::INFINITY);
        for mut series in stability_series(&response.branch, y, window) {
            series.color = 0;
            if beneath.is_empty() {
                series.label = format!("equations of motion, eps = {:e}", response.eps);
            }
            beneath.push(series);
        }
    }
    panel.series.splice(0..0, beneath);
    Ok(panel)
}

/// The closed curves grouped by the order of magnitude of the mean of `|y|` on them (so that
/// an enlarged panel shows curves of similar size together).
fn isola_groups(curves: &[Curve], y: &str) -> Vec<Vec<usize>> {
    let sizes: Vec<(usize, f64)> = curves
        .iter()
        .enumerate()
        .filter(|(_, c)| c.is_closed())
        .map(|(k, c)| {
            let b = &c.branch;
            let mean = (0..b.points.len())
                .map(|i| derived(b, i, y).abs())
                .sum::<f64>()
                / b.points.len().max(1) as f64;
            (k, mean)
        })
        .collect();
    plot::group_by_magnitude(&sizes)
}

/// The figure of thesis figure `fig` from the curves of its runs; `None` when no run has a
/// curve. One row per plotted quantity: the full panel, then enlarged panels of the isolas;
/// without enlarged panels all panels side by side.
pub fn equilibrium_figure(
    fig: &FigureSpec,
    runs: &[RunResult],
) -> Result<Option<Figure>, PlotError> {
    let mut rows: Vec<Vec<Panel>> = Vec::new();
    for (spec, run) in fig.runs.iter().zip(runs) {
        let curves = &run.curves;
        if curves.is_empty() {
            continue;
        }
        for (amplitude, caption) in spec.panels {
            let y = amplitude.name();
            let groups = if curves.len() > 1 {
                isola_groups(curves, y)
            } else {
                Vec::new()
            };
            let enlarged = !groups.is_empty();
            // The full panel leaves out isolas far larger in `y` than every open curve (they
            // would flatten the open curves to a line); the enlarged panels show them.
            let largest = |k: usize| {
                let b = &curves[k].branch;
                (0..b.points.len()).fold(0.0f64, |m, i| m.max(derived(b, i, y).abs()))
            };
            let open_max = (0..curves.len())
                .filter(|&k| !curves[k].is_closed())
                .map(largest)
                .fold(f64::NAN, f64::max);
            let (shown, left_out): (Vec<usize>, Vec<usize>) = (0..curves.len()).partition(|&k| {
                !curves[k].is_closed() || open_max.is_nan() || largest(k) <= 10.0 * open_max
            });
            let title = if left_out.is_empty() {
                (*caption).to_owned()
            } else {
                let list: Vec<String> = left_out.iter().map(|k| (k + 1).to_string()).collect();
                format!("{caption}; isolas {}: right", list.join(", "))
            };
            // With enlarged panels the full panel leaves the isolas' labels out.
            let mut row = vec![curves_panel(
                (curves, &run.full_model),
                &shown,
                spec.free,
                y,
                title,
                &|k| !(enlarged && curves[k].is_closed()),
            )?];
            for group in groups {
                let list: Vec<String> = group.iter().map(|k| (k + 1).to_string()).collect();
                let mut panel = curves_panel(
                    (curves, &run.full_model),
                    &group,
                    spec.free,
                    y,
                    format!("{caption}: isola(s) {} enlarged", list.join(", ")),
                    &|_| true,
                )?;
                plot::recenter(&mut panel);
                row.push(panel);
            }
            rows.push(row);
        }
    }
    if rows.is_empty() {
        return Ok(None);
    }
    let widest = rows.iter().map(Vec::len).max().unwrap_or(1);
    let panels: Vec<Panel> = rows.into_iter().flatten().collect();
    let columns = if widest == 1 {
        panels.len().min(3)
    } else {
        widest
    };
    Ok(Some(Figure {
        stem: fig.id.to_owned(),
        panels,
        columns,
    }))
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
fn stability_series(branch: &Branch, y: &str, window: (f64, f64)) -> Vec<Series> {
    let mut lines: Vec<Series> = Vec::new();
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
                lines.push(Series {
                    points: vec![joint, xy],
                    dashed: !p.stable,
                    color: 1,
                    ..Default::default()
                });
            }
            _ => lines.push(Series {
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

/// The figure `<stem>` of the cycle families of one run (`None` without families):
/// (a) the front amplitude's range on the cycles with the equilibria near the Hopf point,
/// (b) the period, (c) orbits in the (p1, q1) plane.
pub fn cycle_figure(
    stem: String,
    free: &str,
    equilibria: &[Curve],
    families: &[CycleFamily],
) -> Option<Figure> {
    if families.is_empty() {
        return None;
    }
    let mut amplitude = Panel {
        title: "(a) a1: equilibria, and its range on the cycles".into(),
        x_label: free.into(),
        y_label: "a1".into(),
        ..Default::default()
    };
    let mut period = Panel {
        title: "(b) period of the cycles (slow time)".into(),
        x_label: free.into(),
        y_label: "period".into(),
        ..Default::default()
    };
    let mut orbits = Panel {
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
        let eq = &equilibria[family.curve - 1].branch;
        let window = (lo - margin, hi + margin);
        for series in stability_series(eq, "a1", window) {
            let has = |suffix: &str| amplitude.series.iter().any(|s| s.label.ends_with(suffix));
            let label = match (f, series.dashed) {
                (0, false) if !has("(stable)") => "equilibria (stable)".to_owned(),
                (0, true) if !has("(unstable)") => "equilibria (unstable)".to_owned(),
                _ => String::new(),
            };
            amplitude.series.push(Series { label, ..series });
        }
        for bound in ["max_a1", "min_a1"] {
            amplitude.series.push(Series {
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
        period.series.push(Series {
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
            orbits.series.push(Series {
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
            amplitude.markers.push(Marker {
                x: sp.parameter,
                y: sp.derived.get("a1").unwrap_or(f64::NAN),
                label: family.hopf.clone(),
            });
            orbits.markers.push(Marker {
                x: sp.x[0],
                y: sp.x[1],
                label: family.hopf.clone(),
            });
        }
    }
    Some(Figure {
        stem,
        panels: vec![amplitude, period, orbits],
        columns: 3,
    })
}

/// Orbits drawn in the phase-plane panel of a homoclinic curve.
const HOMOCLINIC_ORBITS: usize = 5;

/// The `(first, second)` parameter pairs of a plane curve's points.
fn plane_points(branch: &Branch) -> Vec<(f64, f64)> {
    branch
        .points
        .iter()
        .map(|p| {
            let second = p
                .parameters
                .as_ref()
                .and_then(|v| v.get(two_parameter::SECOND))
                .unwrap_or(f64::NAN);
            (p.parameter, second)
        })
        .collect()
}

/// The Hopf curve as lines: solid where the critical eigenvalues are `+-i omega`, dashed
/// where they are a real pair `+-lambda` (the neutral saddles past a Bogdanov-Takens
/// point, which the same equations continue).
fn hopf_series(curve: &two_parameter::PlaneCurve, color: usize) -> Vec<Series> {
    let mut lines: Vec<Series> = Vec::new();
    let xy = plane_points(&curve.branch);
    for (p, &xy) in curve.branch.points.iter().zip(&xy) {
        let dashed = two_parameter::critical_frequency(&p.eigenvalues).is_none();
        match lines.last_mut() {
            Some(line) if line.dashed == dashed => line.points.push(xy),
            last => {
                let joint = last.and_then(|l| l.points.last().copied());
                lines.push(Series {
                    points: joint.into_iter().chain([xy]).collect(),
                    dashed,
                    color,
                    ..Default::default()
                });
            }
        }
    }
    if let Some(first) = lines.iter_mut().find(|l| !l.dashed) {
        first.label = format!("Hopf curve from {}", curve.from);
    }
    if let Some(first) = lines.iter_mut().find(|l| l.dashed) {
        first.label = "neutral saddles (same curve)".into();
    }
    lines
}

/// The figure `<stem>` of a run's planes (`None` without any): (a) the fold, Hopf and
/// homoclinic curves in the plane of `free` and `F` with their codimension-two points,
/// (b) the saddle quantity along the homoclinic curves, (c) orbits of the homoclinic
/// curves in the (p1, q1) plane.
pub fn plane_figure(stem: String, free: &str, planes: &[TwoParameter]) -> Option<Figure> {
    if planes.is_empty() {
        return None;
    }
    let second = two_parameter::SECOND;
    let mut plane = Panel {
        title: format!("(a) curves in ({free}, {second})"),
        x_label: free.into(),
        y_label: second.into(),
        ..Default::default()
    };
    let mut quantity = Panel {
        title: "(b) saddle quantity along the homoclinic curve".into(),
        x_label: second.into(),
        y_label: "saddle quantity".into(),
        ..Default::default()
    };
    let mut orbits = Panel {
        title: "(c) homoclinic orbits in the (p1, q1) plane".into(),
        x_label: "p1".into(),
        y_label: "q1".into(),
        ..Default::default()
    };
    for (k, two) in planes.iter().enumerate() {
        // Each curve in its colour: the homoclinic ones 1 and 4, Hopf 2, folds 3.
        let colored = [
            (Some(&two.homoclinic), 1),
            (two.from_bogdanov_takens.as_ref(), 4),
            (two.hopf.as_ref(), 2),
        ];
        let folds = two.folds.iter().map(|c| (Some(c), 3));
        for (curve, color) in colored.into_iter().chain(folds) {
            let Some(curve) = curve else { continue };
            if curve.kind == two_parameter::PlaneKind::Hopf {
                plane.series.extend(hopf_series(curve, color + 3 * k));
            } else {
                plane.series.push(Series {
                    label: format!("{} curve from {}", curve.kind, curve.from),
                    points: plane_points(&curve.branch),
                    dashed: false,
                    color: color + 3 * k,
                });
            }
            for sp in &curve.branch.special_points {
                if sp.kind == SpecialKind::UZ {
                    continue;
                }
                let Some(y) = sp.parameters.as_ref().and_then(|v| v.get(second)) else {
                    continue;
                };
                // A point both curves locate (a Bogdanov-Takens point) is marked once.
                let label = sp.label.clone();
                if plane
                    .markers
                    .iter()
                    .any(|m| m.label == label && (m.x - sp.parameter).abs() < 1e-6)
                {
                    continue;
                }
                plane.markers.push(Marker {
                    x: sp.parameter,
                    y,
                    label,
                });
            }
        }
        let h = &two.homoclinic.branch;
        quantity.series.push(Series {
            label: format!("from {}", two.homoclinic.from),
            points: h
                .points
                .iter()
                .filter_map(|p| {
                    let second = p.parameters.as_ref()?.get(second)?;
                    Some((second, p.derived.get("saddle_quantity")?))
                })
                .collect(),
            dashed: false,
            color: 1 + 3 * k,
        });
        for sp in h
            .special_points
            .iter()
            .filter(|s| s.kind.is_neutral_saddle())
        {
            if let Some(y) = sp.parameters.as_ref().and_then(|v| v.get(second)) {
                quantity.markers.push(Marker {
                    x: y,
                    y: 0.0,
                    label: sp.label.clone(),
                });
            }
        }
        let stored: Vec<&Point> = h.points.iter().filter(|p| p.profile.is_some()).collect();
        let second_at = |p: &Point| {
            p.parameters
                .as_ref()
                .and_then(|v| v.get(second))
                .unwrap_or(f64::NAN)
        };
        let (lo, hi) = stored
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(second_at(p)), hi.max(second_at(p)))
            });
        // Nearest to equally spaced values of the second parameter (the curve may crowd
        // many look-alike points where its steps are small).
        let mut picks: Vec<usize> = Vec::new();
        for j in 0..HOMOCLINIC_ORBITS {
            let target = lo + (hi - lo) * j as f64 / (HOMOCLINIC_ORBITS - 1) as f64;
            let best = (0..stored.len()).min_by(|&a, &b| {
                (second_at(stored[a]) - target)
                    .abs()
                    .total_cmp(&(second_at(stored[b]) - target).abs())
            });
            if let Some(best) = best.filter(|b| !picks.contains(b)) {
                picks.push(best);
            }
        }
        for (j, &k) in picks.iter().enumerate() {
            let p = stored[k];
            let profile = p.profile.as_ref().expect("filtered on stored profiles");
            orbits.series.push(Series {
                label: format!(
                    "{free} = {:.4}, {second} = {:.4}",
                    p.parameter,
                    second_at(p)
                ),
                points: profile.x.iter().map(|x| (x[0], x[1])).collect(),
                dashed: false,
                color: 2 + j,
            });
        }
    }
    Some(Figure {
        stem,
        panels: vec![plane, quantity, orbits],
        columns: 3,
    })
}
