//! `bifurcar continue PROBLEM --param P --family NAME=VALUES`: one branch per value of a
//! second parameter, traced in parallel, one branch file per value.

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::branch::ModelSource;
use continuation::{DynProblem, Equilibria};

use crate::continue_options::Args;
use crate::output::Destination;

/// Traces the family asked for by `args.family` (the other options as for one branch),
/// writes `<out-dir>/<problem>-<param>-<name>=<value>.json` per member and prints the
/// members' summaries in the order of the values. A member that fails is reported with its
/// value and does not stop the others; the command then fails after writing the rest.
pub fn run(
    args: &Args,
    problem: &dyn DynProblem,
    setup: &Equilibria<'_>,
    model: Option<&ModelSource>,
) -> Result<()> {
    let family = args.family.as_ref().expect("run is called with --family");
    let info = problem.info();
    crate::assign::parameter_index(info, &family.name)
        .with_context(|| format!("--family {}", family.name))?;
    if family.name == args.param {
        bail!(
            "--family {}: the family parameter must differ from the continuation parameter --param {}",
            family.name,
            args.param
        );
    }
    if args.sets.iter().any(|(name, _)| *name == family.name) {
        bail!(
            "--family {0} and --set {0}=... both give {0}; use one of them",
            family.name
        );
    }
    let stage = format!(
        "continuing {} in {}, {} members in {}",
        problem.info().name,
        args.param,
        family.values.len(),
        family.name
    );
    let results =
        crate::progress::counting_points(&stage, || setup.family(&family.name, &family.values))?;
    let dir = Path::new(args.out_dir.as_deref().unwrap_or("output"));
    let mut failed = Vec::new();
    for (value, result) in family.values.iter().zip(results) {
        let member = format!("{}={value}", family.name);
        let written = result
            .with_context(|| {
                format!(
                    "cannot start the continuation of '{}' in {}",
                    info.name, args.param
                )
            })
            .and_then(|mut branch| {
                branch.model = model.cloned();
                let file = dir.join(format!("{}-{}-{member}.json", info.name, args.param));
                crate::summary::write_and_summarise(&branch, &Destination::File(file))
            });
        if let Err(e) = written {
            eprintln!("{member}: error: {e:#}");
            failed.push(member);
        }
    }
    if !failed.is_empty() {
        bail!(
            "{} of {} family members failed: {}",
            failed.len(),
            family.values.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
