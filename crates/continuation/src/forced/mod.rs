//! Continuation of the periodic response of a forced system `x' = f(x, t, lambda)`,
//! periodic in `t` with the period `T(lambda)` the problem declares
//! ([`crate::Problem::forcing_period`]), by the orthogonal collocation of the cycles
//! ([`crate::cycles`]) with the period fixed by the forcing:
//!
//! - `start`: the attracting response from a time integration over a number of forcing
//!   periods, or a given approximate orbit, corrected by Newton at the start parameter;
//! - `trace`: the curve kind of the [tracer](crate::tracer): the collocation equations
//!   `u' = T f(u, T t, lambda)` on `[0, 1]` bordered by `T - T(lambda) = 0` in place of a
//!   phase condition (the forcing fixes the phase), stability from the Floquet
//!   multipliers of the condensed system (none of them trivial), folds of the response
//!   (`LPC`), period doublings (`PD`) and torus points (`NS`);
//! - `harmonics`: the derived quantities, the amplitude of each variable's first harmonic
//!   at the forcing frequency and its largest absolute value.

mod harmonics;
mod start;
mod trace;

pub use trace::{continue_forced, continue_forced_from};

/// An approximate forced response to start from: `orbit(t, x)` writes the state at time
/// `t` in `[0, T]` into `x` ([`continue_forced_from`]).
pub type GivenOrbit<'a> = &'a dyn Fn(f64, &mut [f64]);

use serde::{Deserialize, Serialize};

use crate::cycles::CycleSettings;
use crate::error::ContinuationError;

/// Options of a forced-response continuation beyond [`crate::Settings`], with their
/// defaults (defined once, here and in [`CycleSettings`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcedSettings {
    /// The collocation mesh, its adaptation and the stored profiles, as for cycles;
    /// `max_period` bounds the forcing period.
    pub collocation: CycleSettings,
    /// Forcing periods integrated from the start state before the last one becomes the
    /// first response (default 200).
    pub transient_periods: usize,
}

impl Default for ForcedSettings {
    fn default() -> Self {
        ForcedSettings {
            collocation: CycleSettings::default(),
            transient_periods: 200,
        }
    }
}

impl ForcedSettings {
    /// Checks the options; the error names the option and its value.
    pub fn check(&self) -> Result<(), ContinuationError> {
        self.collocation.check()?;
        if self.transient_periods == 0 {
            return Err(ContinuationError::InvalidSetting {
                name: "transient_periods".into(),
                value: 0.0,
                requirement: "at least 1".into(),
            });
        }
        Ok(())
    }

    /// The options as JSON for the branch file's settings.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "collocation": self.collocation.to_json(),
            "transient_periods": self.transient_periods,
        })
    }
}

#[cfg(test)]
mod tests;
