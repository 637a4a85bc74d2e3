//! The forced response by harmonic balance as a curve kind of the [tracer](crate::tracer).
//!
//! The unknowns are the Fourier coefficients of a response of period `K T(lambda)` and
//! `lambda` ([`super::galerkin`]); the forcing fixes the phase, so no phase condition is
//! needed and the harmonic-balance equations with the arclength row form a square
//! system, solved by dense LU. Each step predicts along the unit tangent and corrects by
//! Newton; the Jacobian at the converged point, bordered by the previous tangent, gives
//! the new tangent, and its coefficient block is the Hill matrix of the multipliers
//! ([`super::hill`]). The inner product is `integral_0^1 <x, y> dtau + lambda_x
//! lambda_y`, so the steps measure the response as the collocation path does (which also
//! weighs the period). After every accepted point the share of the top retained
//! harmonics in the response's oscillation is measured: beyond the tolerance the run
//! stops ([`Stop::UnresolvedHarmonics`]) with the branch so far.

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector, Dyn, LU};

use crate::branch::{Branch, BranchKind, NamedValues, Point, Profile, SpecialKind, SpecialPoint};
use crate::corrector::max_norm;
use crate::cycles::collocation::Discretisation;
use crate::cycles::floquet::Multipliers;
use crate::error::ContinuationError;
use crate::eval::Evaluator;
use crate::linalg::AugDim;
use crate::problem::DynProblem;
use crate::settings::Settings;
use crate::termination::Stop;
use crate::tracer::{assemble, trace, Crossing, CurveSystem, Detail, Header, Limit};

use super::fourier::{amplitude, cosine_block, phase, sine_block, value_at};
use super::galerkin::{Galerkin, Linearised};
use super::start::{integrated_response, sampled_response};
use super::{detection, harmonics, hill, ForcedSettings, Initial, START_NEWTON_ITERATIONS};

/// Phases per retained harmonic sampled for a component's largest absolute value, before
/// Newton refines the extremes on the series' derivative.
const PEAK_SAMPLES_PER_HARMONIC: usize = 16;

/// Newton iterations refining an extreme of the series.
const PEAK_REFINEMENTS: usize = 6;

/// Where the parameter's share of the tangent is below this (relative to the tangent's
/// norm) the multipliers come from the dense Hill spectrum: the bordered solve with the
/// Hill matrix divides by that share ([`Balance::analyse`]).
const FOLD_SLOPE: f64 = 1e-3;

/// A chord iteration must shrink the correction at least by this factor, or full
/// Newton takes over ([`Balance::chord_newton`]).
const CHORD_CONTRACTION: f64 = 0.25;

/// Chord iterations the step control counts as one Newton iteration. Its thresholds are
/// tuned to Newton's quadratic convergence, which a predictor error within them needs
/// two or three iterations for and the chord iterations (linear, at a rate `O(ds)`)
/// about twice as many; a chord iteration costs the residual alone, a small share of a
/// Newton iteration's Jacobian and factorisation.
const CHORD_ITERATIONS_PER_NEWTON: usize = 2;

/// Continues by harmonic balance the response of the forced problem of `eval` (checked
/// by [`super::continue_forced`]) whose forcing period at the start is `period`, from the
/// attracting response reached by integrating about `forced.transient_periods` forcing
/// periods from `x0` at `t = 0`: its last `K` periods, sampled on the AFT's times and
/// transformed, are the first coefficients, corrected by Newton at the start parameter.
pub(super) fn continue_harmonic_balance<P: DynProblem + ?Sized>(
    eval: Evaluator<'_, P>,
    period: f64,
    initial: Initial,
    settings: &Settings,
    forced: &ForcedSettings,
) -> Result<Branch, ContinuationError> {
    let options = &forced.harmonic_balance;
    let highest = eval
        .problem()
        .response_harmonics()
        .iter()
        .max_by_key(|h| h.multiple);
    if let Some(h) = highest.filter(|h| h.multiple * options.subharmonic > options.harmonics) {
        return Err(ContinuationError::InvalidSetting {
            name: "harmonics".into(),
            value: options.harmonics as f64,
            requirement: format!(
                "at least {} (the problem's response quantity '{}' is harmonic {} of the \
                 forcing frequency)",
                h.multiple * options.subharmonic,
                h.name,
                h.multiple
            ),
        });
    }
    let n = eval.dim();
    let lambda = eval.parameters()[eval.free()];
    let mut galerkin = Galerkin::new(n, options.harmonics, options.subharmonic);
    let subharmonic = options.subharmonic;
    // A uniform mesh of one-point intervals has its nodes at the AFT's sample times.
    let samples = Discretisation::uniform(n, galerkin.aft.samples, 1);
    let response_period = subharmonic as f64 * period;
    let y = match initial {
        Initial::Integrate(x0) => {
            let periods = forced.transient_periods.div_ceil(subharmonic);
            integrated_response(&eval, &samples, x0, (lambda, response_period), periods)?
        }
        Initial::Orbit(orbit) => sampled_response(&samples, orbit, (lambda, response_period)),
    };
    let mut z = vec![0.0; galerkin.unknowns()];
    for i in 0..n {
        galerkin.aft.transform(|j| y[j * n + i]);
        galerkin.aft.project(i, &mut z);
    }
    z[galerkin.unknowns() - 1] = lambda;
    let weights = arclength_weights(n, options.harmonics);
    let peak_phases = PhaseTable::new(
        PEAK_SAMPLES_PER_HARMONIC * options.harmonics.max(1),
        options.harmonics,
    );
    let mut balance = Balance {
        eval,
        galerkin,
        weights,
        settings,
        forced,
        chord: None,
        peak_phases,
    };
    let start = balance.start(z, matches!(initial, Initial::Orbit(_)))?;
    let run = trace(&mut balance, start, settings);
    Ok(assemble(&mut balance, run))
}

/// The weights of the unknowns in the inner product: `integral_0^1 x^2 dtau` is
/// `c0^2 + (1/2) sum (a_k^2 + b_k^2)`, and the parameter counts fully.
fn arclength_weights(n: usize, harmonics: usize) -> Vec<f64> {
    let mut weights = vec![0.5; n * (2 * harmonics + 1) + 1];
    weights[..n].fill(1.0);
    weights[n * (2 * harmonics + 1)] = 1.0;
    weights
}

/// A computed response: the coefficients and the parameter, the unit tangent, the
/// response period, the multipliers and the basis of the Hill matrix's central
/// invariant subspace they came from (the next point's start; `None` where the dense
/// spectrum gave them).
#[derive(Clone, Debug)]
pub(super) struct Series {
    z: Vec<f64>,
    tangent: Vec<f64>,
    period: f64,
    multipliers: Option<Multipliers>,
    central: Option<DMatrix<f64>>,
}

/// What the converged Jacobian gives a response: its unit tangent, its multipliers, the
/// central subspace of [`Series`] and the factorised bordered Jacobian.
struct Analysis {
    tangent: Vec<f64>,
    multipliers: Option<Multipliers>,
    central: Option<DMatrix<f64>>,
    factors: LU<f64, Dyn, Dyn>,
}

/// The factorised bordered Jacobian at a computed response `at`: the chord matrix of
/// the Newton iterations of the step from `at` (its border is the previous tangent, not
/// this response's: a chord matrix need not be exact, and the residual is).
struct Chord {
    at: Vec<f64>,
    factors: LU<f64, Dyn, Dyn>,
}

/// A located special point: its kind, the response there and the test function's
/// absolute value at it.
pub(super) struct Special {
    kind: SpecialKind,
    series: Series,
    residual: f64,
}

/// Forced responses by harmonic balance as a curve kind of the tracer.
struct Balance<'a, P: ?Sized> {
    eval: Evaluator<'a, P>,
    galerkin: Galerkin,
    weights: Vec<f64>,
    settings: &'a Settings,
    forced: &'a ForcedSettings,
    chord: Option<Chord>,
    peak_phases: PhaseTable,
}

/// A row bordering the harmonic-balance equations: its coefficients and right-hand side.
type Row = (Vec<f64>, f64);

impl<P: DynProblem + ?Sized> Balance<'_, P> {
    /// Index of `lambda` in the unknowns (the number of coefficients).
    fn lambda_index(&self) -> usize {
        self.galerkin.aft.coefficients()
    }

    /// The inner product of the continuation.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        self.weights
            .iter()
            .zip(a.iter().zip(b))
            .map(|(w, (x, y))| w * x * y)
            .sum()
    }

    /// Solves the Jacobian `matrix` of a linearisation bordered by `row` for the
    /// right-hand side `rhs`; `None` where it is singular.
    fn solve(mut matrix: DMatrix<f64>, row: &[f64], mut rhs: DVector<f64>) -> Option<Vec<f64>> {
        let last = matrix.nrows() - 1;
        for (c, v) in row.iter().enumerate() {
            matrix[(last, c)] = *v;
        }
        Dyn::solve_in_place(matrix, &mut rhs)?;
        let x: Vec<f64> = rhs.iter().copied().collect();
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// Newton from `z` on the harmonic-balance equations and the row `second` gives at
    /// each iterate: the converged unknowns, the linearisation there and the iterations
    /// taken.
    fn newton(
        &mut self,
        mut z: Vec<f64>,
        second: &dyn Fn(&[f64]) -> Row,
        iterations: usize,
    ) -> Option<(Vec<f64>, Linearised, usize)> {
        let mut last_step: Option<f64> = None;
        for iteration in 0..=iterations {
            let lin = self.galerkin.linearise(&mut self.eval, &z)?;
            let (row, row_rhs) = second(&z);
            if let Some(size) = last_step {
                let small = size.min(size * size) <= self.settings.tolerance * (1.0 + max_norm(&z));
                let residual = max_norm(&lin.residual).max(row_rhs.abs());
                if small && residual <= self.settings.residual_tolerance {
                    return Some((z, lin, iteration));
                }
            }
            if iteration == iterations {
                break;
            }
            let rhs = DVector::from_iterator(
                z.len(),
                lin.residual
                    .iter()
                    .map(|r| -r)
                    .chain(std::iter::once(row_rhs)),
            );
            let step = Self::solve(lin.matrix, &row, rhs)?;
            for (a, d) in z.iter_mut().zip(&step) {
                *a += d;
            }
            last_step = Some(max_norm(&step));
        }
        None
    }

    /// Chord Newton from `z` on the harmonic-balance equations and the row `second`,
    /// with the fixed factorised matrix `factors`: the residual alone is evaluated at
    /// each iterate. The converged unknowns and the iterations taken; `None` where a
    /// correction is not below [`CHORD_CONTRACTION`] times the previous one (the chord
    /// matrix is too far from the Jacobian: full Newton takes over) or the iterations
    /// run out.
    fn chord_newton(
        &mut self,
        mut z: Vec<f64>,
        second: &dyn Fn(&[f64]) -> Row,
        factors: &LU<f64, Dyn, Dyn>,
    ) -> Option<(Vec<f64>, usize)> {
        let mut last_step: Option<f64> = None;
        let iterations = self.settings.max_newton_iterations;
        let mut rhs = DVector::zeros(z.len());
        for iteration in 0..=iterations {
            let (residual, _) = self.galerkin.residual(&mut self.eval, &z)?;
            let (_, row_rhs) = second(&z);
            if let Some(size) = last_step {
                let small = size <= self.settings.tolerance * (1.0 + max_norm(&z));
                let worst = max_norm(&residual).max(row_rhs.abs());
                if small && worst <= self.settings.residual_tolerance {
                    return Some((z, iteration));
                }
            }
            if iteration == iterations {
                break;
            }
            for (r, v) in rhs.iter_mut().zip(&residual) {
                *r = -v;
            }
            rhs[z.len() - 1] = row_rhs;
            if !factors.solve_mut(&mut rhs) {
                return None;
            }
            let size = max_norm(rhs.as_slice());
            if !size.is_finite() || last_step.is_some_and(|last| size > CHORD_CONTRACTION * last) {
                return None;
            }
            for (a, d) in z.iter_mut().zip(rhs.iter()) {
                *a += d;
            }
            last_step = Some(size);
        }
        None
    }

    /// The unit tangent at a converged point with the linearisation `lin` there, the
    /// Jacobian bordered by `along` (right-hand side 1 in that row), and the multipliers
    /// from the Hill matrix, by subspace iteration from `start` where it is accepted
    /// ([`hill::central_multipliers`]). The iteration's solves with the Hill matrix use
    /// the bordered factorisation of the tangent: with `M [t; t_l] = e` and `M [x; x_l] =
    /// [b; 0]`, `R_c (x - (x_l / t_l) t) = b`; near a fold (`t_l` small beside `|t|`,
    /// where `R_c` is nearly singular) the dense spectrum is used instead.
    fn analyse(
        &self,
        lin: Linearised,
        along: &[f64],
        start: Option<&DMatrix<f64>>,
    ) -> Option<Analysis> {
        let m = self.lambda_index();
        let mut bordered = lin.matrix.clone();
        for (c, v) in along.iter().enumerate() {
            bordered[(m, c)] = *v;
        }
        let lu = bordered.lu();
        let mut tangent = DVector::zeros(m + 1);
        tangent[m] = 1.0;
        if !lu.solve_mut(&mut tangent) || tangent.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let norm = self.dot(tangent.as_slice(), tangent.as_slice()).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        let slope = tangent[m];
        let away_from_fold = slope.abs() >= FOLD_SLOPE * norm;
        let mut rhs = DMatrix::zeros(m + 1, self.galerkin.aft.n);
        let solve = |x: &mut DMatrix<f64>| {
            if !away_from_fold {
                return false;
            }
            // H = -R_c: solve R_c y = -x, every column at once.
            rhs.view_mut((0, 0), (m, x.ncols())).copy_from(&(-&*x));
            rhs.row_mut(m).fill(0.0);
            if !lu.solve_mut(&mut rhs) {
                return false;
            }
            for (mut column, solved) in x.column_iter_mut().zip(rhs.column_iter()) {
                let ratio = solved[m] / slope;
                for ((v, r), t) in column.iter_mut().zip(solved.iter()).zip(tangent.iter()) {
                    *v = r - ratio * t;
                }
            }
            x.iter().all(|v| v.is_finite())
        };
        let jacobian = lin.matrix.view((0, 0), (m, m));
        let (multipliers, central) =
            hill::central_multipliers(jacobian, self.galerkin.aft.n, lin.period, start, solve);
        Some(Analysis {
            tangent: tangent.iter().map(|t| t / norm).collect(),
            multipliers,
            central,
            factors: lu,
        })
    }

    /// The first response: the transformed first orbit `z0` corrected at its parameter,
    /// with its unit tangent oriented so that the parameter increases; `given` when `z0`
    /// comes from a given orbit, not from a time integration (the error says which). A
    /// given orbit that does not converge at its parameter is corrected once more with
    /// the parameter free, on the hyperplane through `z0` normal to the curve's direction
    /// at `z0` (the null vector of the Jacobian there): a slow-flow fold starts a response
    /// whose own fold lies `O(eps)` away in the parameter and the amplitude, where no
    /// response may exist at the fold's parameter, while that hyperplane crosses the
    /// curve near its fold.
    fn start(&mut self, z0: Vec<f64>, given: bool) -> Result<Series, ContinuationError> {
        let li = self.lambda_index();
        let lambda = z0[li];
        let mut unit = vec![0.0; li + 1];
        unit[li] = 1.0;
        let fixed = |z: &[f64]| (unit.clone(), lambda - z[li]);
        let corrected = match self.newton(z0.clone(), &fixed, START_NEWTON_ITERATIONS) {
            Some((z, lin, _)) => Some((z, lin, unit.clone())),
            None if given => self.fold_start(&z0),
            None => None,
        };
        let Some((z, lin, along)) = corrected else {
            let residual = self
                .galerkin
                .linearise(&mut self.eval, &z0)
                .map_or(f64::NAN, |lin| max_norm(&lin.residual));
            return Err(if given {
                ContinuationError::ForcedOrbitNotConverged { residual }
            } else {
                ContinuationError::ForcedStartNotConverged {
                    periods: self.forced.transient_periods,
                    residual,
                }
            });
        };
        let period = lin.period;
        let Analysis {
            mut tangent,
            multipliers,
            central,
            ..
        } = self
            .analyse(lin, &along, None)
            .ok_or(ContinuationError::SingularStart)?;
        if tangent[li] < 0.0 {
            tangent.iter_mut().for_each(|t| *t = -*t);
        }
        Ok(Series {
            z,
            tangent,
            period,
            multipliers,
            central,
        })
    }

    /// The start of [`start`](Self::start) with the parameter free: the curve's direction
    /// at `z0` (the Jacobian bordered by the orbit's own shape, `z0` without the
    /// parameter), then Newton on the hyperplane through `z0` normal to it. The corrected
    /// coefficients, the linearisation there and the hyperplane's row, or `None`.
    fn fold_start(&mut self, z0: &[f64]) -> Option<(Vec<f64>, Linearised, Vec<f64>)> {
        let li = self.lambda_index();
        let mut shape: Vec<f64> = self.weights.iter().zip(z0).map(|(w, c)| w * c).collect();
        shape[li] = 0.0;
        let lin = self.galerkin.linearise(&mut self.eval, z0)?;
        let direction = self.analyse(lin, &shape, None)?.tangent;
        let normal: Vec<f64> = self
            .weights
            .iter()
            .zip(&direction)
            .map(|(w, t)| w * t)
            .collect();
        let row = |z: &[f64]| {
            let moved: f64 = normal
                .iter()
                .zip(z.iter().zip(z0))
                .map(|(c, (a, b))| c * (a - b))
                .sum();
            (normal.clone(), -moved)
        };
        let (z, lin, _) = self.newton(z0.to_vec(), &row, START_NEWTON_ITERATIONS)?;
        Some((z, lin, normal.clone()))
    }

    /// A corrected and analysed response at arclength `ds` from `from`.
    fn step(&mut self, from: &Series, ds: f64) -> Option<(Series, usize)> {
        let guess: Vec<f64> = from
            .z
            .iter()
            .zip(&from.tangent)
            .map(|(a, t)| a + ds * t)
            .collect();
        let along: Vec<f64> = self
            .weights
            .iter()
            .zip(&from.tangent)
            .map(|(w, t)| w * t)
            .collect();
        let arclength = |z: &[f64]| {
            let value: f64 = along
                .iter()
                .zip(z.iter().zip(&from.z))
                .map(|(c, (a, b))| c * (a - b))
                .sum();
            (along.clone(), ds - value)
        };
        let chord = self.chord.take().filter(|c| c.at == from.z);
        let by_chord = chord
            .as_ref()
            .and_then(|c| self.chord_newton(guess.clone(), &arclength, &c.factors));
        self.chord = chord;
        let (z, lin, iterations) = match by_chord {
            Some((z, iterations)) => {
                let lin = self.galerkin.linearise(&mut self.eval, &z)?;
                (z, lin, iterations.div_ceil(CHORD_ITERATIONS_PER_NEWTON))
            }
            None => self.newton(guess, &arclength, self.settings.max_newton_iterations)?,
        };
        let period = lin.period;
        let Analysis {
            tangent,
            multipliers,
            central,
            factors,
        } = self.analyse(lin, &along, from.central.as_ref())?;
        self.chord = Some(Chord {
            at: z.clone(),
            factors,
        });
        Some((
            Series {
                z,
                tangent,
                period,
                multipliers,
                central,
            },
            iterations,
        ))
    }

    /// Component `i` of the response at the phase `theta`, with its derivatives.
    fn value(&self, s: &Series, i: usize, theta: f64) -> [f64; 3] {
        let aft = &self.galerkin.aft;
        value_at(&s.z, aft.n, aft.harmonics, i, theta)
    }

    /// The largest absolute value of component `i` along the response: the extremes of
    /// a fine sampling refined by Newton on the derivative of the series.
    fn peak(&self, s: &Series, i: usize) -> f64 {
        let table = &self.peak_phases;
        let (mut max, mut min) = ((0.0, f64::NEG_INFINITY), (0.0, f64::INFINITY));
        for j in 0..table.count {
            let x = table.value(&s.z, self.galerkin.aft.n, i, j);
            let theta = table.phase(j);
            if x > max.1 {
                max = (theta, x);
            }
            if x < min.1 {
                min = (theta, x);
            }
        }
        let refine = |(mut theta, sampled): (f64, f64)| {
            for _ in 0..PEAK_REFINEMENTS {
                let [_, d1, d2] = self.value(s, i, theta);
                if d2 == 0.0 {
                    break;
                }
                theta -= d1 / d2;
            }
            // Newton may run off to another extreme: keep the sample then.
            let refined = self.value(s, i, theta)[0];
            if (refined - sampled).abs() <= 1e-3 * (1.0 + sampled.abs()) {
                refined.abs().max(sampled.abs())
            } else {
                sampled.abs()
            }
        };
        refine(max).max(refine(min))
    }

    /// The derived quantities of a response: `h1_<v>`, the amplitude of harmonic `K`
    /// (the forcing frequency), `max_abs_<v>`, then the problem's declared harmonics
    /// (harmonic `K m` of the series for multiple `m` of the forcing frequency).
    fn describe(&self, s: &Series) -> NamedValues {
        let n = self.galerkin.aft.n;
        let k = self.galerkin.subharmonic;
        let declared = self.eval.problem().response_harmonics();
        let first = (0..n).map(|i| amplitude(&s.z, n, k, i));
        let peaks = (0..n).map(|i| self.peak(s, i));
        let extra = declared
            .iter()
            .map(|h| amplitude(&s.z, n, k * h.multiple, h.variable));
        let phases = declared
            .iter()
            .map(|h| phase(&s.z, n, k * h.multiple, h.variable));
        let values: Vec<f64> = first.chain(peaks).chain(extra).chain(phases).collect();
        let names = harmonics::names(&self.eval.problem().info().variables, declared);
        NamedValues::from_names(&names, &values)
    }

    /// The state at `t = 0` (phase 0).
    fn initial_state(&self, s: &Series) -> Vec<f64> {
        (0..self.galerkin.aft.n)
            .map(|i| self.value(s, i, 0.0)[0])
            .collect()
    }

    /// The response sampled at the nodes of the uniform collocation mesh of the settings,
    /// as a branch file stores an orbit (rescaled time over the response period).
    fn profile(&self, s: &Series) -> Profile {
        let n = self.galerkin.aft.n;
        let mesh = &self.forced.collocation;
        let disc = Discretisation::uniform(n, mesh.ntst, mesh.ncol);
        let t: Vec<f64> = (0..disc.nodes()).map(|k| disc.node_time(k)).collect();
        let x = t
            .iter()
            .map(|tau| {
                (0..n)
                    .map(|i| self.value(s, i, 2.0 * PI * tau)[0])
                    .collect()
            })
            .collect();
        Profile {
            ncol: disc.ncol(),
            mesh: disc.mesh.clone(),
            t,
            x,
        }
    }

    /// The share of the top two retained harmonics (the top one alone with one harmonic)
    /// in the amplitude of the response's oscillation, `0` for a constant response.
    fn top_share(&self, s: &Series) -> f64 {
        let (n, h) = (self.galerkin.aft.n, self.galerkin.aft.harmonics);
        let energy = |k: usize| -> f64 {
            let a = &s.z[cosine_block(k) * n..(cosine_block(k) + 1) * n];
            let b = &s.z[sine_block(k) * n..(sine_block(k) + 1) * n];
            a.iter().chain(b).map(|v| v * v).sum()
        };
        let total: f64 = (1..=h).map(energy).sum();
        let top: f64 = (h.saturating_sub(1).max(1)..=h).map(energy).sum();
        if total > 0.0 {
            (top / total).sqrt()
        } else {
            0.0
        }
    }
}

/// `cos(k theta_j)` and `sin(k theta_j)` on equally spaced phases `theta_j = 2 pi j /
/// count`, `k = 1..=H`: a series sampled there costs no trigonometric function.
struct PhaseTable {
    count: usize,
    harmonics: usize,
    cos_sin: Vec<(f64, f64)>,
}

impl PhaseTable {
    /// The table of `count` phases for `harmonics` harmonics.
    fn new(count: usize, harmonics: usize) -> Self {
        let cos_sin = (0..count)
            .flat_map(|j| {
                (1..=harmonics).map(move |k| {
                    let (sin, cos) = (2.0 * PI * (j * k) as f64 / count as f64).sin_cos();
                    (cos, sin)
                })
            })
            .collect();
        PhaseTable {
            count,
            harmonics,
            cos_sin,
        }
    }

    /// Phase `j`.
    fn phase(&self, j: usize) -> f64 {
        2.0 * PI * j as f64 / self.count as f64
    }

    /// Component `i` of the series `c` (`n` components) at phase `j`.
    fn value(&self, c: &[f64], n: usize, i: usize, j: usize) -> f64 {
        let row = &self.cos_sin[j * self.harmonics..(j + 1) * self.harmonics];
        let mut x = c[i];
        for (k, (cos, sin)) in (1..).zip(row) {
            x += c[cosine_block(k) * n + i] * cos + c[sine_block(k) * n + i] * sin;
        }
        x
    }
}

impl<P: DynProblem + ?Sized> CurveSystem for Balance<'_, P> {
    type Point = Series;
    type Special = Special;

    fn unknowns<'p>(&self, point: &'p Series) -> &'p [f64] {
        &point.z
    }

    fn unknowns_mut<'p>(&self, point: &'p mut Series) -> &'p mut [f64] {
        &mut point.z
    }

    fn state<'p>(&self, point: &'p Series) -> &'p [f64] {
        &point.z[..self.lambda_index()]
    }

    fn step(&mut self, from: &Series, ds: f64, _detail: Detail) -> Option<(Series, usize)> {
        // The converged Jacobian gives the tangent and the Hill matrix: every step is full.
        self.step(from, ds)
    }

    fn consistent_step(&self, from: &Series, to: &Series) -> bool {
        let li = self.lambda_index();
        !detection::unexplained_stability_change(
            (from.tangent[li], from.multipliers.as_ref()),
            (to.tangent[li], to.multipliers.as_ref()),
        )
    }

    fn tangent_cosine(&self, a: &Series, b: &Series) -> f64 {
        self.dot(&a.tangent, &b.tangent)
    }

    fn distance(&self, a: &Series, b: &Series) -> f64 {
        let d: Vec<f64> = a.z.iter().zip(&b.z).map(|(x, y)| y - x).collect();
        self.dot(&d, &d).sqrt()
    }

    fn reversed(&self, point: &Series) -> Series {
        Series {
            tangent: point.tangent.iter().map(|t| -t).collect(),
            ..point.clone()
        }
    }

    fn limits(&self) -> Vec<Limit> {
        vec![Limit {
            component: self.lambda_index(),
            min: self.settings.param_min,
            max: self.settings.param_max,
            stop: |bound| Stop::ParameterBound {
                bound,
                first_of_two: false,
            },
        }]
    }

    fn test_count(&self) -> usize {
        detection::TESTS.len()
    }

    fn test_value(&self, test: usize, s: &Series) -> Option<f64> {
        detection::value(test, s.tangent[self.lambda_index()], s.multipliers.as_ref())
    }

    fn test_trusted(&self, test: usize, s: &Series) -> bool {
        detection::trusted(test, s.tangent[self.lambda_index()], s.multipliers.as_ref())
    }

    fn special(&mut self, crossing: Crossing<Series>) -> Option<Special> {
        if !crossing.located {
            return None;
        }
        let residual = self.test_value(crossing.test, &crossing.point)?.abs();
        let genuine = detection::genuine(crossing.test, crossing.point.multipliers.as_ref());
        genuine.then_some(Special {
            kind: detection::TESTS[crossing.test],
            series: crossing.point,
            residual,
        })
    }

    fn special_kind(&self, special: &Special) -> SpecialKind {
        special.kind
    }

    fn user_special(&mut self, series: Series, residual: f64) -> Special {
        Special {
            kind: SpecialKind::UZ,
            series,
            residual,
        }
    }

    fn parameter_component(&self, _i: usize) -> usize {
        self.lambda_index()
    }

    fn accept(&mut self, point: &mut Series, _steps: usize) -> Result<(), Stop> {
        // The period is no unknown here (it follows from the parameter): the run ends at
        // the first point whose forcing period exceeds the bound.
        let bound = self.forced.collocation.max_period;
        if point.period / self.galerkin.subharmonic as f64 > bound {
            return Err(Stop::PeriodBound { bound });
        }
        let options = &self.forced.harmonic_balance;
        let fraction = self.top_share(point);
        if fraction > options.resolution_tolerance {
            return Err(Stop::UnresolvedHarmonics {
                harmonics: options.harmonics,
                fraction,
                tolerance: options.resolution_tolerance,
            });
        }
        Ok(())
    }

    fn header(&self) -> Header {
        let mut settings = self.settings.to_json();
        settings["forced"] = self.forced.to_json();
        let info = self.eval.problem().info();
        Header {
            kind: Some(BranchKind::Forced),
            ..Header::new(
                info,
                self.eval.parameters(),
                &[self.eval.free()],
                harmonics::names(&info.variables, self.eval.problem().response_harmonics()),
                settings,
            )
        }
    }

    fn record(&mut self, s: &Series, index: usize, last: bool) -> Point {
        let unstable = s.multipliers.as_ref().map_or(0, |m| m.unstable());
        let store_profile = index % self.forced.collocation.profile_every == 0 || last;
        Point {
            index,
            parameter: s.z[self.lambda_index()],
            x: self.initial_state(s),
            derived: self.describe(s),
            stable: s.multipliers.is_some() && unstable == 0,
            unstable,
            period: Some(s.period),
            multipliers: s.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: store_profile.then(|| self.profile(s)),
            ..Point::default()
        }
    }

    fn record_special(&mut self, sp: &Special, index: usize, label: String) -> SpecialPoint {
        let s = &sp.series;
        let at = (s.z[self.lambda_index()], self.initial_state(s));
        SpecialPoint {
            derived: self.describe(s),
            period: Some(s.period),
            multipliers: s.multipliers.as_ref().map_or(Vec::new(), |m| m.pairs()),
            profile: Some(self.profile(s)),
            ..SpecialPoint::new(sp.kind, label, index, at, sp.residual)
        }
    }
}
