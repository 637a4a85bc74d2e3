//! Curves of cycle bifurcations in two parameters: whole runs of 20 steps from a stored
//! fold (LPC) of the Bautin normal form (2-D) and from a period doubling (PD) of the
//! twisted bundle (4-D), NTST 20, NCOL 4 (time per point = median / 21). The cycle
//! families the starts come from are computed once, outside the timing.
//!
//! Run: `cargo bench -p continuation --bench cycle_curves`

use criterion::{criterion_group, criterion_main, Criterion};

use continuation::{Direction, Equilibria, FromPoint, Problem, ProblemInfo, Scalar};

/// Bautin `r' = r (beta1 + beta2 r^2 - r^4)`, `theta' = 1`.
struct Bautin(ProblemInfo);
impl Problem for Bautin {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        let radial = p[0] + p[1] * r2 - r2 * r2;
        f[0] = radial * x[0] - x[1];
        f[1] = x[0] + radial * x[1];
    }
}

/// The twisted bundle: a Hopf cycle in `(u, v)` whose normal bundle `z` flips at
/// `a = mu + sqrt(mu)`.
struct Twisted(ProblemInfo);
impl Problem for Twisted {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v, z1, z2) = (x[0], x[1], x[2], x[3]);
        let (mu, a) = (p[0], p[1]);
        let (r2, z2sq) = (u * u + v * v, z1 * z1 + z2 * z2);
        f[0] = mu * u - v - u * r2;
        f[1] = u + mu * v - v * r2;
        f[2] = (mu - a) * z1 + (u * z1 + v * z2) - z2 * 0.5 - z2sq * z1;
        f[3] = (mu - a) * z2 + (v * z1 - u * z2) + z1 * 0.5 - z2sq * z2;
    }
}

fn curves(c: &mut Criterion) {
    let mut group = c.benchmark_group("cycle bifurcation curve, 20 steps");
    group.sample_size(20);
    let bautin = Bautin(
        ProblemInfo::builder("bautin")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta1", -0.5, "")
            .parameter("beta2", 1.0, "")
            .build()
            .unwrap(),
    );
    let equilibria = Equilibria::new(&bautin, "beta1")
        .bounds(-0.5, 0.5)
        .run()
        .unwrap();
    let cycles = FromPoint::new(&bautin, &equilibria, "H1")
        .bounds(-0.5, 0.5)
        .cycles()
        .unwrap();
    group.bench_function("bautin LPC 2-D", |b| {
        b.iter(|| {
            let curve = FromPoint::new(&bautin, &cycles, "LPC1")
                .direction(Direction::Backward)
                .max_steps(20)
                .curve("beta2")
                .unwrap();
            assert_eq!(curve.points.len(), 21);
        })
    });
    let twisted = Twisted(
        ProblemInfo::builder("twisted")
            .variable("p", 0.0)
            .variable("q", 0.0)
            .variable("z1", 0.0)
            .variable("z2", 0.0)
            .parameter("mu", -0.05, "")
            .parameter("a", 0.2, "")
            .build()
            .unwrap(),
    );
    let equilibria = Equilibria::new(&twisted, "mu")
        .bounds(-0.05, 0.1)
        .run()
        .unwrap();
    let cycles = FromPoint::new(&twisted, &equilibria, "H1")
        .bounds(-0.05, 0.1)
        .cycles()
        .unwrap();
    group.bench_function("twisted PD 4-D", |b| {
        b.iter(|| {
            let curve = FromPoint::new(&twisted, &cycles, "PD1")
                .max_steps(20)
                .curve("a")
                .unwrap();
            assert_eq!(curve.points.len(), 21);
        })
    });
    group.finish();
}

criterion_group!(benches, curves);
criterion_main!(benches);
