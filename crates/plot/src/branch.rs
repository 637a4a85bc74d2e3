//! Panels from branch files: stable solid, unstable dashed, special points labelled.

use continuation::{Branch, SpecialPoint};

use crate::{Marker, Panel, PlotError, Series};

/// The names that can be an axis for `branch`: the continuation parameter(s), the state
/// variables, the derived quantities, `period` on a cycle branch, then the other (fixed)
/// parameters.
pub fn available_quantities(branch: &Branch) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    let mut push = |n: &str| {
        if !names.iter().any(|m| m == n) {
            names.push(n.to_owned());
        }
    };
    push(&branch.continuation_parameter);
    for n in branch.continuation_parameters.iter().flatten() {
        push(n);
    }
    for n in &branch.variables {
        push(n);
    }
    for n in &branch.derived {
        push(n);
    }
    if branch.points.iter().any(|p| p.period.is_some()) {
        push("period");
    }
    for (n, _) in &branch.parameters.0 {
        push(n);
    }
    names
}

/// The value of quantity `name` at a special point (same rules as [`Branch::quantity`]).
fn special_quantity(branch: &Branch, sp: &SpecialPoint, name: &str) -> Option<f64> {
    if let Some(i) = branch.variables.iter().position(|v| v == name) {
        return sp.x.get(i).copied();
    }
    if let Some(v) = sp.derived.get(name) {
        return Some(v);
    }
    if name == "period" {
        if let Some(v) = sp.period {
            return Some(v);
        }
    }
    if let Some(v) = sp.parameters.as_ref().and_then(|p| p.get(name)) {
        return Some(v);
    }
    if name == branch.continuation_parameter {
        return Some(sp.parameter);
    }
    if branch.derived.iter().any(|d| d == name) {
        return None;
    }
    branch.parameters.get(name)
}

/// One panel of `branches` (each with the name shown in the legend: file or problem) with
/// quantity `x` across and `y` up.
///
/// Each branch has its own colour; it is split into runs by stability, stable runs drawn
/// solid and unstable runs dashed. Neighbouring runs join (the line is unbroken) at the
/// special point located between them when there is one (so the style changes at the Hopf
/// point or fold, not at the next computed point), else at the last point of the first run. Special points become markers labelled with their label (`LP1`, `H1`, ...).
/// The legend names each branch with a solid line of its colour; when any branch has an
/// unstable part, two black legend-only entries explain the line styles.
/// The axis labels are the quantity names. An unknown name gives
/// [`PlotError::UnknownQuantity`] listing the available ones.
pub fn branch_panel(branches: &[(&str, &Branch)], x: &str, y: &str) -> Result<Panel, PlotError> {
    let mut panel = Panel {
        title: String::new(),
        x_label: x.to_owned(),
        y_label: y.to_owned(),
        series: Vec::new(),
        markers: Vec::new(),
    };
    let mut any_unstable = false;
    for (i, (name, branch)) in branches.iter().enumerate() {
        let available = available_quantities(branch);
        for axis in [x, y] {
            if !available.iter().any(|n| n == axis) {
                return Err(PlotError::UnknownQuantity {
                    branch: (*name).to_owned(),
                    name: axis.to_owned(),
                    available,
                });
            }
        }
        let color = crate::curve_color(i);
        let value = |p, q: &str| branch.quantity(p, q).unwrap_or(f64::NAN);
        // Legend-only entry in solid style: the runs themselves carry no label.
        panel.series.push(Series {
            label: (*name).to_owned(),
            points: Vec::new(),
            dashed: false,
            color,
        });
        // Where stability changes between points k-1 and k, a special point located in
        // between (index k-1) is the junction; otherwise the runs share point k-1.
        let junction = |before: usize| -> Option<(f64, f64)> {
            branch
                .special_points
                .iter()
                .filter(|sp| sp.index == before)
                .find_map(|sp| {
                    let q = (
                        special_quantity(branch, sp, x)?,
                        special_quantity(branch, sp, y)?,
                    );
                    (q.0.is_finite() && q.1.is_finite()).then_some(q)
                })
        };
        let mut current: Option<Series> = None;
        for (k, point) in branch.points.iter().enumerate() {
            let xy = (value(point, x), value(point, y));
            let dashed = !point.stable;
            match current.as_mut() {
                Some(s) if s.dashed == dashed => s.points.push(xy),
                _ => {
                    let mut points = Vec::new();
                    if let Some(mut prev) = current.take() {
                        let before = branch.points[k - 1].index;
                        let join = junction(before).or_else(|| prev.points.last().copied());
                        if let Some(join) = join {
                            if prev.points.last() != Some(&join) {
                                prev.points.push(join);
                            }
                            points.push(join);
                        }
                        panel.series.push(prev);
                    }
                    points.push(xy);
                    current = Some(Series {
                        label: String::new(),
                        points,
                        dashed,
                        color,
                    });
                }
            }
            any_unstable |= dashed;
        }
        if let Some(last) = current {
            panel.series.push(last);
        }
        for sp in &branch.special_points {
            let (Some(mx), Some(my)) = (
                special_quantity(branch, sp, x),
                special_quantity(branch, sp, y),
            ) else {
                continue;
            };
            let label = if sp.label.is_empty() {
                sp.kind.code().to_owned()
            } else {
                sp.label.clone()
            };
            panel.markers.push(Marker {
                x: mx,
                y: my,
                label,
            });
        }
    }
    if any_unstable {
        for (label, dashed) in [("stable", false), ("unstable", true)] {
            panel.series.push(Series {
                label: label.to_owned(),
                points: Vec::new(),
                dashed,
                color: 0,
            });
        }
    }
    Ok(panel)
}
