//! The run options the builders share: the parameter bounds, given separately so that
//! their finiteness can be checked, over a [`Settings`] value; the numeric settings by
//! name; and the macros that give every builder the same setters.

use crate::error::ContinuationError;
use crate::settings::Settings;

/// Settings of a run as the builder setters leave them.
#[derive(Clone, Debug, Default)]
pub(crate) struct RunOptions {
    /// Everything but the bounds.
    pub(crate) settings: Settings,
    /// Lower bound of the continuation parameter, if given.
    pub(crate) min: Option<f64>,
    /// Upper bound of the continuation parameter, if given.
    pub(crate) max: Option<f64>,
}

impl RunOptions {
    /// The settings with the given bounds in place; a given bound must be finite (leave
    /// it unset for none).
    pub(crate) fn settings(&self) -> Result<Settings, ContinuationError> {
        let mut settings = self.settings.clone();
        if let Some(min) = finite_bound("param_min", self.min)? {
            settings.param_min = min;
        }
        if let Some(max) = finite_bound("param_max", self.max)? {
            settings.param_max = max;
        }
        Ok(settings)
    }
}

/// The names [`Settings::set`] accepts: every numeric field of [`Settings`].
const SETTING_NAMES: [&str; 12] = [
    "ds",
    "ds_min",
    "ds_max",
    "max_steps",
    "tolerance",
    "residual_tolerance",
    "max_newton_iterations",
    "max_angle",
    "param_min",
    "param_max",
    "state_bound",
    "event_tolerance",
];

impl Settings {
    /// Sets the numeric setting called `name` (the field's name: `ds`, `max_steps`, ...)
    /// to `value`; a count (`max_steps`, `max_newton_iterations`) must be a whole number.
    /// The value itself is checked when a run starts ([`Settings::check`]).
    ///
    /// ```
    /// use continuation::{ContinuationError, Settings};
    ///
    /// let mut settings = Settings::default();
    /// settings.set("ds_max", 0.05)?;
    /// settings.set("max_steps", 200.0)?;
    /// assert_eq!((settings.ds_max, settings.max_steps), (0.05, 200));
    /// assert!(matches!(
    ///     settings.set("dsmax", 0.05),
    ///     Err(ContinuationError::UnknownSetting { name, .. }) if name == "dsmax"
    /// ));
    /// # Ok::<(), ContinuationError>(())
    /// ```
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ContinuationError> {
        let count = |value: f64| {
            if value >= 0.0 && value.fract() == 0.0 && value <= u32::MAX as f64 {
                Ok(value as usize)
            } else {
                Err(ContinuationError::InvalidSetting {
                    name: name.to_owned(),
                    value,
                    requirement: "a whole number".into(),
                })
            }
        };
        match name {
            "ds" => self.ds = value,
            "ds_min" => self.ds_min = value,
            "ds_max" => self.ds_max = value,
            "max_steps" => self.max_steps = count(value)?,
            "tolerance" => self.tolerance = value,
            "residual_tolerance" => self.residual_tolerance = value,
            "max_newton_iterations" => self.max_newton_iterations = count(value)?,
            "max_angle" => self.max_angle = value,
            "param_min" => self.param_min = value,
            "param_max" => self.param_max = value,
            "state_bound" => self.state_bound = value,
            "event_tolerance" => self.event_tolerance = value,
            _ => {
                return Err(ContinuationError::UnknownSetting {
                    name: name.to_owned(),
                    known: SETTING_NAMES.iter().map(|n| n.to_string()).collect(),
                })
            }
        }
        Ok(())
    }
}

/// `value` if it is finite or absent, an error naming `name` otherwise.
pub(crate) fn finite_bound(
    name: &str,
    value: Option<f64>,
) -> Result<Option<f64>, ContinuationError> {
    match value {
        Some(v) if !v.is_finite() => Err(ContinuationError::NonFinite {
            name: name.into(),
            value: v,
        }),
        _ => Ok(value),
    }
}

/// Setters of the step control, detection and Newton's tolerances, for a builder whose
/// field `options` has a `settings: Settings` field.
macro_rules! step_setters {
    () => {
        /// Initial arclength step ([`Settings::ds`](crate::Settings::ds), default 0.01).
        pub fn ds(mut self, ds: f64) -> Self {
            self.options.settings.ds = ds;
            self
        }

        /// Smallest step before the run stops ([`Settings::ds_min`](crate::Settings::ds_min)).
        pub fn ds_min(mut self, ds_min: f64) -> Self {
            self.options.settings.ds_min = ds_min;
            self
        }

        /// Largest step ([`Settings::ds_max`](crate::Settings::ds_max), default 0.5).
        pub fn ds_max(mut self, ds_max: f64) -> Self {
            self.options.settings.ds_max = ds_max;
            self
        }

        /// Maximum number of accepted steps ([`Settings::max_steps`](crate::Settings::max_steps)).
        pub fn max_steps(mut self, max_steps: usize) -> Self {
            self.options.settings.max_steps = max_steps;
            self
        }

        /// Which special points to detect ([`Settings::detect`](crate::Settings::detect),
        /// default all).
        pub fn detect(mut self, detect: $crate::Detect) -> Self {
            self.options.settings.detect = detect;
            self
        }

        /// Newton's step tolerance ([`Settings::tolerance`](crate::Settings::tolerance),
        /// default 1e-10).
        pub fn tolerance(mut self, tolerance: f64) -> Self {
            self.options.settings.tolerance = tolerance;
            self
        }

        /// Newton's residual tolerance
        /// ([`Settings::residual_tolerance`](crate::Settings::residual_tolerance), default
        /// 1e-9).
        pub fn residual_tolerance(mut self, tolerance: f64) -> Self {
            self.options.settings.residual_tolerance = tolerance;
            self
        }
    };
}

/// Setters of the output values and the stops of a run that traces one curve, for a
/// builder whose field `options` is a [`RunOptions`].
macro_rules! user_point_setters {
    () => {
        /// Records a `UZ` point where the continuation parameter `name` equals `value`
        /// ([`Settings::at`](crate::Settings::at); repeatable).
        pub fn output_at(mut self, name: &str, value: f64) -> Self {
            self.options.settings.at.push($crate::ParameterValue {
                parameter: name.to_owned(),
                value,
            });
            self
        }

        /// Ends each direction at this special point
        /// ([`Settings::stop_at`](crate::Settings::stop_at); repeatable).
        pub fn stop_at(mut self, at: $crate::StopAt) -> Self {
            self.options.settings.stop_at.push(at);
            self
        }
    };
}

/// Setters of the continuation parameter's bounds, the direction and the whole settings,
/// for a builder whose field `options` is a [`RunOptions`].
macro_rules! run_setters {
    () => {
        /// Bounds of the continuation parameter; both must be finite (default: none).
        pub fn bounds(mut self, min: f64, max: f64) -> Self {
            self.options.min = Some(min);
            self.options.max = Some(max);
            self
        }

        /// Lower bound of the continuation parameter; finite (default: none).
        pub fn min(mut self, min: f64) -> Self {
            self.options.min = Some(min);
            self
        }

        /// Upper bound of the continuation parameter; finite (default: none).
        pub fn max(mut self, max: f64) -> Self {
            self.options.max = Some(max);
            self
        }

        /// Direction of the run (default forward: the parameter increases at the start).
        pub fn direction(mut self, direction: $crate::Direction) -> Self {
            self.options.settings.direction = direction;
            self
        }

        /// Replaces every setting by `settings`; bounds given with `bounds`, `min` or
        /// `max` still apply over them. Later setters change the replaced value.
        pub fn settings(mut self, settings: $crate::Settings) -> Self {
            self.options.settings = settings;
            self
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_setting_is_set_and_others_are_refused() {
        for (k, name) in SETTING_NAMES.iter().enumerate() {
            let mut settings = Settings::default();
            let value = 100.0 + k as f64;
            settings.set(name, value).unwrap();
            assert_eq!(settings.to_json()[name], value, "{name}");
        }
        let mut settings = Settings::default();
        assert_eq!(
            settings.set("max_steps", 2.5),
            Err(ContinuationError::InvalidSetting {
                name: "max_steps".into(),
                value: 2.5,
                requirement: "a whole number".into()
            })
        );
        let e = settings.set("direction", 1.0).unwrap_err().to_string();
        assert!(e.starts_with("there is no setting 'direction'; the settings are: ds, ds_min"));
        assert_eq!(settings, Settings::default());
    }
}
