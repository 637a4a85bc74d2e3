//! bifurcar's continuation engine: pseudo-arclength continuation of equilibria of
//! `x' = f(x, p)` in one parameter, with stability, detection and precise location of
//! folds (LP), branch points (BP), Hopf points (H) and neutral saddles (NSE), and
//! normal-form coefficients. It knows nothing about any particular system.

pub mod branch;
pub mod problem;

pub use branch::{Branch, NamedValues, Point, SpecialKind, SpecialPoint, Termination};
pub use problem::{DynProblem, Parameter, Problem, ProblemInfo, Scalar};
