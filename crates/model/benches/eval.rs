//! Right-hand side plus Jacobian (one dual-number evaluation per column) of the Duffing
//! slow flow: the model file `problems/models/duffing.toml` against the native
//! `samples::Duffing`; and a whole continuation run of each, per accepted point.
//!
//! Run: `cargo bench -p model --bench eval`.

use std::hint::black_box;
use std::path::Path;

use continuation::{continue_branch, DynProblem, Settings};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use num_dual::Dual64;

/// f(x, p) and the n x n Jacobian f_x, column by column with dual numbers.
fn rhs_and_jacobian(
    problem: &dyn DynProblem,
    x: &[f64],
    p: &[f64],
    f: &mut [f64],
    jac: &mut [f64],
) {
    let n = x.len();
    problem.rhs_f64(x, p, f);
    let mut pd = [Dual64::from(0.0); 8];
    for (d, v) in pd.iter_mut().zip(p) {
        *d = Dual64::from(*v);
    }
    let pd = &pd[..p.len()];
    let mut xd = [Dual64::from(0.0); 8];
    let mut fd = [Dual64::from(0.0); 8];
    for col in 0..n {
        for (i, v) in x.iter().enumerate() {
            xd[i] = Dual64::new(*v, if i == col { 1.0 } else { 0.0 });
        }
        problem.rhs_dual(&xd[..n], pd, &mut fd[..n]);
        for row in 0..n {
            jac[row * n + col] = fd[row].eps;
        }
    }
}

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/models/duffing.toml");
    let model = model::ModelProblem::load(&path).expect("duffing.toml loads");
    let native = samples::Duffing::default();
    let x = [0.31, -0.12];
    let p = [-0.8, 0.1, 1.0, 0.3];
    let mut group = c.benchmark_group("duffing_rhs_jacobian");
    for (name, problem) in [
        ("native", &native as &dyn DynProblem),
        ("model", &model as &dyn DynProblem),
    ] {
        group.bench_function(name, |b| {
            let mut f = [0.0; 2];
            let mut jac = [0.0; 4];
            b.iter(|| {
                rhs_and_jacobian(
                    black_box(problem),
                    black_box(&x),
                    black_box(&p),
                    &mut f,
                    &mut jac,
                );
                black_box((&f, &jac));
            })
        });
    }
    group.finish();
}

/// A whole continuation run (Duffing, sigma from -1 to 3, engine defaults), reported per
/// accepted point: criterion's throughput in elements is points.
fn bench_continuation(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/models/duffing.toml");
    let model = model::ModelProblem::load(&path).expect("duffing.toml loads");
    let native = samples::Duffing::default();
    let settings = Settings {
        param_min: -1.0,
        param_max: 3.0,
        ..Settings::default()
    };
    let mut group = c.benchmark_group("duffing_continuation_per_point");
    for (name, problem) in [
        ("native", &native as &dyn DynProblem),
        ("model", &model as &dyn DynProblem),
    ] {
        let info = problem.info();
        let params = info.default_parameters();
        let free = info.parameter_index("sigma").expect("sigma");
        let run = || continue_branch(problem, black_box(&params), free, &info.start, &settings);
        let points = run().expect("the run starts").points.len();
        group.throughput(Throughput::Elements(points as u64));
        group.bench_function(name, |b| b.iter(|| run().expect("the run starts")));
    }
    group.finish();
}

criterion_group!(benches, bench, bench_continuation);
criterion_main!(benches);
