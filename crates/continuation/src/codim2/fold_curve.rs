//! The fold curve: unknowns `z = (x, p1, p2)`, equations `f = 0`, `g = 0`, with `g` from
//! the bordered system `[[f_x, b], [c^T, 0]] [v; g] = [0; 1]` (see the module docs).

use nalgebra::{Complex, DMatrix, DMatrixViewMut, DVector};

use super::coefficients::{bogdanov_takens_coefficients, cusp_coefficient};
use super::curve::{DefiningSystem, Found};
use super::eval2::Eval2;
use crate::branch::{Branch, SpecialKind};
use crate::corrector::ExtendedSystem;
use crate::error::ContinuationError;
use crate::linalg::{eigenvalues, real_null_vectors};
use crate::problem::DynProblem;
use crate::settings::Settings;

const CP: usize = 0;
const BT: usize = 1;
const ZH: usize = 2;

/// Solutions of the bordered system and its transpose at one point.
#[derive(Clone)]
struct Bordered {
    f: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
    g: f64,
}

/// The minimally augmented fold system with its borders and buffers.
pub(crate) struct FoldSystem<'a, P: ?Sized> {
    eval: Eval2<'a, P>,
    n: usize,
    /// Column border (close to the left null vector).
    b: Vec<f64>,
    /// Row border (close to the right null vector).
    c: Vec<f64>,
    jac: DMatrix<f64>,
    dfx: DMatrix<f64>,
    bordered_m: DMatrix<f64>,
    /// The last point solved for with the current borders, and its solution (`jac` then
    /// holds its Jacobian): the corrector's last residual, the tangent, the tests and the
    /// border update all come at the same point.
    last: Option<(Vec<f64>, Bordered)>,
}

impl<'a, P: DynProblem + ?Sized> FoldSystem<'a, P> {
    fn new(eval: Eval2<'a, P>, z: &[f64]) -> Option<Self> {
        let n = eval.dim();
        let mut sys = FoldSystem {
            eval,
            n,
            b: vec![0.0; n],
            c: vec![0.0; n],
            jac: DMatrix::zeros(n, n + 2),
            dfx: DMatrix::zeros(n, n + 2),
            bordered_m: DMatrix::zeros(n + 1, n + 1),
            last: None,
        };
        let mut f = vec![0.0; n];
        sys.eval.jacobian(z, &mut f, &mut sys.jac);
        let (q, p) = real_null_vectors(&sys.jac.columns(0, n).into_owned())?;
        sys.c = q.iter().copied().collect();
        sys.b = p.iter().copied().collect();
        Some(sys)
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
        let m = &mut self.bordered_m;
        m.view_mut((0, 0), (n, n))
            .copy_from(&self.jac.columns(0, n));
        for i in 0..n {
            m[(i, n)] = self.b[i];
            m[(n, i)] = self.c[i];
        }
        m[(n, n)] = 0.0;
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let vg = m.clone().lu().solve(&rhs)?;
        let wh = m.transpose().lu().solve(&rhs)?;
        if vg.iter().chain(wh.iter()).any(|v| !v.is_finite()) {
            return None;
        }
        let sys = Bordered {
            f,
            v: vg.rows(0, n).iter().copied().collect(),
            w: wh.rows(0, n).iter().copied().collect(),
            g: vg[n],
        };
        self.last = Some((z.to_vec(), sys.clone()));
        Some(sys)
    }

    fn fx(&self) -> Vec<f64> {
        self.jac.columns(0, self.n).iter().copied().collect()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The eigenvalues other than the one closest to zero.
pub(crate) fn without_zero(ev: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let k = (0..ev.len())
        .min_by(|&i, &j| ev[i].norm().total_cmp(&ev[j].norm()))
        .unwrap_or(0);
    ev.iter()
        .enumerate()
        .filter(|&(i, _)| i != k)
        .map(|(_, z)| *z)
        .collect()
}

/// `prod_{i<j} (lambda_i + lambda_j)` (real for a real spectrum), `None` below two values.
pub(crate) fn pair_sum_product(ev: &[Complex<f64>]) -> Option<f64> {
    if ev.len() < 2 {
        return None;
    }
    let mut prod = Complex::new(1.0, 0.0);
    for i in 0..ev.len() {
        for j in i + 1..ev.len() {
            prod *= ev[i] + ev[j];
        }
    }
    Some(prod.re)
}

/// The frequency of the pair with the smallest `|lambda_i + lambda_j|` if it is a complex
/// conjugate pair (a Hopf pair), `None` for a real pair (a neutral saddle).
pub(crate) fn hopf_pair_frequency(ev: &[Complex<f64>]) -> Option<f64> {
    let mut best = (0, 0, f64::INFINITY);
    for i in 0..ev.len() {
        for j in i + 1..ev.len() {
            let s = (ev[i] + ev[j]).norm();
            if s < best.2 {
                best = (i, j, s);
            }
        }
    }
    if best.2 == f64::INFINITY {
        return None;
    }
    let (li, lj) = (ev[best.0], ev[best.1]);
    let scale = 1.0 + li.norm();
    (li.im.abs() > 1e-8 * scale && (li - lj.conj()).norm() < 1e-6 * scale).then(|| li.im.abs())
}

impl<P: DynProblem + ?Sized> ExtendedSystem for FoldSystem<'_, P> {
    fn evaluate(&mut self, z: &[f64], res: &mut [f64], jac: Option<&mut [f64]>) -> bool {
        let n = self.n;
        let Some(sys) = self.bordered(z) else {
            return false;
        };
        res[..n].copy_from_slice(&sys.f);
        res[n] = sys.g;
        if let Some(jac) = jac {
            // The top rows of the corrector's square matrix (leading dimension: unknowns).
            let unknowns = n + 2;
            let mut jac = DMatrixViewMut::from_slice_with_strides_mut(
                jac,
                unknowns - 1,
                unknowns,
                1,
                unknowns,
            );
            jac.view_mut((0, 0), (n, n + 2)).copy_from(&self.jac);
            // g_z = -w^T (f_x)_z v.
            self.eval
                .jacobian_times_derivative(z, &sys.v, &mut self.dfx);
            for k in 0..n + 2 {
                jac[(n, k)] = -dot(&sys.w, self.dfx.column(k).as_slice());
            }
        }
        res.iter().all(|v| v.is_finite())
    }
}

impl<P: DynProblem + ?Sized> DefiningSystem for FoldSystem<'_, P> {
    fn state_dim(&self) -> usize {
        self.n
    }

    fn update_borders(&mut self, z: &[f64]) -> bool {
        let Some(sys) = self.bordered(z) else {
            return false;
        };
        let (nv, nw) = (norm(&sys.v), norm(&sys.w));
        if nv == 0.0 || nw == 0.0 {
            return false;
        }
        self.c = sys.v.iter().map(|x| x / nv).collect();
        self.b = sys.w.iter().map(|x| x / nw).collect();
        self.last = None;
        true
    }

    fn test_count(&self) -> usize {
        3
    }

    fn analyze(&mut self, z: &[f64]) -> (Vec<Complex<f64>>, Vec<Option<f64>>) {
        let n = self.n;
        let Some(sys) = self.bordered(z) else {
            return (Vec::new(), vec![None; 3]);
        };
        let ev = eigenvalues(&self.fx(), n).unwrap_or_default();
        let (nv, nw) = (norm(&sys.v), norm(&sys.w));
        let ve: Vec<f64> = sys.v.iter().copied().chain([0.0, 0.0]).collect();
        let mut bvv = vec![0.0; n];
        self.eval.second(z, &ve, &ve, &mut bvv);
        let cp = dot(&sys.w, &bvv) / (nw * nv * nv);
        let bt = dot(&sys.w, &sys.v) / (nw * nv);
        let zh = if ev.len() == n {
            pair_sum_product(&without_zero(&ev))
        } else {
            None
        };
        (ev, vec![Some(cp), Some(bt), zh])
    }

    fn special(&mut self, test: usize, z: &[f64], ev: &[Complex<f64>]) -> Option<Found> {
        let sys = self.bordered(z)?;
        let fx = self.fx();
        let (mut eval, y) = self.eval.frozen(z);
        match test {
            CP => {
                let c = cusp_coefficient(&mut eval, &y, &fx, &sys.v, &sys.w)?;
                Some(Found {
                    kind: SpecialKind::CP,
                    normal_form: vec![("c".into(), c)],
                    frequency: None,
                })
            }
            BT => {
                let (a, b) = bogdanov_takens_coefficients(&mut eval, &y, &fx, &sys.v, &sys.w)?;
                Some(Found {
                    kind: SpecialKind::BT,
                    normal_form: vec![("a".into(), a), ("b".into(), b)],
                    frequency: None,
                })
            }
            ZH => {
                let omega = hopf_pair_frequency(&without_zero(ev))?;
                Some(Found {
                    kind: SpecialKind::ZH,
                    normal_form: Vec::new(),
                    frequency: Some(omega),
                })
            }
            _ => None,
        }
    }
}

/// Continues the fold curve through the fold `(start_x, params)` in the parameters
/// `free1` (first, bounded by `settings.param_min/max`) and `free2` (bounded by
/// `bounds2`). `params` holds every parameter value at the fold. The start is corrected
/// onto the curve first. Forward means that `free1` increases at the start. Detects and
/// locates cusp (CP, coefficient `c`), Bogdanov-Takens (BT, `a` and `b`) and zero-Hopf
/// (ZH) points; the returned branch has both parameters in every point's `parameters`.
pub fn continue_fold_curve(
    problem: &dyn DynProblem,
    params: &[f64],
    free1: usize,
    free2: usize,
    start_x: &[f64],
    settings: &Settings,
    bounds2: (f64, f64),
) -> Result<Branch, ContinuationError> {
    super::check_inputs(problem, params, free1, free2, start_x, settings, bounds2)?;
    let eval = Eval2::new(problem, params, free1, free2);
    let z: Vec<f64> = start_x
        .iter()
        .copied()
        .chain([params[free1], params[free2]])
        .collect();
    let mut sys = FoldSystem::new(eval, &z).ok_or(ContinuationError::SingularStart)?;
    super::run_curve(
        problem,
        params,
        [free1, free2],
        &mut sys,
        &z,
        settings,
        bounds2,
        "fold",
        |_, ev| without_zero(ev),
    )
}
