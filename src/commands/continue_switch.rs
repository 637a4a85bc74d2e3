//! `bifurcar continue BRANCH.json --from BP1 --param NAME`: branch switching, the second
//! branch of equilibria through a branch point of a branch file.

use anyhow::{bail, Context, Result};
use continuation::switching::secant_tangent;
use continuation::{switch_branch, Branch};

use crate::continue_options::Args;
use crate::from_point::FromPoint;

/// Traces the other branch through the branch point `from.point` (in the branch file's
/// continuation parameter, which `--param` must name).
pub fn run(from: &FromPoint, args: &Args) -> Result<Branch> {
    let info = from.problem.info();
    let label = &from.point.label;
    if info.parameters[from.free].name != from.source.continuation_parameter {
        bail!(
            "--param {}: branch switching at {label} continues in the branch's own parameter, \
             {}; a branch point is not a point of a curve in another parameter",
            args.param,
            from.source.continuation_parameter
        );
    }
    let y: Vec<f64> = from
        .point
        .x
        .iter()
        .copied()
        .chain([from.point.parameter])
        .collect();
    let known = secant_tangent(&from.source, from.point.index).with_context(|| {
        format!("{label}: the branch has fewer than two points, so its tangent is unknown")
    })?;
    switch_branch(
        from.problem.as_ref(),
        &from.params,
        from.free,
        &y,
        &known,
        &args.settings()?,
    )
    .with_context(|| format!("cannot switch branches at {label}"))
}
