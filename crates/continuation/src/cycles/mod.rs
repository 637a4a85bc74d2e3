//! Continuation of periodic orbits (limit cycles) of `x' = f(x, lambda)` in one parameter,
//! starting at a Hopf point, by orthogonal collocation as in AUTO (Doedel, Keller and
//! Kernevez 1991; Doedel's AUTO-07p notes):
//!
//! - `basis`: Gauss-Legendre points and the Lagrange basis on one mesh interval;
//! - [`collocation`]: the collocation equations `u' = T f(u, lambda)` on `[0, 1]`, the
//!   integral phase condition, the inner product, the interval-by-interval Jacobian;
//! - `condense`: condensation of the interior unknowns and the structured solve of the
//!   reduced system, which also yields the monodromy matrix;
//! - `floquet`: multipliers, stability and the test functions of LPC, PD and NS;
//! - `mesh`: mesh adaptation equidistributing the collocation error estimate;
//! - `start`: the start at a Hopf point from the critical eigenvector;
//! - `doubling`: the start of the doubled-period branch at a period-doubling point;
//! - `bordered`, `bifurcation_curve`: the fold and period-doubling curves of cycles in
//!   two parameters (minimally augmented systems), `generalised_hopf`: the fold curve's
//!   start at a generalised Hopf point;
//! - `homoclinic`: homoclinic orbits to a saddle in two parameters, from a long-period
//!   cycle of a family;
//! - `ends`: where a family ends: the Hopf point it shrinks onto, the homoclinic orbit
//!   its period grows towards;
//! - `trace`: the pseudo-arclength loop, event location and the output branch.
//!
//! The forced responses of [`crate::forced`] use the same collocation, condensation,
//! multipliers and mesh adaptation with [`collocation::Time::Forced`].

pub(crate) mod basis;
mod bifurcation_curve;
mod bordered;
#[doc(hidden)]
pub mod collocation;
mod condense;
mod doubling;
mod ends;
pub(crate) mod floquet;
mod generalised_hopf;
mod homoclinic;
pub(crate) mod mesh;
#[doc(hidden)]
pub mod periodic_schur;
mod sparse_system;
mod start;
pub(crate) mod trace;

pub use bifurcation_curve::continue_cycle_bifurcation_curve;
pub use bordered::CycleBifurcation;
pub use generalised_hopf::{fold_curve_from_generalised_hopf, GeneralisedHopfPoint};
pub use homoclinic::{
    continue_homoclinic, continue_homoclinic_from_bogdanov_takens, LongPeriodCycle,
};
pub use trace::{continue_cycles, continue_period_doubled, MULTIPLIER_TRUST};

use serde::{Deserialize, Serialize};

use crate::error::ContinuationError;

/// Options of a cycle continuation beyond [`crate::Settings`], with their defaults
/// (defined once, here).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CycleSettings {
    /// Mesh intervals `NTST` (default 20, as AUTO).
    pub ntst: usize,
    /// Gauss collocation points per interval `NCOL`, 1 to 7 (default 4, as AUTO).
    pub ncol: usize,
    /// The run stops when the period exceeds this (default: no bound).
    pub max_period: f64,
    /// The orbit profile is stored at every k-th point, at special points and at both
    /// ends (default 10).
    pub profile_every: usize,
    /// The mesh is adapted every this many accepted steps, 0 for never (default 3, AUTO's
    /// IAD).
    pub adapt_every: usize,
    /// Weight of the period in the arclength, `integral <u, v> dt + w_T T_a T_b + w_l l_a
    /// l_b` (default 0: the period is left out, as AUTO-07p's demos do with `THL = {11:
    /// 0}`, so that a family whose period grows without bound near a homoclinic orbit
    /// takes steps in the orbit's shape and reaches long periods).
    pub period_weight: f64,
    /// Weight of the continuation parameter in the arclength (default 1, AUTO's `THL`).
    pub parameter_weight: f64,
}

impl Default for CycleSettings {
    fn default() -> Self {
        CycleSettings {
            ntst: 20,
            ncol: 4,
            max_period: f64::INFINITY,
            profile_every: 10,
            adapt_every: 3,
            period_weight: 0.0,
            parameter_weight: 1.0,
        }
    }
}

impl CycleSettings {
    /// Checks the options; the error names the option and its value.
    pub fn check(&self) -> Result<(), ContinuationError> {
        let invalid = |name: &str, value: f64, requirement: &str| {
            Err(ContinuationError::InvalidSetting {
                name: name.into(),
                value,
                requirement: requirement.into(),
            })
        };
        if self.ntst < 2 {
            return invalid("ntst", self.ntst as f64, "at least 2");
        }
        if !(1..=7).contains(&self.ncol) {
            return invalid("ncol", self.ncol as f64, "between 1 and 7");
        }
        if self.max_period.is_nan() || self.max_period <= 0.0 {
            return invalid("max_period", self.max_period, "positive");
        }
        if self.profile_every == 0 {
            return invalid("profile_every", 0.0, "at least 1");
        }
        for (name, weight) in [
            ("period_weight", self.period_weight),
            ("parameter_weight", self.parameter_weight),
        ] {
            if !(weight.is_finite() && weight >= 0.0) {
                return invalid(name, weight, "finite and not negative");
            }
        }
        Ok(())
    }

    /// The options as JSON for the branch file's settings (an infinite bound is `null`).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "ntst": self.ntst,
            "ncol": self.ncol,
            "max_period": if self.max_period.is_finite() {
                serde_json::json!(self.max_period)
            } else {
                serde_json::Value::Null
            },
            "profile_every": self.profile_every,
            "adapt_every": self.adapt_every,
            "period_weight": self.period_weight,
            "parameter_weight": self.parameter_weight,
        })
    }
}

/// The Hopf point a cycle family starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct HopfPoint {
    /// The equilibrium.
    pub x: Vec<f64>,
    /// The continuation parameter's value.
    pub parameter: f64,
    /// Angular frequency `omega` of the critical pair `+- i omega`.
    pub frequency: f64,
}

/// A period-doubling point of a cycle branch, from which the doubled-period family starts.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodDoublingPoint {
    /// The cycle at the point, on its collocation mesh.
    pub profile: crate::branch::Profile,
    /// Its period.
    pub period: f64,
    /// The continuation parameter's value.
    pub parameter: f64,
}

/// A fold (`LPC`) or period doubling (`PD`) of a cycle branch, from which its curve in two
/// parameters starts.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleBifurcationPoint {
    /// Which bifurcation.
    pub kind: CycleBifurcation,
    /// The cycle at the point, on its collocation mesh.
    pub profile: crate::branch::Profile,
    /// Its period.
    pub period: f64,
    /// The (first) continuation parameter's value.
    pub parameter: f64,
}

impl CycleBifurcationPoint {
    /// The profile's discretisation for a system of dimension `n`, checked against it.
    pub(crate) fn discretisation(
        &self,
        n: usize,
    ) -> Result<collocation::Discretisation, ContinuationError> {
        profile_discretisation(&self.profile, n)
    }
}

/// The discretisation of a stored `profile` for a system of dimension `n`, checked
/// against it.
pub(crate) fn profile_discretisation(
    profile: &crate::branch::Profile,
    n: usize,
) -> Result<collocation::Discretisation, ContinuationError> {
    let ntst = profile.mesh.len().saturating_sub(1);
    if ntst < 2
        || !(1..=7).contains(&profile.ncol)
        || profile.x.len() != ntst * profile.ncol + 1
        || profile.x.iter().any(|x| x.len() != n)
    {
        return Err(ContinuationError::InconsistentProfile {
            mesh: profile.mesh.len(),
            ncol: profile.ncol,
            nodes: profile.x.len(),
            dim: n,
        });
    }
    Ok(collocation::Discretisation {
        n,
        mesh: profile.mesh.clone(),
        basis: basis::Basis::new(profile.ncol),
    })
}

#[cfg(test)]
mod tests;
