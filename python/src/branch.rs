//! `bifurcar.Branch` and `bifurcar.SpecialPoint`: a computed branch with numpy arrays by
//! quantity name, its special points, and the branch file (`bifurcar.branch/1`) written by
//! the engine's own writer.

use std::path::PathBuf;
use std::sync::Arc;

use continuation::{Branch as EngineBranch, NamedValues, SpecialPoint as EnginePoint};
use numpy::ndarray::Array2;
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors;
use crate::model::Model;

/// A branch: the points of a continuation run in order, its special points and the reason
/// it stopped. `br["name"]` is a numpy array of a variable, derived quantity, `period` or
/// parameter over the points.
#[pyclass(module = "bifurcar", frozen, from_py_object)]
#[derive(Clone)]
pub struct Branch {
    /// The engine's branch.
    pub branch: Arc<EngineBranch>,
    /// The model it belongs to, when known (runs from Python, built-in problems).
    pub model: Option<Model>,
}

impl Branch {
    /// A branch of `model` (if known).
    pub fn new(branch: EngineBranch, model: Option<Model>) -> Self {
        Branch {
            branch: Arc::new(branch),
            model,
        }
    }

    /// The quantity names `br[name]` accepts, in order: variables, derived quantities,
    /// `period` on a cycle branch, then the parameters.
    fn quantity_names(&self) -> Vec<String> {
        let b = &self.branch;
        let mut names: Vec<String> = b.variables.iter().chain(&b.derived).cloned().collect();
        if b.points.first().is_some_and(|p| p.period.is_some()) {
            names.push("period".into());
        }
        for (name, _) in &b.parameters.0 {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        names
    }
}

/// Named values as a Python dict.
fn dict<'py>(py: Python<'py>, values: &NamedValues) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, value) in &values.0 {
        d.set_item(name, value)?;
    }
    Ok(d)
}

/// `[re, im]` pairs as rows of a complex array, shorter rows padded with NaN.
fn complex_rows<'py>(py: Python<'py>, rows: &[&[[f64; 2]]]) -> Bound<'py, PyArray2<Complex64>> {
    let width = rows.iter().map(|r| r.len()).max().unwrap_or(0);
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let mut array = Array2::from_elem((rows.len(), width), nan);
    for (i, row) in rows.iter().enumerate() {
        for (j, z) in row.iter().enumerate() {
            array[[i, j]] = Complex64::new(z[0], z[1]);
        }
    }
    array.into_pyarray(py)
}

/// `[re, im]` pairs as a complex array.
fn complex<'py>(py: Python<'py>, values: &[[f64; 2]]) -> Bound<'py, PyArray1<Complex64>> {
    PyArray1::from_iter(py, values.iter().map(|z| Complex64::new(z[0], z[1])))
}

/// A serde_json value as the Python object `json.loads` would give.
fn json_value<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None) => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_value(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, v) in map {
                d.set_item(k, json_value(py, v)?)?;
            }
            d.into_any()
        }
    })
}

#[pymethods]
impl Branch {
    /// The values of a variable, derived quantity, `period` or parameter over the points,
    /// as a float array.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let b = &self.branch;
        let values: Option<Vec<f64>> = b.points.iter().map(|p| b.quantity(p, name)).collect();
        match values {
            Some(v) if !v.is_empty() || self.quantity_names().iter().any(|n| n == name) => {
                Ok(PyArray1::from_vec(py, v))
            }
            _ => Err(PyKeyError::new_err(format!(
                "the branch of '{}' has no quantity '{name}'; it has: {}",
                b.problem,
                self.quantity_names().join(", ")
            ))),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        self.quantity_names().iter().any(|n| n == name)
    }

    fn __len__(&self) -> usize {
        self.branch.points.len()
    }

    fn __repr__(&self) -> String {
        let b = &self.branch;
        format!(
            "Branch('{}' in {}, {} points, special points [{}], stopped: {})",
            b.problem,
            b.continuation_parameter,
            b.points.len(),
            b.special_points
                .iter()
                .map(|s| s.label.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            b.termination.reason
        )
    }

    /// The names `br[name]` accepts.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.quantity_names()
    }

    /// The problem's name.
    #[getter]
    fn problem(&self) -> String {
        self.branch.problem.clone()
    }

    /// The model the branch belongs to, when known (else None: give `model=` to continue
    /// from its special points).
    #[getter]
    fn model(&self) -> Option<Model> {
        self.model.clone()
    }

    /// State variable names.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.branch.variables.clone()
    }

    /// Derived quantity names.
    #[getter]
    fn derived(&self) -> Vec<String> {
        self.branch.derived.clone()
    }

    /// Every parameter's value at the start of the run.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(py, &self.branch.parameters)
    }

    /// The (first) continuation parameter.
    #[getter]
    fn continuation_parameter(&self) -> String {
        self.branch.continuation_parameter.clone()
    }

    /// Both continuation parameters of a fold or Hopf curve, else None.
    #[getter]
    fn continuation_parameters(&self) -> Option<Vec<String>> {
        self.branch.continuation_parameters.clone()
    }

    /// The (first) continuation parameter's value at every point.
    #[getter]
    fn parameter<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.branch.points.iter().map(|p| p.parameter))
    }

    /// Whether each point is stable.
    #[getter]
    fn stable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.branch.points.iter().map(|p| p.stable))
    }

    /// Number of unstable eigenvalues (or multipliers) at each point.
    #[getter]
    fn unstable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_iter(py, self.branch.points.iter().map(|p| p.unstable as i64))
    }

    /// Eigenvalues of the Jacobian at each point, one row per point (complex; rows
    /// shorter than the widest are padded with NaN).
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Complex64>> {
        let rows: Vec<&[[f64; 2]]> = self
            .branch
            .points
            .iter()
            .map(|p| &p.eigenvalues[..])
            .collect();
        complex_rows(py, &rows)
    }

    /// Floquet multipliers of each cycle, one row per point (empty rows on equilibria).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<Complex64>> {
        let rows: Vec<&[[f64; 2]]> = self
            .branch
            .points
            .iter()
            .map(|p| &p.multipliers[..])
            .collect();
        complex_rows(py, &rows)
    }

    /// The special points, in branch order.
    #[getter]
    fn special_points(&self) -> Vec<SpecialPoint> {
        self.branch
            .special_points
            .iter()
            .map(|point| SpecialPoint {
                point: point.clone(),
                branch: self.branch.clone(),
            })
            .collect()
    }

    /// The special point called `label` (`LP1`, `H1`, ...).
    fn special_point(&self, label: &str) -> PyResult<SpecialPoint> {
        match self.branch.special_points.iter().find(|s| s.label == label) {
            Some(point) => Ok(SpecialPoint {
                point: point.clone(),
                branch: self.branch.clone(),
            }),
            None => Err(PyKeyError::new_err(format!(
                "no special point '{label}'; the branch has: {}",
                labels(&self.branch)
            ))),
        }
    }

    /// Why the run stopped.
    #[getter]
    fn termination(&self) -> String {
        self.branch.termination.reason.clone()
    }

    /// Number of accepted continuation steps.
    #[getter]
    fn steps(&self) -> usize {
        self.branch.termination.steps
    }

    /// The settings the run used, as in the branch file.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_value(py, &self.branch.settings)
    }

    /// Pickling: the branch file text and the model, read again on unpickling.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.branch
            .check_finite("<pickle>")
            .map_err(errors::branch_file)?;
        let loads = py.import("bifurcar._bifurcar")?.getattr("loads")?;
        let model = self.model();
        Ok((loads, (self.branch.to_json(), model))
            .into_pyobject(py)?
            .into_any())
    }

    /// A pandas DataFrame: one row per point, a column per quantity, `stable` and
    /// `unstable` (needs pandas).
    fn to_pandas<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        extras(slf.py())?.call_method1("to_pandas", (slf,))
    }

    /// Draws `y` against `x` (default: the continuation parameter and the first derived
    /// quantity or variable) on matplotlib axes `ax` (default: the current ones), stable
    /// parts solid, unstable dashed, special points marked and labelled; returns the axes.
    #[pyo3(signature = (x=None, y=None, ax=None, **style))]
    fn plot<'py>(
        slf: &Bound<'py, Self>,
        x: Option<&str>,
        y: Option<&str>,
        ax: Option<Bound<'py, PyAny>>,
        style: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        extras(slf.py())?.call_method("plot", (slf, x, y, ax), style)
    }

    /// The branch file text (`bifurcar.branch/1`); with `path`, writes it there atomically
    /// (the same bytes as the command line's `--out`) and returns None.
    #[pyo3(signature = (path=None))]
    fn to_json(&self, path: Option<PathBuf>) -> PyResult<Option<String>> {
        match path {
            Some(path) => {
                self.branch.write(&path).map_err(errors::branch_file)?;
                Ok(None)
            }
            None => {
                self.branch
                    .check_finite("<string>")
                    .map_err(errors::branch_file)?;
                Ok(Some(self.branch.to_json()))
            }
        }
    }
}

impl Branch {
    /// The branch of `branch`'s problem, `model` when given (checked against the name),
    /// else the built-in problem of that name if there is one.
    fn with_model(branch: EngineBranch, model: Option<Model>, origin: &str) -> PyResult<Branch> {
        let problem = match model {
            Some(model) => {
                if model.info().name != branch.problem {
                    return Err(errors::input(format!(
                        "{origin}: the branch comes from problem '{}', but the model is '{}'",
                        branch.problem,
                        model.info().name
                    )));
                }
                Some(model)
            }
            None => crate::model::problem(&branch.problem).ok(),
        };
        Ok(Branch::new(branch, problem))
    }
}

/// The pure-Python helpers of the package (pandas and matplotlib conveniences).
fn extras(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("bifurcar._extras")
}

/// The labels of a branch's special points, or `none`.
fn labels(branch: &EngineBranch) -> String {
    if branch.special_points.is_empty() {
        "none".into()
    } else {
        branch
            .special_points
            .iter()
            .map(|s| s.label.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A located special point of a branch: `label`, `kind`, `parameter`, the state and
/// derived values, normal-form coefficients, eigenvalues.
#[pyclass(module = "bifurcar", frozen)]
pub struct SpecialPoint {
    point: EnginePoint,
    branch: Arc<EngineBranch>,
}

#[pymethods]
impl SpecialPoint {
    /// Label in branch order, per kind: `LP1`, `H1`, ...
    #[getter]
    fn label(&self) -> String {
        self.point.label.clone()
    }

    /// Kind code: `LP`, `H`, `BP`, `NSE`, `CP`, `BT`, `ZH`, `GH`, `HH`, `LPC`, `PD`, `NS`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.point.kind.code()
    }

    /// Index of the nearest computed point before it.
    #[getter]
    fn index(&self) -> usize {
        self.point.index
    }

    /// The (first) continuation parameter's value.
    #[getter]
    fn parameter(&self) -> f64 {
        self.point.parameter
    }

    /// Every parameter at the point: the branch's fixed values with the continuation
    /// parameter(s) at the point.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = dict(py, &self.branch.parameters)?;
        match &self.point.parameters {
            Some(both) => {
                for (name, value) in &both.0 {
                    d.set_item(name, value)?;
                }
            }
            None => d.set_item(&self.branch.continuation_parameter, self.point.parameter)?,
        }
        Ok(d)
    }

    /// The state by variable name.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(
            py,
            &NamedValues::from_names(&self.branch.variables, &self.point.x),
        )
    }

    /// Derived quantities by name.
    #[getter]
    fn derived<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(py, &self.point.derived)
    }

    /// Normal-form coefficients by name: `a` at a fold, `l1` at a Hopf point, ...
    #[getter]
    fn normal_form<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dict(py, &self.point.normal_form)
    }

    /// Angular frequency at a Hopf point, else None.
    #[getter]
    fn frequency(&self) -> Option<f64> {
        self.point.frequency
    }

    /// Period of a cycle, else None.
    #[getter]
    fn period(&self) -> Option<f64> {
        self.point.period
    }

    /// Residual of the defining system at the located point.
    #[getter]
    fn residual(&self) -> f64 {
        self.point.residual
    }

    /// Eigenvalues of the Jacobian at the point.
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex(py, &self.point.eigenvalues)
    }

    /// Floquet multipliers (cycle branches).
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex(py, &self.point.multipliers)
    }

    /// A variable, derived quantity, `period` or parameter at the point.
    fn __getitem__(&self, name: &str) -> PyResult<f64> {
        let b = &self.branch;
        if let Some(i) = b.variables.iter().position(|v| v == name) {
            return Ok(self.point.x[i]);
        }
        let value = self
            .point
            .derived
            .get(name)
            .or_else(|| (name == "period").then_some(self.point.period).flatten())
            .or_else(|| self.point.parameters.as_ref().and_then(|p| p.get(name)))
            .or_else(|| (name == b.continuation_parameter).then_some(self.point.parameter))
            .or_else(|| b.parameters.get(name));
        value.ok_or_else(|| {
            PyKeyError::new_err(format!(
                "special point {} has no quantity '{name}'",
                self.point.label
            ))
        })
    }

    fn __repr__(&self) -> String {
        let p = &self.point;
        let mut text = format!(
            "SpecialPoint({}, {}={}",
            p.label, self.branch.continuation_parameter, p.parameter
        );
        for (name, value) in &p.normal_form.0 {
            text.push_str(&format!(", {name}={value:e}"));
        }
        if let Some(omega) = p.frequency {
            text.push_str(&format!(", omega={omega}"));
        }
        text + ")"
    }
}

/// Reads a branch file (`bifurcar.branch/1`). Its problem is looked up among the built-in
/// ones, or is `model` (checked against the file's problem name).
#[pyfunction]
#[pyo3(signature = (path, *, model=None))]
pub fn load(path: PathBuf, model: Option<Model>) -> PyResult<Branch> {
    let branch = EngineBranch::read(&path).map_err(errors::branch_file)?;
    Branch::with_model(branch, model, &path.display().to_string())
}

/// A branch from branch-file text (what `Branch.to_json()` returns); the problem as for
/// `load`.
#[pyfunction]
#[pyo3(signature = (text, model=None))]
pub fn loads(text: &str, model: Option<Model>) -> PyResult<Branch> {
    let branch = EngineBranch::from_json(text, "<string>").map_err(errors::branch_file)?;
    Branch::with_model(branch, model, "<string>")
}
