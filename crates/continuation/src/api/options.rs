//! The run options the builders share: the parameter bounds, given separately so that
//! their finiteness can be checked, over a [`Settings`] value; and the macros that give
//! every builder the same setters.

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

/// Setters of the step control and detection, for a builder whose field `options` has a
/// `settings: Settings` field.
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
