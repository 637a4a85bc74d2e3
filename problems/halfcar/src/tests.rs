#![allow(clippy::needless_range_loop)] // index loops read like the formulas

use super::*;

fn defaults(case: Case) -> Vec<f64> {
    Problem::info(&HalfCar::new(case)).default_parameters()
}

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift), so the tests need no crate.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

#[test]
fn coefficients_at_the_thesis_values() {
    let c = Coefficients::<f64>::from_physical(&physical_defaults(Case::OneToOne));
    // (1/M + a^2/I) = 1/1250 + 1.5625/2000 = 1.58125e-3
    assert!((c.omega1 * c.omega1 - 1.58125e-3 * 9000.0).abs() < 1e-12);
    assert!(
        (c.omega2 - c.omega1).abs() < 1e-14,
        "a = b gives omega2 = omega1"
    );
    // B1 = K2f/K1f whatever M, I, a.
    assert!((c.b[1] + 5.0e6 / 9000.0).abs() < 1e-9);
    assert!((c.b[2] - 1.58125e-3 * 12000.0 / c.omega1).abs() < 1e-12);
    assert!((c.b[3] + 1.58125e-3 * 4000.0 * c.omega1).abs() < 1e-12);
    // Cross coupling 1/M - ab/I = 1.875e-5.
    assert!((c.b[4] - 1.875e-5 * 9000.0 / (c.omega1 * c.omega1)).abs() < 1e-14);
    assert!((c.b[11] + 1.875e-5 * 4000.0 * c.omega1).abs() < 1e-12);
    assert_eq!(c.b[0], 0.0);
    // 1:3 geometry: the physical frequency ratio is about 1.04, not 3.
    let c3 = Coefficients::<f64>::from_physical(&physical_defaults(Case::OneToThreePrimary));
    let ratio = c3.omega2 / c3.omega1;
    assert!((1.03..1.05).contains(&ratio), "ratio {ratio}");
}

#[test]
fn registry_names_and_layout() {
    let all = all();
    let names: Vec<&str> = all.iter().map(|p| p.info().name.as_str()).collect();
    assert_eq!(
        names,
        [
            "halfcar-1to1",
            "halfcar-1to3-primary",
            "halfcar-1to3-superharmonic",
            "halfcar-eom-1to1",
            "halfcar-eom-1to3-primary",
            "halfcar-eom-1to3-superharmonic"
        ]
    );
    for (eom, case) in all[3..].iter().zip(Case::ALL) {
        assert_eq!(eom.info().name, case.eom_name());
        assert_eq!(eom.info().variables, ["z1", "v1", "z2", "v2"]);
        assert!(eom
            .forcing_period_f64(&eom.info().default_parameters())
            .is_some());
    }
    for (problem, case) in all.iter().zip(Case::ALL) {
        let info = problem.info();
        assert_eq!(info.parameters.len(), case.n_parameters());
        assert_eq!(info.parameter_index("eps"), Some(case.eps_index()));
        assert_eq!(info.parameter_index("M"), Some(case.detunings()));
        assert_eq!(info.parameter_index("phi"), Some(case.detunings() + 13));
        assert_eq!(info.variables, ["p1", "q1", "p2", "q2"]);
        assert_eq!(Case::from_name(&info.name), Some(case));
        let names = parameter_names(case);
        assert!(names
            .iter()
            .zip(&info.parameters)
            .all(|(n, p)| *n == p.name));
        assert!(problem.validate(&info.default_parameters()).is_ok());
    }
}

#[test]
fn validate_names_the_bad_parameter() {
    for case in Case::ALL {
        let problem = HalfCar::new(case);
        let info = Problem::info(&problem);
        for (name, value) in [
            ("M", 0.0),
            ("I", -1.0),
            ("a", 0.0),
            ("K1r", -9000.0),
            ("C1f", -1.0),
            ("eps", 0.0),
            ("F", f64::NAN),
        ] {
            let mut p = info.default_parameters();
            p[info.parameter_index(name).unwrap()] = value;
            let err = Problem::validate(&problem, &p).unwrap_err();
            assert!(
                err.contains(&format!("parameter {name} = {value}")),
                "{case:?} {name}: {err}"
            );
        }
        assert!(Problem::validate(&problem, &[1.0]).is_err());
    }
}

/// The corrected polar forms of (4.10)-(4.13), (4.15), (4.19), written independently of the
/// Cartesian code; `rates` returns `(a1', gamma1', a2', gamma2')` at `(a1, g1, a2, g2)`.
fn polar_rates(case: Case, p: &[f64], s: [f64; 4]) -> [f64; 4] {
    let o = case.detunings();
    let c = Coefficients::<f64>::from_physical(&p[o..o + 14]);
    let b = c.b;
    let (f, phi) = (c.force, c.phi);
    let [a1, g1, a2, g2] = s;
    let (s2, c2) = g2.sin_cos();
    match case {
        Case::OneToOne => {
            let sigma = p[0];
            let da1 = -b[2] * a1 / 2.0
                - 3.0 * b[3] * a1.powi(3) / 8.0
                - b[4] * a2 * s2 / 2.0
                - 3.0 * b[5] * a2.powi(3) * s2 / 8.0
                - b[6] * a2 * c2 / 2.0
                - 3.0 * b[7] * a2.powi(3) * c2 / 8.0
                - f * g1.cos() / 2.0;
            let dg1 = sigma
                - 3.0 * b[1] * a1 * a1 / 8.0
                - b[4] * a2 * c2 / (2.0 * a1)
                - 3.0 * b[5] * a2.powi(3) * c2 / (8.0 * a1)
                + b[6] * a2 * s2 / (2.0 * a1)
                + 3.0 * b[7] * a2.powi(3) * s2 / (8.0 * a1)
                + f * g1.sin() / (2.0 * a1);
            let da2 = b[8] * a1 * s2 / 2.0 + 3.0 * b[9] * a1.powi(3) * s2 / 8.0
                - b[10] * a1 * c2 / 2.0
                - 3.0 * b[11] * a1.powi(3) * c2 / 8.0
                - b[13] * a2 / 2.0
                - 3.0 * b[14] * a2.powi(3) / 8.0
                - f * (g1 - g2 - phi).cos() / 2.0;
            // printed (4.13) is theta2'; gamma2' = theta2' - theta1' = (4.13) + gamma1' - sigma
            let theta2 = b[8] * a1 * c2 / (2.0 * a2)
                + 3.0 * b[9] * a1.powi(3) * c2 / (8.0 * a2)
                + b[10] * a1 * s2 / (2.0 * a2)
                + 3.0 * b[11] * a1.powi(3) * s2 / (8.0 * a2)
                + 3.0 * b[12] * a2 * a2 / 8.0
                - f * (g1 - g2 - phi).sin() / (2.0 * a2);
            [da1, dg1, da2, theta2 + dg1 - sigma]
        }
        Case::OneToThreePrimary => {
            let (s1, s2d) = (p[0], p[1]);
            let da1 = -b[2] * a1 / 2.0 - 3.0 * b[3] * a1.powi(3) / 8.0 - f * g1.cos() / 2.0;
            let dg1 = s1 - 3.0 * b[1] * a1 * a1 / 8.0 + f * g1.sin() / (2.0 * a1);
            let da2 = -b[9] * a1.powi(3) * s2 / 24.0 + b[11] * a1.powi(3) * c2 / 24.0
                - b[13] * a2 / 2.0
                - 27.0 * b[14] * a2.powi(3) / 8.0;
            let dg2 = -s2d + 9.0 * b[1] * a1 * a1 / 8.0
                - 3.0 * f * g1.sin() / (2.0 * a1)
                - b[9] * a1.powi(3) * c2 / (24.0 * a2)
                - b[11] * a1.powi(3) * s2 / (24.0 * a2)
                - 3.0 * b[12] * a2.powi(3) / (24.0 * a2);
            [da1, dg1, da2, dg2]
        }
        Case::OneToThreeSuperharmonic => {
            let (s1, s2d) = (p[0], p[1]);
            let w = 1.0f64 / 3.0;
            let l1 = f / (2.0 * (1.0 - w * w));
            let l2 = f / (2.0 * (9.0 - w * w));
            let (l13, l23) = (l1.powi(3), l2.powi(3));
            let h = g1 - 3.0 * phi;
            let da1 = -b[1] * l13 * g1.cos()
                - b[2] * a1 / 2.0
                - 3.0 * b[3] * a1.powi(3) / 8.0
                - 3.0 * b[3] * l1 * l1 * w * w * a1
                - b[3] * l13 * w.powi(3) * g1.sin()
                - b[5] * l23 * h.cos()
                - b[7] * l23 * w.powi(3) * h.sin();
            let theta1 = 3.0 * b[1] * a1 * a1 / 8.0 + 3.0 * b[1] * l1 * l1
                - b[1] * l13 * g1.sin() / a1
                + b[3] * l13 * w.powi(3) * g1.cos() / a1
                - b[5] * l23 * h.sin() / a1
                + b[7] * l23 * w.powi(3) * h.cos() / a1;
            let da2 = -b[9] * a1.powi(3) * s2 / 24.0 + b[11] * a1.powi(3) * c2 / 24.0
                - b[13] * a2 / 2.0
                - 27.0 * b[14] * a2.powi(3) / 8.0
                - 3.0 * b[14] * l2 * l2 * w * w * a2;
            let dg2 = s2d + 3.0 * theta1
                - b[9] * a1.powi(3) * c2 / (24.0 * a2)
                - b[11] * a1.powi(3) * s2 / (24.0 * a2)
                - b[12] * a2 * a2 / 8.0
                - b[12] * l2 * l2;
            [da1, s1 - theta1, da2, dg2]
        }
    }
}

#[test]
fn cartesian_slow_flows_agree_with_the_corrected_polar_forms() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for case in Case::ALL {
        let mut p = defaults(case);
        for k in 0..case.detunings() {
            p[k] = 30.0 * rng.next();
        }
        for _ in 0..50 {
            let x = [
                0.6 * rng.next(),
                0.6 * rng.next(),
                0.1 * rng.next(),
                0.1 * rng.next(),
            ];
            let mut f = [0.0; 4];
            slow_flow(case, &x, &p, &mut f);
            let [a1, a2, g1, g2] = derived_quantities(case, &x);
            let want = polar_rates(case, &p, [a1, g1, a2, g2]);
            // Polar rates from the Cartesian ones.
            let da1 = (x[0] * f[0] + x[1] * f[1]) / a1;
            let dg1 = (x[0] * f[1] - x[1] * f[0]) / (a1 * a1);
            let da2 = (x[2] * f[2] + x[3] * f[3]) / a2;
            let dpsi2 = (x[2] * f[3] - x[3] * f[2]) / (a2 * a2);
            let dg2 = match case {
                Case::OneToOne => dg1 - dpsi2,
                _ => dpsi2 - 3.0 * dg1,
            };
            for (k, (got, want)) in [da1, dg1, da2, dg2].iter().zip(want).enumerate() {
                let scale = 1.0 + want.abs();
                assert!(
                    (got - want).abs() < 1e-9 * scale,
                    "{case:?} component {k} at {x:?}: cartesian {got}, polar {want}"
                );
            }
        }
    }
}

#[test]
fn eps_scales_the_rates_but_not_the_equilibria() {
    for case in Case::ALL {
        let mut p = defaults(case);
        let x = [0.1, -0.2, 0.01, 0.02];
        let mut f1 = [0.0; 4];
        slow_flow(case, &x, &p, &mut f1);
        p[case.eps_index()] = 0.01;
        let mut f2 = [0.0; 4];
        slow_flow(case, &x, &p, &mut f2);
        for k in 0..4 {
            assert!((f2[k] - 0.01 * f1[k]).abs() <= 1e-12 * f1[k].abs().max(1.0));
        }
    }
}

#[test]
fn dual_numbers_give_the_finite_difference_jacobian() {
    use num_dual::Dual64;
    for problem in all() {
        let p = problem.info().default_parameters();
        let x = [0.3, -0.1, 0.02, 0.01];
        for j in 0..4 {
            let xd: Vec<Dual64> = (0..4)
                .map(|i| Dual64::new(x[i], if i == j { 1.0 } else { 0.0 }))
                .collect();
            let pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
            let mut fd = vec![Dual64::from(0.0); 4];
            problem.rhs_dual(&xd, &pd, &mut fd);
            let h = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
            problem.rhs_f64(&xp, &p, &mut fp);
            problem.rhs_f64(&xm, &p, &mut fm);
            for i in 0..4 {
                let fdiff = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd[i].eps - fdiff).abs() < 1e-5 * (1.0 + fdiff.abs()),
                    "{} d f{i}/d x{j}: dual {} fd {fdiff}",
                    problem.info().name,
                    fd[i].eps
                );
            }
        }
        // A parameter derivative: d f / d K2f (enters B1, B9) is exact too.
        let k = problem.info().parameter_index("K2f").unwrap();
        let xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from(v)).collect();
        let pd: Vec<Dual64> = p
            .iter()
            .enumerate()
            .map(|(i, &v)| Dual64::new(v, if i == k { 1.0 } else { 0.0 }))
            .collect();
        let mut fd = vec![Dual64::from(0.0); 4];
        problem.rhs_dual(&xd, &pd, &mut fd);
        let h = 1.0;
        let (mut pp, mut pm) = (p.clone(), p.clone());
        pp[k] += h;
        pm[k] -= h;
        let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
        problem.rhs_f64(&x, &pp, &mut fp);
        problem.rhs_f64(&x, &pm, &mut fm);
        for i in 0..4 {
            let fdiff = (fp[i] - fm[i]) / (2.0 * h);
            assert!((fd[i].eps - fdiff).abs() < 1e-6 * (1e-9 + fdiff.abs()));
        }
    }
}

#[test]
fn linear_limit_of_the_one_to_one_flow() {
    // Far from resonance the response is nearly linear: with the coupling switched off
    // (a b = I/M makes 1/M - ab/I = 0) the front equilibrium is the damped linear one.
    let mut p = defaults(Case::OneToOne);
    let o = Case::OneToOne.detunings();
    p[o + 1] = p[o] * p[o + 2] * p[o + 3]; // I = M a b
    let x0 = [0.0; 4];
    let mut f = [0.0; 4];
    slow_flow(Case::OneToOne, &x0, &p, &mut f);
    // At x = 0 the rates are the forcing alone.
    let force = p[o + 12];
    assert!((f[0] + force / 2.0).abs() < 1e-15 && f[1] == 0.0);
    let c = Coefficients::<f64>::from_physical(&p[o..o + 14]);
    assert!(c.b[4].abs() < 1e-15 && c.b[8].abs() < 1e-15);
    let (kappa, nu) = (c.b[2] / 2.0, p[0]);
    let d = 2.0 * (kappa * kappa + nu * nu);
    let (p1, q1) = (-force * kappa / d, -force * nu / d);
    // Rear mode: c2 = p2 - i q2 = -(F/2) e^{-i phi} / (kappa2 + i nu), by complex division.
    let (kappa2, phi) = (c.b[13] / 2.0, p[o + 13]);
    let (fr, fi) = (-force / 2.0 * phi.cos(), force / 2.0 * phi.sin());
    let den = kappa2 * kappa2 + nu * nu;
    let (cr, ci) = ((fr * kappa2 + fi * nu) / den, (fi * kappa2 - fr * nu) / den);
    let mut f = [0.0; 4];
    // The cubic terms at a ~ 6e-5 shift the detuning by ~1e-8 relative.
    slow_flow(Case::OneToOne, &[p1, q1, cr, -ci], &p, &mut f);
    assert!(f.iter().all(|v| v.abs() < 1e-7 * force), "{f:?}");
    // and the state is not a trivial root: a wrong phase convention fails
    slow_flow(Case::OneToOne, &[p1, -q1, cr, ci], &p, &mut f);
    assert!(
        f[0].abs() > 1e-3 * force && f[3].abs() > 1e-3 * force,
        "{f:?}"
    );
}

#[test]
fn derived_amplitudes_and_wrapped_phases() {
    let d = derived_quantities(Case::OneToOne, &[3.0, 4.0, 0.0, -2.0]);
    assert!((d[0] - 5.0).abs() < 1e-15 && (d[1] - 2.0).abs() < 1e-15);
    assert!((d[2] - 4.0f64.atan2(3.0)).abs() < 1e-15);
    assert!(d[3] > -std::f64::consts::PI && d[3] <= std::f64::consts::PI);
    let d = derived_quantities(Case::OneToThreePrimary, &[0.0, 1.0, 1.0, 0.0]);
    // gamma2 = psi2 - 3 gamma1 = -3 pi/2 -> pi/2
    assert!(
        (d[3] - std::f64::consts::FRAC_PI_2).abs() < 1e-12,
        "{}",
        d[3]
    );
}
