//! The polynomial pieces of orthogonal collocation on one mesh interval, in the local
//! variable `s in [0, 1]`: Gauss-Legendre points and weights, and the Lagrange basis on
//! `NCOL + 1` equidistant nodes `s_i = i / NCOL` with its values and derivatives at the
//! Gauss points and at the nodes.

/// Collocation data for one number of collocation points `ncol` (`m`).
#[derive(Clone, Debug)]
pub struct Basis {
    /// Collocation points per interval (`m`); the polynomial degree.
    pub ncol: usize,
    /// Gauss-Legendre points on `[0, 1]`, increasing (`m` values).
    pub gauss: Vec<f64>,
    /// Gauss-Legendre weights on `[0, 1]` (sum 1).
    pub gauss_weights: Vec<f64>,
    /// `l_i(z_k)` at `k * (m + 1) + i`.
    pub values: Vec<f64>,
    /// `l_i'(z_k)` at `k * (m + 1) + i`.
    pub derivatives: Vec<f64>,
    /// `l_i'(s_a)` at the nodes, at `a * (m + 1) + i`.
    pub node_derivatives: Vec<f64>,
    /// `integral_0^1 l_i(s) ds`: quadrature weights of the nodes (exact for degree `m`).
    pub node_weights: Vec<f64>,
    /// The constant `m`-th derivative `l_i^(m)` of each basis polynomial.
    pub top_derivative: Vec<f64>,
}

/// Gauss-Legendre points and weights on `[0, 1]` by Newton's method on the Legendre
/// polynomial `P_m` (three-term recurrence), from Tricomi's initial guesses.
pub fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut points = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for k in 0..m {
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (m as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(m, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(m, x);
        if d.is_finite() {
            dp = d;
        }
        points.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    (points, weights)
}

/// `P_m(x)` and `P_m'(x)`.
fn legendre(m: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if m == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=m {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = m as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Values `l_i(s)` and derivatives `l_i'(s)` of the Lagrange basis on `nodes`.
pub fn lagrange(nodes: &[f64], s: f64, values: &mut [f64], derivatives: &mut [f64]) {
    let q = nodes.len();
    for i in 0..q {
        let mut value = 1.0;
        let mut derivative = 0.0;
        for j in (0..q).filter(|&j| j != i) {
            let scale = 1.0 / (nodes[i] - nodes[j]);
            derivative = derivative * (s - nodes[j]) * scale + value * scale;
            value *= (s - nodes[j]) * scale;
        }
        values[i] = value;
        derivatives[i] = derivative;
    }
}

impl Basis {
    /// The collocation data for `m >= 1` collocation points.
    pub fn new(m: usize) -> Basis {
        let q = m + 1;
        let nodes: Vec<f64> = (0..q).map(|i| i as f64 / m as f64).collect();
        let (gauss, gauss_weights) = gauss_legendre(m);
        let mut values = vec![0.0; m * q];
        let mut derivatives = vec![0.0; m * q];
        for k in 0..m {
            lagrange(
                &nodes,
                gauss[k],
                &mut values[k * q..(k + 1) * q],
                &mut derivatives[k * q..(k + 1) * q],
            );
        }
        let mut node_derivatives = vec![0.0; q * q];
        let mut scratch = vec![0.0; q];
        for a in 0..q {
            lagrange(
                &nodes,
                nodes[a],
                &mut scratch,
                &mut node_derivatives[a * q..(a + 1) * q],
            );
        }
        let node_weights = (0..q)
            .map(|i| (0..m).map(|k| gauss_weights[k] * values[k * q + i]).sum())
            .collect();
        let factorial: f64 = (1..=m).map(|k| k as f64).product();
        let top_derivative = (0..q)
            .map(|i| {
                factorial
                    / (0..q)
                        .filter(|&j| j != i)
                        .map(|j| nodes[i] - nodes[j])
                        .product::<f64>()
            })
            .collect();
        Basis {
            ncol: m,
            gauss,
            gauss_weights,
            values,
            derivatives,
            node_derivatives,
            node_weights,
            top_derivative,
        }
    }

    /// The nodes `s_i = i / m`.
    pub fn node(&self, i: usize) -> f64 {
        i as f64 / self.ncol as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_2m_minus_1_exactly() {
        for m in 1..=7 {
            let (z, w) = gauss_legendre(m);
            for p in 0..2 * m {
                let q: f64 = z.iter().zip(&w).map(|(z, w)| w * z.powi(p as i32)).sum();
                assert!((q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14, "m {m} p {p}");
            }
            // Degree 2m is not exact: the error of the rule on [0, 1] is
            // (m!)^4 / ((2m + 1) ((2m)!)^3) f^(2m), i.e. (m!)^4 / ((2m + 1) ((2m)!)^2)
            // for s^(2m) (Abramowitz-Stegun 25.4.30, scaled from [-1, 1]).
            let q: f64 = z
                .iter()
                .zip(&w)
                .map(|(z, w)| w * z.powi(2 * m as i32))
                .sum();
            let fact = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
            let e = fact(m).powi(4) / ((2 * m + 1) as f64 * fact(2 * m).powi(2));
            let err = 1.0 / (2.0 * m as f64 + 1.0) - q;
            assert!((err / e - 1.0).abs() < 1e-4, "m {m}: {err} vs {e}");
        }
        // m = 2: z = 1/2 -+ 1/(2 sqrt 3), weights 1/2.
        let (z, w) = gauss_legendre(2);
        assert!((z[0] - (0.5 - 0.5 / 3f64.sqrt())).abs() < 1e-15 && (w[1] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn lagrange_basis_reproduces_polynomials_and_derivatives() {
        let basis = Basis::new(4);
        let q = 5;
        // p(s) = 3 s^4 - s^2 + 2: p' = 12 s^3 - 2 s, p'''' = 72.
        let p = |s: f64| 3.0 * s.powi(4) - s * s + 2.0;
        let dp = |s: f64| 12.0 * s.powi(3) - 2.0 * s;
        let node_values: Vec<f64> = (0..q).map(|i| p(basis.node(i))).collect();
        for k in 0..4 {
            let z = basis.gauss[k];
            let v: f64 = (0..q)
                .map(|i| basis.values[k * q + i] * node_values[i])
                .sum();
            let d: f64 = (0..q)
                .map(|i| basis.derivatives[k * q + i] * node_values[i])
                .sum();
            assert!((v - p(z)).abs() < 1e-13 && (d - dp(z)).abs() < 1e-12);
        }
        for a in 0..q {
            let d: f64 = (0..q)
                .map(|i| basis.node_derivatives[a * q + i] * node_values[i])
                .sum();
            assert!((d - dp(basis.node(a))).abs() < 1e-11);
        }
        let top: f64 = (0..q)
            .map(|i| basis.top_derivative[i] * node_values[i])
            .sum();
        assert!((top - 72.0).abs() < 1e-9, "{top}");
        // integral_0^1 p = 3/5 - 1/3 + 2.
        let integral: f64 = (0..q).map(|i| basis.node_weights[i] * node_values[i]).sum();
        assert!((integral - (0.6 - 1.0 / 3.0 + 2.0)).abs() < 1e-14);
    }
}
