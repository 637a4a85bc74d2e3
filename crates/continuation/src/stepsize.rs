//! Arclength step control, shared by every tracer (equilibria, codim-2 curves, cycles).
//!
//! A trial step is rejected when Newton's method fails or when the tangent turns by more
//! than `max_angle`; the step is then halved, never below `ds_min`. At `ds_min` any turn is
//! accepted (a corner of the curve cannot be resolved further) and a Newton failure ends
//! the run. After an accepted step the size adapts to the Newton iteration count: fast
//! convergence grows it, slow convergence shrinks it, and a turn of more than half the
//! allowed angle forbids growth.

use crate::settings::Settings;
use crate::termination::{StepFailure, Stop};

/// The current arclength step and the rules that change it.
#[derive(Clone, Debug)]
pub(crate) struct StepSize {
    ds: f64,
    ds_min: f64,
    ds_max: f64,
    max_angle: f64,
}

impl StepSize {
    /// Starts at `|settings.ds|`, clamped to `[ds_min, ds_max]`.
    pub(crate) fn new(settings: &Settings) -> Self {
        StepSize {
            ds: settings.ds.abs().clamp(settings.ds_min, settings.ds_max),
            ds_min: settings.ds_min,
            ds_max: settings.ds_max,
            max_angle: settings.max_angle,
        }
    }

    /// The step to try next.
    pub(crate) fn get(&self) -> f64 {
        self.ds
    }

    /// Whether a converged step whose tangent turned by `angle` radians is accepted.
    pub(crate) fn accepts(&self, angle: f64) -> bool {
        angle <= self.max_angle || self.ds <= self.ds_min
    }

    /// Halves the step after a rejected trial; at `ds_min` it returns why the run stops
    /// instead.
    pub(crate) fn halve(&mut self, rejection: StepFailure) -> Result<(), Stop> {
        if self.ds <= self.ds_min {
            return Err(Stop::StepUnderflow {
                cause: rejection,
                ds_min: self.ds_min,
            });
        }
        self.ds = (0.5 * self.ds).max(self.ds_min);
        Ok(())
    }

    /// Adapts the step after an accepted one that took `iterations` Newton iterations and
    /// turned the tangent by `angle` radians.
    pub(crate) fn adapt(&mut self, iterations: usize, angle: f64) {
        let mut factor = match iterations {
            0..=2 => 1.5,
            3 => 1.2,
            4 => 1.0,
            _ => 0.6,
        };
        if angle > 0.5 * self.max_angle {
            factor = f64::min(factor, 1.0);
        }
        self.ds = (self.ds * factor).clamp(self.ds_min, self.ds_max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            ds: -0.2,
            ds_min: 0.01,
            ds_max: 0.5,
            max_angle: 0.2,
            ..Settings::default()
        }
    }

    #[test]
    fn the_start_is_the_absolute_initial_step_clamped_to_the_bounds() {
        assert_eq!(StepSize::new(&settings()).get(), 0.2);
        let big = Settings {
            ds: 3.0,
            ..settings()
        };
        assert_eq!(StepSize::new(&big).get(), 0.5);
    }

    #[test]
    fn halving_stops_at_the_minimum_and_then_names_the_reason() {
        let mut step = StepSize::new(&settings());
        let mut halvings = 0;
        while step.halve(StepFailure::Newton).is_ok() {
            halvings += 1;
            assert!(step.get() >= 0.01);
        }
        // 0.2 -> 0.1 -> 0.05 -> 0.025 -> 0.0125 -> 0.01 (clamped), then the run stops.
        assert_eq!(halvings, 5);
        assert_eq!(step.get(), 0.01);
        let why = step
            .halve(StepFailure::Turn { angle: 0.7 })
            .unwrap_err()
            .to_string();
        assert!(why.contains("0.700 rad") && why.contains("0.01"), "{why}");
    }

    #[test]
    fn any_turn_is_accepted_at_the_minimum_step() {
        let mut step = StepSize::new(&settings());
        assert!(step.accepts(0.2) && !step.accepts(0.21));
        while step.halve(StepFailure::Turn { angle: 1.0 }).is_ok() {}
        assert!(step.accepts(3.0));
    }

    #[test]
    fn fast_convergence_grows_slow_convergence_shrinks_and_a_sharp_turn_forbids_growth() {
        let mut step = StepSize::new(&settings());
        step.adapt(2, 0.0);
        assert!((step.get() - 0.3).abs() < 1e-15);
        step.adapt(3, 0.0);
        assert!((step.get() - 0.36).abs() < 1e-15);
        step.adapt(1, 0.15);
        assert!((step.get() - 0.36).abs() < 1e-15);
        step.adapt(6, 0.0);
        assert!((step.get() - 0.216).abs() < 1e-15);
        for _ in 0..10 {
            step.adapt(1, 0.0);
        }
        assert_eq!(step.get(), 0.5);
    }
}
