//! The first response of a forced continuation: the attracting periodic response reached
//! by integrating `x' = f(x, t, lambda)` over a number of forcing periods, whose last
//! period, sampled at the nodes of a uniform collocation mesh, is the initial orbit, or a
//! given orbit sampled at the nodes (the caller corrects either by Newton).

use ode::flow::integrate_flow;
use ode::OdeOptions;

use crate::cycles::collocation::Discretisation;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;

use super::GivenOrbit;

/// Tolerances of the transient integration: tight enough that Newton starts from an
/// orbit close to the discrete one.
const OPTIONS: OdeOptions = OdeOptions {
    rtol: 1e-10,
    atol: 1e-12,
    h_max: f64::INFINITY,
    max_steps: 100_000_000,
};

/// The unknowns `(nodes, T, lambda)` of the uniform discretisation `disc` sampled from
/// the last of `periods` forcing periods of length `period` integrated from `x0` at
/// `t = 0` (the node at rescaled time `s` holds the state at `(periods - 1 + s) T`).
pub(super) fn integrated_response<P: DynProblem + ?Sized>(
    eval: &Evaluator<P>,
    disc: &Discretisation,
    x0: &[f64],
    (lambda, period): (f64, f64),
    periods: usize,
) -> Result<Vec<f64>, ContinuationError> {
    let problem = eval.problem();
    let p = eval.parameters_at(lambda);
    let intervals = disc.nodes() - 1;
    let record = integrate_flow(
        |t, x, dx| problem.rhs_at_f64(x, t, &p, dx),
        x0,
        periods as f64 * period,
        period,
        intervals,
        OPTIONS,
    )
    .map_err(|e| ContinuationError::StartIntegration {
        cause: e.to_string(),
    })?;
    let n = disc.n;
    let mut y = vec![0.0; disc.unknowns()];
    for (k, x) in record.x.iter().enumerate() {
        y[k * n..(k + 1) * n].copy_from_slice(x);
    }
    y[disc.period_index()] = period;
    y[disc.param_index()] = lambda;
    Ok(y)
}

/// The unknowns `(nodes, T, lambda)` of `disc` with the node at rescaled time `s` holding
/// `orbit(s T)`.
pub(super) fn sampled_response(
    disc: &Discretisation,
    orbit: GivenOrbit,
    (lambda, period): (f64, f64),
) -> Vec<f64> {
    let n = disc.n;
    let mut y = vec![0.0; disc.unknowns()];
    for k in 0..disc.nodes() {
        orbit(disc.node_time(k) * period, &mut y[k * n..(k + 1) * n]);
    }
    y[disc.period_index()] = period;
    y[disc.param_index()] = lambda;
    y
}
