//! The 1-D Brusselator's homogeneous state continued in `B` on the sparse path: its Hopf
//! points (with their frequencies), its Turing points (branch points) and the number of
//! unstable eigenvalues between them against the closed forms of linear stability, mode
//! by mode.

use continuation::{continue_branch, LinearAlgebra, Problem, Settings, SpecialKind};
use samples::Brusselator1d;

/// What linear stability of the homogeneous state predicts on `(b_min, b_max)`, mode by
/// mode (`kappa_k = 4 sin^2(k pi h / 2) / h^2` the discrete Laplacian's eigenvalues): the
/// Hopf points `(B, omega)` where a mode's trace vanishes with a positive determinant, the
/// Turing points `B` where its determinant vanishes, and the unstable count at `b`.
struct LinearStability {
    a: f64,
    dx: f64,
    dy: f64,
    kappa: Vec<f64>,
}

impl LinearStability {
    fn new(n: usize, p: &[f64]) -> Self {
        let h = 1.0 / (n as f64 + 1.0);
        let (a, dx, dy, l) = (p[0], p[2], p[3], p[4]);
        LinearStability {
            a,
            dx: dx / (l * l),
            dy: dy / (l * l),
            kappa: (1..=n)
                .map(|k| 4.0 * (k as f64 * std::f64::consts::PI * h / 2.0).sin().powi(2) / (h * h))
                .collect(),
        }
    }

    /// Trace and determinant of mode `k`'s Jacobian at `b`.
    fn trace_det(&self, kappa: f64, b: f64) -> (f64, f64) {
        let a2 = self.a * self.a;
        let (j11, j22) = (b - 1.0 - self.dx * kappa, -a2 - self.dy * kappa);
        (j11 + j22, j11 * j22 + b * a2)
    }

    fn hopf(&self, range: (f64, f64)) -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = self
            .kappa
            .iter()
            .map(|&k| 1.0 + self.a * self.a + (self.dx + self.dy) * k)
            .zip(&self.kappa)
            .filter(|(b, _)| *b > range.0 && *b < range.1)
            .filter_map(|(b, &k)| {
                let (_, det) = self.trace_det(k, b);
                (det > 0.0).then(|| (b, det.sqrt()))
            })
            .collect();
        points.sort_by(|x, y| x.0.total_cmp(&y.0));
        points
    }

    fn turing(&self, range: (f64, f64)) -> Vec<f64> {
        let a2 = self.a * self.a;
        let mut points: Vec<f64> = self
            .kappa
            .iter()
            .map(|&k| (1.0 + self.dx * k) * (a2 + self.dy * k) / (self.dy * k))
            .filter(|b| *b > range.0 && *b < range.1)
            .collect();
        points.sort_by(f64::total_cmp);
        points
    }

    fn unstable(&self, b: f64) -> usize {
        self.kappa
            .iter()
            .map(|&k| {
                let (trace, det) = self.trace_det(k, b);
                if det < 0.0 {
                    1
                } else if trace > 0.0 {
                    2
                } else {
                    0
                }
            })
            .sum()
    }
}

/// The sparse path at n = 60 (120 unknowns) and the dense one at n = 30, where the
/// bialternate product of the 1770 pair sums of eigenvalues leaves the floating-point
/// range (its sign and smallest factor then make the Hopf test).
#[test]
fn hopf_and_turing_points_of_the_homogeneous_state_match_linear_stability() {
    for (n, linear_algebra) in [(60, LinearAlgebra::Sparse), (30, LinearAlgebra::Dense)] {
        check_against_linear_stability(n, linear_algebra);
    }
}

fn check_against_linear_stability(n: usize, linear_algebra: LinearAlgebra) {
    let problem = Brusselator1d::new(n);
    let info = Problem::info(&problem);
    let p = info.default_parameters();
    let range = (1.0, 16.0);
    let settings = Settings {
        ds: 0.1,
        ds_max: 0.25,
        param_max: range.1,
        linear_algebra,
        ..Settings::default()
    };
    let branch = continue_branch(&problem, &p, 1, &info.start, &settings).unwrap();
    let theory = LinearStability::new(n, &p);
    let (hopf, turing) = (theory.hopf(range), theory.turing(range));
    // The closed forms put two Hopf points and a Turing point in the range.
    assert!(hopf.len() >= 2 && !turing.is_empty(), "{hopf:?} {turing:?}");

    let found: Vec<_> = branch.special_points_of(SpecialKind::H).collect();
    assert_eq!(
        found.len(),
        hopf.len(),
        "n = {n}: {:?}",
        branch.special_points
    );
    for (s, (b, omega)) in found.iter().zip(&hopf) {
        assert!(
            (s.parameter - b).abs() < 1e-8,
            "H at {} vs {b}",
            s.parameter
        );
        let frequency = s.frequency.unwrap();
        assert!((frequency - omega).abs() < 1e-8, "{frequency} vs {omega}");
    }
    let found: Vec<_> = branch.special_points_of(SpecialKind::BP).collect();
    assert_eq!(found.len(), turing.len(), "{:?}", branch.special_points);
    for (s, b) in found.iter().zip(&turing) {
        assert!(
            (s.parameter - b).abs() < 1e-8,
            "BP at {} vs {b}",
            s.parameter
        );
    }
    assert_eq!(branch.special_points_of(SpecialKind::LP).count(), 0);

    // Along the branch the state stays homogeneous, u = A, v = B / A, and the unstable
    // count is the closed form's.
    for point in &branch.points {
        let (a, b) = (p[0], point.parameter);
        for pair in point.x.chunks(2) {
            assert!((pair[0] - a).abs() < 1e-9 && (pair[1] - b / a).abs() < 1e-9);
        }
        assert!(!point.stability_unknown);
        assert_eq!(point.unstable, theory.unstable(b), "B = {b}");
    }
    assert_eq!(branch.points.last().unwrap().parameter, range.1);
}
