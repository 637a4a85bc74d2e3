//! `bifurcar continue PROBLEM --forced --param NAME`: the periodic response of a forced
//! problem by orthogonal collocation, period fixed by the forcing, from a time
//! integration of the attracting response.

use anyhow::{Context, Result};
use continuation::{Branch, CycleSettings, DynProblem, ForcedResponse, ForcedSettings};

use crate::continue_options::Args;

/// The collocation options of `args` over the engine defaults.
pub fn forced_settings(args: &Args) -> ForcedSettings {
    let defaults = ForcedSettings::default();
    let mesh = CycleSettings::default();
    ForcedSettings {
        collocation: CycleSettings {
            ntst: args.ntst.unwrap_or(mesh.ntst),
            ncol: args.ncol.unwrap_or(mesh.ncol),
            max_period: args.max_period.unwrap_or(mesh.max_period),
            profile_every: args.profile_every.unwrap_or(mesh.profile_every),
            ..mesh
        },
        transient_periods: args.transient_periods.unwrap_or(defaults.transient_periods),
    }
}

/// Continues the forced response of `problem` in `--param`, with the `--set` values and
/// the `--start` state the integration starts from.
pub fn run(args: &Args, problem: &dyn DynProblem) -> Result<Branch> {
    let info = problem.info();
    let mut setup = ForcedResponse::new(problem, &args.param)
        .settings(args.settings()?)
        .forced_settings(forced_settings(args));
    for (name, value) in &args.sets {
        setup = setup.set(name, *value);
    }
    for (name, value) in &args.starts {
        setup = setup.start(name, *value);
    }
    let stage = format!(
        "continuing the forced response of {} in {}",
        info.name, args.param
    );
    crate::progress::counting_points(&stage, || setup.run()).with_context(|| {
        format!(
            "cannot start the forced response of '{}' in {}",
            info.name, args.param
        )
    })
}
