//! The slow flows against the equations of motion they were derived from: at stable
//! slow-flow equilibria the harmonic amplitudes of the simulated steady state (eps-ordered
//! coefficients) approach the equilibrium as eps -> 0, with an error falling like eps.

use continuation::DynProblem;
use halfcar::{initial_state, simulate, Case, HalfCar, SimulationOptions};
use nalgebra::{Matrix4, Vector4};
use num_dual::Dual64;
use ode::OdeOptions;

fn params(case: Case, set: &[(&str, f64)]) -> Vec<f64> {
    let problem = HalfCar::new(case);
    let info = problem.info();
    let mut p = info.default_parameters();
    for (name, value) in set {
        p[info.parameter_index(name).unwrap()] = *value;
    }
    p
}

/// `f(x)` and its exact Jacobian from the problem's own right-hand side (dual numbers).
fn rhs_and_jacobian(problem: &HalfCar, x: &[f64; 4], p: &[f64]) -> (Vector4<f64>, Matrix4<f64>) {
    let pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
    let mut f = Vector4::zeros();
    let mut jac = Matrix4::zeros();
    for j in 0..4 {
        let xd: Vec<Dual64> = (0..4)
            .map(|i| Dual64::new(x[i], if i == j { 1.0 } else { 0.0 }))
            .collect();
        let mut fd = vec![Dual64::from(0.0); 4];
        problem.rhs_dual(&xd, &pd, &mut fd);
        for i in 0..4 {
            f[i] = fd[i].re;
            jac[(i, j)] = fd[i].eps;
        }
    }
    (f, jac)
}

/// Newton's method on the slow flow, from `guess`.
fn newton(problem: &HalfCar, p: &[f64], guess: [f64; 4]) -> Option<[f64; 4]> {
    let mut x = guess;
    for _ in 0..50 {
        let (f, jac) = rhs_and_jacobian(problem, &x, p);
        let dx = jac.lu().solve(&(-f))?;
        for i in 0..4 {
            x[i] += dx[i];
        }
        let scale = x.iter().map(|v| v.abs()).fold(1e-8, f64::max);
        if dx.norm() < 1e-13 * scale {
            return Some(x);
        }
    }
    None
}

/// Slow-flow equilibrium at `p`, reached by natural continuation in parameter `k` from
/// `from` (where the zero state is a good guess) in `steps` steps.
fn equilibrium(problem: &HalfCar, p: &[f64], k: usize, from: f64, steps: usize) -> [f64; 4] {
    let target = p[k];
    let mut q = p.to_vec();
    let mut x = [0.0; 4];
    for s in 0..=steps {
        q[k] = if steps == 0 {
            target
        } else {
            from + (target - from) * s as f64 / steps as f64
        };
        x = newton(problem, &q, x).unwrap_or_else(|| panic!("Newton failed at {}", q[k]));
    }
    x
}

/// Largest real part of the slow-flow eigenvalues (rates per unit tau).
fn max_real_eigenvalue(problem: &HalfCar, p: &[f64], x: &[f64; 4]) -> f64 {
    let (_, jac) = rhs_and_jacobian(problem, x, p);
    jac.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Relative error of each mode's `(p_i, q_i)` between a simulation at `eps` and the
/// slow-flow equilibrium `x`, starting 10 % off the equilibrium (mode 1 scaled by 1.1,
/// mode 2 by 0.9) so that convergence to it also shows its stability. (Where the slow flow
/// is bistable a much larger kick can cross into the other basin, as it should.)
fn simulated_errors(case: Case, p: &[f64], x: &[f64; 4], eps: f64) -> [f64; 2] {
    let problem = HalfCar::new(case);
    let mut q = p.to_vec();
    q[case.eps_index()] = eps;
    let rate = -max_real_eigenvalue(&problem, &q, x);
    assert!(rate > 0.0, "{case:?}: equilibrium {x:?} is not stable");
    let omega = case.forcing_frequency(&q);
    let period = std::f64::consts::TAU / omega.abs();
    // 14 e-foldings of the slowest slow-flow mode, then 5 periods of averaging.
    let settle = (14.0 / rate / period).ceil() as usize;
    let options = SimulationOptions {
        periods: settle + 10,
        average_periods: 5,
        record_periods: 0,
        samples_per_period: 64,
        ode: OdeOptions {
            rtol: 1e-10,
            atol: 1e-13,
            ..OdeOptions::default()
        },
    };
    let start = [1.1 * x[0], 1.1 * x[1], 0.9 * x[2], 0.9 * x[3]];
    let y0 = initial_state(case, &q, &start, 0.0);
    let sim = simulate(case, &q, y0, &options).expect("simulation");
    let got = sim.amplitudes.x();
    let e1 = (got[0] - x[0]).hypot(got[1] - x[1]) / x[0].hypot(x[1]);
    let e2 = (got[2] - x[2]).hypot(got[3] - x[3]) / x[2].hypot(x[3]);
    eprintln!(
        "{case:?} eps {eps:e}: x* {x:?} sim {got:?} rel.err ({e1:.3e}, {e2:.3e}), drift {:?}, \
         {} periods, {} steps",
        sim.drift, options.periods, sim.stats.accepted
    );
    [e1, e2]
}

/// Runs three eps values, each half the previous, and checks that both modes' errors are
/// small and fall roughly in proportion to eps (ratio between 0.3 and 0.7 per halving).
fn check_first_order_convergence(case: Case, p: &[f64], x: &[f64; 4], eps0: f64, tol0: f64) {
    let eps = [eps0, eps0 / 2.0, eps0 / 4.0];
    let errors: Vec<[f64; 2]> = eps
        .iter()
        .map(|&e| simulated_errors(case, p, x, e))
        .collect();
    for mode in 0..2 {
        assert!(
            errors[0][mode] < tol0,
            "{case:?} mode {}: error {} at eps {eps0} exceeds {tol0}",
            mode + 1,
            errors[0][mode]
        );
        for k in 0..2 {
            let ratio = errors[k + 1][mode] / errors[k][mode];
            assert!(
                (0.3..0.7).contains(&ratio),
                "{case:?} mode {}: error ratio {ratio} for eps {} -> {} (errors {:?}) is not \
                 first order",
                mode + 1,
                eps[k],
                eps[k + 1],
                errors
            );
        }
    }
}

#[test]
fn one_to_one_far_from_resonance_thesis_forcing() {
    let case = Case::OneToOne;
    let problem = HalfCar::new(case);
    let p = params(case, &[("sigma", -70.0)]);
    let x = equilibrium(&problem, &p, 0, -70.0, 0);
    check_first_order_convergence(case, &p, &x, 1e-3, 0.1);
}

#[test]
fn one_to_one_nonlinear_response() {
    let case = Case::OneToOne;
    let problem = HalfCar::new(case);
    // Below the bistable interval (lower branch) and above it (upper branch, a1 ~ 0.1,
    // detuning shifted by 3 B1 a1^2 / 8 ~ -2).
    for (sigma, from) in [(-20.0, -40.0), (2.0, 20.0)] {
        let p = params(case, &[("sigma", sigma), ("F", 1.0)]);
        let x = equilibrium(&problem, &p, 0, from, 40);
        check_first_order_convergence(case, &p, &x, 2e-3, 0.4);
    }
}

#[test]
fn one_to_three_primary() {
    let case = Case::OneToThreePrimary;
    let problem = HalfCar::new(case);
    // lower branch, upper branch inside the bistable interval (reached from above), and a
    // point with internal detuning.
    for (s1, s2, from) in [(-25.0, 0.0, -40.0), (-12.0, 0.0, 10.0), (-2.0, 3.0, 10.0)] {
        let p = params(case, &[("sigma1", s1), ("sigma2", s2)]);
        let x = equilibrium(&problem, &p, 0, from, 60);
        check_first_order_convergence(case, &p, &x, 2e-3, 0.4);
    }
}

#[test]
fn one_to_three_superharmonic() {
    let case = Case::OneToThreeSuperharmonic;
    let problem = HalfCar::new(case);
    for (s1, s2, from) in [(-10.0, 0.0, -50.0), (-17.0, 0.0, 10.0), (0.0, -2.0, 10.0)] {
        let p = params(case, &[("sigma1", s1), ("sigma2", s2)]);
        let x = equilibrium(&problem, &p, 0, from, 60);
        // Hard forcing: larger first-order constants, so smaller eps.
        check_first_order_convergence(case, &p, &x, 5e-4, 0.4);
    }
}
