use crate::api::{Equilibria, FromPoint};
use crate::branch::SpecialKind;
use crate::problem::{Problem, ProblemInfo, Scalar};
use crate::settings::{Direction, Settings};
use crate::termination::Stop;

use super::{continue_homoclinic, LongPeriodCycle};
use crate::cycles::CycleSettings;

/// `x' = y, y' = x - x^2 + y (a - b^2 + b H)` with `H = y^2/2 - x^2/2 + x^3/3`, and the
/// decoupled `z1' = (0.2 - b) z1`, `z2' = z2 / 2`. Along the flow `H' = y^2 (a - b^2 + b H)`,
/// so the level `H = 0`, the loop `x = 3/2 sech^2(t/2)` homoclinic to the origin, is
/// invariant exactly where `a = b^2`: the homoclinic curve. The origin's eigenvalues there
/// are `+-1` and `0.2 - b`, `1/2`: the saddle quantity is `1/2 + (0.2 - b)` while `0.2 - b
/// > -1`, zero at the neutral saddle `b = 0.7`. The levels `H = h in (-1/6, 0)` are the
/// cycles at `a = b^2 - b h`, born at the Hopf point `a = b^2 + b/6` of `(1, 0, 0, 0)`.
struct Loop(ProblemInfo);

impl Problem for Loop {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        let h = v * v * 0.5 - u * u * 0.5 + u * u * u * (1.0 / 3.0);
        f[0] = v;
        f[1] = u - u * u + v * (p[0] - p[1] * p[1] + p[1] * h);
        f[2] = (S::from(0.2) - p[1]) * x[2];
        f[3] = x[3] * 0.5;
    }
}

fn problem() -> Loop {
    Loop(
        ProblemInfo::builder("loop")
            .variable("x", 1.0)
            .variable("y", 0.0)
            .variable("z1", 0.0)
            .variable("z2", 0.0)
            .parameter("a", 0.45, "")
            .parameter("b", 0.5, "")
            .build()
            .unwrap(),
    )
}

/// The last cycle of the family from the Hopf point of `(1, 0, 0, 0)` in `a` at `b = 0.5`.
fn long_period_cycle(problem: &Loop) -> LongPeriodCycle {
    let equilibria = Equilibria::new(problem, "a")
        .bounds(0.1, 0.6)
        .direction(Direction::Both)
        .run()
        .unwrap();
    let cycles = FromPoint::new(problem, &equilibria, "H1")
        .bounds(0.1, 0.6)
        .max_steps(300)
        .cycles()
        .unwrap();
    let last = cycles.points.last().unwrap().clone();
    LongPeriodCycle {
        profile: last.profile.unwrap(),
        period: last.period.unwrap(),
        parameter: last.parameter,
    }
}

#[test]
fn the_homoclinic_curve_of_the_loop_is_a_equal_to_b_squared_with_a_neutral_saddle_at_b_0_7() {
    let problem = problem();
    let start = long_period_cycle(&problem);
    assert!(start.period > 30.0, "period {}", start.period);
    let settings = Settings {
        param_min: 0.0,
        param_max: 1.0,
        direction: Direction::Both,
        max_steps: 200,
        ..Settings::default()
    };
    let cycle = CycleSettings {
        ntst: 40,
        ..CycleSettings::default()
    };
    let params = [start.parameter, 0.5];
    let curve = continue_homoclinic(
        &problem,
        &params,
        [0, 1],
        &start,
        &settings,
        &cycle,
        (0.3, 0.9),
    )
    .unwrap();
    assert_eq!(curve.kind, Some(crate::branch::BranchKind::Homoclinic));
    let both: Vec<(f64, f64)> = curve
        .points
        .iter()
        .map(|p| {
            let v = p.parameters.as_ref().unwrap();
            (v.get("a").unwrap(), v.get("b").unwrap())
        })
        .collect();
    assert!(
        both.len() > 10,
        "{} points: {:?}",
        both.len(),
        curve.termination
    );
    let (lo, hi) = both
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    assert!(
        lo < 0.3001 && hi > 0.8999,
        "b from {lo} to {hi}: {:?}",
        curve.termination
    );
    for &(a, b) in &both {
        assert!((a - b * b).abs() < 1e-9, "a {a}, b {b}: {}", a - b * b);
    }
    // The orbit lies on the level H = 0 and passes through x = 3/2, the loop's far end.
    for point in curve.points.iter().filter(|p| p.profile.is_some()) {
        let profile = point.profile.as_ref().unwrap();
        let mut far = 0.0f64;
        for x in &profile.x {
            let h = x[1] * x[1] / 2.0 - x[0] * x[0] / 2.0 + x[0].powi(3) / 3.0;
            assert!(h.abs() < 1e-7, "H = {h} at {x:?}");
            assert!(x[2].abs() < 1e-12 && x[3].abs() < 1e-12, "{x:?}");
            far = far.max(x[0]);
        }
        assert!((far - 1.5).abs() < 1e-3, "max x {far}");
        assert!(
            point.x.iter().all(|v| v.abs() < 1e-10),
            "saddle {:?}",
            point.x
        );
    }
    let nss: Vec<_> = curve
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::NSS)
        .collect();
    assert_eq!(nss.len(), 1, "{:?}", curve.special_points);
    let at = nss[0].parameters.as_ref().unwrap();
    assert!((at.get("b").unwrap() - 0.7).abs() < 1e-9, "{at:?}");
    assert!((at.get("a").unwrap() - 0.49).abs() < 1e-9, "{at:?}");
    let stops: Vec<&Stop> = curve.termination.ends.iter().map(|e| &e.stop).collect();
    assert!(
        stops
            .iter()
            .all(|s| matches!(s, Stop::SecondParameterBound { .. })),
        "{stops:?}"
    );
}

#[test]
fn the_loop_curve_ends_at_the_saddle_node_homoclinic_point_where_z1_loses_its_stability() {
    // At b = 0.2 the origin's eigenvalue 0.2 - b of z1 passes through zero.
    let problem = problem();
    let start = long_period_cycle(&problem);
    let settings = Settings {
        param_min: 0.0,
        param_max: 1.0,
        direction: Direction::Backward,
        max_steps: 200,
        ..Settings::default()
    };
    let cycle = CycleSettings {
        ntst: 40,
        ..CycleSettings::default()
    };
    let params = [start.parameter, 0.5];
    let curve = continue_homoclinic(
        &problem,
        &params,
        [0, 1],
        &start,
        &settings,
        &cycle,
        (0.0, 0.9),
    )
    .unwrap();
    let stops: Vec<&Stop> = curve.termination.ends.iter().map(|e| &e.stop).collect();
    assert!(
        matches!(stops[..], [Stop::SaddleNotHyperbolic { .. }]),
        "{stops:?}"
    );
    let snh: Vec<_> = curve
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::SNH)
        .collect();
    assert_eq!(snh.len(), 1, "{:?}", curve.special_points);
    let at = snh[0].parameters.as_ref().unwrap();
    let b = at.get("b").unwrap();
    assert!((b - 0.2).abs() < 1e-8, "{at:?}");
    assert!((at.get("a").unwrap() - b * b).abs() < 1e-9, "{at:?}");
    let last = curve.points.last().unwrap().parameters.as_ref().unwrap();
    assert!((last.get("b").unwrap() - b).abs() < 1e-12, "{last:?}");
}

/// Bogdanov-Takens normal form `x' = y, y' = beta1 + beta2 x + x^2 - x y` (Kuznetsov,
/// Elements, section 8.4, `s = -1`): the BT point at `beta = 0`, `x = 0`; the Hopf curve
/// `beta1 = 0, beta2 < 0`; the homoclinic curve `beta1 = -(6/25) beta2^2 + o(beta2^2)`.
struct BogdanovTakens(ProblemInfo);

impl Problem for BogdanovTakens {
    fn info(&self) -> &ProblemInfo {
        &self.0
    }
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        let (u, v) = (x[0], x[1]);
        f[0] = v;
        f[1] = p[0] + p[1] * u + u * u - u * v;
    }
}

/// From the BT point (reached through the cycles of a nearby Hopf point) the homoclinic
/// curve is `beta1 / beta2^2 -> -6/25` as `beta2 -> 0-`: measured at four values of `beta2`
/// halving towards BT, the difference from -6/25 halves with them (order 1: the next term is
/// `beta2^3`).
#[test]
fn the_homoclinic_curve_from_a_bogdanov_takens_point_follows_beta1_minus_6_25_beta2_squared() {
    let problem = BogdanovTakens(
        ProblemInfo::builder("bogdanov-takens")
            .variable("x", 0.0)
            .variable("y", 0.0)
            .parameter("beta1", 0.0, "")
            .parameter("beta2", 0.0, "")
            .build()
            .unwrap(),
    );
    let values = [-0.1, -0.05, -0.025, -0.0125];
    let settings = Settings {
        param_min: -1.0,
        param_max: 1.0,
        direction: Direction::Both,
        max_steps: 300,
        at: values
            .iter()
            .map(|&value| crate::settings::ParameterValue {
                parameter: "beta2".into(),
                value,
            })
            .collect(),
        ..Settings::default()
    };
    let cycle = CycleSettings {
        ntst: 40,
        ..CycleSettings::default()
    };
    let curve = super::continue_homoclinic_from_bogdanov_takens(
        &problem,
        &[0.0, 0.0],
        [0, 1],
        &[0.0, 0.0],
        &settings,
        &cycle,
        (-0.2, 0.0),
    )
    .unwrap();
    let differences: Vec<f64> = values
        .iter()
        .map(|&b2| {
            let sp = curve
                .special_points
                .iter()
                .find(|s| {
                    s.kind == SpecialKind::UZ
                        && s.parameters.as_ref().unwrap().get("beta2") == Some(b2)
                })
                .unwrap_or_else(|| {
                    panic!("no point at beta2 = {b2}: {}", curve.termination.reason)
                });
            sp.parameter / (b2 * b2) + 6.0 / 25.0
        })
        .collect();
    for w in differences.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((0.9..=1.1).contains(&order), "{differences:?}");
    }
    assert!(differences[3].abs() < 1e-3, "{differences:?}");
}
