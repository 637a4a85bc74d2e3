//! Cycle continuation from Hopf points against closed-form families of periodic orbits
//! and against time integration.

use continuation::{
    continue_branch, continue_cycles, Branch, CycleSettings, HopfPoint, Parameter, Problem,
    ProblemInfo, Scalar, Settings, SpecialKind,
};
use samples::Brusselator;

/// Hopf normal form in polar form `r' = r (mu + s r^2 + c r^4)`, `theta' = omega + b r^2`,
/// written in `x + i y = r e^{i theta}`:
/// `z' = z (mu + s |z|^2 + c |z|^4) + i z (omega + b |z|^2)`.
///
/// Cycles: the positive roots `r^2` of `mu + s r^2 + c r^4 = 0`, period
/// `2 pi / (omega + b r^2)`, non-trivial Floquet multiplier
/// `exp(T d/dr[r (mu + s r^2 + c r^4)]) = exp(T (mu + 3 s r^2 + 5 c r^4))`.
struct NormalForm(ProblemInfo);

impl NormalForm {
    fn new(s: f64, c: f64, b: f64) -> Self {
        NormalForm(ProblemInfo {
            name: "hopf-normal-form".into(),
            description: String::new(),
            variables: vec!["x".into(), "y".into()],
            parameters: vec![
                Parameter::new("mu", 0.0, ""),
                Parameter::new("omega", 1.0, ""),
                Parameter::new("s", s, ""),
                Parameter::new("c", c, ""),
                Parameter::new("b", b, ""),
            ],
            derived: vec![],
            start: vec![0.0, 0.0],
        })
    }
}

impl Problem for NormalForm {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let (mu, omega, s, c, b) = (p[0], p[1], p[2], p[3], p[4]);
        let r2 = u * u + v * v;
        let radial = mu + s * r2 + c * r2 * r2;
        let angular = omega + b * r2;
        f[0] = radial * u - angular * v;
        f[1] = radial * v + angular * u;
    }
}

fn normal_form_cycles(problem: &NormalForm, settings: &Settings, cycle: &CycleSettings) -> Branch {
    let params: Vec<f64> = problem.0.parameters.iter().map(|p| p.default).collect();
    let hopf = HopfPoint {
        x: vec![0.0, 0.0],
        parameter: 0.0,
        frequency: params[1],
    };
    continue_cycles(problem, &params, 0, &hopf, settings, cycle).unwrap()
}

/// The radius of a computed cycle from its profile: `sqrt(x^2 + y^2)` at every node.
fn radii(branch: &Branch, index: usize) -> Vec<f64> {
    let profile = branch.points[index].profile.as_ref().unwrap();
    profile.x.iter().map(|u| u[0].hypot(u[1])).collect()
}

/// The non-trivial multiplier (the one farther from 1) of a 2-D cycle.
fn nontrivial(multipliers: &[[f64; 2]]) -> [f64; 2] {
    let d = |m: &[f64; 2]| (m[0] - 1.0).hypot(m[1]);
    *multipliers
        .iter()
        .max_by(|a, b| d(a).partial_cmp(&d(b)).unwrap())
        .unwrap()
}

#[test]
fn supercritical_normal_form_family_matches_radius_period_and_multiplier() {
    // s = -1, b = 0.5: r^2 = mu, T = 2 pi / (1 + mu / 2), mu_2 = exp(-2 mu T).
    let problem = NormalForm::new(-1.0, 0.0, 0.5);
    let settings = Settings {
        param_max: 1.0,
        ds: 0.05,
        ..Settings::default()
    };
    let cycle = CycleSettings {
        profile_every: 1,
        ..CycleSettings::default()
    };
    let branch = normal_form_cycles(&problem, &settings, &cycle);
    assert_eq!(branch.termination.reason, "parameter bound reached (1)");
    assert!(branch.points.len() > 5);
    let last = branch.points.last().unwrap();
    assert!((last.parameter - 1.0).abs() < 1e-9, "{}", last.parameter);
    for (i, point) in branch.points.iter().enumerate().skip(1) {
        let mu = point.parameter;
        assert!(mu > 0.0, "supercritical: cycles for mu > 0, got {mu}");
        let r = mu.sqrt();
        for radius in radii(&branch, i) {
            assert!((radius - r).abs() < 1e-8, "mu {mu}: radius {radius} vs {r}");
        }
        let period = 2.0 * std::f64::consts::PI / (1.0 + 0.5 * mu);
        assert!((point.period.unwrap() - period).abs() < 1e-8 * period);
        let expected = (-2.0 * mu * period).exp();
        let mu2 = nontrivial(&point.multipliers);
        assert!(
            (mu2[0] - expected).abs() < 1e-7 && mu2[1].abs() < 1e-12,
            "{mu} {mu2:?} {expected}"
        );
        assert!(point.trivial_multiplier_error.unwrap() < 1e-8);
        assert!(point.stable);
        // max_x = r (sampled maximum of r cos), l2 norm = r.
        assert!((point.derived.get("max_x").unwrap() - r).abs() < 1e-4 * r);
        assert!((point.derived.get("l2_norm").unwrap() - r).abs() < 1e-8);
    }
    assert!(branch.special_points.is_empty());
}

#[test]
fn fold_of_cycles_of_the_quintic_normal_form_is_located_at_mu_minus_a_quarter() {
    // s = +1, c = -1: r' = r (mu + r^2 - r^4). Subcritical Hopf at mu = 0; the cycles
    // r^2 = (1 -+ sqrt(1 + 4 mu)) / 2 meet in a fold at mu = -1/4, r^2 = 1/2.
    let problem = NormalForm::new(1.0, -1.0, 0.0);
    let settings = Settings {
        param_min: -1.0,
        param_max: 0.5,
        ds: 0.02,
        ..Settings::default()
    };
    let branch = normal_form_cycles(&problem, &settings, &CycleSettings::default());
    let lpc: Vec<_> = branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::LPC)
        .collect();
    assert_eq!(lpc.len(), 1, "{:?}", branch.special_points);
    let fold = lpc[0];
    assert_eq!(fold.label, "LPC1");
    assert!((fold.parameter + 0.25).abs() < 1e-8, "{}", fold.parameter);
    let profile = fold.profile.as_ref().unwrap();
    for u in &profile.x {
        assert!((u[0].hypot(u[1]) - 0.5f64.sqrt()).abs() < 1e-6);
    }
    // At the fold the non-trivial multiplier is 1 (a double multiplier 1):
    // mu + 3 r^2 - 5 r^4 = -1/4 + 3/2 - 5/4 = 0.
    let mu2 = nontrivial(&fold.multipliers);
    assert!((mu2[0] - 1.0).abs() < 1e-3, "{mu2:?}");
    // Small cycles (before the fold) are unstable, large ones stable; the run ends at
    // the upper bound on the large branch.
    assert_eq!(branch.termination.reason, "parameter bound reached (0.5)");
    let index = fold.index;
    assert!(branch.points[1..=index].iter().all(|p| !p.stable));
    assert!(branch.points[index + 2..].iter().all(|p| p.stable));
    for (i, point) in branch.points.iter().enumerate().skip(1) {
        let mu = point.parameter;
        let root = (1.0 + 4.0 * mu).sqrt();
        let r2 = if i <= index {
            (1.0 - root) / 2.0
        } else {
            (1.0 + root) / 2.0
        };
        let radius = radii_at(point);
        assert!((radius * radius - r2).abs() < 1e-7, "{i}: mu {mu}");
        let period = point.period.unwrap();
        let exponent = mu + 3.0 * r2 - 5.0 * r2 * r2;
        let mu2 = nontrivial(&point.multipliers);
        let expected = (exponent * period).exp();
        assert!(
            (mu2[0] - expected).abs() < 1e-6 * expected.max(1e-3),
            "{i}: mu {mu}: {mu2:?} vs {expected}"
        );
    }
}

/// The radius of a cycle at its first node.
fn radii_at(point: &continuation::Point) -> f64 {
    point.x[0].hypot(point.x[1])
}

#[test]
fn period_error_decreases_at_the_collocation_order_as_the_mesh_is_refined() {
    // Fixed uniform mesh, NCOL = 2: Gauss collocation is superconvergent with order
    // 2 NCOL = 4 in the period. The error against T = 2 pi / (1 + b r^2) at the computed
    // parameter falls by about 2^4 = 16 per halving of the mesh.
    let problem = NormalForm::new(-1.0, 0.0, 2.0);
    let mut errors = Vec::new();
    for ntst in [4, 8, 16] {
        let settings = Settings {
            param_max: 0.5,
            ds: 0.1,
            ..Settings::default()
        };
        let cycle = CycleSettings {
            ntst,
            ncol: 2,
            adapt_every: 0,
            ..CycleSettings::default()
        };
        let branch = normal_form_cycles(&problem, &settings, &cycle);
        let last = branch.points.last().unwrap();
        let exact = 2.0 * std::f64::consts::PI / (1.0 + 2.0 * last.parameter);
        errors.push((last.period.unwrap() - exact).abs());
    }
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    assert!(
        orders.iter().all(|o| (3.5..4.5).contains(o)),
        "errors {errors:?}, observed orders {orders:?}"
    );
}

/// The Brusselator's equilibrium branch in `B` at `A = 1` and its Hopf point.
fn brusselator_hopf() -> (Brusselator, Vec<f64>, HopfPoint) {
    let problem = Brusselator::default();
    let params = vec![1.0, 1.0];
    let settings = Settings {
        param_max: 3.0,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &params, 1, &[1.0, 1.0], &settings).unwrap();
    let h = branch
        .special_points
        .iter()
        .find(|s| s.kind == SpecialKind::H)
        .unwrap();
    let hopf = HopfPoint {
        x: h.x.clone(),
        parameter: h.parameter,
        frequency: h.frequency.unwrap(),
    };
    (problem, params, hopf)
}

/// `x' = f(x)` by the classical Runge-Kutta method, `steps` steps of size `h`.
fn rk4(f: impl Fn(&[f64], &mut [f64]), x: &mut [f64], h: f64, steps: usize) {
    let n = x.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for _ in 0..steps {
        f(x, &mut k1);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        f(&tmp, &mut k2);
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        f(&tmp, &mut k3);
        for i in 0..n {
            tmp[i] = x[i] + h * k3[i];
        }
        f(&tmp, &mut k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[test]
fn brusselator_cycles_start_with_period_two_pi_over_omega_and_square_root_amplitude() {
    let (problem, params, hopf) = brusselator_hopf();
    // A = 1: Hopf at B = 1 + A^2 = 2 with omega = A = 1 (closed form).
    assert!((hopf.parameter - 2.0).abs() < 1e-9 && (hopf.frequency - 1.0).abs() < 1e-9);
    let settings = Settings {
        param_max: 2.5,
        ds: 0.01,
        ..Settings::default()
    };
    let branch = continue_cycles(
        &problem,
        &params,
        1,
        &hopf,
        &settings,
        &CycleSettings::default(),
    )
    .unwrap();
    assert_eq!(branch.termination.reason, "parameter bound reached (2.5)");
    // Amplitude near the Hopf point, from the normal form (Kuznetsov 3.5): the orbit is
    // x_H + 2 Re(z q) with |z|^2 = -beta / (omega l1), beta = Re eigenvalue
    // = trace/2 = (B - 1 - A^2)/2 = (B - 2)/2, and the Brusselator's l1 = -1/2 at A = 1
    // (the equilibrium branch reports it; normal_form.rs is tested on its own), so
    // |z| = sqrt(B - 2). The eigenvector of J = [[1, 1], [-2, -1]] for i has
    // q_y = -(1 - i) q_x, |q| = 1 gives |q_x| = 1/sqrt 3: the x amplitude is
    // (max_x - min_x)/2 = 2 sqrt(B - 2) / sqrt 3 + O(B - 2).
    let mut near = 0;
    for point in &branch.points[1..] {
        let d = point.parameter - 2.0;
        assert!(d > 0.0, "supercritical: cycles for B > 2");
        let amplitude =
            0.5 * (point.derived.get("max_x").unwrap() - point.derived.get("min_x").unwrap());
        let predicted = 2.0 * d.sqrt() / 3f64.sqrt();
        let period = point.period.unwrap();
        if d < 0.05 {
            near += 1;
            assert!(
                (amplitude / predicted - 1.0).abs() < d,
                "B - 2 = {d}: {amplitude} vs {predicted}"
            );
            // T = 2 pi / omega + O(B - 2).
            assert!(
                (period - 2.0 * std::f64::consts::PI).abs() < 2.0 * d,
                "{period}"
            );
        }
        assert!(point.stable, "l1 < 0: the cycles are stable");
        assert!(point.trivial_multiplier_error.unwrap() < 1e-7);
    }
    assert!(near >= 3, "{near} points near the Hopf point");
}

#[test]
fn a_computed_stable_brusselator_cycle_is_an_orbit_of_the_ode_with_that_period() {
    let (problem, params, hopf) = brusselator_hopf();
    let settings = Settings {
        param_max: 3.0,
        ..Settings::default()
    };
    let branch = continue_cycles(
        &problem,
        &params,
        1,
        &hopf,
        &settings,
        &CycleSettings::default(),
    )
    .unwrap();
    let last = branch.points.last().unwrap();
    assert!((last.parameter - 3.0).abs() < 1e-9 && last.stable);
    let period = last.period.unwrap();
    let b = last.parameter;
    let f = |x: &[f64], out: &mut [f64]| {
        let u2v = x[0] * x[0] * x[1];
        out[0] = 1.0 - (b + 1.0) * x[0] + u2v;
        out[1] = b * x[0] - u2v;
    };
    // Integrate 10 periods with RK4 from u(0), node to node of the stored profile with
    // steps of at most T / 4000: the solution passes through every node of the computed
    // orbit and returns to the start after each period.
    let profile = last.profile.as_ref().unwrap();
    let mut x = last.x.clone();
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        for k in 1..profile.t.len() {
            let dt = (profile.t[k] - profile.t[k - 1]) * period;
            let steps = (dt / (period / 4000.0)).ceil() as usize;
            rk4(f, &mut x, dt / steps as f64, steps);
            let node = &profile.x[k];
            worst = worst.max((x[0] - node[0]).hypot(x[1] - node[1]));
        }
    }
    // Interior nodes carry the collocation error O(h^(m+1)) (measured 6.5e-5 here with
    // NTST 20); mesh points are superconvergent, hence the tighter end check.
    assert!(
        worst < 1e-4,
        "largest distance from a profile node: {worst}"
    );
    let error = (x[0] - last.x[0]).hypot(x[1] - last.x[1]);
    assert!(error < 1e-6, "after 10 periods: {error}");
}

/// A cycle with a twisted normal bundle: the Hopf normal form in `(p, q)` drives
/// `z = (z1, z2)` by
/// `z' = [(a + mu) I + kappa [[p, q], [q, -p]] + nu J] z - |z|^2 z`, `J = [[0, -1], [1, 0]]`:
///
/// on the cycle `p + i q = sqrt(mu) e^{i theta}`, `theta = omega t`, and with
/// `nu = omega / 2`, the rotating coordinates `xi = R(-theta/2) z` obey
/// `xi' = diag(l1, l2) xi - |xi|^2 xi` with `l1,2 = a + mu +- kappa sqrt(mu)` (the
/// matrix `[[cos, sin], [sin, -cos]](theta)` is `R(theta/2) diag(1, -1) R(-theta/2)` and
/// `R(theta/2)' = nu J R(theta/2)` cancels the `nu J` term). After one period `R` has
/// turned by `pi`: the multipliers of `z = 0` are `-exp(l1,2 T)`, so a period doubling
/// happens where `l1 = 0`, and the doubled cycle is `xi = (sqrt(l1), 0)`, i.e.
/// `|z|^2 = l1`, period `2 T`. With `kappa = 0` the multipliers are
/// `exp((a + mu +- i nu) T)`: a Neimark-Sacker point at `mu = -a`.
struct Twisted(ProblemInfo);

impl Twisted {
    fn new(a: f64, kappa: f64, nu: f64) -> Self {
        Twisted(ProblemInfo {
            name: "twisted".into(),
            description: String::new(),
            variables: ["p", "q", "z1", "z2"]
                .iter()
                .map(|v| v.to_string())
                .collect(),
            parameters: vec![
                Parameter::new("mu", 0.0, ""),
                Parameter::new("omega", 1.0, ""),
                Parameter::new("a", a, ""),
                Parameter::new("kappa", kappa, ""),
                Parameter::new("nu", nu, ""),
            ],
            derived: vec![],
            start: vec![0.0; 4],
        })
    }

    fn params(&self) -> Vec<f64> {
        self.0.parameters.iter().map(|p| p.default).collect()
    }
}

impl Problem for Twisted {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v, z1, z2) = (x[0], x[1], x[2], x[3]);
        let (mu, omega, a, kappa, nu) = (p[0], p[1], p[2], p[3], p[4]);
        let r2 = u * u + v * v;
        f[0] = mu * u - omega * v - u * r2;
        f[1] = omega * u + mu * v - v * r2;
        let z2n = z1 * z1 + z2 * z2;
        let d = a + mu;
        f[2] = d * z1 + kappa * (u * z1 + v * z2) - nu * z2 - z2n * z1;
        f[3] = d * z2 + kappa * (v * z1 - u * z2) + nu * z1 - z2n * z2;
    }
}

fn twisted_cycles(problem: &Twisted, mu_max: f64) -> Branch {
    let settings = Settings {
        param_max: mu_max,
        ds: 0.02,
        ..Settings::default()
    };
    let hopf = HopfPoint {
        x: vec![0.0; 4],
        parameter: 0.0,
        frequency: 1.0,
    };
    continue_cycles(
        problem,
        &problem.params(),
        0,
        &hopf,
        &settings,
        &CycleSettings::default(),
    )
    .unwrap()
}

#[test]
fn period_doubling_is_located_and_the_doubled_branch_is_the_analytic_one() {
    // a = -0.2, kappa = 1: l1 = -0.2 + mu + sqrt(mu) = 0 at sqrt(mu) = (sqrt(1.8) - 1)/2.
    let problem = Twisted::new(-0.2, 1.0, 0.5);
    let branch = twisted_cycles(&problem, 0.1);
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::PD], "{:?}", branch.special_points);
    let pd = &branch.special_points[0];
    let mu_pd = ((1.8f64.sqrt() - 1.0) / 2.0).powi(2);
    assert!(
        (pd.parameter - mu_pd).abs() < 1e-8,
        "{} vs {mu_pd}",
        pd.parameter
    );
    let period = 2.0 * std::f64::consts::PI;
    assert!((pd.period.unwrap() - period).abs() < 1e-8);
    // Multipliers at PD: 1, exp(-2 mu T) (radial), -1, -exp(l2 T) with l2 = -2 sqrt(mu).
    let mut expected = [
        1.0,
        (-2.0 * mu_pd * period).exp(),
        -1.0,
        -(-2.0 * mu_pd.sqrt() * period).exp(),
    ];
    expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut found: Vec<f64> = pd.multipliers.iter().map(|m| m[0]).collect();
    found.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for (f, e) in found.iter().zip(expected) {
        assert!((f - e).abs() < 1e-6, "{found:?} vs {expected:?}");
    }
    // Stable before, unstable (one multiplier below -1) after.
    assert!(branch.points[1..=pd.index].iter().all(|p| p.stable));
    assert!(branch.points[pd.index + 1..]
        .iter()
        .all(|p| p.unstable == 1));

    // Switch to the doubled branch: period 2 T, r^2 = mu, |z|^2 = l1 = a + mu + sqrt(mu).
    let start = continuation::PeriodDoublingPoint {
        profile: pd.profile.clone().unwrap(),
        period: pd.period.unwrap(),
        parameter: pd.parameter,
    };
    let settings = Settings {
        param_max: 0.1,
        ds: 0.02,
        ..Settings::default()
    };
    let doubled = continuation::continue_period_doubled(
        &problem,
        &problem.params(),
        0,
        &start,
        &settings,
        &CycleSettings {
            profile_every: 1,
            ..CycleSettings::default()
        },
    )
    .unwrap();
    assert_eq!(doubled.termination.reason, "parameter bound reached (0.1)");
    assert_eq!(doubled.settings["cycles"]["ntst"], 40);
    assert!(doubled.points.len() > 3);
    for point in &doubled.points[1..] {
        let mu = point.parameter;
        assert!(
            mu > mu_pd,
            "the doubled cycles exist beyond the PD point: {mu}"
        );
        assert!((point.period.unwrap() - 2.0 * period).abs() < 1e-7);
        let l1 = -0.2 + mu + mu.sqrt();
        for x in &point.profile.as_ref().unwrap().x {
            assert!((x[0] * x[0] + x[1] * x[1] - mu).abs() < 1e-7);
            assert!((x[2] * x[2] + x[3] * x[3] - l1).abs() < 1e-7, "mu {mu}");
        }
        // xi = (sqrt l1, 0) is stable: exponents -2 l1 and l2 - l1 < 0.
        assert!(point.stable, "{:?}", point.multipliers);
    }
}

#[test]
fn neimark_sacker_point_is_located_where_a_complex_pair_leaves_the_unit_circle() {
    // kappa = 0, a = -0.1, nu = 0.3: multipliers exp((mu - 0.1 +- 0.3 i) T), NS at mu = 0.1.
    let problem = Twisted::new(-0.1, 0.0, 0.3);
    let branch = twisted_cycles(&problem, 0.2);
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::NS], "{:?}", branch.special_points);
    let ns = &branch.special_points[0];
    assert!((ns.parameter - 0.1).abs() < 1e-8, "{}", ns.parameter);
    let angle = 0.3 * 2.0 * std::f64::consts::PI;
    let pair = ns
        .multipliers
        .iter()
        .find(|m| m[1] > 1e-3)
        .expect("a complex multiplier");
    assert!((pair[0].hypot(pair[1]) - 1.0).abs() < 1e-8);
    assert!((pair[1].atan2(pair[0]) - angle).abs() < 1e-7, "{pair:?}");
}
