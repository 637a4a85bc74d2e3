//! The homoclinic orbit that ends the 1:3 primary cycle family, continued in (sigma1, F):
//! with the mesh adapted along the curve, 20 mesh intervals place the neutral saddle-focus
//! at the far end (F near 7.16) where 60 do, to 1e-4 in sigma1 and F. On the mesh adapted
//! at the start and then kept, 20 intervals were off by 1.4 in sigma1 there.

use continuation::cycles::CycleSettings;
use continuation::{continue_homoclinic, Direction, DynProblem, LongPeriodCycle, Settings};
use halfcar::reproduce::search::{problem_of, search, SeedDensity};
use halfcar::reproduce::{cycles, thesis};

#[test]
fn the_far_neutral_saddle_focus_is_mesh_independent_with_the_adapted_mesh() {
    let spec = thesis::figures()[1].runs[0].clone();
    assert_eq!(spec.id, "halfcar-1to3-primary-sigma1");
    let found = search(&spec, SeedDensity::Reduced).unwrap();
    let (families, _) = cycles::trace_families(&spec, &found.curves).unwrap();
    let family = families
        .iter()
        .find(|f| f.branch.termination.approaches_homoclinic())
        .expect("the family from H1 of curve 2 ends at a homoclinic orbit");
    let last = family.branch.points.last().unwrap();
    let start = LongPeriodCycle {
        profile: last.profile.clone().unwrap(),
        period: last.period.unwrap(),
        parameter: last.parameter,
    };
    let (problem, base, free) = problem_of(&spec).unwrap();
    let second = problem.info().parameter_index("F").unwrap();
    let settings = Settings {
        max_steps: 150,
        direction: Direction::Forward,
        ..Settings::default()
    };
    let nss = |ntst: usize| {
        let mesh = CycleSettings {
            ntst,
            ..CycleSettings::default()
        };
        let curve = continue_homoclinic(
            &problem,
            &base,
            [free, second],
            &start,
            &settings,
            &mesh,
            (0.0, 10.0),
        )
        .unwrap();
        let sp = curve
            .special_points
            .iter()
            .find(|s| s.kind.is_neutral_saddle())
            .unwrap_or_else(|| panic!("no NSS on {ntst} intervals: {:?}", curve.termination));
        let f = sp.parameters.as_ref().unwrap().get("F").unwrap();
        (sp.parameter, f)
    };
    let (coarse, fine) = (nss(20), nss(60));
    assert!(fine.1 > 7.0, "{fine:?}");
    assert!(
        (coarse.0 - fine.0).abs() < 1e-4 && (coarse.1 - fine.1).abs() < 1e-4,
        "{coarse:?} against {fine:?}"
    );
}
