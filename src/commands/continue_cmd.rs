//! `bifurcar continue`: trace a branch of equilibria in one parameter and write it as
//! branch JSON.

use anyhow::{bail, Context, Result};
use continuation::{DynProblem, Equilibria};

use crate::continue_options::Args;
use crate::output::Destination;

/// Runs the continuation, writes the branch and prints a summary to stderr.
pub fn run(args: &Args) -> Result<()> {
    if !args.forced {
        for (flag, given) in [
            ("--method", args.method.is_some()),
            ("--harmonics", args.harmonics.is_some()),
            ("--subharmonic", args.subharmonic.is_some()),
            ("--transient-periods", args.transient_periods.is_some()),
        ] {
            if given {
                bail!("{flag} is an option of a forced response: it needs --forced");
            }
        }
    }
    if args.from.is_some() {
        if args.family.is_some() || args.out_dir.is_some() {
            bail!("--family and --out-dir start from a problem, not from a branch file's --from point");
        }
        if args.forced {
            return super::continue_slow_flow::run(args);
        }
        return super::continue_from::run(args);
    }
    for (flag, given) in [
        ("--param2", args.param2.is_some()),
        ("--cycles", args.cycles),
        ("--homoclinic", args.homoclinic),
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
    let (problem, model) = crate::registry::resolve_with_model(&args.problem, &[])?;
    let info = problem.info();
    // Names are resolved before the run, like --param: their errors need no run context.
    crate::assign::parameter_index(info, &args.param)?;
    crate::assign::parameters(info, &args.sets)?;
    crate::assign::start_state(info, &args.starts)?;
    let forced = problem
        .forcing_period_f64(&info.default_parameters())
        .is_some();
    if args.forced {
        if args.family.is_some() || args.out_dir.is_some() {
            bail!("--family is for equilibria; a --forced run traces one response curve");
        }
        let mut branch = super::continue_forced::run(args, problem.as_ref())?;
        branch.model = model;
        return write(args, &branch);
    }
    if forced {
        bail!(
            "'{}' is a forced problem x' = f(x, t, p) (it declares a forcing period): continue \
             its periodic response with --forced",
            info.name
        );
    }
    let setup = setup(args, problem.as_ref())?;
    if args.family.is_some() {
        return super::continue_family::run(args, problem.as_ref(), &setup, model.as_ref());
    }
    let stage = format!("continuing {} in {}", info.name, args.param);
    let mut branch =
        crate::progress::counting_points(&stage, || setup.run()).with_context(|| {
            format!(
                "cannot start the continuation of '{}' in {}",
                info.name, args.param
            )
        })?;
    branch.model = model;
    write(args, &branch)
}

/// Writes `branch` to `--out` (default `output/<problem>-<param>.json`) with a summary.
fn write(args: &Args, branch: &continuation::Branch) -> Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{}-{}.json", branch.problem, args.param));
    crate::summary::write_and_summarise(branch, &Destination::parse(&out, "--out")?)
}

/// The run these options ask for: `--param`, the `--set` and `--start` values and the
/// checked settings, by name.
fn setup<'a>(args: &Args, problem: &'a dyn DynProblem) -> Result<Equilibria<'a>> {
    let mut setup = Equilibria::new(problem, &args.param).settings(args.settings()?);
    for (name, value) in &args.sets {
        setup = setup.set(name, *value);
    }
    for (name, value) in &args.starts {
        setup = setup.start(name, *value);
    }
    Ok(setup)
}
