//! Runs that start at a special point of a branch, named by its label: the fold or Hopf
//! curve in a second parameter (from `LP` or `H`), the other branch at a branch point
//! (`BP`), the cycles born at a Hopf point (`H`) and the period-doubled cycles of a
//! period-doubling point (`PD`).

use crate::branch::{Branch, SpecialKind, SpecialPoint};
use crate::codim2::{continue_fold_curve, continue_hopf_curve};
use crate::cycles::{
    continue_cycle_bifurcation_curve, continue_cycles, continue_period_doubled,
    fold_curve_from_generalised_hopf, CycleBifurcation, CycleBifurcationPoint, CycleSettings,
    GeneralisedHopfPoint, HopfPoint, PeriodDoublingPoint,
};
use crate::error::ContinuationError;
use crate::problem::DynProblem;
use crate::switching::{secant_tangent, switch_branch};

use super::names::parameter_index;
use super::options::{finite_bound, RunOptions};

/// A run from the special point `label` of a branch of `problem`. The parameters are the
/// branch's, with the point's own values; the continuation parameter is the branch's
/// unless [`parameter`](Self::parameter) names another (only a fold or Hopf curve may).
///
/// From the fold `LP1` of the cusp normal form `x' = mu + lambda x - x^3` the fold curve
/// `27 mu^2 = 4 lambda^3` in `(mu, lambda)` passes through the cusp at the origin:
///
/// ```
/// use continuation::{Direction, Equilibria, FromPoint, Problem, ProblemInfo, Scalar, SpecialKind};
/// # struct Cusp(ProblemInfo);
/// # impl Problem for Cusp {
/// #     fn info(&self) -> &ProblemInfo { &self.0 }
/// #     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
/// #         f[0] = p[0] + p[1] * x[0] - x[0] * x[0] * x[0];
/// #     }
/// # }
/// # let cusp = Cusp(ProblemInfo::builder("cusp").variable("x", -1.3)
/// #     .parameter("mu", -1.0, "").parameter("lambda", 1.0, "").build()?);
/// let branch = Equilibria::new(&cusp, "mu").bounds(-1.0, 1.0).run()?;
/// let curve = FromPoint::new(&cusp, &branch, "LP1")
///     .bounds(-1.0, 1.0)
///     .bounds2(-1.0, 2.0)
///     .direction(Direction::Both)
///     .curve("lambda")?;
/// let cusp_point = curve.special_point("CP1")?;
/// assert_eq!(cusp_point.kind, SpecialKind::CP);
/// assert!(cusp_point.parameter.abs() < 1e-8);
/// assert!(curve.special_value(cusp_point, "lambda").unwrap().abs() < 1e-8);
/// # Ok::<(), continuation::ContinuationError>(())
/// ```
#[derive(Clone)]
pub struct FromPoint<'a> {
    problem: &'a dyn DynProblem,
    branch: &'a Branch,
    label: String,
    parameter: Option<String>,
    min2: Option<f64>,
    max2: Option<f64>,
    cycle: CycleSettings,
    options: RunOptions,
}

/// The special point with every parameter value at it, checked against the problem.
struct Start<'b> {
    point: &'b SpecialPoint,
    params: Vec<f64>,
    free: usize,
    free_name: &'b str,
}

impl<'a> FromPoint<'a> {
    /// A run from the special point `label` (`LP1`, `H2`, `BP1`, `PD1`, ...) of `branch`,
    /// a branch of `problem`, with default settings.
    pub fn new(problem: &'a dyn DynProblem, branch: &'a Branch, label: &str) -> Self {
        FromPoint {
            problem,
            branch,
            label: label.to_owned(),
            parameter: None,
            min2: None,
            max2: None,
            cycle: CycleSettings::default(),
            options: RunOptions::default(),
        }
    }

    /// The (first) continuation parameter (default: the branch's). Branch switching and
    /// cycles continue in the branch's own parameter; naming another is an error there.
    pub fn parameter(mut self, name: &str) -> Self {
        self.parameter = Some(name.to_owned());
        self
    }

    /// Bounds of the second parameter of a fold or Hopf curve; finite (default: none).
    pub fn bounds2(mut self, min: f64, max: f64) -> Self {
        self.min2 = Some(min);
        self.max2 = Some(max);
        self
    }

    /// Lower bound of the second parameter of a fold or Hopf curve; finite (default: none).
    pub fn min2(mut self, min: f64) -> Self {
        self.min2 = Some(min);
        self
    }

    /// Upper bound of the second parameter of a fold or Hopf curve; finite (default: none).
    pub fn max2(mut self, max: f64) -> Self {
        self.max2 = Some(max);
        self
    }

    /// Options of a cycle run (mesh, period bound, profiles), replacing the defaults.
    pub fn cycle_settings(mut self, cycle: CycleSettings) -> Self {
        self.cycle = cycle;
        self
    }

    /// Mesh intervals of a cycle from a Hopf point ([`CycleSettings::ntst`]); a
    /// period-doubled family takes twice the PD cycle's.
    pub fn ntst(mut self, ntst: usize) -> Self {
        self.cycle.ntst = ntst;
        self
    }

    /// Collocation points per mesh interval of a cycle from a Hopf point
    /// ([`CycleSettings::ncol`]); a period-doubled family takes the PD cycle's.
    pub fn ncol(mut self, ncol: usize) -> Self {
        self.cycle.ncol = ncol;
        self
    }

    /// A cycle family stops when its period exceeds this ([`CycleSettings::max_period`]).
    pub fn max_period(mut self, max_period: f64) -> Self {
        self.cycle.max_period = max_period;
        self
    }

    /// The orbit profile is stored at every k-th cycle ([`CycleSettings::profile_every`]).
    pub fn profile_every(mut self, k: usize) -> Self {
        self.cycle.profile_every = k;
        self
    }

    /// Weight of the period in a cycle family's arclength
    /// ([`CycleSettings::period_weight`]).
    pub fn period_weight(mut self, weight: f64) -> Self {
        self.cycle.period_weight = weight;
        self
    }

    /// Weight of the continuation parameter in a cycle family's arclength
    /// ([`CycleSettings::parameter_weight`]).
    pub fn parameter_weight(mut self, weight: f64) -> Self {
        self.cycle.parameter_weight = weight;
        self
    }

    run_setters!();
    step_setters!();
    user_point_setters!();

    /// Continues the fold curve (from an `LP`) or the Hopf curve (from an `H`) of
    /// equilibria, or the fold (from an `LPC`), period-doubling (from a `PD`) or
    /// Neimark-Sacker curve (from an `NS`) of cycles, or the fold curve of cycles that ends at a generalised Hopf point (from a
    /// `GH` of a Hopf curve), in the continuation parameter and `parameter2`, the first bounded by
    /// [`bounds`](Self::bounds), the second by [`bounds2`](Self::bounds2). The codim-2
    /// points of equilibrium curves (CP, BT, ZH, GH, HH) are located with their
    /// coefficients; a cycle curve keeps the start cycle's mesh and the cycle options.
    pub fn curve(&self, parameter2: &str) -> Result<Branch, ContinuationError> {
        let start = self.start()?;
        let free2 = parameter_index(self.problem.info(), parameter2)?;
        let settings = self.options.settings()?;
        let bounds2 = (
            finite_bound("param2_min", self.min2)?.unwrap_or(f64::NEG_INFINITY),
            finite_bound("param2_max", self.max2)?.unwrap_or(f64::INFINITY),
        );
        let (point, params) = (start.point, &start.params);
        match point.kind {
            SpecialKind::LP => continue_fold_curve(
                self.problem,
                params,
                start.free,
                free2,
                &point.x,
                &settings,
                bounds2,
            ),
            SpecialKind::H => continue_hopf_curve(
                self.problem,
                params,
                start.free,
                free2,
                &point.x,
                self.frequency(point)?,
                &settings,
                bounds2,
            ),
            SpecialKind::LPC | SpecialKind::PD | SpecialKind::NS => {
                let cycle_point = CycleBifurcationPoint {
                    kind: match point.kind {
                        SpecialKind::LPC => CycleBifurcation::Fold,
                        SpecialKind::PD => CycleBifurcation::PeriodDoubling,
                        _ => CycleBifurcation::NeimarkSacker,
                    },
                    profile: self.profile(point)?,
                    period: self.period(point)?,
                    parameter: start.params[start.free],
                };
                continue_cycle_bifurcation_curve(
                    self.problem,
                    params,
                    [start.free, free2],
                    &cycle_point,
                    &settings,
                    &self.cycle,
                    bounds2,
                )
            }
            SpecialKind::GH => {
                let gh = GeneralisedHopfPoint {
                    x: point.x.clone(),
                    frequency: self.frequency(point)?,
                    l2: point.normal_form.get("l2").unwrap_or(f64::NAN),
                };
                fold_curve_from_generalised_hopf(
                    self.problem,
                    params,
                    [start.free, free2],
                    &gh,
                    &settings,
                    &self.cycle,
                    bounds2,
                )
            }
            kind => Err(self.wrong_kind(
                kind,
                &[
                    SpecialKind::LP,
                    SpecialKind::H,
                    SpecialKind::LPC,
                    SpecialKind::PD,
                    SpecialKind::NS,
                    SpecialKind::GH,
                ],
            )),
        }
    }

    /// Traces the other branch of equilibria through a branch point (`BP`), in the
    /// branch's parameter; [`Direction::Forward`](crate::Direction::Forward) is the way
    /// the parameter increases along the new branch.
    ///
    /// ```
    /// use continuation::{Direction, Equilibria, FromPoint, Problem, ProblemInfo, Scalar};
    ///
    /// /// Transcritical normal form `x' = mu x - x^2`: branches `x = 0` and `x = mu`.
    /// struct Transcritical(ProblemInfo);
    /// impl Problem for Transcritical {
    ///     fn info(&self) -> &ProblemInfo { &self.0 }
    ///     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
    ///         f[0] = p[0] * x[0] - x[0] * x[0];
    ///     }
    /// }
    /// let problem = Transcritical(
    ///     ProblemInfo::builder("transcritical").variable("x", 0.0).parameter("mu", -1.0, "").build()?,
    /// );
    /// let trivial = Equilibria::new(&problem, "mu").bounds(-1.0, 1.0).run()?;
    /// let other = FromPoint::new(&problem, &trivial, "BP1")
    ///     .bounds(-1.0, 1.0)
    ///     .direction(Direction::Both)
    ///     .switch()?;
    /// for (x, mu) in other.values("x")?.iter().zip(other.values("mu")?) {
    ///     assert!((x - mu).abs() < 1e-9);
    /// }
    /// # Ok::<(), continuation::ContinuationError>(())
    /// ```
    pub fn switch(&self) -> Result<Branch, ContinuationError> {
        let start = self.start()?;
        let point = start.point;
        if point.kind != SpecialKind::BP {
            return Err(self.wrong_kind(point.kind, &[SpecialKind::BP]));
        }
        self.own_parameter(&start)?;
        let y: Vec<f64> = point.x.iter().copied().chain([point.parameter]).collect();
        let known = secant_tangent(self.branch, point.index).ok_or_else(|| {
            ContinuationError::TooFewPoints {
                label: self.label.clone(),
                points: self.branch.points.len(),
            }
        })?;
        let settings = self.options.settings()?;
        switch_branch(
            self.problem,
            &start.params,
            start.free,
            &y,
            &known,
            &settings,
        )
    }

    /// Continues the periodic orbits born at a Hopf point (`H`), or the period-doubled
    /// orbits born at a period-doubling point (`PD`) of a cycle branch, in the branch's
    /// parameter. A cycle family leaves its start one way: the direction must be forward.
    ///
    /// The Hopf normal form `x' = beta x - y - x r^2`, `y' = x + beta y - y r^2`
    /// (`r^2 = x^2 + y^2`) has the cycles `r = sqrt(beta)` of period `2 pi`:
    ///
    /// ```
    /// use continuation::{Equilibria, FromPoint, Problem, ProblemInfo, Scalar};
    ///
    /// struct Hopf(ProblemInfo);
    /// impl Problem for Hopf {
    ///     fn info(&self) -> &ProblemInfo { &self.0 }
    ///     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
    ///         let r2 = x[0] * x[0] + x[1] * x[1];
    ///         f[0] = p[0] * x[0] - x[1] - x[0] * r2;
    ///         f[1] = x[0] + p[0] * x[1] - x[1] * r2;
    ///     }
    /// }
    /// let hopf = Hopf(
    ///     ProblemInfo::builder("hopf")
    ///         .variable("x", 0.0)
    ///         .variable("y", 0.0)
    ///         .parameter("beta", -0.5, "")
    ///         .build()?,
    /// );
    /// let equilibria = Equilibria::new(&hopf, "beta").bounds(-0.5, 0.5).run()?;
    /// let cycles = FromPoint::new(&hopf, &equilibria, "H1").bounds(-0.5, 0.5).cycles()?;
    /// let last = cycles.points.last().unwrap();
    /// assert!((last.parameter - 0.5).abs() < 1e-12);
    /// assert!((last.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-6);
    /// # Ok::<(), continuation::ContinuationError>(())
    /// ```
    pub fn cycles(&self) -> Result<Branch, ContinuationError> {
        let start = self.start()?;
        let point = start.point;
        if point.parameters.is_none() {
            self.own_parameter(&start)?;
        }
        let settings = self.options.settings()?;
        let parameter = start.params[start.free];
        match point.kind {
            SpecialKind::H => {
                let hopf = HopfPoint {
                    x: point.x.clone(),
                    parameter,
                    frequency: self.frequency(point)?,
                };
                continue_cycles(
                    self.problem,
                    &start.params,
                    start.free,
                    &hopf,
                    &settings,
                    &self.cycle,
                )
            }
            SpecialKind::PD => {
                let pd = PeriodDoublingPoint {
                    profile: self.profile(point)?,
                    period: self.period(point)?,
                    parameter,
                };
                continue_period_doubled(
                    self.problem,
                    &start.params,
                    start.free,
                    &pd,
                    &settings,
                    &self.cycle,
                )
            }
            kind => Err(self.wrong_kind(kind, &[SpecialKind::H, SpecialKind::PD])),
        }
    }

    /// Finds the point, checks the branch against the problem and gathers the parameter
    /// values at the point: the problem's defaults, the branch's values, the point's own.
    fn start(&self) -> Result<Start<'a>, ContinuationError> {
        let (info, branch) = (self.problem.info(), self.branch);
        let point = branch.special_point(&self.label)?;
        if branch.problem != info.name {
            return Err(ContinuationError::ProblemMismatch {
                branch: branch.problem.clone(),
                problem: info.name.clone(),
            });
        }
        if branch.variables != info.variables {
            return Err(ContinuationError::VariablesMismatch {
                branch: branch.variables.clone(),
                problem: info.variables.clone(),
            });
        }
        let mut params = info.default_parameters();
        for (name, value) in branch
            .parameters
            .0
            .iter()
            .chain(point.parameters.iter().flat_map(|p| p.0.iter()))
        {
            params[parameter_index(info, name)?] = *value;
        }
        if point.parameters.is_none() {
            params[parameter_index(info, &branch.continuation_parameter)?] = point.parameter;
        }
        let free_name = self
            .parameter
            .as_deref()
            .unwrap_or(&branch.continuation_parameter);
        let free = parameter_index(info, free_name)?;
        let free_name = &info.parameters[free].name;
        Ok(Start {
            point,
            params,
            free,
            free_name,
        })
    }

    /// Checks that the run continues in the branch's own parameter.
    fn own_parameter(&self, start: &Start) -> Result<(), ContinuationError> {
        let required = &self.branch.continuation_parameter;
        if start.free_name == required {
            Ok(())
        } else {
            Err(ContinuationError::WrongParameter {
                label: self.label.clone(),
                required: required.clone(),
                given: start.free_name.to_owned(),
            })
        }
    }

    fn frequency(&self, point: &SpecialPoint) -> Result<f64, ContinuationError> {
        point
            .frequency
            .ok_or_else(|| ContinuationError::MissingFrequency {
                label: self.label.clone(),
            })
    }

    fn profile(&self, point: &SpecialPoint) -> Result<crate::branch::Profile, ContinuationError> {
        point
            .profile
            .clone()
            .ok_or_else(|| ContinuationError::MissingProfile {
                label: self.label.clone(),
            })
    }

    fn period(&self, point: &SpecialPoint) -> Result<f64, ContinuationError> {
        point
            .period
            .ok_or_else(|| ContinuationError::MissingPeriod {
                label: self.label.clone(),
            })
    }

    fn wrong_kind(&self, kind: SpecialKind, expected: &[SpecialKind]) -> ContinuationError {
        ContinuationError::WrongPointKind {
            label: self.label.clone(),
            kind,
            expected: expected.to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::test_problems::{cusp, hopf, transcritical, twisted};
    use crate::api::Equilibria;
    use crate::settings::{Direction, Settings};

    fn bounded(min: f64, max: f64) -> Settings {
        Settings {
            param_min: min,
            param_max: max,
            ..Settings::default()
        }
    }

    #[test]
    fn a_fold_curve_is_the_engine_call_with_the_points_values() {
        let problem = cusp();
        let branch = Equilibria::new(&problem, "mu")
            .bounds(-1.0, 1.0)
            .run()
            .unwrap();
        let lp = branch.special_point("LP1").unwrap();
        let curve = FromPoint::new(&problem, &branch, "LP1")
            .bounds(-1.0, 1.0)
            .bounds2(0.5, 2.0)
            .curve("lambda")
            .unwrap();
        let direct = continue_fold_curve(
            &problem,
            &[lp.parameter, 1.0],
            0,
            1,
            &lp.x,
            &bounded(-1.0, 1.0),
            (0.5, 2.0),
        )
        .unwrap();
        assert_eq!(curve, direct);
        // Every point on 27 mu^2 = 4 lambda^3.
        let (mu, lambda) = (curve.values("mu").unwrap(), curve.values("lambda").unwrap());
        for (m, l) in mu.iter().zip(&lambda) {
            assert!((27.0 * m * m - 4.0 * l.powi(3)).abs() < 1e-8, "{m} {l}");
        }
    }

    #[test]
    fn one_bound_of_the_second_parameter_leaves_the_other_open() {
        let problem = cusp();
        let branch = Equilibria::new(&problem, "mu")
            .bounds(-1.0, 1.0)
            .run()
            .unwrap();
        let lp = branch.special_point("LP1").unwrap();
        let from = FromPoint::new(&problem, &branch, "LP1").bounds(-1.0, 1.0);
        let curve = from.clone().max2(1.5).curve("lambda").unwrap();
        let direct = continue_fold_curve(
            &problem,
            &[lp.parameter, 1.0],
            0,
            1,
            &lp.x,
            &bounded(-1.0, 1.0),
            (f64::NEG_INFINITY, 1.5),
        )
        .unwrap();
        assert_eq!(curve, direct);
        let lambda = curve.values("lambda").unwrap();
        assert!(lambda.iter().any(|l| (l - 1.5).abs() < 1e-9), "{lambda:?}");
        assert!(matches!(
            from.min2(f64::NAN).curve("lambda").unwrap_err(),
            ContinuationError::NonFinite { name, .. } if name == "param2_min"
        ));
    }

    #[test]
    fn a_hopf_curve_and_the_cycles_start_at_h_with_its_frequency() {
        let problem = hopf();
        let branch = Equilibria::new(&problem, "beta")
            .bounds(-0.5, 0.5)
            .run()
            .unwrap();
        let h = branch.special_point("H1").unwrap();
        assert!((h.frequency.unwrap() - 2.0).abs() < 1e-9);
        // The Hopf curve in (beta, omega) is beta = 0.
        let curve = FromPoint::new(&problem, &branch, "H1")
            .bounds(-0.5, 0.5)
            .bounds2(1.0, 3.0)
            .direction(Direction::Both)
            .curve("omega")
            .unwrap();
        let omega = curve.values("omega").unwrap();
        assert!(omega.iter().any(|w| (w - 1.0).abs() < 1e-9), "{omega:?}");
        assert!(omega.iter().any(|w| (w - 3.0).abs() < 1e-9), "{omega:?}");
        for beta in curve.values("beta").unwrap() {
            assert!(beta.abs() < 1e-9, "{beta}");
        }
        // The cycles r = sqrt(beta / -a) of period 2 pi / omega.
        let cycles = FromPoint::new(&problem, &branch, "H1")
            .bounds(-0.5, 0.25)
            .ntst(10)
            .cycles()
            .unwrap();
        let last = cycles.points.last().unwrap();
        assert!((last.parameter - 0.25).abs() < 1e-9);
        assert!((last.period.unwrap() - std::f64::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn period_doubled_cycles_start_at_pd_with_its_profile_and_period() {
        let problem = twisted();
        let equilibria = Equilibria::new(&problem, "mu").max(0.1).run().unwrap();
        let cycles = FromPoint::new(&problem, &equilibria, "H1")
            .max(0.1)
            .cycles()
            .unwrap();
        let pd = cycles.special_point("PD1").unwrap();
        let mu_pd = ((1.8f64.sqrt() - 1.0) / 2.0).powi(2);
        assert!((pd.parameter - mu_pd).abs() < 1e-8, "{}", pd.parameter);
        let doubled = FromPoint::new(&problem, &cycles, "PD1")
            .max(0.1)
            .cycles()
            .unwrap();
        let last = doubled.points.last().unwrap();
        assert!((last.parameter - 0.1).abs() < 1e-9);
        assert!((last.period.unwrap() - 4.0 * std::f64::consts::PI).abs() < 1e-7);
        let mut no_period = cycles.clone();
        let index = no_period
            .special_points
            .iter()
            .position(|s| s.label == "PD1");
        no_period.special_points[index.unwrap()].period = None;
        assert_eq!(
            FromPoint::new(&problem, &no_period, "PD1")
                .cycles()
                .unwrap_err(),
            ContinuationError::MissingPeriod {
                label: "PD1".into()
            }
        );
    }

    #[test]
    fn branch_switching_uses_the_branchs_parameter_and_secant() {
        let problem = transcritical();
        let branch = Equilibria::new(&problem, "mu")
            .bounds(-1.0, 1.0)
            .run()
            .unwrap();
        let bp = branch.special_point("BP1").unwrap();
        let other = FromPoint::new(&problem, &branch, "BP1")
            .bounds(-1.0, 1.0)
            .switch()
            .unwrap();
        let y: Vec<f64> = bp.x.iter().copied().chain([bp.parameter]).collect();
        let known = secant_tangent(&branch, bp.index).unwrap();
        let direct =
            switch_branch(&problem, &[-1.0, 0.0], 0, &y, &known, &bounded(-1.0, 1.0)).unwrap();
        assert_eq!(other, direct);
        let err = FromPoint::new(&problem, &branch, "BP1")
            .parameter("k")
            .switch()
            .unwrap_err();
        assert_eq!(
            err,
            ContinuationError::WrongParameter {
                label: "BP1".into(),
                required: "mu".into(),
                given: "k".into()
            }
        );
        let mut short = branch.clone();
        short.points.truncate(1);
        assert_eq!(
            FromPoint::new(&problem, &short, "BP1")
                .switch()
                .unwrap_err(),
            ContinuationError::TooFewPoints {
                label: "BP1".into(),
                points: 1
            }
        );
    }

    #[test]
    fn the_wrong_point_or_a_missing_field_is_a_typed_error() {
        let problem = transcritical();
        let branch = Equilibria::new(&problem, "mu")
            .bounds(-1.0, 1.0)
            .run()
            .unwrap();
        let from = FromPoint::new(&problem, &branch, "BP1");
        assert_eq!(
            from.curve("k").unwrap_err(),
            ContinuationError::WrongPointKind {
                label: "BP1".into(),
                kind: SpecialKind::BP,
                expected: vec![
                    SpecialKind::LP,
                    SpecialKind::H,
                    SpecialKind::LPC,
                    SpecialKind::PD,
                    SpecialKind::NS,
                    SpecialKind::GH
                ],
            }
        );
        assert!(matches!(
            from.cycles().unwrap_err(),
            ContinuationError::WrongPointKind { expected, .. }
                if expected == [SpecialKind::H, SpecialKind::PD]
        ));
        assert_eq!(
            FromPoint::new(&problem, &branch, "H3")
                .switch()
                .unwrap_err(),
            ContinuationError::UnknownLabel {
                label: "H3".into(),
                known: vec!["BP1".into()]
            }
        );
        assert!(matches!(
            from.curve("nope").unwrap_err(),
            ContinuationError::UnknownParameter { name, .. } if name == "nope"
        ));

        let mut pd = branch.clone();
        pd.special_points[0].kind = SpecialKind::PD;
        let from = FromPoint::new(&problem, &pd, "BP1");
        assert_eq!(
            from.cycles().unwrap_err(),
            ContinuationError::MissingProfile {
                label: "BP1".into()
            }
        );

        let problem = hopf();
        let mut branch = Equilibria::new(&problem, "beta")
            .bounds(-0.5, 0.5)
            .run()
            .unwrap();
        branch.special_points[0].frequency = None;
        let from = FromPoint::new(&problem, &branch, "H1").bounds2(1.0, f64::NAN);
        assert_eq!(
            from.cycles().unwrap_err(),
            ContinuationError::MissingFrequency { label: "H1".into() }
        );
        assert!(matches!(
            from.curve("omega").unwrap_err(),
            ContinuationError::NonFinite { name, .. } if name == "param2_max"
        ));
    }

    #[test]
    fn a_branch_of_another_problem_is_refused() {
        let problem = cusp();
        let mut branch = Equilibria::new(&problem, "mu")
            .bounds(-1.0, 1.0)
            .run()
            .unwrap();
        branch.problem = "other".into();
        assert_eq!(
            FromPoint::new(&problem, &branch, "LP1")
                .curve("lambda")
                .unwrap_err(),
            ContinuationError::ProblemMismatch {
                branch: "other".into(),
                problem: "cusp".into()
            }
        );
        branch.problem = "cusp".into();
        branch.variables = vec!["z".into()];
        assert!(matches!(
            FromPoint::new(&problem, &branch, "LP1")
                .curve("lambda")
                .unwrap_err(),
            ContinuationError::VariablesMismatch { .. }
        ));
    }
}
