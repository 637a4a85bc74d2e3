//! `bifurcar continue PROBLEM --forced --param NAME`: the periodic response of a forced
//! problem, period fixed by the forcing, from a time integration of the attracting
//! response, by orthogonal collocation (default) or harmonic balance (`--method`).

use anyhow::{bail, Context, Result};
use continuation::{
    Branch, CycleSettings, DynProblem, ForcedMethod, ForcedResponse, ForcedSettings,
    HarmonicBalanceSettings,
};

use crate::continue_options::{Args, MethodArg};

/// The method and discretisation options of `args` over the engine defaults; the
/// harmonic-balance options are refused with collocation.
pub fn forced_settings(args: &Args) -> Result<ForcedSettings> {
    let defaults = ForcedSettings::default();
    let mesh = CycleSettings::default();
    let series = HarmonicBalanceSettings::default();
    let method = match args.method {
        Some(MethodArg::HarmonicBalance) => ForcedMethod::HarmonicBalance,
        Some(MethodArg::Collocation) | None => ForcedMethod::Collocation,
    };
    if method == ForcedMethod::Collocation {
        for (flag, given) in [
            ("--harmonics", args.harmonics.is_some()),
            ("--subharmonic", args.subharmonic.is_some()),
        ] {
            if given {
                bail!("{flag} needs --method harmonic-balance");
            }
        }
    }
    Ok(ForcedSettings {
        method,
        collocation: CycleSettings {
            ntst: args.ntst.unwrap_or(mesh.ntst),
            ncol: args.ncol.unwrap_or(mesh.ncol),
            max_period: args.max_period.unwrap_or(mesh.max_period),
            profile_every: args.profile_every.unwrap_or(mesh.profile_every),
            ..mesh
        },
        harmonic_balance: HarmonicBalanceSettings {
            harmonics: args.harmonics.unwrap_or(series.harmonics),
            subharmonic: args.subharmonic.unwrap_or(series.subharmonic),
            ..series
        },
        transient_periods: args.transient_periods.unwrap_or(defaults.transient_periods),
    })
}

/// Continues the forced response of `problem` in `--param`, with the `--set` values and
/// the `--start` state the integration starts from.
pub fn run(args: &Args, problem: &dyn DynProblem) -> Result<Branch> {
    let info = problem.info();
    let mut setup = ForcedResponse::new(problem, &args.param)
        .settings(args.settings()?)
        .forced_settings(forced_settings(args)?);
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
