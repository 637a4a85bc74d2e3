//! Criterion benchmarks of whole continuation runs. Throughput is reported in accepted
//! points, so criterion's "elem/s" inverts to the time per point (eigenvalues and every
//! event test included).
//!
//! Run: `cargo bench --bench continuation`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

use continuation::{continue_branch, DynProblem, Settings};

fn bench_run(
    c: &mut Criterion,
    name: &str,
    problem: &dyn DynProblem,
    free: &str,
    min: f64,
    max: f64,
) {
    let info = problem.info();
    let params = info.default_parameters();
    let free = info.parameter_index(free).unwrap();
    let settings = Settings {
        param_min: min,
        param_max: max,
        ..Settings::default()
    };
    let points = continue_branch(problem, &params, free, &info.start, &settings)
        .unwrap()
        .points
        .len();
    let mut group = c.benchmark_group("continuation");
    group.throughput(Throughput::Elements(points as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            continue_branch(problem, black_box(&params), free, &info.start, &settings).unwrap()
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_run(
        c,
        "duffing sigma -1..3",
        &samples::Duffing::default(),
        "sigma",
        -1.0,
        3.0,
    );
    bench_run(
        c,
        "brusselator B 1..3",
        &samples::Brusselator::default(),
        "B",
        1.0,
        3.0,
    );
}

criterion_group!(engine, benches);
criterion_main!(engine);
