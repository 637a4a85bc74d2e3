//! The 1-D Bratu problem at several grid sizes: its discrete folds against AUTO-07p's
//! values, their convergence to the continuum fold with order 2, the sparse path against
//! the dense one on a whole branch (points, folds, eigenvalues and stability), and the
//! sparse path's eigenvalues at lambda = 0 against the discrete Laplacian's closed form.

use continuation::{
    continue_branch, Branch, LinearAlgebra, Problem, Settings, SpecialKind, StopAt,
};
use samples::Bratu1d;

/// The fold of the continuum problem, `lambda* = 3.513830719125161`.
const CONTINUUM_FOLD: f64 = 3.513830719125161;

fn branch(n: usize, linear_algebra: LinearAlgebra, settings: Settings) -> Branch {
    let problem = Bratu1d::new(n);
    let info = Problem::info(&problem);
    let settings = Settings {
        ds: 0.1,
        linear_algebra,
        ..settings
    };
    continue_branch(&problem, &[0.0], 0, &info.start, &settings).unwrap()
}

fn first_fold(n: usize, linear_algebra: LinearAlgebra) -> f64 {
    let settings = Settings {
        param_max: 4.0,
        stop_at: vec!["LP".parse::<StopAt>().unwrap()],
        ..Settings::default()
    };
    let b = branch(n, linear_algebra, settings);
    let folds: Vec<_> = b.special_points_of(SpecialKind::LP).collect();
    assert_eq!(folds.len(), 1, "n = {n}: {:?}", b.termination);
    folds[0].parameter
}

#[test]
fn discrete_folds_match_auto_and_converge_with_order_two() {
    // AUTO-07p's folds of the same discretisation (3-point stencil, h = 1/(n+1)).
    let reference = [(50, 3.5131277926), (100, 3.5136515063), (200, 3.5137854700)];
    let mut errors = Vec::new();
    for (n, auto) in reference {
        for linear_algebra in [LinearAlgebra::Dense, LinearAlgebra::Sparse] {
            let fold = first_fold(n, linear_algebra);
            assert!(
                (fold - auto).abs() < 1e-9,
                "n = {n} ({linear_algebra:?}): fold {fold} vs AUTO {auto}"
            );
            if linear_algebra == LinearAlgebra::Dense {
                errors.push((1.0 / (n as f64 + 1.0), CONTINUUM_FOLD - fold));
            }
        }
    }
    // The order measured between successive grids, from the computed folds only.
    for pair in errors.windows(2) {
        let ((h1, e1), (h2, e2)) = (pair[0], pair[1]);
        let order = (e1 / e2).ln() / (h1 / h2).ln();
        assert!(
            (order - 2.0).abs() < 0.02,
            "order {order} from h = {h1} to {h2}"
        );
    }
}

#[test]
fn sparse_and_dense_paths_agree_on_the_whole_branch() {
    let n = 200;
    // Up to the fold and back along the upper branch until max u = 6.
    let settings = Settings {
        param_max: 4.0,
        state_bound: 6.0,
        ..Settings::default()
    };
    let dense = branch(n, LinearAlgebra::Dense, settings.clone());
    let sparse = branch(n, LinearAlgebra::Sparse, settings);
    assert_eq!(dense.termination, sparse.termination);
    assert_eq!(dense.points.len(), sparse.points.len());
    assert!(dense.points.len() > 10);
    let mut largest = 0.0f64;
    let mut largest_eigenvalue = 0.0f64;
    for (d, s) in dense.points.iter().zip(&sparse.points) {
        largest = largest.max((d.parameter - s.parameter).abs());
        for (a, b) in d.x.iter().zip(&s.x) {
            largest = largest.max((a - b).abs());
        }
        // The dense path has all n eigenvalues; the sparse path's few (nearest the
        // imaginary axis) are the dense path's leading ones, by decreasing real part.
        assert!(!d.stability_unknown && d.eigenvalues.len() == n);
        assert!(!s.stability_unknown && s.eigenvalues.len() >= 6);
        for (a, b) in s.eigenvalues.iter().zip(&d.eigenvalues) {
            largest_eigenvalue = largest_eigenvalue
                .max((a[0] - b[0]).abs())
                .max((a[1] - b[1]).abs());
        }
        assert_eq!(
            (s.stable, s.unstable),
            (d.stable, d.unstable),
            "point {}",
            d.index
        );
    }
    assert!(largest < 1e-10, "largest difference {largest:e}");
    assert!(
        largest_eigenvalue < 1e-10,
        "largest eigenvalue difference {largest_eigenvalue:e}"
    );
    // The lower branch is stable, the upper one has one unstable eigenvalue.
    for b in [&dense, &sparse] {
        let fold = b.special_points_of(SpecialKind::LP).next().unwrap().index;
        assert!(b.points[..=fold]
            .iter()
            .all(|p| p.stable && p.unstable == 0));
        assert!(b.points[fold + 1..].iter().all(|p| p.unstable == 1));
    }
    let folds = |b: &Branch| -> Vec<f64> {
        b.special_points_of(SpecialKind::LP)
            .map(|s| s.parameter)
            .collect()
    };
    let (fd, fs) = (folds(&dense), folds(&sparse));
    assert_eq!(fd.len(), 1);
    assert_eq!(fs.len(), 1);
    assert!((fd[0] - fs[0]).abs() < 1e-10, "{fd:?} vs {fs:?}");
}

#[test]
fn sparse_eigenvalues_at_lambda_zero_are_the_discrete_laplacians() {
    // At lambda = 0, f_x is the 3-point Laplacian times h^2 (the problem's scaling): its
    // eigenvalues are -4 sin^2(k pi h / 2), k = 1, ..., n.
    let n = 500;
    let settings = Settings {
        max_steps: 1,
        ..Settings::default()
    };
    let b = branch(n, LinearAlgebra::Sparse, settings);
    let start = &b.points[0];
    assert_eq!(start.parameter, 0.0);
    assert!(start.stable && start.eigenvalues.len() >= 6);
    let h = 1.0 / (n as f64 + 1.0);
    for (k, z) in start.eigenvalues.iter().enumerate() {
        let exact = -4.0
            * ((k + 1) as f64 * std::f64::consts::PI * h / 2.0)
                .sin()
                .powi(2);
        assert!(
            (z[0] - exact).abs() < 1e-10 * exact.abs() && z[1] == 0.0,
            "k = {}: {z:?} vs {exact}",
            k + 1
        );
    }
}
