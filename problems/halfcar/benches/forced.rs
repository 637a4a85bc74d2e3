//! The periodic response of the half car's equations of motion (`halfcar-eom-1to3-primary`,
//! eps = 5e-4, sigma2 = 0) started from the leading order of a slow-flow point:
//!
//! - per point: harmonic balance at H = 5 and collocation at NTST 40, NCOL 4 (fixed mesh),
//!   stability included, against the cycle tracer on the same mesh and dimension (the slow
//!   flow's limit cycles from its Hopf point H1); per point = (median of 41 steps - median
//!   of 1 step) / 40, steps of a fixed length;
//! - one frequency-response curve (sigma1 from -40 to 10) three ways: harmonic balance,
//!   collocation, and a `sweep` of the equations of motion by time integration (41 values
//!   up and down, 200 forcing periods each; the stable part only).
//!
//! Run: `cargo bench -p halfcar --bench forced`.

use continuation::cycles::{continue_cycles, CycleSettings, HopfPoint};
use continuation::{
    continue_forced_from, Branch, Direction, DynProblem, ForcedMethod, ForcedSettings,
    HarmonicBalanceSettings, Settings, SpecialKind,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use halfcar::reproduce::search::{problem_of, search, SeedDensity};
use halfcar::reproduce::thesis::figures;
use halfcar::{initial_state, sweep, Case, HalfCarEom, SweepOptions};

/// The small parameter of the runs.
const EPS: f64 = 5e-4;
/// Steps of the long per-point runs (less the one-step run's).
const STEPS: usize = 40;

/// The run of fig. 4.4 in sigma1, its slow-flow curves, the parameter vector and the free
/// parameter's index.
fn slow_flow() -> (Vec<halfcar::reproduce::Curve>, Vec<f64>, usize) {
    let spec = figures()
        .into_iter()
        .flat_map(|f| f.runs)
        .find(|r| r.id == "halfcar-1to3-primary-sigma1")
        .expect("fig. 4.4 has a run in sigma1");
    let (_, params, free) = problem_of(&spec).expect("the run's parameters exist");
    let found = search(&spec, SeedDensity::Reduced).expect("the curve search runs");
    (found.curves, params, free)
}

/// The collocation mesh of every run: NTST 40, NCOL 4, fixed.
fn mesh() -> CycleSettings {
    CycleSettings {
        ntst: 40,
        ncol: 4,
        adapt_every: 0,
        ..CycleSettings::default()
    }
}

/// `branch`, checked to have taken `steps` steps (fixed steps: the same work each time).
fn took(branch: Branch, steps: usize) -> Branch {
    assert_eq!(
        branch.points.len(),
        steps + 1,
        "{}",
        branch.termination.reason
    );
    branch
}

/// The forced options of a method.
fn method(harmonic_balance: bool) -> ForcedSettings {
    let collocation = mesh();
    if harmonic_balance {
        ForcedSettings {
            method: ForcedMethod::HarmonicBalance,
            harmonic_balance: HarmonicBalanceSettings {
                harmonics: 5,
                ..HarmonicBalanceSettings::default()
            },
            collocation,
            ..ForcedSettings::default()
        }
    } else {
        ForcedSettings {
            collocation,
            ..ForcedSettings::default()
        }
    }
}

/// The response of the equations of motion from the slow-flow state `x` at `params`.
fn respond(
    params: &[f64],
    free: usize,
    x: [f64; 4],
    settings: &Settings,
    forced: &ForcedSettings,
) -> Branch {
    let problem = HalfCarEom::new(Case::OneToThreePrimary);
    let p = params.to_vec();
    let orbit = move |t: f64, y: &mut [f64]| {
        y.copy_from_slice(&initial_state(Case::OneToThreePrimary, &p, &x, t))
    };
    continue_forced_from(&problem, params, free, &orbit, settings, forced)
        .expect("the response starts")
}

fn benches(c: &mut Criterion) {
    let (curves, mut params, free) = slow_flow();
    params[Case::OneToThreePrimary.eps_index()] = EPS;
    // The stable upper branch of curve 1 near sigma1 = -12, away from its folds.
    let upper = curves[0]
        .branch
        .points
        .iter()
        .filter(|p| p.stable && p.derived.get("a1").unwrap_or(0.0) > 0.15)
        .min_by(|a, b| {
            (a.parameter + 12.0)
                .abs()
                .total_cmp(&(b.parameter + 12.0).abs())
        })
        .expect("curve 1 has its stable upper branch");
    let x = [upper.x[0], upper.x[1], upper.x[2], upper.x[3]];
    let mut at = params.clone();
    at[free] = upper.parameter;

    let mut group = c.benchmark_group("half-car eom 1:3 primary, per point");
    group.sample_size(10);
    for (name, hb) in [
        ("harmonic balance H5", true),
        ("collocation NTST40 NCOL4", false),
    ] {
        let forced = method(hb);
        for steps in [1, 1 + STEPS] {
            let settings = Settings {
                ds: 0.05,
                ds_max: 0.05,
                max_steps: steps,
                direction: Direction::Forward,
                ..Settings::default()
            };
            group.bench_with_input(BenchmarkId::new(name, steps), &steps, |b, _| {
                b.iter(|| took(respond(&at, free, x, &settings, &forced), steps))
            });
        }
    }
    // The cycle tracer on the same mesh: the slow flow's cycles from H1 of curve 2.
    let slow = halfcar::HalfCar::new(Case::OneToThreePrimary);
    let h1 = curves
        .iter()
        .flat_map(|c| &c.branch.special_points)
        .find(|sp| sp.kind == SpecialKind::H)
        .expect("the slow flow has its Hopf point");
    let hopf = HopfPoint {
        x: h1.x.clone(),
        parameter: h1.parameter,
        frequency: h1.frequency.expect("a Hopf point has its frequency"),
    };
    let mut slow_params = slow.info().default_parameters();
    slow_params[free] = h1.parameter;
    let cycle = mesh();
    for steps in [1, 1 + STEPS] {
        let settings = Settings {
            ds: 0.002,
            ds_max: 0.002,
            max_steps: steps,
            ..Settings::default()
        };
        group.bench_with_input(
            BenchmarkId::new("cycle tracer NTST40 NCOL4", steps),
            &steps,
            |b, _| {
                b.iter(|| {
                    let branch =
                        continue_cycles(&slow, &slow_params, free, &hopf, &settings, &cycle);
                    took(branch.unwrap(), steps)
                })
            },
        );
    }
    group.finish();

    // One curve three ways, from the lower branch near sigma1 = -39.
    let lower = &curves[0].branch.points[20];
    let x = [lower.x[0], lower.x[1], lower.x[2], lower.x[3]];
    let mut at = params.clone();
    at[free] = lower.parameter;
    let mut group = c.benchmark_group("half-car eom 1:3 primary, one curve sigma1 -40..10");
    group.sample_size(10);
    let settings = Settings {
        param_min: -40.0,
        param_max: 10.0,
        direction: Direction::Both,
        ..Settings::default()
    };
    for (name, hb) in [
        ("harmonic balance H5", true),
        ("collocation NTST40 NCOL4", false),
    ] {
        let forced = method(hb);
        group.bench_function(name, |b| {
            b.iter(|| {
                let branch = respond(&at, free, x, &settings, &forced);
                assert!(
                    branch
                        .special_points
                        .iter()
                        .filter(|s| s.kind == SpecialKind::LPC)
                        .count()
                        == 2
                );
                branch
            })
        });
    }
    let start = initial_state(Case::OneToThreePrimary, &at, &x, 0.0);
    group.bench_function("sweep 41 values up and down, 200 periods each", |b| {
        b.iter(|| {
            sweep(
                Case::OneToThreePrimary,
                &params,
                free,
                -40.0,
                10.0,
                start,
                &SweepOptions::default(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(forced, benches);
criterion_main!(forced);
