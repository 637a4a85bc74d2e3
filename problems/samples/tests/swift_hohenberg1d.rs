//! The 1-D Swift-Hohenberg equation's trivial state continued in `r` on the sparse path:
//! its branch points against the closed form `r = (1 - kappa_k)^2` of its linearisation.

use continuation::{continue_branch, LinearAlgebra, Problem, Settings, SpecialKind};
use samples::SwiftHohenberg1d;

#[test]
fn branch_points_of_the_trivial_state_match_the_linear_spectrum() {
    let n = 400;
    let problem = SwiftHohenberg1d::new(n);
    let info = Problem::info(&problem);
    let p = info.default_parameters();
    let r_max = 0.06;
    let settings = Settings {
        // Steps longer than the gap of 0.0013 between the branch points of modes 15 and
        // 17: the run must not step over both.
        ds: 0.01,
        ds_max: 0.01,
        param_max: r_max,
        linear_algebra: LinearAlgebra::Sparse,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &p, 0, &info.start, &settings).unwrap();
    let h = p[2] / (n as f64 + 1.0);
    let onset = |k: usize| {
        let kappa = 4.0
            * (k as f64 * std::f64::consts::PI * h / (2.0 * p[2]))
                .sin()
                .powi(2)
            / (h * h);
        (1.0 - kappa).powi(2)
    };
    let mut expected: Vec<f64> = (1..=n)
        .map(onset)
        .filter(|&r| r > p[0] && r < r_max)
        .collect();
    expected.sort_by(f64::total_cmp);
    // Modes 14 to 17 of the eight-wavelength domain (15 and 17 at r = 0.01491, 0.01619).
    assert_eq!(expected.len(), 4, "{expected:?}");
    let found: Vec<f64> = branch
        .special_points_of(SpecialKind::BP)
        .map(|s| s.parameter)
        .collect();
    assert_eq!(found.len(), expected.len(), "{found:?} vs {expected:?}");
    for (f, e) in found.iter().zip(&expected) {
        assert!((f - e).abs() < 1e-8, "BP at {f} vs {e}");
    }
    for point in &branch.points {
        assert!(point.x.iter().all(|u| u.abs() < 1e-12));
        let unstable = expected.iter().filter(|&&r| r < point.parameter).count();
        assert_eq!(point.unstable, unstable, "r = {}", point.parameter);
    }
}
