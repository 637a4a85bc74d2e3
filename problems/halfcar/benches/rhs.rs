//! Cost of one `halfcar-1to1` slow-flow evaluation and of its exact 4x4 Jacobian (four
//! forward-mode dual evaluations), the work of one Newton iteration of the continuation.

#![allow(clippy::needless_range_loop)]

use std::hint::black_box;

use continuation::DynProblem;
use criterion::{criterion_group, criterion_main, Criterion};
use halfcar::{Case, HalfCar};
use num_dual::Dual64;

fn bench(c: &mut Criterion) {
    let problem = HalfCar::new(Case::OneToOne);
    let p: Vec<f64> = problem.info().default_parameters();
    let x = [0.3, -0.42, 0.004, -0.005];
    c.bench_function("halfcar-1to1 rhs f64", |b| {
        let mut f = [0.0; 4];
        b.iter(|| {
            problem.rhs_f64(black_box(&x), black_box(&p), &mut f);
            black_box(f[0])
        })
    });
    let pd: Vec<Dual64> = p.iter().map(|&v| Dual64::from(v)).collect();
    c.bench_function("halfcar-1to1 rhs + jacobian (4 dual evaluations)", |b| {
        let mut jac = [[0.0; 4]; 4];
        let mut fx = [0.0; 4];
        let mut xd = [Dual64::from(0.0); 4];
        let mut fd = [Dual64::from(0.0); 4];
        b.iter(|| {
            let x = black_box(&x);
            for j in 0..4 {
                for i in 0..4 {
                    xd[i] = Dual64::new(x[i], if i == j { 1.0 } else { 0.0 });
                }
                problem.rhs_dual(&xd, black_box(&pd), &mut fd);
                for i in 0..4 {
                    jac[i][j] = fd[i].eps;
                    fx[i] = fd[i].re;
                }
            }
            black_box((fx, jac))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
