//! Figures are produced, non-empty and well-formed, in SVG and PNG.

use std::path::PathBuf;

use continuation::{Branch, NamedValues, Point, SpecialKind, SpecialPoint, Termination};
use plot::{branch_panel, render, Marker, Panel, PlotError, Series};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bifurcar-plot-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn generic_panel() -> Panel {
    Panel {
        title: "Generic title".into(),
        x_label: "sigma".into(),
        y_label: "amplitude".into(),
        series: vec![
            Series {
                label: "solid one".into(),
                points: vec![
                    (0.0, 0.0),
                    (1.0, 1.0),
                    (f64::NAN, 0.0),
                    (2.0, 0.5),
                    (3.0, 1.5),
                ],
                dashed: false,
                color: 1,
            },
            Series {
                label: "dashed two".into(),
                points: (0..50)
                    .map(|i| (i as f64 / 16.0, (i as f64 / 8.0).sin()))
                    .collect(),
                dashed: true,
                color: 2,
            },
        ],
        markers: vec![Marker {
            x: 1.0,
            y: 1.0,
            label: "LP1".into(),
        }],
    }
}

/// The trimmed contents of every `<text>` element of an SVG document.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let body = &rest[rest.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_owned())
        })
        .collect()
}

/// PNG width and height from the IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn svg_has_labels_and_is_well_formed() {
    let path = out_dir("svg").join("generic.svg");
    render(&[generic_panel()], 1, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.trim_start().starts_with("<svg"), "{}", &text[..80]);
    assert!(text.trim_end().ends_with("</svg>"));
    let texts = svg_texts(&text);
    for label in [
        "Generic title",
        "sigma",
        "amplitude",
        "LP1",
        "solid one",
        "dashed two",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "label {label} missing: {texts:?}"
        );
    }
    // Every element opened is closed.
    let opens = text.matches("<text").count();
    assert_eq!(opens, text.matches("</text>").count());
    assert!(opens > 10, "tick labels present");
    assert!(text.contains("width=\"800\"") && text.contains("height=\"560\""));
}

#[test]
fn png_has_signature_size_and_ink() {
    let path = out_dir("png").join("grid.png");
    let panels = vec![generic_panel(), generic_panel(), generic_panel()];
    render(&panels, 2, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (1600, 1120));
    assert!(bytes.len() > 20_000, "{} bytes", bytes.len());
}

#[test]
fn unknown_format_and_no_panels_are_errors() {
    let dir = out_dir("err");
    let err = render(&[generic_panel()], 1, &dir.join("f.pdf")).unwrap_err();
    assert!(matches!(err, PlotError::UnknownFormat(_)));
    assert!(err.to_string().contains("f.pdf"), "{err}");
    assert!(render(&[generic_panel()], 1, &dir.join("noext")).is_err());
    assert!(matches!(
        render(&[], 1, &dir.join("e.svg")).unwrap_err(),
        PlotError::NoPanels
    ));
}

#[test]
fn empty_and_degenerate_panels_still_render() {
    let dir = out_dir("degenerate");
    let empty = Panel::default();
    let flat = Panel {
        series: vec![Series {
            points: vec![(1.0, 5.0), (1.0, 5.0), (f64::INFINITY, f64::NAN)],
            ..Series::default()
        }],
        ..Panel::default()
    };
    render(&[empty, flat], 0, &dir.join("d.svg")).unwrap();
    render(&[Panel::default()], 3, &dir.join("d.png")).unwrap();
}

fn point(index: usize, parameter: f64, x: f64, stable: bool) -> Point {
    Point {
        index,
        parameter,
        x: vec![x, -x],
        derived: NamedValues(vec![("a".into(), x.abs())]),
        stable,
        unstable: usize::from(!stable),
        eigenvalues: vec![],
        stability_unknown: false,
        parameters: None,
        period: None,
        multipliers: vec![],
        profile: None,
        trivial_multiplier_error: None,
        multipliers_trusted: None,
    }
}

fn branch() -> Branch {
    // Stable, unstable, stable: three runs.
    let points = (0..30)
        .map(|i| {
            point(
                i,
                i as f64 * 0.1,
                (i as f64 * 0.2).sin(),
                !(10..20).contains(&i),
            )
        })
        .collect();
    Branch {
        schema: continuation::branch::BRANCH_SCHEMA.into(),
        problem: "test".into(),
        kind: None,
        variables: vec!["p".into(), "q".into()],
        derived: vec!["a".into()],
        parameters: NamedValues(vec![("sigma".into(), 0.0), ("k".into(), 0.3)]),
        continuation_parameter: "sigma".into(),
        continuation_parameters: None,
        settings: serde_json::Value::Null,
        points,
        special_points: vec![SpecialPoint {
            kind: SpecialKind::LP,
            label: "LP1".into(),
            index: 10,
            parameter: 1.0,
            x: vec![0.9, -0.9],
            derived: NamedValues(vec![("a".into(), 0.9)]),
            residual: 1e-12,
            normal_form: NamedValues::default(),
            frequency: None,
            eigenvalues: vec![],
            parameters: None,
            period: None,
            multipliers: vec![],
            profile: None,
            trivial_multiplier_error: None,
            multipliers_trusted: None,
            user: None,
        }],
        termination: Termination {
            reason: "max steps".into(),
            steps: 30,
            ends: vec![],
        },
        model: None,
    }
}

#[test]
fn branch_panel_splits_by_stability_and_marks_special_points() {
    let b = branch();
    let panel = branch_panel(&[("one.json", &b), ("two.json", &b)], "sigma", "a").unwrap();
    assert_eq!(
        (panel.x_label.as_str(), panel.y_label.as_str()),
        ("sigma", "a")
    );
    let data: Vec<&Series> = panel
        .series
        .iter()
        .filter(|s| !s.points.is_empty())
        .collect();
    assert_eq!(data.len(), 6, "three runs per branch");
    assert_eq!(
        data.iter().map(|s| s.dashed).collect::<Vec<_>>(),
        [false, true, false, false, true, false]
    );
    // Runs join: the first point of a run is the last point of the previous one.
    assert_eq!(data[1].points[0], *data[0].points.last().unwrap());
    // 10 stable points, then 10 unstable ones plus the shared point.
    assert_eq!(data[0].points.len(), 10);
    assert_eq!(data[1].points.len(), 11);
    assert!(data[..3].iter().all(|s| s.color == data[0].color));
    assert_ne!(data[0].color, data[3].color);
    let legend: Vec<&str> = panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| s.label.as_str())
        .collect();
    assert_eq!(legend, ["one.json", "two.json", "stable", "unstable"]);
    assert_eq!(panel.markers.len(), 2);
    assert_eq!(panel.markers[0].label, "LP1");
    assert_eq!((panel.markers[0].x, panel.markers[0].y), (1.0, 0.9));
    // Variables and fixed parameters are axes too.
    let panel = branch_panel(&[("one", &b)], "p", "k").unwrap();
    assert_eq!(panel.markers[0].x, 0.9);
    assert_eq!(panel.series[1].points[0].1, 0.3);
}

#[test]
fn unknown_axis_lists_the_available_quantities() {
    let b = branch();
    let err = branch_panel(&[("f.json", &b)], "sigma", "nope").unwrap_err();
    let text = err.to_string();
    assert!(text.contains("f.json") && text.contains("'nope'"), "{text}");
    assert!(text.contains("available: sigma, p, q, a, k"), "{text}");
}

#[test]
fn branch_figure_renders_in_both_formats() {
    let b = branch();
    let dir = out_dir("branch");
    let mut panel = branch_panel(&[("one.json", &b)], "sigma", "a").unwrap();
    panel.title = "Branch".into();
    render(std::slice::from_ref(&panel), 1, &dir.join("b.svg")).unwrap();
    render(&[panel], 1, &dir.join("b.png")).unwrap();
    let svg = std::fs::read_to_string(dir.join("b.svg")).unwrap();
    let texts = svg_texts(&svg);
    for label in [
        "Branch", "LP1", "one.json", "stable", "unstable", "sigma", "a",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "label {label} missing: {texts:?}"
        );
    }
    assert_eq!(
        png_size(&std::fs::read(dir.join("b.png")).unwrap()),
        (800, 560)
    );
}

#[test]
fn runs_join_at_the_special_point_between_them() {
    let mut b = branch();
    // Stability changes between points 9 and 10; the LP is located between them.
    b.special_points[0].index = 9;
    let panel = branch_panel(&[("one", &b)], "sigma", "a").unwrap();
    let data: Vec<&Series> = panel
        .series
        .iter()
        .filter(|s| !s.points.is_empty())
        .collect();
    let lp = (1.0, 0.9);
    assert_eq!(*data[0].points.last().unwrap(), lp);
    assert_eq!(data[1].points[0], lp);
    assert_eq!(data[0].points.len(), 11);
    // The second change (19 -> 20) has no special point: shared computed point.
    assert_eq!(data[2].points[0], *data[1].points.last().unwrap());
    assert_eq!(data[1].points.len(), 11);
}

#[test]
fn extreme_values_do_not_panic() {
    let dir = out_dir("extreme");
    for points in [
        vec![(-1e308, 1e308), (1e308, -1e308)],
        vec![(1e-300, 1e-300), (2e-300, 3e-300)],
        vec![(f64::MAX, f64::MIN), (0.0, 0.0)],
        vec![(1e15, 1.0), (1e15 + 1.0, 1.0)],
        vec![(-1e100, 1e-100), (1e100, -1e-100)],
        vec![(1e-99, 5e-100), (3e-99, 7e-100)],
    ] {
        let panel = Panel {
            series: vec![Series {
                label: "s".into(),
                points,
                ..Series::default()
            }],
            markers: vec![Marker {
                x: f64::NAN,
                y: 0.0,
                label: "nan".into(),
            }],
            ..Panel::default()
        };
        // Either a figure or an error, never a panic.
        let _ = render(std::slice::from_ref(&panel), 1, &dir.join("e.svg"));
        let _ = render(&[panel], 1, &dir.join("e.png"));
    }
}
