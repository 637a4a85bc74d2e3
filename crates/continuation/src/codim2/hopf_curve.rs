//! The Hopf curve: unknowns `z = (x, p1, p2, kappa)`, equations `f = 0` and two entries
//! of `G` from `[[f_x^2 + kappa I, B], [C^T, 0]] [V; G] = [0; I_2]` (see the module docs).
//! The two entries are the pair that makes the extended Jacobian best conditioned
//! (largest volume spanned by its unit rows), chosen again at every border update.

use nalgebra::{Complex, DMatrix, DMatrixViewMut};

use super::coefficients::bogdanov_takens_coefficients;
use super::curve::{DefiningSystem, Found};
use super::eval2::Eval2;
use super::fold_curve::{hopf_pair_frequency, pair_sum_product};
use super::lyapunov::lyapunov_coefficients;
use crate::branch::{Branch, SpecialKind};
use crate::corrector::ExtendedSystem;
use crate::error::ContinuationError;
use crate::linalg::{eigenvalues, real_null_vectors};
use crate::normal_form::first_lyapunov_coefficient;
use crate::problem::DynProblem;
use crate::settings::Settings;

const BT: usize = 0;
const ZH: usize = 1;
const GH: usize = 2;
const HH: usize = 3;

/// The entries `(row, column)` of `G` the pairs are chosen from.
const ENTRIES: [(usize, usize); 4] = [(0, 0), (0, 1), (1, 0), (1, 1)];

/// Solutions of the bordered system and its transpose at one point.
#[derive(Clone)]
struct Bordered {
    f: Vec<f64>,
    a: DMatrix<f64>,
    v: DMatrix<f64>,
    w: DMatrix<f64>,
    g: DMatrix<f64>,
}

/// The minimally augmented Hopf system with its borders and buffers.
pub(crate) struct HopfSystem<'a, P: ?Sized> {
    eval: Eval2<'a, P>,
    n: usize,
    /// Column borders (close to the left null space of `f_x^2 + kappa I`).
    bb: DMatrix<f64>,
    /// Row borders (close to the right null space).
    cc: DMatrix<f64>,
    /// The two entries of `G` used as equations.
    selected: [(usize, usize); 2],
    jac: DMatrix<f64>,
    d1: DMatrix<f64>,
    d2: DMatrix<f64>,
    /// The last point solved for with the current borders, and its solution (`jac` then
    /// holds its Jacobian).
    last: Option<(Vec<f64>, Bordered)>,
}

impl<'a, P: DynProblem + ?Sized> HopfSystem<'a, P> {
    pub(crate) fn new(eval: Eval2<'a, P>, z: &[f64]) -> Option<Self> {
        let n = eval.dim();
        let mut sys = HopfSystem {
            eval,
            n,
            bb: DMatrix::zeros(n, 2),
            cc: DMatrix::zeros(n, 2),
            selected: [ENTRIES[0], ENTRIES[3]],
            jac: DMatrix::zeros(n, n + 2),
            d1: DMatrix::zeros(n, n + 2),
            d2: DMatrix::zeros(n, n + 2),
            last: None,
        };
        let mut f = vec![0.0; n];
        sys.eval.jacobian(z, &mut f, &mut sys.jac);
        let a = sys.jac.columns(0, n).into_owned();
        let k = &a * &a + DMatrix::identity(n, n) * z[n + 2];
        let svd = k.try_svd(true, true, f64::EPSILON, 1000)?;
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
        let (u, v_t) = (svd.u?, svd.v_t?);
        for (col, &i) in order.iter().take(2).enumerate() {
            sys.bb.set_column(col, &u.column(i));
            sys.cc.set_column(col, &v_t.row(i).transpose());
        }
        sys.select(z).then_some(sys)
    }

    /// Jacobian at `z` into `self.jac`, then both bordered solves.
    fn bordered(&mut self, z: &[f64]) -> Option<Bordered> {
        if let Some((zl, sys)) = &self.last {
            if zl.as_slice() == z {
                return Some(sys.clone());
            }
        }
        self.last = None;
        let n = self.n;
        let mut f = vec![0.0; n];
        self.eval.jacobian(z, &mut f, &mut self.jac);
        let a = self.jac.columns(0, n).into_owned();
        let mut m = DMatrix::zeros(n + 2, n + 2);
        m.view_mut((0, 0), (n, n))
            .copy_from(&(&a * &a + DMatrix::identity(n, n) * z[n + 2]));
        m.view_mut((0, n), (n, 2)).copy_from(&self.bb);
        m.view_mut((n, 0), (2, n)).copy_from(&self.cc.transpose());
        let mut rhs = DMatrix::zeros(n + 2, 2);
        rhs[(n, 0)] = 1.0;
        rhs[(n + 1, 1)] = 1.0;
        let x = m.clone().lu().solve(&rhs)?;
        let y = m.transpose().lu().solve(&rhs)?;
        if x.iter().chain(y.iter()).any(|v| !v.is_finite()) {
            return None;
        }
        let sys = Bordered {
            f,
            a,
            v: x.rows(0, n).into_owned(),
            w: y.rows(0, n).into_owned(),
            g: x.rows(n, 2).into_owned(),
        };
        self.last = Some((z.to_vec(), sys.clone()));
        Some(sys)
    }

    /// Gradients in `z` of the four entries of `G`, in the order of [`ENTRIES`]:
    /// `G_ij,z = -W_i^T (f_x^2 + kappa I)_z V_j`, where
    /// `(f_x^2)_z u = (f_x)_z (f_x u) + f_x ((f_x)_z u)`.
    fn gradients(&mut self, z: &[f64], sys: &Bordered) -> [Vec<f64>; 4] {
        let n = self.n;
        let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n + 3]);
        let atw = sys.a.transpose() * &sys.w;
        let av = &sys.a * &sys.v;
        for j in 0..2 {
            let vj: Vec<f64> = sys.v.column(j).iter().copied().collect();
            let avj: Vec<f64> = av.column(j).iter().copied().collect();
            self.eval.jacobian_times_derivative(z, &vj, &mut self.d1);
            self.eval.jacobian_times_derivative(z, &avj, &mut self.d2);
            for (e, &(ei, ej)) in ENTRIES.iter().enumerate() {
                if ej != j {
                    continue;
                }
                let wi = sys.w.column(ei);
                let atwi = atw.column(ei);
                for (k, o) in out[e].iter_mut().enumerate().take(n + 2) {
                    *o = -(wi.dot(&self.d2.column(k)) + atwi.dot(&self.d1.column(k)));
                }
                out[e][n + 2] = -wi.dot(&sys.v.column(j));
            }
        }
        out
    }

    /// Chooses the two entries of `G` whose equations make the extended Jacobian best
    /// conditioned at `z`: the largest Gram determinant `det(J J^T)` of its rows scaled
    /// to unit length (the squared volume they span; zero when they are dependent).
    fn select(&mut self, z: &[f64]) -> bool {
        let n = self.n;
        let Some(sys) = self.bordered(z) else {
            return false;
        };
        let grads = self.gradients(z, &sys);
        let mut j = DMatrix::zeros(n + 2, n + 3);
        j.view_mut((0, 0), (n, n + 2)).copy_from(&self.jac);
        for i in 0..n {
            let norm = j.row(i).norm();
            if norm > 0.0 {
                j.row_mut(i).unscale_mut(norm);
            }
        }
        let mut best = (0.0, self.selected);
        let pairs = (0..4).flat_map(|a| (a + 1..4).map(move |b| (a, b)));
        for (e1, e2) in pairs {
            for (r, e) in [(n, e1), (n + 1, e2)] {
                let norm = grads[e].iter().map(|v| v * v).sum::<f64>().sqrt();
                for (k, g) in grads[e].iter().enumerate() {
                    j[(r, k)] = if norm > 0.0 { g / norm } else { 0.0 };
                }
            }
            let volume = (&j * j.transpose()).lu().determinant();
            if volume > best.0 {
                best = (volume, [ENTRIES[e1], ENTRIES[e2]]);
            }
        }
        self.selected = best.1;
        best.0.is_finite() && best.0 > 0.0
    }

    /// `f_x` at `z` (into a fresh matrix: `self.jac` belongs to the cached point).
    fn state_jacobian(&mut self, z: &[f64]) -> DMatrix<f64> {
        let n = self.n;
        let mut f = vec![0.0; n];
        let mut jac = DMatrix::zeros(n, n + 2);
        self.eval.jacobian(z, &mut f, &mut jac);
        jac.columns(0, n).into_owned()
    }

    fn frequency(z: &[f64], n: usize) -> Option<f64> {
        (z[n + 2] > 0.0).then(|| z[n + 2].sqrt())
    }
}

/// The eigenvalues other than the critical pair `+-sqrt(-kappa)` (`+-i omega` for
/// `kappa = omega^2 > 0`).
fn without_pair(ev: &[Complex<f64>], kappa: f64) -> Vec<Complex<f64>> {
    let r = kappa.abs().sqrt();
    let targets = if kappa >= 0.0 {
        [Complex::new(0.0, r), Complex::new(0.0, -r)]
    } else {
        [Complex::new(r, 0.0), Complex::new(-r, 0.0)]
    };
    let mut removed = Vec::new();
    for t in targets {
        if let Some(k) = (0..ev.len())
            .filter(|i| !removed.contains(i))
            .min_by(|&i, &j| (ev[i] - t).norm().total_cmp(&(ev[j] - t).norm()))
        {
            removed.push(k);
        }
    }
    ev.iter()
        .enumerate()
        .filter(|(i, _)| !removed.contains(i))
        .map(|(_, z)| *z)
        .collect()
}

impl<P: DynProblem + ?Sized> ExtendedSystem for HopfSystem<'_, P> {
    fn evaluate(&mut self, z: &[f64], res: &mut [f64], jac: Option<&mut [f64]>) -> bool {
        let n = self.n;
        let Some(sys) = self.bordered(z) else {
            return false;
        };
        res[..n].copy_from_slice(&sys.f);
        for (r, &(i, j)) in self.selected.iter().enumerate() {
            res[n + r] = sys.g[(i, j)];
        }
        if let Some(jac) = jac {
            // The top rows of the corrector's square matrix (leading dimension: unknowns).
            let unknowns = n + 3;
            let mut jac = DMatrixViewMut::from_slice_with_strides_mut(
                jac,
                unknowns - 1,
                unknowns,
                1,
                unknowns,
            );
            jac.fill(0.0);
            jac.view_mut((0, 0), (n, n + 2)).copy_from(&self.jac);
            let grads = self.gradients(z, &sys);
            for (r, entry) in self.selected.iter().enumerate() {
                let e = ENTRIES.iter().position(|x| x == entry).unwrap_or(0);
                for k in 0..n + 3 {
                    jac[(n + r, k)] = grads[e][k];
                }
            }
        }
        res.iter().all(|v| v.is_finite())
    }
}

impl<P: DynProblem + ?Sized> DefiningSystem for HopfSystem<'_, P> {
    fn state_dim(&self) -> usize {
        self.n
    }

    fn update_borders(&mut self, z: &[f64]) -> bool {
        let Some(sys) = self.bordered(z) else {
            return false;
        };
        // Orthonormal bases of the current null spaces become the new borders.
        let qv = sys.v.qr().q();
        let qw = sys.w.qr().q();
        if qv.iter().chain(qw.iter()).any(|x| !x.is_finite()) {
            return false;
        }
        self.cc = qv;
        self.bb = qw;
        self.last = None;
        self.select(z)
    }

    fn test_count(&self) -> usize {
        4
    }

    fn analyze(&mut self, z: &[f64]) -> (Vec<Complex<f64>>, Vec<Option<f64>>) {
        let n = self.n;
        let a = self.state_jacobian(z);
        let fx: Vec<f64> = a.iter().copied().collect();
        let ev = eigenvalues(&fx, n).unwrap_or_default();
        let kappa = z[n + 2];
        let zh = (kappa != 0.0).then(|| a.clone().lu().determinant() / kappa);
        let gh = Self::frequency(z, n).and_then(|omega| {
            let (mut eval, y) = self.eval.frozen(z);
            first_lyapunov_coefficient(&mut eval, &y, &fx, omega)
        });
        let hh = if ev.len() == n {
            pair_sum_product(&without_pair(&ev, kappa))
        } else {
            None
        };
        (ev, vec![Some(kappa), zh, gh, hh])
    }

    fn special(&mut self, test: usize, z: &[f64], ev: &[Complex<f64>]) -> Option<Found> {
        let n = self.n;
        let frequency = Self::frequency(z, n);
        match test {
            BT => {
                let a = self.state_jacobian(z);
                let (v, w) = real_null_vectors(&a)?;
                let fx: Vec<f64> = a.iter().copied().collect();
                let (mut eval, y) = self.eval.frozen(z);
                let (ac, bc) =
                    bogdanov_takens_coefficients(&mut eval, &y, &fx, v.as_slice(), w.as_slice())?;
                Some(Found {
                    kind: SpecialKind::BT,
                    normal_form: vec![("a".into(), ac), ("b".into(), bc)],
                    frequency: None,
                })
            }
            ZH => frequency.map(|omega| Found {
                kind: SpecialKind::ZH,
                normal_form: Vec::new(),
                frequency: Some(omega),
            }),
            GH => {
                let omega = frequency?;
                let fx: Vec<f64> = self.state_jacobian(z).iter().copied().collect();
                let params = self.eval.parameters_at(z);
                let normal_form =
                    lyapunov_coefficients(self.eval.problem(), &z[..n], &params, &fx, omega)
                        .map(|(_, l2)| vec![("l2".to_owned(), l2)])
                        .unwrap_or_default();
                Some(Found {
                    kind: SpecialKind::GH,
                    normal_form,
                    frequency: Some(omega),
                })
            }
            HH => {
                frequency?;
                hopf_pair_frequency(&without_pair(ev, z[n + 2]))?;
                Some(Found {
                    kind: SpecialKind::HH,
                    normal_form: Vec::new(),
                    frequency,
                })
            }
            _ => None,
        }
    }
}

/// Continues the Hopf curve through the Hopf point `(start_x, params)` with critical
/// frequency `omega` in the parameters `free1` (first, bounded by
/// `settings.param_min/max`) and `free2` (bounded by `bounds2`). The start is corrected
/// onto the curve first; forward means that `free1` increases at the start. The curve
/// continues through Bogdanov-Takens points into neutral saddles (`kappa < 0`). Detects
/// and locates BT (coefficients `a`, `b`), zero-Hopf (ZH), generalised Hopf (GH, `l1 = 0`)
/// (second Lyapunov coefficient `l2`) and double Hopf (HH) points.
#[allow(clippy::too_many_arguments)]
pub fn continue_hopf_curve(
    problem: &dyn DynProblem,
    params: &[f64],
    free1: usize,
    free2: usize,
    start_x: &[f64],
    omega: f64,
    settings: &Settings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
    super::check_inputs(problem, params, free1, free2, start_x, settings, bounds2)?;
    if problem.info().dim() < 2 {
        return Err(ContinuationError::NoHopfPoints {
            problem: problem.info().name.clone(),
        });
    }
    if !omega.is_finite() || omega <= 0.0 {
        return Err(ContinuationError::InvalidValue {
            name: "Hopf frequency omega".into(),
            value: omega,
            requirement: "positive".into(),
        });
    }
    let eval = Eval2::new(problem, params, free1, free2);
    let z: Vec<f64> = start_x
        .iter()
        .copied()
        .chain([params[free1], params[free2], omega * omega])
        .collect();
    let mut sys = HopfSystem::new(eval, &z).ok_or(ContinuationError::SingularStart)?;
    super::run_curve(
        problem,
        params,
        [free1, free2],
        &mut sys,
        &z,
        settings,
        bounds2,
        "hopf",
        |z, ev| without_pair(ev, z[z.len() - 1]),
    )
}
