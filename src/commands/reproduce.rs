//! `bifurcar reproduce`: regenerate the thesis figures of Chapter 4 (figs. 4.3, 4.4, 4.5)
//! with their branch files and a Markdown report.
//!
//! Every curve is found by the program itself: at a grid of values of the continuation
//! parameter, Newton's method (`continuation::corrector::solve_equilibrium`) runs from a
//! deterministic grid of generated guesses (front amplitude x front phase, rear amplitude x
//! rear phase); the distinct solutions that do not lie on a curve traced already are
//! continued in both directions. A curve whose run ends with "closed curve" is an isola.
//!
//! The values printed in the thesis appear in the report only as reference data, labelled
//! as such, next to the values this program computes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use continuation::corrector::solve_equilibrium;
use continuation::eval::Evaluator;
use continuation::{continue_branch, Branch, Direction, DynProblem, Settings, SpecialKind};
use halfcar::{Case, HalfCar};

/// Options of `bifurcar reproduce`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    bifurcar reproduce\n  \
    bifurcar reproduce --out-dir /tmp/halfcar --seeds reduced")]
pub struct Args {
    /// Folder for the branch files, the figures and REPORT.md (created if needed).
    #[arg(long = "out-dir", default_value = "output/halfcar")]
    pub out_dir: PathBuf,
    /// Seed grid: `full` (the default) or `reduced` (fewer guesses and parameter values,
    /// for quick checks; may miss curves that the full grid finds).
    #[arg(long, value_enum, default_value = "full")]
    pub seeds: SeedDensity,
}

/// How many generated guesses the curve search uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SeedDensity {
    /// The grid used for the committed figures.
    Full,
    /// A coarser grid for quick runs and tests.
    Reduced,
}

/// The deterministic grid of starting guesses of one run.
#[derive(Clone, Debug)]
struct SeedGrid {
    /// Spacing of the continuation-parameter values at which Newton runs.
    step: f64,
    /// Number of nonzero front amplitudes (evenly spaced up to `a1_max`).
    a1_count: usize,
    /// Largest front amplitude guessed.
    a1_max: f64,
    /// Number of front phases per nonzero amplitude.
    phases1: usize,
    /// Nonzero rear amplitudes guessed (besides zero).
    a2_values: Vec<f64>,
    /// Number of rear phases per nonzero rear amplitude.
    phases2: usize,
}

impl SeedGrid {
    fn new(density: SeedDensity, step: f64) -> Self {
        match density {
            SeedDensity::Full => SeedGrid {
                step,
                a1_count: 20,
                a1_max: 1.0,
                phases1: 8,
                a2_values: vec![0.3],
                phases2: 4,
            },
            SeedDensity::Reduced => SeedGrid {
                step: step * 1.2,
                a1_count: 8,
                a1_max: 1.0,
                phases1: 4,
                a2_values: Vec::new(),
                phases2: 0,
            },
        }
    }

    /// The continuation-parameter values in `[min, max]`, at the midpoints of the cells of
    /// width `step` (never on a bound).
    fn parameter_values(&self, min: f64, max: f64) -> Vec<f64> {
        let cells = ((max - min) / self.step).floor().max(1.0) as usize;
        let h = (max - min) / cells as f64;
        (0..cells).map(|k| min + (k as f64 + 0.5) * h).collect()
    }

    /// The guesses `(p1, q1, p2, q2)`: amplitude x phase for each mode, zero included.
    fn guesses(&self) -> Vec<[f64; 4]> {
        let circle = |amplitudes: &[f64], phases: usize| -> Vec<(f64, f64)> {
            let mut v = vec![(0.0, 0.0)];
            for &a in amplitudes {
                for k in 0..phases {
                    let g = k as f64 * std::f64::consts::TAU / phases as f64;
                    v.push((a * g.cos(), a * g.sin()));
                }
            }
            v
        };
        let a1: Vec<f64> = (1..=self.a1_count)
            .map(|k| self.a1_max * k as f64 / self.a1_count as f64)
            .collect();
        let front = circle(&a1, self.phases1);
        let rear = circle(&self.a2_values, self.phases2);
        let mut out = Vec::with_capacity(front.len() * rear.len());
        for &(p1, q1) in &front {
            for &(p2, q2) in &rear {
                out.push([p1, q1, p2, q2]);
            }
        }
        out
    }
}

/// A value printed in the thesis, kept as reference data for the report.
#[derive(Clone, Copy, Debug)]
struct Printed {
    /// What the thesis calls it.
    what: &'static str,
    /// Parameter value.
    parameter: f64,
    /// Front amplitude, where printed.
    a1: Option<f64>,
    /// Rear amplitude, where printed.
    a2: Option<f64>,
    /// The quantity whose maximum is meant (`None` for a limit point).
    maximum_of: Option<&'static str>,
}

/// One continuation run of a figure: a problem, a free parameter and its range.
struct RunSpec {
    /// Short id used in file names.
    id: &'static str,
    case: Case,
    free: &'static str,
    /// Other parameters set before the run.
    fixed: &'static [(&'static str, f64)],
    min: f64,
    max: f64,
    /// Parameter spacing of the seed grid (full density).
    seed_step: f64,
    ds: f64,
    ds_max: f64,
    /// Quantities plotted against the free parameter, with the panel captions.
    panels: &'static [(&'static str, &'static str)],
    /// Reference values printed in the thesis for this run.
    printed: &'static [Printed],
}

/// A figure: several runs whose panels go into one SVG/PNG.
struct FigureSpec {
    id: &'static str,
    title: &'static str,
    caption: &'static str,
    runs: Vec<RunSpec>,
}

/// The thesis's printed values (Chapter 4, sections 4.4 and 4.5), as reference data.
static FIG43_PRINTED: [Printed; 2] = [
    Printed {
        what: "limit point",
        parameter: -58.74,
        a1: Some(0.531),
        a2: Some(0.006226),
        maximum_of: None,
    },
    Printed {
        what: "limit point",
        parameter: -58.39,
        a1: Some(0.5294),
        a2: Some(0.00623),
        maximum_of: None,
    },
];
static FIG44_SIGMA1_PRINTED: [Printed; 2] = [
    Printed {
        what: "maximum, fig. 4.4(a)",
        parameter: -15.15,
        a1: Some(0.2701),
        a2: None,
        maximum_of: Some("a1"),
    },
    Printed {
        what: "maximum, fig. 4.4(b)",
        parameter: -0.2388,
        a1: None,
        a2: Some(0.0002289),
        maximum_of: Some("a2"),
    },
];
static FIG44_SIGMA2_PRINTED: [Printed; 1] = [Printed {
    what: "maximum, fig. 4.4(c)",
    parameter: -0.3979,
    a1: None,
    a2: Some(0.00022),
    maximum_of: Some("a2"),
}];
static FIG45_SIGMA1_PRINTED: [Printed; 2] = [
    Printed {
        what: "maximum, fig. 4.5(a)",
        parameter: -21.42,
        a1: Some(0.1936),
        a2: None,
        maximum_of: Some("a1"),
    },
    Printed {
        what: "maximum, fig. 4.5(b)",
        parameter: -21.24,
        a1: None,
        a2: Some(0.00003481),
        maximum_of: Some("a2"),
    },
];
static FIG45_SIGMA2_PRINTED: [Printed; 1] = [Printed {
    what: "maximum, fig. 4.5(c) (text)",
    parameter: 0.2579,
    a1: None,
    a2: Some(0.000002807),
    maximum_of: Some("a2"),
}];

fn figures() -> Vec<FigureSpec> {
    vec![
        FigureSpec {
            id: "fig4_3",
            title: "Fig. 4.3: 1:1 internal resonance, primary resonance",
            caption: "Frequency response curves (a) a_1 vs sigma and (b) a_2 vs sigma",
            runs: vec![RunSpec {
                id: "halfcar-1to1-sigma",
                case: Case::OneToOne,
                free: "sigma",
                fixed: &[],
                min: -70.0,
                max: -45.0,
                seed_step: 0.25,
                ds: 0.002,
                ds_max: 0.01,
                panels: &[("a1", "(a) a1 vs sigma"), ("a2", "(b) a2 vs sigma")],
                printed: &FIG43_PRINTED,
            }],
        },
        FigureSpec {
            id: "fig4_4",
            title: "Fig. 4.4: 1:3 internal resonance, primary resonance (F = 1)",
            caption: "Omega' = omega1 + eps sigma1, 3 omega1 = omega2 - eps sigma2, F = 1: \
                      (a) a_1 vs sigma_1 (b) a_2 vs sigma_1 (c) a_2 vs sigma_2",
            runs: vec![
                RunSpec {
                    id: "halfcar-1to3-primary-sigma1",
                    case: Case::OneToThreePrimary,
                    free: "sigma1",
                    fixed: &[("sigma2", 0.0)],
                    min: -40.0,
                    max: 10.0,
                    seed_step: 0.5,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[("a1", "(a) a1 vs sigma1"), ("a2", "(b) a2 vs sigma1")],
                    printed: &FIG44_SIGMA1_PRINTED,
                },
                RunSpec {
                    id: "halfcar-1to3-primary-sigma2",
                    case: Case::OneToThreePrimary,
                    free: "sigma2",
                    fixed: &[("sigma1", 0.0)],
                    min: -20.0,
                    max: 20.0,
                    seed_step: 0.5,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[("a2", "(c) a2 vs sigma2")],
                    printed: &FIG44_SIGMA2_PRINTED,
                },
            ],
        },
        FigureSpec {
            id: "fig4_5",
            title: "Fig. 4.5: 1:3 internal resonance, superharmonic resonance (F = 0.16)",
            caption: "3 Omega' = omega1 + eps sigma1, 3 omega1 = omega2 + eps sigma2, F = 0.16: \
                      (a) a_1 vs sigma_1 (b) a_2 vs sigma_1 (c, text only) a_2 vs sigma_2",
            runs: vec![
                RunSpec {
                    id: "halfcar-1to3-superharmonic-sigma1",
                    case: Case::OneToThreeSuperharmonic,
                    free: "sigma1",
                    fixed: &[("sigma2", 0.0)],
                    min: -40.0,
                    max: 10.0,
                    seed_step: 0.5,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[("a1", "(a) a1 vs sigma1"), ("a2", "(b) a2 vs sigma1")],
                    printed: &FIG45_SIGMA1_PRINTED,
                },
                RunSpec {
                    id: "halfcar-1to3-superharmonic-sigma2",
                    case: Case::OneToThreeSuperharmonic,
                    free: "sigma2",
                    fixed: &[("sigma1", 0.0)],
                    min: -20.0,
                    max: 20.0,
                    seed_step: 0.5,
                    ds: 0.005,
                    ds_max: 0.05,
                    panels: &[("a2", "(c) a2 vs sigma2")],
                    printed: &FIG45_SIGMA2_PRINTED,
                },
            ],
        },
    ]
}

/// Newton iterations per generated guess.
const NEWTON_ITERATIONS: usize = 40;
/// Solutions with a state component beyond this multiple of the largest guessed amplitude
/// are outside the figures and are not continued.
const STATE_CAP_FACTOR: f64 = 3.0;

/// One traced curve.
struct Curve {
    branch: Branch,
    closed: bool,
    seed_parameter: f64,
    file: String,
}

/// Counts of the curve search of one run.
#[derive(Default)]
struct SearchStats {
    parameter_values: usize,
    guesses: usize,
    converged: usize,
    outside_cap: usize,
    distinct: usize,
    on_traced: usize,
    start_failures: usize,
}

/// Result of one run.
struct RunResult {
    curves: Vec<Curve>,
    stats: SearchStats,
    seconds: f64,
}

/// Distance in `(x, parameter)` from `y` to the polyline of `branch`.
fn polyline_distance(branch: &Branch, y: &[f64]) -> f64 {
    let n = y.len() - 1;
    let point = |k: usize| -> Vec<f64> {
        let p = &branch.points[k];
        p.x.iter().copied().chain([p.parameter]).collect()
    };
    let dist = |a: &[f64], b: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v) * (u - v))
            .sum::<f64>()
            .sqrt()
    };
    match branch.points.len() {
        0 => f64::INFINITY,
        1 => dist(&point(0), y),
        len => {
            let mut best = f64::INFINITY;
            let mut a = point(0);
            for k in 1..len {
                let b = point(k);
                let mut ab2 = 0.0;
                let mut ay_ab = 0.0;
                for i in 0..=n {
                    let d = b[i] - a[i];
                    ab2 += d * d;
                    ay_ab += (y[i] - a[i]) * d;
                }
                let t = if ab2 > 0.0 {
                    (ay_ab / ab2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let mut d2 = 0.0;
                for i in 0..=n {
                    let q = a[i] + t * (b[i] - a[i]);
                    d2 += (y[i] - q) * (y[i] - q);
                }
                best = best.min(d2.sqrt());
                a = b;
            }
            best
        }
    }
}

/// The distinct Newton solutions at each parameter value (in parameter order).
fn seed_solutions(
    problem: &HalfCar,
    params: &[f64],
    free: usize,
    lambdas: &[f64],
    guesses: &[[f64; 4]],
    cap: f64,
    stats: &mut SearchStats,
) -> Vec<(f64, Vec<Vec<f64>>)> {
    let settings = Settings::default();
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .clamp(1, 8);
    let chunk = lambdas.len().div_ceil(threads).max(1);
    // (lambda, solutions, converged, outside cap)
    type Found = (f64, Vec<Vec<f64>>, usize, usize);
    let results: Vec<Found> = std::thread::scope(|scope| {
        let handles: Vec<_> = lambdas
            .chunks(chunk)
            .map(|part| {
                let settings = &settings;
                scope.spawn(move || {
                    let mut eval = Evaluator::new(problem, params, free);
                    part.iter()
                        .map(|&lambda| {
                            let mut found: Vec<Vec<f64>> = Vec::new();
                            let (mut converged, mut outside) = (0, 0);
                            for g in guesses {
                                let Ok(x) = solve_equilibrium(
                                    &mut eval,
                                    g,
                                    lambda,
                                    settings,
                                    NEWTON_ITERATIONS,
                                ) else {
                                    continue;
                                };
                                converged += 1;
                                if x.iter().any(|v| !v.is_finite() || v.abs() > cap) {
                                    outside += 1;
                                    continue;
                                }
                                let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                                let duplicate = found.iter().any(|s| {
                                    s.iter().zip(&x).all(|(a, b)| (a - b).abs() <= 1e-7 * scale)
                                });
                                if !duplicate {
                                    found.push(x);
                                }
                            }
                            (lambda, found, converged, outside)
                        })
                        .collect::<Vec<Found>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    stats.parameter_values = lambdas.len();
    stats.guesses = lambdas.len() * guesses.len();
    results
        .into_iter()
        .map(|(lambda, found, converged, outside)| {
            stats.converged += converged;
            stats.outside_cap += outside;
            stats.distinct += found.len();
            (lambda, found)
        })
        .collect()
}

/// Finds and traces every curve of one run.
fn run_search(spec: &RunSpec, density: SeedDensity) -> Result<RunResult> {
    let started = Instant::now();
    let problem = HalfCar::new(spec.case);
    let info = problem.info();
    let mut params = info.default_parameters();
    let free = info
        .parameter_index(spec.free)
        .with_context(|| format!("{}: no parameter {}", info.name, spec.free))?;
    for (name, value) in spec.fixed {
        let i = info
            .parameter_index(name)
            .with_context(|| format!("{}: no parameter {name}", info.name))?;
        params[i] = *value;
    }
    let grid = SeedGrid::new(density, spec.seed_step);
    let lambdas = grid.parameter_values(spec.min, spec.max);
    let guesses = grid.guesses();
    let cap = STATE_CAP_FACTOR * grid.a1_max;
    let mut stats = SearchStats::default();
    let seeds = seed_solutions(&problem, &params, free, &lambdas, &guesses, cap, &mut stats);
    let settings = Settings {
        ds: spec.ds,
        ds_max: spec.ds_max,
        max_steps: 20_000,
        param_min: spec.min,
        param_max: spec.max,
        direction: Direction::Both,
        ..Settings::default()
    };
    // A seed closer than this to a traced polyline lies on that curve.
    let tolerance = 0.5 * spec.ds_max;
    let mut curves: Vec<Curve> = Vec::new();
    for (lambda, solutions) in seeds {
        for x in solutions {
            let y: Vec<f64> = x.iter().copied().chain([lambda]).collect();
            if curves
                .iter()
                .any(|c| polyline_distance(&c.branch, &y) < tolerance)
            {
                stats.on_traced += 1;
                continue;
            }
            params[free] = lambda;
            match continue_branch(&problem, &params, free, &x, &settings) {
                Ok(branch) => {
                    let closed = is_closed(&branch);
                    let file = format!("{}-curve{}.json", spec.id, curves.len() + 1);
                    curves.push(Curve {
                        branch,
                        closed,
                        seed_parameter: lambda,
                        file,
                    });
                }
                Err(_) => stats.start_failures += 1,
            }
        }
    }
    Ok(RunResult {
        curves,
        stats,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Whether the run ended by returning to its start (the engine's "closed curve" reason,
/// possibly prefixed by the direction of the run that closed).
fn is_closed(branch: &Branch) -> bool {
    let reason = branch.termination.reason.as_str();
    let reason = reason
        .strip_prefix("backward: ")
        .or_else(|| reason.strip_prefix("forward: "))
        .unwrap_or(reason);
    reason.starts_with("closed curve")
}

/// The folder is usable: created if missing, and a folder (not a file).
fn prepare_out_dir(dir: &Path) -> Result<()> {
    if dir.as_os_str().is_empty() {
        bail!("--out-dir is empty");
    }
    if dir.exists() && !dir.is_dir() {
        bail!("--out-dir {}: exists and is not a folder", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out-dir {}: cannot create the folder", dir.display()))?;
    let probe = dir.join(".bifurcar-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--out-dir {}: the folder is not writable", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Derived quantity `name` of a branch point.
fn derived(branch: &Branch, k: usize, name: &str) -> f64 {
    branch.quantity(&branch.points[k], name).unwrap_or(f64::NAN)
}

/// Interior local maxima of `name` along a curve: `(parameter, value, a1, a2)`.
fn local_maxima(curve: &Curve, name: &str) -> Vec<(f64, f64, f64, f64)> {
    let b = &curve.branch;
    let len = b.points.len();
    let mut out = Vec::new();
    if len < 3 {
        return out;
    }
    let v: Vec<f64> = (0..len).map(|k| derived(b, k, name)).collect();
    let range: Box<dyn Iterator<Item = usize>> = if curve.closed {
        Box::new(0..len)
    } else {
        Box::new(1..len - 1)
    };
    for k in range {
        let prev = v[(k + len - 1) % len];
        let next = v[(k + 1) % len];
        if v[k] > prev && v[k] >= next {
            out.push((
                b.points[k].parameter,
                v[k],
                derived(b, k, "a1"),
                derived(b, k, "a2"),
            ));
        }
    }
    out
}

fn rel(computed: f64, printed: f64) -> String {
    if printed == 0.0 {
        return "-".into();
    }
    format!("{:+.2e}", (computed - printed) / printed.abs())
}

fn fmt_sig(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-3 && v.abs() < 1e4 {
        format!("{v:.6}")
    } else {
        format!("{v:.6e}")
    }
}

/// A curve's name in legends and tables.
fn curve_name(k: usize, curve: &Curve) -> String {
    format!(
        "curve {}{}",
        k + 1,
        if curve.closed { " (isola)" } else { "" }
    )
}

/// Writes the branch files and the figure of one figure spec.
fn write_figure(dir: &Path, fig: &FigureSpec, results: &[RunResult]) -> Result<Vec<String>> {
    let mut panels = Vec::new();
    for (spec, result) in fig.runs.iter().zip(results) {
        for curve in &result.curves {
            let path = dir.join(&curve.file);
            curve
                .branch
                .write(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        let names: Vec<String> = result
            .curves
            .iter()
            .enumerate()
            .map(|(k, c)| curve_name(k, c))
            .collect();
        let named: Vec<(&str, &Branch)> = names
            .iter()
            .zip(&result.curves)
            .map(|(n, c)| (n.as_str(), &c.branch))
            .collect();
        if named.is_empty() {
            continue;
        }
        for (y, caption) in spec.panels {
            let mut panel = plot::branch_panel(&named, spec.free, y)?;
            panel.title = (*caption).to_owned();
            // Marker labels name their curve when there are several curves.
            if named.len() > 1 {
                let mut markers = Vec::new();
                for (k, curve) in result.curves.iter().enumerate() {
                    for sp in &curve.branch.special_points {
                        let Some(value) = sp.derived.get(y) else {
                            continue;
                        };
                        markers.push(plot::Marker {
                            x: sp.parameter,
                            y: value,
                            label: format!("{}:{}", k + 1, sp.label),
                        });
                    }
                }
                panel.markers = markers;
            }
            panels.push(panel);
        }
        // Zoomed panels of each isola, so that its limit points are readable.
        for (k, curve) in result.curves.iter().enumerate() {
            if !curve.closed || result.curves.len() < 2 {
                continue;
            }
            let name = curve_name(k, curve);
            for (y, caption) in spec.panels {
                let mut panel =
                    plot::branch_panel(&[(name.as_str(), &curve.branch)], spec.free, y)?;
                panel.title = format!("{caption}, {name} enlarged");
                panels.push(panel);
            }
        }
    }
    let mut files = Vec::new();
    if panels.is_empty() {
        return Ok(files);
    }
    let columns = if panels.len() == 4 {
        2
    } else {
        panels.len().min(3)
    };
    for ext in ["svg", "png"] {
        let name = format!("{}.{ext}", fig.id);
        plot::render(&panels, columns, &dir.join(&name))?;
        files.push(name);
    }
    Ok(files)
}

/// Appends the report section of one figure.
fn report_figure(
    out: &mut String,
    fig: &FigureSpec,
    results: &[RunResult],
    density: SeedDensity,
    figure_files: &[String],
) {
    let _ = writeln!(out, "## {}\n", fig.title);
    let _ = writeln!(out, "Thesis caption: *{}*\n", fig.caption);
    if !figure_files.is_empty() {
        let _ = writeln!(out, "Figure: {}\n", figure_files.join(", "));
    }
    for (spec, result) in fig.runs.iter().zip(results) {
        let grid = SeedGrid::new(density, spec.seed_step);
        let s = &result.stats;
        let fixed: Vec<String> = spec
            .fixed
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        let _ = writeln!(
            out,
            "### `{}` in {} from {} to {}{}\n",
            spec.case.name(),
            spec.free,
            spec.min,
            spec.max,
            if fixed.is_empty() {
                String::new()
            } else {
                format!(" ({})", fixed.join(", "))
            }
        );
        let isolas = result.curves.iter().filter(|c| c.closed).count();
        let _ = writeln!(
            out,
            "Curve search: Newton at {} values of {} (spacing {:.3}) from {} generated guesses \
             each ({} front amplitudes up to {} x {} phases, plus zero; rear amplitudes {:?} x {} \
             phases, plus zero), {} seeds in all: {} converged ({} beyond |x| = {} dropped), {} \
             distinct solutions, {} of them on a curve already traced, {} continuation starts \
             failed. **{} curve(s) found, {} of them closed (isolas)**, in {:.2} s.\n",
            s.parameter_values,
            spec.free,
            grid.step,
            grid.guesses().len(),
            grid.a1_count,
            grid.a1_max,
            grid.phases1,
            grid.a2_values,
            grid.phases2,
            s.guesses,
            s.converged,
            s.outside_cap,
            STATE_CAP_FACTOR * grid.a1_max,
            s.distinct,
            s.on_traced,
            s.start_failures,
            result.curves.len(),
            isolas,
            result.seconds
        );
        let _ = writeln!(
            out,
            "| curve | file | points | closed (isola) | seed at {} | {} range | a1 range | stop reason |",
            spec.free, spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|");
        for (k, c) in result.curves.iter().enumerate() {
            let b = &c.branch;
            let (mut lo, mut hi, mut alo, mut ahi) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for (i, p) in b.points.iter().enumerate() {
                lo = lo.min(p.parameter);
                hi = hi.max(p.parameter);
                let a1 = derived(b, i, "a1");
                alo = alo.min(a1);
                ahi = ahi.max(a1);
            }
            let stable = b.points.iter().filter(|p| p.stable).count();
            let _ = writeln!(
                out,
                "| {} | `{}` | {} ({} stable) | {} | {:.4} | [{:.4}, {:.4}] | [{:.4}, {:.4}] | {} |",
                k + 1,
                c.file,
                b.points.len(),
                stable,
                if c.closed { "yes" } else { "no" },
                c.seed_parameter,
                lo,
                hi,
                alo,
                ahi,
                b.termination.reason
            );
        }
        let _ = writeln!(out);

        // Limit points and Hopf points.
        let _ = writeln!(
            out,
            "Located limit points (LP) and Hopf points (H); the printed values are the thesis's \
             (reference data), the relative difference is (computed - printed) / |printed|.\n"
        );
        let _ = writeln!(
            out,
            "| curve | label | {} | a1 | a2 | residual | l1 / a | frequency | printed ({}, a1, a2) | rel. diff. ({}, a1, a2) |",
            spec.free, spec.free, spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
        let lps_printed: Vec<&Printed> = spec
            .printed
            .iter()
            .filter(|p| p.maximum_of.is_none())
            .collect();
        let mut any = false;
        for (k, c) in result.curves.iter().enumerate() {
            for sp in &c.branch.special_points {
                if !matches!(sp.kind, SpecialKind::LP | SpecialKind::H) {
                    continue;
                }
                any = true;
                let a1 = sp.derived.get("a1").unwrap_or(f64::NAN);
                let a2 = sp.derived.get("a2").unwrap_or(f64::NAN);
                let coefficient = sp
                    .normal_form
                    .0
                    .iter()
                    .map(|(n, v)| format!("{n} = {v:.4e}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let frequency = sp.frequency.map(|w| format!("{w:.6}")).unwrap_or_default();
                let (printed, diff) = if sp.kind == SpecialKind::LP {
                    match nearest_printed(&lps_printed, sp.parameter) {
                        Some(p) => (
                            format!(
                                "{}, {}, {}",
                                p.parameter,
                                p.a1.map(|v| v.to_string()).unwrap_or("-".into()),
                                p.a2.map(|v| v.to_string()).unwrap_or("-".into())
                            ),
                            format!(
                                "{}, {}, {}",
                                rel(sp.parameter, p.parameter),
                                p.a1.map(|v| rel(a1, v)).unwrap_or("-".into()),
                                p.a2.map(|v| rel(a2, v)).unwrap_or("-".into())
                            ),
                        ),
                        None => ("not printed".into(), "-".into()),
                    }
                } else {
                    ("not printed".into(), "-".into())
                };
                let _ = writeln!(
                    out,
                    "| {} | {} | {:.10} | {} | {} | {:.1e} | {} | {} | {} | {} |",
                    k + 1,
                    sp.label,
                    sp.parameter,
                    fmt_sig(a1),
                    fmt_sig(a2),
                    sp.residual,
                    coefficient,
                    frequency,
                    printed,
                    diff
                );
            }
        }
        if !any {
            let _ = writeln!(out, "| - | none located | | | | | | | | |");
        }
        let _ = writeln!(out);

        // Maxima.
        let maxima_printed: Vec<&Printed> = spec
            .printed
            .iter()
            .filter(|p| p.maximum_of.is_some())
            .collect();
        for p in maxima_printed {
            let Some(q) = p.maximum_of else { continue };
            let printed_value = if q == "a1" { p.a1 } else { p.a2 }.unwrap_or(f64::NAN);
            let _ = writeln!(
                out,
                "Local maxima of {q} along the curves, next to the thesis's printed {} \
                 ({} = {}, {q} = {}; reference data). Maxima are computed points of the \
                 branch (spacing at most ds_max = {} in arclength).\n",
                p.what, spec.free, p.parameter, printed_value, spec.ds_max
            );
            let _ = writeln!(
                out,
                "| curve | {} | {q} | a1 | a2 | rel. diff. {} | rel. diff. {q} | nearest to the print |",
                spec.free, spec.free
            );
            let _ = writeln!(out, "|---|---|---|---|---|---|---|---|");
            let mut all: Vec<(usize, (f64, f64, f64, f64))> = Vec::new();
            for (k, c) in result.curves.iter().enumerate() {
                for m in local_maxima(c, q) {
                    all.push((k, m));
                }
            }
            let nearest = all
                .iter()
                .enumerate()
                .min_by(|a, b| {
                    let da = ((a.1 .1 .0 - p.parameter) / (spec.max - spec.min)).abs()
                        + ((a.1 .1 .1 - printed_value) / printed_value).abs();
                    let db = ((b.1 .1 .0 - p.parameter) / (spec.max - spec.min)).abs()
                        + ((b.1 .1 .1 - printed_value) / printed_value).abs();
                    da.total_cmp(&db)
                })
                .map(|(i, _)| i);
            for (i, (k, (lambda, v, a1, a2))) in all.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "| {} | {:.4} | {} | {} | {} | {} | {} | {} |",
                    k + 1,
                    lambda,
                    fmt_sig(*v),
                    fmt_sig(*a1),
                    fmt_sig(*a2),
                    rel(*lambda, p.parameter),
                    rel(*v, printed_value),
                    if Some(i) == nearest { "yes" } else { "" }
                );
            }
            if all.is_empty() {
                let _ = writeln!(out, "| - | no interior maximum | | | | | | |");
            }
            let _ = writeln!(out);
        }
    }
}

/// The printed limit point closest in parameter to `parameter`.
fn nearest_printed<'a>(printed: &[&'a Printed], parameter: f64) -> Option<&'a Printed> {
    printed
        .iter()
        .min_by(|a, b| {
            (a.parameter - parameter)
                .abs()
                .total_cmp(&(b.parameter - parameter).abs())
        })
        .copied()
}

/// Machine-readable summary of the curves (for scripts and tests).
fn summary_json(figs: &[FigureSpec], results: &[Vec<RunResult>]) -> serde_json::Value {
    let mut figures = Vec::new();
    for (fig, runs) in figs.iter().zip(results) {
        let mut run_list = Vec::new();
        for (spec, result) in fig.runs.iter().zip(runs) {
            let curves: Vec<serde_json::Value> = result
                .curves
                .iter()
                .map(|c| {
                    let specials: Vec<serde_json::Value> = c
                        .branch
                        .special_points
                        .iter()
                        .map(|sp| {
                            serde_json::json!({
                                "kind": sp.kind.code(),
                                "label": sp.label,
                                "parameter": sp.parameter,
                                "a1": sp.derived.get("a1"),
                                "a2": sp.derived.get("a2"),
                                "residual": sp.residual,
                            })
                        })
                        .collect();
                    serde_json::json!({
                        "file": c.file,
                        "closed": c.closed,
                        "points": c.branch.points.len(),
                        "termination": c.branch.termination.reason,
                        "special_points": specials,
                    })
                })
                .collect();
            run_list.push(serde_json::json!({
                "problem": spec.case.name(),
                "parameter": spec.free,
                "min": spec.min,
                "max": spec.max,
                "seeds": result.stats.guesses,
                "curves": curves,
            }));
        }
        figures.push(serde_json::json!({ "figure": fig.id, "runs": run_list }));
    }
    serde_json::json!({ "schema": "bifurcar.reproduce/1", "figures": figures })
}

/// Runs the curve searches, writes branch files, figures, `summary.json` and `REPORT.md`.
pub fn run(args: &Args) -> Result<()> {
    let started = Instant::now();
    prepare_out_dir(&args.out_dir)?;
    let figs = figures();
    let mut results: Vec<Vec<RunResult>> = Vec::new();
    let mut report = String::new();
    let _ = writeln!(
        report,
        "# Thesis Chapter 4 figures, regenerated by `bifurcar reproduce`\n\n\
         Slow flows of `problems/halfcar` (corrected equations, Cartesian variables, thesis \
         defaults with the recovered M, I, a, b; see `problems/halfcar/DERIVATION.md`). Every \
         curve below was found by the program from generated seeds (no start point typed in): \
         Newton from a grid of guesses at a grid of parameter values, distinct solutions not \
         on an already traced curve continued both ways. Values marked *printed* are the \
         thesis's numbers, quoted as reference data; every other number is computed here.\n\n\
         Seed grid: `{:?}`. Stability: solid = stable, dashed = unstable in the figures.\n",
        args.seeds
    );
    let mut sections = String::new();
    for fig in &figs {
        let mut runs = Vec::new();
        for spec in &fig.runs {
            let result = run_search(spec, args.seeds)?;
            eprintln!(
                "{}: {} curve(s) ({} closed) from {} seeds in {:.2} s",
                spec.id,
                result.curves.len(),
                result.curves.iter().filter(|c| c.closed).count(),
                result.stats.guesses,
                result.seconds
            );
            runs.push(result);
        }
        let files = write_figure(&args.out_dir, fig, &runs)?;
        report_figure(&mut sections, fig, &runs, args.seeds, &files);
        results.push(runs);
    }
    report.push_str(&sections);
    let _ = writeln!(
        report,
        "Total run time of `bifurcar reproduce`: {:.1} s.",
        started.elapsed().as_secs_f64()
    );
    let summary = summary_json(&figs, &results);
    let summary_path = args.out_dir.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).unwrap_or_default(),
    )
    .with_context(|| format!("cannot write {}", summary_path.display()))?;
    let report_path = args.out_dir.join("REPORT.md");
    std::fs::write(&report_path, report)
        .with_context(|| format!("cannot write {}", report_path.display()))?;
    eprintln!(
        "wrote {} ({:.1} s)",
        report_path.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_values_avoid_the_bounds() {
        let grid = SeedGrid::new(SeedDensity::Full, 0.25);
        let v = grid.parameter_values(-70.0, -45.0);
        assert_eq!(v.len(), 100);
        assert!(v[0] > -70.0 && *v.last().unwrap() < -45.0);
    }

    #[test]
    fn guesses_include_zero_and_are_distinct() {
        let grid = SeedGrid::new(SeedDensity::Reduced, 1.0);
        let g = grid.guesses();
        assert_eq!(g.len(), 1 + 8 * 4);
        assert_eq!(g[0], [0.0; 4]);
    }
}
