//! Criterion benchmarks of continuation steps with stability on the 1-D Bratu problem: the
//! sparse path (the default 6 eigenvalues nearest the imaginary axis by shift-and-invert
//! Arnoldi) at n = 100, 1000, 10000, 100000 and the dense path (all eigenvalues) at
//! n = 100, 200. Each size
//! runs 1 and 21 steps of fixed length from lambda = 0; the time of one step is the
//! difference of the medians over 20 (the start's Newton and the symbolic analysis cancel).
//! And the whole run to the located fold of the 2-D Bratu problem on the sparse path, on
//! the N x N grids N = 30 and 50 (the target grid, N = 200, takes minutes).
//!
//! Run: `cargo bench --bench sparse`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

use continuation::{continue_branch, LinearAlgebra, Problem, Settings, SpecialKind, StopAt};
use samples::{Bratu1d, Bratu2d};

fn bench_size(c: &mut Criterion, linear_algebra: LinearAlgebra, n: usize) {
    let problem = Bratu1d::new(n);
    let start = Problem::info(&problem).start.clone();
    let mut group = c.benchmark_group(format!("bratu-1d {linear_algebra:?}"));
    group.sample_size(10);
    for steps in [1, 21] {
        let settings = Settings {
            ds: 0.05,
            ds_max: 0.05,
            max_steps: steps,
            linear_algebra,
            ..Settings::default()
        };
        let branch = continue_branch(&problem, &[0.0], 0, &start, &settings).unwrap();
        assert_eq!(
            branch.points.len(),
            steps + 1,
            "n = {n}: {:?}",
            branch.termination
        );
        group.bench_function(format!("n={n} steps={steps}"), |b| {
            b.iter(|| continue_branch(&problem, black_box(&[0.0]), 0, &start, &settings).unwrap())
        });
    }
    group.finish();
}

/// From lambda = 0 to the located fold of the 2-D Bratu problem on the `n x n` grid.
fn bench_fold_2d(c: &mut Criterion, n: usize) {
    let problem = Bratu2d::new(n);
    let start = Problem::info(&problem).start.clone();
    let settings = Settings {
        ds: 0.2,
        param_max: 8.0,
        stop_at: vec!["LP".parse::<StopAt>().unwrap()],
        linear_algebra: LinearAlgebra::Sparse,
        ..Settings::default()
    };
    let run = || continue_branch(&problem, black_box(&[0.0]), 0, &start, &settings).unwrap();
    let branch = run();
    assert_eq!(branch.special_points_of(SpecialKind::LP).count(), 1);
    let mut group = c.benchmark_group("bratu-2d Sparse, to the fold");
    group.sample_size(10);
    group.bench_function(format!("n={n}"), |b| b.iter(run));
    group.finish();
}

fn benches(c: &mut Criterion) {
    for n in [30, 50] {
        bench_fold_2d(c, n);
    }
    for n in [100, 1000, 10_000, 100_000] {
        bench_size(c, LinearAlgebra::Sparse, n);
    }
    for n in [100, 200] {
        bench_size(c, LinearAlgebra::Dense, n);
    }
}

criterion_group!(sparse, benches);
criterion_main!(sparse);
