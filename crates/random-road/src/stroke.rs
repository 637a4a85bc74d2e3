//! The MR damper alone under a sinusoidal stroke (thesis fig. 2.2): the modified Bouc-Wen
//! model of [`crate::params::Damper`] with the body end fixed and the piston end driven by
//! `x(t) = X sin(2 pi f t)`, integrated with RK4 until the hysteresis loop is periodic.

use crate::model::damper_nonlinear;
use crate::params::Damper;
use serde::Serialize;

/// A sinusoidal stroke `x(t) = amplitude sin(2 pi frequency t)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stroke {
    /// Amplitude \[m\].
    pub amplitude: f64,
    /// Frequency \[Hz\].
    pub frequency: f64,
}

impl Stroke {
    /// The experiment of fig. 2.2: 5 mm at 1 Hz.
    pub const THESIS: Stroke = Stroke {
        amplitude: 0.005,
        frequency: 1.0,
    };
}

/// Bad stroke settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StrokeError {
    /// Amplitude or frequency not a positive finite number.
    #[error("stroke {name} {value} is not a positive finite number")]
    NotPositive {
        /// `amplitude` or `frequency`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

/// One sample of the loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LoopSample {
    /// Time within the recorded period \[s\].
    pub time: f64,
    /// Piston displacement \[m\].
    pub displacement: f64,
    /// Piston velocity \[m/s\].
    pub velocity: f64,
    /// Damper force U \[N\].
    pub force: f64,
}

/// The periodic response of one damper over one period of the stroke.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HysteresisLoop {
    /// Coil current \[A\].
    pub current: f64,
    /// The samples over the last integrated period, in time order.
    pub samples: Vec<LoopSample>,
}

impl HysteresisLoop {
    /// Largest |force| over the period \[N\].
    pub fn peak_force(&self) -> f64 {
        self.samples
            .iter()
            .map(|s| s.force.abs())
            .fold(0.0, f64::max)
    }

    /// Energy dissipated per cycle, the loop area `oint U dx` \[J\].
    pub fn dissipated_energy(&self) -> f64 {
        let n = self.samples.len();
        (0..n)
            .map(|i| {
                let (a, b) = (&self.samples[i], &self.samples[(i + 1) % n]);
                0.5 * (a.force + b.force) * (b.displacement - a.displacement)
            })
            .sum()
    }
}

/// RK4 steps per period of the stroke.
const STEPS_PER_PERIOD: usize = 20_000;
/// Every how many steps a sample is kept.
const SAMPLE_EVERY: usize = 50;
/// Periods integrated before the recorded one (the internal state starts at rest).
const SETTLING_PERIODS: usize = 3;

/// The hysteresis loop of `damper` under `stroke`: the internal node `y` and the hysteretic
/// variable `z` start at zero, `SETTLING_PERIODS` periods are discarded and the next one
/// is recorded (400 samples).
pub fn hysteresis_loop(damper: &Damper, stroke: &Stroke) -> Result<HysteresisLoop, StrokeError> {
    loop_after(damper, stroke, SETTLING_PERIODS)
}

/// The loop over the period after `settling` discarded periods.
fn loop_after(
    damper: &Damper,
    stroke: &Stroke,
    settling: usize,
) -> Result<HysteresisLoop, StrokeError> {
    for (name, value) in [
        ("amplitude", stroke.amplitude),
        ("frequency", stroke.frequency),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(StrokeError::NotPositive { name, value });
        }
    }
    let omega = std::f64::consts::TAU * stroke.frequency;
    let dt = 1.0 / (stroke.frequency * STEPS_PER_PERIOD as f64);
    let piston = |t: f64| {
        let (s, c) = (omega * t).sin_cos();
        (stroke.amplitude * s, stroke.amplitude * omega * c)
    };
    // State (y, z); the body end is fixed at 0.
    let rate = |t: f64, y: f64, z: f64| {
        let (w, w_dot) = piston(t);
        let (y_dot, _, z_dot) = damper_nonlinear(damper, 0.0, 0.0, w, w_dot, y, z);
        (y_dot, z_dot)
    };
    let (mut y, mut z) = (0.0, 0.0);
    let mut samples = Vec::new();
    let total = (settling + 1) * STEPS_PER_PERIOD;
    let recorded_from = settling * STEPS_PER_PERIOD;
    for step in 0..total {
        let t = step as f64 * dt;
        if step >= recorded_from && (step - recorded_from) % SAMPLE_EVERY == 0 {
            let (w, w_dot) = piston(t);
            let (_, force, _) = damper_nonlinear(damper, 0.0, 0.0, w, w_dot, y, z);
            samples.push(LoopSample {
                time: t - recorded_from as f64 * dt,
                displacement: w,
                velocity: w_dot,
                force,
            });
        }
        let (k1y, k1z) = rate(t, y, z);
        let (k2y, k2z) = rate(t + 0.5 * dt, y + 0.5 * dt * k1y, z + 0.5 * dt * k1z);
        let (k3y, k3z) = rate(t + 0.5 * dt, y + 0.5 * dt * k2y, z + 0.5 * dt * k2z);
        let (k4y, k4z) = rate(t + dt, y + dt * k3y, z + dt * k3z);
        y += dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        z += dt / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
    }
    Ok(HysteresisLoop {
        current: damper.current,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn half_amp() -> Damper {
        Damper::table_2_1().remove(1)
    }

    /// Without the Bouc-Wen element (alpha = 0) the damper is linear: the steady force is
    /// `W |K2 + i w C2 (K1 + i w C1) / (K1 + i w (C1 + C2))|` in amplitude (phasor solution
    /// of `(C1 + C2) y' = K1 (x - y) + C1 x'`, `U = K2 x + C2 y'`).
    #[test]
    fn linear_damper_matches_the_phasor_amplitude() {
        let mut d = half_amp();
        d.alpha = 0.0;
        let stroke = Stroke {
            amplitude: 0.005,
            frequency: 1.0,
        };
        let w = std::f64::consts::TAU;
        let (k1, c1, k2, c2) = (d.k1, d.c1, d.k2, d.c2);
        // Y/X = (K1 + i w C1) / (K1 + i w (C1 + C2)), U/X = K2 + i w C2 Y/X.
        let (nr, ni) = (k1, w * c1);
        let (dr, di) = (k1, w * (c1 + c2));
        let den = dr * dr + di * di;
        let (yr, yi) = ((nr * dr + ni * di) / den, (ni * dr - nr * di) / den);
        let (ur, ui) = (k2 - w * c2 * yi, w * c2 * yr);
        let expected = stroke.amplitude * (ur * ur + ui * ui).sqrt();
        let l = hysteresis_loop(&d, &stroke).unwrap();
        let peak = l.peak_force();
        // 400 samples a period: the sampled peak is within 1 - cos(pi/400) of the true one.
        assert!(
            ((peak - expected) / expected).abs() < 1e-4,
            "{peak} vs {expected}"
        );
    }

    #[test]
    fn loops_are_periodic_dissipative_and_stronger_with_the_bouc_wen_element() {
        let stroke = Stroke::THESIS;
        for d in Damper::table_2_1() {
            let l = hysteresis_loop(&d, &stroke).unwrap();
            assert_eq!(l.samples.len(), STEPS_PER_PERIOD / SAMPLE_EVERY);
            // A damper takes energy out of the stroke every cycle.
            assert!(l.dissipated_energy() > 0.0, "{}", l.current);
            let mut linear = d.clone();
            linear.alpha = 0.0;
            let lin = hysteresis_loop(&linear, &stroke).unwrap();
            assert!(
                l.dissipated_energy() > lin.dissipated_energy(),
                "{} A",
                l.current
            );
            // Periodic: the period after one more settling period is the same loop.
            let later = loop_after(&d, &stroke, SETTLING_PERIODS + 1).unwrap();
            let change = l
                .samples
                .iter()
                .zip(&later.samples)
                .map(|(a, b)| (a.force - b.force).abs())
                .fold(0.0, f64::max);
            assert!(change < 1e-6 * l.peak_force(), "{} A: {change}", l.current);
        }
    }

    #[test]
    fn bad_strokes_are_named_errors() {
        let d = half_amp();
        let e = hysteresis_loop(
            &d,
            &Stroke {
                amplitude: -1.0,
                frequency: 1.0,
            },
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "stroke amplitude -1 is not a positive finite number"
        );
        assert!(hysteresis_loop(
            &d,
            &Stroke {
                amplitude: 0.01,
                frequency: f64::NAN
            }
        )
        .is_err());
    }
}
