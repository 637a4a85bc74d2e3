//! `bifurcar simulate --slow-flow`: direct time integration of a problem's own equations
//! `x' = f(x, p)` (for the half cars: the slow flow, not the equations of motion), with the
//! range of every variable and the period of the final oscillation. Starting on a computed
//! limit cycle, the run must stay on it with the cycle's period: an independent check of
//! the collocation.

use anyhow::{bail, Result};
use ode::flow::{integrate_flow, period_estimate, upward_crossings};
use serde_json::{json, Map, Value};

use crate::assign::{parameters, start_state};
use crate::numbers::shown;
use crate::simulation::{ode_options, parameter_object, write_json, Args};

/// Runs `simulate --slow-flow`: writes the JSON and prints ranges and period to stderr.
pub fn run(args: &Args) -> Result<()> {
    let problem = crate::registry::resolve(&args.problem)?;
    let info = problem.info();
    let p = parameters(info, &args.sets)?;
    problem.validate(&p).map_err(anyhow::Error::msg)?;
    let x0 = start_state(info, &args.starts)?;
    let time = args.time;
    if !(time.is_finite() && time > 0.0) {
        bail!("--time {} must be a positive number", shown(time));
    }
    let record = args.record_time.unwrap_or(time / 4.0);
    if !(record.is_finite() && record > 0.0 && record <= time) {
        bail!(
            "--record-time {} must be positive and at most --time {}",
            shown(record),
            shown(time)
        );
    }
    if args.samples < 2 {
        bail!("--samples {} must be at least 2", args.samples);
    }
    let options = ode_options(args.rtol, args.atol)?;
    let rec = integrate_flow(
        |t, x, dx| problem.rhs_at_f64(x, t, &p, dx),
        &x0,
        time,
        record,
        args.samples,
        options,
    )?;
    let crossings = upward_crossings(&rec, 0);
    let period = period_estimate(&crossings);
    let mut ranges = Map::new();
    let mut series = Map::new();
    series.insert("t".into(), json!(rec.t));
    let mut text = format!("{}: t = {time}", info.name);
    for (i, name) in info.variables.iter().enumerate() {
        let values: Vec<f64> = rec.x.iter().map(|x| x[i]).collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        ranges.insert(name.clone(), json!({"min": lo, "max": hi}));
        text.push_str(&format!(", {name} in [{lo:.6}, {hi:.6}]"));
        series.insert(name.clone(), json!(values));
    }
    match period {
        Some((t, spread)) => text.push_str(&format!(
            ", period {t:.8} (from {} crossings of {}, spread {spread:.1e})",
            crossings.len(),
            info.variables[0]
        )),
        None => text.push_str(", no oscillation in the recording window"),
    }
    eprintln!("{text}");
    let start: Map<String, Value> = info
        .variables
        .iter()
        .zip(&x0)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let value = json!({
        "schema": "bifurcar.flow/1",
        "problem": info.name,
        "parameters": parameter_object(problem.as_ref(), &p),
        "equations": "the problem's own right-hand side x' = f(x, p)",
        "variables": info.variables,
        "initial_state": start,
        "time": time,
        "record_time": record,
        "ranges": ranges,
        "period": period.map(|(t, _)| t),
        "period_spread": period.map(|(_, s)| s),
        "crossings": crossings,
        "final_state": rec.x.last(),
        "time_series": series,
        "integrator": {
            "method": "Dormand-Prince 5(4)",
            "rtol": options.rtol,
            "atol": options.atol,
            "accepted_steps": rec.stats.accepted,
            "rejected_steps": rec.stats.rejected,
            "evaluations": rec.stats.evaluations,
        },
    });
    write_json(args.out.as_deref(), &value)
}
