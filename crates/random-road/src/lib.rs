//! MR damper on a random road: quarter- and half-car covariance analysis (thesis chapters 2-3).
//!
//! * [`params`]: Table 2.1 dampers, documented vehicles and road, TOML overrides.
//! * [`model`]: equivalent-linearised state-space models and nonlinear right-hand sides.
//! * [`lyapunov`]: Bartels-Stewart Lyapunov solver on a guarded real Schur form, `expm`.
//! * [`covariance`]: the coupled covariance / Wen-linearisation solve (Newton).
//! * [`sweep`]: rms measures over currents and speeds (rayon), JSON `bifurcar.random-road/1`.
//! * [`montecarlo`]: Monte Carlo of the nonlinear model and comparison with the covariance.
//! * [`stroke`]: the damper alone under a sinusoidal stroke (hysteresis loops, fig. 2.2).
//! * [`figures`]: the thesis figures of Chapters 2-3 as [`plot::Figure`]s.
//! * [`thesis`]: Chapters 2-3 reproduced (figures, Monte Carlo check, claims, report).
//!
//! See `MODEL.md` in this crate for the equations, the deviations from the printed thesis and
//! the measured results.

#![warn(missing_docs)]

pub mod covariance;
pub mod figures;
pub mod lyapunov;
pub mod model;
pub mod montecarlo;
pub mod params;
pub mod stroke;
pub mod sweep;
pub mod thesis;
