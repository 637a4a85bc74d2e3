//! The runs: keyword arguments mapped onto the engine's name-keyed builders
//! ([`Equilibria`], [`FromPoint`], [`Explore`]), with the command line's messages
//! (`bifurcar continue` and `bifurcar explore`; keyword names in place of flags). The
//! checks here are the ones only the Python call has: which run a keyword combination
//! asks for, and numbers named by their keyword.

use continuation::termination::Stop;
use continuation::{
    Branch as EngineBranch, ContinuationError, Direction, Equilibria, Explore, FromPoint,
    SpecialKind, StopAt,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::branch::Branch;
use crate::errors::{self, input, Interrupted, StartError};
use crate::interrupt;
use crate::model::{finite, Model, Recipe};

/// Errors unless every given number is finite; the error names its keyword.
fn check_finite(values: &[(&str, Option<f64>)]) -> PyResult<()> {
    for (name, value) in values {
        if let Some(v) = value {
            finite(*v, name)?;
        }
    }
    Ok(())
}

/// Errors unless every named value (`set=`, `start=`) is finite.
fn check_finite_entries(entries: &[(String, f64)]) -> PyResult<()> {
    for (name, value) in entries {
        finite(*value, name)?;
    }
    Ok(())
}

/// The step options shared by every run (`bifurcar continue`'s step flags).
#[derive(Clone)]
struct Steps {
    min: Option<f64>,
    max: Option<f64>,
    direction: Direction,
    ds: Option<f64>,
    ds_max: Option<f64>,
    ds_min: Option<f64>,
    max_steps: Option<usize>,
    tolerance: Option<f64>,
    residual_tolerance: Option<f64>,
    /// Output values of continuation parameters (`UZ` points), as `--at`.
    outputs: Vec<(String, f64)>,
    /// Special points to stop at, as `--stop-at`.
    stop_at: Vec<StopAt>,
}

/// `$run` (a builder) with the step control of `$steps` that was given; the others keep
/// the builder's defaults.
macro_rules! with_step_control {
    ($run:expr, $steps:expr) => {{
        let steps: &Steps = &$steps;
        let mut run = $run;
        if let Some(ds) = steps.ds {
            run = run.ds(ds);
        }
        if let Some(ds_min) = steps.ds_min {
            run = run.ds_min(ds_min);
        }
        if let Some(ds_max) = steps.ds_max {
            run = run.ds_max(ds_max);
        }
        if let Some(max_steps) = steps.max_steps {
            run = run.max_steps(max_steps);
        }
        if let Some(tolerance) = steps.tolerance {
            run = run.tolerance(tolerance);
        }
        if let Some(tolerance) = steps.residual_tolerance {
            run = run.residual_tolerance(tolerance);
        }
        run
    }};
}

/// `$run` (an [`Equilibria`] or [`FromPoint`]) with every option of `$steps`: bounds,
/// direction and step control.
macro_rules! with_steps {
    ($run:expr, $steps:expr) => {{
        let steps: &Steps = &$steps;
        let mut run = with_step_control!($run.direction(steps.direction), steps);
        for (name, value) in &steps.outputs {
            run = run.output_at(name, *value);
        }
        for &at in &steps.stop_at {
            run = run.stop_at(at);
        }
        if let Some(min) = steps.min {
            run = run.min(min);
        }
        if let Some(max) = steps.max {
            run = run.max(max);
        }
        run
    }};
}

/// `stop_at=` (a code such as `"LP2"`, or a list of them) as the engine's stops.
fn stops(stop_at: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<StopAt>> {
    let Some(value) = stop_at else {
        return Ok(Vec::new());
    };
    let codes: Vec<String> = match value.extract::<String>() {
        Ok(code) => vec![code],
        Err(_) => value.extract::<Vec<String>>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "stop_at must be a special point's code such as 'LP2', or a list of them",
            )
        })?,
    };
    codes
        .iter()
        .map(|code| {
            code.parse::<StopAt>()
                .map_err(|e| input(format!("stop_at: {e}")))
        })
        .collect()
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

/// A branch of a run that Ctrl-C ended, saying so in its termination's reason (the
/// typed ends keep `interrupted` as their kind); other branches as they are.
fn after_ctrl_c(mut branch: EngineBranch) -> EngineBranch {
    let termination = &mut branch.termination;
    if !termination.is_interrupted() {
        return branch;
    }
    termination.reason = if termination.ends.iter().all(|e| e.stop == Stop::Interrupted) {
        "interrupted by Ctrl-C".to_owned()
    } else {
        format!("interrupted by Ctrl-C ({})", termination.reason)
    };
    branch
}

/// The Python branch of a run of `model`: a model made from model-file text is embedded
/// in the branch with its SHA-256, as the command line does, so that both write the same
/// file.
fn of_model(mut branch: EngineBranch, model: &Model) -> Branch {
    if let Recipe::Toml { text, .. } = &model.recipe {
        branch.model = Some(registry::embed_model(text.clone()));
    }
    Branch::new(branch, Some(model.clone()))
}

/// Runs `job` without the GIL (see [`interrupt::run`]); the branch it returns, or on
/// Ctrl-C an [`Interrupted`] carrying the part computed before it. `what` is the
/// command line's context of an error.
fn run_branch(
    py: Python<'_>,
    model: &Model,
    what: &str,
    job: impl FnOnce() -> Result<EngineBranch, ContinuationError> + Send,
) -> PyResult<Branch> {
    let outcome = interrupt::run(py, job)?;
    match (outcome.value, outcome.interrupted) {
        (Ok(branch), None) => Ok(of_model(branch, model)),
        (Err(e), None) => Err(errors::engine(what, e)),
        (value, Some(signal)) => {
            let partial = match value {
                Ok(b) => Some(
                    of_model(after_ctrl_c(b), model)
                        .into_pyobject(py)?
                        .into_any(),
                ),
                Err(_) => None,
            };
            Err(interrupted(py, signal, partial))
        }
    }
}

/// The exception for a run that `signal` ended: [`Interrupted`] with `partial` as its
/// `branch` for Ctrl-C, the handler's own exception otherwise.
fn interrupted<'py>(py: Python<'py>, signal: PyErr, partial: Option<Bound<'py, PyAny>>) -> PyErr {
    if !signal.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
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
/// curve of equilibria, or the fold (from an LPC or a GH), period-doubling or
/// Neimark-Sacker curve of cycles, in `param` and `param2`, the other branch at a branch
/// point, or with `cycles=True`
/// the periodic orbits born at a Hopf point (or the doubled ones at a period doubling).
/// The keyword arguments are the options of `bifurcar continue`.
#[pyfunction]
#[pyo3(signature = (source, param, *, min=None, max=None, direction="forward", set=None, start=None, ds=None, ds_max=None, ds_min=None, max_steps=None, tolerance=None, residual_tolerance=None, outputs=None, stop_at=None, at=None, model=None, param2=None, min2=None, max2=None, cycles=false, ntst=None, ncol=None, max_period=None, profile_every=None, period_weight=None, parameter_weight=None))]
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
    tolerance: Option<f64>,
    residual_tolerance: Option<f64>,
    outputs: Option<&Bound<'_, PyDict>>,
    stop_at: Option<&Bound<'_, PyAny>>,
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
    period_weight: Option<f64>,
    parameter_weight: Option<f64>,
) -> PyResult<Branch> {
    let steps = Steps {
        min,
        max,
        direction: self::direction(direction)?,
        ds,
        ds_max,
        ds_min,
        max_steps,
        tolerance,
        residual_tolerance,
        outputs: args::number_lists(outputs, "outputs")?,
        stop_at: stops(stop_at)?,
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
        let from = Start {
            branch: branch.get(),
            label,
            model,
            param,
            steps,
        };
        let cycle = CycleOptions {
            ntst,
            ncol,
            max_period,
            profile_every,
            period_weight,
            parameter_weight,
        };
        return from.run(py, cycles, param2, (min2, max2), cycle);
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
    check_finite(&[("min", min), ("max", max), ("ds", ds)])?;
    check_finite_entries(&sets)?;
    check_finite_entries(&starts)?;
    let what = format!(
        "cannot start the continuation of '{}' in {param}",
        model.info().name
    );
    let run = equilibria(&model, param, steps, &sets, &starts);
    run_branch(py, &model, &what, move || run.run())
}

/// The continuation of `model`'s equilibria in `param` with the given options.
fn equilibria<'m>(
    model: &'m Model,
    param: &str,
    steps: Steps,
    sets: &[(String, f64)],
    starts: &[(String, f64)],
) -> Equilibria<'m> {
    let mut run = with_steps!(Equilibria::new(model.problem.as_ref(), param), steps);
    for (name, value) in sets {
        run = run.set(name, *value);
    }
    for (name, value) in starts {
        run = run.start(name, *value);
    }
    run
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
    period_weight: Option<f64>,
    parameter_weight: Option<f64>,
}

/// A run from the special point `label` of a branch, as `bifurcar continue BRANCH.json
/// --from LABEL`.
struct Start<'b> {
    branch: &'b Branch,
    label: &'b str,
    /// The model given with `model=`, if any.
    model: Option<Model>,
    param: &'b str,
    steps: Steps,
}

impl Start<'_> {
    /// The run that the point's kind and the keywords ask for: a curve in two parameters
    /// with `param2`, the cycles with `cycles`, branch switching at a BP.
    fn run(
        self,
        py: Python<'_>,
        cycles: bool,
        param2: Option<&str>,
        bounds2: (Option<f64>, Option<f64>),
        cycle: CycleOptions,
    ) -> PyResult<Branch> {
        let label = self.label;
        let source = &self.branch.branch;
        let origin = format!(
            "the branch of '{}' in {}",
            source.problem, source.continuation_parameter
        );
        let kind = source
            .special_point(label)
            .map_err(|e| errors::engine(&origin, e))?
            .kind;
        let model = match (&self.model, &self.branch.model) {
            (Some(model), _) | (None, Some(model)) => model.clone(),
            (None, None) => {
                return Err(input(format!(
                    "{origin}: problem '{}' is not built in; pass its model with model=bifurcar.Model.from_toml(...)",
                    source.problem
                )))
            }
        };
        match (kind, cycles, param2) {
            (SpecialKind::H | SpecialKind::PD, true, None) => self.cycles(py, &model, cycle),
            (_, true, Some(_)) => Err(input("cycles and param2 exclude each other")),
            (kind, true, None) => Err(input(format!(
                "cycles start at a Hopf point (H) or a period doubling (PD); {label} is a {kind}"
            ))),
            (
                SpecialKind::LP
                | SpecialKind::H
                | SpecialKind::LPC
                | SpecialKind::PD
                | SpecialKind::NS
                | SpecialKind::GH,
                false,
                Some(p2),
            ) => self.curve(py, &model, kind, p2, bounds2, cycle),
            (SpecialKind::BP, false, None) => self.switch(py, &model),
            (
                kind @ (SpecialKind::LP
                | SpecialKind::H
                | SpecialKind::LPC
                | SpecialKind::PD
                | SpecialKind::NS),
                false,
                None,
            ) => Err(input(format!(
                "{label} is a {kind}: give param2=NAME to continue it in two parameters{}",
                match kind {
                    SpecialKind::H => ", or cycles=True for the periodic orbits",
                    SpecialKind::PD => ", or cycles=True for the period-doubled orbits",
                    _ => "",
                }
            ))),
            (kind, false, _) => Err(input(format!(
                "cannot start from {label}, a {kind}: curves in two parameters start at an LP, H, LPC, PD, NS or GH with param2, branch switching needs a BP, cycles need an H or a PD with cycles=True"
            ))),
        }
    }

    /// The builder of a run of `model` from the point, with the step options.
    fn builder<'m>(&'m self, model: &'m Model) -> FromPoint<'m> {
        let from = FromPoint::new(model.problem.as_ref(), &self.branch.branch, self.label)
            .parameter(self.param);
        with_steps!(from, self.steps)
    }

    /// The fold curve (from an LP) or Hopf curve (from an H) of equilibria, or the fold
    /// (LPC, or from a GH), period-doubling (PD) or Neimark-Sacker (NS) curve of cycles,
    /// in `param` and `param2`.
    fn curve(
        &self,
        py: Python<'_>,
        model: &Model,
        kind: SpecialKind,
        param2: &str,
        (min2, max2): (Option<f64>, Option<f64>),
        cycle: CycleOptions,
    ) -> PyResult<Branch> {
        let steps = &self.steps;
        check_finite(&[
            ("min", steps.min),
            ("max", steps.max),
            ("min2", min2),
            ("max2", max2),
            ("ds", steps.ds),
        ])?;
        let curve = match kind {
            SpecialKind::H => "Hopf",
            SpecialKind::LPC | SpecialKind::GH => "fold of cycles",
            SpecialKind::PD => "period-doubling",
            SpecialKind::NS => "Neimark-Sacker",
            _ => "fold",
        };
        let what = format!(
            "cannot start the {curve} curve of '{}' at {} in ({}, {param2})",
            model.info().name,
            self.label,
            self.param
        );
        let keeps_mesh = matches!(kind, SpecialKind::LPC | SpecialKind::PD | SpecialKind::NS);
        if keeps_mesh && (cycle.ntst.is_some() || cycle.ncol.is_some()) {
            return Err(input(format!(
                "ntst/ncol: the {curve} curve keeps the mesh of the cycle at {}",
                self.label
            )));
        }
        let mut run = with_cycle_options(self.builder(model), &cycle);
        if let Some(min2) = min2 {
            run = run.min2(min2);
        }
        if let Some(max2) = max2 {
            run = run.max2(max2);
        }
        run_branch(py, model, &what, move || run.curve(param2))
    }

    /// The other branch through the branch point, in the branch's own parameter.
    fn switch(&self, py: Python<'_>, model: &Model) -> PyResult<Branch> {
        let what = format!("cannot switch branches at {}", self.label);
        let run = self.builder(model);
        run_branch(py, model, &what, move || run.switch())
    }

    /// The cycles born at a Hopf point, or the doubled cycles at a period doubling.
    fn cycles(&self, py: Python<'_>, model: &Model, options: CycleOptions) -> PyResult<Branch> {
        let label = self.label;
        if self.steps.direction != Direction::Forward {
            return Err(input(format!("direction: the cycles born at {label} form one family that leaves the Hopf point one way; leave direction at its default")));
        }
        let source = &self.branch.branch;
        let source_param = &source.continuation_parameter;
        let point_in_source_param = source
            .special_point(label)
            .is_ok_and(|p| p.parameters.is_none());
        if point_in_source_param && self.param != source_param {
            return Err(input(format!(
                "{label} was located in {source_param}; the cycles from it are continued in that parameter (param={source_param}), not {}",
                self.param
            )));
        }
        let what = format!(
            "cannot start the cycles of '{}' at {label}",
            model.info().name
        );
        let run = with_cycle_options(self.builder(model), &options);
        run_branch(py, model, &what, move || run.cycles())
    }
}

/// `run` with the cycle options given.
fn with_cycle_options<'m>(mut run: FromPoint<'m>, options: &CycleOptions) -> FromPoint<'m> {
    if let Some(ntst) = options.ntst {
        run = run.ntst(ntst);
    }
    if let Some(ncol) = options.ncol {
        run = run.ncol(ncol);
    }
    if let Some(max_period) = options.max_period {
        run = run.max_period(max_period);
    }
    if let Some(k) = options.profile_every {
        run = run.profile_every(k);
    }
    if let Some(weight) = options.period_weight {
        run = run.period_weight(weight);
    }
    if let Some(weight) = options.parameter_weight {
        run = run.parameter_weight(weight);
    }
    run
}

/// One branch per value of parameter `member` (as `bifurcar continue --family
/// member=values`), traced in parallel; the other keyword arguments as for
/// `continuation`. Returns the branches in the order of `values`; when members fail,
/// raises a StartError naming them, with the list (None for a failed member) as its
/// `branches`.
#[pyfunction]
#[pyo3(signature = (model, param, member, values, *, min=None, max=None, direction="forward", set=None, start=None, ds=None, ds_max=None, ds_min=None, max_steps=None, tolerance=None, residual_tolerance=None))]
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
    tolerance: Option<f64>,
    residual_tolerance: Option<f64>,
) -> PyResult<Vec<Branch>> {
    let model = model_of(model)?;
    let steps = Steps {
        min,
        max,
        direction: self::direction(direction)?,
        ds,
        ds_max,
        ds_min,
        max_steps,
        tolerance,
        residual_tolerance,
        outputs: Vec::new(),
        stop_at: Vec::new(),
    };
    let sets = args::numbers(set, "set")?;
    let starts = args::numbers(start, "start")?;
    check_finite(&[("min", min), ("max", max), ("ds", ds)])?;
    check_finite_entries(&sets)?;
    check_finite_entries(&starts)?;
    if member == param {
        return Err(input(format!(
            "family {member}: the family parameter must differ from the continuation parameter {param}"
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
    let what = format!(
        "cannot start the continuation of '{}' in {param}",
        model.info().name
    );
    let run = equilibria(&model, param, steps, &sets, &starts);
    let outcome = interrupt::run_parallel(py, || run.family(member, &values))?;
    let results = outcome.value.map_err(|e| errors::engine(&what, e))?;
    let branch = |b| of_model(b, &model);
    if let Some(signal) = outcome.interrupted {
        let partial: Vec<Branch> = results
            .into_iter()
            .filter_map(Result::ok)
            .map(|b| branch(after_ctrl_c(b)))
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
#[pyo3(signature = (model, param, *, min, max, set=None, start=None, r#box=None, scale=1.0, samples=20, guesses=40, seed=1, merge_tolerance=0.1, free_newton=true, batch=2, threads=None, ds=None, ds_max=None, ds_min=None, max_steps=None, tolerance=None, residual_tolerance=None))]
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
    tolerance: Option<f64>,
    residual_tolerance: Option<f64>,
) -> PyResult<Vec<Branch>> {
    let model = model_of(model)?;
    let sets = args::numbers(set, "set")?;
    let starts = args::numbers(start, "start")?;
    check_finite(&[("min", Some(min)), ("max", Some(max))])?;
    check_finite_entries(&sets)?;
    check_finite_entries(&starts)?;
    let mut run = Explore::new(model.problem.as_ref(), param, min, max)
        .scale(scale)
        .samples(samples)
        .guesses(guesses)
        .seed(seed)
        .merge_tolerance(merge_tolerance)
        .free_parameter(free_newton)
        .batch(batch);
    for (name, value) in &sets {
        run = run.set(name, *value);
    }
    for (name, value) in &starts {
        run = run.start(name, *value);
    }
    for (name, (low, high)) in r#box.unwrap_or_default() {
        check_finite(&[
            (&format!("box {name} low"), Some(low)),
            (&format!("box {name} high"), Some(high)),
        ])?;
        run = run.guess_box(&name, low, high);
    }
    if let Some(threads) = threads {
        run = run.threads(threads);
    }
    let steps = Steps {
        min: None,
        max: None,
        direction: Direction::Both,
        ds,
        ds_max,
        ds_min,
        max_steps,
        tolerance,
        residual_tolerance,
        outputs: Vec::new(),
        stop_at: Vec::new(),
    };
    let run = with_step_control!(run, steps);
    let outcome = interrupt::run_parallel(py, || run.run())?;
    let what = format!("cannot explore '{}' in {param}", model.info().name);
    let exploration = outcome.value.map_err(|e| errors::engine(&what, e))?;
    let curves = exploration
        .curves
        .into_iter()
        .map(|c| of_model(after_ctrl_c(c.branch), &model));
    match outcome.interrupted {
        Some(signal) => Err(interrupted(
            py,
            signal,
            Some(curves.collect::<Vec<_>>().into_pyobject(py)?.into_any()),
        )),
        None => Ok(curves.collect()),
    }
}

/// Seconds of each of `repeat` runs of the engine's [`Equilibria`] builder on `model` in
/// `param` over `[min, max]` from Rust, with the defaults of `continuation` otherwise,
/// on the calling thread: the reference of the call-overhead bench
/// (`python/bench/overhead.py`). Each time ends when the branch has been dropped, as the
/// bench's Python calls end when their unused `Branch` has been freed.
#[pyfunction]
pub fn _bench_engine(
    py: Python<'_>,
    model: Model,
    param: &str,
    min: f64,
    max: f64,
    repeat: usize,
) -> PyResult<Vec<f64>> {
    let run = Equilibria::new(model.problem.as_ref(), param).bounds(min, max);
    py.detach(|| {
        (0..repeat)
            .map(|_| {
                let started = std::time::Instant::now();
                drop(run.run()?);
                Ok(started.elapsed().as_secs_f64())
            })
            .collect::<Result<Vec<f64>, _>>()
    })
    .map_err(|e| errors::engine("cannot run the bench", e))
}
