//! Criterion benchmarks of fold- and Hopf-curve runs. Throughput is in accepted curve
//! points, so "elem/s" inverts to the time per point (correction, tangent, border update,
//! eigenvalues and every test function included).
//!
//! Run: `cargo bench -p continuation --bench codim2`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

use continuation::{
    continue_fold_curve, continue_hopf_curve, Branch, Direction, Parameter, Problem, ProblemInfo,
    Scalar, Settings,
};

fn info(name: &str, variables: &[&str], parameters: &[(&str, f64)]) -> ProblemInfo {
    ProblemInfo {
        name: name.into(),
        description: String::new(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters: parameters
            .iter()
            .map(|(n, v)| Parameter::new(n, *v, ""))
            .collect(),
        derived: vec![],
        start: vec![0.0; variables.len()],
    }
}

/// The Duffing slow flow of the `duffing` sample (parameters sigma, mu, alpha, k).
struct Duffing(ProblemInfo);
impl Problem for Duffing {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let detuning = p[0] - p[2] * (u * u + v * v) * (3.0 / 8.0);
        f[0] = -p[1] * u - detuning * v;
        f[1] = -p[1] * v + detuning * u - p[3] * 0.5;
    }
}

/// The Brusselator of the `brusselator` sample (parameters A, B).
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

fn bench<F: Fn() -> Branch>(c: &mut Criterion, name: &str, run: F) {
    let points = run().points.len();
    let mut group = c.benchmark_group("codim2");
    group.throughput(Throughput::Elements(points as u64));
    group.bench_function(format!("{name} ({points} points)"), |b| b.iter(&run));
    group.finish();
}

fn benches(c: &mut Criterion) {
    let settings = Settings {
        direction: Direction::Both,
        ..Settings::default()
    };
    // LP1 of the sigma branch at mu = 0.1, alpha = 1, k = 0.3 (from `bifurcar continue
    // duffing --param sigma --min -1 --max 3`), continued in (sigma, k) for k in
    // [0.05, 0.5] through the cusp.
    let duffing = Duffing(info(
        "duffing",
        &["p", "q"],
        &[("sigma", -1.0), ("mu", 0.1), ("alpha", 1.0), ("k", 0.3)],
    ));
    let params = [0.8467234792, 0.1, 1.0, 0.3];
    let x = [0.089206, -1.494676];
    bench(c, "duffing fold curve (sigma, k)", || {
        continue_fold_curve(
            &duffing,
            black_box(&params),
            0,
            3,
            &x,
            &settings,
            (0.05, 0.5),
        )
        .unwrap()
    });
    // The Hopf point B = 1 + A^2 = 5 at A = 2, continued in (B, A) for A in [0.5, 3].
    let brusselator = Brusselator(info("brusselator", &["x", "y"], &[("A", 2.0), ("B", 5.0)]));
    bench(c, "brusselator Hopf curve (B, A)", || {
        continue_hopf_curve(
            &brusselator,
            black_box(&[2.0, 5.0]),
            1,
            0,
            &[2.0, 2.5],
            2.0,
            &settings,
            (0.5, 3.0),
        )
        .unwrap()
    });
}

criterion_group!(group, benches);
criterion_main!(group);
