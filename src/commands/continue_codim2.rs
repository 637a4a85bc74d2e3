//! `bifurcar continue BRANCH.json --from LP1|H1|LPC1|PD1|NS1|GH1 --param P1 --param2 P2`:
//! the fold or Hopf curve of equilibria, or the fold, period-doubling or Neimark-Sacker
//! curve of cycles, through a special point of a branch file, in two parameters.

use anyhow::{bail, Context, Result};
use continuation::{Branch, SpecialKind};

use crate::continue_options::Args;
use crate::from_point::LoadedPoint;

/// Continues the fold curve (from an LP) or the Hopf curve (from an H) of equilibria, or
/// the fold (from an LPC) or period-doubling curve (from a PD) of cycles, in `--param`
/// and `--param2`, with `--min/--max` bounding the first and `--min2/--max2` the second.
/// A cycle curve keeps the start cycle's mesh: `--ntst`/`--ncol` do not apply. From a GH
/// of a Hopf curve: the fold curve of cycles that ends there.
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
        SpecialKind::LPC => "fold of cycles",
        SpecialKind::PD => "period-doubling",
        SpecialKind::NS => "Neimark-Sacker",
        SpecialKind::GH => "fold of cycles",
        kind => bail!(
            "{} is a {kind}: two-parameter curves start at a fold (LP), a Hopf point (H), a fold of cycles (LPC), a period doubling (PD), a Neimark-Sacker point (NS) or a generalised Hopf point (GH)",
            point.label
        ),
    };
    let mut run = from.run(&args.param, args.settings()?);
    if matches!(
        point.kind,
        SpecialKind::LPC | SpecialKind::PD | SpecialKind::NS
    ) {
        if args.ntst.is_some() || args.ncol.is_some() {
            bail!(
                "--ntst/--ncol: the {curve} curve keeps the mesh of the cycle at {}",
                point.label
            );
        }
        run = run.cycle_settings(super::continue_cycles::cycle_settings(args));
    }
    if point.kind == SpecialKind::GH {
        // The cycles of a Hopf point next to GH are computed on the --ntst/--ncol mesh.
        run = run.cycle_settings(super::continue_cycles::cycle_settings(args));
    }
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
