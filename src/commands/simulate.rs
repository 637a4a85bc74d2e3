//! `bifurcar simulate`: direct time integration of the half-car equations of motion, with
//! the harmonic amplitudes of the final periods (the quantities the slow flows predict).

use anyhow::{bail, Result};
use continuation::DynProblem;
use halfcar::{Simulation, SimulationOptions};
use serde_json::{json, Map, Value};

use crate::assign::parameters;
use crate::simulation::{
    amplitude_object, halfcar_problem, ode_options, parameter_object, write_json, Args, STATE_NAMES,
};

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
    write_json(args.out.as_deref(), &value)
}
