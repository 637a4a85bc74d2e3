//! Why a run stopped: a typed reason per end of the curve, and the record a branch file
//! keeps of it (the human-readable text beside a machine-readable kind per end).

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::special_kind::StopAt;

/// Why one direction of a run stopped. The run keeps every point computed before.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Stop {
    /// The (first) continuation parameter reached a bound; the last point lies on it.
    ParameterBound {
        /// The bound.
        bound: f64,
        /// Whether the curve has two continuation parameters (it then says "first").
        #[serde(default)]
        first_of_two: bool,
    },
    /// The second continuation parameter of a codim-2 curve reached a bound.
    SecondParameterBound {
        /// The bound.
        bound: f64,
    },
    /// The period of a cycle reached its bound; the last cycle lies on it.
    PeriodBound {
        /// The bound.
        bound: f64,
    },
    /// The maximum number of accepted steps was reached.
    StepLimit {
        /// The limit.
        max_steps: usize,
    },
    /// A step failed at the minimum step size.
    StepUnderflow {
        /// What failed.
        cause: StepFailure,
        /// The minimum step size.
        ds_min: f64,
    },
    /// The curve returned to its start, moving the same way: a closed curve (an isola).
    ClosedCurve,
    /// A state component exceeded the state bound.
    StateBound {
        /// The bound on the max-norm of the state.
        bound: f64,
    },
    /// The bordered system of a minimally augmented curve became singular.
    SingularBorders,
    /// The cycles of a curve of cycle bifurcations shrank onto an equilibrium: the curve
    /// ends at a codimension-two point of equilibria (a fold curve of cycles at a
    /// generalised Hopf point). Beyond it the same cycles come back, shifted by half a
    /// period.
    ZeroAmplitude,
    /// The collocation mesh could not be adapted to the last cycle.
    MeshAdaptation {
        /// What went wrong.
        cause: String,
    },
    /// The retained harmonics of a harmonic-balance response no longer resolve it: the top
    /// ones hold more than the tolerated fraction of its oscillation at the last point.
    UnresolvedHarmonics {
        /// The retained harmonics.
        harmonics: usize,
        /// The fraction the top harmonics hold at the last point.
        fraction: f64,
        /// The tolerated fraction.
        tolerance: f64,
    },
    /// The special point the run was asked to stop at was reached; the last point is the
    /// located special point.
    SpecialPoint {
        /// Which special point.
        at: StopAt,
    },
    /// The run was interrupted ([`crate::interrupt::request`], e.g. by Ctrl-C); the points
    /// computed until then are kept.
    Interrupted,
    /// A family of cycles shrank onto an equilibrium: it ends at the Hopf point there,
    /// which is the last point (and a special point `H`).
    HopfPoint {
        /// The continuation parameter at the Hopf point.
        parameter: f64,
        /// The equilibrium.
        x: Vec<f64>,
        /// Angular frequency of the critical pair `+- i omega`.
        frequency: f64,
    },
    /// A family of cycles approaches a homoclinic orbit: its period grew while the orbit
    /// came to spend almost all of it near a saddle, and the run then stopped for
    /// `stopped_by`. The last cycle is the nearest to the homoclinic orbit.
    HomoclinicApproach {
        /// The saddle equilibrium.
        saddle: Vec<f64>,
        /// The continuation parameter at the last cycle.
        parameter: f64,
        /// The period of the last cycle.
        period: f64,
        /// What ended the run.
        stopped_by: Box<Stop>,
    },
    /// The saddle of a homoclinic curve is about to lose hyperbolicity: an eigenvalue of
    /// `f_x` nears the imaginary axis (a saddle-node or a Hopf point of the saddle).
    SaddleNotHyperbolic {
        /// The smallest `|Re lambda|` relative to the largest `|lambda|` at the last point.
        hyperbolicity: f64,
        /// The bound it fell below.
        bound: f64,
    },
    /// An end of the truncated orbit of a homoclinic curve left the saddle's
    /// neighbourhood.
    HomoclinicEndsLeft {
        /// The larger distance (max-norm) of the ends from the saddle at the last point.
        distance: f64,
        /// The bound it exceeded.
        bound: f64,
    },
}

/// A state vector as `(x1, x2, ...)`, entries at rounding level of zero shown as 0.
fn coordinates(x: &[f64]) -> String {
    let scale = x.iter().fold(1.0, |a: f64, v| a.max(v.abs()));
    let entries: Vec<String> = x
        .iter()
        .map(|&v| {
            let v = if v.abs() <= 1e-12 * scale { 0.0 } else { v };
            format!("{v:.6}")
        })
        .collect();
    format!("({})", entries.join(", "))
}

/// What failed at the minimum step size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "failure", rename_all = "snake_case")]
pub enum StepFailure {
    /// Newton's method (or the tangent after it) did not converge.
    Newton,
    /// The tangent turned by more than the allowed angle (radians).
    Turn {
        /// The angle the tangent turned by.
        angle: f64,
    },
    /// The stability changed across the step with no special point between its ends
    /// ([`crate::tracer::CurveSystem::consistent_step`]).
    Inconsistent,
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Stop::ParameterBound {
                bound,
                first_of_two,
            } => {
                let which = if *first_of_two { "first " } else { "" };
                write!(f, "{which}parameter bound reached ({bound})")
            }
            Stop::SecondParameterBound { bound } => {
                write!(f, "second parameter bound reached ({bound})")
            }
            Stop::PeriodBound { bound } => write!(f, "period bound {bound} reached"),
            Stop::StepLimit { max_steps } => {
                write!(f, "maximum number of steps ({max_steps}) reached")
            }
            Stop::StepUnderflow {
                cause: StepFailure::Newton,
                ds_min,
            } => write!(
                f,
                "Newton failed to converge at the minimum step size {ds_min}"
            ),
            Stop::StepUnderflow {
                cause: StepFailure::Turn { angle },
                ds_min,
            } => write!(
                f,
                "the tangent turns by {angle:.3} rad at the minimum step size {ds_min}"
            ),
            Stop::StepUnderflow {
                cause: StepFailure::Inconsistent,
                ds_min,
            } => write!(
                f,
                "the stability changes with no special point between the ends of a step at \
                 the minimum step size {ds_min}"
            ),
            Stop::ClosedCurve => f.write_str("closed curve: the branch returned to its start"),
            Stop::StateBound { bound } => write!(f, "state bound exceeded (|x| > {bound})"),
            Stop::SingularBorders => f.write_str("the bordered system became singular"),
            Stop::ZeroAmplitude => f.write_str(
                "the cycles shrank onto an equilibrium: the curve ends at a codimension-two point of equilibria (GH on a fold curve of cycles)",
            ),
            Stop::MeshAdaptation { cause } => write!(f, "mesh adaptation failed: {cause}"),
            Stop::UnresolvedHarmonics {
                harmonics,
                fraction,
                tolerance,
            } => write!(
                f,
                "{harmonics} harmonics cannot resolve the response: its top harmonics hold \
                 {fraction:.2e} of its oscillation (more than {tolerance:e}); run again with \
                 a larger --harmonics"
            ),
            Stop::SpecialPoint { at } => write!(f, "reached {at}, the special point to stop at"),
            Stop::Interrupted => f.write_str("interrupted"),
            Stop::HopfPoint {
                parameter,
                x,
                frequency,
            } => write!(
                f,
                "the cycles shrank onto the equilibrium {} at the Hopf point, parameter {parameter:.10} (omega {frequency:.6})",
                coordinates(x)
            ),
            Stop::HomoclinicApproach {
                saddle,
                parameter,
                period,
                stopped_by,
            } => write!(
                f,
                "the cycles approach a homoclinic orbit to the saddle {} (parameter {parameter:.10}, period {period:.6e}); then {stopped_by}",
                coordinates(saddle)
            ),
            Stop::SaddleNotHyperbolic {
                hyperbolicity,
                bound,
            } => write!(
                f,
                "the saddle loses hyperbolicity: an eigenvalue nears the imaginary axis (|Re lambda| / |lambda|max = {hyperbolicity:.3e} < {bound:e}): a saddle-node or Hopf point of the saddle ends the homoclinic curve"
            ),
            Stop::HomoclinicEndsLeft { distance, bound } => write!(
                f,
                "the orbit's ends left the saddle's neighbourhood (distance {distance:.3e} > {bound:.3e})"
            ),
        }
    }
}

/// Which way from the start point an end of a run lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Against the start's orientation (the parameter decreasing at the start).
    Backward,
    /// Along the start's orientation (the parameter increasing at the start).
    Forward,
}

/// How one direction of a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct End {
    /// Which way from the start.
    pub side: Side,
    /// Accepted steps in this direction.
    pub steps: usize,
    /// Why it stopped.
    #[serde(flatten)]
    pub stop: Stop,
}

/// Why a run stopped, and after how many steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Termination {
    /// Human-readable reason, e.g. `parameter bound reached (3)`; for a run both ways,
    /// `backward: ...; forward: ...`.
    pub reason: String,
    /// Number of accepted continuation steps.
    pub steps: usize,
    /// The typed reason of each end, backward first (empty in files written before it
    /// existed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ends: Vec<End>,
}

impl Termination {
    /// Whether an end of the run is a cycle family approaching a homoclinic orbit (its
    /// last cycle then starts a homoclinic curve).
    pub fn approaches_homoclinic(&self) -> bool {
        self.ends
            .iter()
            .any(|e| matches!(e.stop, Stop::HomoclinicApproach { .. }))
    }

    /// The record of a run whose ends stopped as `ends` (backward first).
    pub fn from_ends(ends: Vec<End>) -> Self {
        let labelled = ends.len() > 1 || ends.iter().any(|e| e.side == Side::Backward);
        let reason = ends
            .iter()
            .map(|e| match (labelled, e.side) {
                (false, _) => e.stop.to_string(),
                (true, Side::Backward) => format!("backward: {}", e.stop),
                (true, Side::Forward) => format!("forward: {}", e.stop),
            })
            .collect::<Vec<_>>()
            .join("; ");
        Termination {
            reason,
            steps: ends.iter().map(|e| e.steps).sum(),
            ends,
        }
    }

    /// Whether the run was interrupted before either end stopped by itself.
    pub fn is_interrupted(&self) -> bool {
        self.ends.iter().any(|e| e.stop == Stop::Interrupted)
    }

    /// Whether an end of the run returned to its start (the branch is a closed curve).
    pub fn is_closed(&self) -> bool {
        self.ends.iter().any(|e| e.stop == Stop::ClosedCurve)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_name_the_sides_of_a_run_both_ways() {
        let bound = |side, bound| End {
            side,
            steps: 3,
            stop: Stop::ParameterBound {
                bound,
                first_of_two: false,
            },
        };
        let one = Termination::from_ends(vec![bound(Side::Forward, 3.0)]);
        assert_eq!(one.reason, "parameter bound reached (3)");
        let both =
            Termination::from_ends(vec![bound(Side::Backward, 1.0), bound(Side::Forward, 2.0)]);
        assert_eq!(
            both.reason,
            "backward: parameter bound reached (1); forward: parameter bound reached (2)"
        );
        assert_eq!(both.steps, 6);
        assert!(!both.is_closed());
        let closed = Termination::from_ends(vec![End {
            side: Side::Backward,
            steps: 40,
            stop: Stop::ClosedCurve,
        }]);
        assert_eq!(
            closed.reason,
            "backward: closed curve: the branch returned to its start"
        );
        assert!(closed.is_closed());
    }

    #[test]
    fn ends_round_trip_through_json_and_old_records_still_read() {
        let t = Termination::from_ends(vec![
            End {
                side: Side::Backward,
                steps: 4,
                stop: Stop::StepLimit { max_steps: 4 },
            },
            End {
                side: Side::Forward,
                steps: 9,
                stop: Stop::StepUnderflow {
                    cause: StepFailure::Turn { angle: 0.5 },
                    ds_min: 1e-8,
                },
            },
        ]);
        let json = serde_json::to_value(&t).unwrap();
        assert_eq!(json["ends"][0]["kind"], "step_limit");
        assert_eq!(json["ends"][1]["kind"], "step_underflow");
        assert_eq!(json["ends"][1]["side"], "forward");
        assert_eq!(json["ends"][1]["cause"]["failure"], "turn");
        let back: Termination = serde_json::from_value(json).unwrap();
        assert_eq!(back, t);
        let old: Termination =
            serde_json::from_str(r#"{"reason": "parameter bound reached (3)", "steps": 5}"#)
                .unwrap();
        assert!(old.ends.is_empty() && old.steps == 5);
    }
}
