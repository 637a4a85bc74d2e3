//! Panels of periodic orbits: the stored profiles of chosen cycles of a cycle branch, one
//! state variable against another (a phase portrait) or against the time `t`.

use continuation::{Branch, Profile};

use crate::{Panel, PlotError, Series};

/// The name of the time axis: `t` runs over one period, `0 <= t <= T`.
pub const TIME: &str = "t";

/// A panel of the cycles of `branch` (shown as `name` in messages) chosen by `selectors`:
/// a special point's label (`LPC1`, `PD1`, ...), a point index (`12`), or `all` for every
/// point with a stored profile. `x` and `y` are state variables or `t`. Each orbit is one
/// solid line (dashed when unstable) labelled with the parameter and the period.
pub fn orbit_panel(
    name: &str,
    branch: &Branch,
    selectors: &[String],
    x: &str,
    y: &str,
) -> Result<Panel, PlotError> {
    let axis = |q: &str| -> Result<Option<usize>, PlotError> {
        if q == TIME {
            return Ok(None);
        }
        match branch.variables.iter().position(|v| v == q) {
            Some(i) => Ok(Some(i)),
            None => Err(PlotError::UnknownQuantity {
                branch: name.to_owned(),
                name: q.to_owned(),
                available: std::iter::once(TIME.to_owned())
                    .chain(branch.variables.iter().cloned())
                    .collect(),
            }),
        }
    };
    let (ax, ay) = (axis(x)?, axis(y)?);
    let stored: Vec<usize> = branch
        .points
        .iter()
        .filter(|p| p.profile.is_some())
        .map(|p| p.index)
        .collect();
    let mut orbits: Vec<(String, &Profile, f64, bool)> = Vec::new();
    let label = |parameter: f64, period: Option<f64>| {
        format!(
            "{} = {parameter:.6}, T = {:.6}",
            branch.continuation_parameter,
            period.unwrap_or(f64::NAN)
        )
    };
    for selector in selectors {
        if selector == "all" {
            for p in branch.points.iter().filter(|p| p.profile.is_some()) {
                let profile = p.profile.as_ref().expect("filtered");
                orbits.push((
                    label(p.parameter, p.period),
                    profile,
                    p.period.unwrap_or(f64::NAN),
                    p.stable,
                ));
            }
        } else if let Some(sp) = branch.special_points.iter().find(|s| s.label == *selector) {
            let profile = sp.profile.as_ref().ok_or_else(|| PlotError::NoOrbit {
                branch: name.to_owned(),
                message: format!("{selector} has no orbit profile (not a cycle branch?)"),
            })?;
            let stable = sp.multipliers.len() > 1 && {
                // Stable when every multiplier but the one closest to 1 is inside the circle.
                let mut moduli: Vec<(f64, f64)> = sp
                    .multipliers
                    .iter()
                    .map(|m| ((m[0] - 1.0).hypot(m[1]), m[0].hypot(m[1])))
                    .collect();
                moduli.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
                moduli[1..].iter().all(|m| m.1 < 1.0)
            };
            orbits.push((
                format!("{selector}: {}", label(sp.parameter, sp.period)),
                profile,
                sp.period.unwrap_or(f64::NAN),
                stable,
            ));
        } else if let Ok(index) = selector.parse::<usize>() {
            let point = branch.points.iter().find(|p| p.index == index);
            match point.and_then(|p| p.profile.as_ref().map(|profile| (p, profile))) {
                Some((p, profile)) => orbits.push((
                    format!("#{index}: {}", label(p.parameter, p.period)),
                    profile,
                    p.period.unwrap_or(f64::NAN),
                    p.stable,
                )),
                None => {
                    return Err(PlotError::NoOrbit {
                        branch: name.to_owned(),
                        message: format!(
                            "point {index} has no stored orbit profile; points with profiles: {}",
                            list(&stored)
                        ),
                    })
                }
            }
        } else {
            let labels: Vec<&str> = branch
                .special_points
                .iter()
                .filter(|s| s.profile.is_some())
                .map(|s| s.label.as_str())
                .collect();
            return Err(PlotError::NoOrbit {
                branch: name.to_owned(),
                message: format!(
                    "no orbit '{selector}': give a special point label ({}), a point index ({}) or 'all'",
                    if labels.is_empty() { "none".to_owned() } else { labels.join(", ") },
                    list(&stored)
                ),
            });
        }
    }
    if orbits.is_empty() {
        return Err(PlotError::NoOrbit {
            branch: name.to_owned(),
            message: "no orbit profiles stored (is this a cycle branch?)".into(),
        });
    }
    let mut panel = Panel {
        title: String::new(),
        x_label: x.to_owned(),
        y_label: y.to_owned(),
        series: Vec::new(),
        markers: Vec::new(),
    };
    for (i, (label, profile, period, stable)) in orbits.into_iter().enumerate() {
        let coordinate = |axis: Option<usize>, k: usize| match axis {
            None => profile.t[k] * period,
            Some(v) => profile.x[k][v],
        };
        panel.series.push(Series {
            label,
            points: (0..profile.t.len())
                .map(|k| (coordinate(ax, k), coordinate(ay, k)))
                .collect(),
            dashed: !stable,
            color: 1 + i % (crate::PALETTE.len() - 1),
        });
    }
    Ok(panel)
}

fn list(indices: &[usize]) -> String {
    if indices.is_empty() {
        return "none".into();
    }
    indices
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
