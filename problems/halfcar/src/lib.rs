//! The nonlinear half car of thesis Chapter 4: a sprung mass (heave `y_c`, pitch `theta`) on
//! front and rear suspensions with cubic stiffness and cubic damping, driven by a sinusoidal
//! road whose rear input lags the front by `phi`.
//!
//! In the non-dimensional time `tau = omega1 t` the suspension deflections `z1` (front) and
//! `z2` (rear) obey eqs. (4.3)-(4.4) of the thesis (with the dots read as second derivatives
//! and the `B3, B7, B11, B14` terms as cubed velocities, see `DERIVATION.md`):
//!
//! ```text
//! z1'' + z1 + B1 z1^3 + B2 z1' + B3 z1'^3 + B4 z2 + B5 z2^3 + B6 z2' + B7 z2'^3 = F sin(W tau)
//! z2'' + (w2/w1)^2 z2 + B8 z1 + B9 z1^3 + B10 z1' + B11 z1'^3
//!                     + B12 z2^3 + B13 z2' + B14 z2'^3 = F sin(W tau - phi)
//! ```
//!
//! This crate provides
//! - three [`continuation::Problem`]s, the first-order multiple-scales slow flows in Cartesian
//!   variables `p1, q1, p2, q2` ([`HalfCar`], [`all`]): `halfcar-1to1`,
//!   `halfcar-1to3-primary`, `halfcar-1to3-superharmonic`;
//! - the coefficients `omega1, omega2, B1..B14` computed from the physical parameters
//!   ([`Coefficients`]), generic over the scalar so that every parameter derivative is exact;
//! - a direct time integration of the eps-ordered equations of motion ([`simulate()`], with the
//!   `ode` crate's Dormand-Prince integrator),
//!   the harmonic-amplitude extraction ([`amplitudes`]) and a slow frequency sweep ([`sweep()`]),
//!   which check the slow flows against the original equations;
//! - the reproduction of the thesis's figures 4.3-4.5 ([`reproduce`]): every curve found by
//!   [`continuation::explore`], the limit cycles from its Hopf points, figure panels and a
//!   report next to the printed values.
//!
//! The slow-flow state `(p_i, q_i)` means `z_i ~ p_i cos(w_i tau) + q_i sin(w_i tau)` where `w_i`
//! is the response frequency of mode `i` ([`Case::response_frequencies`]), so the amplitudes
//! extracted from a simulation compare directly with slow-flow equilibria.
//!
//! ```
//! use continuation::DynProblem;
//! use halfcar::{initial_state, simulate, Case, HalfCar, SimulationOptions};
//!
//! let case = Case::OneToThreePrimary;
//! let problem = HalfCar::new(case);
//! let info = problem.info();
//! let mut p = info.default_parameters();
//! p[info.parameter_index("eps").unwrap()] = 0.002; // the multiple-scales ordering
//! p[info.parameter_index("sigma1").unwrap()] = -25.0;
//! // Slow-flow rates at a state (rates per unit tau: eps times d/dT1).
//! let mut f = [0.0; 4];
//! problem.rhs_f64(&[0.02, 0.0, 0.0, 0.0], &p, &mut f);
//! // The equations of motion from the first-order response of a slow-flow state.
//! let y0 = initial_state(case, &p, &[0.0, 0.0214, 0.0, 0.0], 0.0);
//! let options = SimulationOptions { periods: 20, average_periods: 5, ..Default::default() };
//! let sim = simulate(case, &p, y0, &options).unwrap();
//! assert!((sim.amplitudes.a1() - 0.0214).abs() < 0.005);
//! ```
//!
//! Public entry points for other tools (for example `bifurcar reproduce`): [`HalfCar`] /
//! [`all`] (problems), [`slow_flow`] (the right-hand side itself), [`Coefficients`],
//! [`simulate()`], [`sweep()`] / [`sweep_with_progress`], [`amplitudes`], [`fourier`],
//! [`initial_state`] and [`EquationsOfMotion`]. The derivation
//! and the differences from the printed equations are in `DERIVATION.md` beside this crate.

#![warn(missing_docs)]

mod eom;
pub mod reproduce;
mod simulate;

pub use eom::{EomCoefficients, HalfCarEom};
pub use simulate::{
    amplitudes, fourier, initial_state, simulate, sweep, sweep_with_progress, Amplitudes,
    EquationsOfMotion, SimulateError, Simulation, SimulationOptions, SweepOptions, SweepStep,
};

use continuation::{DynProblem, Parameter, Problem, ProblemInfo, Scalar};

/// The three resonance cases of thesis Chapter 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Case {
    /// Section 4.1: primary resonance `W = 1 + eps sigma`, 1:1 internal resonance
    /// (`omega2 = omega1` for `a = b`, front = rear).
    OneToOne,
    /// Section 4.2.1: primary resonance `W = 1 + eps sigma1`, 1:3 internal resonance
    /// `3 omega1 = omega2 - eps sigma2`.
    OneToThreePrimary,
    /// Section 4.2.2: superharmonic resonance `3 W = 1 + eps sigma1`, 1:3 internal resonance
    /// `3 omega1 = omega2 + eps sigma2`; hard (order-one) forcing.
    OneToThreeSuperharmonic,
}

impl Case {
    /// All cases, in registry order.
    pub const ALL: [Case; 3] = [
        Case::OneToOne,
        Case::OneToThreePrimary,
        Case::OneToThreeSuperharmonic,
    ];

    /// The problem name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Case::OneToOne => "halfcar-1to1",
            Case::OneToThreePrimary => "halfcar-1to3-primary",
            Case::OneToThreeSuperharmonic => "halfcar-1to3-superharmonic",
        }
    }

    /// The case whose problem is called `name`.
    pub fn from_name(name: &str) -> Option<Case> {
        Case::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Number of detuning parameters (they come first in the parameter vector).
    pub fn detunings(self) -> usize {
        match self {
            Case::OneToOne => 1,
            _ => 2,
        }
    }

    /// Index of the first physical parameter (`M`) in the parameter vector.
    fn phys(self) -> usize {
        self.detunings()
    }

    /// Index of `eps` in the parameter vector (the last one).
    pub fn eps_index(self) -> usize {
        self.detunings() + PHYSICAL.len()
    }

    /// Number of parameters.
    pub fn n_parameters(self) -> usize {
        self.eps_index() + 1
    }

    /// The equations-of-motion problem of this case ([`HalfCarEom`]).
    pub fn eom_name(self) -> &'static str {
        match self {
            Case::OneToOne => "halfcar-eom-1to1",
            Case::OneToThreePrimary => "halfcar-eom-1to3-primary",
            Case::OneToThreeSuperharmonic => "halfcar-eom-1to3-superharmonic",
        }
    }

    /// Forcing frequency `W` (in units of omega1) for the parameters `p`.
    pub fn forcing_frequency<S: Scalar>(self, p: &[S]) -> S {
        let eps = p[self.eps_index()];
        match self {
            Case::OneToOne | Case::OneToThreePrimary => eps * p[0] + 1.0,
            Case::OneToThreeSuperharmonic => (eps * p[0] + 1.0) / 3.0,
        }
    }

    /// Frequencies at which modes 1 and 2 respond in the slow-flow approximation:
    /// `(W, W)` for 1:1, `(W, 3 W)` for 1:3 primary, `(3 W, 9 W)` for 1:3 superharmonic.
    pub fn response_frequencies(self, p: &[f64]) -> (f64, f64) {
        let w = self.forcing_frequency(p);
        match self {
            Case::OneToOne => (w, w),
            Case::OneToThreePrimary => (w, 3.0 * w),
            Case::OneToThreeSuperharmonic => (3.0 * w, 9.0 * w),
        }
    }
}

/// Physical parameter names, in parameter-vector order after the detunings.
pub const PHYSICAL: [&str; 14] = [
    "M", "I", "a", "b", "K1f", "K1r", "K2f", "K2r", "C1f", "C1r", "C2f", "C2r", "F", "phi",
];

/// The non-dimensional coefficients printed under eq. (4.4), computed from the physical
/// parameters. Index `b[k]` is `B_k` for `k = 1..=14` (`b[0]` is unused and zero).
#[derive(Clone, Copy, Debug)]
pub struct Coefficients<S> {
    /// Front natural frequency `omega1 = sqrt((1/M + a^2/I) K1f)` (rad/s).
    pub omega1: S,
    /// Rear natural frequency `omega2 = sqrt((1/M + b^2/I) K1r)` (rad/s).
    pub omega2: S,
    /// `B_1 .. B_14` at indices 1..=14.
    pub b: [S; 15],
    /// Forcing amplitude `F` of the non-dimensional equations.
    pub force: S,
    /// Rear-wheel phase lag `phi` (rad).
    pub phi: S,
}

impl<S: Scalar> Coefficients<S> {
    /// Computes `omega1, omega2, B1..B14` from the 14 physical parameters in [`PHYSICAL`]
    /// order (`M, I, a, b, K1f, K1r, K2f, K2r, C1f, C1r, C2f, C2r, F, phi`).
    pub fn from_physical(q: &[S]) -> Self {
        let (m, inertia, a, b) = (q[0], q[1], q[2], q[3]);
        let (k1f, k1r, k2f, k2r) = (q[4], q[5], q[6], q[7]);
        let (c1f, c1r, c2f, c2r) = (q[8], q[9], q[10], q[11]);
        let inv_m = m.recip();
        let inv_i = inertia.recip();
        let front = inv_m + a * a * inv_i;
        let cross = inv_m - a * b * inv_i;
        let rear = inv_m + b * b * inv_i;
        let w1sq = front * k1f;
        let w1 = w1sq.sqrt();
        let w2 = (rear * k1r).sqrt();
        // Reciprocals once: a dual division costs several multiplications.
        let inv_w1sq = w1sq.recip();
        let inv_w1 = w1 * inv_w1sq;
        let (fk, fc, fv) = (front * inv_w1sq, front * inv_w1, front * w1);
        let (xk, xc, xv) = (cross * inv_w1sq, cross * inv_w1, cross * w1);
        let (rk, rc, rv) = (rear * inv_w1sq, rear * inv_w1, rear * w1);
        let zero = S::from(0.0);
        let b = [
            zero,
            fk * k2f,
            fc * c1f,
            fv * c2f,
            xk * k1r,
            xk * k2r,
            xc * c1r,
            xv * c2r,
            xk * k1f,
            xk * k2f,
            xc * c1f,
            xv * c2f,
            rk * k2r,
            rc * c1r,
            rv * c2r,
        ];
        Coefficients {
            omega1: w1,
            omega2: w2,
            b,
            force: q[12],
            phi: q[13],
        }
    }

    /// `(omega2/omega1)^2`, the rear linear coefficient of eq. (4.4).
    pub fn ratio_squared(&self) -> S {
        let r = self.omega2 / self.omega1;
        r * r
    }
}

/// `B111 = F / (2 (1 - W'^2))` with `W' = 1/3` (superharmonic case, thesis-notes convention).
pub fn b111<S: Scalar>(force: S) -> S {
    force / (2.0 * (1.0 - 1.0 / 9.0))
}

/// `B222 = F / (2 (omega2^2 - W'^2))` with `omega2 = 3`, `W' = 1/3` (superharmonic case).
pub fn b222<S: Scalar>(force: S) -> S {
    force / (2.0 * (9.0 - 1.0 / 9.0))
}

/// The parameters of the slow flow of `case` with the thesis defaults, in
/// [`parameter_names`] order (shared by the equations of motion, [`HalfCarEom`]).
fn parameters(case: Case) -> Vec<Parameter> {
    let mut parameters = match case {
        Case::OneToOne => vec![Parameter::new(
            "sigma",
            -70.0,
            "detuning of the forcing frequency, W = 1 + eps sigma",
        )],
        Case::OneToThreePrimary => vec![
            Parameter::new("sigma1", -40.0, "external detuning, W = 1 + eps sigma1"),
            Parameter::new(
                "sigma2",
                0.0,
                "internal detuning, omega2/omega1 = 3 + eps sigma2",
            ),
        ],
        Case::OneToThreeSuperharmonic => vec![
            Parameter::new("sigma1", -50.0, "external detuning, 3 W = 1 + eps sigma1"),
            Parameter::new(
                "sigma2",
                0.0,
                "internal detuning, omega2/omega1 = 3 - eps sigma2",
            ),
        ],
    };
    for ((name, value), doc) in PHYSICAL
        .iter()
        .zip(physical_defaults(case))
        .zip(PHYSICAL_DOC)
    {
        parameters.push(Parameter::new(name, value, doc));
    }
    parameters.push(Parameter::new(
        "eps",
        1.0,
        "bookkeeping parameter: slow time T1 = eps tau (slow-flow rates are in tau units)",
    ));
    parameters
}

/// One of the half-car slow flows as a [`continuation::Problem`].
pub struct HalfCar {
    case: Case,
    info: ProblemInfo,
}

/// Thesis defaults of the physical parameters for `case` (recovered `M, I, a, b` from the
/// thesis notes; `F` per case), in [`PHYSICAL`] order.
pub fn physical_defaults(case: Case) -> [f64; 14] {
    let (a, b, force) = match case {
        Case::OneToOne => (1.25, 1.25, 0.008),
        Case::OneToThreePrimary => (1.2, 1.3, 1.0),
        Case::OneToThreeSuperharmonic => (1.2, 1.3, 0.16),
    };
    [
        1250.0, 2000.0, a, b, 9000.0, 9000.0, -5.0e6, -5.0e6, 12000.0, 12000.0, -4000.0, -4000.0,
        force, 0.25,
    ]
}

const PHYSICAL_DOC: [&str; 14] = [
    "sprung mass [kg]",
    "pitch moment of inertia [kg m^2]",
    "distance of the front suspension from the centre of gravity [m]",
    "distance of the rear suspension from the centre of gravity [m]",
    "front linear stiffness [N/m]",
    "rear linear stiffness [N/m]",
    "front cubic stiffness [N/m^3]",
    "rear cubic stiffness [N/m^3]",
    "front linear damping [N s/m]",
    "rear linear damping [N s/m]",
    "front cubic damping [N s^3/m^3]",
    "rear cubic damping [N s^3/m^3]",
    "forcing amplitude F = A W'^2 of the non-dimensional equations [m]",
    "phase lag of the rear road input [rad]",
];

impl HalfCar {
    /// The slow flow of `case` with the thesis defaults.
    pub fn new(case: Case) -> Self {
        let parameters = parameters(case);
        let description = match case {
            Case::OneToOne => {
                "Half car (thesis ch. 4.1): first-order multiple-scales slow flow, primary \
                 resonance W = 1 + eps sigma with 1:1 internal resonance; z_i ~ p_i cos(W tau) \
                 + q_i sin(W tau). Defaults: thesis values, M = 1250, I = 2000, a = b = 1.25, \
                 F = 0.008, phi = 0.25"
            }
            Case::OneToThreePrimary => {
                "Half car (thesis ch. 4.2.1): slow flow at primary resonance W = 1 + eps sigma1 \
                 with 1:3 internal resonance omega2 = 3 + eps sigma2 (imposed); z1 ~ p1 cos(W tau) \
                 + q1 sin(W tau), z2 ~ p2 cos(3 W tau) + q2 sin(3 W tau). Defaults: a = 1.2, \
                 b = 1.3, F = 1"
            }
            Case::OneToThreeSuperharmonic => {
                "Half car (thesis ch. 4.2.2): slow flow at superharmonic resonance 3 W = 1 + \
                 eps sigma1 with 1:3 internal resonance omega2 = 3 - eps sigma2 (imposed), hard \
                 forcing, W' = 1/3 in B111, B222; z1 free part ~ p1 cos(3 W tau) + q1 sin(3 W \
                 tau), z2 ~ p2 cos(9 W tau) + q2 sin(9 W tau). Defaults: a = 1.2, b = 1.3, F = 0.16"
            }
        };
        HalfCar {
            case,
            info: ProblemInfo {
                name: case.name().to_owned(),
                description: description.to_owned(),
                variables: ["p1", "q1", "p2", "q2"].map(String::from).to_vec(),
                parameters,
                derived: ["a1", "a2", "gamma1", "gamma2"].map(String::from).to_vec(),
                start: vec![0.0; 4],
            },
        }
    }

    /// The resonance case of this problem.
    pub fn case(&self) -> Case {
        self.case
    }
}

/// Slow-flow right-hand side of `case` (rates with respect to `tau`, i.e. `eps` times the
/// rates with respect to the slow time `T1`). Shared by [`HalfCar`]'s `Problem::rhs`.
pub fn slow_flow<S: Scalar>(case: Case, x: &[S], p: &[S], f: &mut [S]) {
    let c = Coefficients::from_physical(&p[case.phys()..case.phys() + PHYSICAL.len()]);
    let eps = p[case.eps_index()];
    let b = &c.b;
    let (p1, q1, p2, q2) = (x[0], x[1], x[2], x[3]);
    let r1 = p1 * p1 + q1 * q1;
    let r2 = p2 * p2 + q2 * q2;
    let half_f = c.force * 0.5;
    match case {
        Case::OneToOne => {
            let sigma = p[0];
            // Internal detuning from the physical parameters, (w2/w1)^2 = 1 + 2 delta at
            // eps = 1; like sigma it is a slow quantity (the eps-ordered equations of
            // motion use (w2/w1)^2 = 1 + 2 eps delta).
            let delta = (c.ratio_squared() - 1.0) * 0.5;
            let kappa1 = b[2] * 0.5 + b[3] * r1 * 0.375;
            let nu1 = sigma - b[1] * r1 * 0.375;
            let gk = b[4] * 0.5 + b[5] * r2 * 0.375;
            let gc = b[6] * 0.5 + b[7] * r2 * 0.375;
            let kappa2 = b[13] * 0.5 + b[14] * r2 * 0.375;
            let nu2 = sigma - delta - b[12] * r2 * 0.375;
            let hk = b[8] * 0.5 + b[9] * r1 * 0.375;
            let hc = b[10] * 0.5 + b[11] * r1 * 0.375;
            let (sphi, cphi) = c.phi.sin_cos();
            f[0] = -kappa1 * p1 - nu1 * q1 + gk * q2 - gc * p2 - half_f;
            f[1] = -kappa1 * q1 + nu1 * p1 - gk * p2 - gc * q2;
            f[2] = -kappa2 * p2 - nu2 * q2 + hk * q1 - hc * p1 - half_f * cphi;
            f[3] = -kappa2 * q2 + nu2 * p2 - hk * p1 - hc * q1 - half_f * sphi;
        }
        Case::OneToThreePrimary => {
            let (sigma1, sigma2) = (p[0], p[1]);
            let kappa1 = b[2] * 0.5 + b[3] * r1 * 0.375;
            let nu1 = sigma1 - b[1] * r1 * 0.375;
            let kappa2 = b[13] * 0.5 + b[14] * r2 * (27.0 / 8.0);
            let nu2 = sigma1 * 3.0 - sigma2 - b[12] * r2 * 0.125;
            f[0] = -kappa1 * p1 - nu1 * q1 - half_f;
            f[1] = -kappa1 * q1 + nu1 * p1;
            cubic_coupling(b, p1, q1, kappa2, nu2, p2, q2, f);
        }
        Case::OneToThreeSuperharmonic => {
            let (sigma1, sigma2) = (p[0], p[1]);
            let w = 1.0 / 3.0;
            let (w2, w3) = (w * w, w * w * w);
            let l1 = b111(c.force);
            let l2 = b222(c.force);
            let (l1sq, l2sq) = (l1 * l1, l2 * l2);
            let (l1cu, l2cu) = (l1sq * l1, l2sq * l2);
            let (s3, c3) = (c.phi * 3.0).sin_cos();
            let kappa1 = b[2] * 0.5 + b[3] * r1 * 0.375 + b[3] * l1sq * (3.0 * w2);
            let nu1 = sigma1 - b[1] * r1 * 0.375 - b[1] * l1sq * 3.0;
            let re_e = b[1] * l1cu + l2cu * (b[5] * c3 - b[7] * s3 * w3);
            let im_e = -b[3] * l1cu * w3 - l2cu * (b[5] * s3 + b[7] * c3 * w3);
            let kappa2 = b[13] * 0.5 + b[14] * r2 * (27.0 / 8.0) + b[14] * l2sq * (3.0 * w2);
            let nu2 = sigma1 * 3.0 + sigma2 - b[12] * r2 * 0.125 - b[12] * l2sq;
            f[0] = -kappa1 * p1 - nu1 * q1 - re_e;
            f[1] = -kappa1 * q1 + nu1 * p1 + im_e;
            cubic_coupling(b, p1, q1, kappa2, nu2, p2, q2, f);
        }
    }
    for fi in f.iter_mut() {
        *fi *= eps;
    }
}

/// Rear-mode equations of the 1:3 cases: `c2' = -(kappa2 + i nu2) c2 + (i/24)(B9 - i B11) c1^3`
/// with `c = p - i q`.
#[allow(clippy::too_many_arguments)]
fn cubic_coupling<S: Scalar>(
    b: &[S; 15],
    p1: S,
    q1: S,
    kappa2: S,
    nu2: S,
    p2: S,
    q2: S,
    f: &mut [S],
) {
    // c1^3 = u - i v
    let u = p1 * p1 * p1 - p1 * q1 * q1 * 3.0;
    let v = p1 * p1 * q1 * 3.0 - q1 * q1 * q1;
    let inv24 = 1.0 / 24.0;
    f[2] = -kappa2 * p2 - nu2 * q2 + (b[11] * u + b[9] * v) * inv24;
    f[3] = -kappa2 * q2 + nu2 * p2 - (b[9] * u - b[11] * v) * inv24;
}

/// Amplitudes and phases `(a1, a2, gamma1, gamma2)` of a slow-flow state (thesis phase
/// conventions: 1:1 `gamma2 = theta2 - theta1`; 1:3 `gamma2 = 3 theta1 - theta2` up to the
/// detuning term). Phases are wrapped to `(-pi, pi]`; they are `0` where an amplitude is `0`.
pub fn derived_quantities(case: Case, x: &[f64]) -> [f64; 4] {
    let a1 = x[0].hypot(x[1]);
    let a2 = x[2].hypot(x[3]);
    let g1 = x[1].atan2(x[0]);
    let psi2 = x[3].atan2(x[2]);
    let g2 = match case {
        Case::OneToOne => g1 - psi2,
        _ => psi2 - 3.0 * g1,
    };
    [a1, a2, g1, wrap(g2)]
}

fn wrap(angle: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = angle.rem_euclid(two_pi);
    if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

/// Checks that the parameter vector of `case` is physical; the message names the first
/// offending parameter and its value.
pub fn validate_parameters(case: Case, p: &[f64]) -> Result<(), String> {
    let n = case.n_parameters();
    if p.len() != n {
        return Err(format!(
            "{}: expected {n} parameters, got {}",
            case.name(),
            p.len()
        ));
    }
    let names = parameter_names(case);
    for (name, &value) in names.iter().zip(p) {
        if !value.is_finite() {
            return Err(format!("parameter {name} = {value} is not a finite number"));
        }
    }
    let o = case.phys();
    let positive = [0usize, 1, 2, 3, 4, 5];
    for k in positive {
        if p[o + k] <= 0.0 {
            return Err(format!(
                "parameter {} = {} must be positive",
                PHYSICAL[k],
                p[o + k]
            ));
        }
    }
    for k in [8usize, 9, 12] {
        if p[o + k] < 0.0 {
            return Err(format!(
                "parameter {} = {} must not be negative",
                PHYSICAL[k],
                p[o + k]
            ));
        }
    }
    let eps = p[case.eps_index()];
    if eps <= 0.0 {
        return Err(format!("parameter eps = {eps} must be positive"));
    }
    Ok(())
}

/// Parameter names of `case`, in parameter-vector order.
pub fn parameter_names(case: Case) -> Vec<&'static str> {
    let mut names: Vec<&'static str> = match case {
        Case::OneToOne => vec!["sigma"],
        _ => vec!["sigma1", "sigma2"],
    };
    names.extend(PHYSICAL);
    names.push("eps");
    names
}

impl Problem for HalfCar {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        slow_flow(self.case, x, p, f);
    }

    fn derived(&self, x: &[f64], _p: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&derived_quantities(self.case, x));
    }

    fn validate(&self, p: &[f64]) -> Result<(), String> {
        validate_parameters(self.case, p)
    }
}

/// The three half-car slow flows, then their three equations of motion, for the command
/// line's problem registry.
pub fn all() -> Vec<Box<dyn DynProblem>> {
    let slow = Case::ALL
        .into_iter()
        .map(|case| Box::new(HalfCar::new(case)) as Box<dyn DynProblem>);
    let eom = Case::ALL
        .into_iter()
        .map(|case| Box::new(HalfCarEom::new(case)) as Box<dyn DynProblem>);
    slow.chain(eom).collect()
}

#[cfg(test)]
mod tests;
