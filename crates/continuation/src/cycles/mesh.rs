//! Mesh adaptation: a new mesh of the same size on which the estimated collocation
//! error is equidistributed (de Boor's criterion as used by AUTO).
//!
//! On interval `j` the piecewise polynomial has the constant `m`-th derivative `D_j`.
//! Differences of neighbouring `D_j` estimate the `(m + 1)`-th derivative at the mesh
//! points, `|D_{j+1} - D_j| / ((h_j + h_{j+1}) / 2)`; the local error of the interval
//! is about `h_j^{m+1} |u^{(m+1)}|`, so the mesh equidistributes the monitor integral
//! `integral |u^{(m+1)}(t)|^{1/(m+1)} dt` (the monitor of an interval is the mean of the
//! estimates at its two ends, the orbit being periodic; an orbit that is not periodic has
//! one estimate at its first and its last interval). The solution and the tangent are
//! carried over by evaluating their piecewise polynomials at the new nodes.

use super::collocation::Discretisation;

/// Smallest monitor value relative to its mean: keeps intervals from growing without
/// bound where the orbit is locally almost polynomial.
const MONITOR_FLOOR: f64 = 1e-3;

/// The equidistributing mesh for the orbit `y` on `disc`, or an error naming the cause.
pub fn adapted_mesh(disc: &Discretisation, y: &[f64]) -> Result<Vec<f64>, String> {
    equidistributed(disc, y, true)
}

/// The equidistributing mesh for an orbit `y` that is not periodic (a homoclinic orbit on
/// a truncated interval): the monitor of the first and the last interval is the estimate
/// at their inner end alone.
pub fn adapted_open_mesh(disc: &Discretisation, y: &[f64]) -> Result<Vec<f64>, String> {
    equidistributed(disc, y, false)
}

/// The equidistributing mesh, the error estimate taken across `u(1)`, `u(0)` when
/// `periodic`.
fn equidistributed(disc: &Discretisation, y: &[f64], periodic: bool) -> Result<Vec<f64>, String> {
    let (n, m, q) = (disc.n, disc.ncol(), disc.ncol() + 1);
    let ntst = disc.ntst();
    let h: Vec<f64> = disc.mesh.windows(2).map(|w| w[1] - w[0]).collect();
    let top: Vec<Vec<f64>> = (0..ntst)
        .map(|j| {
            (0..n)
                .map(|c| {
                    (0..q)
                        .map(|i| disc.basis.top_derivative[i] * y[(j * m + i) * n + c])
                        .sum::<f64>()
                        / h[j].powi(m as i32)
                })
                .collect()
        })
        .collect();
    // Estimate at the right end of interval j (between j and j + 1, periodically).
    let ends: Vec<f64> = (0..ntst)
        .map(|j| {
            let next = (j + 1) % ntst;
            let diff: f64 = top[next]
                .iter()
                .zip(&top[j])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            diff / (0.5 * (h[j] + h[next]))
        })
        .collect();
    let exponent = 1.0 / (m as f64 + 1.0);
    let mut monitor: Vec<f64> = (0..ntst)
        .map(|j| {
            let estimate = match (periodic, j) {
                (false, 0) => ends[0],
                (false, j) if j == ntst - 1 => ends[ntst - 2],
                _ => 0.5 * (ends[(j + ntst - 1) % ntst] + ends[j]),
            };
            estimate.powf(exponent)
        })
        .collect();
    if monitor.iter().any(|v| !v.is_finite()) {
        return Err("mesh adaptation: the error estimate is not finite".into());
    }
    let mean = monitor.iter().zip(&h).map(|(v, h)| v * h).sum::<f64>();
    if mean <= 0.0 {
        return Ok(disc.mesh.clone());
    }
    for v in &mut monitor {
        *v = v.max(MONITOR_FLOOR * mean);
    }
    let mut cumulative = vec![0.0; ntst + 1];
    for j in 0..ntst {
        cumulative[j + 1] = cumulative[j] + monitor[j] * h[j];
    }
    let total = cumulative[ntst];
    let mut mesh = vec![0.0; ntst + 1];
    let mut j = 0;
    for (i, tau) in mesh.iter_mut().enumerate().take(ntst).skip(1) {
        let target = total * i as f64 / ntst as f64;
        while cumulative[j + 1] < target {
            j += 1;
        }
        *tau = disc.mesh[j] + (target - cumulative[j]) / monitor[j];
    }
    mesh[ntst] = 1.0;
    if mesh.windows(2).any(|w| w[1] <= w[0]) {
        return Err("mesh adaptation produced a non-increasing mesh".into());
    }
    Ok(mesh)
}

/// `v` (a solution or a tangent on `disc`) carried to the mesh `mesh` by evaluating its
/// piecewise polynomial at the new nodes; `T` and `lambda` are copied.
pub fn interpolate(disc: &Discretisation, v: &[f64], mesh: &[f64]) -> Vec<f64> {
    let target = Discretisation {
        n: disc.n,
        mesh: mesh.to_vec(),
        basis: disc.basis.clone(),
    };
    let n = disc.n;
    let mut out = vec![0.0; v.len()];
    for k in 0..target.nodes() {
        let t = target.node_time(k);
        disc.state_at(v, t, &mut out[k * n..(k + 1) * n]);
    }
    let p = disc.period_index();
    out[p] = v[p];
    out[p + 1] = v[p + 1];
    out
}

/// Adapts the mesh of `disc` to the orbit `y` and carries `y` and its unit tangent
/// `tangent` over (the tangent renormalised on the new mesh); returns the new mesh's node
/// weights.
pub fn adapt_orbit(
    disc: &mut Discretisation,
    tail: [f64; 2],
    y: &mut Vec<f64>,
    tangent: &mut Vec<f64>,
) -> Result<Vec<f64>, String> {
    let mesh = adapted_mesh(disc, y)?;
    *y = interpolate(disc, y, &mesh);
    *tangent = interpolate(disc, tangent, &mesh);
    disc.mesh = mesh;
    let weights = disc.node_weights();
    let norm = disc.dot(&weights, tail, tangent, tangent).sqrt();
    for t in tangent.iter_mut() {
        *t /= norm;
    }
    Ok(weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile of `u(t) = (g(t), 0)` at the nodes of `disc`.
    fn profile(disc: &Discretisation, g: impl Fn(f64) -> f64) -> Vec<f64> {
        let mut y = vec![0.0; disc.unknowns()];
        for k in 0..disc.nodes() {
            y[2 * k] = g(disc.node_time(k));
        }
        y
    }

    #[test]
    fn mesh_concentrates_where_the_orbit_has_a_sharp_pulse_and_stays_uniform_on_a_sine() {
        let disc = Discretisation::uniform(2, 40, 4);
        let sine = profile(&disc, |t| (2.0 * std::f64::consts::PI * t).sin());
        let mesh = adapted_mesh(&disc, &sine).unwrap();
        // m = 4: D_j = u^(4) = (2 pi)^4 sin(2 pi t), so the estimated u^(5) is
        // (2 pi)^5 cos(2 pi t) and the mesh equidistributes |cos(2 pi t)|^(1/5). Reference: that density's
        // cumulative integral inverted by a fine midpoint rule.
        let fine = 100_000;
        let density = |t: f64| (2.0 * std::f64::consts::PI * t).cos().abs().powf(0.2);
        let mut cumulative = vec![0.0; fine + 1];
        for i in 0..fine {
            cumulative[i + 1] = cumulative[i] + density((i as f64 + 0.5) / fine as f64);
        }
        for (j, tau) in mesh.iter().enumerate() {
            let target = cumulative[fine] * j as f64 / 40.0;
            let i = cumulative.partition_point(|&c| c < target);
            let reference = i as f64 / fine as f64;
            assert!(
                (tau - reference).abs() < 0.1 / 40.0,
                "{j}: {tau} vs {reference}"
            );
        }
        // A Gaussian pulse of width 0.03 at t = 0.5: the smallest interval is near it.
        let pulse = profile(&disc, |t| (-((t - 0.5) / 0.03).powi(2)).exp());
        let mesh = adapted_mesh(&disc, &pulse).unwrap();
        let (j, _) = mesh
            .windows(2)
            .map(|w| w[1] - w[0])
            .enumerate()
            .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
            .unwrap();
        assert!(
            (mesh[j] - 0.5).abs() < 0.1,
            "smallest interval at {}",
            mesh[j]
        );
        let widest = mesh.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(widest > 5.0 * (mesh[j + 1] - mesh[j]));
    }

    #[test]
    fn interpolation_is_exact_for_polynomials_of_the_collocation_degree() {
        let disc = Discretisation::uniform(2, 8, 3);
        let cubic = |t: f64| 1.0 + t - 2.0 * t * t + 0.5 * t * t * t;
        let y = profile(&disc, cubic);
        let mesh: Vec<f64> = (0..=8).map(|j| (j as f64 / 8.0).powi(2)).collect();
        let z = interpolate(&disc, &y, &mesh);
        let target = Discretisation {
            mesh,
            ..disc.clone()
        };
        for k in 0..target.nodes() {
            assert!((z[2 * k] - cubic(target.node_time(k))).abs() < 1e-13);
        }
    }
}
