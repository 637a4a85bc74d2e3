//! Criterion benchmark of `continuation::explore::explore` (deflated Newton seeds at every
//! sample, continuation of every new root, merging) with rayon on all cores against a
//! one-thread pool. The pools are built once, outside the timed loop.
//!
//! Run: `cargo bench --bench explore`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

use continuation::explore::{explore, ExploreOptions};
use continuation::DynProblem;

/// `halfcar-1to1` in sigma over [-60, -56] (16 samples, 40 guesses, ds_max 0.01): the
/// small-amplitude branch and the four isolas between sigma = -59.4 and -57.8.
fn halfcar_case() -> (Box<dyn DynProblem>, usize, ExploreOptions) {
    let problem = halfcar::all()
        .into_iter()
        .find(|p| p.info().name == "halfcar-1to1")
        .expect("halfcar-1to1 is built in");
    let free = problem.info().parameter_index("sigma").unwrap();
    let mut options = ExploreOptions::new(vec![(-1.0, 1.0); 4], -60.0, -56.0);
    options.samples = 16;
    options.guesses = 40;
    options.settings.ds_max = 0.01;
    (problem, free, options)
}

/// `duffing` in sigma over [-1, 3] with many seeds: the parallel seed phase dominates.
fn duffing_case() -> (Box<dyn DynProblem>, usize, ExploreOptions) {
    let problem: Box<dyn DynProblem> = Box::new(samples::Duffing::default());
    let free = problem.info().parameter_index("sigma").unwrap();
    let mut options = ExploreOptions::new(vec![(-1.0, 1.0); 2], -1.0, 3.0);
    options.samples = 200;
    options.guesses = 100;
    (problem, free, options)
}

fn benches(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cases = [
        ("explore halfcar-1to1 sigma -60..-56", halfcar_case()),
        ("explore duffing sigma -1..3 200x100 seeds", duffing_case()),
    ];
    for (name, (problem, free, options)) in cases {
        let params = problem.info().default_parameters();
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for threads in [1, cores] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            group.bench_function(format!("{threads} thread(s)"), |b| {
                b.iter(|| {
                    pool.install(|| explore(problem.as_ref(), black_box(&params), free, &options))
                        .unwrap()
                })
            });
        }
        group.finish();
    }
}

criterion_group!(group, benches);
criterion_main!(group);
