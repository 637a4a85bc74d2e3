//! `bifurcar continue CYCLES.json --from N|last|LABEL --homoclinic --param P1 --param2 P2`:
//! the homoclinic orbit to a saddle that a long-period cycle of a cycle branch lies near,
//! continued in two parameters; and `bifurcar continue CURVE.json --from BT1 --homoclinic`
//! on a fold or Hopf curve file: the homoclinic curve that emanates from the
//! Bogdanov-Takens point.

use anyhow::{bail, Context, Result};
use continuation::{Branch, ProblemInfo};

use crate::continue_options::Args;
use crate::from_point::{LoadedCycle, LoadedPoint};

/// The two free parameters (`--param`, `--param2`) and the bounds of the second.
fn parameters(info: &ProblemInfo, args: &Args) -> Result<([usize; 2], (f64, f64))> {
    if args.cycles {
        bail!("--cycles and --homoclinic exclude each other");
    }
    let name2 = args
        .param2
        .as_deref()
        .context("a homoclinic curve needs --param2 NAME: it is a curve in two parameters")?;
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
    Ok((free, bounds2))
}

/// The context of a failed start at `name` in the parameters `free`.
fn cannot_start(info: &ProblemInfo, name: &str, free: [usize; 2]) -> String {
    format!(
        "cannot start the homoclinic curve of '{}' at {name} in ({}, {})",
        info.name, info.parameters[free[0]].name, info.parameters[free[1]].name
    )
}

/// Continues the homoclinic orbit near the cycle `from` in `--param` and `--param2`,
/// `--min/--max` bounding the first and `--min2/--max2` the second; `--ntst`/`--ncol` set
/// the mesh of the truncated orbit.
pub fn run(from: &LoadedCycle, args: &Args) -> Result<Branch> {
    let info = from.problem.info();
    let (free, bounds2) = parameters(info, args)?;
    continuation::continue_homoclinic(
        from.problem.as_ref(),
        &from.params,
        free,
        &from.cycle,
        &args.settings()?,
        &super::continue_cycles::cycle_settings(args),
        bounds2,
    )
    .with_context(|| cannot_start(info, &from.name, free))
}

/// Continues the homoclinic curve from the Bogdanov-Takens point `from` of a fold or Hopf
/// curve file, reached through the cycles of a nearby Hopf point
/// ([`continuation::continue_homoclinic_from_bogdanov_takens`]).
pub fn run_from_bogdanov_takens(from: &LoadedPoint, args: &Args) -> Result<Branch> {
    let info = from.problem.info();
    let (free, bounds2) = parameters(info, args)?;
    continuation::continue_homoclinic_from_bogdanov_takens(
        from.problem.as_ref(),
        &from.params,
        free,
        &from.point.x,
        &args.settings()?,
        &super::continue_cycles::cycle_settings(args),
        bounds2,
    )
    .with_context(|| cannot_start(info, &from.point.label, free))
}
