//! Two-parameter continuation of fold (LP) and Hopf (H) curves of equilibria, with
//! detection and location of their codimension-two points and normal-form coefficients.
//!
//! Both curves are followed on *minimally augmented* systems (Govaerts, Numerical Methods
//! for Bifurcations of Dynamical Equilibria, SIAM 2000; as in MATCONT): the state `x` and
//! the two parameters are augmented by one (fold) or two (Hopf) scalar equations read off
//! a bordered linear system, so the extended system has only `n + 1` or `n + 2`
//! equations, is regular at the curve, and needs no eigenvectors as unknowns:
//!
//! - fold curve ([`continue_fold_curve`]), unknowns `(x, p1, p2)`: `f = 0`, `g = 0` with
//!   `[[f_x, b], [c^T, 0]] [v; g] = [0; 1]`;
//! - Hopf curve ([`continue_hopf_curve`]), unknowns `(x, p1, p2, kappa)`: `f = 0` and two
//!   entries of the `2 x 2` block `G` of `[[f_x^2 + kappa I, B], [C^T, 0]] [V; G] = [0; I]`.
//!   `f_x^2 + kappa I` has a two-dimensional kernel exactly when `f_x` has eigenvalues
//!   `+-i sqrt(kappa)` (`kappa = omega^2 > 0`, Hopf) or `+-sqrt(-kappa)` (`kappa < 0`,
//!   neutral saddle); the system stays regular through a Bogdanov-Takens point
//!   (`kappa = 0`), so the curve continues from the Hopf into the neutral-saddle part.
//!   This formulation is chosen over the standard one with the complex eigenvector as
//!   unknown (`3 n + 2` equations) because it keeps the system small, gives `omega^2`
//!   directly as the BT test function, and is MATCONT's (Govaerts, section 4.4).
//!
//! The derivatives of the bordered quantities are exact: `g_z = -w^T (f_x)_z v` with `w`
//! from the transposed system, and `(f_x)_z v` from hyper-dual second derivatives in all
//! `n + 2` directions (state and both parameters). The borders are replaced by the
//! current null vectors after every accepted step.
//!
//! Test functions (sign changes between accepted points, located by Brent's method on
//! corrected points of the curve):
//!
//! - fold curve: cusp `CP` (`<w, B(v, v)>` with unit `v`, `w`), Bogdanov-Takens `BT`
//!   (`<w, v>`), zero-Hopf `ZH` (`prod (lambda_i + lambda_j)` over the eigenvalues other
//!   than the zero one; a real pair `+-mu` is a neutral saddle and is dropped);
//! - Hopf curve: `BT` (`kappa`), `ZH` (`det f_x / kappa`, the product of the eigenvalues
//!   other than the critical pair), generalised Hopf `GH` (first Lyapunov coefficient
//!   `l1`, where `kappa > 0`), double Hopf `HH` (`prod (lambda_i + lambda_j)` over the
//!   eigenvalues other than the critical pair; real pairs are dropped).
//!
//! A point's `stable` flag and `unstable` count refer to the eigenvalues other than the
//! critical ones (the zero eigenvalue on a fold curve, the pair `+-i omega` or `+-mu` on
//! a Hopf curve), which are zero only to Newton's tolerance: `stable` means the fold or
//! Hopf point lies on the boundary of an otherwise stable equilibrium.
//!
//! Coefficients: the cusp coefficient `c` at CP and `(a, b)` at BT (module
//! [`coefficients`]), the second Lyapunov coefficient `l2` at GH (module [`lyapunov`]).

pub mod coefficients;
pub(crate) mod curve;
pub mod eval2;
mod fold_curve;
pub(crate) mod hopf_curve;
pub mod lyapunov;

pub use fold_curve::continue_fold_curve;
pub use hopf_curve::continue_hopf_curve;

use nalgebra::{Const, DefaultAllocator, Dyn};

use crate::branch::Branch;
use crate::error::ContinuationError;
use crate::input::{self, RunInputs};
use crate::linalg::{AugDim, Storage};
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::tracer::{assemble, trace};
use curve::{Codim2Curve, CurveRecord, DefiningSystem, NonCritical};

/// Checks the inputs shared by both curve types.
fn check_inputs<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free1: usize,
    free2: usize,
    start_x: &[f64],
    settings: &Settings,
    bounds2: (f64, f64),
) -> Result<(), ContinuationError> {
    let inputs = RunInputs {
        params,
        free: &[free1, free2],
        state: Some(("start state", start_x)),
        settings,
        forced: false,
    };
    input::check(problem, &inputs)?;
    let (lo, hi) = bounds2;
    if lo.is_nan() || hi.is_nan() || lo >= hi {
        return Err(ContinuationError::EmptyRange {
            what: format!(
                "{} (the second parameter) bounds",
                problem.info().parameters[free2].name
            ),
            min: lo,
            max: hi,
        });
    }
    Ok(())
}

/// The common part of both curve runs: onto the curve, both directions as asked,
/// assembled into a codim-2 branch. The tracer runs with the stack kernel of the curve's
/// number of unknowns (`n + 2` or `n + 3`) up to 10, with the heap kernel above.
#[allow(clippy::too_many_arguments)]
fn run_curve<P: DynProblem + ?Sized, S: DefiningSystem>(
    problem: &P,
    params: &[f64],
    free: [usize; 2],
    sys: &mut S,
    z_guess: &[f64],
    settings: &Settings,
    bounds2: (f64, f64),
    curve_name: &str,
    noncritical: NonCritical,
) -> Result<Branch, ContinuationError> {
    let n = problem.info().dim();
    let z0 = curve::start_point(sys, z_guess, settings).map_err(|residual| {
        ContinuationError::StartNotConverged {
            iterations: settings.max_newton_iterations.max(20),
            residual,
        }
    })?;
    if !sys.update_borders(&z0) {
        return Err(ContinuationError::SingularStart);
    }
    // Forward: the first parameter increases at the start (the second one where the
    // curve is tangent to p1 = const).
    let mut orient = vec![0.0; z0.len()];
    orient[n] = 1.0;
    let mut t0 =
        curve::initial_tangent(sys, &z0, &orient).ok_or(ContinuationError::SingularStart)?;
    if t0[n].abs() < 1e-8 {
        orient[n] = 0.0;
        orient[n + 1] = 1.0;
        t0 = curve::initial_tangent(sys, &z0, &orient).ok_or(ContinuationError::SingularStart)?;
    }
    let mut json = settings.to_json();
    let finite = |v: f64| {
        if v.is_finite() {
            serde_json::json!(v)
        } else {
            serde_json::Value::Null
        }
    };
    json["curve"] = serde_json::json!(curve_name);
    json["param2_min"] = finite(bounds2.0);
    json["param2_max"] = finite(bounds2.1);
    let record = CurveRecord {
        problem,
        params,
        free,
        bounds2,
        settings_json: json,
        noncritical,
    };
    macro_rules! by_unknowns {
        ($($m:literal),*) => {
            match z0.len() {
                $($m => traced::<P, S, Const<$m>>(sys, &z0, &t0, settings, record),)*
                _ => traced::<P, S, Dyn>(sys, &z0, &t0, settings, record),
            }
        };
    }
    Ok(by_unknowns!(3, 4, 5, 6, 7, 8, 9, 10))
}

/// The curve from `z0` along `t0` traced and assembled, with the kernel for `D` unknowns.
fn traced<P: DynProblem + ?Sized, S: DefiningSystem, D: AugDim>(
    sys: &mut S,
    z0: &[f64],
    t0: &[f64],
    settings: &Settings,
    record: CurveRecord<P>,
) -> Branch
where
    DefaultAllocator: Storage<D>,
{
    let mut curve = Codim2Curve::<P, S, D>::new(sys, z0.len(), settings, record);
    let start = curve.start(z0, t0);
    let run = trace(&mut curve, start, settings);
    assemble(&mut curve, run)
}

#[cfg(test)]
mod tests;
