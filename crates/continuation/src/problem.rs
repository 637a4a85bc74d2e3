//! The interface a dynamical system implements to be continued: `x' = f(x, p)`, or a
//! forced system `x' = f(x, t, p)` periodic in `t` with a period `T(p)` it declares.
//!
//! A problem writes its right-hand side once, generic over [`Scalar`], so that the engine
//! can evaluate it with plain `f64` and with forward-mode dual numbers (exact Jacobians,
//! second and third directional derivatives for normal forms). [`DynProblem`] is the
//! object-safe view of the same problem that the engine and the command line use.

use num_dual::{Dual, Dual64, DualNum, DualSVec64, HyperDual64, HyperHyperDual64};

use crate::sparsity::Pattern;

/// First-order dual numbers nested five deep: evaluating `f` at `x + t1 u1 + ... + t5 u5`
/// (direction `u_k` seeded at nesting level `k`) gives every mixed partial in `t`, up to
/// the fifth derivative `D^5 f[u1, ..., u5]` (for normal forms of order five).
pub type Dual5 = Dual<Dual<Dual<Dual<Dual64>>>>;

/// Directions a [`DualJacobian`] number carries.
pub const JACOBIAN_DIRECTIONS: usize = 8;

/// A dual number with [`JACOBIAN_DIRECTIONS`] derivative directions: one evaluation gives
/// that many columns of a Jacobian (the constants' derivative parts stay empty, so
/// arithmetic on them costs what `f64` does).
pub type DualJacobian = DualSVec64<JACOBIAN_DIRECTIONS>;

/// A number type a right-hand side can be evaluated with: `f64` or a num-dual dual number.
///
/// Arithmetic with `f64` works on the right-hand side only (`x * 2.0`, not `2.0 * x`);
/// constants are made with `S::from(2.0)`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// A named parameter with its default value and a one-line description.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Name used on the command line (`--set NAME=VALUE`) and in branch files.
    pub name: String,
    /// Default value.
    pub default: f64,
    /// Meaning and unit, for `bifurcar problems`.
    pub description: String,
}

impl Parameter {
    /// A parameter with a name, a default value and a description.
    pub fn new(name: &str, default: f64, description: &str) -> Self {
        Parameter {
            name: name.to_owned(),
            default,
            description: description.to_owned(),
        }
    }
}

/// Names, defaults and documentation of a problem.
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemInfo {
    /// Name used on the command line, e.g. `duffing`.
    pub name: String,
    /// One-paragraph description (equations, source).
    pub description: String,
    /// State variable names, in the order of `x`.
    pub variables: Vec<String>,
    /// Parameters, in the order of `p`.
    pub parameters: Vec<Parameter>,
    /// Names of derived output quantities (amplitudes, phases), in the order of
    /// [`Problem::derived`]'s output.
    pub derived: Vec<String>,
    /// Default initial guess of the state for the default parameters.
    pub start: Vec<f64>,
}

impl ProblemInfo {
    /// Dimension of the state.
    pub fn dim(&self) -> usize {
        self.variables.len()
    }

    /// Index of a parameter by name.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// Index of a state variable by name.
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v == name)
    }

    /// The default parameter vector.
    pub fn default_parameters(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.default).collect()
    }
}

/// A harmonic of a forced response that a problem asks for as a derived quantity of its
/// forced runs: the amplitude `sqrt(p^2 + q^2)` of `x_variable(t) ~ p cos(k w t) + q sin(k w t)`,
/// the part of the variable at `k = multiple` times the forcing frequency `w = 2 pi / T`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ResponseHarmonic {
    /// Name of the derived quantity in the branch file (e.g. `a1`).
    pub name: String,
    /// Index of the state variable.
    pub variable: usize,
    /// The multiple `k >= 1` of the forcing frequency.
    pub multiple: usize,
}

/// A system `x' = f(x, p)` written once, generic over the scalar type.
///
/// Implement this for your own systems; the engine uses it through [`DynProblem`], which
/// every `Problem` implements automatically.
pub trait Problem: Send + Sync {
    /// Names, defaults and documentation.
    fn info(&self) -> &ProblemInfo;

    /// Writes `f(x, p)` into `f`. `x` has `info().dim()` entries, `p` one per parameter.
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]);

    /// Writes `f(x, t, p)` of a forced system into `f`; the default ignores `t` and
    /// writes [`rhs`](Self::rhs). A forced system implements this, [`rhs`](Self::rhs) as
    /// its value at `t = 0`, and [`forcing_period`](Self::forcing_period).
    fn rhs_at<S: Scalar>(&self, x: &[S], _t: S, p: &[S], f: &mut [S]) {
        self.rhs(x, p, f)
    }

    /// The forcing period `T(p)` of a forced system, `None` for an autonomous one (the
    /// default). `f(x, t + T(p), p) = f(x, t, p)` must hold; a value that is not positive
    /// and finite is refused by the runs that need it.
    fn forcing_period<S: Scalar>(&self, _p: &[S]) -> Option<S> {
        None
    }

    /// Writes the derived quantities named in `info().derived` into `out`.
    fn derived(&self, _x: &[f64], _p: &[f64], _out: &mut [f64]) {}

    /// The harmonics of a forced response recorded as derived quantities of its forced
    /// runs, beside the first harmonic of every variable (none by default).
    fn response_harmonics(&self) -> &[ResponseHarmonic] {
        &[]
    }

    /// Names of the events: functions of the state and parameters whose zeros along a
    /// branch of equilibria or a codim-2 curve are located as `UZ` points (none by
    /// default).
    fn events(&self) -> &[String] {
        &[]
    }

    /// Writes the values of the [`events`](Self::events) into `out`.
    fn event_values(&self, _x: &[f64], _p: &[f64], _out: &mut [f64]) {}

    /// Checks a parameter vector before a run; the message names the offending parameter.
    fn validate(&self, _p: &[f64]) -> Result<(), String> {
        Ok(())
    }

    /// The structure of `f_x`: every entry that can be non-zero for some `x` and `p`
    /// (`None`, the default: dense). A declared pattern lets large systems use compressed
    /// Jacobians and sparse factorisations; an entry missing from it is a wrong Jacobian.
    fn jacobian_pattern(&self) -> Option<Pattern> {
        None
    }
}

/// Object-safe view of a [`Problem`]: the right-hand side at each scalar type the engine
/// needs. Implemented for every `Problem`; implement it directly only for systems whose
/// right-hand side is not generic (then derivatives must still be exact).
pub trait DynProblem: Send + Sync {
    /// Names, defaults and documentation.
    fn info(&self) -> &ProblemInfo;
    /// `f(x, p)` in `f64`.
    fn rhs_f64(&self, x: &[f64], p: &[f64], f: &mut [f64]);
    /// `f` with first-order dual numbers (one directional derivative).
    fn rhs_dual(&self, x: &[Dual64], p: &[Dual64], f: &mut [Dual64]);
    /// `f` with hyper-dual numbers (second mixed directional derivative).
    fn rhs_hyperdual(&self, x: &[HyperDual64], p: &[HyperDual64], f: &mut [HyperDual64]);
    /// `f` with hyper-hyper-dual numbers (third mixed directional derivative).
    fn rhs_hyperhyperdual(
        &self,
        x: &[HyperHyperDual64],
        p: &[HyperHyperDual64],
        f: &mut [HyperHyperDual64],
    );
    /// `f` with [`Dual5`] numbers (mixed derivatives up to order five).
    fn rhs_dual5(&self, x: &[Dual5], p: &[Dual5], f: &mut [Dual5]);
    /// `f(x, t, p)` of a forced system in `f64` (`f(x, p)` for an autonomous one).
    fn rhs_at_f64(&self, x: &[f64], t: f64, p: &[f64], f: &mut [f64]);
    /// `f(x, t, p)` with first-order dual numbers (a derivative in `x`, `t` or `p`).
    fn rhs_at_dual(&self, x: &[Dual64], t: Dual64, p: &[Dual64], f: &mut [Dual64]);
    /// `f(x, t, p)` with [`DualJacobian`] numbers (up to [`JACOBIAN_DIRECTIONS`]
    /// derivatives in `x`, `t` or `p` at once).
    fn rhs_at_dual_jacobian(
        &self,
        x: &[DualJacobian],
        t: DualJacobian,
        p: &[DualJacobian],
        f: &mut [DualJacobian],
    );
    /// The forcing period `T(p)`, `None` for an autonomous system.
    fn forcing_period_f64(&self, p: &[f64]) -> Option<f64>;
    /// `T(p)` with first-order dual numbers (its derivative in a parameter).
    fn forcing_period_dual(&self, p: &[Dual64]) -> Option<Dual64>;
    /// Derived output quantities.
    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]);
    /// The harmonics of a forced response recorded as derived quantities.
    fn response_harmonics(&self) -> &[ResponseHarmonic];
    /// Names of the events.
    fn events(&self) -> &[String];
    /// Values of the events.
    fn event_values(&self, x: &[f64], p: &[f64], out: &mut [f64]);
    /// Parameter check before a run.
    fn validate(&self, p: &[f64]) -> Result<(), String>;
    /// The structure of `f_x`, `None` when dense.
    fn jacobian_pattern(&self) -> Option<Pattern>;
}

impl<P: Problem> DynProblem for P {
    fn info(&self) -> &ProblemInfo {
        Problem::info(self)
    }
    #[inline]
    fn rhs_f64(&self, x: &[f64], p: &[f64], f: &mut [f64]) {
        self.rhs(x, p, f)
    }
    #[inline]
    fn rhs_dual(&self, x: &[Dual64], p: &[Dual64], f: &mut [Dual64]) {
        self.rhs(x, p, f)
    }
    fn rhs_hyperdual(&self, x: &[HyperDual64], p: &[HyperDual64], f: &mut [HyperDual64]) {
        self.rhs(x, p, f)
    }
    fn rhs_hyperhyperdual(
        &self,
        x: &[HyperHyperDual64],
        p: &[HyperHyperDual64],
        f: &mut [HyperHyperDual64],
    ) {
        self.rhs(x, p, f)
    }
    fn rhs_dual5(&self, x: &[Dual5], p: &[Dual5], f: &mut [Dual5]) {
        self.rhs(x, p, f)
    }
    #[inline]
    fn rhs_at_f64(&self, x: &[f64], t: f64, p: &[f64], f: &mut [f64]) {
        self.rhs_at(x, t, p, f)
    }
    #[inline]
    fn rhs_at_dual(&self, x: &[Dual64], t: Dual64, p: &[Dual64], f: &mut [Dual64]) {
        self.rhs_at(x, t, p, f)
    }
    fn rhs_at_dual_jacobian(
        &self,
        x: &[DualJacobian],
        t: DualJacobian,
        p: &[DualJacobian],
        f: &mut [DualJacobian],
    ) {
        self.rhs_at(x, t, p, f)
    }
    fn forcing_period_f64(&self, p: &[f64]) -> Option<f64> {
        self.forcing_period(p)
    }
    fn forcing_period_dual(&self, p: &[Dual64]) -> Option<Dual64> {
        self.forcing_period(p)
    }
    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        Problem::derived(self, x, p, out)
    }
    fn response_harmonics(&self) -> &[ResponseHarmonic] {
        Problem::response_harmonics(self)
    }
    fn events(&self) -> &[String] {
        Problem::events(self)
    }
    fn event_values(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        Problem::event_values(self, x, p, out)
    }
    fn validate(&self, p: &[f64]) -> Result<(), String> {
        Problem::validate(self, p)
    }
    fn jacobian_pattern(&self) -> Option<Pattern> {
        Problem::jacobian_pattern(self)
    }
}
