//! Options of a continuation run, with their documented defaults (defined once, here).

use serde::{Deserialize, Serialize};

use crate::error::ContinuationError;
use crate::special_kind::StopAt;

/// Which way the continuation parameter moves at the start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// The parameter increases at the start.
    Forward,
    /// The parameter decreases at the start.
    Backward,
    /// Both ways from the start point, joined into one branch.
    Both,
}

/// Which linear algebra a branch of equilibria uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearAlgebra {
    /// Sparse when the problem declares a Jacobian pattern, has at least
    /// [`SPARSE_MIN_DIM`] unknowns and a density of at most [`SPARSE_MAX_DENSITY`];
    /// dense otherwise (the default).
    #[default]
    Auto,
    /// Dense LU, eigenvalues at every point, every test function.
    Dense,
    /// Sparse LU of `f_x` with compressed AD Jacobians (the problem must declare a
    /// pattern): stability, Hopf and branch points from the [`Settings::eigenvalues`]
    /// eigenvalues nearest the imaginary axis (shift-and-invert Arnoldi), folds.
    Sparse,
}

/// The norm of the state in the pseudo-arclength of a branch of equilibria on the sparse
/// path (the dense path's is Euclidean).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arclength {
    /// `ds^2 = |dx|^2 + dlambda^2` (the default).
    #[default]
    Euclidean,
    /// `ds^2 = |dx|^2 / n + dlambda^2`: the root-mean-square norm of the state, the
    /// discrete `L2` norm of a field on a uniform grid, so that steps and step counts do
    /// not grow with the grid (the Euclidean norm of a 2-D field on `N x N` points grows
    /// like `N`). BifurcationKit.jl and pde2path weigh the state so by default.
    Rms,
}

impl Arclength {
    /// The name of the norm, as the command line and the branch file spell it.
    pub fn name(self) -> &'static str {
        match self {
            Arclength::Euclidean => "euclidean",
            Arclength::Rms => "rms",
        }
    }
}

/// Smallest dimension for which `LinearAlgebra::Auto` takes the sparse path. The sparse
/// path has no branch points and judges stability from a few eigenvalues, so the
/// automatic choice keeps the dense path (every eigenvalue, every test function) until
/// its `O(n^3)` work per step becomes the obstacle (about 0.5 s per step at n = 500
/// extrapolated from the dense timings, growing like n^2.5).
pub const SPARSE_MIN_DIM: usize = 500;

/// Default of [`Settings::eigenvalues`]: how many eigenvalues of `f_x` nearest the
/// imaginary axis the sparse path computes at each point.
pub const SPARSE_EIGENVALUES: usize = 6;

fn default_eigenvalues() -> usize {
    SPARSE_EIGENVALUES
}

/// Largest fraction of non-zero entries of `f_x` for which `LinearAlgebra::Auto` takes
/// the sparse path.
pub const SPARSE_MAX_DENSITY: f64 = 0.05;

impl LinearAlgebra {
    /// Whether a run of a problem of dimension `n` with Jacobian pattern `pattern`
    /// (`None`: dense) takes the sparse path.
    pub fn sparse(self, n: usize, pattern: Option<&crate::sparsity::Pattern>) -> bool {
        match (self, pattern) {
            (LinearAlgebra::Dense, _) | (_, None) => false,
            (LinearAlgebra::Sparse, Some(_)) => true,
            (LinearAlgebra::Auto, Some(p)) => {
                n >= SPARSE_MIN_DIM && p.density() <= SPARSE_MAX_DENSITY
            }
        }
    }
}

/// Which special points to detect and locate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detect {
    /// Limit points (folds): sign change of the tangent's parameter component.
    pub fold: bool,
    /// Branch points: sign change of the augmented Jacobian's determinant.
    pub branch_point: bool,
    /// Hopf points and neutral saddles: sign change of the bialternate-product test.
    pub hopf: bool,
}

impl Default for Detect {
    fn default() -> Self {
        Detect {
            fold: true,
            branch_point: true,
            hopf: true,
        }
    }
}

/// A value of a continuation parameter at which a run records a special point of kind
/// `UZ`, located exactly (AUTO's `UZR`; `--at sigma=-60`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterValue {
    /// The continuation parameter's name.
    pub parameter: String,
    /// Its value.
    pub value: f64,
}

/// Settings of a one-parameter continuation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Initial arclength step (default 0.01). Its sign is ignored; see `direction`.
    pub ds: f64,
    /// Smallest step before the run stops (default 1e-8).
    pub ds_min: f64,
    /// Largest step (default 0.5).
    pub ds_max: f64,
    /// Maximum number of accepted steps (default 10000).
    pub max_steps: usize,
    /// Newton converges when the correction is below `tolerance * (1 + |y|)` in the
    /// max-norm (default 1e-10).
    pub tolerance: f64,
    /// ...and the residual max-norm `|f|` is below this (default 1e-9).
    pub residual_tolerance: f64,
    /// Newton iterations per corrector call before the step is retried smaller (default 8).
    pub max_newton_iterations: usize,
    /// Largest angle in radians between successive unit tangents (default 0.15); a step that
    /// turns more is retried smaller, so that no fold or Hopf point is jumped over unnoticed.
    pub max_angle: f64,
    /// Lower bound of the continuation parameter (default: none).
    pub param_min: f64,
    /// Upper bound of the continuation parameter (default: none).
    pub param_max: f64,
    /// The run stops when a state component exceeds this in absolute value (default 1e6).
    pub state_bound: f64,
    /// Direction of the run (default forward).
    pub direction: Direction,
    /// Which special points to detect (default all).
    pub detect: Detect,
    /// Arclength tolerance of special-point location, relative to the step (default 1e-12).
    pub event_tolerance: f64,
    /// Values of the continuation parameters at which to record `UZ` points (default none).
    #[serde(default)]
    pub at: Vec<ParameterValue>,
    /// Special points that end a direction of the run, whichever comes first (default none).
    #[serde(default)]
    pub stop_at: Vec<StopAt>,
    /// Dense or sparse linear algebra for branches of equilibria (default automatic).
    #[serde(default)]
    pub linear_algebra: LinearAlgebra,
    /// Eigenvalues of `f_x` nearest the imaginary axis computed at each point on the
    /// sparse path, the window that decides stability (default [`SPARSE_EIGENVALUES`];
    /// widened where it cannot decide). The dense path computes all of them.
    #[serde(default = "default_eigenvalues")]
    pub eigenvalues: usize,
    /// The state's norm in the arclength on the sparse path (default Euclidean).
    #[serde(default)]
    pub arclength: Arclength,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            ds: 0.01,
            ds_min: 1e-8,
            ds_max: 0.5,
            max_steps: 10_000,
            tolerance: 1e-10,
            residual_tolerance: 1e-9,
            max_newton_iterations: 8,
            max_angle: 0.15,
            param_min: f64::NEG_INFINITY,
            param_max: f64::INFINITY,
            state_bound: 1e6,
            direction: Direction::Forward,
            detect: Detect::default(),
            event_tolerance: 1e-12,
            at: Vec::new(),
            stop_at: Vec::new(),
            linear_algebra: LinearAlgebra::Auto,
            eigenvalues: SPARSE_EIGENVALUES,
            arclength: Arclength::Euclidean,
        }
    }
}

impl Settings {
    /// Checks that every number is usable; the error names the setting and its value.
    pub fn check(&self) -> Result<(), ContinuationError> {
        let positive = [
            ("ds", self.ds.abs()),
            ("ds_min", self.ds_min),
            ("ds_max", self.ds_max),
            ("tolerance", self.tolerance),
            ("residual_tolerance", self.residual_tolerance),
            ("max_angle", self.max_angle),
            ("state_bound", self.state_bound),
            ("event_tolerance", self.event_tolerance),
        ];
        for (name, value) in positive {
            if value.is_nan() || value <= 0.0 {
                return Err(ContinuationError::InvalidSetting {
                    name: name.into(),
                    value,
                    requirement: "positive".into(),
                });
            }
        }
        for (name, value) in [("ds", self.ds), ("ds_max", self.ds_max)] {
            if value.is_infinite() {
                return Err(ContinuationError::NonFinite {
                    name: format!("setting {name}"),
                    value,
                });
            }
        }
        if self.ds_min > self.ds_max {
            return Err(ContinuationError::InvalidSetting {
                name: "ds_min".into(),
                value: self.ds_min,
                requirement: format!("at most ds_max = {}", self.ds_max),
            });
        }
        if self.param_min.is_nan() || self.param_max.is_nan() || self.param_min >= self.param_max {
            return Err(ContinuationError::EmptyRange {
                what: "parameter bounds".into(),
                min: self.param_min,
                max: self.param_max,
            });
        }
        for at in &self.at {
            if !at.value.is_finite() {
                return Err(ContinuationError::NonFinite {
                    name: format!("the output value {}", at.parameter),
                    value: at.value,
                });
            }
        }
        if let Some(stop) = self.stop_at.iter().find(|s| s.count == 0) {
            return Err(ContinuationError::InvalidSetting {
                name: format!("stop_at {}", stop.kind),
                value: 0.0,
                requirement: "a count of 1 or more".into(),
            });
        }
        if self.eigenvalues == 0 {
            return Err(ContinuationError::InvalidSetting {
                name: "eigenvalues".into(),
                value: 0.0,
                requirement: "at least 1".into(),
            });
        }
        if self.max_newton_iterations == 0 {
            return Err(ContinuationError::InvalidSetting {
                name: "max_newton_iterations".into(),
                value: 0.0,
                requirement: "at least 1".into(),
            });
        }
        Ok(())
    }

    /// The settings as JSON, for the branch file's `settings` object (infinite bounds
    /// become `null`).
    pub fn to_json(&self) -> serde_json::Value {
        let finite = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        let mut json = serde_json::json!({
            "ds": self.ds,
            "ds_min": self.ds_min,
            "ds_max": self.ds_max,
            "max_steps": self.max_steps,
            "tolerance": self.tolerance,
            "residual_tolerance": self.residual_tolerance,
            "max_newton_iterations": self.max_newton_iterations,
            "max_angle": self.max_angle,
            "param_min": finite(self.param_min),
            "param_max": finite(self.param_max),
            "state_bound": self.state_bound,
            "direction": self.direction,
            "detect": self.detect,
            "event_tolerance": self.event_tolerance,
        });
        // Written only when given, so that files of runs without them stay as they were.
        if !self.at.is_empty() {
            json["at"] = serde_json::json!(self.at);
        }
        if !self.stop_at.is_empty() {
            json["stop_at"] = serde_json::json!(self.stop_at);
        }
        if self.arclength != Arclength::Euclidean {
            json["arclength"] = serde_json::json!(self.arclength);
        }
        json
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        assert!(Settings::default().check().is_ok());
        let bad = Settings {
            ds_max: f64::NAN,
            ..Settings::default()
        };
        assert!(bad.check().unwrap_err().to_string().contains("ds_max"));
        let bad = Settings {
            param_min: 2.0,
            param_max: 1.0,
            ..Settings::default()
        };
        assert!(bad.check().unwrap_err().to_string().contains("bounds"));
        let bad = Settings {
            ds_min: 1.0,
            ..Settings::default()
        };
        assert_eq!(
            bad.check(),
            Err(ContinuationError::InvalidSetting {
                name: "ds_min".into(),
                value: 1.0,
                requirement: "at most ds_max = 0.5".into()
            })
        );
    }

    #[test]
    fn json_has_null_for_unbounded_parameter() {
        let json = Settings::default().to_json();
        assert!(json["param_min"].is_null());
        assert_eq!(json["direction"], "forward");
    }
}
