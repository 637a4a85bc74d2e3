//! `bifurcar continue BRANCH.json --from H1 --cycles --param NAME`: the family of periodic
//! orbits born at a Hopf point, by orthogonal collocation; `--from PD1` on a cycle branch
//! file: the period-doubled family born at a period-doubling point.

use anyhow::{bail, Context, Result};
use continuation::{Branch, CycleSettings};

use crate::continue_options::{Args, DirectionArg};
use crate::from_point::LoadedPoint;

/// The cycle options of `args` over the engine defaults.
pub(crate) fn cycle_settings(args: &Args) -> CycleSettings {
    let defaults = CycleSettings::default();
    CycleSettings {
        ntst: args.ntst.unwrap_or(defaults.ntst),
        ncol: args.ncol.unwrap_or(defaults.ncol),
        max_period: args.max_period.unwrap_or(defaults.max_period),
        profile_every: args.profile_every.unwrap_or(defaults.profile_every),
        period_weight: args.period_weight.unwrap_or(defaults.period_weight),
        parameter_weight: args.parameter_weight.unwrap_or(defaults.parameter_weight),
        ..defaults
    }
}

/// Continues the cycles from the Hopf point (or the doubled cycles from the
/// period-doubling point) `from.point` in `--param`. With `--from PD1` the new branch has
/// twice the PD cycle's mesh intervals; `--ntst`/`--ncol` do not apply.
pub fn run(from: &LoadedPoint, args: &Args) -> Result<Branch> {
    let point = &from.point;
    if !matches!(args.direction, DirectionArg::Forward) {
        bail!("--direction: the cycles born at {} form one family that leaves the Hopf point one way; leave --direction at its default", point.label);
    }
    let source_param = &from.source.continuation_parameter;
    if point.parameters.is_none() && args.param != *source_param {
        bail!(
            "{} was located in {source_param}; the cycles from it are continued in that parameter (--param {source_param}), not {}",
            point.label,
            args.param
        );
    }
    let cycle = cycle_settings(args);
    from.run(&args.param, args.settings()?)
        .cycle_settings(cycle)
        .cycles()
        .with_context(|| {
            format!(
                "cannot start the cycles of '{}' at {}",
                from.problem.info().name,
                point.label
            )
        })
}
