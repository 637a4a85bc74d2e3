//! The equation of motion of the forced Duffing oscillator, scaled so that the `duffing`
//! sample ([`crate::Duffing`]) is its primary-resonance slow flow, and the leading-order
//! response of a slow-flow state.

use std::f64::consts::TAU;

use continuation::{Parameter, Problem, ProblemInfo, ResponseHarmonic, Scalar};

/// The forced Duffing oscillator `x'' + 2 eps mu x' + x + eps alpha x^3 = eps k cos(Omega t)`,
/// `Omega = 1 + eps sigma`, as the first-order system in `(x, v = x')` with the forcing
/// period `2 pi / Omega` (`duffing-eom`). Its parameters are the slow flow's (`sigma`,
/// `mu`, `alpha`, `k`, by the same names and in the same order), then `eps`.
///
/// Scaling: first-order multiple scales with the slow time `eps t` give the slow flow
/// [`crate::Duffing`] for `x = -(p cos(Omega t) + q sin(Omega t)) + O(eps)`
/// ([`DuffingEom::leading_order`]); its equilibria do not depend on `eps`, and its
/// amplitude `sqrt(p^2 + q^2)` is the derived `a` of a forced run, the first harmonic of
/// `x` at `Omega`, to `O(eps)`.
pub struct DuffingEom {
    info: ProblemInfo,
    harmonics: [ResponseHarmonic; 1],
}

impl DuffingEom {
    /// The name of the problem in the registry.
    pub const NAME: &'static str = "duffing-eom";

    /// The leading-order response `(x, v)` at time `t` of the slow-flow state `(p, q)` at
    /// the parameters `p` (this problem's order): `x = -(p cos(Omega t) + q sin(Omega t))`
    /// and `v = x'`.
    pub fn leading_order(parameters: &[f64], [p, q]: [f64; 2], t: f64) -> [f64; 2] {
        let omega = forcing_frequency(parameters);
        let (sin, cos) = (omega * t).sin_cos();
        [-(p * cos + q * sin), omega * (p * sin - q * cos)]
    }
}

impl Default for DuffingEom {
    /// The slow flow's defaults and `eps = 0.01`.
    fn default() -> Self {
        let mut parameters = crate::Duffing::default().info.parameters;
        parameters[0].description =
            "detuning of the forcing frequency, Omega = 1 + eps sigma".into();
        parameters.push(Parameter::new(
            "eps",
            0.01,
            "small parameter of the scaling: damping, cubic stiffness, forcing and detuning are eps times the slow flow's",
        ));
        DuffingEom {
            info: ProblemInfo {
                name: Self::NAME.to_owned(),
                description: "Forced Duffing oscillator, the equation of motion of the duffing \
                              slow flow: x'' + 2 eps mu x' + x + eps alpha x^3 = eps k \
                              cos(Omega t), Omega = 1 + eps sigma; x = -(p cos(Omega t) + q \
                              sin(Omega t)) + O(eps), so a, the first harmonic of x, is the \
                              slow flow's amplitude to O(eps)"
                    .to_owned(),
                variables: vec!["x".to_owned(), "v".to_owned()],
                parameters,
                derived: Vec::new(),
                start: vec![0.0, 0.0],
            },
            harmonics: [ResponseHarmonic {
                name: "a".to_owned(),
                variable: 0,
                multiple: 1,
            }],
        }
    }
}

/// Index of `eps` in the parameter vector (after the slow flow's four).
const EPS: usize = 4;

/// `Omega = 1 + eps sigma`.
fn forcing_frequency<S: Scalar>(p: &[S]) -> S {
    p[EPS] * p[0] + 1.0
}

impl Problem for DuffingEom {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }

    fn rhs_at<S: Scalar>(&self, y: &[S], t: S, p: &[S], f: &mut [S]) {
        let (x, v) = (y[0], y[1]);
        let (mu, alpha, k, eps) = (p[1], p[2], p[3], p[EPS]);
        let forcing = k * (forcing_frequency(p) * t).cos();
        f[0] = v;
        f[1] = -x + eps * (forcing - mu * v * 2.0 - alpha * x * x * x);
    }

    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        Some(forcing_frequency(p).recip() * TAU)
    }

    fn response_harmonics(&self) -> &[ResponseHarmonic] {
        &self.harmonics
    }

    fn validate(&self, p: &[f64]) -> Result<(), String> {
        let omega = forcing_frequency(p);
        if omega > 0.0 {
            Ok(())
        } else {
            Err(format!(
                "the forcing frequency Omega = 1 + eps sigma = 1 + {} * {} = {omega} is not \
                 positive",
                p[EPS], p[0]
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Duffing;
    use continuation::DynProblem;

    /// `N` equally spaced samples of one forcing period: the trapezoidal rule on them is
    /// exact for the trigonometric polynomials of degree below `N`.
    const N: usize = 64;

    /// The coefficients `(c, s)` of `cos(Omega t)` and `sin(Omega t)` in `g(t)`, over one
    /// period of `Omega`.
    fn first_harmonic(omega: f64, g: impl Fn(f64) -> f64) -> (f64, f64) {
        let (mut c, mut s) = (0.0, 0.0);
        for j in 0..N {
            let theta = TAU * j as f64 / N as f64;
            let value = g(theta / omega);
            c += value * theta.cos();
            s += value * theta.sin();
        }
        (2.0 * c / N as f64, 2.0 * s / N as f64)
    }

    fn parameters(sigma: f64, eps: f64) -> Vec<f64> {
        let mut p = Problem::info(&DuffingEom::default()).default_parameters();
        p[0] = sigma;
        p[EPS] = eps;
        p
    }

    #[test]
    fn parameters_are_the_slow_flows_then_eps_and_a_is_the_first_harmonic_of_x() {
        let eom = DuffingEom::default();
        let slow = Duffing::default();
        let names = |info: &ProblemInfo| -> Vec<String> {
            info.parameters.iter().map(|p| p.name.clone()).collect()
        };
        let mut want = names(Problem::info(&slow));
        want.push("eps".to_owned());
        assert_eq!(names(Problem::info(&eom)), want);
        assert_eq!(
            Problem::response_harmonics(&eom),
            [ResponseHarmonic {
                name: Problem::info(&slow).derived[0].clone(),
                variable: 0,
                multiple: 1,
            }]
        );
        let p = parameters(0.7, 0.02);
        let period = eom.forcing_period_f64(&p).unwrap();
        assert!((period - TAU / 1.014).abs() < 1e-14, "{period}");
    }

    /// The leading-order response of `(p, q)` has first harmonic `(-p, -q)` in `x`, so
    /// amplitude `sqrt(p^2 + q^2)`, the slow flow's derived `a`; no other harmonic; and
    /// `v` is the time derivative of `x` (central differences).
    #[test]
    fn leading_order_first_harmonic_is_the_slow_flow_amplitude() {
        let slow = Duffing::default();
        for (sigma, eps, state) in [
            (0.6, 0.01, [0.3, -0.8]),
            (-1.0, 0.05, [-0.02, 0.11]),
            (2.5, 0.001, [1.2, 0.4]),
        ] {
            let p = parameters(sigma, eps);
            let omega = 1.0 + eps * sigma;
            let x = |t: f64| DuffingEom::leading_order(&p, state, t)[0];
            let (c, s) = first_harmonic(omega, x);
            assert!((c + state[0]).abs() < 1e-14 && (s + state[1]).abs() < 1e-14);
            let mut a = [0.0];
            DynProblem::derived(&slow, &state, &p[..4], &mut a);
            assert!(
                (c.hypot(s) - a[0]).abs() < 1e-14,
                "{} vs {}",
                c.hypot(s),
                a[0]
            );
            let energy: f64 = (0..N)
                .map(|j| x(TAU * j as f64 / (N as f64 * omega)).powi(2))
                .sum::<f64>()
                / N as f64;
            assert!(
                (energy - a[0] * a[0] / 2.0).abs() < 1e-14,
                "other harmonics"
            );
            for t in [0.0, 0.4, 2.9] {
                let h = 1e-5;
                let slope = (x(t + h) - x(t - h)) / (2.0 * h);
                let v = DuffingEom::leading_order(&p, state, t)[1];
                assert!((slope - v).abs() < 1e-9, "t {t}: {slope} vs {v}");
            }
        }
    }

    /// The scaling, checked on the equation itself: on the leading-order response the
    /// residual `r = v' - f_v(x, v, t)` of the equations of motion has the first-harmonic
    /// coefficients `(c, s) = 2 eps (q', -p')` with `(p', q')` the slow flow's right-hand
    /// side, up to the exact remainder `eps^2 sigma (sigma p - 2 mu q, sigma q + 2 mu p)`
    /// (from `1 - Omega^2 = -2 eps sigma - eps^2 sigma^2` and `x' = Omega (...)`): the
    /// solvability condition of multiple scales, so the slow flow's equilibria are the
    /// response's leading order.
    #[test]
    fn first_harmonic_of_the_residual_is_the_slow_flow() {
        let eom = DuffingEom::default();
        let slow = Duffing::default();
        for (sigma, eps, state) in [
            (0.6, 0.01, [0.3, -0.8]),
            (-1.0, 0.05, [-0.02, 0.11]),
            (2.5, 0.2, [1.2, 0.4]),
        ] {
            let p = parameters(sigma, eps);
            let omega = 1.0 + eps * sigma;
            let residual = |t: f64| {
                let y = DuffingEom::leading_order(&p, state, t);
                // v' of the leading order is -Omega^2 x.
                let mut f = [0.0; 2];
                eom.rhs_at_f64(&y, t, &p, &mut f);
                assert_eq!(f[0], y[1]);
                -omega * omega * y[0] - f[1]
            };
            let (c, s) = first_harmonic(omega, residual);
            let mut rate = [0.0; 2];
            DynProblem::rhs_f64(&slow, &state, &p[..4], &mut rate);
            let (mu, [pp, qq]) = (p[1], state);
            let want = [
                2.0 * eps * rate[1] + eps * eps * sigma * (sigma * pp - 2.0 * mu * qq),
                -2.0 * eps * rate[0] + eps * eps * sigma * (sigma * qq + 2.0 * mu * pp),
            ];
            assert!(
                (c - want[0]).abs() < 1e-14 && (s - want[1]).abs() < 1e-14,
                "sigma {sigma}, eps {eps}: ({c}, {s}) vs {want:?}"
            );
        }
    }

    #[test]
    fn a_forcing_frequency_that_is_not_positive_is_refused() {
        let eom = DuffingEom::default();
        assert!(Problem::validate(&eom, &parameters(-50.0, 0.01)).is_ok());
        assert_eq!(
            Problem::validate(&eom, &parameters(-200.0, 0.01)).unwrap_err(),
            "the forcing frequency Omega = 1 + eps sigma = 1 + 0.01 * -200 = -1 is not positive"
        );
    }
}
