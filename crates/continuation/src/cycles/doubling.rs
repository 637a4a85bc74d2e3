//! Branch switching at a period-doubling point (PD).
//!
//! At a PD point the cycle `u` of period `T` has the Floquet multiplier -1 with the
//! eigenfunction `v(t)` of the variational equation, `v(t + T) = -v(t)`. In the system
//! for orbits of period `2 T` the cycle traversed twice, `U(t) = u(t)` on both halves, is
//! a pitchfork point: the bifurcating family of period-doubled cycles leaves it along
//! `V = (v, -v)` with no change of period or parameter at first order (Kuznetsov,
//! section 7.3; AUTO's switch). So the doubled cycle and `V` are the start point and unit
//! tangent of an ordinary cycle continuation, as at a Hopf point.

use nalgebra::DMatrix;

use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::linalg::real_null_vectors;
use crate::problem::DynProblem;

use super::collocation::{Border, Discretisation, Time};
use super::floquet::Multipliers;

/// A multiplier this close to -1 identifies a period-doubling point.
const PD_TOLERANCE: f64 = 1e-4;

/// The start of the doubled-period branch at the cycle `y` on `disc`: the discretisation
/// with twice the intervals (the old mesh on each half), the doubled cycle, the unit
/// tangent. An error when no multiplier is within `PD_TOLERANCE` of -1.
pub fn period_doubled_start<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    disc: &Discretisation,
    y: &[f64],
) -> Result<(Discretisation, Vec<f64>, Vec<f64>), ContinuationError> {
    let failed = |what: &str| ContinuationError::DecompositionFailed { what: what.into() };
    let n = disc.n;
    let border = Border {
        coefficients: disc.phase_coefficients(y),
        rhs: 0.0,
    };
    let system = disc.assemble(eval, Time::Autonomous, y, [&border, &border], false);
    let monodromy = system
        .clone()
        .monodromy()
        .ok_or_else(|| failed("monodromy matrix at the period-doubling point (singular)"))?;
    let multipliers = Multipliers::from_monodromy(&monodromy)
        .ok_or_else(|| failed("Floquet multiplier computation at the period-doubling point"))?;
    let distance = multipliers
        .values
        .iter()
        .map(|mu| (mu + 1.0).norm())
        .fold(f64::INFINITY, f64::min);
    if distance > PD_TOLERANCE {
        return Err(ContinuationError::NotPeriodDoubling { distance });
    }
    let m = monodromy.matrix() + DMatrix::identity(n, n);
    let (v0, _) = real_null_vectors(&m).ok_or_else(|| {
        failed("singular value decomposition of M + I at the period-doubling point")
    })?;
    let v = system
        .propagate(v0.as_slice())
        .ok_or_else(|| failed("propagation of the eigenfunction of the multiplier -1"))?;
    let ntst = disc.ntst();
    let mesh: Vec<f64> = disc
        .mesh
        .iter()
        .map(|t| 0.5 * t)
        .chain(disc.mesh[1..].iter().map(|t| 0.5 + 0.5 * t))
        .collect();
    let doubled = Discretisation {
        n,
        mesh,
        basis: disc.basis.clone(),
    };
    let half = ntst * disc.ncol() * n;
    let mut y2 = vec![0.0; doubled.unknowns()];
    let mut t2 = vec![0.0; doubled.unknowns()];
    for k in 0..half {
        y2[k] = y[k];
        y2[half + k] = y[k];
        t2[k] = v[k];
        t2[half + k] = -v[k];
    }
    y2[2 * half..2 * half + n].copy_from_slice(&y[..n]);
    t2[2 * half..2 * half + n].copy_from_slice(&v[..n]);
    y2[doubled.period_index()] = 2.0 * y[disc.period_index()];
    y2[doubled.param_index()] = y[disc.param_index()];
    let weights = doubled.node_weights();
    // No period or parameter component: their arclength weights do not matter.
    let norm = doubled.dot(&weights, [1.0, 1.0], &t2, &t2).sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(failed(
            "normalisation of the eigenfunction of the multiplier -1 (it vanishes)",
        ));
    }
    for t in &mut t2 {
        *t /= norm;
    }
    Ok((doubled, y2, t2))
}
