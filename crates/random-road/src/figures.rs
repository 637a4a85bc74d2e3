//! The thesis figures of Chapters 2-3 as [`plot::Figure`]s: the damper loops (fig. 2.2) and
//! the rms measures versus speed for every current (figs. 2.3-2.4 quarter car, 3.2-3.5 half
//! car), with the Monte Carlo estimates of the nonlinear model marked where given.

use plot::{Figure, Marker, Panel, Series};

use crate::model::Delay;
use crate::montecarlo::Comparison;
use crate::stroke::{HysteresisLoop, LoopSample, Stroke};
use crate::sweep::{ModelKind, Report};

/// The thesis figures of a model: figure number and the two measures of panels (a), (b).
pub fn thesis_groups(model: ModelKind) -> &'static [(&'static str, [&'static str; 2])] {
    match model {
        ModelKind::Quarter => &[
            ("fig2_3", ["sprung_acceleration", "suspension_stroke"]),
            ("fig2_4", ["road_holding", "control_force"]),
        ],
        ModelKind::Half => &[
            ("fig3_2", ["heave_acceleration", "pitch_acceleration"]),
            ("fig3_3", ["front_stroke", "rear_stroke"]),
            ("fig3_4", ["front_road_holding", "rear_road_holding"]),
            ("fig3_5", ["front_control_force", "rear_control_force"]),
        ],
    }
}

/// Axis label of an rms measure, with its unit.
pub fn measure_label(name: &str) -> String {
    let unit = ModelKind::unit(name);
    let words = name.replace('_', " ");
    format!("rms {words} [{unit}]")
}

/// The figures of a sweep, one per thesis figure of its model, named
/// `<prefix><figure>` (`fig2_3`, ...), two panels a row. Every comparison of `checks` of the
/// same model and delay marks its Monte Carlo rms at its speed (label `MC <current> A`).
pub fn sweep_figures(report: &Report, prefix: &str, checks: &[Comparison]) -> Vec<Figure> {
    let model = report.spec.model;
    let delay = match model {
        ModelKind::Quarter => String::new(),
        ModelKind::Half => format!(", delay {}", report.spec.delay.name()),
    };
    let checks: Vec<&Comparison> = checks
        .iter()
        .filter(|c| {
            c.model == model && (model == ModelKind::Quarter || c.delay == report.spec.delay)
        })
        .collect();
    thesis_groups(model)
        .iter()
        .map(|(fig, names)| {
            let panels = names
                .iter()
                .enumerate()
                .map(|(k, name)| Panel {
                    title: format!("({}) {} car{delay}", ["a", "b"][k], model.name()),
                    x_label: "vehicle speed V [m/s]".into(),
                    y_label: measure_label(name),
                    series: report
                        .spec
                        .currents
                        .iter()
                        .enumerate()
                        .map(|(i, c)| Series {
                            label: format!("{c} A"),
                            points: report
                                .series(*c)
                                .iter()
                                .map(|p| (p.speed, p.get(name).unwrap_or(f64::NAN)))
                                .collect(),
                            dashed: false,
                            color: i + 1,
                        })
                        .collect(),
                    markers: checks
                        .iter()
                        .filter_map(|c| {
                            let row = c.rows.iter().find(|r| r.name == *name)?;
                            Some(Marker {
                                x: c.speed,
                                y: row.monte_carlo,
                                label: format!("MC {} A", c.current),
                            })
                        })
                        .collect(),
                })
                .collect();
            Figure {
                stem: format!("{prefix}{fig}"),
                panels,
                columns: 2,
            }
        })
        .collect()
}

/// Fig. 2.2: (a) displacement and (b) force versus time, (c) force versus displacement and
/// (d) force versus velocity, one line per current.
pub fn loop_figure(stem: &str, stroke: &Stroke, loops: &[HysteresisLoop]) -> Figure {
    let title = |letter: &str, what: &str| {
        format!(
            "({letter}) {what}, {} mm at {} Hz",
            stroke.amplitude * 1e3,
            stroke.frequency
        )
    };
    let panel = |t: String, x_label: &str, y_label: &str, f: fn(&LoopSample) -> (f64, f64)| {
        Panel {
            title: t,
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: loops
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let mut points: Vec<(f64, f64)> = l.samples.iter().map(f).collect();
                    // Close the loop.
                    if let Some(&first) = points.first() {
                        points.push(first);
                    }
                    Series {
                        label: format!("{} A", l.current),
                        points,
                        dashed: false,
                        color: i + 1,
                    }
                })
                .collect(),
            markers: Vec::new(),
        }
    };
    let mut displacement = panel(
        title("a", "displacement"),
        "time t [s]",
        "displacement x [mm]",
        |s| (s.time, s.displacement * 1e3),
    );
    // One stroke for every current: a single line.
    displacement.series.truncate(1);
    if let Some(s) = displacement.series.first_mut() {
        s.label = "stroke".into();
        s.color = 0;
        s.points.pop();
    }
    let mut force_time = panel(
        title("b", "force"),
        "time t [s]",
        "damper force U [N]",
        |s| (s.time, s.force),
    );
    for s in &mut force_time.series {
        s.points.pop();
    }
    Figure {
        stem: stem.into(),
        panels: vec![
            displacement,
            force_time,
            panel(
                title("c", "force vs displacement"),
                "displacement x [mm]",
                "damper force U [N]",
                |s| (s.displacement * 1e3, s.force),
            ),
            panel(
                title("d", "force vs velocity"),
                "velocity x' [m/s]",
                "damper force U [N]",
                |s| (s.velocity, s.force),
            ),
        ],
        columns: 2,
    }
}

/// The prefix of the half-car figure names for a delay treatment: none for the exact delay
/// (the thesis names), `neglected-` for the neglected one.
pub fn half_prefix(delay: Delay) -> &'static str {
    match delay {
        Delay::Exact => "",
        Delay::Neglected => "neglected-",
    }
}
