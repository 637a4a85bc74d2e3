//! The runs: keyword arguments mapped onto the engine's entry points, with the command
//! line's checks and messages (`bifurcar continue` and `bifurcar explore`; keyword names
//! in place of flags).

use std::sync::Arc;

use continuation::explore::{explore, ExploreOptions};
use continuation::switching::secant_tangent;
use continuation::{
    continue_branch, continue_cycles, continue_family, continue_fold_curve, continue_hopf_curve,
    continue_period_doubled, switch_branch, Branch as EngineBranch, ContinuationError,
    CycleSettings, Direction, DynProblem, HopfPoint, PeriodDoublingPoint, ProblemInfo, Settings,
    SpecialKind, SpecialPoint,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::branch::{labels, Branch};
use crate::errors::{self, input, Interrupted, StartError};
use crate::interrupt::{self, computed_part};
use crate::model::{finite, Model};

/// Index of the parameter `name`, or an error naming the problem and listing its
/// parameters.
pub fn parameter_index(info: &ProblemInfo, name: &str) -> PyResult<usize> {
    info.parameter_index(name).ok_or_else(|| {
        input(format!(
            "problem '{}' has no parameter '{name}'; its parameters are: {}",
            info.name,
            info.parameters
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// The problem's default parameters with `sets` applied (finite values only).
pub fn parameters(info: &ProblemInfo, sets: &[(String, f64)]) -> PyResult<Vec<f64>> {
    let mut params = info.default_parameters();
    for (name, value) in sets {
        params[parameter_index(info, name)?] = finite(*value, name)?;
    }
    Ok(params)
}

/// The problem's default start state with `starts` applied (finite values only).
fn start_state(info: &ProblemInfo, starts: &[(String, f64)]) -> PyResult<Vec<f64>> {
    let mut x = info.start.clone();
    for (name, value) in starts {
        match info.variable_index(name) {
            Some(i) => x[i] = finite(*value, name)?,
            None => {
                return Err(input(format!(
                    "problem '{}' has no state variable '{name}'; its variables are: {}",
                    info.name,
                    info.variables.join(", ")
                )))
            }
        }
    }
    Ok(x)
}

/// Errors unless every given bound or step is a finite number.
fn check_finite(values: &[(&str, Option<f64>)]) -> PyResult<()> {
    for (name, value) in values {
        if let Some(v) = value {
            finite(*v, name)?;
        }
    }
    Ok(())
}

/// The step options shared by every run, as the command line's `Args::settings`.
#[derive(Clone, Copy)]
struct Steps {
    min: Option<f64>,
    max: Option<f64>,
    direction: Direction,
    ds: Option<f64>,
    ds_max: Option<f64>,
    ds_min: Option<f64>,
    max_steps: Option<usize>,
}

impl Steps {
    fn settings(&self) -> Settings {
        let defaults = Settings::default();
        Settings {
            ds: self.ds.unwrap_or(defaults.ds),
            ds_max: self.ds_max.unwrap_or(defaults.ds_max),
            ds_min: self.ds_min.unwrap_or(defaults.ds_min),
            max_steps: self.max_steps.unwrap_or(defaults.max_steps),
            param_min: self.min.unwrap_or(defaults.param_min),
            param_max: self.max.unwrap_or(defaults.param_max),
            direction: self.direction,
            ..defaults
        }
    }
}

/// `direction=` as the engine's direction.
fn direction(text: &str) -> PyResult<Direction> {
    match text {
        "forward" => Ok(Direction::Forward),
        "backward" => Ok(Direction::Backward),
        "both" => Ok(Direction::Both),
        other => Err(input(format!(
            "direction must be 'forward', 'backward' or 'both', not '{other}'"
        ))),
    }
}

/// Runs `job` without the GIL; the branch it returns, or on Ctrl-C an [`Interrupted`]
/// carrying the part computed before it.
fn run_branch(
    py: Python<'_>,
    model: &Model,
    what: &str,
    job: impl FnOnce(&dyn DynProblem) -> Result<EngineBranch, ContinuationError> + Send,
) -> PyResult<Branch> {
    let outcome = interrupt::run_inline(py, model.problem.as_ref(), job)?;
    match (outcome.value, outcome.interrupted) {
        (Ok(branch), None) => Ok(Branch::new(branch, Some(model.clone()))),
        (Err(e), None) => Err(errors::start(what, e)),
        (value, Some(signal)) => {
            let partial = value
                .ok()
                .map(|b| Branch::new(computed_part(b), Some(model.clone())));
            let partial = match partial {
                Some(b) => Some(b.into_pyobject(py)?.into_any()),
                None => None,
            };
            Err(interrupted(py, signal, partial))
        }
    }
}

/// The exception for a run that `signal` ended: [`Interrupted`] with `partial` as its
/// `branch` for Ctrl-C, the handler's own exception otherwise.
fn interrupted<'py>(py: Python<'py>, signal: PyErr, partial: Option<Bound<'py, PyAny>>) -> PyErr {
    if !interrupt::is_keyboard_interrupt(py, &signal) {
        return signal;
    }
    let error = Interrupted::new_err("interrupted by Ctrl-C");
    let branch = partial.unwrap_or_else(|| py.None().into_bound(py));
    if let Err(e) = error.value(py).setattr("branch", branch) {
        return e;
    }
    error
}

/// Continues a branch of equilibria of `source` (a `Model`) in `param`, or, with
/// `at="LABEL"`, starts from a special point of `source` (a `Branch`): the fold or Hopf
/// curve in `param` and `param2`, the other branch at a branch point, or with `cycles=True`
/// the periodic orbits born at a Hopf point (or the doubled ones at a period doubling).
/// The keyword arguments are the options of `bifurcar continue`.
#[pyfunction]
#[pyo3(signature = (source, param, *, min=None, max=None, direction="forward", set=None, start=None, ds=None, ds_max=None, ds_min=None, max_steps=None, at=None, model=None, param2=None, min2=None, max2=None, cycles=false, ntst=None, ncol=None, max_period=None, profile_every=None))]
#[pyo3(name = "continuation")]
#[allow(clippy::too_many_arguments)]
pub fn continue_run(
    py: Python<'_>,
    source: &Bound<'_, PyAny>,
    param: &str,
    min: Option<f64>,
    max: Option<f64>,
    direction: &str,
    set: Option<&Bound<'_, PyDict>>,
    start: Option<&Bound<'_, PyDict>>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    ds_min: Option<f64>,
    max_steps: Option<usize>,
    at: Option<&str>,
    model: Option<Model>,
    param2: Option<&str>,
    min2: Option<f64>,
    max2: Option<f64>,
    cycles: bool,
    ntst: Option<usize>,
    ncol: Option<usize>,
    max_period: Option<f64>,
    profile_every: Option<usize>,
) -> PyResult<Branch> {
    let steps = Steps {
        min,
        max,
        direction: self::direction(direction)?,
        ds,
        ds_max,
        ds_min,
        max_steps,
    };
    let sets = args::numbers(set, "set")?;
    let starts = args::numbers(start, "start")?;
    if let Some(label) = at {
        let Ok(branch) = source.cast::<Branch>() else {
            return Err(input(format!(
                "at='{label}' starts from a special point of a branch: pass a Branch (from a run or bifurcar.load), not a {}",
                source.get_type().name()?
            )));
        };
        if !sets.is_empty() || !starts.is_empty() {
            return Err(input("set and start cannot be combined with at: the special point fixes the parameters and the state"));
        }
        let from = FromPoint::new(branch.get(), label, model, param)?;
        let cycle = CycleOptions {
            ntst,
            ncol,
            max_period,
            profile_every,
        };
        return match (from.point.kind, cycles, param2) {
            (SpecialKind::H | SpecialKind::PD, true, None) => from.cycles(py, param, steps, cycle),
            (_, true, Some(_)) => Err(input("cycles and param2 exclude each other")),
            (kind, true, None) => Err(input(format!(
                "cycles start at a Hopf point (H) or a period doubling (PD); {label} is a {kind}"
            ))),
            (SpecialKind::LP | SpecialKind::H, false, Some(p2)) => {
                from.codim2(py, param, p2, steps, (min2, max2))
            }
            (SpecialKind::BP, false, None) => from.switch(py, param, steps),
            (kind @ (SpecialKind::LP | SpecialKind::H), false, None) => Err(input(format!(
                "{label} is a {kind}: give param2=NAME to continue it in two parameters{}",
                if kind == SpecialKind::H {
                    ", or cycles=True for the periodic orbits"
                } else {
                    ""
                }
            ))),
            (kind, false, _) => Err(input(format!(
                "cannot start from {label}, a {kind}: fold (LP) and Hopf (H) curves need param2, branch switching needs a BP, cycles need an H with cycles=True"
            ))),
        };
    }
    for (name, given) in [
        ("param2", param2.is_some()),
        ("cycles", cycles),
        ("model", model.is_some()),
    ] {
        if given {
            return Err(input(format!(
                "{name} needs at=LABEL and a branch to start from"
            )));
        }
    }
    let model = model_of(source)?;
    let info = model.info();
    let free = parameter_index(info, param)?;
    check_finite(&[("min", min), ("max", max), ("ds", ds)])?;
    let params = parameters(info, &sets)?;
    let x0 = start_state(info, &starts)?;
    let settings = steps.settings();
    let what = format!(
        "cannot start the continuation of '{}' in {param}",
        info.name
    );
    run_branch(py, &model, &what, move |problem| {
        continue_branch(problem, &params, free, &x0, &settings)
    })
}

/// `source` as a model, or a type error naming what was given.
fn model_of(source: &Bound<'_, PyAny>) -> PyResult<Model> {
    match source.cast::<Model>() {
        Ok(model) => Ok(model.get().clone()),
        Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "the source of a run must be a bifurcar.Model (or a Branch with at='LABEL'), not a {}",
            source.get_type().name()?
        ))),
    }
}

/// The cycle options of a run, as `bifurcar continue --cycles`.
#[derive(Clone, Copy)]
struct CycleOptions {
    ntst: Option<usize>,
    ncol: Option<usize>,
    max_period: Option<f64>,
    profile_every: Option<usize>,
}

impl CycleOptions {
    fn settings(&self) -> CycleSettings {
        let defaults = CycleSettings::default();
        CycleSettings {
            ntst: self.ntst.unwrap_or(defaults.ntst),
            ncol: self.ncol.unwrap_or(defaults.ncol),
            max_period: self.max_period.unwrap_or(defaults.max_period),
            profile_every: self.profile_every.unwrap_or(defaults.profile_every),
            ..defaults
        }
    }
}

/// A special point of a branch with the problem it belongs to, as
/// `bifurcar continue BRANCH.json --from LABEL`.
struct FromPoint {
    model: Model,
    source: Arc<EngineBranch>,
    point: SpecialPoint,
    /// Every parameter at the point, in the problem's order.
    params: Vec<f64>,
    /// Index of `param`.
    free: usize,
}

impl FromPoint {
    fn new(branch: &Branch, label: &str, model: Option<Model>, param: &str) -> PyResult<Self> {
        let source = branch.branch.clone();
        let origin = format!(
            "the branch of '{}' in {}",
            source.problem, source.continuation_parameter
        );
        let point = source
            .special_points
            .iter()
            .find(|sp| sp.label == label)
            .cloned()
            .ok_or_else(|| {
                input(format!(
                    "{origin}: no special point '{label}'; the branch has: {}",
                    labels(&source)
                ))
            })?;
        let model = match (model, &branch.model) {
            (Some(model), _) => {
                if model.info().name != source.problem {
                    return Err(input(format!(
                        "{origin}: the branch comes from problem '{}', but the model is '{}'",
                        source.problem,
                        model.info().name
                    )));
                }
                model
            }
            (None, Some(model)) => model.clone(),
            (None, None) => {
                return Err(input(format!(
                    "{origin}: problem '{}' is not built in; pass its model with model=bifurcar.Model.from_toml(...)",
                    source.problem
                )))
            }
        };
        let info = model.info();
        if info.variables != source.variables {
            return Err(input(format!(
                "{origin}: the branch has variables [{}], problem '{}' has [{}]",
                source.variables.join(", "),
                info.name,
                info.variables.join(", ")
            )));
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
                None => {
                    return Err(input(format!(
                        "{origin}: parameter '{name}' is not a parameter of problem '{}'",
                        info.name
                    )))
                }
            }
        }
        if point.parameters.is_none() {
            params[parameter_index(info, &source.continuation_parameter)?] = point.parameter;
        }
        let free = parameter_index(info, param)?;
        Ok(FromPoint {
            model,
            source,
            point,
            params,
            free,
        })
    }

    /// The fold curve (from an LP) or Hopf curve (from an H) in `param` and `param2`.
    fn codim2(
        &self,
        py: Python<'_>,
        param: &str,
        param2: &str,
        steps: Steps,
        (min2, max2): (Option<f64>, Option<f64>),
    ) -> PyResult<Branch> {
        let free2 = parameter_index(self.model.info(), param2)?;
        check_finite(&[
            ("min", steps.min),
            ("max", steps.max),
            ("min2", min2),
            ("max2", max2),
            ("ds", steps.ds),
        ])?;
        let settings = steps.settings();
        let bounds2 = (
            min2.unwrap_or(f64::NEG_INFINITY),
            max2.unwrap_or(f64::INFINITY),
        );
        let point = &self.point;
        let hopf = point.kind == SpecialKind::H;
        let what = format!(
            "cannot start the {} curve of '{}' at {} in ({param}, {param2})",
            if hopf { "Hopf" } else { "fold" },
            self.model.info().name,
            point.label
        );
        let omega = if hopf {
            Some(point.frequency.ok_or_else(|| {
                input(format!(
                    "Hopf point {} has no frequency in the branch file",
                    point.label
                ))
            })?)
        } else {
            None
        };
        let (params, free) = (&self.params, self.free);
        run_branch(py, &self.model, &what, move |problem| match omega {
            Some(omega) => continue_hopf_curve(
                problem, params, free, free2, &point.x, omega, &settings, bounds2,
            ),
            None => continue_fold_curve(problem, params, free, free2, &point.x, &settings, bounds2),
        })
    }

    /// The other branch through the branch point, in the branch's own parameter.
    fn switch(&self, py: Python<'_>, param: &str, steps: Steps) -> PyResult<Branch> {
        let label = &self.point.label;
        if self.model.info().parameters[self.free].name != self.source.continuation_parameter {
            return Err(input(format!(
                "param {param}: branch switching at {label} continues in the branch's own parameter, \
                 {}; a branch point is not a point of a curve in another parameter",
                self.source.continuation_parameter
            )));
        }
        let y: Vec<f64> = self
            .point
            .x
            .iter()
            .copied()
            .chain([self.point.parameter])
            .collect();
        let known = secant_tangent(&self.source, self.point.index).ok_or_else(|| {
            input(format!(
                "{label}: the branch has fewer than two points, so its tangent is unknown"
            ))
        })?;
        let settings = steps.settings();
        let what = format!("cannot switch branches at {label}");
        let (params, free) = (&self.params, self.free);
        run_branch(py, &self.model, &what, move |problem| {
            switch_branch(problem, params, free, &y, &known, &settings)
        })
    }

    /// The cycles born at a Hopf point, or the doubled cycles at a period doubling.
    fn cycles(
        &self,
        py: Python<'_>,
        param: &str,
        steps: Steps,
        options: CycleOptions,
    ) -> PyResult<Branch> {
        let point = &self.point;
        if steps.direction != Direction::Forward {
            return Err(input(format!("direction: the cycles born at {} form one family that leaves the Hopf point one way; leave direction at its default", point.label)));
        }
        let source_param = &self.source.continuation_parameter;
        if point.parameters.is_none() && param != source_param {
            return Err(input(format!(
                "{} was located in {source_param}; the cycles from it are continued in that parameter (param={source_param}), not {param}",
                point.label
            )));
        }
        let cycle = options.settings();
        let settings = steps.settings();
        let what = format!(
            "cannot start the cycles of '{}' at {}",
            self.model.info().name,
            point.label
        );
        let (params, free) = (&self.params, self.free);
        if point.kind == SpecialKind::PD {
            let profile = point.profile.clone().ok_or_else(|| {
                input(format!(
                    "{} has no orbit profile: it does not come from a cycle branch",
                    point.label
                ))
            })?;
            let period = point
                .period
                .ok_or_else(|| input(format!("{} has no period", point.label)))?;
            let pd = PeriodDoublingPoint {
                profile,
                period,
                parameter: params[free],
            };
            return run_branch(py, &self.model, &what, move |problem| {
                continue_period_doubled(problem, params, free, &pd, &settings, &cycle)
            });
        }
        let frequency = point.frequency.ok_or_else(|| {
            input(format!(
                "{} has no frequency: the branch file does not record the Hopf frequency omega",
                point.label
            ))
        })?;
        let hopf = HopfPoint {
            x: point.x.clone(),
            parameter: params[free],
            frequency,
        };
        run_branch(py, &self.model, &what, move |problem| {
            continue_cycles(problem, params, free, &hopf, &settings, &cycle)
        })
    }
}

/// One branch per value of parameter `member` (as `bifurcar continue --family
/// member=values`), traced in parallel; the other keyword arguments as for
/// `continuation`. Returns the branches in the order of `values`; when members fail,
/// raises a StartError naming them, with the list (None for a failed member) as its
/// `branches`.
#[pyfunction]
#[pyo3(signature = (model, param, member, values, *, min=None, max=None, direction="forward", set=None, start=None, ds=None, ds_max=None, ds_min=None, max_steps=None))]
#[pyo3(name = "family")]
#[allow(clippy::too_many_arguments)]
pub fn continue_family_run(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    param: &str,
    member: &str,
    values: Vec<f64>,
    min: Option<f64>,
    max: Option<f64>,
    direction: &str,
    set: Option<&Bound<'_, PyDict>>,
    start: Option<&Bound<'_, PyDict>>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    ds_min: Option<f64>,
    max_steps: Option<usize>,
) -> PyResult<Vec<Branch>> {
    let model = model_of(model)?;
    let info = model.info();
    let steps = Steps {
        min,
        max,
        direction: self::direction(direction)?,
        ds,
        ds_max,
        ds_min,
        max_steps,
    };
    let sets = args::numbers(set, "set")?;
    let starts = args::numbers(start, "start")?;
    let free = parameter_index(info, param)?;
    check_finite(&[("min", min), ("max", max), ("ds", ds)])?;
    let member_index = parameter_index(info, member)?;
    if member_index == free {
        return Err(input(format!(
            "family {member}: the family parameter must differ from the continuation parameter {param}"
        )));
    }
    if sets.iter().any(|(name, _)| name == member) {
        return Err(input(format!(
            "family {member} and set={{'{member}': ...}} both give {member}; use one of them"
        )));
    }
    for (i, v) in values.iter().enumerate() {
        finite(*v, member)?;
        if values[..i].contains(v) {
            return Err(input(format!("{member} = {v} is listed twice in values")));
        }
    }
    if values.is_empty() {
        return Err(input(format!("family {member}: values is empty")));
    }
    let params = parameters(info, &sets)?;
    let x0 = start_state(info, &starts)?;
    let settings = steps.settings();
    let outcome = interrupt::run(py, model.problem.as_ref(), |problem| {
        continue_family(
            problem,
            &params,
            free,
            member_index,
            &values,
            &x0,
            &settings,
        )
    })?;
    let what = format!(
        "cannot start the continuation of '{}' in {param}",
        info.name
    );
    let results = match outcome.value {
        Ok(results) => results,
        Err(e) => return Err(errors::start(&what, e)),
    };
    let branch = |b| Branch::new(b, Some(model.clone()));
    if let Some(signal) = outcome.interrupted {
        let partial: Vec<Branch> = results
            .into_iter()
            .filter_map(Result::ok)
            .map(|b| branch(computed_part(b)))
            .collect();
        return Err(interrupted(
            py,
            signal,
            Some(partial.into_pyobject(py)?.into_any()),
        ));
    }
    let mut failed = Vec::new();
    let mut branches = Vec::new();
    for (value, result) in values.iter().zip(results) {
        match result {
            Ok(b) => branches.push(Some(branch(b))),
            Err(e) => {
                failed.push(format!("{member}={value}: {what}: {e}"));
                branches.push(None);
            }
        }
    }
    if !failed.is_empty() {
        let error = StartError::new_err(format!(
            "{} of {} family members failed: {}",
            failed.len(),
            values.len(),
            failed.join("; ")
        ));
        error.value(py).setattr("branches", branches)?;
        return Err(error);
    }
    Ok(branches.into_iter().flatten().collect())
}

/// Every branch of equilibria in `param` over `[min, max]`, isolas included (as
/// `bifurcar explore`): deflated Newton from `guesses` seeds at `samples` values, in the
/// guess box `start +- scale max(1, |start|)` per variable or `box={"x": (low, high)}`.
/// Returns the curves in the order they were found.
#[pyfunction]
#[pyo3(signature = (model, param, *, min, max, set=None, start=None, r#box=None, scale=1.0, samples=20, guesses=40, seed=1, merge_tolerance=0.1, free_newton=true, batch=2, threads=None, ds=None, ds_max=None, ds_min=None, max_steps=None))]
#[pyo3(name = "explore")]
#[allow(clippy::too_many_arguments)]
pub fn explore_range(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    param: &str,
    min: f64,
    max: f64,
    set: Option<&Bound<'_, PyDict>>,
    start: Option<&Bound<'_, PyDict>>,
    r#box: Option<std::collections::BTreeMap<String, (f64, f64)>>,
    scale: f64,
    samples: usize,
    guesses: usize,
    seed: u64,
    merge_tolerance: f64,
    free_newton: bool,
    batch: usize,
    threads: Option<usize>,
    ds: Option<f64>,
    ds_max: Option<f64>,
    ds_min: Option<f64>,
    max_steps: Option<usize>,
) -> PyResult<Vec<Branch>> {
    let model = model_of(model)?;
    let info = model.info();
    let free = parameter_index(info, param)?;
    let params = parameters(info, &args::numbers(set, "set")?)?;
    check_finite(&[("min", Some(min)), ("max", Some(max))])?;
    if min >= max {
        return Err(input(format!(
            "min {min} must be below max {max} (the explored range is empty)"
        )));
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(input(format!("scale {scale} must be a positive number")));
    }
    let centre = start_state(info, &args::numbers(start, "start")?)?;
    let mut bounds: Vec<(f64, f64)> = centre
        .iter()
        .map(|&s| {
            let h = scale * s.abs().max(1.0);
            (s - h, s + h)
        })
        .collect();
    for (name, (lo, hi)) in r#box.unwrap_or_default() {
        let Some(i) = info.variable_index(&name) else {
            return Err(input(format!(
                "box {name}: problem '{}' has no state variable '{name}'; its variables are: {}",
                info.name,
                info.variables.join(", ")
            )));
        };
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(input(format!(
                "the box {name} = ({lo}, {hi}) is empty or not finite (low must be below high)"
            )));
        }
        bounds[i] = (lo, hi);
    }
    let mut options = ExploreOptions::new(bounds, min, max);
    options.samples = samples;
    options.guesses = guesses;
    options.seed = seed;
    options.merge_tolerance = merge_tolerance;
    options.threads = threads;
    options.free_parameter = free_newton;
    options.batch = batch;
    let s = &mut options.settings;
    s.ds = ds.unwrap_or(s.ds);
    s.ds_max = ds_max.unwrap_or(s.ds_max);
    s.ds_min = ds_min.unwrap_or(s.ds_min);
    s.max_steps = max_steps.unwrap_or(s.max_steps);
    let outcome = interrupt::run(py, model.problem.as_ref(), |problem| {
        explore(problem, &params, free, &options)
    })?;
    let what = format!("cannot explore '{}' in {param}", info.name);
    let exploration = outcome.value.map_err(|e| errors::start(&what, e))?;
    let curves: Vec<Branch> = exploration
        .curves
        .into_iter()
        .map(|c| Branch::new(c.branch, Some(model.clone())))
        .collect();
    match outcome.interrupted {
        Some(signal) => Err(interrupted(
            py,
            signal,
            Some(curves.into_pyobject(py)?.into_any()),
        )),
        None => Ok(curves),
    }
}

/// Seconds of each of `repeat` calls of the engine's `continue_branch` on `model` in
/// `param` over `[min, max]` from Rust, with the defaults of `continuation` otherwise:
/// the reference of the call-overhead bench (`python/bench/overhead.py`).
#[pyfunction]
pub fn _bench_engine(
    py: Python<'_>,
    model: Model,
    param: &str,
    min: f64,
    max: f64,
    repeat: usize,
) -> PyResult<Vec<f64>> {
    let info = model.info();
    let free = parameter_index(info, param)?;
    let params = info.default_parameters();
    let settings = Steps {
        min: Some(min),
        max: Some(max),
        direction: Direction::Forward,
        ds: None,
        ds_max: None,
        ds_min: None,
        max_steps: None,
    }
    .settings();
    let problem = model.problem.as_ref();
    py.detach(|| {
        (0..repeat)
            .map(|_| {
                let started = std::time::Instant::now();
                let branch = continue_branch(problem, &params, free, &info.start, &settings);
                let seconds = started.elapsed().as_secs_f64();
                branch.map(|_| seconds)
            })
            .collect::<Result<Vec<f64>, _>>()
    })
    .map_err(|e| errors::start("cannot run the bench", e))
}
