//! `bifurcar continue BRANCH.json --from LABEL`: start a new run at a special point of a
//! branch file. The kind of point and the options choose the run: a fold or Hopf curve of
//! equilibria or a fold or period-doubling curve of cycles in two parameters
//! (`--param2`), the second branch at a branch point (`BP`), or the family of periodic
//! orbits born at a Hopf point or a period doubling (`--cycles`); from a long-period
//! cycle (`--from N|last|LABEL --homoclinic --param2`), the homoclinic orbit it lies near,
//! and from a Bogdanov-Takens point (`--from BT1 --homoclinic --param2`), the homoclinic
//! curve that emanates from it.

use std::path::Path;

use anyhow::{bail, Result};
use continuation::{Branch, SpecialKind};

use crate::continue_options::Args;
use crate::from_point::{load, load_cycle, LoadedPoint};
use crate::output::Destination;

/// Loads the branch file and the point, runs what the options ask for, writes the result.
pub fn run(args: &Args) -> Result<()> {
    let label = args.from.as_deref().expect("run is called with --from");
    if !args.sets.is_empty() || !args.starts.is_empty() {
        bail!("--set and --start cannot be combined with --from: the special point fixes the parameters and the state");
    }
    let path = Path::new(&args.problem);
    let stage = format!("continuing from {label} in {}", args.param);
    let (branch, suffix, problem) = if args.homoclinic && is_bogdanov_takens(path, label) {
        let from = load(path, label, &args.model, &args.param)?;
        let mut branch = crate::progress::counting_points(&stage, || {
            super::continue_homoclinic::run_from_bogdanov_takens(&from, args)
        })?;
        branch.model = from.model.clone();
        (branch, "homoclinic".to_owned(), from.source.problem)
    } else if args.homoclinic {
        let from = load_cycle(path, label, &args.model, &args.param)?;
        let mut branch = crate::progress::counting_points(&stage, || {
            super::continue_homoclinic::run(&from, args)
        })?;
        branch.model = from.model.clone();
        (branch, "homoclinic".to_owned(), from.source.problem)
    } else {
        let from = load(path, label, &args.model, &args.param)?;
        let (mut branch, suffix) =
            crate::progress::counting_points(&stage, || run_from(&from, label, args))?;
        branch.model = from.model.clone();
        (branch, suffix, from.source.problem)
    };
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or(problem);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{stem}-{label}-{suffix}.json"));
    crate::summary::write_and_summarise(&branch, &Destination::parse(&out, "--out")?)
}

/// Whether `label` names a Bogdanov-Takens point of the branch file `path` (a file that
/// cannot be read is left to the cycle start, which names the problem).
fn is_bogdanov_takens(path: &Path, label: &str) -> bool {
    crate::branch_file::read(path).is_ok_and(|b| {
        b.special_points
            .iter()
            .any(|s| s.label == label && s.kind == SpecialKind::BT)
    })
}

/// The run `--from LABEL` asks for by the point's kind and the options, with the suffix of
/// its default file name.
fn run_from(from: &LoadedPoint, label: &str, args: &Args) -> Result<(Branch, String)> {
    Ok(match (from.point.kind, args.cycles, &args.param2) {
        (SpecialKind::H | SpecialKind::PD, true, None) => (super::continue_cycles::run(from, args)?, "cycles".to_owned()),
        (_, true, Some(_)) => bail!("--cycles and --param2 exclude each other"),
        (kind, true, None) => bail!("--cycles starts at a Hopf point (H) or a period doubling (PD); {label} is a {kind}"),
        (SpecialKind::LP | SpecialKind::H | SpecialKind::LPC | SpecialKind::PD | SpecialKind::NS | SpecialKind::GH, false, Some(p2)) => {
            (super::continue_codim2::run(from, args)?, format!("{}-{p2}", args.param))
        }
        (SpecialKind::BP, false, None) => (super::continue_switch::run(from, args)?, args.param.clone()),
        (kind @ (SpecialKind::LP | SpecialKind::H | SpecialKind::LPC | SpecialKind::PD | SpecialKind::NS), false, None) => bail!(
            "{label} is a {kind}: give --param2 NAME to continue it in two parameters{}",
            match kind {
                SpecialKind::H => ", or --cycles for the periodic orbits",
                SpecialKind::PD => ", or --cycles for the period-doubled orbits",
                _ => "",
            }
        ),
        (kind, false, _) => bail!(
            "cannot start from {label}, a {kind}: curves in two parameters start at an LP, H, LPC, PD, NS or GH with --param2, branch switching needs a BP, cycles need an H or a PD with --cycles"
        ),
    })
}
