//! Branches of equilibria of large sparse systems as a curve kind of the
//! [tracer](crate::tracer): the pseudo-arclength corrector and the tangent on the sparse
//! bordered Jacobian ([`SparseKernel`]), and folds from the sign change of the tangent's
//! parameter component (no determinant, no eigenvalues).
//!
//! What this path does not compute yet: eigenvalues, hence stability (points are recorded
//! with `stability_unknown: true`), branch points, Hopf points and fold normal forms.
//! Folds are located by Brent's method on the tangent's parameter component, not refined
//! on the minimally augmented system.

use crate::branch::{Branch, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::corrector::max_norm;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::sparse_kernel::SparseKernel;
use crate::sparsity::Pattern;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

/// Newton iterations allowed when converging onto the branch from the start guess.
const START_ITERATIONS: usize = 50;

/// A corrected point `y = (x, lambda)` with its unit tangent.
#[derive(Clone, Debug)]
pub(crate) struct SparsePoint {
    y: Vec<f64>,
    tangent: Vec<f64>,
}

/// A located special point: a fold or a user point.
#[derive(Clone, Debug)]
pub(crate) struct SparseSpecial {
    kind: SpecialKind,
    y: Vec<f64>,
    residual: f64,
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

    /// The point `y` with its tangent oriented along `reference`.
    fn analysed(&mut self, y: Vec<f64>, reference: &[f64]) -> Option<SparsePoint> {
        let tangent = self.kernel.tangent(&mut self.eval, &y, reference)?;
        Some(SparsePoint { y, tangent })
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
        let start = self
            .analysed(y, &e_lambda)
            .ok_or(ContinuationError::SingularStart)?;
        Ok(if start.tangent[n] < 0.0 {
            self.reversed(&start)
        } else {
            start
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
        _detail: Detail,
    ) -> Option<(Self::Point, usize)> {
        let (y, iterations) =
            self.kernel
                .correct(&mut self.eval, &from.y, &from.tangent, ds, &self.settings)?;
        Some((self.analysed(y, &from.tangent)?, iterations))
    }

    fn tangent_cosine(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        a.tangent.iter().zip(&b.tangent).map(|(u, v)| u * v).sum()
    }

    fn reversed(&self, point: &Self::Point) -> Self::Point {
        SparsePoint {
            y: point.y.clone(),
            tangent: point.tangent.iter().map(|v| -v).collect(),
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
        1
    }

    fn test_value(&self, _test: usize, point: &Self::Point) -> Option<f64> {
        self.settings.detect.fold.then(|| point.tangent[self.n()])
    }

    fn special(&mut self, crossing: Crossing<Self::Point>) -> Option<Self::Special> {
        let y = crossing.point.y;
        let residual = self
            .residual(&y)
            .max(crossing.point.tangent[self.n()].abs());
        Some(SparseSpecial {
            kind: SpecialKind::LP,
            y,
            residual,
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
        Point {
            index,
            parameter: point.y[n],
            x: point.y[..n].to_vec(),
            derived: self.derived(&point.y),
            stable: false,
            stability_unknown: true,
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
            ..SpecialPoint::new(special.kind, label, index, at, special.residual)
        }
    }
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
    let kernel = SparseKernel::new(pattern).ok_or(ContinuationError::SparseAnalysis { dim })?;
    let mut sys = SparseEquilibria {
        eval: Evaluator::new(problem, params, free),
        kernel,
        settings: settings.clone(),
    };
    let start = sys.start(start)?;
    let run = trace(&mut sys, start, settings);
    Ok(assemble(&mut sys, run))
}
