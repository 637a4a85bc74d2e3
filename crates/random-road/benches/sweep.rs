//! Criterion benchmark of the thesis sweeps: 4 currents x 36 speeds (5..40 m/s), quarter car
//! and half car (exact and neglected delay). Run with
//! `cargo bench -p random-road --bench sweep`.

use criterion::{criterion_group, criterion_main, Criterion};
use random_road::model::Delay;
use random_road::params::Parameters;
use random_road::sweep::{sweep, ModelKind, SweepSpec};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let params = Parameters::thesis();
    let quarter = SweepSpec::thesis(ModelKind::Quarter, &params);
    let half = SweepSpec::thesis(ModelKind::Half, &params);
    let half_neglected = SweepSpec {
        delay: Delay::Neglected,
        ..half.clone()
    };
    let mut g = c.benchmark_group("sweep");
    g.sample_size(30);
    g.bench_function("quarter_4x36", |b| {
        b.iter(|| sweep(black_box(&params), black_box(&quarter)).map(|r| r.points.len()))
    });
    g.bench_function("half_4x36_exact_delay", |b| {
        b.iter(|| sweep(black_box(&params), black_box(&half)).map(|r| r.points.len()))
    });
    g.bench_function("half_4x36_neglected_delay", |b| {
        b.iter(|| sweep(black_box(&params), black_box(&half_neglected)).map(|r| r.points.len()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
