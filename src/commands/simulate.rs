//! `bifurcar simulate`: direct time integration of the half-car equations of motion, with
//! the harmonic amplitudes of the final periods (the quantities the slow flows predict).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use continuation::branch::write_atomically;
use continuation::DynProblem;
use halfcar::{Case, Simulation, SimulationOptions};
use ode::OdeOptions;
use serde_json::{json, Map, Value};

use crate::assign::{parameters, parse_assignment};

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
        bail!("--rtol {rtol} must be a number between 0 and 1");
    }
    if !(atol.is_finite() && atol > 0.0) {
        bail!("--atol {atol} must be a positive number");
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

/// Writes `text` to `out` (atomically) or to stdout for `-`/absent.
pub fn write_output(out: Option<&str>, text: &str) -> Result<()> {
    match out {
        None | Some("-") => {
            println!("{text}");
            Ok(())
        }
        Some(path) => write_atomically(&PathBuf::from(path), text.as_bytes())
            .with_context(|| format!("cannot write '{path}'")),
    }
}

fn to_json(
    args: &Args,
    problem: &dyn DynProblem,
    p: &[f64],
    y0: &[f64; 4],
    opts: &SimulationOptions,
    sim: &Simulation,
) -> Value {
    let series: Vec<Vec<f64>> = (0..4)
        .map(|k| sim.y.iter().map(|y| y[k]).collect())
        .collect();
    let mut ts = Map::new();
    ts.insert("t".into(), json!(sim.t));
    for (name, s) in STATE_NAMES.iter().zip(series) {
        ts.insert((*name).into(), json!(s));
    }
    let start: Map<String, Value> = STATE_NAMES
        .iter()
        .zip(y0)
        .map(|(n, v)| ((*n).to_owned(), json!(v)))
        .collect();
    json!({
        "schema": "bifurcar.simulation/1",
        "problem": args.problem,
        "parameters": parameter_object(problem, p),
        "equations": "eps-ordered (4.3)-(4.4) in tau = omega1 t",
        "variables": STATE_NAMES,
        "forcing_frequency": sim.forcing_frequency,
        "period": sim.period,
        "response_frequencies": sim.response_frequencies,
        "periods": opts.periods,
        "average_periods": opts.average_periods,
        "samples_per_period": opts.samples_per_period,
        "initial_state": start,
        "amplitudes": amplitude_object(&sim.amplitudes),
        "drift": sim.drift,
        "final_time": sim.final_time,
        "final_state": sim.final_state,
        "time_series": ts,
        "integrator": {
            "method": "Dormand-Prince 5(4)",
            "rtol": opts.ode.rtol,
            "atol": opts.ode.atol,
            "accepted_steps": sim.stats.accepted,
            "rejected_steps": sim.stats.rejected,
            "evaluations": sim.stats.evaluations,
        },
    })
}

/// Runs the simulation, writes the JSON and prints the amplitudes to stderr.
pub fn run(args: &Args) -> Result<()> {
    if args.slow_flow {
        return super::simulate_flow::run(args);
    }
    let (case, problem) = halfcar_problem(&args.problem)?;
    let p = parameters(problem.info(), &args.sets)?;
    problem.validate(&p).map_err(anyhow::Error::msg)?;
    let mut y0 = [0.0; 4];
    for (name, value) in &args.starts {
        match STATE_NAMES.iter().position(|n| n == name) {
            Some(i) => y0[i] = *value,
            None => bail!(
                "unknown state component '{name}'; the simulated state is {}",
                STATE_NAMES.join(", ")
            ),
        }
    }
    if args.periods == 0 {
        bail!("--periods must be at least 1");
    }
    let default_window = args.periods.min(10);
    let opts = SimulationOptions {
        periods: args.periods,
        average_periods: args.average.unwrap_or(default_window),
        record_periods: args.record.unwrap_or(default_window),
        samples_per_period: args.samples,
        ode: ode_options(args.rtol, args.atol)?,
    };
    let sim = halfcar::simulate(case, &p, y0, &opts).map_err(anyhow::Error::msg)?;
    let a = &sim.amplitudes;
    eprintln!(
        "{}: W = {:.6}, a1 = {:.6e}, a2 = {:.6e} over the last {} of {} periods{}",
        args.problem,
        sim.forcing_frequency,
        a.a1(),
        a.a2(),
        opts.average_periods,
        opts.periods,
        sim.drift
            .map(|d| format!(", drift {d:.2e}"))
            .unwrap_or_default()
    );
    let value = to_json(args, problem.as_ref(), &p, &y0, &opts, &sim);
    write_output(args.out.as_deref(), &serde_json::to_string_pretty(&value)?)
}
