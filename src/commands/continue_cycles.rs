//! `bifurcar continue BRANCH.json --from H1 --cycles --param NAME`: the family of periodic
//! orbits born at a Hopf point, by orthogonal collocation; `--from PD1` on a cycle branch
//! file: the period-doubled family born at a period-doubling point.

use anyhow::{bail, Context, Result};
use continuation::{
    continue_cycles, continue_period_doubled, Branch, CycleSettings, HopfPoint,
    PeriodDoublingPoint, SpecialKind,
};

use crate::continue_options::{Args, DirectionArg};
use crate::from_point::FromPoint;

/// The cycle options of `args` over the engine defaults.
fn cycle_settings(args: &Args) -> CycleSettings {
    let defaults = CycleSettings::default();
    CycleSettings {
        ntst: args.ntst.unwrap_or(defaults.ntst),
        ncol: args.ncol.unwrap_or(defaults.ncol),
        max_period: args.max_period.unwrap_or(defaults.max_period),
        profile_every: args.profile_every.unwrap_or(defaults.profile_every),
        ..defaults
    }
}

/// Continues the cycles from the Hopf point (or the doubled cycles from the
/// period-doubling point) `from.point` in `--param`. With `--from PD1` the new branch has
/// twice the PD cycle's mesh intervals; `--ntst`/`--ncol` do not apply.
pub fn run(from: &FromPoint, args: &Args) -> Result<Branch> {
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
    let settings = args.settings()?;
    let context = || {
        format!(
            "cannot start the cycles of '{}' at {}",
            from.problem.info().name,
            point.label
        )
    };
    if point.kind == SpecialKind::PD {
        let profile = point.profile.clone().with_context(|| {
            format!(
                "{} has no orbit profile: it does not come from a cycle branch",
                point.label
            )
        })?;
        let period = point
            .period
            .with_context(|| format!("{} has no period", point.label))?;
        let pd = PeriodDoublingPoint {
            profile,
            period,
            parameter: from.params[from.free],
        };
        return continue_period_doubled(
            from.problem.as_ref(),
            &from.params,
            from.free,
            &pd,
            &settings,
            &cycle,
        )
        .with_context(context);
    }
    let frequency = point.frequency.with_context(|| {
        format!(
            "{} has no frequency: the branch file does not record the Hopf frequency omega",
            point.label
        )
    })?;
    let hopf = HopfPoint {
        x: point.x.clone(),
        parameter: from.params[from.free],
        frequency,
    };
    continue_cycles(
        from.problem.as_ref(),
        &from.params,
        from.free,
        &hopf,
        &settings,
        &cycle,
    )
    .with_context(context)
}
