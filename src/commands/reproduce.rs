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

use super::reproduce_cycles;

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
                a2_values: vec![0.2, 0.5],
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
    converged_free: usize,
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

/// Solves the `n x n` system `a z = b` (column-major `a`) by Gaussian elimination with
/// partial pivoting; `None` when it is singular.
fn solve_small(mut a: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let pivot = (c..n).max_by(|&i, &j| a[c * n + i].abs().total_cmp(&a[c * n + j].abs()))?;
        if a[c * n + pivot].abs() < 1e-300 || !a[c * n + pivot].is_finite() {
            return None;
        }
        if pivot != c {
            for col in 0..n {
                a.swap(col * n + c, col * n + pivot);
            }
            b.swap(c, pivot);
        }
        for r in c + 1..n {
            let factor = a[c * n + r] / a[c * n + c];
            for col in c..n {
                a[col * n + r] -= factor * a[col * n + c];
            }
            b[r] -= factor * b[c];
        }
    }
    let mut z = vec![0.0; n];
    for r in (0..n).rev() {
        let mut v = b[r];
        for col in r + 1..n {
            v -= a[col * n + r] * z[col];
        }
        z[r] = v / a[r * n + r];
    }
    z.iter().all(|v| v.is_finite()).then_some(z)
}

/// Newton on `f(x, lambda) = 0` with `lambda` free: minimal-norm steps
/// `dy = -J^T (J J^T)^-1 f` in `y = (x, lambda)`. From a guess near a curve it lands on the
/// curve wherever it passes, also between the seed values of the parameter (so that a
/// narrow isola is not missed only because no seed value falls inside it).
fn free_parameter_newton<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    guess: &[f64],
    lambda: f64,
) -> Option<Vec<f64>> {
    let n = eval.dim();
    let m = n + 1;
    let mut y: Vec<f64> = guess.iter().copied().chain([lambda]).collect();
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * m];
    for _ in 0..NEWTON_ITERATIONS {
        eval.jacobian(&y, &mut f, &mut jac, n, m);
        if f.iter().any(|v| !v.is_finite()) {
            return None;
        }
        // J J^T (n x n, column-major) and the step.
        let mut jjt = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                jjt[j * n + i] = (0..m).map(|c| jac[c * n + i] * jac[c * n + j]).sum();
            }
        }
        let w = solve_small(jjt, f.iter().map(|v| -v).collect())?;
        let mut step = 0.0f64;
        for (c, yc) in y.iter_mut().enumerate() {
            let d: f64 = (0..n).map(|i| jac[c * n + i] * w[i]).sum();
            *yc += d;
            step = step.max(d.abs());
        }
        if !step.is_finite() {
            return None;
        }
        if step <= 1e-12 * (1.0 + y.iter().fold(0.0f64, |a, v| a.max(v.abs()))) {
            return Some(y);
        }
    }
    None
}

/// The distinct solutions `(x, parameter)` found from the guesses at each seed value of
/// the parameter (in parameter order): Newton at the fixed seed value, and Newton with
/// the parameter free (polished at fixed parameter) when it lands inside `[min, max]`.
#[allow(clippy::too_many_arguments)]
fn seed_solutions(
    problem: &HalfCar,
    params: &[f64],
    free: usize,
    lambdas: &[f64],
    bounds: (f64, f64),
    guesses: &[[f64; 4]],
    cap: f64,
    stats: &mut SearchStats,
) -> Vec<Vec<Vec<f64>>> {
    let settings = Settings::default();
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .clamp(1, 8);
    let chunk = lambdas.len().div_ceil(threads).max(1);
    // (solutions, converged at fixed parameter, converged with free parameter, outside cap)
    type Found = (Vec<Vec<f64>>, usize, usize, usize);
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
                            let (mut fixed, mut loose, mut outside) = (0, 0, 0);
                            let mut keep = |y: Vec<f64>, found: &mut Vec<Vec<f64>>| {
                                if y.iter().take(4).any(|v| !v.is_finite() || v.abs() > cap) {
                                    outside += 1;
                                    return;
                                }
                                let scale = 1.0 + y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                                let duplicate = found.iter().any(|s| {
                                    s.iter().zip(&y).all(|(a, b)| (a - b).abs() <= 1e-7 * scale)
                                });
                                if !duplicate {
                                    found.push(y);
                                }
                            };
                            for g in guesses {
                                if let Ok(x) = solve_equilibrium(
                                    &mut eval,
                                    g,
                                    lambda,
                                    settings,
                                    NEWTON_ITERATIONS,
                                ) {
                                    fixed += 1;
                                    keep(x.into_iter().chain([lambda]).collect(), &mut found);
                                }
                                let Some(y) = free_parameter_newton(&mut eval, g, lambda) else {
                                    continue;
                                };
                                let l = y[4];
                                if !(l > bounds.0 && l < bounds.1) {
                                    continue;
                                }
                                if let Ok(x) = solve_equilibrium(
                                    &mut eval,
                                    &y[..4],
                                    l,
                                    settings,
                                    NEWTON_ITERATIONS,
                                ) {
                                    loose += 1;
                                    keep(x.into_iter().chain([l]).collect(), &mut found);
                                }
                            }
                            (found, fixed, loose, outside)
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
        .map(|(found, fixed, loose, outside)| {
            stats.converged += fixed;
            stats.converged_free += loose;
            stats.outside_cap += outside;
            stats.distinct += found.len();
            found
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
    let seeds = seed_solutions(
        &problem,
        &params,
        free,
        &lambdas,
        (spec.min, spec.max),
        &guesses,
        cap,
        &mut stats,
    );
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
    for solutions in seeds {
        for y in solutions {
            if curves
                .iter()
                .any(|c| polyline_distance(&c.branch, &y) < tolerance)
            {
                stats.on_traced += 1;
                continue;
            }
            let (x, lambda) = (&y[..4], y[4]);
            params[free] = lambda;
            match continue_branch(&problem, &params, free, x, &settings) {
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

/// Whether the run ended by returning to its start.
fn is_closed(branch: &Branch) -> bool {
    branch.termination.is_closed()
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
            out.push(refined_maximum(b, k, name, curve.closed));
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

/// Removes branch files `<id>-curve<N>.json` with `N` above `count` left in `dir` by an
/// earlier run that found more curves (so the folder holds exactly this run's curves).
fn remove_stale_curves(dir: &Path, id: &str, count: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!("{id}-curve");
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let number = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".json"))
            .and_then(|n| n.parse::<usize>().ok());
        if matches!(number, Some(n) if n > count) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Colour index of curve `k` in [`plot::PALETTE`] (the one `plot::branch_panel` gives the
/// `k`-th branch of a panel).
fn curve_color(k: usize) -> usize {
    1 + k % (plot::PALETTE.len() - 1)
}

/// A panel of the curves `which` (indices into `curves`) with `y` against `free`, each
/// curve in its own colour (the same in every panel of the figure), special points other
/// than neutral saddles marked (prefixed by the curve number when the run has several).
fn curves_panel(
    curves: &[Curve],
    which: &[usize],
    free: &str,
    y: &str,
    title: String,
    with_markers: &dyn Fn(usize) -> bool,
) -> Result<plot::Panel> {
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
            series.color = curve_color(which[series.color - 1]);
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
            markers.push(plot::Marker {
                x: sp.parameter,
                y: value,
                label,
            });
        }
    }
    panel.markers = markers;
    Ok(panel)
}

/// When an axis of `panel` spans a tiny range far from zero (its tick labels would need
/// more digits than fit), shifts it by a round offset `c` and names the axis `name - (c)`.
fn recenter(panel: &mut plot::Panel) {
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

/// The closed curves of a run grouped by the order of magnitude of `y` on them (so that an
/// enlarged panel shows curves of similar size together).
fn isola_groups(curves: &[Curve], y: &str) -> Vec<Vec<usize>> {
    let mut groups: Vec<(i32, Vec<usize>)> = Vec::new();
    for (k, c) in curves.iter().enumerate() {
        if !c.closed {
            continue;
        }
        let b = &c.branch;
        let mean = (0..b.points.len())
            .map(|i| derived(b, i, y).abs())
            .sum::<f64>()
            / b.points.len().max(1) as f64;
        let order = if mean > 0.0 {
            mean.log10().floor() as i32
        } else {
            i32::MIN
        };
        match groups.iter_mut().find(|(o, _)| *o == order) {
            Some((_, g)) => g.push(k),
            None => groups.push((order, vec![k])),
        }
    }
    groups.sort_by_key(|(o, _)| std::cmp::Reverse(*o));
    groups.into_iter().map(|(_, g)| g).collect()
}

/// Writes the branch files and the figure of one figure spec; returns the figure files.
fn write_figure(dir: &Path, fig: &FigureSpec, results: &[RunResult]) -> Result<Vec<String>> {
    // One row per plotted quantity: the full panel, then enlarged panels of the isolas.
    let mut rows: Vec<Vec<plot::Panel>> = Vec::new();
    for (spec, result) in fig.runs.iter().zip(results) {
        remove_stale_curves(dir, spec.id, result.curves.len());
        for curve in &result.curves {
            let path = dir.join(&curve.file);
            curve
                .branch
                .write(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        let curves = &result.curves;
        if curves.is_empty() {
            continue;
        }
        for (y, caption) in spec.panels {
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
                .filter(|&k| !curves[k].closed)
                .map(largest)
                .fold(f64::NAN, f64::max);
            let (shown, left_out): (Vec<usize>, Vec<usize>) = (0..curves.len()).partition(|&k| {
                !curves[k].closed || open_max.is_nan() || largest(k) <= 10.0 * open_max
            });
            let title = if left_out.is_empty() {
                (*caption).to_owned()
            } else {
                let list: Vec<String> = left_out.iter().map(|k| (k + 1).to_string()).collect();
                format!("{caption}; isolas {}: right", list.join(", "))
            };
            // With enlarged panels the full panel leaves the isolas' labels out.
            let mut row = vec![curves_panel(curves, &shown, spec.free, y, title, &|k| {
                !(enlarged && curves[k].closed)
            })?];
            for group in groups {
                let list: Vec<String> = group.iter().map(|k| (k + 1).to_string()).collect();
                let mut panel = curves_panel(
                    curves,
                    &group,
                    spec.free,
                    y,
                    format!("{caption}: isola(s) {} enlarged", list.join(", ")),
                    &|_| true,
                )?;
                recenter(&mut panel);
                row.push(panel);
            }
            rows.push(row);
        }
    }
    let mut files = Vec::new();
    if rows.is_empty() {
        return Ok(files);
    }
    // Several rows when isolas are enlarged (one row per quantity), else all side by side.
    let widest = rows.iter().map(Vec::len).max().unwrap_or(1);
    let panels: Vec<plot::Panel> = rows.into_iter().flatten().collect();
    let columns = if widest == 1 {
        panels.len().min(3)
    } else {
        widest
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
    summary: &mut Vec<String>,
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
             phases, plus zero), {} seeds in all. Newton at the fixed seed value converged from {}; \
             Newton with {} free (minimal-norm steps, then polished at fixed {}) converged inside \
             the range from {}; {} solutions beyond |x| = {} dropped; {} \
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
            spec.free,
            spec.free,
            s.converged_free,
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
            "Limits of the search: a curve that lies entirely between two seed values of {} \
             (narrower than {:.3}) or whose amplitudes are far from every guess can be missed; \
             a seed closer than {} (half of ds_max) to a traced curve in (p1, q1, p2, q2, {}) \
             counts as on it.\n",
            spec.free,
            grid.step,
            0.5 * spec.ds_max,
            spec.free
        );
        let _ = writeln!(
            out,
            "| curve | file | points | closed (isola) | seed at {} | {} range | a1 range | a2 range | stop reason |",
            spec.free, spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
        for (k, c) in result.curves.iter().enumerate() {
            let b = &c.branch;
            let range = |f: &dyn Fn(usize) -> f64| {
                (0..b.points.len()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
                    (lo.min(f(i)), hi.max(f(i)))
                })
            };
            let (lo, hi) = range(&|i| b.points[i].parameter);
            let (a1lo, a1hi) = range(&|i| derived(b, i, "a1"));
            let (a2lo, a2hi) = range(&|i| derived(b, i, "a2"));
            let stable = b.points.iter().filter(|p| p.stable).count();
            let _ = writeln!(
                out,
                "| {} | `{}` | {} ({} stable) | {} | {:.4} | [{:.4}, {:.4}] | [{}, {}] | [{}, {}] | {} |",
                k + 1,
                c.file,
                b.points.len(),
                stable,
                if c.closed { "yes" } else { "no" },
                c.seed_parameter,
                lo,
                hi,
                fmt_sig(a1lo),
                fmt_sig(a1hi),
                fmt_sig(a2lo),
                fmt_sig(a2hi),
                b.termination.reason
            );
        }
        let _ = writeln!(out);

        let mut matched = report_special_points(out, spec, result, fig.id, summary);
        matched.extend(report_maxima(out, spec, result, fig.id, summary));
        let extra: Vec<String> = (0..result.curves.len())
            .filter(|k| !matched.contains(k))
            .map(|k| curve_name(k, &result.curves[k]))
            .collect();
        if !extra.is_empty() {
            let _ = writeln!(
                out,
                "**More curves than the thesis describes:** {} {} none of the printed points \
                 of this run; the thesis's text does not mention them. They are plotted and \
                 their branch files are written like the others.\n",
                extra.join(", "),
                if extra.len() == 1 { "carries" } else { "carry" }
            );
        }
    }
}

/// Relative mismatch of a located point with a printed one, over the printed fields.
fn mismatch(p: &Printed, parameter: f64, a1: f64, a2: f64) -> f64 {
    let mut d = ((parameter - p.parameter) / p.parameter.abs().max(1e-12)).abs();
    if let Some(v) = p.a1 {
        d += ((a1 - v) / v).abs();
    }
    if let Some(v) = p.a2 {
        d += ((a2 - v) / v).abs();
    }
    d
}

/// The table of located limit points and Hopf points of one run. Each printed limit point
/// is set beside the located limit point that matches it best (in parameter, a1 and a2).
/// Returns the curves that carry a printed point.
fn report_special_points(
    out: &mut String,
    spec: &RunSpec,
    result: &RunResult,
    fig: &str,
    summary: &mut Vec<String>,
) -> Vec<usize> {
    let _ = writeln!(
        out,
        "Located limit points (LP) and Hopf points (H). *Printed* values are the thesis's \
         (reference data), each set beside the located point that matches it best; the \
         relative difference is (computed - printed) / |printed|. `a` is the fold's \
         normal-form coefficient, `l1` the first Lyapunov coefficient.\n"
    );
    let _ = writeln!(
        out,
        "| curve | label | {0} | a1 | a2 | residual | a / l1 | frequency | printed ({0}, a1, a2) | rel. diff. ({0}, a1, a2) |",
        spec.free
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    let mut located: Vec<(usize, &continuation::SpecialPoint)> = Vec::new();
    for (k, c) in result.curves.iter().enumerate() {
        for sp in &c.branch.special_points {
            if matches!(sp.kind, SpecialKind::LP | SpecialKind::H) {
                located.push((k, sp));
            }
        }
    }
    let quantity =
        |sp: &continuation::SpecialPoint, name: &str| sp.derived.get(name).unwrap_or(f64::NAN);
    // printed index -> located index
    let mut matched: Vec<Option<&Printed>> = vec![None; located.len()];
    for p in spec.printed.iter().filter(|p| p.maximum_of.is_none()) {
        let best =
            located
                .iter()
                .enumerate()
                .filter(|(_, (_, sp))| sp.kind == SpecialKind::LP)
                .min_by(|(_, (_, a)), (_, (_, b))| {
                    mismatch(p, a.parameter, quantity(a, "a1"), quantity(a, "a2")).total_cmp(
                        &mismatch(p, b.parameter, quantity(b, "a1"), quantity(b, "a2")),
                    )
                })
                .map(|(i, _)| i);
        if let Some(i) = best {
            matched[i] = Some(p);
        }
    }
    for ((k, sp), printed) in located.iter().zip(&matched) {
        let (a1, a2) = (quantity(sp, "a1"), quantity(sp, "a2"));
        let coefficient = sp
            .normal_form
            .0
            .iter()
            .map(|(n, v)| format!("{n} = {v:.4e}"))
            .collect::<Vec<_>>()
            .join(", ");
        let frequency = sp.frequency.map(|w| format!("{w:.6}")).unwrap_or_default();
        let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_else(|| "-".into());
        let (printed_text, diff) = match printed {
            Some(p) => (
                format!("{}, {}, {}", p.parameter, opt(p.a1), opt(p.a2)),
                format!(
                    "{}, {}, {}",
                    rel(sp.parameter, p.parameter),
                    p.a1.map(|v| rel(a1, v)).unwrap_or_else(|| "-".into()),
                    p.a2.map(|v| rel(a2, v)).unwrap_or_else(|| "-".into())
                ),
            ),
            None => ("not printed".into(), "-".into()),
        };
        if let Some(p) = printed {
            summary.push(format!(
                "| {fig} | {} ({}) | {printed_text} | curve {} {} | {:.6}, {}, {} | {diff} | |",
                p.what,
                spec.free,
                k + 1,
                sp.label,
                sp.parameter,
                fmt_sig(a1),
                fmt_sig(a2)
            ));
        }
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
            printed_text,
            diff
        );
    }
    if located.is_empty() {
        let _ = writeln!(out, "| - | none located | | | | | | | | |");
    }
    let neutral: usize = result
        .curves
        .iter()
        .map(|c| {
            c.branch
                .special_points
                .iter()
                .filter(|sp| sp.kind == SpecialKind::NSE)
                .count()
        })
        .sum();
    let _ = writeln!(out);
    if neutral > 0 {
        let _ = writeln!(
            out,
            "Also located: {neutral} neutral saddle(s) (NSE: real eigenvalues +-lambda, not a \
             bifurcation), listed in the branch files and not marked in the figures.\n"
        );
    }
    located
        .iter()
        .zip(&matched)
        .filter(|(_, m)| m.is_some())
        .map(|((k, _), _)| *k)
        .collect()
}

/// A maximum refined by the parabola through the computed point `k` and its neighbours
/// (in arclength): `(parameter, value, a1, a2)`.
fn refined_maximum(branch: &Branch, k: usize, name: &str, closed: bool) -> (f64, f64, f64, f64) {
    let len = branch.points.len();
    let idx = [(k + len - 1) % len, k, (k + 1) % len];
    let y = |i: usize| -> Vec<f64> {
        let p = &branch.points[i];
        p.x.iter().copied().chain([p.parameter]).collect()
    };
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v) * (u - v))
            .sum::<f64>()
            .sqrt()
    };
    let fallback = (
        branch.points[k].parameter,
        derived(branch, k, name),
        derived(branch, k, "a1"),
        derived(branch, k, "a2"),
    );
    if !closed && (k == 0 || k + 1 >= len) {
        return fallback;
    }
    let s = [
        -dist(&y(idx[0]), &y(idx[1])),
        0.0,
        dist(&y(idx[1]), &y(idx[2])),
    ];
    // Lagrange parabola through (s_i, v_i), evaluated at `at`.
    let parabola = |v: [f64; 3], at: f64| -> f64 {
        (0..3)
            .map(|i| {
                let mut w = v[i];
                for j in 0..3 {
                    if j != i {
                        w *= (at - s[j]) / (s[i] - s[j]);
                    }
                }
                w
            })
            .sum()
    };
    let values = idx.map(|i| derived(branch, i, name));
    // Vertex of the parabola through the three values.
    let (d0, d2) = (s[0] - s[1], s[2] - s[1]);
    let (f0, f2) = (values[0] - values[1], values[2] - values[1]);
    let denominator = f0 * d2 - f2 * d0;
    if denominator == 0.0 || !(d0 < 0.0 && d2 > 0.0) {
        return fallback;
    }
    let at = 0.5 * (f0 * d2 * d2 - f2 * d0 * d0) / denominator;
    if !at.is_finite() || at < s[0] || at > s[2] {
        return fallback;
    }
    let field = |name: &str| parabola(idx.map(|i| derived(branch, i, name)), at);
    let parameter = parabola(idx.map(|i| branch.points[i].parameter), at);
    (parameter, parabola(values, at), field("a1"), field("a2"))
}

/// Values of `name` where a curve crosses `parameter` (linear interpolation between
/// computed points).
fn values_at(curve: &Curve, parameter: f64, name: &str) -> Vec<f64> {
    let b = &curve.branch;
    let mut out = Vec::new();
    for k in 1..b.points.len() {
        let (l0, l1) = (b.points[k - 1].parameter, b.points[k].parameter);
        if (l0 - parameter) * (l1 - parameter) <= 0.0 && l0 != l1 {
            let t = (parameter - l0) / (l1 - l0);
            let (v0, v1) = (derived(b, k - 1, name), derived(b, k, name));
            out.push(v0 + t * (v1 - v0));
        }
    }
    out
}

/// The tables of local maxima of one run next to the printed "maximum" points. Returns the
/// curves that carry the maximum nearest to a printed one.
fn report_maxima(
    out: &mut String,
    spec: &RunSpec,
    result: &RunResult,
    fig: &str,
    summary: &mut Vec<String>,
) -> Vec<usize> {
    let mut matched = Vec::new();
    for p in spec.printed.iter().filter(|p| p.maximum_of.is_some()) {
        let Some(q) = p.maximum_of else { continue };
        let printed_value = if q == "a1" { p.a1 } else { p.a2 }.unwrap_or(f64::NAN);
        let _ = writeln!(
            out,
            "Local maxima of {q} along the curves (refined by a parabola through the computed \
             point and its two neighbours), next to the thesis's printed {} ({} = {}, {q} = {}; \
             reference data).\n",
            p.what, spec.free, p.parameter, printed_value
        );
        let _ = writeln!(
            out,
            "| curve | {0} | {q} | a1 | a2 | rel. diff. {0} | rel. diff. {q} | nearest to the print |",
            spec.free
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|");
        let mut all: Vec<(usize, (f64, f64, f64, f64))> = Vec::new();
        for (k, c) in result.curves.iter().enumerate() {
            for m in local_maxima(c, q) {
                all.push((k, m));
            }
        }
        let width = spec.max - spec.min;
        let score = |m: &(f64, f64, f64, f64)| {
            ((m.0 - p.parameter) / width).abs() + ((m.1 - printed_value) / printed_value).abs()
        };
        let nearest = all
            .iter()
            .enumerate()
            .min_by(|a, b| score(&a.1 .1).total_cmp(&score(&b.1 .1)))
            .map(|(i, _)| i);
        let mut crossings = Vec::new();
        for (k, c) in result.curves.iter().enumerate() {
            for v in values_at(c, p.parameter, q) {
                crossings.push(format!("{} (curve {})", fmt_sig(v), k + 1));
            }
        }
        if let Some(i) = nearest {
            let (k, (lambda, v, _, _)) = all[i];
            matched.push(k);
            summary.push(format!(
                "| {fig} | {} ({q} vs {}) | {}, {q} = {} | curve {} local max of {q} | {:.6}, {q} = {} | {}, {} | {} |",
                p.what,
                spec.free,
                p.parameter,
                printed_value,
                k + 1,
                lambda,
                fmt_sig(v),
                rel(lambda, p.parameter),
                rel(v, printed_value),
                crossings.join(", ")
            ));
        }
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
        let _ = writeln!(
            out,
            "\nThe computed curves at the printed {} = {}: {q} = {}.\n",
            spec.free,
            p.parameter,
            if crossings.is_empty() {
                "no curve passes there".to_owned()
            } else {
                crossings.join(", ")
            }
        );
    }
    matched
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
    let mut summary: Vec<String> = Vec::new();
    let mut counts: Vec<String> = Vec::new();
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
            counts.push(format!(
                "| {} | `{}` in {} | {} | {} | {} |",
                fig.id,
                spec.case.name(),
                spec.free,
                result.stats.guesses,
                result.curves.len(),
                result.curves.iter().filter(|c| c.closed).count()
            ));
            runs.push(result);
        }
        let files = write_figure(&args.out_dir, fig, &runs)?;
        report_figure(&mut sections, fig, &runs, args.seeds, &files, &mut summary);
        for (spec, result) in fig.runs.iter().zip(&runs) {
            let problem = HalfCar::new(spec.case);
            let curves: Vec<&Branch> = result.curves.iter().map(|c| &c.branch).collect();
            let bounds = (spec.min, spec.max);
            let families =
                reproduce_cycles::trace_families(&problem, spec.id, &curves, spec.free, bounds);
            let stem = format!("{}-cycles", spec.id);
            let files = reproduce_cycles::write_cycle_figure(
                &args.out_dir,
                &stem,
                spec.free,
                &curves,
                &families,
            )?;
            for f in &families {
                eprintln!(
                    "{}: {} cycles from curve {} {} in {:.2} s ({})",
                    spec.id,
                    f.branch.points.len(),
                    f.curve,
                    f.hopf,
                    f.seconds,
                    f.branch.termination.reason
                );
            }
            reproduce_cycles::report(&mut sections, spec.id, spec.free, &families, &files);
        }
        results.push(runs);
    }
    let _ = writeln!(
        report,
        "## Summary\n\nEvery value the thesis prints for figs. 4.3-4.5 (reference data) next to \
         the best-matching computed point; relative differences are (computed - printed) / \
         |printed|. Details and every located point are in the sections below.\n\n\
         | figure | printed quantity | printed | computed at | computed | rel. diff. | computed a1 or a2 \
         at the printed parameter (maxima) |\n\
         |---|---|---|---|---|---|---|"
    );
    for row in &summary {
        let _ = writeln!(report, "{row}");
    }
    let _ = writeln!(
        report,
        "\nCurves found (a closed curve is an isola):\n\n\
         | figure | run | seeds | curves | isolas |\n|---|---|---|---|---|"
    );
    for row in &counts {
        let _ = writeln!(report, "{row}");
    }
    let _ = writeln!(report);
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
