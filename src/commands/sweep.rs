//! `bifurcar sweep`: a slow frequency sweep up and down with the half-car equations of
//! motion, each step starting from the previous end state, so that the jumps at the limit
//! points of the slow flow show.

use anyhow::{bail, Result};
use halfcar::{SimulationOptions, SweepOptions, SweepStep};
use serde_json::json;

use crate::assign::{parameters, parse_assignment};
use crate::numbers::shown;
use crate::simulation::{
    amplitude_object, halfcar_problem, ode_options, parameter_object, write_json,
};

/// Options of `bifurcar sweep`.
#[derive(clap::Args)]
#[command(
    after_help = "Each step integrates --periods forcing periods from the state the \
    previous step ended in (whole periods, so the forcing phase is continuous) and records the \
    amplitudes over the last --average periods. Use a small eps, where the slow flow holds.\n\n\
    Examples:\n  \
    bifurcar sweep halfcar-1to3-primary --param sigma1 --min -25 --max 5 --steps 31 --set eps=0.002 --periods 400 --out sweep.json\n  \
    bifurcar sweep halfcar-1to1 --param sigma --min -20 --max 10 --set F=1 --set eps=0.002"
)]
pub struct Args {
    /// Half-car problem: halfcar-1to1, halfcar-1to3-primary or halfcar-1to3-superharmonic.
    pub problem: String,
    /// Swept parameter (a detuning: sigma, sigma1 or sigma2).
    #[arg(long)]
    pub param: String,
    /// Lower end of the sweep.
    #[arg(long, allow_hyphen_values = true)]
    pub min: f64,
    /// Upper end of the sweep.
    #[arg(long, allow_hyphen_values = true)]
    pub max: f64,
    /// Parameter values per direction (min to max, then max to min).
    #[arg(long, default_value_t = 41)]
    pub steps: usize,
    /// Forcing periods integrated per step.
    #[arg(long, default_value_t = 200)]
    pub periods: usize,
    /// Final periods of each step the amplitudes are averaged over (default: min(10, periods)).
    #[arg(long)]
    pub average: Option<usize>,
    /// Set a parameter, e.g. --set eps=0.002 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub sets: Vec<(String, f64)>,
    /// Relative tolerance of the Dormand-Prince 5(4) integrator.
    #[arg(long, default_value_t = 1e-9)]
    pub rtol: f64,
    /// Absolute tolerance of the integrator.
    #[arg(long, default_value_t = 1e-12)]
    pub atol: f64,
    /// Output file (JSON, schema bifurcar.sweep/1); `-` or absent writes to stdout.
    #[arg(long)]
    pub out: Option<String>,
}

/// The step of one direction with the largest change of `a1` from its predecessor.
fn largest_jump(steps: &[SweepStep]) -> serde_json::Value {
    let best = steps
        .windows(2)
        .map(|w| (w, (w[1].amplitudes.a1() - w[0].amplitudes.a1()).abs()))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match best {
        Some((w, change)) => json!({
            "from": w[0].value,
            "to": w[1].value,
            "a1_before": w[0].amplitudes.a1(),
            "a1_after": w[1].amplitudes.a1(),
            "change": change,
        }),
        None => serde_json::Value::Null,
    }
}

/// Runs the sweep, writes the JSON and prints the largest jumps to stderr.
pub fn run(args: &Args) -> Result<()> {
    let (case, problem) = halfcar_problem(&args.problem)?;
    let info = problem.info();
    let p = parameters(info, &args.sets)?;
    let Some(index) = info.parameter_index(&args.param) else {
        bail!(
            "problem '{}' has no parameter '{}'; its parameters are: {}",
            info.name,
            args.param,
            info.parameters
                .iter()
                .map(|q| q.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    };
    if !(args.min.is_finite() && args.max.is_finite()) || args.min >= args.max {
        bail!(
            "--min {} and --max {} must be finite numbers with min < max",
            shown(args.min),
            shown(args.max)
        );
    }
    if args.steps < 2 {
        bail!("--steps must be at least 2");
    }
    if args.periods == 0 {
        bail!("--periods must be at least 1");
    }
    for value in [args.min, args.max] {
        let mut q = p.clone();
        q[index] = value;
        problem.validate(&q).map_err(anyhow::Error::msg)?;
    }
    let average = args.average.unwrap_or(args.periods.min(10));
    let options = SweepOptions {
        steps: args.steps,
        simulation: SimulationOptions {
            periods: args.periods,
            average_periods: average,
            record_periods: 0,
            samples_per_period: 64,
            ode: ode_options(args.rtol, args.atol)?,
        },
    };
    let progress = crate::progress::Progress::new();
    let stage = format!("sweep of {}, steps up and down", args.param);
    let steps = halfcar::sweep_with_progress(
        case,
        &p,
        index,
        args.min,
        args.max,
        [0.0; 4],
        &options,
        |done, total, _| progress.update(&stage, done, total),
    )
    .map_err(anyhow::Error::msg)?;
    progress.finish();
    let (up, down): (Vec<SweepStep>, Vec<SweepStep>) = steps.iter().partition(|s| s.up);
    let points: Vec<serde_json::Value> = steps
        .iter()
        .map(|s| {
            let mut v = amplitude_object(&s.amplitudes);
            v["direction"] = json!(if s.up { "up" } else { "down" });
            v["value"] = json!(s.value);
            v["drift"] = json!(s.drift);
            v
        })
        .collect();
    let (jump_up, jump_down) = (largest_jump(&up), largest_jump(&down));
    let describe = |j: &serde_json::Value| match j {
        serde_json::Value::Null => "none".to_owned(),
        j => format!(
            "{} -> {} (a1 {:.4e} -> {:.4e})",
            j["from"],
            j["to"],
            j["a1_before"].as_f64().unwrap_or(f64::NAN),
            j["a1_after"].as_f64().unwrap_or(f64::NAN)
        ),
    };
    eprintln!(
        "{}: sweep of {} over [{}, {}], {} steps each way; largest a1 jump up: {}; down: {}",
        args.problem,
        args.param,
        args.min,
        args.max,
        args.steps,
        describe(&jump_up),
        describe(&jump_down)
    );
    let value = json!({
        "schema": "bifurcar.sweep/1",
        "problem": args.problem,
        "parameters": parameter_object(problem.as_ref(), &p),
        "swept_parameter": args.param,
        "min": args.min,
        "max": args.max,
        "steps": args.steps,
        "periods_per_step": args.periods,
        "average_periods": average,
        "points": points,
        "largest_change": {"up": jump_up, "down": jump_down},
    });
    write_json(args.out.as_deref(), &value)
}
