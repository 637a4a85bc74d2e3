//! A fold curve in two parameters with its cusp point.
//!
//! The cusp normal form `x' = mu + lambda x - x^3` folds where `lambda = 3 x^2`,
//! `mu = -2 x^3`: the fold curve `|mu| = 2 (lambda / 3)^(3/2)`, whose two halves meet at the cusp
//! `mu = lambda = 0` with coefficient `c = -1` (the normal form's own cubic term). The
//! example continues the equilibria in `mu` at `lambda = 1`, then the fold curve from the
//! first fold in `(mu, lambda)`, and checks every printed number against these closed
//! forms, so running it is a test.
//!
//! Run with `cargo run -p continuation --example cusp`.

use continuation::{
    ContinuationError, Direction, Equilibria, FromPoint, Problem, ProblemInfo, Scalar, SpecialKind,
};

/// `x' = mu + lambda x - x^3`.
struct Cusp(ProblemInfo);

impl Problem for Cusp {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    }
}

fn main() -> Result<(), ContinuationError> {
    let problem = Cusp(
        ProblemInfo::builder("cusp")
            .variable("x", -1.3)
            .parameter("mu", -1.0, "")
            .parameter("lambda", 1.0, "")
            .build()?,
    );

    let branch = Equilibria::new(&problem, "mu").bounds(-1.0, 1.0).run()?;
    let lp = branch.special_point("LP1")?;
    println!("LP1 at mu = {:+.12}, x = {:+.12}", lp.parameter, lp.x[0]);
    assert!((lp.parameter - 2.0 / (3.0 * 3f64.sqrt())).abs() < 1e-10);

    let curve = FromPoint::new(&problem, &branch, "LP1")
        .bounds(-1.0, 1.0)
        .bounds2(-1.0, 2.0)
        .direction(Direction::Both)
        .curve("lambda")?;
    println!(
        "fold curve: {} points, stopped: {}",
        curve.points.len(),
        curve.termination.reason
    );

    let (mu, lambda) = (curve.values("mu")?, curve.values("lambda")?);
    // On the curve |mu| = 2 (lambda / 3)^(3/2).
    let worst = mu
        .iter()
        .zip(&lambda)
        .map(|(m, l)| (m.abs() - 2.0 * (l / 3.0).powf(1.5)).abs())
        .fold(0.0, f64::max);
    println!("largest | |mu| - 2 (lambda/3)^(3/2) | on the curve: {worst:.1e}");
    assert!(worst < 1e-9);
    assert!(
        mu.iter().any(|&m| m > 0.5) && mu.iter().any(|&m| m < -0.5),
        "the curve passes the cusp onto the other fold"
    );

    let cusps: Vec<_> = curve.special_points_of(SpecialKind::CP).collect();
    assert_eq!(cusps.len(), 1, "one cusp");
    let cp = cusps[0];
    let c = cp
        .normal_form
        .get("c")
        .expect("a cusp has its coefficient c");
    let at = |name| curve.special_value(cp, name);
    println!(
        "{}: mu = {:+.3e}, lambda = {:+.3e}, x = {:+.3e}, c = {c:.12} (residual {:.1e})",
        cp.label,
        at("mu")?,
        at("lambda")?,
        at("x")?,
        cp.residual
    );
    assert!(at("mu")?.abs() < 1e-10 && at("lambda")?.abs() < 1e-8 && at("x")?.abs() < 1e-6);
    assert!((c + 1.0).abs() < 1e-8);
    println!("closed form: |mu| = 2 (lambda/3)^(3/2), cusp at (0, 0) with c = -1: all checked");
    Ok(())
}
