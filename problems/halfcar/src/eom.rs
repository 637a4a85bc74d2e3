//! The eps-ordered equations of motion (4.3)-(4.4) written once, generic over the scalar:
//! the time integration ([`crate::EquationsOfMotion`]) evaluates them in `f64`, and the
//! forced problems `halfcar-eom-*` ([`HalfCarEom`]) with dual numbers for exact Jacobians.

use std::f64::consts::TAU;

use continuation::{Problem, ProblemInfo, ResponseHarmonic, Scalar};

use crate::{parameters, validate_parameters, Case, Coefficients, PHYSICAL};

/// The coefficients of the equations of motion of a case at one parameter vector, state
/// `y = [z1, z1', z2, z2']` with `' = d/dtau`:
///
/// ```text
/// z1'' + z1 + eps N1(z, z') = g F sin(W tau)
/// z2'' + w2^2 z2 + eps N2(z, z') = g F sin(W tau - phi)
/// ```
///
/// `eps B_k` are stored in `b`, `g F` in `force` (see [`crate::EquationsOfMotion`] for the
/// orderings of the three cases).
#[derive(Clone, Copy, Debug)]
pub struct EomCoefficients<S> {
    /// `eps B_k` at index `k = 1..=14` (index 0 unused, zero).
    pub b: [S; 15],
    /// `w2^2`, the rear linear coefficient.
    pub w2sq: S,
    /// The forcing frequency `W`.
    pub omega: S,
    /// The forcing amplitude `g F` (`g = eps` for the primary cases, `1` for the
    /// superharmonic case).
    pub force: S,
    /// The rear input's phase lag `phi`.
    pub phi: S,
}

impl<S: Scalar> EomCoefficients<S> {
    /// The coefficients of `case` for the parameter vector `p` (not checked: see
    /// [`validate_parameters`]).
    pub fn new(case: Case, p: &[S]) -> Self {
        let o = case.detunings();
        let c = Coefficients::from_physical(&p[o..o + PHYSICAL.len()]);
        let eps = p[case.eps_index()];
        let b = c.b.map(|bk| bk * eps);
        let (w2sq, force) = match case {
            Case::OneToOne => ((c.ratio_squared() - 1.0) * eps + 1.0, c.force * eps),
            Case::OneToThreePrimary => {
                let w2 = eps * p[1] + 3.0;
                (w2 * w2, c.force * eps)
            }
            Case::OneToThreeSuperharmonic => {
                let w2 = -(eps * p[1]) + 3.0;
                (w2 * w2, c.force)
            }
        };
        EomCoefficients {
            b,
            w2sq,
            omega: case.forcing_frequency(p),
            force,
            phi: c.phi,
        }
    }

    /// Writes `y'` for the state `y = [z1, z1', z2, z2']` at time `tau`.
    #[inline]
    pub fn rhs(&self, tau: S, y: &[S], dy: &mut [S]) {
        let b = &self.b;
        let (z1, v1, z2, v2) = (y[0], y[1], y[2], y[3]);
        let (z1c, v1c, z2c, v2c) = (z1 * z1 * z1, v1 * v1 * v1, z2 * z2 * z2, v2 * v2 * v2);
        let phase = self.omega * tau;
        let n1 =
            b[1] * z1c + b[2] * v1 + b[3] * v1c + b[4] * z2 + b[5] * z2c + b[6] * v2 + b[7] * v2c;
        let n2 = b[8] * z1
            + b[9] * z1c
            + b[10] * v1
            + b[11] * v1c
            + b[12] * z2c
            + b[13] * v2
            + b[14] * v2c;
        dy[0] = v1;
        dy[1] = -z1 - n1 + self.force * phase.sin();
        dy[2] = v2;
        dy[3] = -(self.w2sq * z2) - n2 + self.force * (phase - self.phi).sin();
    }
}

/// The equations of motion of a Chapter 4 case as a forced problem `y' = f(y, tau, p)`
/// (`halfcar-eom-1to1`, `halfcar-eom-1to3-primary`, `halfcar-eom-1to3-superharmonic`),
/// with the slow flow's parameters (the same names and order, `eps` included), the forcing
/// period `2 pi / |W|`, and the derived `a1`, `a2`: the harmonics of `z1` and `z2` at the
/// slow flow's response frequencies ([`Case::response_frequencies`]) in the slow-flow
/// convention `z_i ~ p_i cos(w_i tau) + q_i sin(w_i tau)`, `a_i = sqrt(p_i^2 + q_i^2)`.
///
/// Scaling: the equations are those of the multiple-scales ordering, not rescaled, so the
/// slow flow's `(p_i, q_i)` are the response's harmonics themselves to `O(eps)`: with soft
/// forcing (primary cases) the forcing `eps F` and the response `O(1)`; with hard forcing
/// (superharmonic) the response also has the order-one forced parts at `W` (harmonic 1),
/// which `a1`, `a2` at `3 W`, `9 W` leave out. The slow-flow equilibria do not depend on
/// `eps` (their rates are `eps` times those in the slow time), so the same `(p, q)` is
/// compared at every `eps`.
pub struct HalfCarEom {
    case: Case,
    info: ProblemInfo,
    harmonics: [ResponseHarmonic; 2],
}

impl HalfCarEom {
    /// The equations of motion of `case`; parameter defaults as the slow flow's except
    /// `eps = 0.01` (the ordering's small parameter; at `eps = 1` the 1:1 system is
    /// exactly (4.3)-(4.4)).
    pub fn new(case: Case) -> Self {
        let mut parameters = parameters(case);
        let eps = case.eps_index();
        parameters[eps].default = 0.01;
        parameters[eps].description =
            "small parameter of the ordering: eps B_k, W and w2 detuned by eps".into();
        let description = match case {
            Case::OneToOne => {
                "Half car (thesis ch. 4.1), eps-ordered equations of motion (4.3)-(4.4): z1'' + \
                 z1 + eps N1 = eps F sin(W tau), z2'' + w2^2 z2 + eps N2 = eps F sin(W tau - \
                 phi), W = 1 + eps sigma, w2^2 = 1 + eps ((omega2/omega1)^2 - 1); a1, a2 the \
                 harmonics at (W, W), the slow flow halfcar-1to1's amplitudes to O(eps)"
            }
            Case::OneToThreePrimary => {
                "Half car (thesis ch. 4.2.1), eps-ordered equations of motion: soft forcing \
                 eps F, W = 1 + eps sigma1, w2 = 3 + eps sigma2; a1, a2 the harmonics at (W, \
                 3 W), the slow flow halfcar-1to3-primary's amplitudes to O(eps)"
            }
            Case::OneToThreeSuperharmonic => {
                "Half car (thesis ch. 4.2.2), eps-ordered equations of motion: hard forcing F, \
                 3 W = 1 + eps sigma1, w2 = 3 - eps sigma2; a1, a2 the harmonics at (3 W, 9 W) \
                 (the free parts), the slow flow halfcar-1to3-superharmonic's amplitudes to \
                 O(eps)"
            }
        };
        let harmonic = |name: &str, variable: usize, multiple: usize| ResponseHarmonic {
            name: name.to_owned(),
            variable,
            multiple,
        };
        let harmonics = match case {
            Case::OneToOne => [harmonic("a1", 0, 1), harmonic("a2", 2, 1)],
            Case::OneToThreePrimary => [harmonic("a1", 0, 1), harmonic("a2", 2, 3)],
            Case::OneToThreeSuperharmonic => [harmonic("a1", 0, 3), harmonic("a2", 2, 9)],
        };
        HalfCarEom {
            case,
            info: ProblemInfo {
                name: case.eom_name().to_owned(),
                description: description.to_owned(),
                variables: ["z1", "v1", "z2", "v2"].map(String::from).to_vec(),
                parameters,
                derived: Vec::new(),
                start: vec![0.0; 4],
            },
            harmonics,
        }
    }

    /// The resonance case of this problem.
    pub fn case(&self) -> Case {
        self.case
    }
}

impl Problem for HalfCarEom {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }

    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        EomCoefficients::new(self.case, p).rhs(t, x, f)
    }

    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        let w = self.case.forcing_frequency(p);
        let magnitude = if w.re() < 0.0 { -w } else { w };
        Some(magnitude.recip() * TAU)
    }

    fn response_harmonics(&self) -> &[ResponseHarmonic] {
        &self.harmonics
    }

    fn validate(&self, p: &[f64]) -> Result<(), String> {
        validate_parameters(self.case, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EquationsOfMotion;
    use continuation::DynProblem;
    use num_dual::Dual64;

    fn parameters_at(case: Case, eps: f64) -> Vec<f64> {
        let problem = HalfCarEom::new(case);
        let mut p = Problem::info(&problem).default_parameters();
        p[case.eps_index()] = eps;
        p[0] = -20.0;
        if case != Case::OneToOne {
            p[1] = 3.0;
        }
        p
    }

    /// The problem's `f64` and dual evaluations equal the time integration's equations,
    /// and every column of the exact Jacobian (state, time, detuning) a central difference.
    #[test]
    fn rhs_is_the_integrated_equations_and_its_jacobian_a_finite_difference() {
        for case in Case::ALL {
            let problem = HalfCarEom::new(case);
            let p = parameters_at(case, 0.01);
            let eom = EquationsOfMotion::new(case, &p).unwrap();
            let y = [0.11, -0.23, 0.037, 0.29];
            let tau = 1.7;
            let (mut want, mut got) = ([0.0; 4], [0.0; 4]);
            eom.rhs(tau, &y, &mut want);
            problem.rhs_at_f64(&y, tau, &p, &mut got);
            assert_eq!(got, want, "{case:?}");
            // Columns 0..4: the state; 4: the time; 5: the detuning p[0].
            for column in 0..6 {
                let seed = |k: usize| if k == column { 1.0 } else { 0.0 };
                let yd: Vec<Dual64> = (0..4).map(|k| Dual64::new(y[k], seed(k))).collect();
                let td = Dual64::new(tau, seed(4));
                let pd: Vec<Dual64> = (0..p.len())
                    .map(|k| Dual64::new(p[k], if k == 0 { seed(5) } else { 0.0 }))
                    .collect();
                let mut fd = vec![Dual64::from(0.0); 4];
                problem.rhs_at_dual(&yd, td, &pd, &mut fd);
                let h = 1e-6;
                let at = |sign: f64| {
                    let (mut y2, mut t2, mut p2) = (y, tau, p.clone());
                    match column {
                        0..=3 => y2[column] += sign * h,
                        4 => t2 += sign * h,
                        _ => p2[0] += sign * h,
                    }
                    let mut f = [0.0; 4];
                    problem.rhs_at_f64(&y2, t2, &p2, &mut f);
                    f
                };
                let (plus, minus) = (at(1.0), at(-1.0));
                for i in 0..4 {
                    assert_eq!(fd[i].re, want[i]);
                    let difference = (plus[i] - minus[i]) / (2.0 * h);
                    assert!(
                        (fd[i].eps - difference).abs() < 1e-7 * (1.0 + difference.abs()),
                        "{case:?} d f{i} / d column {column}: {} vs {difference}",
                        fd[i].eps
                    );
                }
            }
        }
    }

    /// `T = 2 pi / |W|` with `W` from the resonance condition, and `dT/dsigma` exact.
    #[test]
    fn forcing_period_and_its_derivative() {
        for case in Case::ALL {
            let problem = HalfCarEom::new(case);
            let p = parameters_at(case, 0.01);
            let w = match case {
                Case::OneToThreeSuperharmonic => (1.0 - 0.2) / 3.0,
                _ => 1.0 - 0.2,
            };
            let period = problem.forcing_period_f64(&p).unwrap();
            assert!((period - TAU / w).abs() < 1e-12, "{case:?}: {period}");
            let pd: Vec<Dual64> = (0..p.len())
                .map(|k| Dual64::new(p[k], if k == 0 { 1.0 } else { 0.0 }))
                .collect();
            let slope = problem.forcing_period_dual(&pd).unwrap().eps;
            // dT/dsigma = -2 pi W' / W^2 with W' = eps (or eps / 3).
            let dw = if case == Case::OneToThreeSuperharmonic {
                0.01 / 3.0
            } else {
                0.01
            };
            assert!(
                (slope + TAU * dw / (w * w)).abs() < 1e-12,
                "{case:?}: {slope}"
            );
        }
        // A negative W (a large negative detuning) has the period of |W|.
        let case = Case::OneToOne;
        let mut p = parameters_at(case, 1.0);
        p[0] = -3.0;
        let period = HalfCarEom::new(case).forcing_period_f64(&p).unwrap();
        assert!((period - TAU / 2.0).abs() < 1e-12);
    }

    #[test]
    fn parameters_are_the_slow_flows_and_harmonics_its_response_frequencies() {
        for case in Case::ALL {
            let eom = HalfCarEom::new(case);
            let names: Vec<&str> = Problem::info(&eom)
                .parameters
                .iter()
                .map(|p| p.name.as_str())
                .collect();
            assert_eq!(names, crate::parameter_names(case), "{case:?}");
            // The response frequencies as multiples of W.
            let p = parameters_at(case, 0.01);
            let w = case.forcing_frequency(&p);
            let (w1, w2) = case.response_frequencies(&p);
            let declared = Problem::response_harmonics(&eom);
            let multiples: Vec<f64> = declared.iter().map(|h| h.multiple as f64).collect();
            for (m, ratio) in multiples.iter().zip([w1 / w, w2 / w]) {
                assert!((m - ratio).abs() < 1e-12, "{case:?}: {m} vs {ratio}");
            }
            assert_eq!(
                declared.iter().map(|h| h.variable).collect::<Vec<_>>(),
                [0, 2]
            );
        }
    }
}
