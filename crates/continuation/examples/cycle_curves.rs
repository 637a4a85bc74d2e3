//! The fold curve of cycles of the Bautin normal form in two parameters, from a fold of a
//! cycle family and from the generalised Hopf point of the Hopf curve.
//!
//! The Bautin normal form `r' = r (beta1 + beta2 r^2 - r^4)`, `theta' = 1` (written in
//! Cartesian coordinates below) has cycles of period `2 pi` at the roots `r^2` of
//! `beta1 + beta2 r^2 - r^4`; two of them merge in a fold of cycles where
//! `beta1 = -beta2^2 / 4` (`r^2 = beta2 / 2`). That curve ends at the generalised Hopf
//! point `beta1 = beta2 = 0` of the Hopf curve `beta1 = 0`. The example checks every
//! printed number against these closed forms, so running it is a test.
//!
//! Run with `cargo run -p continuation --example cycle_curves`.

use std::f64::consts::PI;

use continuation::{
    Branch, ContinuationError, Direction, Equilibria, FromPoint, Problem, ProblemInfo, Scalar,
};

/// The Bautin normal form with the quintic coefficient -1.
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

/// The largest distance of the curve's points from `beta1 = -beta2^2 / 4`, with the range
/// of `beta2` covered, after checking every cycle's period and radius.
fn check(curve: &Branch) -> (f64, f64, f64) {
    let (mut worst, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for point in &curve.points {
        let both = point
            .parameters
            .as_ref()
            .expect("a curve point has both parameters");
        let (beta1, beta2) = (both.get("beta1").unwrap(), both.get("beta2").unwrap());
        worst = worst.max((beta1 + beta2 * beta2 / 4.0).abs());
        let r = point.derived.get("max_x").unwrap();
        assert!(
            (r - (beta2 / 2.0).sqrt()).abs() < 1e-6,
            "r = {r} at beta2 = {beta2}"
        );
        assert!((point.period.unwrap() - 2.0 * PI).abs() < 1e-8);
        (lo, hi) = (lo.min(beta2), hi.max(beta2));
    }
    (worst, lo, hi)
}

fn main() -> Result<(), ContinuationError> {
    let problem = Bautin(
        ProblemInfo::builder("bautin")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta1", -0.5, "linear growth rate")
            .parameter("beta2", 1.0, "cubic coefficient")
            .build()?,
    );
    let equilibria = Equilibria::new(&problem, "beta1").bounds(-0.5, 0.5).run()?;
    let cycles = FromPoint::new(&problem, &equilibria, "H1")
        .bounds(-0.5, 0.5)
        .cycles()?;
    let lpc = cycles.special_point("LPC1")?;
    println!(
        "LPC1 of the family at beta2 = 1: beta1 = {:.12}",
        lpc.parameter
    );
    assert!((lpc.parameter + 0.25).abs() < 1e-8);

    let from_lpc = FromPoint::new(&problem, &cycles, "LPC1")
        .bounds(-2.0, 0.0)
        .bounds2(0.3, 2.0)
        .direction(Direction::Both)
        .curve("beta2")?;
    let (worst, lo, hi) = check(&from_lpc);
    println!(
        "from LPC1: {} points, beta2 from {lo:.3} to {hi:.3}, largest |beta1 + beta2^2/4| = {worst:.1e}",
        from_lpc.points.len()
    );
    assert!(worst < 1e-8 && lo < 0.31 && hi > 1.99);

    // The Hopf curve beta1 = 0 in (beta2, beta1), with its generalised Hopf point.
    let hopf = FromPoint::new(&problem, &equilibria, "H1")
        .parameter("beta2")
        .bounds(-1.0, 1.0)
        .direction(Direction::Both)
        .curve("beta1")?;
    let gh = hopf.special_point("GH1")?;
    let l2 = gh.normal_form.get("l2").expect("a GH point has l2");
    println!(
        "GH1 on the Hopf curve: beta2 = {:+.1e}, l2 = {l2:.9}",
        gh.parameter
    );
    assert!(gh.parameter.abs() < 1e-8 && (l2 + 4.0).abs() < 1e-6);
    let from_gh = FromPoint::new(&problem, &hopf, "GH1")
        .parameter("beta1")
        .bounds(-2.0, 0.5)
        .bounds2(-1.0, 2.0)
        .direction(Direction::Both)
        .curve("beta2")?;
    let (worst, lo, hi) = check(&from_gh);
    println!(
        "from GH1: {} points, beta2 from {lo:.1e} to {hi:.3}, largest |beta1 + beta2^2/4| = {worst:.1e}; stopped: {}",
        from_gh.points.len(),
        from_gh.termination.reason
    );
    assert!(worst < 1e-8 && lo < 0.01 && hi > 1.99);
    Ok(())
}
