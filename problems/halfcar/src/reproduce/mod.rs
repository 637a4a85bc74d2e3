//! The reproduction of thesis Chapter 4: the fitted passive damper (figure 4.2, [`damper`]),
//! and for figures 4.3, 4.4, 4.5 every curve of every run
//! found by [`continuation::explore`] ([`search`]), the limit cycles from its Hopf points
//! with their checks ([`cycles`]), the periodic responses of the equations of motion
//! themselves at small eps and their convergence to the slow flows ([`full_model`]), the
//! homoclinic orbit that ends a cycle family with the fold and Hopf curves in the plane of
//! the run's parameter and `F` ([`two_parameter`]), the figures as panels ([`figures`]) and
//! the report
//! ([`report`]), all next to the values the thesis prints ([`thesis`]), which are reference
//! data only.
//!
//! [`reproduce`] computes everything and returns it; writing the files is the caller's
//! (the `bifurcar reproduce` command). The same density gives the same curves, files and
//! report on every run and for any number of threads.
//!
//! ```no_run
//! use halfcar::reproduce::{reproduce, SeedDensity};
//!
//! let r = reproduce(SeedDensity::Reduced).unwrap();
//! for (file, branch) in r.branch_files() {
//!     println!("{file}: {} points", branch.points.len());
//! }
//! assert!(r.report.contains("## Fig. 4.3"));
//! ```

pub mod cycles;
pub mod damper;
pub mod figures;
pub mod full_model;
pub mod full_model_report;
pub mod report;
pub mod search;
pub mod thesis;
pub mod two_parameter;
pub mod two_parameter_report;

use continuation::explore::{ExploreOptions, ExploreStats};
use continuation::{Branch, ContinuationError};

pub use cycles::{CycleFailure, CycleFamily};
pub use figures::Figure;
pub use full_model::FullModel;
pub use search::{Curve, SeedDensity};
use thesis::{FigureSpec, RunSpec};
pub use two_parameter::TwoParameter;

/// Why the reproduction failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum ReproduceError {
    /// A run names a parameter its problem does not have.
    UnknownParameter {
        /// The run.
        run: &'static str,
        /// The name.
        name: String,
    },
    /// The curve search of a run rejected its input.
    Explore {
        /// The run.
        run: &'static str,
        /// The engine's error.
        source: ContinuationError,
    },
    /// A figure could not be laid out.
    Figure {
        /// The figure.
        figure: String,
        /// The plotting error.
        source: plot::PlotError,
    },
}

impl std::fmt::Display for ReproduceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReproduceError::UnknownParameter { run, name } => {
                write!(f, "run {run}: the problem has no parameter '{name}'")
            }
            ReproduceError::Explore { run, source } => {
                write!(f, "run {run}: the curve search failed: {source}")
            }
            ReproduceError::Figure { figure, source } => {
                write!(f, "figure {figure}: {source}")
            }
        }
    }
}

impl std::error::Error for ReproduceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ReproduceError::UnknownParameter { .. } => None,
            ReproduceError::Explore { source, .. } => Some(source),
            ReproduceError::Figure { source, .. } => Some(source),
        }
    }
}

/// Everything computed for one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The run.
    pub spec: RunSpec,
    /// Its curves, in canonical order.
    pub curves: Vec<Curve>,
    /// The options of the search.
    pub options: ExploreOptions,
    /// The counts of the search.
    pub stats: ExploreStats,
    /// Wall-clock time of the search.
    pub seconds: f64,
    /// The cycle families from the Hopf points of the curves.
    pub cycles: Vec<CycleFamily>,
    /// Hopf points from which no family could start.
    pub cycle_failures: Vec<CycleFailure>,
    /// The equations of motion's responses of the curves.
    pub full_model: FullModel,
    /// The homoclinic curves of the families that end at one, with the fold and Hopf curves
    /// in the plane of the run's parameter and `F`.
    pub planes: Vec<TwoParameter>,
}

/// The result of [`reproduce`].
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The density of the search.
    pub density: SeedDensity,
    /// The thesis figures, in order.
    pub specs: Vec<FigureSpec>,
    /// The runs of each figure.
    pub runs: Vec<Vec<RunResult>>,
    /// The figures to draw: fig. 4.2, the figures of the curves, then one per run with
    /// cycles.
    pub figures: Vec<Figure>,
    /// The text of `REPORT.md`.
    pub report: String,
    /// The content of `summary.json`.
    pub summary: serde_json::Value,
}

impl Reproduction {
    /// Every branch to write, with its file name: the curves of each run, its cycle
    /// families, the equations of motion's responses drawn, then the curves of its planes.
    pub fn branch_files(&self) -> impl Iterator<Item = (&str, &Branch)> {
        self.runs.iter().flatten().flat_map(|run| {
            let curves = run.curves.iter().map(|c| (c.file.as_str(), &c.branch));
            let cycles = run.cycles.iter().map(|f| (f.file.as_str(), &f.branch));
            let responses = run.full_model.drawn().map(|(file, r)| (file, &r.branch));
            let planes = run
                .planes
                .iter()
                .flat_map(TwoParameter::curves)
                .map(|c| (c.file.as_str(), &c.branch));
            curves.chain(cycles).chain(responses).chain(planes)
        })
    }

    /// Whether `name` is a branch file name of one of the runs (of this or of an earlier
    /// reproduction) that this one does not write: a stale file to remove.
    pub fn is_stale(&self, name: &str) -> bool {
        self.runs
            .iter()
            .flatten()
            .any(|run| search::is_run_file(&run.spec, name))
            && !self.branch_files().any(|(file, _)| file == name)
    }
}

/// Stem of the cycle figure of a run.
fn cycle_figure_stem(spec: &RunSpec) -> String {
    format!("{}-cycles", spec.id)
}

/// Stem of the figure of a run's planes.
fn plane_figure_stem(spec: &RunSpec) -> String {
    format!("{}-{}-plane", spec.id, two_parameter::SECOND)
}

/// `text` with `section` inserted before the first line starting with `heading` (at the end
/// when there is none).
fn with_section_before(mut text: String, heading: &str, section: &str) -> String {
    let at = text
        .match_indices(heading)
        .find(|(i, _)| *i == 0 || text[..*i].ends_with('\n'))
        .map_or(text.len(), |(i, _)| i);
    text.insert_str(at, section);
    text
}

/// Draws the fitted passive damper (figure 4.2), finds every curve of figures 4.3-4.5, traces the cycles from their Hopf points, lays out
/// the figures and writes the report.
pub fn reproduce(density: SeedDensity) -> Result<Reproduction, ReproduceError> {
    reproduce_with_progress(density, &|_, _, _| {})
}

/// [`reproduce`] that calls `progress(stage, runs done, runs)` before and after each curve
/// search with its cycles.
pub fn reproduce_with_progress(
    density: SeedDensity,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<Reproduction, ReproduceError> {
    let specs = thesis::figures();
    let total: usize = specs.iter().map(|f| f.runs.len()).sum();
    let stage = "Chapter 4 curve searches and cycles";
    let mut done = 0;
    progress(stage, done, total);
    let mut runs: Vec<Vec<RunResult>> = Vec::new();
    let mut figures: Vec<Figure> = Vec::new();
    let mut cycle_figures: Vec<Figure> = Vec::new();
    for fig in &specs {
        let mut fig_runs = Vec::new();
        for spec in &fig.runs {
            let found = search::search(spec, density)?;
            let (families, failures) = cycles::trace_families(spec, &found.curves)?;
            let full_model = full_model::trace_responses(spec, &found.curves)?;
            let planes = two_parameter::trace_planes(spec, &found.curves, &families)?;
            if let Some(f) =
                figures::cycle_figure(cycle_figure_stem(spec), spec.free, &found.curves, &families)
            {
                cycle_figures.push(f);
            }
            if let Some(f) = figures::plane_figure(plane_figure_stem(spec), spec.free, &planes) {
                cycle_figures.push(f);
            }
            fig_runs.push(RunResult {
                spec: spec.clone(),
                curves: found.curves,
                options: found.options,
                stats: found.stats,
                seconds: found.seconds,
                cycles: families,
                cycle_failures: failures,
                full_model,
                planes,
            });
            done += 1;
            progress(stage, done, total);
        }
        let figure = figures::equilibrium_figure(fig, &fig_runs).map_err(|source| {
            ReproduceError::Figure {
                figure: fig.id.to_owned(),
                source,
            }
        })?;
        figures.extend(figure);
        runs.push(fig_runs);
    }
    figures.extend(cycle_figures);
    let passive = damper::PassiveDamper::of_problems();
    let fig42 = damper::figure(&passive);
    let fig42_section = damper::section(&passive, &report::figure_markdown(&fig42.file_names()));
    let report = with_section_before(
        report::report(density, &specs, &runs, &figures),
        "## Fig. 4.3",
        &fig42_section,
    );
    let mut report = report;
    report.push_str("## Misprints found in Chapter 4\n\n| where | what |\n|---|---|\n");
    for (at, what) in thesis::MISPRINTS {
        report.push_str(&format!("| {at} | {what} |\n"));
    }
    report.push('\n');
    figures.insert(0, fig42);
    let summary = report::summary_json(&specs, &runs);
    Ok(Reproduction {
        density,
        specs,
        runs,
        figures,
        report,
        summary,
    })
}
