//! Drawing panels with plotters, the same code for SVG and PNG.

use std::path::Path;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::{Marker, Panel, PlotError, Series};

/// The line colours, indexed by [`Series::color`] modulo the length; 0 is black, then a
/// colour-blind-friendly sequence.
pub const PALETTE: [(u8, u8, u8); 9] = [
    (0, 0, 0),
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (23, 190, 207),
    (227, 119, 194),
];

/// The bundled font (DejaVu Sans; licence in `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Size of one panel in pixels.
const PANEL_W: u32 = 800;
const PANEL_H: u32 = 560;
// Font sizes as plotters takes them (it draws text at size / 1.24 pixels per em).
const TITLE_SIZE: f64 = 28.0;
const DESC_SIZE: f64 = 23.0;
const TICK_SIZE: f64 = 19.0;
const LEGEND_SIZE: f64 = 19.0;
const MARKER_SIZE: f64 = 18.0;
/// Most tick labels asked for on each axis (plotters picks a 1-2-5 step giving at most this).
const TICKS: usize = 10;

fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled file is a valid TrueType font; a failure would show as missing text
        // (a drawing error), never as a panic.
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

enum Format {
    Svg,
    Png,
}

/// Draws `panels` into one figure at `path`, `columns` panels a row (at least 1), in SVG or
/// PNG according to the file's extension (`.svg`, `.png`, any case). The folder is created
/// if needed. Each panel is 800 x 560 pixels. In SVG the markers carry tooltips (see
/// [`svg_string`]).
pub fn render(panels: &[Panel], columns: usize, path: &Path) -> Result<(), PlotError> {
    let name = path.display().to_string();
    let format = match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("svg") => Format::Svg,
        Some("png") => Format::Png,
        _ => return Err(PlotError::UnknownFormat(name)),
    };
    if panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: name.clone(),
            source,
        })?;
    }
    ensure_font();
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (PANEL_W * columns as u32, PANEL_H * rows as u32);
    let draw_err = |message: String| PlotError::Draw {
        path: name.clone(),
        message,
    };
    match format {
        Format::Svg => {
            let svg = svg_string(panels, columns).map_err(|e| match e {
                PlotError::Draw { message, .. } => draw_err(message),
                other => other,
            })?;
            std::fs::write(path, svg).map_err(|source| PlotError::Io {
                path: name.clone(),
                source,
            })
        }
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_figure(&root, panels, rows, columns).map_err(draw_err)?;
            root.present().map_err(|e| draw_err(e.to_string()))
        }
    }
}

/// Draws `panels` into an SVG document, `columns` panels a row, like [`render`]. Every
/// marker carries its label and coordinates (with the axis names) as a tooltip: an SVG
/// `<title>` on a transparent circle over the point, shown by browsers on hover.
pub fn svg_string(panels: &[Panel], columns: usize) -> Result<String, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::NoPanels);
    }
    ensure_font();
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (PANEL_W * columns as u32, PANEL_H * rows as u32);
    let draw_err = |message: String| PlotError::Draw {
        path: "(svg)".into(),
        message,
    };
    let mut svg = String::new();
    let tips = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let tips = draw_figure(&root, panels, rows, columns).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(e.to_string()))?;
        tips
    };
    let end = svg
        .rfind("</svg>")
        .ok_or_else(|| draw_err("no </svg> written".into()))?;
    let mut layer = String::from("<g class=\"tooltips\">\n");
    for tip in &tips {
        layer.push_str(&format!(
            "<circle cx=\"{}\" cy=\"{}\" r=\"{TIP_RADIUS}\" fill=\"transparent\" \
             stroke=\"none\"><title>{}</title></circle>\n",
            tip.x,
            tip.y,
            xml_escape(&tip.text)
        ));
    }
    layer.push_str("</g>\n");
    svg.insert_str(end, &layer);
    Ok(svg)
}

/// Radius in pixels of the hover target of a marker.
const TIP_RADIUS: i32 = 9;

/// A marker's tooltip at its pixel position in the figure.
struct Tip {
    x: i32,
    y: i32,
    text: String,
}

/// `text` with the XML special characters escaped.
fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Tooltip text of a marker: its label, then its coordinates with the axis names.
fn tip_text(panel: &Panel, marker: &Marker) -> String {
    let axis = |label: &str, fallback: &'static str| {
        if label.is_empty() {
            fallback.to_owned()
        } else {
            label.to_owned()
        }
    };
    format!(
        "{}: {} = {}, {} = {}",
        marker.label,
        axis(&panel.x_label, "x"),
        marker.x,
        axis(&panel.y_label, "y"),
        marker.y
    )
}

/// Draws the panels in a grid; returns the tooltips of their markers.
fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    rows: usize,
    columns: usize,
) -> Result<Vec<Tip>, String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((rows, columns));
    let mut tips = Vec::new();
    for (panel, area) in panels.iter().zip(areas.iter()) {
        tips.extend(draw_panel(area, panel).map_err(|e| e.to_string())?);
    }
    Ok(tips)
}

fn color(index: usize) -> RGBColor {
    let (r, g, b) = PALETTE[index % PALETTE.len()];
    RGBColor(r, g, b)
}

/// Largest magnitude drawn: coordinates beyond it are treated like NaN (they break the
/// line), since tick placement cannot work near the limits of `f64`.
pub(crate) const MAX_COORD: f64 = 1e100;

/// Whether a coordinate can be drawn.
fn drawable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_COORD
}

/// Axis range covering `values` with 5 % padding; a sensible range when empty or flat (a
/// span below 1e-9 of the magnitude, or below 1e-100, is widened).
fn axis_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| drawable(*v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let magnitude = lo.abs().max(hi.abs());
    if span <= 1e-9 * magnitude || span < 1e-100 {
        let pad = if magnitude < 1e-100 {
            1.0
        } else {
            0.1 * magnitude
        };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * span;
    (lo - pad, hi + pad)
}

/// A "nice" step (1, 2 or 5 times a power of ten) giving about `n` ticks over `span`.
fn nice_step(span: f64, n: usize) -> f64 {
    let raw = span / n.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let m = raw / mag;
    let nice = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 2.5 {
        2.5
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Tick-label text: enough decimals for the step, trailing zeros removed; scientific
/// notation for very large or very small magnitudes.
fn format_tick(v: f64, step: f64) -> String {
    if v == 0.0 || (step > 0.0 && v.abs() < step * 1e-6) {
        return "0".into();
    }
    let mag = v.abs().max(step.abs());
    if !(1e-4..1e6).contains(&mag) {
        let s = format!("{v:.3e}");
        // Trim mantissa zeros: 1.500e3 -> 1.5e3.
        if let Some((m, e)) = s.split_once('e') {
            let m = if m.contains('.') {
                m.trim_end_matches('0').trim_end_matches('.')
            } else {
                m
            };
            return format!("{m}e{e}");
        }
        return s;
    }
    let decimals = (-(step.log10().floor()) as i64 + 1).clamp(0, 12) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn text_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str, size: f64) -> u32 {
    area.estimate_text_size(text, &(FAMILY, size).into_font().into_text_style(area))
        .map(|(w, _)| w)
        .unwrap_or((text.chars().count() as f64 * size * 0.6) as u32)
}

/// The corner of the chart where the fewest points fall, for the legend.
fn legend_corner(panel: &Panel, xr: (f64, f64), yr: (f64, f64)) -> SeriesLabelPosition {
    let mut counts = [0usize; 4];
    let fx = |x: f64| (x - xr.0) / (xr.1 - xr.0);
    let fy = |y: f64| (y - yr.0) / (yr.1 - yr.0);
    for &(x, y) in panel.series.iter().flat_map(|s| s.points.iter()) {
        let (u, v) = (fx(x), fy(y));
        if !(u.is_finite() && v.is_finite()) {
            continue;
        }
        let left = u < 0.4;
        let right = u > 0.6;
        let top = v > 0.65;
        let bottom = v < 0.35;
        if top && right {
            counts[0] += 1;
        }
        if top && left {
            counts[1] += 1;
        }
        if bottom && right {
            counts[2] += 1;
        }
        if bottom && left {
            counts[3] += 1;
        }
    }
    let positions = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    positions[best].clone()
}

/// Runs of consecutive finite points.
fn runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for &(x, y) in points {
        if drawable(x) && drawable(y) {
            current.push((x, y));
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

type DrawResult<DB, T = ()> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws one panel; returns the tooltips of its markers.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> DrawResult<DB, Vec<Tip>> {
    let all_points = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(panel.markers.iter().map(|m| (m.x, m.y)))
            .filter(|(x, y)| drawable(*x) && drawable(*y))
    };
    let xr = axis_range(all_points().map(|p| p.0));
    let yr = axis_range(all_points().map(|p| p.1));
    let x_step = nice_step(xr.1 - xr.0, TICKS);
    let y_step = nice_step(yr.1 - yr.0, TICKS);

    // Room for the y tick labels: the widest of the labels at the ends and a label with
    // the most decimals, measured with the real font.
    let y_candidates = [
        yr.0,
        yr.1,
        (yr.0 / y_step).floor() * y_step,
        (yr.1 / y_step).ceil() * y_step,
        -(yr.0.abs().max(yr.1.abs())) - y_step * 0.5,
    ];
    let y_tick_w = y_candidates
        .iter()
        .map(|&v| text_width(area, &format_tick(v, y_step), TICK_SIZE))
        .max()
        .unwrap_or(40);
    let x_end_w = [xr.0, xr.1]
        .iter()
        .map(|&v| text_width(area, &format_tick(v, x_step), TICK_SIZE))
        .max()
        .unwrap_or(40);

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(12)
        .margin_bottom(8)
        .margin_left(10)
        .margin_right(12 + x_end_w / 2)
        .x_label_area_size(TICK_SIZE as u32 + DESC_SIZE as u32 + 22)
        .y_label_area_size(y_tick_w + DESC_SIZE as u32 + 24);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FAMILY, TITLE_SIZE).into_font());
    }
    let mut chart = builder.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;

    let x_fmt = move |v: &f64| format_tick(*v, x_step);
    let y_fmt = move |v: &f64| format_tick(*v, y_step);
    chart
        .configure_mesh()
        .x_labels(TICKS)
        .y_labels(TICKS)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FAMILY, TICK_SIZE).into_font())
        .axis_desc_style((FAMILY, DESC_SIZE).into_font())
        .max_light_lines(1)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;

    let mut any_label = false;
    for series in &panel.series {
        any_label |= !series.label.is_empty();
        draw_series(&mut chart, series)?;
    }

    let mut tips = Vec::new();
    for marker in &panel.markers {
        if draw_marker(&mut chart, area, marker, xr, yr)? {
            let (x, y) = chart.backend_coord(&(marker.x, marker.y));
            tips.push(Tip {
                x,
                y,
                text: tip_text(panel, marker),
            });
        }
    }

    if any_label {
        chart
            .configure_series_labels()
            .position(legend_corner(panel, xr, yr))
            .label_font((FAMILY, LEGEND_SIZE).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(tips)
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_series<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, series: &Series) -> DrawResult<DB> {
    let style = ShapeStyle::from(&color(series.color)).stroke_width(2);
    let pieces = runs(&series.points);
    if series.dashed {
        let anno = chart.draw_series(
            pieces
                .into_iter()
                .map(move |r| DashedPathElement::new(r, 8, 5, style)),
        )?;
        if !series.label.is_empty() {
            anno.label(series.label.as_str()).legend(move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + 22, y)], 6, 4, style)
            });
        }
    } else {
        let anno =
            chart.draw_series(pieces.into_iter().map(move |r| PathElement::new(r, style)))?;
        if !series.label.is_empty() {
            anno.label(series.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
        }
    }
    Ok(())
}

fn draw_marker<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    area: &DrawingArea<DB, Shift>,
    marker: &Marker,
    xr: (f64, f64),
    yr: (f64, f64),
) -> DrawResult<DB, bool> {
    if !(drawable(marker.x) && drawable(marker.y)) {
        return Ok(false);
    }
    // Put the label on the side with room, so that it is never clipped at the frame.
    let w = text_width(area, &marker.label, MARKER_SIZE) as i32;
    let near_right = (marker.x - xr.0) / (xr.1 - xr.0) > 0.85;
    let near_top = (marker.y - yr.0) / (yr.1 - yr.0) > 0.9;
    let dx = if near_right { -(w + 7) } else { 7 };
    let dy = if near_top {
        4
    } else {
        -(MARKER_SIZE as i32) - 4
    };
    let element = EmptyElement::at((marker.x, marker.y))
        + Circle::new((0, 0), 4, ShapeStyle::from(&BLACK).filled())
        + Text::new(
            marker.label.clone(),
            (dx, dy),
            (FAMILY, MARKER_SIZE).into_font(),
        );
    chart.draw_series(std::iter::once(element))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short_and_clean() {
        assert_eq!(format_tick(0.30000000000000004, 0.1), "0.3");
        assert_eq!(format_tick(-0.0, 0.1), "0");
        assert_eq!(format_tick(1e-17, 0.5), "0");
        assert_eq!(format_tick(2.0, 0.5), "2");
        assert_eq!(format_tick(1.25, 0.25), "1.25");
        assert_eq!(format_tick(1.5e7, 1e6), "1.5e7");
        assert_eq!(nice_step(10.0, 8), 2.0);
        assert_eq!(nice_step(1.0, 4), 0.25);
    }

    #[test]
    fn ranges_are_padded_and_never_empty() {
        assert_eq!(axis_range(std::iter::empty()), (0.0, 1.0));
        let (a, b) = axis_range([2.0, 2.0].into_iter());
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = axis_range([0.0, 0.0, f64::NAN].into_iter());
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = axis_range([0.0, 10.0].into_iter());
        assert!((a + 0.5).abs() < 1e-12 && (b - 10.5).abs() < 1e-12);
    }

    #[test]
    fn nan_breaks_lines() {
        let r = runs(&[
            (0.0, 0.0),
            (1.0, 1.0),
            (f64::NAN, 0.0),
            (2.0, 2.0),
            (3.0, f64::NAN),
        ]);
        assert_eq!(r, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(2.0, 2.0)]]);
    }
}
