//! Errors that prevent a run from starting. A run that starts always returns a branch,
//! with the reason it stopped in its termination record.

/// Why a continuation could not start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ContinuationError {
    /// A vector has the wrong length.
    #[error("{what} has {found} entries, expected {expected}")]
    Dimension {
        /// Which vector.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A parameter, start value or setting is not usable.
    #[error("{0}")]
    InvalidInput(String),
    /// Newton's method did not reach an equilibrium from the start guess.
    #[error(
        "Newton's method did not converge to an equilibrium from the start guess \
         ({iterations} iterations, residual |f| = {residual:.3e}); give a better guess \
         with --start VAR=VALUE or another parameter value"
    )]
    StartNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Final residual max-norm.
        residual: f64,
    },
    /// The Jacobian at the start is singular in every direction (no tangent).
    #[error("the Jacobian at the start point has rank below n: no unique tangent direction")]
    SingularStart,
}
