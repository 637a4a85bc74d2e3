//! Thesis Chapters 2 and 3 reproduced: fig. 2.2 (the damper under a sinusoidal stroke),
//! figs. 2.3-2.4 (quarter car) and 3.2-3.5 (half car, both delay treatments) from the
//! covariance sweep, the Monte Carlo check of the equivalent linearisation, the thesis's
//! claims about the trends next to the computed ones, and a Markdown report section.
//!
//! The thesis prints no numbers for these figures, only the trends read off them
//! ([`CLAIMS`], reference data quoted from the text); every number here is computed.
//! [`chapter2`] and [`chapter3`] return typed results; writing files is the caller's.

use std::fmt::Write as _;

use plot::Figure;

use crate::figures::{half_prefix, loop_figure, measure_label, sweep_figures};
use crate::model::Delay;
use crate::montecarlo::{compare_with_progress, Comparison, McError, McOptions};
use crate::params::Parameters;
use crate::stroke::{hysteresis_loop, HysteresisLoop, Stroke, StrokeError};
use crate::sweep::{sweep, ModelKind, Report, SweepError, SweepSpec};

/// How much Monte Carlo to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effort {
    /// The checks of `MODEL.md` (8 points, 20 to 100 paths of 25 s at dt = 2e-5 s).
    Full,
    /// One short check per model (a few paths of a few seconds), for tests.
    Quick,
}

/// Progress of long work: called with the stage, the items done and the items in it (from
/// worker threads during a Monte Carlo run).
pub type Progress<'a> = dyn Fn(&str, usize, usize) + Sync + 'a;

/// Why a chapter could not be reproduced.
#[derive(Debug, thiserror::Error)]
pub enum ThesisError {
    /// The damper stroke was rejected.
    #[error("fig. 2.2: {0}")]
    Stroke(#[from] StrokeError),
    /// A covariance sweep failed.
    #[error("{figure}: {source}")]
    Sweep {
        /// The figures of the sweep.
        figure: &'static str,
        /// The cause.
        source: SweepError,
    },
    /// A Monte Carlo check failed.
    #[error("Monte Carlo check, {model} car at {current} A, {speed} m/s: {source}")]
    MonteCarlo {
        /// The model.
        model: &'static str,
        /// Current \[A\].
        current: f64,
        /// Speed \[m/s\].
        speed: f64,
        /// The cause.
        source: McError,
    },
}

/// One Monte Carlo check of the covariance: model, operating point and settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McCheck {
    /// The model.
    pub model: ModelKind,
    /// Current \[A\].
    pub current: f64,
    /// Speed \[m/s\].
    pub speed: f64,
    /// Delay treatment (exact for the quarter car).
    pub delay: Delay,
    /// Settings.
    pub options: McOptions,
}

/// The checks of `model` at `effort`: at full effort the points of the table in `MODEL.md`
/// (default settings with its path counts), quick one short run at 1.0 A, 20 m/s.
pub fn mc_checks(model: ModelKind, effort: Effort) -> Vec<McCheck> {
    let check = |current, speed, paths, options: McOptions| McCheck {
        model,
        current,
        speed,
        delay: Delay::Exact,
        options: McOptions { paths, ..options },
    };
    let full = McOptions::default();
    let quick = McOptions {
        paths: 6,
        seed: 7,
        dt: 4e-5,
        burn_in: 2.0,
        duration: 5.0,
        check_dt: true,
    };
    match (model, effort) {
        (ModelKind::Quarter, Effort::Full) => vec![
            check(0.0, 5.0, 100, full),
            check(1.5, 5.0, 100, full),
            check(0.0, 20.0, 100, full),
            check(1.0, 20.0, 100, full),
            check(1.5, 40.0, 20, full),
        ],
        (ModelKind::Half, Effort::Full) => vec![
            check(0.5, 10.0, 60, full),
            check(1.0, 20.0, 20, full),
            check(0.0, 40.0, 20, full),
        ],
        (_, Effort::Quick) => vec![check(1.0, 20.0, 6, quick)],
    }
}

/// Whether the thesis says a measure rises or falls with the current.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trend {
    /// Rises with the current.
    Rises,
    /// Falls with the current.
    Falls,
}

/// A trend the thesis reads off one of its figures (reference data).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Claim {
    /// The figure and panel, e.g. `fig. 2.3(a)`.
    pub figure: &'static str,
    /// The model.
    pub model: ModelKind,
    /// The measure.
    pub measure: &'static str,
    /// The trend stated.
    pub trend: Trend,
}

/// Every trend stated in the text of sections 2.3 and 3.3.
pub const CLAIMS: [Claim; 12] = {
    use ModelKind::{Half, Quarter};
    use Trend::{Falls, Rises};
    const fn c(
        figure: &'static str,
        model: ModelKind,
        measure: &'static str,
        trend: Trend,
    ) -> Claim {
        Claim {
            figure,
            model,
            measure,
            trend,
        }
    }
    [
        c("fig. 2.3(a)", Quarter, "sprung_acceleration", Rises),
        c("fig. 2.3(b)", Quarter, "suspension_stroke", Falls),
        c("fig. 2.4(a)", Quarter, "road_holding", Falls),
        c("fig. 2.4(b)", Quarter, "control_force", Rises),
        c("fig. 3.2(a)", Half, "heave_acceleration", Rises),
        c("fig. 3.2(b)", Half, "pitch_acceleration", Falls),
        c("fig. 3.3(a)", Half, "front_stroke", Falls),
        c("fig. 3.3(b)", Half, "rear_stroke", Falls),
        c("fig. 3.4(a)", Half, "front_road_holding", Falls),
        c("fig. 3.4(b)", Half, "rear_road_holding", Falls),
        c("fig. 3.5(a)", Half, "front_control_force", Rises),
        c("fig. 3.5(b)", Half, "rear_control_force", Rises),
    ]
};

/// Misprints of Chapter 2 found by re-deriving the model (equation, what is wrong); the
/// model uses the corrected forms (`MODEL.md`, "Deviations from the print").
pub const MISPRINTS_CH2: [(&str, &str); 4] = [
    (
        "(2.4)",
        "the spring term is K1 (y2 - y), not K1 (y2 - y1); (2.11) agrees",
    ),
    (
        "Table 2.1",
        "beta, gamma are given in m^-2, but (2.7)-(2.8) are Wen's n = 1 formulas: the unit is 1/m",
    ),
    (
        "(2.15)-(2.18), J1h..J8h",
        "are mean squares; the figures show their square roots (rms)",
    ),
    (
        "section 2.1",
        "the plain fixed-point iteration for C_h, K_h does not converge with these parameters \
         (Newton with Broyden updates is used)",
    ),
];

/// Misprints of Chapter 3 found by re-deriving the model (equation, what is wrong).
pub const MISPRINTS_CH3: [(&str, &str); 5] = [
    (
        "(3.7)-(3.12)",
        "derivative dots are missing: (3.7)-(3.8) define y1f', y1r'; (3.9)-(3.12) the \
         hysteretic rates z1f', z1r', with velocities y1f' - yf', y1r' - yr'",
    ),
    (
        "c6",
        "has 13 entries: the row is +1 at yr (7th) and -1 at hr (14th)",
    ),
    (
        "c8",
        "is a copy of c7 with front symbols; the rear force row is derived from (3.6)",
    ),
    (
        "(3.17)",
        "stray h1 factor (h1 h1'): read as h1' + alpha_r V h1 = w",
    ),
    (
        "(3.20)",
        "the transpose pairing is ambiguous; the symmetric form is used, and the front-rear \
         delay is treated exactly (the thesis neglects it)",
    ),
];

/// A Markdown table of misprints.
pub fn misprints_markdown(title: &str, misprints: &[(&str, &str)]) -> String {
    let mut out = format!("### {title}\n\n| where | what |\n|---|---|\n");
    for (at, what) in misprints {
        let _ = writeln!(out, "| {at} | {what} |");
    }
    out.push('\n');
    out
}

/// For each step between consecutive currents of the sweep, the currents and at how many
/// of its speeds the claimed trend holds.
pub fn claim_counts(report: &Report, claim: &Claim) -> Vec<(f64, f64, usize)> {
    let speeds = report.spec.speeds.len();
    report
        .spec
        .currents
        .windows(2)
        .map(|w| {
            let (lo, hi) = (report.series(w[0]), report.series(w[1]));
            let holds = (0..speeds.min(lo.len()).min(hi.len()))
                .filter(|&i| {
                    let (a, b) = (lo[i].get(claim.measure), hi[i].get(claim.measure));
                    match (a, b, claim.trend) {
                        (Some(a), Some(b), Trend::Rises) => b > a,
                        (Some(a), Some(b), Trend::Falls) => b < a,
                        _ => false,
                    }
                })
                .count();
            (w[0], w[1], holds)
        })
        .collect()
}

/// Chapter 2 reproduced.
#[derive(Clone, Debug)]
pub struct Chapter2 {
    /// The stroke of fig. 2.2.
    pub stroke: Stroke,
    /// The damper loop at every current (fig. 2.2).
    pub loops: Vec<HysteresisLoop>,
    /// The quarter-car sweep (figs. 2.3-2.4).
    pub sweep: Report,
    /// The Monte Carlo checks.
    pub checks: Vec<Comparison>,
    /// The figures: fig2_2, fig2_3, fig2_4.
    pub figures: Vec<Figure>,
    /// The Markdown section of the report.
    pub report: String,
}

/// Chapter 3 reproduced.
#[derive(Clone, Debug)]
pub struct Chapter3 {
    /// The half-car sweep with the exact front-rear delay.
    pub exact: Report,
    /// The half-car sweep with the delay neglected (the thesis's treatment).
    pub neglected: Report,
    /// The Monte Carlo checks (exact delay).
    pub checks: Vec<Comparison>,
    /// The figures: fig3_2 ... fig3_5 (exact delay), then neglected-fig3_2 ... .
    pub figures: Vec<Figure>,
    /// The Markdown section of the report.
    pub report: String,
}

/// Runs the checks of `model`, reporting each one done.
fn run_checks(
    params: &Parameters,
    model: ModelKind,
    effort: Effort,
    progress: &Progress<'_>,
) -> Result<Vec<Comparison>, ThesisError> {
    let checks = mc_checks(model, effort);
    let mut out = Vec::new();
    for (k, c) in checks.iter().enumerate() {
        let stage = format!(
            "{} car Monte Carlo {}/{}: {} A, {} m/s, paths",
            model.name(),
            k + 1,
            checks.len(),
            c.current,
            c.speed
        );
        let result = compare_with_progress(
            params,
            c.model,
            c.current,
            c.speed,
            c.delay,
            &c.options,
            &|done, total| progress(&stage, done, total),
        )
        .map_err(|source| ThesisError::MonteCarlo {
            model: model.name(),
            current: c.current,
            speed: c.speed,
            source,
        })?;
        out.push(result);
    }
    Ok(out)
}

/// The thesis sweep of `model` (every current, 5 to 40 m/s) with `delay`.
fn thesis_sweep(
    params: &Parameters,
    model: ModelKind,
    delay: Delay,
    figure: &'static str,
) -> Result<Report, ThesisError> {
    let spec = SweepSpec {
        delay,
        ..SweepSpec::thesis(model, params)
    };
    sweep(params, &spec).map_err(|source| ThesisError::Sweep { figure, source })
}

/// Fig. 2.2, figs. 2.3-2.4 and their Monte Carlo check, with `params` (the thesis's are
/// [`Parameters::thesis`]).
pub fn chapter2(
    params: &Parameters,
    effort: Effort,
    progress: &Progress<'_>,
) -> Result<Chapter2, ThesisError> {
    let stroke = Stroke::THESIS;
    let mut loops = Vec::new();
    let stage = "fig. 2.2 damper loops";
    progress(stage, 0, params.dampers.len());
    for (k, d) in params.dampers.iter().enumerate() {
        loops.push(hysteresis_loop(d, &stroke)?);
        progress(stage, k + 1, params.dampers.len());
    }
    progress("figs. 2.3-2.4 covariance sweep", 0, 1);
    let sweep = thesis_sweep(params, ModelKind::Quarter, Delay::Exact, "figs. 2.3-2.4")?;
    progress("figs. 2.3-2.4 covariance sweep", 1, 1);
    let checks = run_checks(params, ModelKind::Quarter, effort, progress)?;
    let mut figures = vec![loop_figure("fig2_2", &stroke, &loops)];
    figures.extend(sweep_figures(&sweep, "", &checks));
    let report = chapter2_report(&stroke, &loops, &sweep, &checks);
    Ok(Chapter2 {
        stroke,
        loops,
        sweep,
        checks,
        figures,
        report,
    })
}

/// Figs. 3.2-3.5 with the exact and the neglected delay, and the Monte Carlo check.
pub fn chapter3(
    params: &Parameters,
    effort: Effort,
    progress: &Progress<'_>,
) -> Result<Chapter3, ThesisError> {
    let stage = "figs. 3.2-3.5 covariance sweeps";
    progress(stage, 0, 2);
    let exact = thesis_sweep(params, ModelKind::Half, Delay::Exact, "figs. 3.2-3.5")?;
    progress(stage, 1, 2);
    let neglected = thesis_sweep(params, ModelKind::Half, Delay::Neglected, "figs. 3.2-3.5")?;
    progress(stage, 2, 2);
    let checks = run_checks(params, ModelKind::Half, effort, progress)?;
    let mut figures = sweep_figures(&exact, half_prefix(Delay::Exact), &checks);
    figures.extend(sweep_figures(
        &neglected,
        half_prefix(Delay::Neglected),
        &checks,
    ));
    let report = chapter3_report(&exact, &neglected, &checks);
    Ok(Chapter3 {
        exact,
        neglected,
        checks,
        figures,
        report,
    })
}

/// Markdown image lines of the figures, SVG.
fn figure_lines(out: &mut String, figures: &[&str]) {
    for f in figures {
        let _ = writeln!(out, "![{f}]({f}.svg)\n");
    }
}

/// The claims of `model` against `report`.
fn claims_table(out: &mut String, model: ModelKind, report: &Report) {
    let speeds = report.spec.speeds.len();
    let _ = writeln!(
        out,
        "| figure | measure | the thesis says | computed: speeds (of {speeds}) where it holds, per current step |"
    );
    let _ = writeln!(out, "|---|---|---|---|");
    for claim in CLAIMS.iter().filter(|c| c.model == model) {
        let counts: Vec<String> = claim_counts(report, claim)
            .iter()
            .map(|(a, b, n)| format!("{a} -> {b} A: {n}"))
            .collect();
        let all = claim_counts(report, claim)
            .iter()
            .all(|(_, _, n)| *n == speeds);
        let _ = writeln!(
            out,
            "| {} | {} | *{}* with current | {}{} |",
            claim.figure,
            claim.measure.replace('_', " "),
            match claim.trend {
                Trend::Rises => "rises",
                Trend::Falls => "falls",
            },
            counts.join(", "),
            if all {
                " (holds)"
            } else {
                " (**not everywhere**)"
            }
        );
    }
    out.push('\n');
}

/// The rms values at a few speeds for every current.
fn rms_table(out: &mut String, report: &Report) {
    let names = report.spec.model.outputs();
    let _ = write!(out, "| V [m/s] | I [A] |");
    for n in names {
        let _ = write!(out, " {} |", measure_label(n));
    }
    let _ = writeln!(out, "\n|---|---|{}", "---|".repeat(names.len()));
    for speed in [5.0, 20.0, 40.0] {
        for p in report.points.iter().filter(|p| p.speed == speed) {
            let _ = write!(out, "| {speed} | {} |", p.current);
            for n in names {
                let _ = write!(out, " {:.4e} |", p.get(n).unwrap_or(f64::NAN));
            }
            out.push('\n');
        }
    }
    out.push('\n');
}

/// The Monte Carlo comparison rows.
fn checks_table(out: &mut String, checks: &[Comparison]) {
    let _ = writeln!(
        out,
        "| model | I [A] | V [m/s] | paths x s (dt) | measure | covariance | Monte Carlo | std. error | rel. diff. | z | dt -> 2 dt |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
    for c in checks {
        for r in &c.rows {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} x {} ({:e}) | {} | {:.5e} | {:.5e} | {:.2e} | {:+.2} % | {:+.2} | {} |",
                c.model.name(),
                c.current,
                c.speed,
                c.options.paths,
                c.options.duration,
                c.options.dt,
                r.name.replace('_', " "),
                r.covariance,
                r.monte_carlo,
                r.std_error,
                100.0 * r.relative_difference,
                r.z_score,
                r.dt_relative_change
                    .map(|d| format!("{d:+.1e}"))
                    .unwrap_or_else(|| "-".into())
            );
        }
    }
    let worst = checks
        .iter()
        .flat_map(|c| &c.rows)
        .map(|r| r.z_score.abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        out,
        "\nLargest |z| (difference in Monte Carlo standard errors): {worst:.2}.\n"
    );
}

/// The Chapter 2 section of the report.
fn chapter2_report(
    stroke: &Stroke,
    loops: &[HysteresisLoop],
    sweep: &Report,
    checks: &[Comparison],
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## Fig. 2.2: MR damper under a sinusoidal stroke\n");
    let _ = writeln!(
        out,
        "Modified Bouc-Wen model (Table 2.1, n = 1, the corrected (2.4)), body end fixed, \
         piston driven at {} mm and {} Hz (the experiment of fig. 2.2, which the thesis \
         shows at 0.5 A only); the period after {} settling periods. The thesis prints no \
         values for this figure.\n",
        stroke.amplitude * 1e3,
        stroke.frequency,
        3
    );
    figure_lines(&mut out, &["fig2_2"]);
    let _ = writeln!(
        out,
        "| I [A] | peak force [N] | energy dissipated per cycle [J] |\n|---|---|---|"
    );
    for l in loops {
        let _ = writeln!(
            out,
            "| {} | {:.2} | {:.4} |",
            l.current,
            l.peak_force(),
            l.dissipated_energy()
        );
    }
    out.push('\n');
    let _ = writeln!(out, "## Figs. 2.3-2.4: quarter car on a random road\n");
    let _ = writeln!(
        out,
        "Equivalent linearisation (Wen), stationary covariance from the Lyapunov equation, \
         {} currents x {} speeds; markers: Monte Carlo of the nonlinear model.\n",
        sweep.spec.currents.len(),
        sweep.spec.speeds.len()
    );
    figure_lines(&mut out, &["fig2_3", "fig2_4"]);
    claims_table(&mut out, ModelKind::Quarter, sweep);
    rms_table(&mut out, sweep);
    let _ = writeln!(
        out,
        "### Monte Carlo check of the equivalent linearisation (quarter car)\n"
    );
    checks_table(&mut out, checks);
    out.push_str(&misprints_markdown(
        "Misprints found in Chapter 2",
        &MISPRINTS_CH2,
    ));
    out
}

/// The Chapter 3 section of the report.
fn chapter3_report(exact: &Report, neglected: &Report, checks: &[Comparison]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "## Figs. 3.2-3.5: half car on a random road\n");
    let _ = writeln!(
        out,
        "Both delay treatments: exact front-rear delay (a + b) / V (the figures named as in \
         the thesis) and the delay neglected as in the thesis (`neglected-` figures). \
         Markers: Monte Carlo of the nonlinear model with the delayed rear road.\n"
    );
    for (report, title) in [
        (exact, "Exact delay"),
        (neglected, "Delay neglected (the thesis)"),
    ] {
        let _ = writeln!(out, "### {title}\n");
        let prefix = half_prefix(report.spec.delay);
        let names: Vec<String> = ["fig3_2", "fig3_3", "fig3_4", "fig3_5"]
            .iter()
            .map(|f| format!("{prefix}{f}"))
            .collect();
        figure_lines(
            &mut out,
            &names.iter().map(String::as_str).collect::<Vec<_>>(),
        );
        claims_table(&mut out, ModelKind::Half, report);
        rms_table(&mut out, report);
    }
    let _ = writeln!(
        out,
        "### Monte Carlo check of the equivalent linearisation (half car, exact delay)\n"
    );
    checks_table(&mut out, checks);
    out.push_str(&misprints_markdown(
        "Misprints found in Chapter 3",
        &MISPRINTS_CH3,
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter2_has_its_figures_claims_and_a_passing_quick_check() {
        let stages = std::sync::Mutex::new(Vec::new());
        let c = chapter2(&Parameters::thesis(), Effort::Quick, &|s, d, t| {
            stages.lock().unwrap().push((s.to_owned(), d, t))
        })
        .unwrap();
        let stages = stages.into_inner().unwrap();
        let stems: Vec<&str> = c.figures.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(stems, ["fig2_2", "fig2_3", "fig2_4"]);
        assert_eq!(c.loops.len(), 4);
        // The Monte Carlo estimate is marked on its measure's panel.
        assert_eq!(c.figures[1].panels[0].markers.len(), 1);
        for r in &c.checks[0].rows {
            assert!(r.z_score.abs() < 4.0, "{r:?}");
        }
        // Control force rises with current at every speed (thesis fig. 2.4(b)).
        let force = CLAIMS
            .iter()
            .find(|c| c.measure == "control_force")
            .unwrap();
        for (_, _, n) in claim_counts(&c.sweep, force) {
            assert_eq!(n, 36);
        }
        assert!(c.report.contains("## Fig. 2.2") && c.report.contains("![fig2_3](fig2_3.svg)"));
        assert!(stages
            .iter()
            .any(|(s, d, t)| s.contains("Monte Carlo") && d == t));
    }

    #[test]
    fn chapter3_pitch_claim_fails_with_the_exact_delay() {
        let c = chapter3(&Parameters::thesis(), Effort::Quick, &|_, _, _| {}).unwrap();
        assert_eq!(c.figures.len(), 8);
        assert_eq!(c.figures[4].stem, "neglected-fig3_2");
        let pitch = CLAIMS
            .iter()
            .find(|c| c.measure == "pitch_acceleration")
            .unwrap();
        // MODEL.md: with the exact delay pitch acceleration rises at every speed from 0.5 A.
        let counts = claim_counts(&c.exact, pitch);
        assert_eq!(counts[1].2, 0, "{counts:?}");
        assert!(c.report.contains("**not everywhere**"));
    }
}
