//! The 2-D Bratu problem on the sparse path: the discrete folds converge to the continuum
//! fold with order 2, and the sparse path agrees with the dense one.

use continuation::{
    continue_branch, Arclength, LinearAlgebra, Problem, Settings, SpecialKind, StopAt,
};
use samples::Bratu2d;

/// The continuum fold of `u_xx + u_yy + lambda e^u = 0` on the unit square (the
/// literature value, e.g. Mittelmann's and Chan & Keller's computations).
const CONTINUUM_FOLD: f64 = 6.80812442;

fn first_fold(n: usize, linear_algebra: LinearAlgebra) -> f64 {
    fold_and_steps(n, linear_algebra, Arclength::Euclidean).0
}

/// The first fold on the `n x n` grid and the number of points up to it.
fn fold_and_steps(n: usize, linear_algebra: LinearAlgebra, arclength: Arclength) -> (f64, usize) {
    let problem = Bratu2d::new(n);
    let settings = Settings {
        ds: 0.2,
        param_max: 8.0,
        stop_at: vec!["LP".parse::<StopAt>().unwrap()],
        linear_algebra,
        arclength,
        ..Settings::default()
    };
    let info = Problem::info(&problem);
    let b = continue_branch(&problem, &[0.0], 0, &info.start, &settings).unwrap();
    let folds: Vec<_> = b.special_points_of(SpecialKind::LP).collect();
    assert_eq!(folds.len(), 1, "n = {n}: {:?}", b.termination);
    // Below the fold the branch is stable; the fold's eigenvalue nearest 0 is 0.
    assert!(b.points.iter().all(|p| p.stable && p.unstable == 0));
    (folds[0].parameter, b.points.len())
}

#[test]
fn the_rms_arclength_finds_the_same_folds_in_steps_that_do_not_grow_with_the_grid() {
    let runs: Vec<_> = [15, 63]
        .iter()
        .map(|&n| {
            let euclidean = fold_and_steps(n, LinearAlgebra::Sparse, Arclength::Euclidean);
            let rms = fold_and_steps(n, LinearAlgebra::Sparse, Arclength::Rms);
            assert!(
                (euclidean.0 - rms.0).abs() < 1e-10,
                "n = {n}: {euclidean:?} vs {rms:?}"
            );
            (euclidean.1, rms.1)
        })
        .collect();
    eprintln!("points to the fold (euclidean, rms) at n = 15, 63: {runs:?}");
    let [(e15, r15), (e63, r63)] = runs[..] else {
        unreachable!()
    };
    // The Euclidean norm of the state grows like n, and the step count with it; the rms
    // norm's does not.
    assert!(e63 > 2 * e15, "{runs:?}");
    assert!(r63.abs_diff(r15) <= r15 / 5, "{runs:?}");
}

#[test]
fn discrete_folds_converge_to_the_continuum_fold_with_order_two() {
    // h = 1/16, 1/32, 1/64: each grid halves the spacing.
    let folds: Vec<(f64, f64)> = [15, 31, 63]
        .iter()
        .map(|&n| (1.0 / (n as f64 + 1.0), first_fold(n, LinearAlgebra::Sparse)))
        .collect();
    eprintln!("2-D Bratu folds (h, lambda): {folds:?}");
    for pair in folds.windows(2) {
        let ((h1, f1), (h2, f2)) = (pair[0], pair[1]);
        let order = ((CONTINUUM_FOLD - f1) / (CONTINUUM_FOLD - f2)).ln() / (h1 / h2).ln();
        assert!(
            (order - 2.0).abs() < 0.05,
            "order {order} from h = {h1} to {h2}"
        );
    }
    // The order from the computed folds alone (no continuum value): Richardson's ratio.
    let (f1, f2, f3) = (folds[0].1, folds[1].1, folds[2].1);
    let order = ((f2 - f1) / (f3 - f2)).log2();
    assert!((order - 2.0).abs() < 0.05, "self-convergence order {order}");
}

#[test]
fn sparse_and_dense_paths_find_the_same_fold() {
    let n = 12;
    let (dense, sparse) = (
        first_fold(n, LinearAlgebra::Dense),
        first_fold(n, LinearAlgebra::Sparse),
    );
    assert!((dense - sparse).abs() < 1e-10, "{dense} vs {sparse}");
}
