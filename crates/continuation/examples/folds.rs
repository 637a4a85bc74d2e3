//! A problem written in Rust, continued in one parameter, with its folds printed.
//!
//! A softening Duffing oscillator under a static load `lambda`:
//! `x' = v`, `v' = lambda - c v - x + x^3`. Its equilibria `v = 0`, `lambda = x - x^3`
//! fold where `1 - 3 x^2 = 0`: at `x = +-1/sqrt 3`, `lambda = +-2/(3 sqrt 3)`, with the
//! fold coefficient `|a| = sqrt 3 / c` (Kuznetsov's normalisation: `q = (1, 0)`,
//! `p = (1, 1/c)`, `a = 1/2 <p, B(q, q)> = 3 x / c`). Between the folds the equilibria are
//! stable (`3 x^2 < 1`), outside them saddles. The example checks every printed number
//! against these closed forms, so running it is a test.
//!
//! Run with `cargo run -p continuation --example folds`.

use continuation::{
    ContinuationError, Direction, Equilibria, Problem, ProblemInfo, Scalar, SpecialKind,
};

/// `x' = v`, `v' = lambda - c v - x + x^3`.
struct LoadedDuffing(ProblemInfo);

impl Problem for LoadedDuffing {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (position, velocity) = (x[0], x[1]);
        let (load, damping) = (p[0], p[1]);
        f[0] = velocity;
        f[1] = load - damping * velocity - position + position * position * position;
    }

    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        // Potential energy of the spring and the load.
        out[0] = 0.5 * x[0] * x[0] - 0.25 * x[0].powi(4) - p[0] * x[0];
    }
}

fn main() -> Result<(), ContinuationError> {
    let damping = 0.5;
    let problem = LoadedDuffing(
        ProblemInfo::builder("loaded-duffing")
            .description("softening Duffing oscillator under a static load")
            .variable("x", 0.0)
            .variable("v", 0.0)
            .parameter("lambda", 0.0, "static load")
            .parameter("c", damping, "linear damping")
            .derived("energy")
            .build()?,
    );

    let branch = Equilibria::new(&problem, "lambda")
        .bounds(-1.0, 1.0)
        .direction(Direction::Both)
        .run()?;
    println!(
        "{} points, stopped: {}",
        branch.points.len(),
        branch.termination.reason
    );

    let x_fold = 1.0 / 3f64.sqrt();
    let lambda_fold = 2.0 / (3.0 * 3f64.sqrt());
    let a_fold = 3f64.sqrt() / damping;
    let folds: Vec<_> = branch.special_points_of(SpecialKind::LP).collect();
    for fold in &folds {
        let x = branch.special_value(fold, "x")?;
        let a = fold
            .normal_form
            .get("a")
            .expect("a fold has its coefficient a");
        println!(
            "{}: lambda = {:+.12}, x = {:+.12}, a = {:+.10}, energy = {:+.10} (residual {:.1e})",
            fold.label,
            fold.parameter,
            x,
            a,
            branch.special_value(fold, "energy")?,
            fold.residual
        );
        assert!((x.abs() - x_fold).abs() < 1e-9, "x = {x}");
        assert!((fold.parameter.abs() - lambda_fold).abs() < 1e-10);
        assert_eq!(x.signum(), fold.parameter.signum());
        assert!((a.abs() - a_fold).abs() < 1e-8, "a = {a}");
    }
    assert_eq!(folds.len(), 2, "two folds");
    assert!(
        branch.special_points_of(SpecialKind::H).next().is_none(),
        "no Hopf point: the trace of f_x is -c"
    );

    // Stability: stable exactly between the folds.
    let x = branch.values("x")?;
    for (point, x) in branch.points.iter().zip(&x) {
        let stiffness = 1.0 - 3.0 * x * x;
        if stiffness.abs() > 1e-6 {
            assert_eq!(point.stable, stiffness > 0.0, "x = {x}");
        }
    }
    println!(
        "closed form: lambda = +-{lambda_fold:.12} at x = +-{x_fold:.12}, |a| = {a_fold:.10}: all checked"
    );
    Ok(())
}
