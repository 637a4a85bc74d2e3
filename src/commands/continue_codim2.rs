//! `bifurcar continue BRANCH.json --from LP1|H1 --param P1 --param2 P2`: the fold or Hopf
//! curve through a special point of a branch file, in two parameters.

use anyhow::{bail, Context, Result};
use continuation::{Branch, SpecialKind};

use crate::continue_options::Args;
use crate::from_point::LoadedPoint;

/// Continues the fold curve (from an LP) or the Hopf curve (from an H) in `--param` and
/// `--param2`, with `--min/--max` bounding the first and `--min2/--max2` the second.
pub fn run(from: &LoadedPoint, args: &Args) -> Result<Branch> {
    let name2 = args
        .param2
        .as_deref()
        .context("a fold or Hopf curve needs --param2 NAME")?;
    from.parameter_index(name2)?;
    let point = &from.point;
    let curve = match point.kind {
        SpecialKind::LP => "fold",
        SpecialKind::H => "Hopf",
        kind => bail!(
            "{} is a {kind}: two-parameter curves start at a fold (LP) or a Hopf point (H)",
            point.label
        ),
    };
    let mut run = from.run(&args.param, args.settings()?);
    if let Some(min2) = args.min2 {
        run = run.min2(min2);
    }
    if let Some(max2) = args.max2 {
        run = run.max2(max2);
    }
    run.curve(name2).with_context(|| {
        format!(
            "cannot start the {curve} curve of '{}' at {} in ({}, {name2})",
            from.problem.info().name,
            point.label,
            args.param
        )
    })
}
