//! The start of a cycle family at a Hopf point `(x_H, lambda_H)` with frequency `omega`.
//!
//! Near the Hopf point the cycles are `u(t) = x_H + eps Re(q e^{2 pi i t}) + O(eps^2)`
//! with period `2 pi / omega + O(eps^2)` and `lambda - lambda_H = O(eps^2)`, where
//! `f_x q = i omega q` (Kuznetsov, section 3.5). So the family leaves the stationary
//! "cycle" `u = x_H`, `T = 2 pi / omega` along the tangent `(Re(q e^{2 pi i t}), 0, 0)`
//! (AUTO's start): the first predictor is a cycle of amplitude `ds` at `lambda_H`, and
//! the corrector finds on which side of `lambda_H` it lives (the sign of the first
//! Lyapunov coefficient times the transversality decides it; the corrector needs neither).

use nalgebra::{Complex, DMatrix};

use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::linalg::complex_null_vectors;
use crate::problem::DynProblem;

use super::collocation::Discretisation;

/// The stationary solution at the Hopf point and the unit tangent of the cycle family.
pub struct HopfStart {
    /// `u = x_H` at every node, `T = 2 pi / omega`, `lambda_H`.
    pub y: Vec<f64>,
    /// The unit tangent (in the continuation's inner product).
    pub tangent: Vec<f64>,
}

/// The start data, or a message when `omega` is not an eigenvalue frequency of `f_x`.
pub fn hopf_start<P: DynProblem + ?Sized>(
    eval: &mut Evaluator<P>,
    disc: &Discretisation,
    x: &[f64],
    lambda: f64,
    omega: f64,
) -> Result<HopfStart, ContinuationError> {
    let n = disc.n;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ContinuationError::InvalidValue {
            name: "Hopf frequency omega".into(),
            value: omega,
            requirement: "positive".into(),
        });
    }
    let ext: Vec<f64> = x.iter().copied().chain([lambda]).collect();
    let mut f = vec![0.0; n];
    let mut fx = vec![0.0; n * n];
    eval.jacobian(&ext, &mut f, &mut fx, n, n);
    let a = DMatrix::from_column_slice(n, n, &fx).map(Complex::from);
    let shifted = &a - DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, omega);
    let (q, _) =
        complex_null_vectors(&shifted).ok_or_else(|| ContinuationError::DecompositionFailed {
            what: "singular value decomposition of f_x - i omega I at the Hopf point".into(),
        })?;
    let defect = (&shifted * &q).norm() / (a.norm() + omega);
    if defect > 1e-6 {
        return Err(ContinuationError::NotHopf { omega, defect });
    }
    let mut y = vec![0.0; disc.unknowns()];
    let mut tangent = vec![0.0; disc.unknowns()];
    for k in 0..disc.nodes() {
        let phase = 2.0 * std::f64::consts::PI * disc.node_time(k);
        let e = Complex::new(phase.cos(), phase.sin());
        for c in 0..n {
            y[k * n + c] = x[c];
            tangent[k * n + c] = (q[c] * e).re;
        }
    }
    y[disc.period_index()] = 2.0 * std::f64::consts::PI / omega;
    y[disc.param_index()] = lambda;
    let weights = disc.node_weights();
    // No period or parameter component: their arclength weights do not matter.
    let norm = disc.dot(&weights, [1.0, 1.0], &tangent, &tangent).sqrt();
    for t in &mut tangent {
        *t /= norm;
    }
    Ok(HopfStart { y, tangent })
}
