//! Cycle continuation: whole runs from a Hopf point (time per step = median / steps) on a
//! 2-D and a 4-D system, and a whole forced-response run of the forced Duffing oscillator
//! on the same mesh (2-D, 200 steps, its start's 50-period integration included), and the condensed collocation solve against a dense LU of the
//! whole collocation system (the baseline it replaces), NTST 20, NCOL 4; and the Floquet
//! multipliers of 60 transfer matrices of size 4 by the periodic QR algorithm against the
//! eigenvalues of their explicit product (fast but inaccurate); and the time per point of
//! a forced 4-state response by harmonic balance (H = 5) and by collocation.
//!
//! Run: `cargo bench -p continuation --bench cycles` (`-- harmonic` for the last group)

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

use continuation::cycles::collocation::{Border, Discretisation, Time};
use continuation::cycles::periodic_schur::product_eigenvalues;
use continuation::eval::Evaluator;
use continuation::linalg::eigenvalues;
use continuation::{
    continue_cycles, continue_forced, CycleSettings, ForcedMethod, ForcedSettings,
    HarmonicBalanceSettings, HopfPoint, Parameter, Problem, ProblemInfo, Scalar, Settings,
};
use nalgebra::DMatrix;

/// Brusselator `x' = A - (B + 1) x + x^2 y`, `y' = B x - x^2 y`; Hopf at `B = 1 + A^2`.
struct Brusselator(ProblemInfo);
impl Problem for Brusselator {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let u2v = x[0] * x[0] * x[1];
        f[0] = p[0] - (p[1] + 1.0) * x[0] + u2v;
        f[1] = p[1] * x[0] - u2v;
    }
}

/// Two Brusselators coupled by diffusion `d` in `x`: the in-phase mode has the single
/// cell's Hopf point at `B = 1 + A^2`, the anti-phase mode is damped by `2 d`.
struct Pair(ProblemInfo);
impl Problem for Pair {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (a, b, d) = (p[0], p[1], p[2]);
        for cell in 0..2 {
            let (u, v) = (x[2 * cell], x[2 * cell + 1]);
            let other = x[2 * (1 - cell)];
            let u2v = u * u * v;
            f[2 * cell] = a - (b + 1.0) * u + u2v + (other - u) * d;
            f[2 * cell + 1] = b * u - u2v;
        }
    }
}

/// Forced Duffing `x'' + 2 mu x' + x + alpha x^3 = F cos(Omega t)`, period `2 pi / Omega`.
struct Duffing(ProblemInfo);
impl Problem for Duffing {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        let (omega, mu, alpha, force) = (p[0], p[1], p[2], p[3]);
        f[0] = x[1];
        f[1] = -x[1] * mu * 2.0 - x[0] - x[0] * x[0] * x[0] * alpha + force * (omega * t).cos();
    }
    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        Some(p[0].recip() * (2.0 * std::f64::consts::PI))
    }
}

/// Two forced cubic oscillators coupled by a spring (4 states), the first forced:
/// `x1'' + 2 zeta x1' + x1 + k (x1 - x2) + alpha x1^3 = F cos(Omega t)`,
/// `x2'' + 2 zeta x2' + x2 + k (x2 - x1) + alpha x2^3 = 0`.
struct TwoMass(ProblemInfo);
impl Problem for TwoMass {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs_at(x, S::from(0.0), p, f)
    }
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        let (omega, zeta, k, alpha, force) = (p[0], p[1], p[2], p[3], p[4]);
        let spring = (x[0] - x[2]) * k;
        f[0] = x[1];
        f[1] =
            -x[1] * zeta * 2.0 - x[0] - spring - x[0].powi(3) * alpha + force * (omega * t).cos();
        f[2] = x[3];
        f[3] = -x[3] * zeta * 2.0 - x[2] + spring - x[2].powi(3) * alpha;
    }
    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        Some(p[0].recip() * (2.0 * std::f64::consts::PI))
    }
}

fn info(variables: &[&str], parameters: &[(&str, f64)]) -> ProblemInfo {
    ProblemInfo {
        name: "bench".into(),
        description: String::new(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters: parameters
            .iter()
            .map(|(p, v)| Parameter::new(p, *v, ""))
            .collect(),
        derived: vec![],
        start: vec![0.0; variables.len()],
    }
}

const STEPS: usize = 200;

fn runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycle continuation, 200 steps");
    group.sample_size(20);
    let settings = Settings {
        max_steps: STEPS,
        ds_max: 0.1,
        ..Settings::default()
    };
    let cycle = CycleSettings::default();
    let two = Brusselator(info(&["x", "y"], &[("A", 1.0), ("B", 2.0)]));
    let hopf = HopfPoint {
        x: vec![1.0, 2.0],
        parameter: 2.0,
        frequency: 1.0,
    };
    group.bench_function("brusselator 2-D", |b| {
        b.iter(|| {
            let branch = continue_cycles(&two, &[1.0, 2.0], 1, &hopf, &settings, &cycle).unwrap();
            assert_eq!(branch.points.len(), STEPS + 1);
            branch
        })
    });
    let four = Pair(info(
        &["x1", "y1", "x2", "y2"],
        &[("A", 1.0), ("B", 2.0), ("d", 0.1)],
    ));
    let hopf = HopfPoint {
        x: vec![1.0, 2.0, 1.0, 2.0],
        parameter: 2.0,
        frequency: 1.0,
    };
    let duffing = Duffing(info(
        &["x", "v"],
        &[("Omega", 0.9), ("mu", 0.01), ("alpha", 0.1), ("F", 0.03)],
    ));
    let forced = ForcedSettings {
        collocation: cycle.clone(),
        transient_periods: 50,
        ..ForcedSettings::default()
    };
    let params = [0.9, 0.01, 0.1, 0.03];
    group.bench_function("forced duffing 2-D", |b| {
        b.iter(|| {
            let branch =
                continue_forced(&duffing, &params, 0, &[0.0, 0.0], &settings, &forced).unwrap();
            assert_eq!(branch.points.len(), STEPS + 1);
            branch
        })
    });
    group.bench_function("coupled brusselators 4-D", |b| {
        b.iter(|| {
            let branch =
                continue_cycles(&four, &[1.0, 2.0, 0.1], 1, &hopf, &settings, &cycle).unwrap();
            assert_eq!(branch.points.len(), STEPS + 1);
            branch
        })
    });
    group.finish();
}

fn solves(c: &mut Criterion) {
    let mut group = c.benchmark_group("collocation solve, NCOL 4");
    let two = Brusselator(info(&["x", "y"], &[("A", 1.0), ("B", 2.5)]));
    for ntst in [20, 50] {
        let disc = Discretisation::uniform(2, ntst, 4);
        let mut eval = Evaluator::new(&two, &[1.0, 2.5], 1);
        // A circle around the equilibrium as the orbit guess.
        let mut y = vec![0.0; disc.unknowns()];
        for k in 0..disc.nodes() {
            let phase = 2.0 * std::f64::consts::PI * disc.node_time(k);
            y[2 * k] = 1.0 + 0.5 * phase.cos();
            y[2 * k + 1] = 2.5 + 0.5 * phase.sin();
        }
        y[disc.period_index()] = 6.5;
        y[disc.param_index()] = 2.5;
        let phase = Border {
            coefficients: disc.phase_coefficients(&y),
            rhs: 0.0,
        };
        let arclength = Border {
            coefficients: vec![1.0 / disc.unknowns() as f64; disc.unknowns()],
            rhs: 0.0,
        };
        let system = disc.assemble(&mut eval, Time::Autonomous, &y, [&phase, &arclength], true);
        group.bench_with_input(BenchmarkId::new("assemble", ntst), &ntst, |b, _| {
            b.iter(|| disc.assemble(&mut eval, Time::Autonomous, &y, [&phase, &arclength], true))
        });
        group.bench_with_input(BenchmarkId::new("condensed", ntst), &ntst, |b, _| {
            b.iter(|| system.clone().solve().unwrap())
        });
        group.bench_with_input(
            BenchmarkId::new("dense LU baseline", ntst),
            &ntst,
            |b, _| {
                b.iter(|| {
                    let (a, rhs) = system.to_dense();
                    a.lu().solve(&rhs).unwrap()
                })
            },
        );
    }
    group.finish();
}

fn multipliers(c: &mut Criterion) {
    let mut group = c.benchmark_group("multipliers of 60 factors 4 x 4");
    let mut seed = 5u64;
    let mut noise = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let factors: Vec<DMatrix<f64>> = (0..60)
        .map(|_| DMatrix::identity(4, 4) + DMatrix::from_fn(4, 4, |_, _| 0.2 * noise()))
        .collect();
    group.bench_function("periodic QR", |b| {
        b.iter(|| product_eigenvalues(std::hint::black_box(&factors)))
    });
    group.bench_function("explicit product", |b| {
        b.iter(|| {
            let m = std::hint::black_box(&factors)
                .iter()
                .fold(DMatrix::identity(4, 4), |p, f| f * p);
            eigenvalues(m.as_slice(), 4)
        })
    });
    group.finish();
}

/// Accepted steps of a forced run whose time, less that of a one-step run (the start and
/// its transient integration), gives the time per point.
const FORCED_STEPS: usize = 100;

/// The forced response of the 4-state two-mass oscillator over the same curve (Omega
/// from 0.8 up, 1 and `1 + FORCED_STEPS` steps) by harmonic balance at H = 5 (32 AFT
/// samples, 45 unknowns, Hill matrix 44 x 44) and by collocation at NTST 20, NCOL 4:
/// per point `(median(101 steps) - median(1 step)) / 100`, stability included.
fn forced_per_point(c: &mut Criterion) {
    let mut group = c.benchmark_group("harmonic balance vs collocation, forced 4-D");
    group.sample_size(10);
    let problem = TwoMass(info(
        &["x1", "v1", "x2", "v2"],
        &[
            ("Omega", 0.8),
            ("zeta", 0.02),
            ("k", 0.3),
            ("alpha", 0.1),
            ("F", 0.05),
        ],
    ));
    let params = [0.8, 0.02, 0.3, 0.1, 0.05];
    let balance = ForcedSettings {
        method: ForcedMethod::HarmonicBalance,
        harmonic_balance: HarmonicBalanceSettings {
            harmonics: 5,
            ..HarmonicBalanceSettings::default()
        },
        transient_periods: 50,
        ..ForcedSettings::default()
    };
    let collocation = ForcedSettings {
        transient_periods: 50,
        ..ForcedSettings::default()
    };
    for (name, forced) in [
        ("harmonic balance H5", &balance),
        ("collocation", &collocation),
    ] {
        for steps in [1, 1 + FORCED_STEPS] {
            let settings = Settings {
                max_steps: steps,
                ds_max: 0.02,
                param_max: 5.0,
                ..Settings::default()
            };
            group.bench_with_input(BenchmarkId::new(name, steps), &steps, |b, _| {
                b.iter(|| {
                    let branch =
                        continue_forced(&problem, &params, 0, &[0.0; 4], &settings, forced)
                            .unwrap();
                    assert_eq!(
                        branch.points.len(),
                        steps + 1,
                        "{}",
                        branch.termination.reason
                    );
                    branch
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, runs, solves, multipliers, forced_per_point);
criterion_main!(benches);
