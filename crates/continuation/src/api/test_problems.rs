//! Small problems with closed-form branches for the API's unit tests.

use crate::problem::{Problem, ProblemInfo, Scalar};

/// `x' = mu + lambda x - x^3`; folds at `27 mu^2 = 4 lambda^3`.
pub(crate) struct Cusp(pub(crate) ProblemInfo);

impl Problem for Cusp {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    }
}

/// The cusp at `mu = -1`, `lambda = 1`, from `x = -1.3`.
pub(crate) fn cusp() -> Cusp {
    Cusp(
        ProblemInfo::builder("cusp")
            .variable("x", -1.3)
            .parameter("mu", -1.0, "")
            .parameter("lambda", 1.0, "")
            .build()
            .unwrap(),
    )
}

/// `x' = mu x - x^2`: branches `x = 0` and `x = mu`, crossing at the BP `mu = 0`.
pub(crate) struct Transcritical(pub(crate) ProblemInfo);

impl Problem for Transcritical {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] * x[0] - x[0] * x[0];
    }
}

/// The transcritical normal form at `mu = -1` from `x = 0`, with an unused parameter `k`.
pub(crate) fn transcritical() -> Transcritical {
    Transcritical(
        ProblemInfo::builder("transcritical")
            .variable("x", 0.0)
            .parameter("mu", -1.0, "")
            .parameter("k", 0.0, "")
            .build()
            .unwrap(),
    )
}

/// Hopf normal form `x' = beta x - omega y + a x r^2`, `y' = omega x + beta y + a y r^2`:
/// Hopf points at `beta = 0` for every `omega > 0`.
pub(crate) struct HopfNormalForm(pub(crate) ProblemInfo);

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

/// The Hopf normal form at `beta = -0.5`, `omega = 2`, `a = -1` from the origin.
pub(crate) fn hopf() -> HopfNormalForm {
    HopfNormalForm(
        ProblemInfo::builder("hopf")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta", -0.5, "")
            .parameter("omega", 2.0, "")
            .parameter("a", -1.0, "")
            .build()
            .unwrap(),
    )
}

/// The twisted bundle: the Hopf normal form in `(p, q)` (cycles of period `2 pi` for
/// `mu > 0`) driving `z`, whose cycles double their period at
/// `sqrt(mu) = (sqrt(1.8) - 1) / 2` for `a = 0.2`, on the curve `a = mu + sqrt(mu)` in
/// general; the doubled cycles have period `4 pi`.
pub(crate) struct Twisted(pub(crate) ProblemInfo);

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

/// The twisted bundle at `mu = -0.05`, `a = 0.2` from the origin.
pub(crate) fn twisted() -> Twisted {
    Twisted(
        ProblemInfo::builder("twisted")
            .variable("p", 0.0)
            .variable("q", 0.0)
            .variable("z1", 0.0)
            .variable("z2", 0.0)
            .parameter("mu", -0.05, "")
            .parameter("a", 0.2, "")
            .build()
            .unwrap(),
    )
}

/// Bautin normal form in polar form `r' = r (beta1 + beta2 r^2 - r^4)`, `theta' = 1`:
/// cycles of period `2 pi` at the roots `r^2` of `beta1 + beta2 r^2 - r^4`, which fold on
/// `beta1 = -beta2^2 / 4` (`r^2 = beta2 / 2`).
pub(crate) struct Bautin(pub(crate) ProblemInfo);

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

/// The Bautin normal form at `beta1 = -0.5`, `beta2 = 1` from the origin.
pub(crate) fn bautin() -> Bautin {
    Bautin(
        ProblemInfo::builder("bautin")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta1", -0.5, "")
            .parameter("beta2", 1.0, "")
            .build()
            .unwrap(),
    )
}
