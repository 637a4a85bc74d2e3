//! Time integration of small ordinary differential equation systems `y' = f(t, y)`.
//!
//! - [`DormandPrince`]: an adaptive explicit Runge-Kutta integrator with the Dormand-Prince
//!   5(4) pair on fixed-size states `[f64; N]` (no allocation per step), which keeps its step
//!   size and first-same-as-last derivative between calls so that integrating to many output
//!   times in a row costs about as much as one long integration;
//! - [`flow`]: the recording of an autonomous flow `x' = f(x)` over a final time window, the
//!   upward crossings of a variable's mean and the period they give.
//!
//! Why a crate of its own and not `ode_solvers` or `diffsol`: `ode_solvers` 0.6 works on
//! nalgebra vectors of an older nalgebra (0.34; the workspace uses 0.35, so two copies would
//! be built) and collects the whole solution into vectors instead of advancing a kept state;
//! `diffsol` 0.19 is built for large and stiff problems (BDF, SDIRK, sparse matrices), takes
//! about 100 s to build and pulls in faer. The users here (the half-car simulations and
//! sweeps, `simulate --slow-flow`, the check of computed limit cycles) integrate 1 to 16
//! non-stiff equations in double precision many times over, which this small, tested
//! integrator does without allocation. Nothing here needs dual numbers.
//!
//! ```
//! use ode::{DormandPrince, OdeOptions};
//! // y' = -y, y(0) = 1  =>  y(1) = exp(-1)
//! let mut solver = DormandPrince::new(OdeOptions::default());
//! let mut t = 0.0;
//! let mut y = [1.0];
//! solver.advance(&mut |_t, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0], &mut t, &mut y, 1.0).unwrap();
//! assert!((y[0] - (-1.0f64).exp()).abs() < 1e-8);
//! ```

#![warn(missing_docs)]

mod dormand_prince;
pub mod flow;

pub use dormand_prince::{integrate, step, DormandPrince, OdeError, OdeOptions, OdeStats};
