//! Criterion benchmark of a family of 16 Duffing branches (forcing k = 0.2 ... 0.5, sigma
//! from -1 to 3, the command line's default settings) traced by `continue_family` on a
//! rayon pool of one thread (sequential) and of two threads.
//!
//! Run: `cargo bench --bench family`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

use continuation::{continue_family, DynProblem, Settings};

fn family(c: &mut Criterion) {
    let problem = samples::Duffing::default();
    let info = problem.info();
    let params = info.default_parameters();
    let free = info.parameter_index("sigma").unwrap();
    let member = info.parameter_index("k").unwrap();
    let values: Vec<f64> = (0..16).map(|i| 0.2 + 0.02 * i as f64).collect();
    let settings = Settings {
        param_min: -1.0,
        param_max: 3.0,
        ..Settings::default()
    };
    let mut group = c.benchmark_group("family of 16 duffing branches");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| {
                pool.install(|| {
                    let branches = continue_family(
                        &problem,
                        black_box(&params),
                        free,
                        member,
                        &values,
                        &info.start,
                        &settings,
                    )
                    .unwrap();
                    assert!(branches.iter().all(|b| b.is_ok()));
                    branches
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, family);
criterion_main!(benches);
