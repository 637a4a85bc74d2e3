//! What `simulate`, `simulate --slow-flow` and `sweep` share: the options of `simulate`,
//! the half-car problem lookup, the integrator tolerances and the JSON objects of
//! parameters and amplitudes, and the one way their JSON is written.

use anyhow::{bail, Result};
use continuation::DynProblem;
use halfcar::Case;
use ode::OdeOptions;
use serde_json::{json, Map, Value};

use crate::assign::parse_assignment;
use crate::numbers::shown;
use crate::output::Destination;

/// Names of the simulated state components, in state order.
pub const STATE_NAMES: [&str; 4] = ["z1", "dz1", "z2", "dz2"];

/// Options of `bifurcar simulate`.
#[derive(clap::Args)]
#[command(
    after_help = "The equations are (4.3)-(4.4) with the B's, the detunings and (primary \
    cases) the forcing multiplied by eps, as the multiple-scales ordering demands; small eps \
    (e.g. 0.001) is where the slow flow is valid.\n\nExamples:\n  \
    bifurcar simulate halfcar-1to1 --set eps=0.001 --set sigma=-70 --periods 800 --out sim.json\n  \
    bifurcar simulate halfcar-1to3-primary --set eps=0.002 --set sigma1=-12 --start z1=0.24 --periods 600\n\n\
    With --slow-flow, any problem's own equations x' = f(x, p) are integrated instead (for \
    the half cars: the slow flow), and the period of the final oscillation is measured:\n  \
    bifurcar simulate brusselator --slow-flow --set B=3.2 --start x=1 --start y=3 --time 200"
)]
pub struct Args {
    /// Half-car problem: halfcar-1to1, halfcar-1to3-primary or halfcar-1to3-superharmonic;
    /// with --slow-flow any built-in problem or model file.
    pub problem: String,
    /// Integrate the problem's own equations x' = f(x, p) (the slow flow of a half car).
    #[arg(long = "slow-flow")]
    pub slow_flow: bool,
    /// Length of a --slow-flow run (time units of the problem).
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub time: f64,
    /// Final part of a --slow-flow run that is recorded (default: a quarter of --time).
    #[arg(long = "record-time")]
    pub record_time: Option<f64>,
    /// Set a parameter, e.g. --set sigma=-60 --set eps=0.001 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub sets: Vec<(String, f64)>,
    /// Initial state component (z1, dz1, z2, dz2; default 0), e.g. --start z1=0.1.
    #[arg(long = "start", value_name = "VAR=VALUE", value_parser = parse_assignment)]
    pub starts: Vec<(String, f64)>,
    /// Length of the run in forcing periods.
    #[arg(long, default_value_t = 200)]
    pub periods: usize,
    /// Number of final periods the amplitudes are averaged over (default: min(10, periods)).
    #[arg(long)]
    pub average: Option<usize>,
    /// Number of final periods written as time series (default: min(10, periods)).
    #[arg(long)]
    pub record: Option<usize>,
    /// Samples per forcing period in the averaging and recording windows (with
    /// --slow-flow: samples in the recording window).
    #[arg(long, default_value_t = 64)]
    pub samples: usize,
    /// Relative tolerance of the Dormand-Prince 5(4) integrator.
    #[arg(long, default_value_t = 1e-9)]
    pub rtol: f64,
    /// Absolute tolerance of the integrator.
    #[arg(long, default_value_t = 1e-12)]
    pub atol: f64,
    /// Output file (JSON, schema bifurcar.simulation/1); `-` or absent writes to stdout.
    #[arg(long)]
    pub out: Option<String>,
}

/// The half-car case called `name`, with its registered problem.
pub fn halfcar_problem(name: &str) -> Result<(Case, Box<dyn DynProblem>)> {
    let problem = crate::registry::find(name)?;
    match Case::from_name(name) {
        Some(case) => Ok((case, problem)),
        None => bail!(
            "problem '{name}' has no equations of motion to simulate; simulation supports: {}",
            Case::ALL.map(Case::name).join(", ")
        ),
    }
}

/// Checks integrator tolerances given on the command line.
pub fn ode_options(rtol: f64, atol: f64) -> Result<OdeOptions> {
    if !(rtol.is_finite() && rtol > 0.0 && rtol < 1.0) {
        bail!("--rtol {} must be a number between 0 and 1", shown(rtol));
    }
    if !(atol.is_finite() && atol > 0.0) {
        bail!("--atol {} must be a positive number", shown(atol));
    }
    Ok(OdeOptions {
        rtol,
        atol,
        ..OdeOptions::default()
    })
}

/// The parameter vector as a JSON object `{name: value}`.
pub fn parameter_object(problem: &dyn DynProblem, p: &[f64]) -> Value {
    let mut map = Map::new();
    for (param, value) in problem.info().parameters.iter().zip(p) {
        map.insert(param.name.clone(), json!(value));
    }
    Value::Object(map)
}

/// `{p1, q1, p2, q2, a1, a2}` of extracted amplitudes.
pub fn amplitude_object(a: &halfcar::Amplitudes) -> Value {
    json!({"p1": a.p1, "q1": a.q1, "p2": a.p2, "q2": a.q2, "a1": a.a1(), "a2": a.a2()})
}

/// Writes the JSON `value` to `out` (a file, atomically) or to stdout for `-` or absent.
pub fn write_json(out: Option<&str>, value: &Value) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    let destination = Destination::parse(out.unwrap_or(crate::output::STDOUT), "--out")?;
    crate::output::write(&destination, text.as_bytes())
}
