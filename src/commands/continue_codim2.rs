//! `bifurcar continue BRANCH.json --from LP1|H1 --param P1 --param2 P2`: the fold or Hopf
//! curve through a special point of a branch file, in two parameters.

use anyhow::{bail, Context, Result};
use continuation::{continue_fold_curve, continue_hopf_curve, Branch, SpecialKind};

use crate::continue_options::Args;
use crate::from_point::FromPoint;

/// Continues the fold curve (from an LP) or the Hopf curve (from an H) in `--param` and
/// `--param2`, with `--min/--max` bounding the first and `--min2/--max2` the second.
pub fn run(from: &FromPoint, args: &Args) -> Result<Branch> {
    let name2 = args
        .param2
        .as_deref()
        .context("a fold or Hopf curve needs --param2 NAME")?;
    let free2 = from.parameter_index(name2)?;
    let settings = args.settings()?;
    let bounds2 = (
        args.min2.unwrap_or(f64::NEG_INFINITY),
        args.max2.unwrap_or(f64::INFINITY),
    );
    let point = &from.point;
    let problem = from.problem.as_ref();
    let what = format!(
        "cannot start the {} curve of '{}' at {} in ({}, {name2})",
        if point.kind == SpecialKind::H {
            "Hopf"
        } else {
            "fold"
        },
        problem.info().name,
        point.label,
        args.param
    );
    let branch = match point.kind {
        SpecialKind::LP => continue_fold_curve(
            problem,
            &from.params,
            from.free,
            free2,
            &point.x,
            &settings,
            bounds2,
        ),
        SpecialKind::H => {
            let omega = point.frequency.with_context(|| {
                format!(
                    "Hopf point {} has no frequency in the branch file",
                    point.label
                )
            })?;
            continue_hopf_curve(
                problem,
                &from.params,
                from.free,
                free2,
                &point.x,
                omega,
                &settings,
                bounds2,
            )
        }
        kind => bail!(
            "{} is a {kind}: two-parameter curves start at a fold (LP) or a Hopf point (H)",
            point.label
        ),
    };
    branch.with_context(|| what)
}
