//! Branches of equilibria of large sparse systems as a curve kind of the
//! [tracer](crate::tracer): the pseudo-arclength corrector and the tangent on the sparse
//! bordered Jacobian ([`SparseKernel`]: block elimination on the LU of `f_x`), stability
//! from the eigenvalues of `f_x` nearest the imaginary axis
//! ([`ShiftedJacobian`](crate::sparse_spectrum::ShiftedJacobian): shift-and-invert
//! Arnoldi on the same LU), folds from the sign
//! change of the tangent's parameter component (no determinant), Hopf points from a
//! complex pair of those eigenvalues crossing the imaginary axis, and branch points from a
//! real one crossing zero where the tangent's parameter component keeps its sign.
//!
//! The branch-point test is the sign of the bordered Jacobian's determinant without the
//! determinant: along the branch `f_x x' + f_lambda lambda' = 0`, so for a unit tangent
//! `det [[f_x, f_lambda], [x'^T, lambda']] = det f_x / lambda'`, and `det f_x` has the sign
//! `(-1)^r`, `r` the number of positive real eigenvalues (complex pairs contribute
//! `|z|^2 > 0`). The test is `(-1)^r sign(lambda')` times the smallest `|z|` of the real
//! eigenvalues found: it changes sign where a real eigenvalue crosses zero at no fold.
//!
//! The count of unstable eigenvalues is kept consistent along the branch: when it changes
//! over a step, the window of eigenvalues at the new point is widened until a wider window
//! confirms the new count (an eigenvalue may have entered or left the window unseen), up to
//! [`MAX_WIDENINGS`] times. A point whose eigenvalues did not converge is recorded with
//! `stability_unknown: true`.
//!
//! What this path does not compute yet: fold and Hopf normal forms, the branch
//! directions at a branch point (switching needs the dense path). Folds
//! are located by Brent's method on the tangent's parameter component, not refined on the
//! minimally augmented system.

use nalgebra::Complex;

use crate::branch::{complex_pairs, Branch, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::linalg::sort_eigenvalues;
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::sparse_kernel::SparseKernel;
use crate::sparse_spectrum::Spectrum;
use crate::sparsity::Pattern;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

/// Newton iterations allowed when converging onto the branch from the start guess.
const START_ITERATIONS: usize = 50;

/// Test functions, in the order of [`CurveSystem::test_value`].
const FOLD: usize = 0;
const HOPF: usize = 1;
const BRANCH_POINT: usize = 2;

/// How many times the window of eigenvalues is doubled at one point to confirm a change
/// of the unstable count.
pub(crate) const MAX_WIDENINGS: usize = 3;

/// Largest real part, relative to `1 + |z|`, of the pair at a located Hopf point; largest
/// `|z|` of the real eigenvalue at a located branch point, relative to the largest `|z|`
/// found there.
const ON_AXIS: f64 = 1e-6;

/// A corrected point `y = (x, lambda)` with its unit tangent and, where computed, the
/// eigenvalues of `f_x` nearest the imaginary axis.
#[derive(Clone, Debug)]
pub(crate) struct SparsePoint {
    y: Vec<f64>,
    tangent: Vec<f64>,
    spectrum: Option<Spectrum>,
}

impl SparsePoint {
    /// The Hopf test: the smallest `|re|` of the complex eigenvalues found, with the sign
    /// `(-1)^u`, `u` the number of those pairs in the right half-plane (`None` without
    /// complex eigenvalues or without spectrum). It is continuous and changes sign where a
    /// pair crosses the imaginary axis; it jumps (and may change sign) where a pair enters
    /// or leaves the window, which [`SparseEquilibria::hopf_point`] tells apart.
    fn hopf_test(&self) -> Option<f64> {
        let spectrum = self.spectrum.as_ref()?;
        let nearest = spectrum
            .eigenvalues
            .iter()
            .filter(|z| is_complex(z))
            .map(|z| z.re.abs())
            .reduce(f64::min)?;
        let pairs = complex_unstable(spectrum) / 2;
        let sign = if pairs % 2 == 0 { 1.0 } else { -1.0 };
        Some(sign * nearest)
    }

    /// The branch-point test (module docs): `(-1)^r sign(lambda')` times the smallest `|z|`
    /// of the real eigenvalues found, `r` the number of positive real eigenvalues; `None`
    /// without real eigenvalues or without spectrum.
    fn branch_point_test(&self) -> Option<f64> {
        let spectrum = self.spectrum.as_ref()?;
        let nearest = spectrum
            .eigenvalues
            .iter()
            .filter(|z| !is_complex(z))
            .map(|z| z.re.abs())
            .reduce(f64::min)?;
        let lambda_slope = self.tangent[self.tangent.len() - 1];
        let odd = real_unstable(spectrum) % 2 == 1;
        let sign = if odd != (lambda_slope < 0.0) {
            -1.0
        } else {
            1.0
        };
        Some(sign * nearest)
    }
}

/// Whether an eigenvalue is one of a complex pair (the dense path's threshold).
fn is_complex(z: &Complex<f64>) -> bool {
    z.im.abs() > 1e-8 * (1.0 + z.norm())
}

/// Complex eigenvalues with a positive real part among those found.
fn complex_unstable(spectrum: &Spectrum) -> usize {
    spectrum
        .eigenvalues
        .iter()
        .filter(|z| is_complex(z) && z.re > 0.0)
        .count()
}

/// Real eigenvalues with a positive real part among those found: with the unstable count
/// kept consistent, the number of positive real eigenvalues (complex ones come in pairs).
fn real_unstable(spectrum: &Spectrum) -> usize {
    spectrum.unstable() - complex_unstable(spectrum)
}

/// A located special point: a fold, a Hopf point, a branch point or a user point.
#[derive(Clone, Debug)]
pub(crate) struct SparseSpecial {
    kind: SpecialKind,
    y: Vec<f64>,
    residual: f64,
    eigenvalues: Vec<Complex<f64>>,
    frequency: Option<f64>,
}

/// Equilibria `f(x, lambda) = 0` of a problem with a sparse `f_x`.
struct SparseEquilibria<'a, P: ?Sized> {
    eval: Evaluator<'a, P>,
    kernel: SparseKernel,
    settings: Settings,
}

impl<P: DynProblem + ?Sized> SparseEquilibria<'_, P> {
    fn n(&self) -> usize {
        self.eval.dim()
    }

    /// The point `y` with its tangent oriented along `reference` and, when `window` is
    /// given, the eigenvalues of `f_x` in a window of at least that many.
    fn analysed(
        &mut self,
        y: Vec<f64>,
        reference: &[f64],
        window: Option<usize>,
    ) -> Option<SparsePoint> {
        let tangent = self.kernel.tangent(&mut self.eval, &y, reference)?;
        let spectrum = window.and_then(|w| self.spectrum(&y, w));
        Some(SparsePoint {
            y,
            tangent,
            spectrum,
        })
    }

    /// The eigenvalues of `f_x` at `y` nearest the imaginary axis, at least `window` of
    /// them; `None` when Arnoldi fails (the point's stability is then unknown).
    fn spectrum(&mut self, y: &[f64], window: usize) -> Option<Spectrum> {
        self.kernel.spectrum(&mut self.eval, y, window).ok()
    }

    /// The window of eigenvalues a step from `from` starts with: `from`'s (it only grows
    /// along a branch), or the setting.
    fn window(&self, from: &SparsePoint) -> usize {
        from.spectrum
            .as_ref()
            .map_or(self.settings.eigenvalues, |s| s.window)
    }

    /// `next`'s spectrum checked where its unstable count differs from `from`'s: an
    /// eigenvalue may have entered or left the window unseen. The window is doubled (up
    /// to [`MAX_WIDENINGS`] times) until a wider window confirms the count; the widest
    /// spectrum computed is kept, so the window only grows along the branch.
    fn consistent(&mut self, from: &SparsePoint, next: &mut SparsePoint) {
        let Some(before) = from.spectrum.as_ref().map(Spectrum::unstable) else {
            return;
        };
        let n = self.n();
        for _ in 0..MAX_WIDENINGS {
            let Some(current) = &next.spectrum else {
                return;
            };
            if current.unstable() == before || current.window >= n {
                return;
            }
            let count = current.unstable();
            let Some(wider) = self.spectrum(&next.y, 2 * current.window) else {
                return;
            };
            let confirmed = wider.unstable() == count;
            next.spectrum = Some(wider);
            if confirmed {
                return;
            }
        }
    }

    /// Newton from the start guess at the start parameter (the corrector with the border
    /// `e_lambda` and step zero), oriented so that the parameter increases.
    fn start(&mut self, x0: &[f64]) -> Result<SparsePoint, ContinuationError> {
        let n = self.n();
        let lambda0 = self.eval.parameters()[self.eval.free()];
        let y0: Vec<f64> = x0.iter().copied().chain([lambda0]).collect();
        let mut e_lambda = vec![0.0; n + 1];
        e_lambda[n] = 1.0;
        let settings = Settings {
            max_newton_iterations: self.settings.max_newton_iterations.max(START_ITERATIONS),
            ..self.settings.clone()
        };
        let Some((y, _)) = self
            .kernel
            .correct(&mut self.eval, &y0, &e_lambda, 0.0, &settings)
        else {
            let mut f = vec![0.0; n];
            self.eval.residual(&y0, &mut f);
            return Err(ContinuationError::StartNotConverged {
                iterations: settings.max_newton_iterations,
                residual: max_norm(&f),
            });
        };
        let window = Some(self.settings.eigenvalues);
        let start = self
            .analysed(y, &e_lambda, window)
            .ok_or(ContinuationError::SingularStart)?;
        Ok(if start.tangent[n] < 0.0 {
            self.reversed(&start)
        } else {
            start
        })
    }

    /// The Hopf point at a sign change of the Hopf test: where a complex pair crosses the
    /// imaginary axis, i.e. the ends of the step differ in their count of unstable complex
    /// eigenvalues and the located point has a pair on the axis (real part at most
    /// [`ON_AXIS`] relative to its modulus). `None` for a sign change from a pair entering
    /// or leaving the window (the test jumps there, and the located point has no pair on
    /// the axis), or an unlocated zero.
    fn hopf_point(&mut self, crossing: Crossing<SparsePoint>) -> Option<SparseSpecial> {
        let [before, after] = crossing.ends.each_ref().map(|p| p.spectrum.as_ref());
        if !crossing.located || complex_unstable(before?) == complex_unstable(after?) {
            return None;
        }
        let spectrum = crossing.point.spectrum?;
        let pair = spectrum
            .eigenvalues
            .iter()
            .filter(|z| is_complex(z) && z.im > 0.0)
            .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
            .filter(|z| z.re.abs() <= ON_AXIS * (1.0 + z.norm()))?;
        let y = crossing.point.y;
        Some(SparseSpecial {
            kind: SpecialKind::H,
            residual: self.residual(&y).max(pair.re.abs()),
            y,
            frequency: Some(pair.im),
            eigenvalues: spectrum.eigenvalues,
        })
    }

    /// The branch point at a sign change of the branch-point test: the ends of the step
    /// differ in their count of positive real eigenvalues and the located point has a
    /// real eigenvalue at zero (at most [`ON_AXIS`] times the largest `|z|` found). `None`
    /// for an unlocated zero, or a change of sign with no real eigenvalue crossing zero.
    fn branch_point(&mut self, crossing: Crossing<SparsePoint>) -> Option<SparseSpecial> {
        let [before, after] = crossing.ends.each_ref().map(|p| p.spectrum.as_ref());
        if !crossing.located || real_unstable(before?) == real_unstable(after?) {
            return None;
        }
        let spectrum = crossing.point.spectrum?;
        let scale = spectrum
            .eigenvalues
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        let zero = spectrum
            .eigenvalues
            .iter()
            .filter(|z| !is_complex(z))
            .map(|z| z.re.abs())
            .reduce(f64::min)
            .filter(|&re| re <= ON_AXIS * scale)?;
        let y = crossing.point.y;
        Some(SparseSpecial {
            kind: SpecialKind::BP,
            residual: self.residual(&y).max(zero),
            y,
            frequency: None,
            eigenvalues: spectrum.eigenvalues,
        })
    }

    fn residual(&mut self, y: &[f64]) -> f64 {
        let mut f = vec![0.0; self.n()];
        self.eval.residual(y, &mut f);
        max_norm(&f)
    }

    fn derived(&mut self, y: &[f64]) -> NamedValues {
        let info = self.eval.problem().info();
        let mut values = vec![0.0; info.derived.len()];
        self.eval.derived(y, &mut values);
        NamedValues::from_names(&info.derived, &values)
    }
}

impl<P: DynProblem + ?Sized> CurveSystem for SparseEquilibria<'_, P> {
    type Point = SparsePoint;
    type Special = SparseSpecial;

    fn unknowns<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        &point.y
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Self::Point) -> &'p mut [f64] {
        &mut point.y
    }

    fn state<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        &point.y[..self.n()]
    }

    fn step(
        &mut self,
        from: &Self::Point,
        ds: f64,
        detail: Detail,
    ) -> Option<(Self::Point, usize)> {
        let (y, iterations) =
            self.kernel
                .correct(&mut self.eval, &from.y, &from.tangent, ds, &self.settings)?;
        let window = matches!(
            detail,
            Detail::Full | Detail::Test(HOPF) | Detail::Test(BRANCH_POINT)
        )
        .then(|| self.window(from));
        let mut next = self.analysed(y, &from.tangent, window)?;
        if detail == Detail::Full {
            self.consistent(from, &mut next);
        }
        Some((next, iterations))
    }

    /// A step over which more than one real eigenvalue or more than one complex pair
    /// crosses the imaginary axis is retried smaller: two crossings in one step cancel in
    /// the sign of a test function (two branch points close together, as the
    /// Swift-Hohenberg modes on either side of the critical wavenumber).
    fn consistent_step(&self, from: &Self::Point, to: &Self::Point) -> bool {
        let (Some(a), Some(b)) = (&from.spectrum, &to.spectrum) else {
            return true;
        };
        real_unstable(a).abs_diff(real_unstable(b)) <= 1
            && complex_unstable(a).abs_diff(complex_unstable(b)) <= 2
    }

    fn tangent_cosine(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        self.kernel.inner(&a.tangent, &b.tangent)
    }

    fn distance(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        let d: Vec<f64> = a.y.iter().zip(&b.y).map(|(u, v)| u - v).collect();
        self.kernel.inner(&d, &d).sqrt()
    }

    fn reversed(&self, point: &Self::Point) -> Self::Point {
        SparsePoint {
            y: point.y.clone(),
            tangent: point.tangent.iter().map(|v| -v).collect(),
            spectrum: point.spectrum.clone(),
        }
    }

    fn limits(&self) -> Vec<Limit> {
        vec![Limit {
            component: self.n(),
            min: self.settings.param_min,
            max: self.settings.param_max,
            stop: |bound| Stop::ParameterBound {
                bound,
                first_of_two: false,
            },
        }]
    }

    fn test_count(&self) -> usize {
        3
    }

    fn test_value(&self, test: usize, point: &Self::Point) -> Option<f64> {
        let detect = &self.settings.detect;
        match test {
            FOLD => detect.fold.then(|| point.tangent[self.n()]),
            HOPF => point.hopf_test().filter(|_| detect.hopf),
            _ => point.branch_point_test().filter(|_| detect.branch_point),
        }
    }

    fn special(&mut self, crossing: Crossing<Self::Point>) -> Option<Self::Special> {
        match crossing.test {
            HOPF => return self.hopf_point(crossing),
            BRANCH_POINT => return self.branch_point(crossing),
            _ => {}
        }
        let window = self.window(&crossing.ends[0]);
        let y = crossing.point.y;
        let residual = self
            .residual(&y)
            .max(crossing.point.tangent[self.n()].abs());
        let eigenvalues = self
            .spectrum(&y, window)
            .map(|s| s.eigenvalues)
            .unwrap_or_default();
        Some(SparseSpecial {
            kind: SpecialKind::LP,
            y,
            residual,
            eigenvalues,
            frequency: None,
        })
    }

    fn special_detail(&self, test: usize) -> Detail {
        Detail::Test(test)
    }

    fn special_kind(&self, special: &Self::Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, point: Self::Point, residual: f64) -> Self::Special {
        SparseSpecial {
            kind: SpecialKind::UZ,
            y: point.y,
            residual,
            eigenvalues: point.spectrum.map(|s| s.eigenvalues).unwrap_or_default(),
            frequency: None,
        }
    }

    fn parameter_component(&self, _i: usize) -> usize {
        self.n()
    }

    fn event_names(&self) -> Vec<String> {
        self.eval.problem().events().to_vec()
    }

    fn event_values(&self, point: &Self::Point) -> Option<Vec<f64>> {
        Some(self.eval.event_values(&point.y))
    }

    fn header(&self) -> Header {
        let info = self.eval.problem().info();
        Header::new(
            info,
            self.eval.parameters(),
            &[self.eval.free()],
            info.derived.clone(),
            self.settings.to_json(),
        )
    }

    fn record(&mut self, point: &Self::Point, index: usize, _last: bool) -> Point {
        let n = self.n();
        let (stable, unstable, eigenvalues) = match &point.spectrum {
            Some(spectrum) => {
                let unstable = spectrum.unstable();
                (unstable == 0, unstable, sorted(&spectrum.eigenvalues))
            }
            None => (false, 0, Vec::new()),
        };
        Point {
            index,
            parameter: point.y[n],
            x: point.y[..n].to_vec(),
            derived: self.derived(&point.y),
            stable,
            unstable,
            eigenvalues,
            stability_unknown: point.spectrum.is_none(),
            ..Point::default()
        }
    }

    fn record_special(
        &mut self,
        special: &Self::Special,
        index: usize,
        label: String,
    ) -> SpecialPoint {
        let n = self.n();
        let at = (special.y[n], special.y[..n].to_vec());
        SpecialPoint {
            derived: self.derived(&special.y),
            eigenvalues: sorted(&special.eigenvalues),
            frequency: special.frequency,
            ..SpecialPoint::new(special.kind, label, index, at, special.residual)
        }
    }
}

/// Eigenvalues as `[re, im]` pairs by decreasing real part, as the dense path writes them.
fn sorted(eigenvalues: &[Complex<f64>]) -> Vec<[f64; 2]> {
    let mut ev = eigenvalues.to_vec();
    sort_eigenvalues(&mut ev);
    complex_pairs(&ev)
}

/// Traces the branch of equilibria through the start guess `start` at parameters
/// `params` (parameter `free` continued) on the sparse path, `f_x` of structure `pattern`.
/// Errors as [`continue_branch`](crate::continue_branch); the inputs are checked there.
pub(crate) fn run_sparse<P: DynProblem + ?Sized>(
    problem: &P,
    params: &[f64],
    free: usize,
    start: &[f64],
    pattern: Pattern,
    settings: &Settings,
) -> Result<Branch, ContinuationError> {
    let dim = pattern.dim() + 1;
    let kernel = SparseKernel::new(pattern, settings.arclength)
        .ok_or(ContinuationError::SparseAnalysis { dim })?;
    let mut sys = SparseEquilibria {
        eval: Evaluator::new(problem, params, free),
        kernel,
        settings: settings.clone(),
    };
    let start = sys.start(start)?;
    let run = trace(&mut sys, start, settings);
    Ok(assemble(&mut sys, run))
}

#[cfg(test)]
mod tests {
    use crate::branch::SpecialKind;
    use crate::problem::{Parameter, Problem, ProblemInfo, Scalar};
    use crate::settings::{LinearAlgebra, Settings};
    use crate::sparsity::Pattern;

    /// `m` uncoupled oscillators `z_b' = (lambda - c_b + i w_b) z_b - |z_b|^2 z_b` in real
    /// form, `c_b = b + 1`, `w_b = 1 + b / 10`: the equilibrium 0 has the eigenvalues
    /// `lambda - c_b +- i w_b`, so a Hopf point at `lambda = c_b` with frequency `w_b`.
    struct Oscillators(ProblemInfo);

    impl Oscillators {
        fn new(m: usize) -> Self {
            Oscillators(ProblemInfo {
                name: "oscillators".into(),
                description: String::new(),
                variables: (0..2 * m).map(|i| format!("u{i}")).collect(),
                parameters: vec![Parameter::new("lambda", 0.0, "")],
                derived: vec![],
                start: vec![0.0; 2 * m],
            })
        }
    }

    impl Problem for Oscillators {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, u: &[S], p: &[S], f: &mut [S]) {
            for b in 0..u.len() / 2 {
                let (x, y) = (u[2 * b], u[2 * b + 1]);
                let growth = p[0] - (b as f64 + 1.0);
                let w = 1.0 + b as f64 / 10.0;
                let r2 = x * x + y * y;
                f[2 * b] = growth * x - y * w - r2 * x;
                f[2 * b + 1] = x * w + growth * y - r2 * y;
            }
        }
        fn jacobian_pattern(&self) -> Option<Pattern> {
            let n = self.0.dim();
            let reads: Vec<Vec<usize>> = (0..n).map(|i| vec![i & !1, i | 1]).collect();
            Some(Pattern::from_rows(n, &reads).unwrap())
        }
    }

    #[test]
    fn hopf_points_of_the_trivial_state_are_where_the_closed_form_puts_them() {
        let problem = Oscillators::new(40);
        let settings = Settings {
            ds: 0.1,
            ds_max: 0.2,
            param_max: 3.5,
            linear_algebra: LinearAlgebra::Sparse,
            ..Settings::default()
        };
        let branch =
            crate::continue_branch(&problem, &[0.0], 0, &problem.0.start, &settings).unwrap();
        let hopf: Vec<_> = branch.special_points_of(SpecialKind::H).collect();
        assert_eq!(hopf.len(), 3, "{:?}", branch.special_points);
        for (b, h) in hopf.iter().enumerate() {
            let (c, w) = (b as f64 + 1.0, 1.0 + b as f64 / 10.0);
            assert!((h.parameter - c).abs() < 1e-9, "{b}: {}", h.parameter);
            assert!(
                (h.frequency.unwrap() - w).abs() < 1e-9,
                "{b}: {:?}",
                h.frequency
            );
        }
        // Past lambda = 3 the pairs of c = 1, 2, 3 are unstable, although the pair of
        // c = 1 is by then farther from 0 than stable ones: the window must have widened.
        for p in &branch.points {
            let expected = 2 * (0..40).filter(|&b| p.parameter > b as f64 + 1.0).count();
            assert!(!p.stability_unknown);
            assert_eq!(p.unstable, expected, "lambda = {}", p.parameter);
            assert_eq!(p.stable, expected == 0);
        }
        assert_eq!(branch.points.last().unwrap().parameter, 3.5);
    }

    /// `m` uncoupled transcritical bifurcations `x_b' = (lambda - c_b) x_b - x_b^2`,
    /// `c_b = b + 1`: the equilibrium 0 has the real eigenvalues `lambda - c_b`, so a
    /// branch point at every `lambda = c_b` and no fold.
    struct Transcritical(ProblemInfo);

    impl Problem for Transcritical {
        fn info(&self) -> &ProblemInfo {
            &self.0
        }
        fn rhs<S: Scalar>(&self, u: &[S], p: &[S], f: &mut [S]) {
            for (b, (x, out)) in u.iter().zip(f.iter_mut()).enumerate() {
                *out = (p[0] - (b as f64 + 1.0)) * *x - *x * *x;
            }
        }
        fn jacobian_pattern(&self) -> Option<Pattern> {
            Some(Pattern::banded(self.0.dim(), 0, 0))
        }
    }

    #[test]
    fn branch_points_of_the_trivial_state_are_where_the_closed_form_puts_them() {
        let m = 30;
        let problem = Transcritical(ProblemInfo {
            name: "transcritical".into(),
            description: String::new(),
            variables: (0..m).map(|i| format!("x{i}")).collect(),
            parameters: vec![Parameter::new("lambda", 0.0, "")],
            derived: vec![],
            start: vec![0.0; m],
        });
        let settings = Settings {
            ds: 0.1,
            ds_max: 0.3,
            param_max: 4.5,
            linear_algebra: LinearAlgebra::Sparse,
            ..Settings::default()
        };
        let branch =
            crate::continue_branch(&problem, &[0.0], 0, &problem.0.start, &settings).unwrap();
        let bp: Vec<_> = branch.special_points_of(SpecialKind::BP).collect();
        assert_eq!(bp.len(), 4, "{:?}", branch.special_points);
        assert_eq!(branch.special_points_of(SpecialKind::LP).count(), 0);
        for (b, s) in bp.iter().enumerate() {
            assert!(
                (s.parameter - (b as f64 + 1.0)).abs() < 1e-9,
                "{b}: {}",
                s.parameter
            );
            assert!(s.x.iter().all(|x| x.abs() < 1e-12), "{:?}", s.x);
        }
        for p in &branch.points {
            let expected = (0..m).filter(|&b| p.parameter > b as f64 + 1.0).count();
            assert_eq!(p.unstable, expected, "lambda = {}", p.parameter);
        }
    }
}
