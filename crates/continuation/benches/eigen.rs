//! Dense eigenvalues of a nonsymmetric matrix: `continuation::linalg::eigenvalues` (the
//! stability of equilibria, Hill's method for harmonic balance) against faer's
//! eigenvalues of the same matrix, to choose the dense eigensolver.
//!
//! Run: `cargo bench -p continuation --bench eigen`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// A nonsymmetric matrix with complex and real eigenvalues (column major).
fn matrix(n: usize) -> Vec<f64> {
    (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5 + if i == j { -1.0 } else { 0.0 }
        })
        .collect()
}

fn eigen(c: &mut Criterion) {
    let mut group = c.benchmark_group("dense eigenvalues");
    for n in [4, 8, 16, 44, 100] {
        let a = matrix(n);
        group.bench_with_input(BenchmarkId::new("linalg::eigenvalues", n), &n, |b, _| {
            b.iter(|| continuation::linalg::eigenvalues(&a, n).unwrap())
        });
        let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[j * n + i]);
        group.bench_with_input(BenchmarkId::new("faer eigenvalues", n), &n, |b, _| {
            b.iter(|| m.eigenvalues().unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, eigen);
criterion_main!(benches);
