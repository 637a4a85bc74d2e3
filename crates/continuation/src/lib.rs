//! bifurcar's continuation engine: pseudo-arclength continuation of equilibria of
//! `x' = f(x, p)` in one parameter, with stability, detection and precise location of
//! folds (LP), branch points (BP), Hopf points (H) and neutral saddles (NSE), and
//! normal-form coefficients; fold and Hopf curves in two parameters with their codim-2
//! points (`codim2`), branch switching (`switching`), parallel families (`family`), the
//! search for every branch by deflated Newton (`deflation`, `explore`), periodic orbits
//! by orthogonal collocation (`cycles`) and the periodic responses of forced systems
//! (`forced`). It knows nothing about any particular system.
//!
//! The library API ([`api`]) sets runs up by name. A problem written in Rust, continued
//! in one parameter, with its folds printed:
//!
//! ```
//! use continuation::{Direction, Equilibria, Problem, ProblemInfo, Scalar, SpecialKind};
//!
//! /// `x' = mu + lambda x - x^3`, the cusp normal form.
//! struct Cusp(ProblemInfo);
//!
//! impl Problem for Cusp {
//!     fn info(&self) -> &ProblemInfo {
//!         &self.0
//!     }
//!     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
//!         f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
//!     }
//! }
//!
//! let cusp = Cusp(
//!     ProblemInfo::builder("cusp")
//!         .variable("x", 0.0)
//!         .parameter("mu", 0.0, "unfolding")
//!         .parameter("lambda", 1.0, "unfolding")
//!         .build()?,
//! );
//! let branch = Equilibria::new(&cusp, "mu")
//!     .bounds(-1.0, 1.0)
//!     .direction(Direction::Both)
//!     .run()?;
//! for fold in branch.special_points_of(SpecialKind::LP) {
//!     println!("{} at mu = {:.10}, x = {:.10}", fold.label, fold.parameter, fold.x[0]);
//!     // x^2 = lambda / 3 at a fold.
//!     assert!((fold.x[0].powi(2) - 1.0 / 3.0).abs() < 1e-9);
//! }
//! # Ok::<(), continuation::ContinuationError>(())
//! ```

#![warn(missing_docs)]

pub mod api;
mod arnoldi;
pub mod branch;
mod codim2;
mod corrector;
pub mod cycles;
mod deflation;
mod equilibria;
pub mod error;
#[doc(hidden)]
pub mod eval;
mod events;
pub mod explore;
mod family;
mod fold;
pub mod forced;
mod input;
pub mod interrupt;
#[doc(hidden)]
pub mod linalg;
mod normal_form;
pub mod problem;
pub mod progress;
pub mod settings;
mod sparse_equilibria;
mod sparse_kernel;
mod sparse_lu;
mod sparse_spectrum;
pub mod sparsity;
pub mod special_kind;
mod stepsize;
mod switching;
pub mod termination;
pub mod tracer;

pub use api::{Equilibria, Explore, ForcedResponse, FromPoint, ProblemInfoBuilder};
pub use branch::{
    Branch, BranchKind, NamedValues, Point, Profile, SpecialKind, SpecialPoint, Termination,
    UserFunction,
};
pub use codim2::{continue_fold_curve, continue_hopf_curve};
pub use cycles::{
    continue_cycle_bifurcation_curve, continue_cycles, continue_homoclinic,
    continue_homoclinic_from_bogdanov_takens, continue_period_doubled,
    fold_curve_from_generalised_hopf, CycleBifurcation, CycleBifurcationPoint, CycleSettings,
    GeneralisedHopfPoint, HopfPoint, LongPeriodCycle, PeriodDoublingPoint,
};
pub use equilibria::{continue_branch, continue_branch_from};
pub use error::ContinuationError;
pub use family::continue_family;
pub use forced::{
    continue_forced, continue_forced_from, ForcedMethod, ForcedSettings, GivenOrbit,
    HarmonicBalanceSettings,
};
pub use problem::{DynProblem, Parameter, Problem, ProblemInfo, ResponseHarmonic, Scalar};
pub use settings::{Arclength, Detect, Direction, LinearAlgebra, ParameterValue, Settings};
pub use special_kind::StopAt;
pub use switching::switch_branch;
