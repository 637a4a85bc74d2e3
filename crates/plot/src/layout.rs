//! Layout helpers for figures of several curves: one colour per curve, curves grouped by
//! size for enlarged panels, and axes shifted when they span a tiny range far from zero.

use crate::{Panel, PALETTE};

/// Colour index in [`PALETTE`] of the `k`-th curve of a figure (from 0): the colours after
/// black, in turn. [`crate::branch_panel`] gives the `k`-th branch of a panel this colour, so
/// a curve keeps its colour in every panel that uses the same `k`.
pub fn curve_color(k: usize) -> usize {
    1 + k % (PALETTE.len() - 1)
}

/// Groups items `(id, size)` by the order of magnitude `floor(log10 size)` of their
/// (positive) size, largest order first; within a group the ids keep their input order.
/// Sizes that are zero, negative or not finite form the last group. Used to draw curves of
/// similar size together in an enlarged panel.
pub fn group_by_magnitude(items: &[(usize, f64)]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(i32, Vec<usize>)> = Vec::new();
    for &(id, size) in items {
        let order = if size > 0.0 && size.is_finite() {
            size.log10().floor() as i32
        } else {
            i32::MIN
        };
        match groups.iter_mut().find(|(o, _)| *o == order) {
            Some((_, g)) => g.push(id),
            None => groups.push((order, vec![id])),
        }
    }
    groups.sort_by_key(|(o, _)| std::cmp::Reverse(*o));
    groups.into_iter().map(|(_, g)| g).collect()
}

/// When an axis of `panel` spans a range narrower than `1e-3` of its centre (tick labels
/// would need more digits than fit), shifts its series and markers by a round offset `c`
/// (the centre rounded to the order of magnitude of the span) and names the axis
/// `label - (c)`. Axes with a wider range, or no finite span, are left as they are.
pub fn recenter(panel: &mut Panel) {
    for axis in 0..2 {
        let coordinate = |p: &(f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let (lo, hi) = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .map(coordinate)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let span = hi - lo;
        let center = 0.5 * (lo + hi);
        if !(span > 0.0 && span.is_finite()) || span >= 1e-3 * center.abs() {
            continue;
        }
        let unit = 10f64.powf(span.log10().floor());
        let offset = (center / unit).round() * unit;
        let shift = |v: &mut f64| *v -= offset;
        for s in &mut panel.series {
            for p in &mut s.points {
                shift(if axis == 0 { &mut p.0 } else { &mut p.1 });
            }
        }
        for m in &mut panel.markers {
            shift(if axis == 0 { &mut m.x } else { &mut m.y });
        }
        let label = if axis == 0 {
            &mut panel.x_label
        } else {
            &mut panel.y_label
        };
        let decimals = (-unit.log10()).clamp(0.0, 15.0) as usize;
        *label = format!("{label} - ({offset:.decimals$})");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Marker, Series};

    #[test]
    fn curve_colors_skip_black_and_repeat() {
        let n = PALETTE.len() - 1;
        assert_eq!(curve_color(0), 1);
        assert_eq!(curve_color(n - 1), n);
        assert_eq!(curve_color(n), 1);
        assert!((0..50).all(|k| curve_color(k) != 0));
    }

    #[test]
    fn groups_follow_the_order_of_magnitude_largest_first() {
        let items = [(0, 0.004), (1, 0.5), (2, 0.007), (3, 0.0), (4, 0.2)];
        assert_eq!(
            group_by_magnitude(&items),
            vec![vec![1, 4], vec![0, 2], vec![3]]
        );
        assert!(group_by_magnitude(&[]).is_empty());
    }

    fn panel(points: Vec<(f64, f64)>) -> Panel {
        Panel {
            x_label: "sigma".into(),
            y_label: "a2".into(),
            series: vec![Series {
                points,
                ..Default::default()
            }],
            markers: vec![Marker {
                x: -58.7401,
                y: 0.5,
                label: "LP1".into(),
            }],
            ..Default::default()
        }
    }

    #[test]
    fn a_narrow_axis_far_from_zero_is_shifted_and_relabelled() {
        // x spans 2e-4 around -58.74: shifted by -58.7400 (span 2e-4 -> unit 1e-4).
        let mut p = panel(vec![(-58.7402, 0.0), (-58.7400, 1.0)]);
        recenter(&mut p);
        assert_eq!(p.x_label, "sigma - (-58.7401)");
        let xs: Vec<f64> = p.series[0].points.iter().map(|q| q.0).collect();
        assert!(
            (xs[0] + 1e-4).abs() < 1e-9 && (xs[1] - 1e-4).abs() < 1e-9,
            "{xs:?}"
        );
        assert!(p.markers[0].x.abs() < 1e-9, "{}", p.markers[0].x);
        // y spans 1 around 0.5: left alone.
        assert_eq!(p.y_label, "a2");
        assert_eq!(p.series[0].points[1].1, 1.0);
    }

    #[test]
    fn a_wide_or_empty_axis_is_left_alone() {
        let mut p = panel(vec![(-60.0, 0.0), (-50.0, 1.0)]);
        let before = p.clone();
        recenter(&mut p);
        assert_eq!(p, before);
        let mut empty = panel(Vec::new());
        let before = empty.clone();
        recenter(&mut empty);
        assert_eq!(empty, before);
    }
}
