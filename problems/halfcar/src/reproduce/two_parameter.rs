//! The two-parameter picture of a cycle family that ends in a homoclinic orbit: the
//! homoclinic orbit continued in the run's parameter and the forcing amplitude `F`
//! ([`continuation::continue_homoclinic`]), with the fold curves of the family's equilibrium
//! curve and the Hopf curve of its Hopf point in the same plane
//! ([`continuation::continue_fold_curve`], [`continuation::continue_hopf_curve`]): where
//! the amplitude-modulated response exists (between the Hopf and homoclinic curves) and
//! where it ends.
//!
//! Three checks by other computations: at the run's `F` the homoclinic orbit lies where the
//! cycle family's period grew to its bound; at a second `F` a cycle family traced afresh
//! from the Hopf curve ends at the homoclinic curve again; where the homoclinic curve ends
//! because its saddle loses hyperbolicity, the fold curve of equilibria passes (located at
//! the same `F`).

use std::time::Instant;

use continuation::cycles::{CycleSettings, HopfPoint, LongPeriodCycle};
use continuation::termination::Stop;
use continuation::{
    continue_cycles, continue_fold_curve, continue_homoclinic,
    continue_homoclinic_from_bogdanov_takens, continue_hopf_curve, Branch, Direction, DynProblem,
    ParameterValue, Settings, SpecialKind, SpecialPoint,
};

use super::cycles::{CycleFamily, MAX_PERIOD, NTST};
use super::search::{problem_of, Curve};
use super::thesis::RunSpec;
use super::ReproduceError;

/// The second parameter of the plane.
pub const SECOND: &str = "F";
/// The range of the second parameter (`F < 0` is the same forcing shifted by half a period).
pub const SECOND_RANGE: (f64, f64) = (0.0, 10.0);
/// Steps per direction of the fold and Hopf curves.
pub const CURVE_STEPS: usize = 3000;
/// Steps per direction of the homoclinic curve.
pub const HOMOCLINIC_STEPS: usize = 100;
/// Mesh intervals of the homoclinic orbit (adapted along the curve; NSS1 moves by 2e-9 in
/// `sigma1` from 60 to 240 intervals).
pub const HOMOCLINIC_NTST: usize = 80;
/// Mesh intervals of the coarser homoclinic curve that estimates the discretisation error.
pub const HOMOCLINIC_CHECK_NTST: usize = 40;
/// The second parameter's value of the check by a second cycle family.
pub const CHECK_SECOND: f64 = 2.0;

/// What a curve of the plane is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneKind {
    /// Homoclinic orbits to a saddle.
    Homoclinic,
    /// Hopf points (and the neutral saddles the same equations continue past BT).
    Hopf,
    /// Folds of equilibria.
    Fold,
}

impl std::fmt::Display for PlaneKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlaneKind::Homoclinic => "homoclinic",
            PlaneKind::Hopf => "Hopf",
            PlaneKind::Fold => "fold",
        })
    }
}

/// A curve of the plane and its file.
#[derive(Clone, Debug)]
pub struct PlaneCurve {
    /// What the curve is.
    pub kind: PlaneKind,
    /// The label of the point it starts from (`LP1`, `H1`, or the start cycle's index).
    pub from: String,
    /// Its branch file name.
    pub file: String,
    /// The branch (points carry both parameters).
    pub branch: Branch,
    /// Wall-clock time of the continuation.
    pub seconds: f64,
}

/// The homoclinic curve of one family with the equilibria's curves of the plane and the
/// checks.
#[derive(Clone, Debug)]
pub struct TwoParameter {
    /// The run's value of the second parameter.
    pub second_value: f64,
    /// The homoclinic curve, from the family's last cycle.
    pub homoclinic: PlaneCurve,
    /// The Hopf curve through the family's Hopf point.
    pub hopf: Option<PlaneCurve>,
    /// The fold curves through the limit points of the family's equilibrium curve.
    pub folds: Vec<PlaneCurve>,
    /// The homoclinic parameter at the run's second parameter against the family's end.
    pub family_end: Option<EndCheck>,
    /// The same at [`CHECK_SECOND`], with a family traced from the Hopf curve there.
    pub second_family: Option<EndCheck>,
    /// Where the homoclinic curve ends at a saddle-node: the fold curve at that `F`.
    pub saddle_node: Option<SaddleNodeCheck>,
    /// The same curve on [`HOMOCLINIC_CHECK_NTST`] intervals.
    pub coarse: Option<Branch>,
    /// The homoclinic curve from the Bogdanov-Takens point of the fold curves (another
    /// start, so another truncation interval).
    pub from_bogdanov_takens: Option<PlaneCurve>,
    /// Both homoclinic curves at [`CHECK_SECOND`]: `(from the family, from BT)`.
    pub two_starts: Option<(f64, f64)>,
}

impl TwoParameter {
    /// The curves to write and draw: the homoclinic curve, the Hopf curve, the fold curves.
    pub fn curves(&self) -> impl Iterator<Item = &PlaneCurve> {
        std::iter::once(&self.homoclinic)
            .chain(self.from_bogdanov_takens.iter())
            .chain(self.hopf.iter())
            .chain(self.folds.iter())
    }
}

/// A homoclinic parameter value against the end of a cycle family at the same second
/// parameter.
#[derive(Clone, Debug)]
pub struct EndCheck {
    /// The second parameter.
    pub second: f64,
    /// The homoclinic orbit's first parameter there.
    pub homoclinic: f64,
    /// The first parameter at the family's last cycle.
    pub family_end: f64,
    /// That cycle's period.
    pub period: f64,
    /// The family's Hopf point there.
    pub hopf: f64,
    /// Cycles of the family.
    pub cycles: usize,
}

/// The end of the homoclinic curve where its saddle loses hyperbolicity, against the fold
/// curve at the same second parameter.
#[derive(Clone, Debug)]
pub struct SaddleNodeCheck {
    /// The second parameter at the curve's last point.
    pub second: f64,
    /// The first parameter at that point.
    pub homoclinic: f64,
    /// The fold curve's first parameter at the same second parameter.
    pub fold: f64,
    /// The saddle's eigenvalue of smallest modulus there.
    pub smallest_eigenvalue: f64,
}

/// The plane curves of every family of `families` (the run `spec`'s, from `curves`) that
/// ends approaching a homoclinic orbit. Curves that fail to start are left out (a
/// homoclinic curve that fails leaves its family out).
pub fn trace_planes(
    spec: &RunSpec,
    curves: &[Curve],
    families: &[CycleFamily],
) -> Result<Vec<TwoParameter>, ReproduceError> {
    let (problem, base, free) = problem_of(spec)?;
    let second =
        problem
            .info()
            .parameter_index(SECOND)
            .ok_or_else(|| ReproduceError::UnknownParameter {
                run: spec.id,
                name: SECOND.to_owned(),
            })?;
    Ok(families
        .iter()
        .filter_map(|family| plane_of(&problem, &base, [free, second], spec, curves, family))
        .collect())
}

/// Settings of the plane's curves: the run's range of the first parameter.
fn plane_settings(spec: &RunSpec, steps: usize, at: Vec<ParameterValue>) -> Settings {
    Settings {
        param_min: spec.min,
        param_max: spec.max,
        max_steps: steps,
        direction: Direction::Both,
        at,
        ..Settings::default()
    }
}

/// The cycle settings of the run's families.
fn cycle_settings() -> CycleSettings {
    CycleSettings {
        ntst: NTST,
        max_period: MAX_PERIOD,
        profile_every: 4,
        ..CycleSettings::default()
    }
}

/// The user point of `branch` at `SECOND = value`, the one nearest to `near` in the first
/// parameter when given (a curve may cross the value more than once), else the first.
fn at_second(branch: &Branch, value: f64, near: Option<f64>) -> Option<&SpecialPoint> {
    let mut at = branch.special_points.iter().filter(|s| {
        s.kind == SpecialKind::UZ
            && s.parameters
                .as_ref()
                .and_then(|p| p.get(SECOND))
                .is_some_and(|v| v == value)
    });
    match near {
        Some(near) => at.min_by(|a, b| {
            (a.parameter - near)
                .abs()
                .total_cmp(&(b.parameter - near).abs())
        }),
        None => at.next(),
    }
}

/// The plane of `family`; `None` when it does not end at a homoclinic orbit or the
/// homoclinic curve cannot start.
fn plane_of(
    problem: &dyn DynProblem,
    base: &[f64],
    free: [usize; 2],
    spec: &RunSpec,
    curves: &[Curve],
    family: &CycleFamily,
) -> Option<TwoParameter> {
    if !family.branch.termination.approaches_homoclinic() {
        return None;
    }
    let last = family.branch.points.last()?;
    let start = LongPeriodCycle {
        profile: last.profile.clone()?,
        period: last.period?,
        parameter: last.parameter,
    };
    let check = ParameterValue {
        parameter: SECOND.to_owned(),
        value: CHECK_SECOND,
    };
    let homoclinic_on = |ntst: usize, direction: Direction| {
        let settings = Settings {
            direction,
            ..plane_settings(spec, HOMOCLINIC_STEPS, vec![check.clone()])
        };
        let mesh = CycleSettings {
            ntst,
            ..cycle_settings()
        };
        continue_homoclinic(problem, base, free, &start, &settings, &mesh, SECOND_RANGE).ok()
    };
    let started = Instant::now();
    let homoclinic = homoclinic_on(HOMOCLINIC_NTST, Direction::Both)?;
    let coarse = homoclinic_on(HOMOCLINIC_CHECK_NTST, Direction::Both);
    let homoclinic = PlaneCurve {
        kind: PlaneKind::Homoclinic,
        from: format!("cycle {}", family.branch.points.len() - 1),
        file: family.file.replace("-cycles.json", "-homoclinic-F.json"),
        branch: homoclinic,
        seconds: started.elapsed().as_secs_f64(),
    };
    let equilibria = &curves[family.curve - 1];
    let hopf_point = equilibria
        .branch
        .special_points
        .iter()
        .find(|s| s.label == family.hopf)?;
    let started = Instant::now();
    let hopf = hopf_point.frequency.and_then(|omega| {
        let mut p = base.to_vec();
        p[free[0]] = hopf_point.parameter;
        continue_hopf_curve(
            problem,
            &p,
            free[0],
            free[1],
            &hopf_point.x,
            omega,
            &plane_settings(spec, CURVE_STEPS, vec![check.clone()]),
            SECOND_RANGE,
        )
        .ok()
        .map(|branch| PlaneCurve {
            kind: PlaneKind::Hopf,
            from: family.hopf.clone(),
            file: family.file.replace("-cycles.json", "-hopf-F.json"),
            branch,
            seconds: started.elapsed().as_secs_f64(),
        })
    });
    let end = homoclinic_end(&homoclinic.branch);
    let folds: Vec<PlaneCurve> = equilibria
        .branch
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::LP)
        .filter_map(|lp| {
            let started = Instant::now();
            let mut p = base.to_vec();
            p[free[0]] = lp.parameter;
            let at = end
                .iter()
                .map(|&(_, second, _)| ParameterValue {
                    parameter: SECOND.to_owned(),
                    value: second,
                })
                .collect();
            let branch = continue_fold_curve(
                problem,
                &p,
                free[0],
                free[1],
                &lp.x,
                &plane_settings(spec, CURVE_STEPS, at),
                SECOND_RANGE,
            )
            .ok()?;
            Some(PlaneCurve {
                kind: PlaneKind::Fold,
                from: lp.label.clone(),
                file: equilibria
                    .file
                    .replace(".json", &format!("-{}-fold-F.json", lp.label)),
                branch,
                seconds: started.elapsed().as_secs_f64(),
            })
        })
        .collect();
    let second_value = base[free[1]];
    let family_end = homoclinic
        .branch
        .points
        .iter()
        .find(|p| second_of(p.parameters.as_ref()) == Some(second_value))
        .map(|p| EndCheck {
            second: second_value,
            homoclinic: p.parameter,
            family_end: last.parameter,
            period: start.period,
            hopf: hopf_point.parameter,
            cycles: family.branch.points.len(),
        });
    let second_family = hopf
        .as_ref()
        .and_then(|h| second_family_check(problem, base, free, spec, &homoclinic.branch, h));
    let saddle_node = end.and_then(|(sigma, second, smallest)| {
        let fold = folds
            .iter()
            .filter_map(|c| at_second(&c.branch, second, Some(sigma)))
            .min_by(|a, b| {
                (a.parameter - sigma)
                    .abs()
                    .total_cmp(&(b.parameter - sigma).abs())
            })?;
        Some(SaddleNodeCheck {
            second,
            homoclinic: sigma,
            fold: fold.parameter,
            smallest_eigenvalue: smallest,
        })
    });
    let started = Instant::now();
    let from_bogdanov_takens = folds.iter().find_map(|fold| {
        let bt = fold
            .branch
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::BT)?;
        let mut p = base.to_vec();
        for (k, name) in free.iter().zip([spec.free, SECOND]) {
            p[*k] = bt.parameters.as_ref()?.get(name)?;
        }
        let settings = plane_settings(spec, HOMOCLINIC_STEPS, vec![check.clone()]);
        // The family's period bound is the engine's, relative to the Hopf period (near BT
        // the Hopf period is long, and the run's bound would end the family too early).
        let mesh = CycleSettings {
            ntst: HOMOCLINIC_NTST,
            max_period: f64::INFINITY,
            ..cycle_settings()
        };
        let branch = continue_homoclinic_from_bogdanov_takens(
            problem,
            &p,
            free,
            &bt.x,
            &settings,
            &mesh,
            SECOND_RANGE,
        )
        .ok()?;
        Some(PlaneCurve {
            kind: PlaneKind::Homoclinic,
            from: bt.label.clone(),
            file: fold
                .file
                .replace("-fold-F.json", &format!("-{}-homoclinic-F.json", bt.label)),
            branch,
            seconds: started.elapsed().as_secs_f64(),
        })
    });
    let two_starts = from_bogdanov_takens.as_ref().and_then(|bt| {
        let a = at_second(&homoclinic.branch, CHECK_SECOND, None)?;
        let b = at_second(&bt.branch, CHECK_SECOND, Some(a.parameter))?;
        Some((a.parameter, b.parameter))
    });
    Some(TwoParameter {
        second_value,
        homoclinic,
        hopf,
        folds,
        family_end,
        second_family,
        saddle_node,
        coarse,
        from_bogdanov_takens,
        two_starts,
    })
}

/// The second parameter of a point's parameters.
fn second_of(parameters: Option<&continuation::NamedValues>) -> Option<f64> {
    parameters?.get(SECOND)
}

/// Where the homoclinic curve ends because its saddle loses hyperbolicity: the first and
/// second parameters and the saddle's eigenvalue of smallest modulus at that end's last
/// point.
fn homoclinic_end(branch: &Branch) -> Option<(f64, f64, f64)> {
    let end = branch
        .termination
        .ends
        .iter()
        .find(|e| matches!(e.stop, Stop::SaddleNotHyperbolic { .. }))?;
    let point = match end.side {
        continuation::termination::Side::Backward => branch.points.first()?,
        continuation::termination::Side::Forward => branch.points.last()?,
    };
    let smallest = point
        .eigenvalues
        .iter()
        .map(|l| l[0].hypot(l[1]))
        .fold(f64::INFINITY, f64::min);
    Some((
        point.parameter,
        second_of(point.parameters.as_ref())?,
        smallest,
    ))
}

/// The check at [`CHECK_SECOND`]: the Hopf curve's point there nearest the homoclinic
/// curve's, the cycle family from it at that `F`, and where it ends.
fn second_family_check(
    problem: &dyn DynProblem,
    base: &[f64],
    free: [usize; 2],
    spec: &RunSpec,
    homoclinic: &Branch,
    hopf: &PlaneCurve,
) -> Option<EndCheck> {
    let h = at_second(homoclinic, CHECK_SECOND, None)?;
    // The Hopf points (a critical pair +-i omega, not a neutral saddle) at F = CHECK_SECOND.
    let point = hopf
        .branch
        .special_points
        .iter()
        .filter(|s| {
            s.kind == SpecialKind::UZ && second_of(s.parameters.as_ref()) == Some(CHECK_SECOND)
        })
        .filter_map(|s| Some((s, critical_frequency(&s.eigenvalues)?)))
        .min_by(|a, b| {
            (a.0.parameter - h.parameter)
                .abs()
                .total_cmp(&(b.0.parameter - h.parameter).abs())
        })?;
    let (s, frequency) = point;
    let mut p = base.to_vec();
    p[free[0]] = s.parameter;
    p[free[1]] = CHECK_SECOND;
    let settings = Settings {
        param_min: spec.min,
        param_max: spec.max,
        ..Settings::default()
    };
    let hopf_point = HopfPoint {
        x: s.x.clone(),
        parameter: s.parameter,
        frequency,
    };
    let family = continue_cycles(
        problem,
        &p,
        free[0],
        &hopf_point,
        &settings,
        &cycle_settings(),
    )
    .ok()?;
    let last = family.points.last()?;
    Some(EndCheck {
        second: CHECK_SECOND,
        homoclinic: h.parameter,
        family_end: last.parameter,
        period: last.period?,
        hopf: s.parameter,
        cycles: family.points.len(),
    })
}

/// The frequency `omega` of a critical pair `+-i omega` of a Hopf curve's point (real part
/// zero to 1e-8 relative to the largest eigenvalue); `None` at a neutral saddle of the same
/// curve (a real pair `+-lambda`).
pub fn critical_frequency(eigenvalues: &[[f64; 2]]) -> Option<f64> {
    let scale = eigenvalues
        .iter()
        .fold(1.0f64, |m, l| m.max(l[0].hypot(l[1])));
    eigenvalues
        .iter()
        .find(|l| l[0].abs() <= 1e-8 * scale && l[1] > 0.0)
        .map(|l| l[1])
}
