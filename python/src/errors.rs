//! The exceptions of the Python package and the mapping of engine errors onto them. The
//! messages are the command line's (`error: ...` without the prefix).

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

create_exception!(
    bifurcar,
    BifurcarError,
    PyException,
    "Base class of every error bifurcar raises."
);
create_exception!(
    bifurcar,
    ModelError,
    BifurcarError,
    "A model (file, text or equations) does not read or compile; the message gives the place."
);
create_exception!(
    bifurcar,
    InputError,
    BifurcarError,
    "An unknown name or an unusable value in the arguments of a call."
);
create_exception!(
    bifurcar,
    StartError,
    BifurcarError,
    "A run could not start, e.g. Newton's method found no equilibrium from the start guess."
);
create_exception!(
    bifurcar,
    BranchFileError,
    BifurcarError,
    "A branch file could not be read or written."
);
create_exception!(
    bifurcar,
    Interrupted,
    PyKeyboardInterrupt,
    "Ctrl-C ended a run; `branch` holds the points computed before it (or None)."
);

/// An [`InputError`] with `message`.
pub fn input(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}

/// The Python exception of an engine error that stopped a run from starting, with the
/// command line's message. `what` is the command line's context of a run that the engine
/// refused (`cannot start the continuation of 'duffing' in sigma`); a name that does not
/// resolve is reported without it, as the command line resolves names before the run.
///
/// Unusable input (names, values, settings, a special point that cannot start the run) is
/// an [`InputError`]; a start the numerics could not make (Newton did not converge, a
/// singular start, a branch point that is none) a [`StartError`]; anything else (the
/// thread pool, variants added to the engine later) a [`BifurcarError`].
pub fn engine(what: &str, error: continuation::ContinuationError) -> PyErr {
    use continuation::ContinuationError as E;
    let message = match &error {
        E::UnknownParameter { .. }
        | E::UnknownVariable { .. }
        | E::UnknownQuantity { .. }
        | E::UnknownLabel { .. }
        | E::UnknownSetting { .. } => error.to_string(),
        _ => format!("{what}: {error}"),
    };
    match error {
        E::Dimension { .. }
        | E::InvalidValue { .. }
        | E::StartOutsideBounds { .. }
        | E::OneDirectionOnly { .. }
        | E::NoHopfPoints { .. }
        | E::NotHopf { .. }
        | E::NotPeriodDoubling { .. }
        | E::InconsistentProfile { .. }
        | E::UnknownParameter { .. }
        | E::ParameterIndex { .. }
        | E::ParametersRejected { .. }
        | E::UnknownVariable { .. }
        | E::UnknownQuantity { .. }
        | E::UnknownLabel { .. }
        | E::WrongPointKind { .. }
        | E::MissingFrequency { .. }
        | E::MissingPeriod { .. }
        | E::MissingProfile { .. }
        | E::WrongParameter { .. }
        | E::ProblemMismatch { .. }
        | E::VariablesMismatch { .. }
        | E::TooFewPoints { .. }
        | E::SameParameter { .. }
        | E::SetAndVaried { .. }
        | E::UnknownSetting { .. }
        | E::InvalidSetting { .. }
        | E::NonFinite { .. }
        | E::EmptyRange { .. }
        | E::NoStateVariables { .. }
        | E::DuplicateName { .. }
        | E::OutputNotContinued { .. }
        | E::NoSparsityPattern { .. }
        | E::NotForced { .. }
        | E::Forced { .. }
        | E::InvalidForcingPeriod { .. } => InputError::new_err(message),
        E::StartNotConverged { .. }
        | E::StartSingularJacobian { .. }
        | E::SingularStart
        | E::BranchPointFullRank { .. }
        | E::BranchPointDegenerate { .. }
        | E::TangentOffBranch { .. }
        | E::NoDirection { .. }
        | E::DecompositionFailed { .. }
        | E::StartIntegration { .. }
        | E::ForcedStartNotConverged { .. }
        | E::ForcedOrbitNotConverged { .. } => StartError::new_err(message),
        _ => BifurcarError::new_err(message),
    }
}

/// The Python exception of a problem that could not be found or compiled.
pub fn registry(error: registry::RegistryError) -> PyErr {
    match error {
        registry::RegistryError::Model(e) => ModelError::new_err(e.to_string()),
        other => InputError::new_err(other.to_string()),
    }
}

/// The Python exception of a branch file that could not be read or written.
pub fn branch_file(error: continuation::branch::BranchFileError) -> PyErr {
    BranchFileError::new_err(error.to_string())
}

/// Adds the exception types to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("BifurcarError", py.get_type::<BifurcarError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("StartError", py.get_type::<StartError>())?;
    m.add("BranchFileError", py.get_type::<BranchFileError>())?;
    m.add("Interrupted", py.get_type::<Interrupted>())?;
    Ok(())
}
