//! `bifurcar continue`: trace a branch of equilibria in one parameter and write it as
//! branch JSON.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use continuation::{continue_branch, Branch, Direction, Settings};

use super::continue_family::{parse_family, Family};
use crate::assign::{parameters, parse_assignment, start_state};

/// Options of `bifurcar continue`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    bifurcar continue duffing --param sigma --min -1 --max 3\n  \
    bifurcar continue brusselator --param B --set A=2 --start x=2 --start y=1.5 --max 8\n  \
    bifurcar continue cusp --param mu --direction both --out -\n  \
    bifurcar continue duffing --param sigma --min -1 --max 3 --family k=0.2:0.5:4 --out-dir output/k\n\n\
    From a special point of a branch file (the positional argument is then the file):\n  \
    bifurcar continue output/cusp-mu.json --from LP1 --param mu --param2 lambda\n  \
    bifurcar continue output/pitchfork-mu.json --from BP1 --param mu\n  \
    bifurcar continue output/brusselator-B.json --from H1 --cycles --param B")]
pub struct Args {
    /// Built-in problem name (see `bifurcar problems`) or model file (.toml); with
    /// `--from`, a branch file (JSON).
    pub problem: String,
    /// Start from this special point of the branch file (`LP1`, `H2`, `BP1`, ...): a fold
    /// or Hopf curve with `--param2`, the other branch at a `BP`, cycles with `--cycles`.
    #[arg(long, value_name = "LABEL")]
    pub from: Option<String>,
    /// The model file (.toml) of a branch file whose problem is not built in.
    #[arg(long, value_name = "FILE.toml")]
    pub model: Option<String>,
    /// Second continuation parameter (fold and Hopf curves).
    #[arg(long)]
    pub param2: Option<String>,
    /// Lower bound of the second continuation parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub min2: Option<f64>,
    /// Upper bound of the second continuation parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub max2: Option<f64>,
    /// Continue the periodic orbits born at a Hopf point (`--from H1`).
    #[arg(long)]
    pub cycles: bool,
    /// Collocation mesh intervals of a cycle.
    #[arg(long)]
    pub ntst: Option<usize>,
    /// Collocation points per mesh interval.
    #[arg(long)]
    pub ncol: Option<usize>,
    /// Stop a cycle family when the period exceeds this value.
    #[arg(long = "max-period")]
    pub max_period: Option<f64>,
    /// Store the full orbit profile at every k-th cycle (always at special points).
    #[arg(long = "profile-every", value_name = "K")]
    pub profile_every: Option<usize>,
    /// The continuation parameter.
    #[arg(long)]
    pub param: String,
    /// Set a parameter before the run (also the continuation parameter's start value).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub sets: Vec<(String, f64)>,
    /// Override the initial guess of a state variable.
    #[arg(long = "start", value_name = "VAR=VALUE", value_parser = parse_assignment)]
    pub starts: Vec<(String, f64)>,
    /// Lower bound of the continuation parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub min: Option<f64>,
    /// Upper bound of the continuation parameter.
    #[arg(long, allow_negative_numbers = true)]
    pub max: Option<f64>,
    /// Direction at the start: forward (parameter increases), backward, or both.
    #[arg(long, value_enum, default_value = "forward")]
    pub direction: DirectionArg,
    /// Initial arclength step.
    #[arg(long)]
    pub ds: Option<f64>,
    /// Largest arclength step.
    #[arg(long = "ds-max")]
    pub ds_max: Option<f64>,
    /// Smallest arclength step.
    #[arg(long = "ds-min")]
    pub ds_min: Option<f64>,
    /// Maximum number of continuation steps.
    #[arg(long = "max-steps")]
    pub max_steps: Option<usize>,
    /// Output file; `-` writes the JSON to stdout. Default: output/<problem>-<param>.json.
    #[arg(long)]
    pub out: Option<String>,
    /// A family of branches, traced in parallel: one per value of a second parameter,
    /// `NAME=V1,V2,...` or `NAME=FROM:TO:COUNT` (COUNT equally spaced values).
    #[arg(long, value_name = "NAME=VALUES", value_parser = parse_family)]
    pub family: Option<Family>,
    /// Folder of the family's branch files <problem>-<param>-<NAME>=<value>.json
    /// (default output/).
    #[arg(long = "out-dir", value_name = "DIR")]
    pub out_dir: Option<String>,
}

/// `--direction` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum DirectionArg {
    /// The parameter increases at the start.
    Forward,
    /// The parameter decreases at the start.
    Backward,
    /// Both ways, joined into one branch.
    Both,
}

impl Args {
    /// The engine settings these options ask for.
    pub fn settings(&self) -> Settings {
        let defaults = Settings::default();
        Settings {
            ds: self.ds.unwrap_or(defaults.ds),
            ds_max: self.ds_max.unwrap_or(defaults.ds_max),
            ds_min: self.ds_min.unwrap_or(defaults.ds_min),
            max_steps: self.max_steps.unwrap_or(defaults.max_steps),
            param_min: self.min.unwrap_or(defaults.param_min),
            param_max: self.max.unwrap_or(defaults.param_max),
            direction: match self.direction {
                DirectionArg::Forward => Direction::Forward,
                DirectionArg::Backward => Direction::Backward,
                DirectionArg::Both => Direction::Both,
            },
            ..defaults
        }
    }
}

/// Runs the continuation, writes the branch and prints a summary to stderr.
pub fn run(args: &Args) -> Result<()> {
    if args.from.is_some() {
        if args.family.is_some() || args.out_dir.is_some() {
            bail!("--family and --out-dir start from a problem, not from a branch file's --from point");
        }
        return crate::commands::continue_from::run(args);
    }
    for (flag, given) in [
        ("--param2", args.param2.is_some()),
        ("--cycles", args.cycles),
        ("--model", args.model.is_some()),
    ] {
        if given {
            bail!("{flag} needs --from LABEL and a branch file");
        }
    }
    match (&args.family, &args.out, &args.out_dir) {
        (Some(_), Some(_), _) => {
            bail!(
                "--family writes one file per member: name their folder with --out-dir, not --out"
            )
        }
        (None, _, Some(_)) => bail!("--out-dir names the folder of a --family run"),
        _ => {}
    }
    let problem = crate::registry::resolve(&args.problem)?;
    let info = problem.info();
    let free = crate::assign::parameter_index(info, &args.param)?;
    for (flag, value) in [("--min", args.min), ("--max", args.max), ("--ds", args.ds)] {
        if let Some(v) = value {
            if !v.is_finite() {
                bail!("{flag} {v} is not a finite number");
            }
        }
    }
    let params = parameters(info, &args.sets)?;
    let start = start_state(info, &args.starts)?;
    if args.family.is_some() {
        return super::continue_family::run(args, problem.as_ref(), &params, free, &start);
    }
    let branch = continue_branch(problem.as_ref(), &params, free, &start, &args.settings())
        .with_context(|| {
            format!(
                "cannot start the continuation of '{}' in {}",
                info.name, args.param
            )
        })?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{}-{}.json", info.name, args.param));
    write_branch(&branch, &out)
}

/// Writes `branch` to `out` (`-` is stdout) and prints its summary to stderr.
pub fn write_branch(branch: &Branch, out: &str) -> Result<()> {
    if out == "-" {
        branch.check_finite(out)?;
        let mut stdout = std::io::stdout().lock();
        match writeln!(stdout, "{}", branch.to_json()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => return Err(e.into()),
            _ => {}
        }
    } else {
        branch.write(&PathBuf::from(out))?;
    }
    eprint!("{}", summary(branch, out));
    Ok(())
}

/// A short human summary of a branch: size, stop reason, special points.
pub fn summary(branch: &Branch, out: &str) -> String {
    let mut text = format!(
        "{}: {} points in {}, {} special points -> {}\nstopped: {}\n",
        branch.problem,
        branch.points.len(),
        branch.continuation_parameter,
        branch.special_points.len(),
        if out == "-" { "stdout" } else { out },
        branch.termination.reason
    );
    for sp in &branch.special_points {
        let x: Vec<String> = branch
            .variables
            .iter()
            .zip(&sp.x)
            .map(|(v, x)| format!("{v}={x:.6}"))
            .collect();
        let parameters = match &sp.parameters {
            Some(both) => both
                .0
                .iter()
                .map(|(name, value)| format!("{name}={value:<.10}"))
                .collect::<Vec<_>>()
                .join(" "),
            None => format!("{}={:<.10}", branch.continuation_parameter, sp.parameter),
        };
        let mut line = format!("  {:<5} {parameters} {}", sp.label, x.join(" "));
        for (name, value) in &sp.normal_form.0 {
            line.push_str(&format!(" [normal form {name} = {value:.6e}]"));
        }
        if let Some(omega) = sp.frequency {
            line.push_str(&format!(" omega={omega:.6}"));
        }
        line.push_str(&format!(" (residual {:.1e})\n", sp.residual));
        text.push_str(&line);
    }
    text
}
