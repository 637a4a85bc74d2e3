//! bifurcar's continuation engine: pseudo-arclength continuation of equilibria of
//! `x' = f(x, p)` in one parameter, with stability, detection and precise location of
//! folds (LP), branch points (BP), Hopf points (H) and neutral saddles (NSE), and
//! normal-form coefficients; fold and Hopf curves in two parameters with their codim-2
//! points (`codim2`), branch switching (`switching`), parallel families (`family`), the
//! search for every branch by deflated Newton (`deflation`, `explore`) and periodic orbits
//! by orthogonal collocation (`cycles`). It knows nothing about any particular system.

pub mod branch;
pub mod codim2;
pub mod corrector;
pub mod cycles;
pub mod deflation;
pub mod equilibria;
pub mod error;
pub mod eval;
pub mod events;
pub mod explore;
pub mod family;
pub mod fold;
pub mod linalg;
pub mod normal_form;
pub mod problem;
pub mod settings;
mod stepsize;
pub mod switching;
pub mod termination;
pub mod tracer;

pub use branch::{Branch, NamedValues, Point, Profile, SpecialKind, SpecialPoint, Termination};
pub use codim2::{continue_fold_curve, continue_hopf_curve};
pub use cycles::{
    continue_cycles, continue_period_doubled, CycleSettings, HopfPoint, PeriodDoublingPoint,
};
pub use equilibria::{continue_branch, continue_branch_from};
pub use error::ContinuationError;
pub use family::continue_family;
pub use problem::{DynProblem, Parameter, Problem, ProblemInfo, Scalar};
pub use settings::{Detect, Direction, Settings};
pub use switching::switch_branch;
