//! `bifurcar random-road` and `bifurcar random-road-mc`: the MR-damper quarter and half car on
//! a random road (thesis chapters 2-3), covariance analysis over speed and currents, figures,
//! and the Monte Carlo check of the equivalent linearisation.

use std::fmt::Write as _;

use anyhow::{bail, Result};
use random_road::figures::sweep_figures;
use random_road::model::Delay;
use random_road::montecarlo::{compare_with_progress, McOptions};
use random_road::params::Parameters;
use random_road::sweep::{parse_range, sweep, ModelKind, Report, SweepSpec};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Vehicle model argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// Quarter car (7 states).
    Quarter,
    /// Half car (14 states).
    Half,
}

impl From<ModelArg> for ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Quarter => ModelKind::Quarter,
            ModelArg::Half => ModelKind::Half,
        }
    }
}

/// Delay argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DelayArg {
    /// Exact front-rear delay tau = (a + b) / V (transition matrix exp(F tau)).
    Exact,
    /// Neglected (transition matrix = identity, as in the thesis).
    Neglected,
}

fn delay_of(delay: Option<DelayArg>, no_delay: bool) -> Delay {
    match (delay, no_delay) {
        (Some(DelayArg::Neglected), _) | (None, true) => Delay::Neglected,
        _ => Delay::Exact,
    }
}

fn load_params(path: Option<&Path>) -> Result<Parameters> {
    Ok(match path {
        Some(p) => Parameters::from_file(p)?,
        None => Parameters::thesis(),
    })
}

/// Options of `bifurcar random-road`.
#[derive(clap::Args)]
#[command(
    after_help = "Each (current, speed) point solves the stationary covariance \
    F P + P F^T + W = 0 of the equivalent-linearised model coupled with Wen's n = 1 formulas \
    for C_h, K_h (Newton), and reports rms values in SI units. Without --out the JSON \
    (schema bifurcar.random-road/1) goes to standard output.\n\n\
    Parameter files (TOML) override the defaults: sections [road], [quarter], [half] and \
    [[damper]] entries keyed by current (see crates/random-road/MODEL.md).\n\n\
    Examples:\n  \
    bifurcar random-road quarter --out output/random-road-quarter.json --plots output\n  \
    bifurcar random-road half --current 0.5 --current 1.5 --speeds 10:30:5 --delay neglected\n  \
    bifurcar random-road quarter --params my-car.toml --speeds 20"
)]
pub struct Args {
    /// Vehicle model.
    #[arg(value_enum)]
    pub model: ModelArg,
    /// Damper current in A, repeatable; default: every current of the damper table.
    #[arg(long = "current", allow_hyphen_values = true)]
    pub currents: Vec<f64>,
    /// Speeds [m/s] as start:stop:step (inclusive) or a single value.
    #[arg(long, default_value = "5:40:1")]
    pub speeds: String,
    /// TOML file overriding the default parameters.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Front-rear delay treatment (half car); default exact.
    #[arg(long, value_enum)]
    pub delay: Option<DelayArg>,
    /// Same as --delay neglected.
    #[arg(long, conflicts_with = "delay")]
    pub no_delay: bool,
    /// Output JSON file (written atomically).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Folder for the figures (thesis figs 2.3-2.4 or 3.2-3.5), SVG and PNG.
    #[arg(long)]
    pub plots: Option<PathBuf>,
}

/// Runs `bifurcar random-road`.
pub fn run(args: &Args) -> Result<()> {
    let params = load_params(args.params.as_deref())?;
    let model = ModelKind::from(args.model);
    let mut spec = SweepSpec::thesis(model, &params);
    if !args.currents.is_empty() {
        spec.currents = args.currents.clone();
    }
    spec.speeds = parse_range(&args.speeds).map_err(|e| anyhow::anyhow!("--speeds {e}"))?;
    spec.delay = delay_of(args.delay, args.no_delay);
    let report = sweep(&params, &spec)?;
    let text = serde_json::to_string_pretty(&report.to_json())? + "\n";
    // With --out the summary and the files written go to stdout; without, stdout is the
    // JSON and the files written are listed on stderr.
    let mut log = String::new();
    match &args.out {
        Some(path) => {
            crate::output::write_file(path, text.as_bytes())?;
            log.push_str(&summary(&report));
            let _ = writeln!(log, "wrote {}", path.display());
        }
        None => crate::output::print(text.as_bytes())?,
    }
    if let Some(dir) = &args.plots {
        for file in figures(&report, dir)? {
            if args.out.is_some() {
                let _ = writeln!(log, "wrote {}", file.display());
            } else {
                eprintln!("wrote {}", file.display());
            }
        }
    }
    crate::output::print(log.as_bytes())
}

/// The sweep in a few lines: convergence, then the rms values at three speeds.
fn summary(report: &Report) -> String {
    let mut text = String::new();
    let names = report.spec.model.outputs();
    let max_it = report
        .points
        .iter()
        .map(|p| p.iterations)
        .max()
        .unwrap_or(0);
    let max_res = report.points.iter().map(|p| p.residual).fold(0.0, f64::max);
    let max_lyap = report
        .points
        .iter()
        .map(|p| p.lyapunov_residual)
        .fold(0.0, f64::max);
    let _ = writeln!(
        text,
        "{} car, delay {}, {} points: max iterations {max_it}, max linearisation residual \
         {max_res:.1e}, max Lyapunov residual {max_lyap:.1e}",
        report.spec.model.name(),
        report.to_json()["delay"].as_str().unwrap_or("exact"),
        report.points.len()
    );
    let _ = write!(text, "{:>7} {:>6}", "I [A]", "V[m/s]");
    for n in names {
        let _ = write!(text, " {:>12}", short(n));
    }
    text.push('\n');
    let speeds = &report.spec.speeds;
    let pick: Vec<f64> = [0, speeds.len() / 2, speeds.len().saturating_sub(1)]
        .iter()
        .map(|&i| speeds[i])
        .collect();
    for p in report.points.iter().filter(|p| pick.contains(&p.speed)) {
        let _ = write!(text, "{:>7} {:>6}", p.current, p.speed);
        for (_, v) in &p.rms {
            let _ = write!(text, " {v:>12.4e}");
        }
        text.push('\n');
    }
    text
}

fn short(name: &str) -> String {
    name.replace("acceleration", "acc")
        .replace("control_force", "force")
        .replace("road_holding", "tyre")
        .replace("suspension_", "")
}

/// Draws the thesis figures of a report (figs 2.3-2.4 or 3.2-3.5, [`random_road::figures`])
/// into `dir`; returns the files written.
fn figures(report: &Report, dir: &Path) -> Result<Vec<PathBuf>> {
    // Neglected-delay half-car figures get their own names so both sets can sit side by side.
    let stem = match (report.spec.model, report.spec.delay) {
        (ModelKind::Half, Delay::Neglected) => "half-neglected".to_string(),
        (m, _) => m.name().to_string(),
    };
    let mut written = Vec::new();
    for figure in sweep_figures(report, &format!("random-road-{stem}-"), &[]) {
        for name in figure.file_names() {
            let path = dir.join(name);
            crate::figure::write(&figure.panels, figure.columns, &path)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Most RK4 time steps of one `random-road-mc` run, over all paths: 40 times the default
/// run (200 paths of 25 s at dt = 2e-5 s, 2.5e8 steps). At the rate reported in the issue
/// that asked for the cap (1e6 default paths in about 46 h, 0.17 s per path of 1.25e6
/// steps), the cap is about 22 minutes.
pub const MC_STEPS_CAP: f64 = 1e10;

/// Options of `bifurcar random-road-mc`.
#[derive(clap::Args)]
#[command(
    after_help = "Simulates the nonlinear model (Bouc-Wen z law, n = 1) on \
    independent white-noise road paths with RK4 and compares the rms values with the \
    covariance results: Monte Carlo standard error, relative difference, z-score, and the \
    relative change when the time step is doubled (on the same road paths).\n\n\
    Examples:\n  \
    bifurcar random-road-mc quarter --current 1.0 --speed 20 --paths 200 --seed 1\n  \
    bifurcar random-road-mc half --current 0.5 --speed 30 --paths 50 --out mc.json"
)]
pub struct McArgs {
    /// Vehicle model.
    #[arg(value_enum)]
    pub model: ModelArg,
    /// Damper current in A.
    #[arg(long)]
    pub current: f64,
    /// Speed [m/s].
    #[arg(long)]
    pub speed: f64,
    /// Number of independent paths (all paths together at most 1e10 time steps).
    #[arg(long, default_value_t = McOptions::default().paths)]
    pub paths: usize,
    /// Seed (path i uses stream i of ChaCha8 with this seed).
    #[arg(long, default_value_t = McOptions::default().seed)]
    pub seed: u64,
    /// Time step in s.
    #[arg(long, default_value_t = McOptions::default().dt)]
    pub dt: f64,
    /// Discarded initial time per path in s.
    #[arg(long, default_value_t = McOptions::default().burn_in)]
    pub burn_in: f64,
    /// Averaging time per path in s.
    #[arg(long, default_value_t = McOptions::default().duration)]
    pub duration: f64,
    /// Skip the rerun with step 2 dt.
    #[arg(long)]
    pub no_dt_check: bool,
    /// TOML file overriding the default parameters.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Front-rear delay treatment (half car); default exact.
    #[arg(long, value_enum)]
    pub delay: Option<DelayArg>,
    /// Same as --delay neglected.
    #[arg(long, conflicts_with = "delay")]
    pub no_delay: bool,
    /// Output JSON file (schema bifurcar.random-road-mc/1).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `bifurcar random-road-mc`.
pub fn run_mc(args: &McArgs) -> Result<()> {
    let params = load_params(args.params.as_deref())?;
    let opts = McOptions {
        paths: args.paths,
        seed: args.seed,
        dt: args.dt,
        burn_in: args.burn_in,
        duration: args.duration,
        check_dt: !args.no_dt_check,
    };
    let delay = delay_of(args.delay, args.no_delay);
    let steps_per_path = (args.burn_in + args.duration) / args.dt;
    let steps = args.paths as f64 * steps_per_path;
    if steps.is_finite() && steps > MC_STEPS_CAP {
        bail!(
            "--paths {} x (--burn-in {} + --duration {}) / --dt {} = {steps:.2e} time steps is \
             above the cap of {MC_STEPS_CAP:.0e} (about 20 minutes)",
            args.paths,
            args.burn_in,
            args.duration,
            args.dt
        );
    }
    let progress = crate::progress::Progress::new();
    let c = compare_with_progress(
        &params,
        args.model.into(),
        args.current,
        args.speed,
        delay,
        &opts,
        &|done, total| progress.update("Monte Carlo paths", done, total),
    )?;
    progress.finish();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{} car, {} A, {} m/s, {} paths x {} s (burn-in {} s), dt {} s, seed {}",
        c.model.name(),
        c.current,
        c.speed,
        opts.paths,
        opts.duration,
        opts.burn_in,
        opts.dt,
        opts.seed
    );
    let _ = writeln!(
        text,
        "{:<22} {:>12} {:>12} {:>10} {:>9} {:>7} {:>11}",
        "measure", "covariance", "monte carlo", "std err", "rel diff", "z", "dt->2dt"
    );
    for r in &c.rows {
        let _ = writeln!(
            text,
            "{:<22} {:>12.5e} {:>12.5e} {:>10.2e} {:>+9.4} {:>+7.2} {:>11}",
            r.name,
            r.covariance,
            r.monte_carlo,
            r.std_error,
            r.relative_difference,
            r.z_score,
            r.dt_relative_change
                .map(|d| format!("{d:+.1e}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    if let Some(path) = &args.out {
        let doc = json!({
            "schema": "bifurcar.random-road-mc/1",
            "model": c.model.name(),
            "delay": match c.model { ModelKind::Quarter => "exact", ModelKind::Half => c.delay.name() },
            "current": c.current,
            "speed": c.speed,
            "options": c.options,
            "rows": c.rows,
        });
        let json = serde_json::to_string_pretty(&doc)? + "\n";
        crate::output::write_file(path, json.as_bytes())?;
        let _ = writeln!(text, "wrote {}", path.display());
    }
    crate::output::print(text.as_bytes())
}
