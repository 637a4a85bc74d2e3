//! `bifurcar continue SLOWFLOW.json --from LABEL|INDEX --forced [--set eps=...]`: the
//! periodic response of the equations of motion whose slow flow the branch file traces
//! (`registry::equations_of_motion`), started from the leading-order response of one of
//! its points, corrected by Newton and continued like any forced response. Unstable
//! slow-flow branches and isolas, which no time integration settles on, start this way.

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::{Branch, DynProblem, ForcedResponse, NamedValues, SpecialKind};

use crate::continue_options::Args;
use crate::from_point::{off_equilibrium, point_parameters};
use crate::output::Destination;

/// Loads the slow-flow point, builds the equations of motion's start and writes the
/// forced branch.
pub fn run(args: &Args) -> Result<()> {
    let spec = args.from.as_deref().expect("run is called with --from");
    if args.cycles || args.param2.is_some() {
        bail!("--forced from a slow-flow point traces one response curve: --cycles and --param2 do not apply");
    }
    if !args.starts.is_empty() {
        bail!("--start cannot be combined with --from ... --forced: the slow-flow point gives the start");
    }
    let path = Path::new(&args.problem);
    if !path.is_file() {
        bail!(
            "--from {spec} --forced needs a slow-flow branch file (JSON) as the first argument; there is no file {}",
            path.display()
        );
    }
    let source = crate::branch_file::read(path)?;
    let shown = path.display();
    let Some(eom) = registry::equations_of_motion(&source.problem) else {
        bail!(
            "{shown}: no equations of motion are built in for problem '{}'; --from ... --forced \
             starts from a point of a slow flow that has them ({})",
            source.problem,
            registry::slow_flows_with_equations_of_motion().join(", ")
        );
    };
    let slow = crate::registry::find(&source.problem)?;
    let slow_info = slow.info();
    if source.variables != slow_info.variables {
        bail!(
            "{shown}: the branch has variables [{}], problem '{}' has [{}]",
            source.variables.join(", "),
            slow_info.name,
            slow_info.variables.join(", ")
        );
    }
    let point = select(&source, spec, path)?;
    if point.x.len() != slow_info.dim() {
        bail!(
            "{shown}: point {spec} has {} state values, problem '{}' has {} variables",
            point.x.len(),
            slow_info.name,
            slow_info.dim()
        );
    }
    let slow_params = point_parameters(path, slow_info, &source, point.own, point.parameter)?;
    check_equilibrium(slow.as_ref(), &point.x, &slow_params, spec, path)?;
    let info = eom.problem.info();
    let mut params = info.default_parameters();
    for (parameter, value) in slow_info.parameters.iter().zip(&slow_params) {
        let i = info.parameter_index(&parameter.name).with_context(|| {
            format!(
                "the equations of motion '{}' have no parameter '{}' of the slow flow",
                info.name, parameter.name
            )
        })?;
        params[i] = *value;
    }
    for (name, value) in &args.sets {
        params[crate::assign::parameter_index(info, name)?] = *value;
    }
    crate::assign::parameter_index(info, &args.param)?;
    let orbit = |t: f64, y: &mut [f64]| eom.leading_order(&params, &point.x, t, y);
    let mut setup = ForcedResponse::new(eom.problem.as_ref(), &args.param)
        .settings(args.settings()?)
        .forced_settings(super::continue_forced::forced_settings(args)?)
        .orbit(&orbit);
    for (parameter, value) in info.parameters.iter().zip(&params) {
        setup = setup.set(&parameter.name, *value);
    }
    let stage = format!(
        "continuing the forced response of {} in {} from {spec}",
        info.name, args.param
    );
    let branch: Branch =
        crate::progress::counting_points(&stage, || setup.run()).with_context(|| {
            // Newton corrects the start at the point's own parameter value, then with the
            // parameter free; near a fold whose response has moved far both may fail.
            let fold = if point.fold {
                format!(
                    " ({spec} is a fold of the slow flow: the response's fold lies O(eps) \
                     away in {} and the amplitude; start from a point index beside the fold)",
                    args.param
                )
            } else {
                String::new()
            };
            format!(
                "cannot start the forced response of '{}' from {spec} of {shown}{fold}",
                info.name
            )
        })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| source.problem.clone());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| format!("output/{stem}-{spec}-forced.json"));
    crate::summary::write_and_summarise(&branch, &Destination::parse(&out, "--out")?)
}

/// The slow-flow point a `--from` names: its state, its own parameter values (codim-2
/// points), its continuation parameter's value and whether it is a fold (`LP`).
struct SlowFlowPoint<'a> {
    x: Vec<f64>,
    own: Option<&'a NamedValues>,
    parameter: f64,
    fold: bool,
}

/// The special point labelled `spec`, or else the point with index `spec`.
fn select<'a>(source: &'a Branch, spec: &str, path: &Path) -> Result<SlowFlowPoint<'a>> {
    if let Some(sp) = source.special_points.iter().find(|sp| sp.label == spec) {
        return Ok(SlowFlowPoint {
            x: sp.x.clone(),
            own: sp.parameters.as_ref(),
            parameter: sp.parameter,
            fold: sp.kind == SpecialKind::LP,
        });
    }
    let point = spec
        .parse::<usize>()
        .ok()
        .and_then(|i| source.points.iter().find(|p| p.index == i));
    let Some(point) = point else {
        let labels: Vec<&str> = source
            .special_points
            .iter()
            .map(|s| s.label.as_str())
            .collect();
        let last = source.points.iter().map(|p| p.index).max();
        bail!(
            "{}: no special point '{spec}' and no point with that index; the file has labels {} and points {}",
            path.display(),
            if labels.is_empty() { "none".to_owned() } else { labels.join(", ") },
            last.map_or("none".to_owned(), |l| format!("0 to {l}"))
        );
    };
    Ok(SlowFlowPoint {
        x: point.x.clone(),
        own: point.parameters.as_ref(),
        parameter: point.parameter,
        fold: false,
    })
}

/// Refuses a point that is not an equilibrium of the slow flow (an edited file or another
/// problem's), by [`off_equilibrium`].
fn check_equilibrium(
    slow: &dyn DynProblem,
    x: &[f64],
    p: &[f64],
    spec: &str,
    path: &Path,
) -> Result<()> {
    if let Some((residual, bound)) = off_equilibrium(slow, x, p) {
        bail!(
            "{}: point {spec} is not an equilibrium of the slow flow '{}': |f(x, p)| = \
             {residual:.3e} (at most {:.0e} expected); the file was changed or belongs to \
             another problem",
            path.display(),
            slow.info().name,
            bound
        );
    }
    Ok(())
}
