//! `bifurcar continue BRANCH.json --from BP1 --param NAME`: branch switching, the second
//! branch of equilibria through a branch point of a branch file.

use anyhow::{bail, Context, Result};
use continuation::Branch;

use crate::continue_options::Args;
use crate::from_point::LoadedPoint;

/// Traces the other branch through the branch point `from.point` (in the branch file's
/// continuation parameter, which `--param` must name).
pub fn run(from: &LoadedPoint, args: &Args) -> Result<Branch> {
    let label = &from.point.label;
    if args.param != from.source.continuation_parameter {
        bail!(
            "--param {}: branch switching at {label} continues in the branch's own parameter, \
             {}; a branch point is not a point of a curve in another parameter",
            args.param,
            from.source.continuation_parameter
        );
    }
    from.run(&args.param, args.settings()?)
        .switch()
        .with_context(|| format!("cannot switch branches at {label}"))
}
