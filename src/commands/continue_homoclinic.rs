//! `bifurcar continue CYCLES.json --from N|last|LABEL --homoclinic --param P1 --param2 P2`:
//! the homoclinic orbit to a saddle that a long-period cycle of a cycle branch lies near,
//! continued in two parameters.

use anyhow::{bail, Context, Result};
use continuation::Branch;

use crate::continue_options::Args;
use crate::from_point::LoadedCycle;

/// Continues the homoclinic orbit near the cycle `from` in `--param` and `--param2`,
/// `--min/--max` bounding the first and `--min2/--max2` the second; `--ntst`/`--ncol` set
/// the mesh of the truncated orbit.
pub fn run(from: &LoadedCycle, args: &Args) -> Result<Branch> {
    if args.cycles {
        bail!("--cycles and --homoclinic exclude each other");
    }
    let name2 = args
        .param2
        .as_deref()
        .context("a homoclinic curve needs --param2 NAME: it is a curve in two parameters")?;
    let info = from.problem.info();
    let free = [
        crate::assign::parameter_index(info, &args.param)?,
        crate::assign::parameter_index(info, name2)?,
    ];
    if free[0] == free[1] {
        bail!("--param and --param2 must differ (both are {name2})");
    }
    let bounds2 = (
        args.min2.unwrap_or(f64::NEG_INFINITY),
        args.max2.unwrap_or(f64::INFINITY),
    );
    continuation::continue_homoclinic(
        from.problem.as_ref(),
        &from.params,
        free,
        &from.cycle,
        &args.settings()?,
        &super::continue_cycles::cycle_settings(args),
        bounds2,
    )
    .with_context(|| {
        format!(
            "cannot start the homoclinic curve of '{}' at {} in ({}, {name2})",
            info.name, from.name, args.param
        )
    })
}
