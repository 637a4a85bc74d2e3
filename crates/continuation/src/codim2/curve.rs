//! A codim-2 curve `G(z) = 0`, `G: R^(m+1) -> R^m`, given by a [`DefiningSystem`] (the
//! minimally augmented fold or Hopf system), as a curve kind of the
//! [tracer](crate::tracer): the shared dense corrector, both parameters bounded, borders
//! updated after every accepted point, and the zeros of the system's test functions.

use nalgebra::{Complex, DMatrix, DefaultAllocator, Dyn};

use crate::branch::{complex_pairs, NamedValues, Point, SpecialKind, SpecialPoint};
use crate::corrector::{max_norm, ExtVector, ExtendedSystem, Kernel};
use crate::linalg::{count_unstable, AugDim, Storage};
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::termination::Stop;
use crate::tracer::{Crossing, CurveSystem, Detail, Header, Limit};

/// The defining system of a codim-2 curve in `z = (x, p1, p2, extra...)`: `G(z)` and `G_z`
/// through [`ExtendedSystem`] (`false` when the bordered systems are singular or a value
/// is not finite), plus its borders, test functions and special points.
pub(crate) trait DefiningSystem: ExtendedSystem {
    /// State dimension `n`: `z[n]`, `z[n + 1]` are the two parameters.
    fn state_dim(&self) -> usize;
    /// Adapts the borders to the point `z` of the curve (the curve does not change).
    fn update_borders(&mut self, z: &[f64]) -> bool;
    /// Number of test functions.
    fn test_count(&self) -> usize;
    /// Eigenvalues of `f_x` and the test function values at `z` (`None` where a test is
    /// undefined, e.g. `l1` on the neutral-saddle part of a Hopf curve).
    fn analyze(&mut self, z: &[f64]) -> (Vec<Complex<f64>>, Vec<Option<f64>>);
    /// The special point at a located zero `z` of test `test`, or `None` if the zero is
    /// not a bifurcation (e.g. a neutral saddle instead of a zero-Hopf point).
    fn special(&mut self, test: usize, z: &[f64], eigenvalues: &[Complex<f64>]) -> Option<Found>;
}

/// What a system reports at a located zero of a test function.
pub(crate) struct Found {
    pub kind: SpecialKind,
    pub normal_form: Vec<(String, f64)>,
    pub frequency: Option<f64>,
}

/// The eigenvalues at a curve point `z` other than the critical one(s) (the zero
/// eigenvalue on a fold curve, the pair `+-sqrt(-kappa)` on a Hopf curve).
pub(crate) type NonCritical = fn(&[f64], &[Complex<f64>]) -> Vec<Complex<f64>>;

/// A corrected point of a codim-2 curve with its tangent, eigenvalues and test values.
#[derive(Clone, Debug)]
pub(crate) struct CurvePoint<D: AugDim>
where
    DefaultAllocator: Storage<D>,
{
    z: ExtVector<D>,
    tangent: ExtVector<D>,
    eigenvalues: Vec<Complex<f64>>,
    tests: Vec<Option<f64>>,
}

/// A located codim-2 point.
pub(crate) struct CurveSpecial {
    kind: SpecialKind,
    z: Vec<f64>,
    eigenvalues: Vec<Complex<f64>>,
    residual: f64,
    normal_form: Vec<(String, f64)>,
    frequency: Option<f64>,
}

/// What a codim-2 run records beside the curve itself.
pub(crate) struct CurveRecord<'a, P: ?Sized> {
    pub problem: &'a P,
    pub params: &'a [f64],
    pub free: [usize; 2],
    pub bounds2: (f64, f64),
    pub settings_json: serde_json::Value,
    pub noncritical: NonCritical,
}

/// A codim-2 curve as a curve kind of the tracer, with the kernel for `D = m + 1`
/// unknowns.
pub(crate) struct Codim2Curve<'s, 'a, P: ?Sized, S, D: AugDim>
where
    DefaultAllocator: Storage<D>,
{
    sys: &'s mut S,
    kernel: Kernel<D>,
    settings: Settings,
    record: CurveRecord<'a, P>,
}

impl<'s, 'a, P: DynProblem + ?Sized, S: DefiningSystem, D: AugDim> Codim2Curve<'s, 'a, P, S, D>
where
    DefaultAllocator: Storage<D>,
{
    /// The curve of `sys` with `unknowns` unknowns.
    pub fn new(
        sys: &'s mut S,
        unknowns: usize,
        settings: &Settings,
        record: CurveRecord<'a, P>,
    ) -> Self {
        Codim2Curve {
            sys,
            kernel: Kernel::with_unknowns(unknowns),
            settings: settings.clone(),
            record,
        }
    }

    /// The start point `z0` (on the curve, borders set) with its unit tangent `t0`.
    pub fn start(&mut self, z0: &[f64], t0: &[f64]) -> CurvePoint<D> {
        let (eigenvalues, tests) = self.sys.analyze(z0);
        CurvePoint {
            z: self.kernel.vector(z0),
            tangent: self.kernel.vector(t0),
            eigenvalues,
            tests,
        }
    }

    fn n(&self) -> usize {
        self.sys.state_dim()
    }

    /// Every parameter's value at `z`.
    fn parameters_at(&self, z: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut p = self.record.params.to_vec();
        p[self.record.free[0]] = z[n];
        p[self.record.free[1]] = z[n + 1];
        p
    }

    fn derived(&self, z: &[f64]) -> NamedValues {
        let info = self.record.problem.info();
        let mut values = vec![0.0; info.derived.len()];
        let p = self.parameters_at(z);
        self.record.problem.derived(&z[..self.n()], &p, &mut values);
        NamedValues::from_names(&info.derived, &values)
    }

    fn both_parameters(&self, z: &[f64]) -> NamedValues {
        let info = self.record.problem.info();
        let names = self.record.free.map(|k| info.parameters[k].name.clone());
        let n = self.n();
        NamedValues::from_names(&names, &z[n..n + 2])
    }
}

impl<P: DynProblem + ?Sized, S: DefiningSystem, D: AugDim> CurveSystem
    for Codim2Curve<'_, '_, P, S, D>
where
    DefaultAllocator: Storage<D>,
{
    type Point = CurvePoint<D>;
    type Special = CurveSpecial;

    fn unknowns<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        point.z.as_slice()
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Self::Point) -> &'p mut [f64] {
        point.z.as_mut_slice()
    }

    fn state<'p>(&self, point: &'p Self::Point) -> &'p [f64] {
        &point.z.as_slice()[..self.n()]
    }

    fn step(
        &mut self,
        from: &Self::Point,
        ds: f64,
        detail: Detail,
    ) -> Option<(Self::Point, usize)> {
        let mut z = self.kernel.zeros();
        let iterations = self.kernel.correct_system(
            &mut *self.sys,
            &mut z,
            &from.z,
            &from.tangent,
            ds,
            &self.settings,
        )?;
        // The tangent costs a Jacobian with second derivatives and no test function reads
        // it: only points that are kept get one, not the trials of a location.
        let (tangent, eigenvalues, tests) = match detail {
            Detail::Position => (from.tangent.clone(), Vec::new(), Vec::new()),
            Detail::Test(_) => {
                let (eigenvalues, tests) = self.sys.analyze(z.as_slice());
                (from.tangent.clone(), eigenvalues, tests)
            }
            Detail::Full => {
                let (tangent, _) = self
                    .kernel
                    .tangent_system(&mut *self.sys, &z, &from.tangent)?;
                let (eigenvalues, tests) = self.sys.analyze(z.as_slice());
                (tangent, eigenvalues, tests)
            }
        };
        let point = CurvePoint {
            z,
            tangent,
            eigenvalues,
            tests,
        };
        Some((point, iterations))
    }

    fn tangent_cosine(&self, a: &Self::Point, b: &Self::Point) -> f64 {
        a.tangent.dot(&b.tangent)
    }

    fn reversed(&self, point: &Self::Point) -> Self::Point {
        CurvePoint {
            tangent: -&point.tangent,
            ..point.clone()
        }
    }

    fn limits(&self) -> Vec<Limit> {
        let n = self.n();
        let (lo, hi) = self.record.bounds2;
        vec![
            Limit {
                component: n,
                min: self.settings.param_min,
                max: self.settings.param_max,
                stop: |bound| Stop::ParameterBound {
                    bound,
                    first_of_two: true,
                },
            },
            Limit {
                component: n + 1,
                min: lo,
                max: hi,
                stop: |bound| Stop::SecondParameterBound { bound },
            },
        ]
    }

    fn test_count(&self) -> usize {
        self.sys.test_count()
    }

    fn test_value(&self, test: usize, point: &Self::Point) -> Option<f64> {
        point.tests.get(test).copied().flatten()
    }

    fn special(&mut self, crossing: Crossing<Self::Point>) -> Option<Self::Special> {
        if !crossing.located {
            return None;
        }
        // A sign change through a pole (not a zero) is rejected.
        let value = crossing
            .point
            .tests
            .get(crossing.test)
            .copied()
            .flatten()
            .map_or(f64::INFINITY, f64::abs);
        if value > 1e-4 * crossing.before.abs().max(crossing.after.abs()) {
            return None;
        }
        let z = crossing.point.z.as_slice();
        let found = self
            .sys
            .special(crossing.test, z, &crossing.point.eigenvalues)?;
        let mut res = vec![0.0; z.len() - 1];
        self.sys.evaluate(z, &mut res, None);
        Some(CurveSpecial {
            kind: found.kind,
            z: z.to_vec(),
            eigenvalues: crossing.point.eigenvalues,
            residual: max_norm(&res),
            normal_form: found.normal_form,
            frequency: found.frequency,
        })
    }

    fn special_kind(&self, special: &Self::Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, point: Self::Point, residual: f64) -> Self::Special {
        CurveSpecial {
            kind: SpecialKind::UZ,
            z: point.z.as_slice().to_vec(),
            eigenvalues: point.eigenvalues,
            residual,
            normal_form: Vec::new(),
            frequency: None,
        }
    }

    fn parameter_component(&self, i: usize) -> usize {
        self.n() + i
    }

    fn event_names(&self) -> Vec<String> {
        self.record.problem.events().to_vec()
    }

    fn event_values(&self, point: &Self::Point) -> Option<Vec<f64>> {
        let z = point.z.as_slice();
        let mut out = vec![0.0; self.record.problem.events().len()];
        let p = self.parameters_at(z);
        self.record
            .problem
            .event_values(&z[..self.n()], &p, &mut out);
        Some(out)
    }

    fn accept(&mut self, point: &mut Self::Point, _steps: usize) -> Result<(), Stop> {
        if self.sys.update_borders(point.z.as_slice()) {
            Ok(())
        } else {
            Err(Stop::SingularBorders)
        }
    }

    fn restart(&mut self, start: &Self::Point) {
        self.sys.update_borders(start.z.as_slice());
    }

    fn header(&self) -> Header {
        let info = self.record.problem.info();
        Header::new(
            info,
            self.record.params,
            &self.record.free,
            info.derived.clone(),
            self.record.settings_json.clone(),
        )
    }

    fn record(&mut self, point: &Self::Point, index: usize, _last: bool) -> Point {
        let n = self.n();
        let z = point.z.as_slice();
        let ev = &point.eigenvalues;
        // Stability of the equilibrium apart from the critical eigenvalue(s), which are
        // zero only to Newton's tolerance.
        let unstable = count_unstable(&(self.record.noncritical)(z, ev));
        Point {
            index,
            parameter: z[n],
            x: z[..n].to_vec(),
            derived: self.derived(z),
            stable: !ev.is_empty() && unstable == 0,
            unstable,
            eigenvalues: complex_pairs(ev),
            parameters: Some(self.both_parameters(z)),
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
        let z = &special.z;
        SpecialPoint {
            derived: self.derived(z),
            normal_form: NamedValues(special.normal_form.clone()),
            frequency: special.frequency,
            eigenvalues: complex_pairs(&special.eigenvalues),
            parameters: Some(self.both_parameters(z)),
            ..SpecialPoint::new(
                special.kind,
                label,
                index,
                (z[n], z[..n].to_vec()),
                special.residual,
            )
        }
    }
}

/// Unit tangent at the start point without a reference: the right singular vector of
/// `G_z` for its zero singular value, oriented so that `orient . t >= 0`.
pub(crate) fn initial_tangent<S: DefiningSystem>(
    sys: &mut S,
    z: &[f64],
    orient: &[f64],
) -> Option<Vec<f64>> {
    let unknowns = z.len();
    let m = unknowns - 1;
    // The Jacobian padded with a zero row to a square matrix; its smallest singular
    // vector spans the null space of G_z.
    let mut a = DMatrix::zeros(unknowns, unknowns);
    let mut res = vec![0.0; m];
    if !sys.evaluate(z, &mut res, Some(a.as_mut_slice())) {
        return None;
    }
    let svd = a.try_svd(false, true, f64::EPSILON, 1000)?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let t: Vec<f64> = svd.v_t?.row(k).iter().copied().collect();
    let dot: f64 = t.iter().zip(orient).map(|(a, b)| a * b).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    // Refine against itself: one solve with the bordered Jacobian removes SVD rounding.
    let mut kernel = Kernel::<Dyn>::with_unknowns(unknowns);
    let zv = kernel.vector(z);
    let (refined, _) = kernel.tangent_system(sys, &zv, &kernel.vector(&t))?;
    Some(refined.iter().map(|v| sign * v).collect())
}

/// Newton from the guess `z_guess` onto the curve in the hyperplane through the guess
/// normal to the approximate tangent there (then, if that fails, with the second or the
/// first parameter held fixed). Returns the point, or the residual max-norm at the guess.
pub(crate) fn start_point<S: DefiningSystem>(
    sys: &mut S,
    z_guess: &[f64],
    settings: &Settings,
) -> Result<Vec<f64>, f64> {
    let unknowns = z_guess.len();
    let n = sys.state_dim();
    let newton = Settings {
        max_newton_iterations: settings.max_newton_iterations.max(20),
        ..settings.clone()
    };
    let mut normals = Vec::new();
    if let Some(t) = initial_tangent(sys, z_guess, &vec![0.0; unknowns]) {
        normals.push(t);
    }
    for fixed in [n + 1, n] {
        let mut e = vec![0.0; unknowns];
        e[fixed] = 1.0;
        normals.push(e);
    }
    let mut kernel = Kernel::<Dyn>::with_unknowns(unknowns);
    let guess = kernel.vector(z_guess);
    for normal in normals {
        let mut z = kernel.zeros();
        let normal = kernel.vector(&normal);
        if kernel
            .correct_system(sys, &mut z, &guess, &normal, 0.0, &newton)
            .is_some()
        {
            return Ok(z.as_slice().to_vec());
        }
    }
    let mut res = vec![0.0; unknowns - 1];
    if sys.evaluate(z_guess, &mut res, None) {
        Err(max_norm(&res))
    } else {
        Err(f64::NAN)
    }
}
