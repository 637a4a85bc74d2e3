//! nalgebra versus LAPACK dense LU solves, to place `linalg::LAPACK_MIN_DIM`.
//!
//! Run: `OPENBLAS_NUM_THREADS=1 cargo bench -p continuation --features lapack --bench lu`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{DMatrix, DVector};

fn system(n: usize) -> (DMatrix<f64>, DVector<f64>) {
    let a = DMatrix::from_fn(n, n, |i, j| {
        ((i * 7 + j * 13) % 17) as f64 / 17.0 + if i == j { 3.0 } else { 0.0 }
    });
    (a, DVector::from_fn(n, |i, _| (i as f64).sin()))
}

fn lu(c: &mut Criterion) {
    let mut group = c.benchmark_group("lu solve");
    for n in [8, 16, 32, 48, 64, 96, 128, 196] {
        let (a, b) = system(n);
        group.bench_with_input(BenchmarkId::new("nalgebra", n), &n, |bench, _| {
            bench.iter(|| {
                let mut x = b.clone();
                nalgebra::LU::new(a.clone()).solve_mut(&mut x);
                x
            })
        });
        group.bench_with_input(BenchmarkId::new("lapack", n), &n, |bench, _| {
            bench.iter(|| {
                let mut x = b.clone();
                continuation::linalg::lapack_solve(a.clone(), &mut x);
                x
            })
        });
    }
    group.finish();
}

criterion_group!(benches, lu);
criterion_main!(benches);
