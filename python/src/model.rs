//! `bifurcar.Model`: a system `x' = f(x, p)` from a model file, model text, Python dicts of
//! text equations or the built-in list. Equations are compiled once by the model crate;
//! no Python code runs per evaluation.

use std::path::Path;
use std::sync::Arc;

use continuation::{ContinuationError, DynProblem, Parameter, Problem, ProblemInfo, Scalar};
use model::{compile, is_identifier, is_reserved, ModelProblem, Program};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::errors::{self, ModelError};

/// A system of ODEs `x' = f(x, p)` with named variables and parameters.
///
/// Make one with `Model.from_toml(path_or_text)`, `Model(equations={...}, parameters={...})`
/// or `bifurcar.problem(name)`.
#[pyclass(module = "bifurcar", frozen, from_py_object)]
#[derive(Clone)]
pub struct Model {
    /// The compiled problem, shared with the runs and branches made from it.
    pub problem: Arc<dyn DynProblem>,
    /// How to make it again in another process (pickling, for Dask workers).
    pub recipe: Recipe,
}

/// The source a model was made from, enough to compile it again elsewhere.
#[derive(Clone)]
pub enum Recipe {
    /// A built-in problem by name.
    Builtin(String),
    /// Model-file text with the file name for errors and the default problem name.
    Toml {
        text: String,
        file: String,
        default_name: String,
    },
    /// Text equations from Python dicts (the arguments of `Model(...)`).
    Equations {
        equations: Vec<(String, String)>,
        parameters: Vec<(String, f64)>,
        derived: Vec<(String, String)>,
        start: Vec<(String, f64)>,
        name: String,
        description: Option<String>,
    },
}

impl Model {
    /// The problem's names and defaults.
    pub fn info(&self) -> &ProblemInfo {
        self.problem.info()
    }
}

/// A model written as Python dicts of text equations.
struct DictModel {
    info: ProblemInfo,
    rhs: Program,
    derived: Program,
}

impl Problem for DictModel {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    #[inline]
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs.eval(x, p, f);
    }

    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.derived.eval(x, p, out);
    }
}

/// Checks that `name` can name a variable, parameter or derived quantity of `model`
/// and is not used yet.
fn check_name(names: &mut Vec<String>, name: &str, model: &str) -> PyResult<()> {
    if !is_identifier(name) {
        return Err(ModelError::new_err(format!(
            "{model}: '{name}' is not a valid name (a letter or '_', then letters, digits or '_')"
        )));
    }
    if is_reserved(name) {
        return Err(ModelError::new_err(format!(
            "{model}: '{name}' is a function or constant of the expression language; choose another name"
        )));
    }
    if names.iter().any(|n| n == name) {
        return Err(ModelError::new_err(format!(
            "{model}: name '{name}' is used twice"
        )));
    }
    names.push(name.to_owned());
    Ok(())
}

/// Compiles the expressions of `entries` (named in errors as `table 'name'`) over the
/// inputs `inputs`.
fn compile_all(
    model: &str,
    table: &str,
    entries: &[(String, String)],
    inputs: &[String],
) -> PyResult<Program> {
    let sources: Vec<&str> = entries.iter().map(|(_, s)| s.as_str()).collect();
    compile(&sources, inputs).map_err(|(i, e)| {
        let column = sources[i][..e.offset.min(sources[i].len())].chars().count() + 1;
        ModelError::new_err(format!(
            "{model}: {table} '{}', column {column}: {}",
            entries[i].0, e.message
        ))
    })
}

/// The problem's default parameters with `sets` applied (finite values only).
fn parameters(info: &ProblemInfo, sets: &[(String, f64)]) -> PyResult<Vec<f64>> {
    let mut params = info.default_parameters();
    for (name, value) in sets {
        let Some(i) = info.parameter_index(name) else {
            let unknown = ContinuationError::UnknownParameter {
                problem: info.name.clone(),
                name: name.clone(),
                known: info.parameters.iter().map(|p| p.name.clone()).collect(),
            };
            return Err(errors::engine("", unknown));
        };
        params[i] = finite(*value, name)?;
    }
    Ok(params)
}

/// A finite number, or an error naming it.
pub fn finite(value: f64, what: &str) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(errors::input(format!(
            "{what} = {value} is not a finite number"
        )))
    }
}

impl Model {
    /// Compiles model-file text (`file` names it in errors).
    fn from_toml_text(text: String, file: String, default_name: String) -> PyResult<Model> {
        let problem = ModelProblem::parse(&text, &file, &default_name)
            .map_err(|e| ModelError::new_err(e.to_string()))?;
        Ok(Model {
            problem: Arc::new(problem),
            recipe: Recipe::Toml {
                text,
                file,
                default_name,
            },
        })
    }

    /// Compiles text equations with their parameters, derived quantities and start.
    fn from_equations(
        equations: Vec<(String, String)>,
        parameters: Vec<(String, f64)>,
        derived: Vec<(String, String)>,
        start: Vec<(String, f64)>,
        name: &str,
        description: Option<String>,
    ) -> PyResult<Model> {
        let what = format!("model '{name}'");
        if equations.is_empty() {
            return Err(ModelError::new_err(format!(
                "{what}: no equations: a model needs at least one variable"
            )));
        }
        let mut names = Vec::new();
        let variables: Vec<String> = equations.iter().map(|(v, _)| v.clone()).collect();
        for v in &variables {
            check_name(&mut names, v, &what)?;
        }
        let mut params = Vec::new();
        for (p, value) in &parameters {
            check_name(&mut names, p, &what)?;
            let value = finite(*value, &format!("{what}: parameter '{p}'"))?;
            params.push(Parameter::new(p, value, "model parameter"));
        }
        let mut inputs = variables.clone();
        inputs.extend(params.iter().map(|p| p.name.clone()));
        let rhs = compile_all(&what, "equation", &equations, &inputs)?;
        for (d, _) in &derived {
            check_name(&mut names, d, &what)?;
        }
        let derived_program = compile_all(&what, "derived quantity", &derived, &inputs)?;
        let mut x0 = vec![0.0; variables.len()];
        for (v, value) in &start {
            let Some(i) = variables.iter().position(|n| n == v) else {
                return Err(ModelError::new_err(format!(
                    "{what}: start value for '{v}', which is not a variable; variables: {}",
                    variables.join(", ")
                )));
            };
            x0[i] = finite(*value, &format!("{what}: start value of '{v}'"))?;
        }
        let info = ProblemInfo {
            name: name.to_owned(),
            description: description
                .clone()
                .unwrap_or_else(|| "model from Python equations".into()),
            variables,
            parameters: params,
            derived: derived.iter().map(|(d, _)| d.clone()).collect(),
            start: x0,
        };
        Ok(Model {
            problem: Arc::new(DictModel {
                info,
                rhs,
                derived: derived_program,
            }),
            recipe: Recipe::Equations {
                equations,
                parameters,
                derived,
                start,
                name: name.to_owned(),
                description,
            },
        })
    }
}

#[pymethods]
impl Model {
    /// A model from text equations: `equations` maps each state variable to its right-hand
    /// side (in the order of the variables), `parameters` each parameter to its default
    /// value, `derived` output quantities to their expressions, `start` variables to their
    /// initial guess (missing ones are 0). The expression language is the model files'.
    #[new]
    #[pyo3(signature = (equations, parameters=None, *, derived=None, start=None, name="model", description=None))]
    fn new(
        equations: &Bound<'_, PyDict>,
        parameters: Option<&Bound<'_, PyDict>>,
        derived: Option<&Bound<'_, PyDict>>,
        start: Option<&Bound<'_, PyDict>>,
        name: &str,
        description: Option<String>,
    ) -> PyResult<Model> {
        Model::from_equations(
            args::texts(Some(equations), "equations")?,
            args::numbers(parameters, "parameters")?,
            args::texts(derived, "derived")?,
            args::numbers(start, "start")?,
            name,
            description,
        )
    }

    /// A model from a model file (a path ending in `.toml`, or an existing file) or from
    /// model-file text. Errors give the line and column.
    #[staticmethod]
    fn from_toml(path_or_text: &str) -> PyResult<Model> {
        let path = Path::new(path_or_text);
        let looks_like_path =
            !path_or_text.contains('\n') && (path_or_text.ends_with(".toml") || path.is_file());
        if !looks_like_path {
            return Model::from_toml_text(path_or_text.to_owned(), "<text>".into(), "model".into());
        }
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new_err(format!("{file}: {e}")))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model".into());
        Model::from_toml_text(text, file, stem)
    }

    /// Pickling: the recipe, compiled again on unpickling.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let module = py.import("bifurcar._bifurcar")?;
        let made = match &self.recipe {
            Recipe::Builtin(name) => (module.getattr("problem")?, (name,)).into_pyobject(py)?,
            Recipe::Toml {
                text,
                file,
                default_name,
            } => (
                module.getattr("Model")?.getattr("_from_toml_text")?,
                (text, file, default_name),
            )
                .into_pyobject(py)?,
            Recipe::Equations {
                equations,
                parameters,
                derived,
                start,
                name,
                description,
            } => (
                module.getattr("Model")?.getattr("_from_equations")?,
                (
                    equations.clone(),
                    parameters.clone(),
                    derived.clone(),
                    start.clone(),
                    name,
                    description.clone(),
                ),
            )
                .into_pyobject(py)?,
        };
        Ok(made.into_any())
    }

    /// Unpickling of a model-file model.
    #[staticmethod]
    fn _from_toml_text(text: String, file: String, default_name: String) -> PyResult<Model> {
        Model::from_toml_text(text, file, default_name)
    }

    /// Unpickling of a model of text equations.
    #[staticmethod]
    fn _from_equations(
        equations: Vec<(String, String)>,
        parameters: Vec<(String, f64)>,
        derived: Vec<(String, String)>,
        start: Vec<(String, f64)>,
        name: &str,
        description: Option<String>,
    ) -> PyResult<Model> {
        Model::from_equations(equations, parameters, derived, start, name, description)
    }

    /// The problem's name.
    #[getter]
    fn name(&self) -> String {
        self.info().name.clone()
    }

    /// Its description (equations, source).
    #[getter]
    fn description(&self) -> String {
        self.info().description.clone()
    }

    /// State variable names, in order.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.info().variables.clone()
    }

    /// Parameter names with their default values, in order.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for p in &self.info().parameters {
            dict.set_item(&p.name, p.default)?;
        }
        Ok(dict)
    }

    /// Derived output quantity names, in order.
    #[getter]
    fn derived(&self) -> Vec<String> {
        self.info().derived.clone()
    }

    /// The default start guess of the state, by variable name.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (v, x) in self.info().variables.iter().zip(&self.info().start) {
            dict.set_item(v, x)?;
        }
        Ok(dict)
    }

    /// The right-hand side `f(x, p)` at the state `x` (by variable order) and the
    /// default parameters with `set` applied.
    #[pyo3(signature = (x, *, set=None))]
    fn rhs(&self, x: Vec<f64>, set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<f64>> {
        let info = self.info();
        if x.len() != info.dim() {
            return Err(errors::input(format!(
                "x has {} entries, problem '{}' has {} variables ({})",
                x.len(),
                info.name,
                info.dim(),
                info.variables.join(", ")
            )));
        }
        let p = parameters(info, &args::numbers(set, "set")?)?;
        let mut f = vec![0.0; info.dim()];
        self.problem.rhs_f64(&x, &p, &mut f);
        Ok(f)
    }

    fn __repr__(&self) -> String {
        let info = self.info();
        format!(
            "Model('{}', variables=[{}], parameters=[{}])",
            info.name,
            info.variables.join(", "),
            info.parameters
                .iter()
                .map(|p| format!("{}={}", p.name, p.default))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}

/// The built-in problem called `name` (see `problems()`).
#[pyfunction]
pub fn problem(name: &str) -> PyResult<Model> {
    let problem = registry::find(name).map_err(errors::registry)?;
    Ok(Model {
        problem: Arc::from(problem),
        recipe: Recipe::Builtin(name.to_owned()),
    })
}

/// The names of the built-in problems, in listing order.
#[pyfunction]
pub fn problems() -> Vec<String> {
    registry::builtin()
        .iter()
        .map(|p| p.info().name.clone())
        .collect()
}
