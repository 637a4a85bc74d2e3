//! Errors that prevent a run from starting. A run that starts always returns a branch,
//! with the reason it stopped in its termination record.
//!
//! [`ContinuationError`] is `#[non_exhaustive]`: match the variants you handle and keep a
//! `_` arm. The variants carry the offending name or value as fields, so a caller can
//! react to them without reading the message.

use crate::branch::SpecialKind;

/// Why a continuation could not start.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum ContinuationError {
    /// A vector has the wrong length.
    #[error("{what} has {found} entries, expected {expected}")]
    Dimension {
        /// Which vector.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// Newton's method did not reach an equilibrium from the start guess.
    #[error(
        "Newton's method did not converge to an equilibrium from the start guess \
         ({iterations} iterations, residual |f| = {residual:.3e}); give a better guess \
         with --start VAR=VALUE or another parameter value"
    )]
    StartNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Final residual max-norm.
        residual: f64,
    },
    /// Newton's method from the start guess met an iterate that is no equilibrium where
    /// `f_x` is singular: no Newton step exists there.
    #[error(
        "the Jacobian f_x is singular at Newton iteration {iteration} from the start guess, \
         where the residual |f| = {residual:.3e} is not small: the guess lies at a fold of \
         the equilibria or where f_x degenerates; give another guess with --start VAR=VALUE \
         or another parameter value"
    )]
    StartSingularJacobian {
        /// The iteration at which `f_x` was singular (0: at the guess itself).
        iteration: usize,
        /// The residual max-norm there.
        residual: f64,
    },
    /// An output value (`--at`) of a parameter that the run does not continue.
    #[error(
        "output values (--at) are for continuation parameters; '{parameter}' is fixed in \
         this run, which continues {}",
        list(continued)
    )]
    OutputNotContinued {
        /// The parameter named.
        parameter: String,
        /// The run's continuation parameters.
        continued: Vec<String>,
    },
    /// Sparse linear algebra was asked for a problem that declares no Jacobian pattern.
    #[error(
        "sparse linear algebra needs a Jacobian pattern, and problem '{problem}' declares none"
    )]
    NoSparsityPattern {
        /// The problem's name.
        problem: String,
    },
    /// A setting of the sparse path on a run that takes the dense path.
    #[error(
        "the arclength '{arclength}' applies to the sparse path only, and this run takes the \
         dense path (runs from a point and problems without a Jacobian pattern are dense; \
         --linear-algebra sparse chooses the sparse path)"
    )]
    SparseOnly {
        /// The setting's value.
        arclength: String,
    },
    /// The sparse LU's symbolic analysis of the bordered Jacobian failed (memory).
    #[error("the symbolic analysis of the sparse {dim} x {dim} bordered Jacobian failed (out of memory)")]
    SparseAnalysis {
        /// Dimension of the bordered Jacobian, `n + 1`.
        dim: usize,
    },
    /// The Jacobian at the start is singular in every direction (no tangent).
    #[error("the Jacobian at the start point has rank below n: no unique tangent direction")]
    SingularStart,
    /// A parameter name the problem does not have.
    #[error(
        "problem '{problem}' has no parameter '{name}'; its parameters are: {}",
        list(known)
    )]
    UnknownParameter {
        /// The problem.
        problem: String,
        /// The name asked for.
        name: String,
        /// The problem's parameter names.
        known: Vec<String>,
    },
    /// A parameter index beyond the problem's parameters.
    #[error("{what} index {index} is out of range (problem '{problem}' has {count} parameters)")]
    ParameterIndex {
        /// Which parameter, e.g. `continuation parameter`.
        what: String,
        /// The problem.
        problem: String,
        /// The index given.
        index: usize,
        /// Number of parameters.
        count: usize,
    },
    /// The problem's own check ([`crate::Problem::validate`]) refused the parameters.
    #[error("{message}")]
    ParametersRejected {
        /// The problem.
        problem: String,
        /// The problem's message, naming the offending parameter.
        message: String,
    },
    /// A state variable name the problem does not have.
    #[error(
        "problem '{problem}' has no state variable '{name}'; its variables are: {}",
        list(known)
    )]
    UnknownVariable {
        /// The problem.
        problem: String,
        /// The name asked for.
        name: String,
        /// The problem's variable names.
        known: Vec<String>,
    },
    /// A name that is neither a variable, a derived quantity, the period nor a parameter
    /// of a branch.
    #[error(
        "the branch has no quantity '{name}'; its quantities are: {}",
        list(known)
    )]
    UnknownQuantity {
        /// The name asked for.
        name: String,
        /// The names the branch knows.
        known: Vec<String>,
    },
    /// A special-point label the branch does not have.
    #[error("no special point '{label}'; the branch has: {}", list(known))]
    UnknownLabel {
        /// The label asked for.
        label: String,
        /// The branch's labels, in branch order.
        known: Vec<String>,
    },
    /// The special point is of a kind the run cannot start from.
    #[error("{label} is a {kind}: this run starts at {}", kinds(expected))]
    WrongPointKind {
        /// The point's label.
        label: String,
        /// Its kind.
        kind: SpecialKind,
        /// The kinds the run starts from.
        expected: Vec<SpecialKind>,
    },
    /// A Hopf point without its frequency.
    #[error("{label} has no frequency: the branch does not record the Hopf frequency omega")]
    MissingFrequency {
        /// The point's label.
        label: String,
    },
    /// A cycle point without its period.
    #[error("{label} has no period: it does not come from a cycle branch")]
    MissingPeriod {
        /// The point's label.
        label: String,
    },
    /// A cycle point without its orbit profile.
    #[error("{label} has no orbit profile: it does not come from a cycle branch")]
    MissingProfile {
        /// The point's label.
        label: String,
    },
    /// A run from a special point asked for another parameter than the one the point
    /// was located in.
    #[error(
        "{label} was located in the branch's own parameter, {required}; a run from it \
         continues in that parameter, not in {given}"
    )]
    WrongParameter {
        /// The point's label.
        label: String,
        /// The branch's continuation parameter.
        required: String,
        /// The parameter asked for.
        given: String,
    },
    /// The branch comes from another problem than the one given.
    #[error("the branch comes from problem '{branch}', not from '{problem}'")]
    ProblemMismatch {
        /// The branch's problem name.
        branch: String,
        /// The given problem's name.
        problem: String,
    },
    /// The branch has other state variables than the problem.
    #[error(
        "the branch has variables [{}], the problem has [{}]",
        branch.join(", "),
        problem.join(", ")
    )]
    VariablesMismatch {
        /// The branch's variables.
        branch: Vec<String>,
        /// The problem's variables.
        problem: Vec<String>,
    },
    /// The branch has too few points to give a tangent at a special point.
    #[error("{label}: the branch has {points} point(s), too few for its tangent")]
    TooFewPoints {
        /// The point's label.
        label: String,
        /// Points of the branch.
        points: usize,
    },
    /// A second parameter (family, codim-2 curve) that is the continuation parameter.
    #[error("{name} is the continuation parameter: the second parameter must differ from it")]
    SameParameter {
        /// The parameter named twice.
        name: String,
    },
    /// A parameter both fixed and varied (set to a value and varied across a family).
    #[error("{name} is both set to a value and varied by the family; give one of them")]
    SetAndVaried {
        /// The parameter.
        name: String,
    },
    /// A setting name that does not exist.
    #[error("there is no setting '{name}'; the settings are: {}", list(known))]
    UnknownSetting {
        /// The name asked for.
        name: String,
        /// The settings' names.
        known: Vec<String>,
    },
    /// A setting has an unusable value.
    #[error("setting {name} = {value} must be {requirement}")]
    InvalidSetting {
        /// The setting's name (the field of its settings struct).
        name: String,
        /// The value given.
        value: f64,
        /// What the value must be, e.g. `positive`.
        requirement: String,
    },
    /// A number that must be finite is a NaN or infinite.
    #[error("{name} = {value} is not a finite number")]
    NonFinite {
        /// What the number is.
        name: String,
        /// The value given.
        value: f64,
    },
    /// An interval with its lower end not below its upper end.
    #[error("{what} [{min}, {max}]: the lower end is not below the upper end")]
    EmptyRange {
        /// What the interval is, e.g. `parameter bounds`.
        what: String,
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// A number given to a run (not a setting) outside its admissible range.
    #[error("{name} = {value} must be {requirement}")]
    InvalidValue {
        /// What the number is, e.g. `Hopf frequency omega`.
        name: String,
        /// The value given.
        value: f64,
        /// What the value must be, e.g. `positive`.
        requirement: String,
    },
    /// The start value of the continuation parameter lies outside its bounds.
    #[error("start value {name} = {value} lies outside the bounds [{min}, {max}]")]
    StartOutsideBounds {
        /// The continuation parameter.
        name: String,
        /// Its start value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A direction vector (a tangent) of zero or non-finite length.
    #[error("{what} {vector:?} has no direction")]
    NoDirection {
        /// Which vector.
        what: String,
        /// Its entries.
        vector: Vec<f64>,
    },
    /// The fold curve of cycles could not be started at a generalised Hopf point.
    #[error("cannot start the fold curve of cycles at the generalised Hopf point: {why}")]
    GeneralisedHopfStart {
        /// What failed.
        why: String,
    },
    /// A Hopf curve or a cycle family asked of a problem with one state variable.
    #[error("problem '{problem}' has one state variable: it has no Hopf points")]
    NoHopfPoints {
        /// The problem.
        problem: String,
    },
    /// A run that leaves its start in one direction only was asked to go both ways or
    /// backward (a cycle family from its Hopf or period-doubling point).
    #[error("{what} leaves its start point in one direction only; use direction forward")]
    OneDirectionOnly {
        /// What the run is.
        what: String,
    },
    /// `i omega` is not an eigenvalue of `f_x` at a supposed Hopf point.
    #[error(
        "i omega = {omega}i is not an eigenvalue of f_x at the point (relative defect {defect:.1e})"
    )]
    NotHopf {
        /// The frequency given.
        omega: f64,
        /// `|(f_x - i omega) q| / (|f_x| + omega)` for the best null vector `q`.
        defect: f64,
    },
    /// A cycle without a Floquet multiplier -1 given as a period-doubling point.
    #[error(
        "the cycle has no Floquet multiplier -1 (closest at distance {distance:.2e}): not a \
         period-doubling point"
    )]
    NotPeriodDoubling {
        /// Distance of the closest multiplier to -1.
        distance: f64,
    },
    /// A cycle that a homoclinic curve was asked to start from passes no saddle closely
    /// enough.
    #[error(
        "the orbit's closest approach to an equilibrium is {distance:.3e}, too far for a \
         homoclinic start (its ends must come within {bound:.3e} of a saddle): start from \
         a cycle of longer period"
    )]
    NoSaddleNear {
        /// The closest approach (max-norm) to the equilibrium nearest the orbit's slowest
        /// point (infinite when there is none).
        distance: f64,
        /// The distance the ends of the truncated orbit must come within.
        bound: f64,
    },
    /// No offset of the second parameter from a Bogdanov-Takens point gave a Hopf point
    /// whose cycles approach a homoclinic orbit.
    #[error(
        "no homoclinic orbit was reached from the Bogdanov-Takens point through the cycles of \
         a nearby Hopf point: {tried}"
    )]
    NoHomoclinicNearBogdanovTakens {
        /// Each offset tried and why it failed.
        tried: String,
    },
    /// A stored cycle profile whose mesh, collocation degree and nodes do not fit together.
    #[error(
        "the cycle profile is inconsistent: {mesh} mesh points, {ncol} collocation points, \
         {nodes} nodes of a {dim}-dimensional state"
    )]
    InconsistentProfile {
        /// Mesh points.
        mesh: usize,
        /// Collocation points per interval.
        ncol: usize,
        /// Nodes stored.
        nodes: usize,
        /// The problem's state dimension.
        dim: usize,
    },
    /// A run of equilibria or free cycles of a forced problem `x' = f(x, t, p)`.
    #[error(
        "problem '{problem}' is forced (it declares a forcing period): it has no equilibria \
         or free cycles; continue its periodic response (--forced)"
    )]
    Forced {
        /// The problem.
        problem: String,
    },
    /// A forced-response run of a problem that declares no forcing period.
    #[error(
        "problem '{problem}' is autonomous (it declares no forcing period): it has no forced \
         response to continue"
    )]
    NotForced {
        /// The problem.
        problem: String,
    },
    /// A forcing period that is not a positive finite number.
    #[error(
        "the forcing period T = {value} at {parameter} = {at} is not a positive finite number"
    )]
    InvalidForcingPeriod {
        /// The period the problem gives.
        value: f64,
        /// The continuation parameter.
        parameter: String,
        /// Its value.
        at: f64,
    },
    /// The time integration to the attracting forced response failed.
    #[error("the time integration to the forced response failed: {cause}")]
    StartIntegration {
        /// What the integrator reported.
        cause: String,
    },
    /// Newton's method did not turn the last integrated period into a periodic response.
    #[error(
        "the last of {periods} integrated forcing periods did not converge to a periodic \
         response (residual {residual:.3e}): the response is not yet periodic or not of the \
         forcing period; integrate longer or start elsewhere"
    )]
    ForcedStartNotConverged {
        /// Forcing periods integrated.
        periods: usize,
        /// The collocation residual max-norm reached.
        residual: f64,
    },
    /// Newton's method did not turn a given approximate orbit into a periodic response.
    #[error(
        "the given orbit did not converge to a periodic response (residual {residual:.3e}): \
         it is too far from one of the forcing period (for a slow-flow start, try a smaller \
         eps)"
    )]
    ForcedOrbitNotConverged {
        /// The collocation residual max-norm of the given orbit.
        residual: f64,
    },
    /// A problem without state variables.
    #[error("problem '{problem}' has no state variables")]
    NoStateVariables {
        /// The problem.
        problem: String,
    },
    /// A name given twice among a problem's variables, parameters and derived quantities.
    #[error(
        "problem '{problem}' uses the name '{name}' twice; variables, parameters and \
         derived quantities need distinct names"
    )]
    DuplicateName {
        /// The problem.
        problem: String,
        /// The name.
        name: String,
    },
    /// `F_y` has full rank at a supposed branch point.
    #[error(
        "not a simple branch point: F_y has full rank at {y:?} (its smallest singular \
         value is {sigma:.3e})"
    )]
    BranchPointFullRank {
        /// The point `(x, lambda)`.
        y: Vec<f64>,
        /// The smallest singular value of `F_y`.
        sigma: f64,
    },
    /// The algebraic bifurcation equation at a branch point has no two real roots.
    #[error(
        "not a simple branch point: the bifurcation equation c11 a^2 + 2 c12 a b + c22 b^2 = 0 \
         has no two distinct real roots (c11 = {:.3e}, c12 = {:.3e}, c22 = {:.3e})",
        coefficients[0],
        coefficients[1],
        coefficients[2]
    )]
    BranchPointDegenerate {
        /// `[c11, c12, c22]`.
        coefficients: [f64; 3],
    },
    /// The known branch's tangent is not in the null space of `F_y` at the branch point.
    #[error(
        "the known branch's tangent lies mostly outside the null space of F_y at the \
         branch point (projection {projection:.3e} of {norm:.3e}): not a branch point of \
         this branch"
    )]
    TangentOffBranch {
        /// Length of the tangent's projection onto the null space.
        projection: f64,
        /// Length of the tangent.
        norm: f64,
    },
    /// A matrix decomposition failed (non-finite entries).
    #[error("the {what} failed")]
    DecompositionFailed {
        /// Which decomposition, of what, where.
        what: String,
    },
    /// The worker thread pool could not be built.
    #[error("thread pool: {message}")]
    ThreadPool {
        /// The cause.
        message: String,
    },
}

/// Names joined by commas, or `none`.
fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// Kinds joined by ` or `.
fn kinds(kinds: &[SpecialKind]) -> String {
    kinds
        .iter()
        .map(|k| k.code())
        .collect::<Vec<_>>()
        .join(" or ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_bad_item_and_what_is_known() {
        let e = ContinuationError::UnknownParameter {
            problem: "cusp".into(),
            name: "nope".into(),
            known: vec!["mu".into(), "lambda".into()],
        };
        assert_eq!(
            e.to_string(),
            "problem 'cusp' has no parameter 'nope'; its parameters are: mu, lambda"
        );
        let e = ContinuationError::UnknownLabel {
            label: "PD1".into(),
            known: vec![],
        };
        assert_eq!(
            e.to_string(),
            "no special point 'PD1'; the branch has: none"
        );
        let e = ContinuationError::WrongPointKind {
            label: "BP1".into(),
            kind: SpecialKind::BP,
            expected: vec![SpecialKind::LP, SpecialKind::H],
        };
        assert_eq!(e.to_string(), "BP1 is a BP: this run starts at LP or H");
    }
}
