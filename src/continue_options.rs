//! The options of `bifurcar continue`, shared by the command and the runs it dispatches to
//! (families, and the runs from a special point of a branch file), with the checks of
//! their values.

use anyhow::{bail, Result};
use continuation::{Arclength, Direction, LinearAlgebra, ParameterValue, Settings, StopAt};

use crate::assign::parse_assignment;
use crate::numbers::shown;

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
    bifurcar continue output/brusselator-B.json --from H1 --cycles --param B\n  \
    bifurcar continue output/bautin-beta1-H1-cycles.json --from LPC1 --param beta1 --param2 beta2 --min2 0.1\n  \
    bifurcar continue output/lorenz-cycles.json --from last --homoclinic --param rho --param2 beta\n\n\
    The periodic response of a forced problem (a model file with [forcing]), from a time \
    integration of the attracting response:\n  \
    bifurcar continue problems/models/duffing-forced.toml --forced --param Omega --min 0.8 --max 1.3 --direction both\n  \
    bifurcar continue problems/models/duffing-forced.toml --forced --method harmonic-balance --harmonics 12 --param Omega --min 0.8 --max 1.3\n\n\
    The half car's equations of motion from a point of its slow-flow branch (unstable ones and isolas too):\n  \
    bifurcar continue halfcar-1to1-sigma.json --from LP1 --forced --param sigma --set eps=0.002")]
pub struct Args {
    /// Built-in problem name (see `bifurcar problems`) or model file (.toml); with
    /// `--from`, a branch file (JSON).
    pub problem: String,
    /// Start from this special point of the branch file (`LP1`, `H2`, `BP1`, ...): a fold
    /// or Hopf curve with `--param2` (from `LPC1` or `PD1` of a cycle branch: the curve of
    /// folds or period doublings of cycles), the other branch at a `BP`, cycles with
    /// `--cycles`; with `--homoclinic`, a point index, `last` or a label of a cycle branch
    /// (a long-period cycle with its stored profile);
    /// with `--forced`, a special point or point index of a slow-flow branch (`duffing`,
    /// the half-car slow flows) starts the response of its equations of motion
    /// (`duffing-eom`, `halfcar-eom-*`).
    #[arg(long, value_name = "LABEL|INDEX")]
    pub from: Option<String>,
    /// The model file (.toml) of a branch file whose problem is not built in.
    #[arg(long, value_name = "FILE.toml")]
    pub model: Option<String>,
    /// Second continuation parameter (fold and Hopf curves, LPC and PD curves of cycles).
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
    /// Continue the homoclinic orbit to a saddle that a long-period cycle of a cycle
    /// branch lies near, in `--param` and `--param2` (`--from N`, a point index, `last`,
    /// or a label).
    #[arg(long)]
    pub homoclinic: bool,
    /// Continue the periodic response of a forced problem x' = f(x, t, p), period fixed
    /// by the forcing, from a time integration of the attracting response (or, with
    /// `--from`, from the leading-order response of a slow-flow point).
    #[arg(long)]
    pub forced: bool,
    /// Discretisation of a --forced response.
    #[arg(long, value_enum, value_name = "METHOD")]
    pub method: Option<MethodArg>,
    /// Harmonics retained by --method harmonic-balance (default 10).
    #[arg(long, value_name = "H")]
    pub harmonics: Option<usize>,
    /// Continue responses of period K forcing periods (--method harmonic-balance;
    /// default 1).
    #[arg(long, value_name = "K")]
    pub subharmonic: Option<usize>,
    /// Forcing periods integrated before the last one starts a --forced run.
    #[arg(long = "transient-periods", value_name = "N")]
    pub transient_periods: Option<usize>,
    /// Collocation mesh intervals of a cycle or forced response.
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
    /// Weight of a cycle's period in the arclength (default 0: left out, so that a
    /// family nearing a homoclinic orbit reaches long periods).
    #[arg(long = "period-weight", value_name = "W")]
    pub period_weight: Option<f64>,
    /// Weight of the continuation parameter in a cycle family's arclength (default 1).
    #[arg(long = "parameter-weight", value_name = "W")]
    pub parameter_weight: Option<f64>,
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
    /// Step control and Newton tolerances.
    #[command(flatten)]
    pub steps: StepArgs,
    /// Record a special point `UZ`, located exactly, where a continuation parameter takes
    /// these values: `NAME=V1,V2,...` or `NAME=FROM:TO:COUNT` (repeatable).
    #[arg(long = "at", value_name = "NAME=VALUES", value_parser = parse_family)]
    pub at: Vec<Family>,
    /// End each direction of the run at a special point: `LP2` the second fold met from
    /// the start, `H` (or `H1`) the first Hopf point, `UZ1` the first output value
    /// (repeatable: whichever comes first). The last point is the located special point.
    #[arg(long = "stop-at", value_name = "KIND[N]", value_parser = parse_stop_at)]
    pub stop_at: Vec<StopAt>,
    /// Output file; `-` writes the JSON to stdout. Default: `output/<problem>-<param>.json`.
    #[arg(long)]
    pub out: Option<String>,
    /// A family of branches, traced in parallel: one per value of a second parameter,
    /// `NAME=V1,V2,...` or `NAME=FROM:TO:COUNT` (COUNT equally spaced values; at most
    /// 1000 members).
    #[arg(long, value_name = "NAME=VALUES", value_parser = parse_family)]
    pub family: Option<Family>,
    /// Folder of the family's branch files `<problem>-<param>-<NAME>=<value>.json`
    /// (default output/).
    #[arg(long = "out-dir", value_name = "DIR")]
    pub out_dir: Option<String>,
    /// Linear algebra of a branch of equilibria: auto (sparse for problems that declare a
    /// Jacobian pattern with at least 500 unknowns and at most 5% non-zeros), dense, or
    /// sparse (stability, Hopf and branch points from a few eigenvalues, folds).
    #[arg(long = "linear-algebra", value_enum, default_value = "auto")]
    pub linear_algebra: LinearAlgebraArg,
    /// Eigenvalues nearest the imaginary axis computed at each point on the sparse path
    /// (at least 1; widened where they cannot decide stability).
    #[arg(long, value_name = "K", default_value_t = continuation::settings::SPARSE_EIGENVALUES)]
    pub eigenvalues: usize,
    /// The state's norm in the arclength of a branch of equilibria on the sparse path:
    /// euclidean, or rms (divided by the square root of the number of unknowns, so that
    /// steps do not shrink as a grid is refined).
    #[arg(long, value_enum, default_value = "euclidean")]
    pub arclength: ArclengthArg,
}

/// `--arclength` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ArclengthArg {
    /// `ds^2 = |dx|^2 + dlambda^2`.
    Euclidean,
    /// `ds^2 = |dx|^2 / n + dlambda^2` (the discrete L2 norm of a field on a grid).
    Rms,
}

/// `--method` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Orthogonal collocation on a mesh (--ntst, --ncol).
    Collocation,
    /// Truncated Fourier series (--harmonics, --subharmonic), nonlinear terms by
    /// alternating frequency-time evaluation.
    HarmonicBalance,
}

/// `--linear-algebra` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LinearAlgebraArg {
    /// Sparse for large problems with a sparse declared Jacobian pattern, else dense.
    Auto,
    /// Dense LU and eigenvalues at every point.
    Dense,
    /// Sparse LU of the bordered Jacobian, stability from a few eigenvalues (--eigenvalues).
    Sparse,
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

/// The step control and Newton tolerances that `continue` and `explore` share.
#[derive(clap::Args)]
pub struct StepArgs {
    /// Initial arclength step (positive; the direction is --direction).
    #[arg(long)]
    pub ds: Option<f64>,
    /// Largest arclength step (positive).
    #[arg(long = "ds-max")]
    pub ds_max: Option<f64>,
    /// Smallest arclength step (positive).
    #[arg(long = "ds-min")]
    pub ds_min: Option<f64>,
    /// Maximum number of continuation steps (at most 1,000,000).
    #[arg(long = "max-steps")]
    pub max_steps: Option<usize>,
    /// Newton step tolerance: a correction below TOL * (1 + |y|) in the max-norm has
    /// converged (positive, default 1e-10).
    #[arg(long, value_name = "TOL")]
    pub tolerance: Option<f64>,
    /// Newton residual tolerance: the residual max-norm |f| must also be below this
    /// (positive, default 1e-9).
    #[arg(long = "residual-tolerance", value_name = "TOL")]
    pub residual_tolerance: Option<f64>,
}

impl StepArgs {
    /// `settings` with the given options in place, after checking each value: step
    /// lengths and tolerances positive and finite, `--max-steps` within [`MAX_STEPS_CAP`].
    pub fn apply(&self, settings: Settings) -> Result<Settings> {
        check_step("--ds", self.ds)?;
        check_step("--ds-max", self.ds_max)?;
        check_step("--ds-min", self.ds_min)?;
        check_max_steps(self.max_steps)?;
        check_tolerance("--tolerance", self.tolerance)?;
        check_tolerance("--residual-tolerance", self.residual_tolerance)?;
        Ok(Settings {
            ds: self.ds.unwrap_or(settings.ds),
            ds_max: self.ds_max.unwrap_or(settings.ds_max),
            ds_min: self.ds_min.unwrap_or(settings.ds_min),
            max_steps: self.max_steps.unwrap_or(settings.max_steps),
            tolerance: self.tolerance.unwrap_or(settings.tolerance),
            residual_tolerance: self
                .residual_tolerance
                .unwrap_or(settings.residual_tolerance),
            ..settings
        })
    }
}

/// Checks a Newton tolerance option: a positive finite number.
fn check_tolerance(flag: &str, value: Option<f64>) -> Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            bail!("{flag} {} must be a positive number", shown(v))
        }
        _ => Ok(()),
    }
}

/// Most continuation steps a run may take (`--max-steps`): about 0.2 KB of branch JSON per
/// equilibrium point, far more per cycle, so the cap keeps a runaway run (an endless snake
/// of folds) from writing gigabytes.
pub const MAX_STEPS_CAP: usize = 1_000_000;

/// Most members of a `--family` (one branch file each).
pub const FAMILY_MEMBERS_CAP: usize = 1000;

/// Checks a step-size option: a positive finite number. The sign of the first step is
/// not a direction: that is `--direction`.
fn check_step(flag: &str, value: Option<f64>) -> Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => bail!(
            "{flag} {} must be a positive number (a step length; the direction of the run is \
             --direction forward, backward or both)",
            shown(v)
        ),
        _ => Ok(()),
    }
}

/// Checks `--max-steps` against [`MAX_STEPS_CAP`].
fn check_max_steps(value: Option<usize>) -> Result<()> {
    match value {
        Some(n) if n > MAX_STEPS_CAP => bail!(
            "--max-steps {n} is above the cap of {MAX_STEPS_CAP} steps per run (a branch of \
             that length is hundreds of megabytes); split the run into parameter ranges"
        ),
        _ => Ok(()),
    }
}

impl Args {
    /// The engine settings these options ask for, after checking their values: finite
    /// bounds, and the step options as [`StepArgs::apply`] checks them.
    pub fn settings(&self) -> Result<Settings> {
        for (flag, value) in [
            ("--min", self.min),
            ("--max", self.max),
            ("--min2", self.min2),
            ("--max2", self.max2),
        ] {
            if let Some(v) = value {
                if !v.is_finite() {
                    bail!("{flag} {v} is not a finite number");
                }
            }
        }
        let defaults = Settings::default();
        let settings = Settings {
            param_min: self.min.unwrap_or(defaults.param_min),
            param_max: self.max.unwrap_or(defaults.param_max),
            direction: match self.direction {
                DirectionArg::Forward => Direction::Forward,
                DirectionArg::Backward => Direction::Backward,
                DirectionArg::Both => Direction::Both,
            },
            at: self
                .at
                .iter()
                .flat_map(|at| {
                    at.values.iter().map(|&value| ParameterValue {
                        parameter: at.name.clone(),
                        value,
                    })
                })
                .collect(),
            stop_at: self.stop_at.clone(),
            linear_algebra: match self.linear_algebra {
                LinearAlgebraArg::Auto => LinearAlgebra::Auto,
                LinearAlgebraArg::Dense => LinearAlgebra::Dense,
                LinearAlgebraArg::Sparse => LinearAlgebra::Sparse,
            },
            eigenvalues: self.eigenvalues,
            arclength: match self.arclength {
                ArclengthArg::Euclidean => Arclength::Euclidean,
                ArclengthArg::Rms => Arclength::Rms,
            },
            ..defaults
        };
        self.steps.apply(settings)
    }
}

/// Reads a `--stop-at` value: a kind's code with an optional count, `LP2`, `H`.
fn parse_stop_at(text: &str) -> Result<StopAt, String> {
    text.parse()
}

/// The values of `--family NAME=...`.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// The parameter that differs between the members.
    pub name: String,
    /// Its values, in the order the branches are reported.
    pub values: Vec<f64>,
}

/// Parses `NAME=V1,V2,...` or `NAME=FROM:TO:COUNT` (`COUNT >= 2` equally spaced values
/// from `FROM` to `TO`, each rounded to 15 significant digits so that `0.1:0.5:5` gives
/// exactly the decimals 0.1, 0.2, 0.3, 0.4, 0.5). Used as a clap value parser.
pub fn parse_family(text: &str) -> Result<Family, String> {
    let (name, list) = text.split_once('=').ok_or_else(|| {
        format!("'{text}' is not of the form NAME=V1,V2,... or NAME=FROM:TO:COUNT")
    })?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("'{text}' has no parameter name before '='"));
    }
    let number = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("'{}' in '{text}' is not a number", s.trim()))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{name} = {v} in '{text}' is not a finite number"))
        }
    };
    let values = if list.contains(':') {
        let parts: Vec<&str> = list.split(':').collect();
        let [from, to, count] = parts[..] else {
            return Err(format!(
                "range '{list}' in '{text}' is not of the form FROM:TO:COUNT"
            ));
        };
        let (from, to) = (number(from)?, number(to)?);
        let count: usize = count
            .trim()
            .parse()
            .ok()
            .filter(|&c| c >= 2)
            .ok_or_else(|| {
                format!(
                    "count '{}' in '{text}' must be an integer of at least 2",
                    count.trim()
                )
            })?;
        if count > FAMILY_MEMBERS_CAP {
            return Err(format!(
                "count {count} in '{text}' is above the cap of {FAMILY_MEMBERS_CAP} family members"
            ));
        }
        (0..count)
            .map(|i| {
                let v = from + (to - from) * i as f64 / (count - 1) as f64;
                format!("{v:.14e}")
                    .parse()
                    .expect("a formatted number parses")
            })
            .collect()
    } else {
        list.split(',')
            .map(number)
            .collect::<Result<Vec<f64>, String>>()?
    };
    if values.len() > FAMILY_MEMBERS_CAP {
        return Err(format!(
            "{} values in '{text}' are above the cap of {FAMILY_MEMBERS_CAP} family members",
            values.len()
        ));
    }
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return Err(format!(
                "{name} = {} is listed twice in '{text}'",
                shown(*v)
            ));
        }
    }
    Ok(Family {
        name: name.to_owned(),
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_ranges_parse_and_bad_ones_are_explained() {
        let f = parse_family("k=0.1, 0.2,0.4").unwrap();
        assert_eq!((f.name.as_str(), f.values), ("k", vec![0.1, 0.2, 0.4]));
        let f = parse_family("k=0.1:0.5:5").unwrap();
        assert_eq!(f.values, vec![0.1, 0.2, 0.3, 0.4, 0.5]);
        let f = parse_family("mu=1:-1:3").unwrap();
        assert_eq!(f.values, vec![1.0, 0.0, -1.0]);
        for (text, message) in [
            ("k", "NAME=V1"),
            ("=1,2", "no parameter name"),
            ("k=0.1,x", "'x' in 'k=0.1,x' is not a number"),
            ("k=0.1,inf", "not a finite number"),
            ("k=0:1", "FROM:TO:COUNT"),
            ("k=0:1:1", "at least 2"),
            ("k=0:1:2.5", "at least 2"),
            ("k=0.1,0.2,0.1", "listed twice"),
            ("k=0:1:100000000", "cap of 1000 family members"),
        ] {
            let err = parse_family(text).unwrap_err();
            assert!(err.contains(message), "{text}: {err}");
        }
    }
}
