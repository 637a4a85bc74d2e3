//! A Hopf point and the family of periodic orbits born there.
//!
//! The Hopf normal form `x' = beta x - omega y + a x r^2`, `y' = omega x + beta y + a y r^2`
//! (`r^2 = x^2 + y^2`, written in Rust below) has the equilibrium `0` with eigenvalues
//! `beta +- i omega`: a Hopf point at `beta = 0` with frequency `omega` and first Lyapunov
//! coefficient `l1 = 2 a / omega`. For `a < 0` the cycles `r = sqrt(-beta / a)` exist for
//! `beta > 0`, with period `2 pi / omega` and the non-trivial Floquet multiplier
//! `exp(-2 beta T)` (the radial flow `r' = beta r + a r^3` linearised at the cycle). The
//! example checks every printed number against these closed forms, so running it is a
//! test.
//!
//! Run with `cargo run -p continuation --example hopf_cycles`.

use std::f64::consts::PI;

use continuation::{ContinuationError, Equilibria, FromPoint, Problem, ProblemInfo, Scalar};

/// The Hopf normal form in Cartesian coordinates.
struct HopfNormalForm(ProblemInfo);

impl Problem for HopfNormalForm {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }

    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (beta, omega, a) = (p[0], p[1], p[2]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        f[0] = beta * x[0] - omega * x[1] + a * x[0] * r2;
        f[1] = omega * x[0] + beta * x[1] + a * x[1] * r2;
    }
}

fn main() -> Result<(), ContinuationError> {
    let (omega, a) = (2.0, -1.0);
    let problem = HopfNormalForm(
        ProblemInfo::builder("hopf-normal-form")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta", -0.5, "distance from the Hopf point")
            .parameter("omega", omega, "frequency")
            .parameter("a", a, "cubic coefficient")
            .build()?,
    );

    let equilibria = Equilibria::new(&problem, "beta").bounds(-0.5, 0.5).run()?;
    let hopf = equilibria.special_point("H1")?;
    let frequency = hopf.frequency.expect("a Hopf point has its frequency");
    let l1 = hopf.normal_form.get("l1").expect("a Hopf point has l1");
    println!(
        "H1: beta = {:+.3e}, omega = {frequency:.12}, l1 = {l1:.12}",
        hopf.parameter
    );
    assert!(hopf.parameter.abs() < 1e-10);
    assert!((frequency - omega).abs() < 1e-10);
    assert!((l1 - 2.0 * a / omega).abs() < 1e-9);

    let cycles = FromPoint::new(&problem, &equilibria, "H1")
        .bounds(-0.5, 0.5)
        .profile_every(3)
        .cycles()?;
    println!(
        "{} cycles, stopped: {}",
        cycles.points.len(),
        cycles.termination.reason
    );
    let period = 2.0 * PI / omega;
    let (mut worst_radius, mut worst_multiplier) = (0.0f64, 0.0f64);
    println!("    beta      period          radius (closed form)   multiplier (closed form)");
    for point in &cycles.points {
        let beta = point.parameter;
        let t = point.period.expect("a cycle has its period");
        assert!((t - period).abs() < 1e-9, "T = {t} at beta = {beta}");
        // The multiplier farthest from the trivial one.
        let mu = point
            .multipliers
            .iter()
            .map(|m| m[0])
            .fold(f64::INFINITY, f64::min);
        let mu_exact = (-2.0 * beta * period).exp();
        worst_multiplier = worst_multiplier.max((mu - mu_exact).abs());
        if let Some(profile) = &point.profile {
            let r_exact = (-beta / a).sqrt();
            let r_error = profile
                .x
                .iter()
                .map(|u| (u[0].hypot(u[1]) - r_exact).abs())
                .fold(0.0, f64::max);
            worst_radius = worst_radius.max(r_error);
            let r = profile.x[0][0].hypot(profile.x[0][1]);
            println!("  {beta:.6}  {t:.12}  {r:.10} ({r_exact:.10})  {mu:.10} ({mu_exact:.10})");
        }
    }
    assert!(worst_radius < 1e-8, "radius error {worst_radius:.1e}");
    assert!(
        worst_multiplier < 1e-8,
        "multiplier error {worst_multiplier:.1e}"
    );
    let last = cycles.points.last().expect("the family has cycles");
    assert!(
        (last.parameter - 0.5).abs() < 1e-9,
        "the family reaches beta = 0.5"
    );
    println!(
        "closed form: T = {period:.12}, r = sqrt(beta), multiplier exp(-2 beta T): \
         largest errors {worst_radius:.1e} (radius), {worst_multiplier:.1e} (multiplier)"
    );
    Ok(())
}
