//! `bifurcar explore`: find every branch of equilibria in a parameter range (isolas
//! included) with [`continuation::explore`], and write one branch file per curve plus an
//! index file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use continuation::explore::{CurveKind, Exploration, ExploreOptions, ExploreStats};
use continuation::{DynProblem, Explore, NamedValues, ProblemInfo, Settings};
use serde::Serialize;

use crate::assign::{parameters, parse_assignment};
use crate::continue_options::StepArgs;
use crate::numbers::shown;
use crate::output::Destination;

/// Most deflated Newton starts of one exploration (`--samples` times `--guesses`).
pub const ATTEMPTS_CAP: usize = 1_000_000;

/// Schema of the index file.
pub const INDEX_SCHEMA: &str = "bifurcar.explore/1";

/// Options of `bifurcar explore`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    bifurcar explore problems/models/isola.toml --param mu --min -1 --max 1 --box x=-1:4 --box y=-1:10\n  \
    bifurcar explore duffing --param sigma --min -1 --max 3 --out-dir /tmp/duffing\n  \
    bifurcar explore halfcar-1to1 --param sigma --min -70 --max -50 --samples 80 --ds-max 0.01\n\n\
    Writes <out-dir>/<problem>-<param>-<k>.json (k = 1, 2, ...) and <out-dir>/<problem>-<param>-index.json.")]
pub struct Args {
    /// Built-in problem name (see `bifurcar problems`) or model file (.toml).
    pub problem: String,
    /// The continuation parameter.
    #[arg(long)]
    pub param: String,
    /// Lower end of the explored range.
    #[arg(long, allow_negative_numbers = true)]
    pub min: f64,
    /// Upper end of the explored range.
    #[arg(long, allow_negative_numbers = true)]
    pub max: f64,
    /// Set a parameter (the others than --param keep this value throughout).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub sets: Vec<(String, f64)>,
    /// Centre of the default guess box for a state variable (default: the problem's start).
    #[arg(long = "start", value_name = "VAR=VALUE", value_parser = parse_assignment)]
    pub starts: Vec<(String, f64)>,
    /// Guess box of a state variable, replacing the default centre +- scale.
    #[arg(long = "box", value_name = "VAR=LOW:HIGH", value_parser = parse_box)]
    pub boxes: Vec<(String, f64, f64)>,
    /// Half-width of the default guess box: start +- scale * max(1, |start|).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Number of parameter values (midpoints of equal cells of the range).
    #[arg(long, default_value_t = 20)]
    pub samples: usize,
    /// Starting guesses of deflated Newton per parameter value (--samples x --guesses at
    /// most 1,000,000).
    #[arg(long, default_value_t = 40)]
    pub guesses: usize,
    /// Seed of the pseudo-random guesses (the same seed gives the same curves).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A root within this many segment lengths of a traced curve lies on it.
    #[arg(long = "merge-tolerance", default_value_t = 0.1)]
    pub merge_tolerance: f64,
    /// Only deflated Newton at the sample values (no Newton with the parameter free, which
    /// finds curves narrower than the sample spacing).
    #[arg(long = "no-free-newton")]
    pub no_free_newton: bool,
    /// Continuations run together in one parallel round; the curves do not depend on it.
    #[arg(long, default_value_t = 2)]
    pub batch: usize,
    /// Worker threads (default: one per core); the result does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Step control and Newton tolerances of each continuation.
    #[command(flatten)]
    pub steps: StepArgs,
    /// Folder of the branch files and the index.
    #[arg(long = "out-dir", default_value = "output")]
    pub out_dir: PathBuf,
}

/// Parses `VAR=LOW:HIGH`; used as a clap value parser.
fn parse_box(text: &str) -> Result<(String, f64, f64), String> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not of the form VAR=LOW:HIGH"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| format!("'{text}' is not of the form VAR=LOW:HIGH"))?;
    let number = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("'{}' in '{text}' is not a number", s.trim()))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("'{}' in '{text}' is not finite", s.trim()))
        }
    };
    let (lo, hi) = (number(lo)?, number(hi)?);
    if lo >= hi {
        return Err(format!(
            "the box '{text}' is empty (LOW must be below HIGH)"
        ));
    }
    Ok((name.trim().to_owned(), lo, hi))
}

impl Args {
    /// The exploration these arguments ask for, after checking the values the flags name.
    fn setup<'a>(&self, problem: &'a dyn DynProblem) -> Result<Explore<'a>> {
        for (flag, v) in [("--min", self.min), ("--max", self.max)] {
            if !v.is_finite() {
                bail!("{flag} {v} is not a finite number");
            }
        }
        if self.min >= self.max {
            bail!(
                "--min {} must be below --max {} (the explored range is empty)",
                shown(self.min),
                shown(self.max)
            );
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            bail!("--scale {} must be a positive number", shown(self.scale));
        }
        let attempts = self.samples.saturating_mul(self.guesses);
        if attempts > ATTEMPTS_CAP {
            bail!(
                "--samples {} x --guesses {} = {attempts} Newton starts is above the cap of \
                 {ATTEMPTS_CAP}; explore a narrower range or with fewer guesses",
                self.samples,
                self.guesses
            );
        }
        if self.threads == Some(0) {
            bail!("--threads must be at least 1");
        }
        if self.batch == 0 {
            bail!("--batch must be at least 1");
        }
        // The explored range and the direction (both ways) are the builder's own.
        let settings = self.steps.apply(Settings::default())?;
        let mut setup = Explore::new(problem, &self.param, self.min, self.max)
            .scale(self.scale)
            .samples(self.samples)
            .guesses(self.guesses)
            .seed(self.seed)
            .merge_tolerance(self.merge_tolerance)
            .free_parameter(!self.no_free_newton)
            .batch(self.batch)
            .settings(settings);
        for (name, value) in &self.sets {
            setup = setup.set(name, *value);
        }
        for (name, value) in &self.starts {
            setup = setup.start(name, *value);
        }
        for (name, low, high) in &self.boxes {
            setup = setup.guess_box(name, *low, *high);
        }
        if let Some(threads) = self.threads {
            setup = setup.threads(threads);
        }
        Ok(setup)
    }
}

/// Runs the exploration, writes the branch files and the index, and prints a summary.
pub fn run(args: &Args) -> Result<()> {
    let (problem, model) = crate::registry::resolve_with_model(&args.problem, &[])?;
    let info = problem.info();
    crate::assign::parameter_index(info, &args.param)?;
    let params = parameters(info, &args.sets)?;
    let setup = args.setup(problem.as_ref())?;
    let options = setup.options()?;
    let started = Instant::now();
    // The engine reports no fractions: a spinner with the elapsed time.
    let progress = crate::progress::Progress::new();
    progress.working(&format!("exploring {} in {}", info.name, args.param));
    let mut result = setup
        .run()
        .with_context(|| format!("cannot explore '{}' in {}", info.name, args.param))?;
    progress.finish();
    let seconds = started.elapsed().as_secs_f64();
    for curve in &mut result.curves {
        curve.branch.model = model.clone();
    }
    let stem = format!("{}-{}", info.name, args.param);
    let files = write_curves(&args.out_dir, &stem, &result)?;
    let index_path = args.out_dir.join(format!("{stem}-index.json"));
    let index = index_json(
        info,
        &args.param,
        &params,
        &options,
        &result,
        &files,
        seconds,
    );
    let previous = previous_files(&index_path);
    let text = serde_json::to_string_pretty(&index)? + "\n";
    crate::output::write_file(&index_path, text.as_bytes())?;
    for stale in previous.iter().filter(|f| !files.contains(f)) {
        // A curve file of an earlier run that this run did not rewrite.
        let _ = std::fs::remove_file(args.out_dir.join(stale));
    }
    eprint!("{}", summary(&result, &files, &index_path, seconds));
    Ok(())
}

/// Writes one branch file per curve; returns the file names (relative to `dir`).
fn write_curves(dir: &Path, stem: &str, result: &Exploration) -> Result<Vec<String>> {
    let mut files = Vec::new();
    for (k, curve) in result.curves.iter().enumerate() {
        let name = format!("{stem}-{}.json", k + 1);
        crate::branch_file::write(&curve.branch, &Destination::File(dir.join(&name)))?;
        files.push(name);
    }
    Ok(files)
}

/// The curve files listed by the index of an earlier run, if there is a readable one.
fn previous_files(index: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(index) else {
        return Vec::new();
    };
    let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    if json["schema"] != INDEX_SCHEMA {
        return Vec::new();
    }
    json["curves"]
        .as_array()
        .map(|curves| {
            curves
                .iter()
                .filter_map(|c| c["file"].as_str())
                // Only plain file names inside the folder.
                .filter(|f| !f.contains('/') && !f.contains('\\') && f.ends_with(".json"))
                .map(str::to_owned)
                .collect()
        })
        .unwrap_or_default()
}

/// The index file: what was explored, with which options, and one entry per curve.
#[derive(Serialize)]
struct Index<'a> {
    schema: &'static str,
    problem: &'a str,
    continuation_parameter: &'a str,
    range: [f64; 2],
    parameters: NamedValues,
    options: IndexOptions,
    stats: &'a ExploreStats,
    seconds: f64,
    curves: Vec<IndexCurve<'a>>,
}

/// The options of the run, as recorded in the index.
#[derive(Serialize)]
struct IndexOptions {
    samples: usize,
    guesses: usize,
    seed: u64,
    #[serde(rename = "box")]
    bounds: Vec<BoxEntry>,
    merge_tolerance: f64,
    free_parameter_newton: bool,
    batch: usize,
    deflation_power: f64,
    deflation_shift: f64,
    settings: serde_json::Value,
}

/// The guess interval of one state variable.
#[derive(Serialize)]
struct BoxEntry {
    variable: String,
    low: f64,
    high: f64,
}

/// One curve of the index.
#[derive(Serialize)]
struct IndexCurve<'a> {
    file: &'a str,
    kind: CurveKind,
    /// Smallest and largest parameter of the points and special points.
    parameter_range: [f64; 2],
    points: usize,
    special_points: Vec<&'a str>,
    termination: &'a str,
    seed_parameter: f64,
    seed_x: &'a [f64],
}

fn index_json<'a>(
    info: &'a ProblemInfo,
    param: &'a str,
    params: &[f64],
    options: &ExploreOptions,
    result: &'a Exploration,
    files: &'a [String],
    seconds: f64,
) -> Index<'a> {
    let curves = result
        .curves
        .iter()
        .zip(files)
        .map(|(c, file)| {
            let b = &c.branch;
            let values = b
                .points
                .iter()
                .map(|p| p.parameter)
                .chain(b.special_points.iter().map(|s| s.parameter));
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
            let n = c.seed.len() - 1;
            IndexCurve {
                file,
                kind: c.kind,
                parameter_range: [lo, hi],
                points: b.points.len(),
                special_points: b.special_points.iter().map(|s| s.label.as_str()).collect(),
                termination: &b.termination.reason,
                seed_parameter: c.seed[n],
                seed_x: &c.seed[..n],
            }
        })
        .collect();
    let names: Vec<String> = info.parameters.iter().map(|p| p.name.clone()).collect();
    Index {
        schema: INDEX_SCHEMA,
        problem: &info.name,
        continuation_parameter: param,
        range: [options.settings.param_min, options.settings.param_max],
        parameters: NamedValues::from_names(&names, params),
        options: IndexOptions {
            samples: options.samples,
            guesses: options.guesses,
            seed: options.seed,
            bounds: info
                .variables
                .iter()
                .zip(&options.bounds)
                .map(|(v, &(low, high))| BoxEntry {
                    variable: v.clone(),
                    low,
                    high,
                })
                .collect(),
            merge_tolerance: options.merge_tolerance,
            free_parameter_newton: options.free_parameter,
            batch: options.batch,
            deflation_power: options.search.power,
            deflation_shift: options.search.shift,
            settings: options.settings.to_json(),
        },
        stats: &result.stats,
        seconds,
        curves,
    }
}

fn summary(result: &Exploration, files: &[String], index: &Path, seconds: f64) -> String {
    let closed = result
        .curves
        .iter()
        .filter(|c| c.kind == CurveKind::Closed)
        .count();
    let s = &result.stats;
    let mut text = format!(
        "{} curve(s), {closed} closed, in {seconds:.2} s -> {}\n\
         {} parameter values, {} deflated Newton attempts, {} roots at the sample values and \
         {} with the parameter free ({} on a traced curve, {} outside the box, {} duplicate \
         traces, {} failed starts)\n",
        result.curves.len(),
        index.display(),
        s.samples,
        s.attempts,
        s.roots,
        s.free_roots,
        s.on_known_curve,
        s.outside_box,
        s.duplicates,
        s.start_failures,
    );
    for (c, file) in result.curves.iter().zip(files) {
        let labels: Vec<&str> = c
            .branch
            .special_points
            .iter()
            .map(|s| s.label.as_str())
            .collect();
        text.push_str(&format!(
            "  {file}: {} points, {}, [{}]; {}\n",
            c.branch.points.len(),
            match c.kind {
                CurveKind::Open => "open",
                CurveKind::Closed => "closed",
            },
            labels.join(" "),
            c.branch.termination.reason
        ));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_box("x=-1:4"), Ok(("x".into(), -1.0, 4.0)));
        assert!(parse_box("x=1").unwrap_err().contains("LOW:HIGH"));
        assert!(parse_box("x=2:1").unwrap_err().contains("empty"));
        assert!(parse_box("x=a:1").unwrap_err().contains("not a number"));
    }
}
