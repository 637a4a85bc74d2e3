//! The native module `bifurcar._bifurcar` of the Python package: models, runs and
//! branches over the engine's public entry points. The pure-Python package `bifurcar`
//! re-exports it and adds the optional conveniences (pandas, matplotlib, Dask).

mod args;
mod branch;
mod errors;
mod interrupt;
mod model;
mod runs;

use pyo3::prelude::*;

/// bifurcar's engine from Python.
#[pymodule]
fn _bifurcar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<branch::Branch>()?;
    m.add_class::<branch::SpecialPoint>()?;
    m.add_function(wrap_pyfunction!(model::problem, m)?)?;
    m.add_function(wrap_pyfunction!(model::problems, m)?)?;
    m.add_function(wrap_pyfunction!(branch::load, m)?)?;
    m.add_function(wrap_pyfunction!(branch::loads, m)?)?;
    m.add_function(wrap_pyfunction!(runs::continue_run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::continue_family_run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::explore_range, m)?)?;
    m.add_function(wrap_pyfunction!(runs::_bench_engine, m)?)?;
    errors::register(m)?;
    Ok(())
}
