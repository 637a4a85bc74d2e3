//! Textbook problems whose special points are known in closed form, and the equation of
//! motion of the Duffing slow flow ([`DuffingEom`]). They serve the tests, the
//! documentation and `bifurcar problems`.

use continuation::{DynProblem, Parameter, Problem, ProblemInfo, Scalar};

mod bratu;
mod bratu2d;
mod brusselator1d;
mod duffing_eom;
mod swift_hohenberg1d;
pub use bratu::Bratu1d;
pub use bratu2d::Bratu2d;
pub use brusselator1d::Brusselator1d;
pub use duffing_eom::DuffingEom;
pub use swift_hohenberg1d::SwiftHohenberg1d;

fn info(
    name: &str,
    description: &str,
    variables: &[&str],
    parameters: Vec<Parameter>,
    derived: &[&str],
    start: Vec<f64>,
) -> ProblemInfo {
    ProblemInfo {
        name: name.to_owned(),
        description: description.to_owned(),
        variables: variables.iter().map(|v| v.to_string()).collect(),
        parameters,
        derived: derived.iter().map(|v| v.to_string()).collect(),
        start,
    }
}

/// Forced Duffing oscillator, primary-resonance slow flow in Cartesian variables:
/// `p' = -mu p - (sigma - 3 alpha r^2/8) q`, `q' = -mu q + (sigma - 3 alpha r^2/8) p - k/2`,
/// with `r^2 = p^2 + q^2`. Derived: amplitude `a = r`. Its equation of motion is
/// [`DuffingEom`].
pub struct Duffing {
    info: ProblemInfo,
}

impl Duffing {
    /// The name of the problem in the registry.
    pub const NAME: &'static str = "duffing";
}

impl Default for Duffing {
    fn default() -> Self {
        Duffing {
            info: info(
                Self::NAME,
                "Forced Duffing oscillator, primary-resonance slow flow (Nayfeh & Mook): \
                 p' = -mu p - (sigma - 3 alpha (p^2+q^2)/8) q, \
                 q' = -mu q + (sigma - 3 alpha (p^2+q^2)/8) p - k/2",
                &["p", "q"],
                vec![
                    Parameter::new("sigma", -1.0, "detuning"),
                    Parameter::new("mu", 0.1, "linear damping"),
                    Parameter::new("alpha", 1.0, "cubic stiffness"),
                    Parameter::new("k", 0.3, "forcing amplitude"),
                ],
                &["a"],
                vec![0.0, 0.0],
            ),
        }
    }
}

impl Problem for Duffing {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let (sigma, mu, alpha, k) = (p[0], p[1], p[2], p[3]);
        let detuning = sigma - alpha * (u * u + v * v) * (3.0 / 8.0);
        f[0] = -mu * u - detuning * v;
        f[1] = -mu * v + detuning * u - k * 0.5;
    }
    fn derived(&self, x: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = x[0].hypot(x[1]);
    }
}

/// Cusp normal form `x' = mu + lambda x - x^3`.
pub struct Cusp {
    info: ProblemInfo,
}

impl Default for Cusp {
    fn default() -> Self {
        Cusp {
            info: info(
                "cusp",
                "Cusp normal form x' = mu + lambda x - x^3; at lambda = 1 folds at \
                 mu = +-2/(3 sqrt 3)",
                &["x"],
                vec![
                    Parameter::new("mu", -1.0, "unfolding parameter"),
                    Parameter::new("lambda", 1.0, "unfolding parameter"),
                ],
                &[],
                vec![-1.3],
            ),
        }
    }
}

impl Problem for Cusp {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
    }
}

/// Pitchfork `x' = mu x - x^3 + delta`; `delta = 0` is the symmetric normal form with a
/// branch point at `mu = 0`, `delta != 0` breaks the symmetry.
pub struct Pitchfork {
    info: ProblemInfo,
}

impl Pitchfork {
    /// The symmetric pitchfork (`pitchfork`, delta = 0) or its imperfect unfolding
    /// (`pitchfork-imperfect`, delta = 0.01 by default).
    pub fn new(imperfect: bool) -> Self {
        let (name, delta, description) = if imperfect {
            (
                "pitchfork-imperfect",
                0.01,
                "Imperfect pitchfork x' = mu x - x^3 + delta: the branch point unfolds \
                 into a fold at mu = 3 (delta/2)^(2/3) and a connected branch",
            )
        } else {
            (
                "pitchfork",
                0.0,
                "Pitchfork normal form x' = mu x - x^3 (+ delta): branch point at mu = 0, x = 0",
            )
        };
        Pitchfork {
            info: info(
                name,
                description,
                &["x"],
                vec![
                    Parameter::new("mu", -1.0, "bifurcation parameter"),
                    Parameter::new("delta", delta, "symmetry-breaking term"),
                ],
                &[],
                vec![0.0],
            ),
        }
    }
}

impl Problem for Pitchfork {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] * x[0] - x[0] * x[0] * x[0] + p[1];
    }
}

/// Transcritical normal form `x' = mu x - x^2`: branch point at `mu = 0`, `x = 0`.
pub struct Transcritical {
    info: ProblemInfo,
}

impl Default for Transcritical {
    fn default() -> Self {
        Transcritical {
            info: info(
                "transcritical",
                "Transcritical normal form x' = mu x - x^2: branch point at mu = 0, x = 0",
                &["x"],
                vec![Parameter::new("mu", -1.0, "bifurcation parameter")],
                &[],
                vec![0.0],
            ),
        }
    }
}

impl Problem for Transcritical {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        f[0] = p[0] * x[0] - x[0] * x[0];
    }
}

/// Brusselator `x' = A - (B+1) x + x^2 y`, `y' = B x - x^2 y`: equilibrium `(A, B/A)`,
/// supercritical Hopf point at `B = 1 + A^2` with frequency `A`.
pub struct Brusselator {
    info: ProblemInfo,
}

impl Default for Brusselator {
    fn default() -> Self {
        Brusselator {
            info: info(
                "brusselator",
                "Brusselator x' = A - (B+1) x + x^2 y, y' = B x - x^2 y: supercritical Hopf \
                 at B = 1 + A^2 with omega = A",
                &["x", "y"],
                vec![
                    Parameter::new("A", 1.0, "feed concentration"),
                    Parameter::new("B", 1.0, "control concentration"),
                ],
                &[],
                vec![1.0, 1.0],
            ),
        }
    }
}

impl Problem for Brusselator {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let (a, b) = (p[0], p[1]);
        let u2v = u * u * v;
        f[0] = a - (b + 1.0) * u + u2v;
        f[1] = b * u - u2v;
    }
    fn validate(&self, p: &[f64]) -> Result<(), String> {
        if p[0] == 0.0 {
            return Err("parameter A = 0: the Brusselator has no equilibrium".into());
        }
        Ok(())
    }
}

/// Bogdanov-Takens normal form `x' = y`, `y' = beta1 + beta2 x + x^2 + s x y`
/// (Kuznetsov, Elements, section 8.4): fold curve `beta1 = beta2^2/4`, Hopf curve
/// `beta1 = 0, beta2 < 0`, both ending at the BT point `beta = 0` with normal-form
/// coefficients `a = 1`, `b = s`.
pub struct BogdanovTakens {
    info: ProblemInfo,
}

impl Default for BogdanovTakens {
    fn default() -> Self {
        BogdanovTakens {
            info: info(
                "bogdanov-takens",
                "Bogdanov-Takens normal form x' = y, y' = beta1 + beta2 x + x^2 + s x y: \
                 folds on beta1 = beta2^2/4, Hopf on beta1 = 0 (beta2 < 0, omega^2 = -beta2), \
                 BT point at beta1 = beta2 = 0 with a = 1, b = s",
                &["x", "y"],
                vec![
                    Parameter::new("beta1", 0.25, "unfolding parameter"),
                    Parameter::new("beta2", 1.0, "unfolding parameter"),
                    Parameter::new("s", -1.0, "sign of the x y term (-1 or 1)"),
                ],
                &[],
                vec![-0.5, 0.0],
            ),
        }
    }
}

impl Problem for BogdanovTakens {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        f[0] = v;
        f[1] = p[0] + p[1] * u + u * u + p[2] * u * v;
    }
}

/// Bautin (generalised Hopf) normal form in real coordinates `z = x + i y`:
/// `z' = (beta1 + i) z + beta2 z |z|^2 + s z |z|^4`. Hopf curve `beta1 = 0` with
/// first Lyapunov coefficient `l1 = 2 beta2` (this engine's normalisation `<q, q> = 1`);
/// generalised Hopf point at `beta1 = beta2 = 0`.
pub struct Bautin {
    info: ProblemInfo,
}

impl Default for Bautin {
    fn default() -> Self {
        Bautin {
            info: info(
                "bautin",
                "Bautin normal form z' = (beta1 + i) z + beta2 z|z|^2 + s z|z|^4, z = x + i y: \
                 Hopf at beta1 = 0 with l1 = 2 beta2, generalised Hopf at beta1 = beta2 = 0",
                &["x", "y"],
                vec![
                    Parameter::new("beta1", -1.0, "linear growth rate"),
                    Parameter::new("beta2", -1.0, "cubic coefficient"),
                    Parameter::new("s", -1.0, "quintic coefficient"),
                ],
                &[],
                vec![0.0, 0.0],
            ),
        }
    }
}

impl Problem for Bautin {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let r2 = u * u + v * v;
        let radial = p[0] + p[1] * r2 + p[2] * r2 * r2;
        f[0] = radial * u - v;
        f[1] = u + radial * v;
    }
}

/// Fold-Hopf (zero-Hopf) unfolding `x' = beta1 + x^2 - (y^2 + z^2)`,
/// `(y + i z)' = (beta2 + x + i) (y + i z)`: fold curve `beta1 = 0`, Hopf curve
/// `beta1 = -beta2^2` (`x = -beta2`, `omega = 1`), both through the ZH point at
/// `beta1 = beta2 = 0`.
pub struct FoldHopf {
    info: ProblemInfo,
}

impl Default for FoldHopf {
    fn default() -> Self {
        FoldHopf {
            info: info(
                "fold-hopf",
                "Fold-Hopf unfolding x' = beta1 + x^2 - (y^2 + z^2), y' = (beta2 + x) y - z, \
                 z' = y + (beta2 + x) z: folds on beta1 = 0, Hopf on beta1 = -beta2^2, \
                 zero-Hopf point at beta1 = beta2 = 0",
                &["x", "y", "z"],
                vec![
                    Parameter::new("beta1", -0.25, "unfolding parameter"),
                    Parameter::new("beta2", 0.5, "unfolding parameter"),
                ],
                &[],
                vec![-0.5, 0.0, 0.0],
            ),
        }
    }
}

impl Problem for FoldHopf {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (a, y, z) = (x[0], x[1], x[2]);
        let mu = p[1] + a;
        f[0] = p[0] + a * a - (y * y + z * z);
        f[1] = mu * y - z;
        f[2] = y + mu * z;
    }
}

/// All sample problems, for the command line's problem registry.
pub fn all() -> Vec<Box<dyn DynProblem>> {
    vec![
        Box::new(Duffing::default()),
        Box::new(DuffingEom::default()),
        Box::new(Cusp::default()),
        Box::new(Pitchfork::new(false)),
        Box::new(Pitchfork::new(true)),
        Box::new(Transcritical::default()),
        Box::new(Brusselator::default()),
        Box::new(BogdanovTakens::default()),
        Box::new(Bautin::default()),
        Box::new(FoldHopf::default()),
        Box::new(Bratu1d::default()),
        Box::new(Bratu2d::default()),
        Box::new(Brusselator1d::default()),
        Box::new(SwiftHohenberg1d::default()),
    ]
}
