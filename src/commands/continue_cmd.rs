//! `bifurcar continue`: trace a branch of equilibria in one parameter and write it as
//! branch JSON.

use anyhow::{bail, Context, Result};
use continuation::continue_branch;

use crate::assign::{parameters, start_state};
use crate::continue_options::Args;
use crate::output::Destination;

/// Runs the continuation, writes the branch and prints a summary to stderr.
pub fn run(args: &Args) -> Result<()> {
    if args.from.is_some() {
        if args.family.is_some() || args.out_dir.is_some() {
            bail!("--family and --out-dir start from a problem, not from a branch file's --from point");
        }
        return super::continue_from::run(args);
    }
    for (flag, given) in [
        ("--param2", args.param2.is_some()),
        ("--cycles", args.cycles),
        ("--model", args.model.is_some()),
    ] {
        if given {
            bail!("{flag} needs --from LABEL and a branch file");
        }
    }
    match (&args.family, &args.out, &args.out_dir) {
        (Some(_), Some(_), _) => {
            bail!(
                "--family writes one file per member: name their folder with --out-dir, not --out"
            )
        }
        (None, _, Some(_)) => bail!("--out-dir names the folder of a --family run"),
        _ => {}
    }
    let problem = crate::registry::resolve(&args.problem)?;
    let info = problem.info();
    let free = crate::assign::parameter_index(info, &args.param)?;
    let settings = args.settings()?;
    let params = parameters(info, &args.sets)?;
    let start = start_state(info, &args.starts)?;
    if args.family.is_some() {
        return super::continue_family::run(
            args,
            problem.as_ref(),
            &params,
            free,
            &start,
            &settings,
        );
    }
    let branch =
        continue_branch(problem.as_ref(), &params, free, &start, &settings).with_context(|| {
            format!(
                "cannot start the continuation of '{}' in {}",
                info.name, args.param
            )
        })?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{}-{}.json", info.name, args.param));
    crate::summary::write_and_summarise(&branch, &Destination::parse(&out, "--out")?)
}
