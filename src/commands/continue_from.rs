//! `bifurcar continue BRANCH.json --from LABEL`: start a new run at a special point of a
//! branch file. The kind of point and the options choose the run: a fold or Hopf curve in
//! two parameters (`--param2`), the second branch at a branch point (`BP`), or the family
//! of periodic orbits born at a Hopf point (`--cycles`).

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::{Branch, DynProblem, SpecialKind, SpecialPoint};

use super::continue_cmd::{write_branch, Args};

/// A special point of a branch file together with the problem it belongs to.
pub struct FromPoint {
    /// The problem of the branch file (built in, or the `--model` file).
    pub problem: Box<dyn DynProblem>,
    /// The branch file the point comes from.
    pub source: Branch,
    /// The special point named by `--from`.
    pub point: SpecialPoint,
    /// Every parameter value at the point, in the problem's order.
    pub params: Vec<f64>,
    /// Index of `--param` in the problem's parameters.
    pub free: usize,
}

impl FromPoint {
    /// Index of the parameter called `name`, or an error listing the problem's parameters.
    pub fn parameter_index(&self, name: &str) -> Result<usize> {
        crate::assign::parameter_index(self.problem.info(), name)
    }
}

/// Loads the branch file and the point, runs what the options ask for, writes the result.
pub fn run(args: &Args) -> Result<()> {
    let label = args.from.as_deref().expect("run is called with --from");
    if !args.sets.is_empty() || !args.starts.is_empty() {
        bail!("--set and --start cannot be combined with --from: the special point fixes the parameters and the state");
    }
    let path = Path::new(&args.problem);
    let from = load(path, label, &args.model, &args.param)?;
    let (branch, suffix) = match (from.point.kind, args.cycles, &args.param2) {
        (SpecialKind::H | SpecialKind::PD, true, None) => (super::continue_cycles::run(&from, args)?, "cycles".to_owned()),
        (_, true, Some(_)) => bail!("--cycles and --param2 exclude each other"),
        (kind, true, None) => bail!("--cycles starts at a Hopf point (H) or a period doubling (PD); {label} is a {kind}"),
        (SpecialKind::LP | SpecialKind::H, false, Some(p2)) => {
            (super::continue_codim2::run(&from, args)?, format!("{}-{p2}", args.param))
        }
        (SpecialKind::BP, false, None) => (super::continue_switch::run(&from, args)?, args.param.clone()),
        (kind @ (SpecialKind::LP | SpecialKind::H), false, None) => bail!(
            "{label} is a {kind}: give --param2 NAME to continue it in two parameters{}",
            if kind == SpecialKind::H { ", or --cycles for the periodic orbits" } else { "" }
        ),
        (kind, false, _) => bail!(
            "cannot start from {label}, a {kind}: fold (LP) and Hopf (H) curves need --param2, branch switching needs a BP, cycles need an H with --cycles"
        ),
    };
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| from.source.problem.clone());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{stem}-{label}-{suffix}.json"));
    write_branch(&branch, &out)
}

/// Reads the branch file, finds the point `label` and the problem, and gathers the
/// parameter values at the point.
pub fn load(path: &Path, label: &str, model: &Option<String>, param: &str) -> Result<FromPoint> {
    let source = Branch::read(path)?;
    let point = source
        .special_points
        .iter()
        .find(|sp| sp.label == label)
        .cloned()
        .with_context(|| {
            let labels: Vec<&str> = source
                .special_points
                .iter()
                .map(|s| s.label.as_str())
                .collect();
            format!(
                "{}: no special point '{label}'; the file has: {}",
                path.display(),
                if labels.is_empty() {
                    "none".to_owned()
                } else {
                    labels.join(", ")
                }
            )
        })?;
    let problem = match model {
        Some(file) => {
            let problem = crate::registry::resolve(file)?;
            if problem.info().name != source.problem {
                bail!(
                    "{}: the branch comes from problem '{}', but model file {file} defines '{}'",
                    path.display(),
                    source.problem,
                    problem.info().name
                );
            }
            problem
        }
        None => crate::registry::find(&source.problem).with_context(|| {
            format!(
                "{}: problem '{}' is not built in; name its model file with --model FILE.toml",
                path.display(),
                source.problem
            )
        })?,
    };
    let info = problem.info();
    if info.variables != source.variables {
        bail!(
            "{}: the branch has variables [{}], problem '{}' has [{}]",
            path.display(),
            source.variables.join(", "),
            info.name,
            info.variables.join(", ")
        );
    }
    let mut params = info.default_parameters();
    for (name, value) in source
        .parameters
        .0
        .iter()
        .chain(point.parameters.iter().flat_map(|p| p.0.iter()))
    {
        match info.parameter_index(name) {
            Some(i) => params[i] = *value,
            None => bail!(
                "{}: parameter '{name}' is not a parameter of problem '{}'",
                path.display(),
                info.name
            ),
        }
    }
    if point.parameters.is_none() {
        let i = info
            .parameter_index(&source.continuation_parameter)
            .with_context(|| {
                format!(
                    "{}: continuation parameter '{}' is not a parameter of problem '{}'",
                    path.display(),
                    source.continuation_parameter,
                    info.name
                )
            })?;
        params[i] = point.parameter;
    }
    let mut from = FromPoint {
        problem,
        source,
        point,
        params,
        free: 0,
    };
    from.free = from.parameter_index(param)?;
    Ok(from)
}
