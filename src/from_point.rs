//! The special point of a branch file that a run starts from (`continue BRANCH.json --from
//! LABEL`): the file read and checked, the point found, its problem resolved, its
//! parameters gathered, and the point itself re-verified against the problem before any
//! run trusts it.

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::branch::{ModelSource, NamedValues, Profile};
use continuation::{
    Branch, DynProblem, FromPoint, LongPeriodCycle, ProblemInfo, Settings, SpecialKind,
    SpecialPoint,
};
use nalgebra::DMatrix;
use num_dual::Dual64;

/// A special point of a branch file together with the problem it belongs to.
pub struct LoadedPoint {
    /// The problem of the branch file (built in, or the `--model` file).
    pub problem: Box<dyn DynProblem>,
    /// The branch file the point comes from.
    pub source: Branch,
    /// The special point named by `--from`.
    pub point: SpecialPoint,
    /// Every parameter value at the point, in the problem's order.
    pub params: Vec<f64>,
    /// The model text the runs from the point carry (the branch file's, or `--model`'s).
    pub model: Option<ModelSource>,
}

impl LoadedPoint {
    /// Index of the parameter called `name`, or an error listing the problem's parameters.
    pub fn parameter_index(&self, name: &str) -> Result<usize> {
        crate::assign::parameter_index(self.problem.info(), name)
    }

    /// The engine's run from this point in `param`, with `settings`.
    pub fn run(&self, param: &str, settings: Settings) -> FromPoint<'_> {
        FromPoint::new(self.problem.as_ref(), &self.source, &self.point.label)
            .parameter(param)
            .settings(settings)
    }
}

/// Reads the branch file, finds the point `label` and the problem, and gathers the
/// parameter values at the point.
pub fn load(path: &Path, label: &str, model: &Option<String>, param: &str) -> Result<LoadedPoint> {
    if !path.exists() {
        let hint =
            match crate::registry::find(&path.to_string_lossy()) {
                Ok(problem) => {
                    format!(
                "; '{0}' is a problem: compute its branch first, e.g. `bifurcar continue {0} \
                 --param {1} --out {0}.json`, then start from a special point of that file",
                problem.info().name,
                problem.info().parameters.first().map_or("P", |p| p.name.as_str())
            )
                }
                Err(_) => format!("; there is no file {}", path.display()),
            };
        bail!("--from {label} needs a branch file (JSON) as the first argument{hint}");
    }
    let source = crate::branch_file::read(path)?;
    let point = source
        .special_points
        .iter()
        .find(|sp| sp.label == label)
        .cloned()
        .with_context(|| {
            let labels: Vec<&str> = source
                .special_points
                .iter()
                .map(|s| s.label.as_str())
                .collect();
            format!(
                "{}: no special point '{label}'; the file has: {}",
                path.display(),
                if labels.is_empty() {
                    "none".to_owned()
                } else {
                    labels.join(", ")
                }
            )
        })?;
    let (problem, model) = problem(path, &source, model)?;
    let info = problem.info();
    if info.variables != source.variables {
        bail!(
            "{}: the branch has variables [{}], problem '{}' has [{}]",
            path.display(),
            source.variables.join(", "),
            info.name,
            info.variables.join(", ")
        );
    }
    let params = point_parameters(
        path,
        info,
        &source,
        point.parameters.as_ref(),
        point.parameter,
    )?;
    let from = LoadedPoint {
        problem,
        source,
        point,
        params,
        model,
    };
    from.parameter_index(param)?;
    verify(&from, path)?;
    Ok(from)
}

/// A cycle of a cycle branch file that a homoclinic curve starts from
/// (`--from N|last|LABEL --homoclinic`).
pub struct LoadedCycle {
    /// The problem of the branch file.
    pub problem: Box<dyn DynProblem>,
    /// The branch file the cycle comes from.
    pub source: Branch,
    /// The cycle as messages name it: `point 12` or its label.
    pub name: String,
    /// Every parameter value at the cycle, in the problem's order.
    pub params: Vec<f64>,
    /// The cycle's profile and period (its parameter is that of `--param`).
    pub cycle: LongPeriodCycle,
    /// The model text the run carries.
    pub model: Option<ModelSource>,
}

/// Reads the cycle branch file and its point `from` (a point index, `last`, or a special
/// point's label), which must be a cycle with its profile stored; `param` is the first
/// continuation parameter of the run from it.
pub fn load_cycle(
    path: &Path,
    from: &str,
    model: &Option<String>,
    param: &str,
) -> Result<LoadedCycle> {
    if !path.exists() {
        bail!(
            "--from {from} --homoclinic needs a cycle branch file (JSON) as the first argument; there is no file {}",
            path.display()
        );
    }
    let source = crate::branch_file::read(path)?;
    let shown = path.display();
    let count = source.points.len();
    type Fields<'b> = (
        String,
        f64,
        Option<&'b NamedValues>,
        Option<f64>,
        Option<&'b Profile>,
    );
    let fields: Fields = if from == "last" || from.parse::<usize>().is_ok() {
        let index = if from == "last" {
            count
                .checked_sub(1)
                .with_context(|| format!("{shown}: the branch has no points"))?
        } else {
            from.parse::<usize>().expect("checked above")
        };
        let p = source.points.get(index).with_context(|| {
            format!(
                "{shown}: point index {index} is out of range: the branch has {count} points (0 to {})",
                count.saturating_sub(1)
            )
        })?;
        (
            format!("point {index}"),
            p.parameter,
            p.parameters.as_ref(),
            p.period,
            p.profile.as_ref(),
        )
    } else {
        let s = source
            .special_points
            .iter()
            .find(|s| s.label == from)
            .with_context(|| {
                format!("{shown}: no point '{from}': --from takes a point index (0 to {}), last, or a special point's label", count.saturating_sub(1))
            })?;
        (
            s.label.clone(),
            s.parameter,
            s.parameters.as_ref(),
            s.period,
            s.profile.as_ref(),
        )
    };
    let (name, parameter, own, period, profile) = fields;
    let Some(period) = period else {
        bail!("{shown}: {name} is no cycle (it has no period): --homoclinic starts from a long-period cycle of a cycle branch");
    };
    let Some(profile) = profile.cloned() else {
        bail!(
            "{shown}: {name} has no stored orbit profile: a cycle branch stores it at every k-th point (--profile-every), at special points and at both ends; start from one of those, e.g. --from last"
        );
    };
    let own = own.cloned();
    let (problem, model) = self::problem(path, &source, model)?;
    let info = problem.info();
    if info.variables != source.variables {
        bail!(
            "{shown}: the branch has variables [{}], problem '{}' has [{}]",
            source.variables.join(", "),
            info.name,
            info.variables.join(", ")
        );
    }
    let params = point_parameters(path, info, &source, own.as_ref(), parameter)?;
    let first = crate::assign::parameter_index(info, param)?;
    let cycle = LongPeriodCycle {
        profile,
        period,
        parameter: params[first],
    };
    Ok(LoadedCycle {
        problem,
        source,
        name,
        params,
        cycle,
        model,
    })
}

/// Every parameter of `info` at a point of the branch file `source`: the defaults, then the
/// file's fixed values, then the point's own `parameters` (codim-2 points) or else its
/// continuation parameter's value `parameter`. An error names a parameter the problem does
/// not have.
pub fn point_parameters(
    path: &Path,
    info: &ProblemInfo,
    source: &Branch,
    own: Option<&NamedValues>,
    parameter: f64,
) -> Result<Vec<f64>> {
    let mut params = info.default_parameters();
    for (name, value) in source
        .parameters
        .0
        .iter()
        .chain(own.iter().flat_map(|p| p.0.iter()))
    {
        match info.parameter_index(name) {
            Some(i) => params[i] = *value,
            None => bail!(
                "{}: parameter '{name}' is not a parameter of problem '{}'",
                path.display(),
                info.name
            ),
        }
    }
    if own.is_none() {
        let i = info
            .parameter_index(&source.continuation_parameter)
            .with_context(|| {
                format!(
                    "{}: continuation parameter '{}' is not a parameter of problem '{}'",
                    path.display(),
                    source.continuation_parameter,
                    info.name
                )
            })?;
        params[i] = parameter;
    }
    Ok(params)
}

/// The problem of the branch file: the `--model` file (checked against the model the
/// branch embeds, if any), else the embedded model, else the built-in problem.
fn problem(
    path: &Path,
    source: &Branch,
    model: &Option<String>,
) -> Result<(Box<dyn DynProblem>, Option<ModelSource>)> {
    let shown = path.display();
    let embedded = source.model.as_ref();
    if let Some(embedded) = embedded {
        crate::model_source::check_hash(embedded, &shown.to_string())?;
    }
    let (problem, text): (Box<dyn DynProblem>, _) = match (model, embedded) {
        (Some(file), _) => {
            let sizes = embedded.map_or(&[][..], |e| &e.sizes[..]);
            let (problem, text) = crate::registry::resolve_with_model(file, sizes)?;
            if let Some(embedded) = embedded {
                let Some(given) = &text else {
                    bail!("{shown}: the branch embeds its model file; --model {file} is not a model file");
                };
                if let Some(difference) =
                    crate::model_source::first_difference(&embedded.text, &given.text)
                {
                    bail!(
                        "{shown}: --model {file} is not the model the branch was computed \
                         from: {difference}; leave out --model to use the embedded one"
                    );
                }
            }
            (problem, text)
        }
        (None, Some(embedded)) => {
            let problem = model::ModelProblem::parse_sized(
                &embedded.text,
                &format!("{shown} (embedded model)"),
                &source.problem,
                &embedded.sizes,
            )?;
            (Box::new(problem), Some(embedded.clone()))
        }
        (None, None) => {
            let problem = crate::registry::find(&source.problem).with_context(|| {
                format!(
                    "{shown}: problem '{}' is not built in; name its model file with --model FILE.toml",
                    source.problem
                )
            })?;
            (problem, None)
        }
    };
    if problem.info().name != source.problem {
        match model {
            Some(file) => bail!(
                "{shown}: the branch comes from problem '{}', but model file {file} defines '{}'",
                source.problem,
                problem.info().name
            ),
            None => bail!(
                "{shown}: the branch comes from problem '{}', but its embedded model defines '{}'",
                source.problem,
                problem.info().name
            ),
        }
    }
    Ok((problem, text))
}

/// Largest `|f(x, p)|` (max-norm, relative to `max(1, |x|)`) at a stored fold, Hopf or
/// branch point: the engine locates them to a residual near 1e-10 and the file keeps every
/// digit, so a larger one means the point was edited or belongs to another problem.
pub const START_RESIDUAL: f64 = 1e-6;

/// `(|f(x, p)|, bound)` when `(x, p)` is no equilibrium of `problem`: the max-norm of
/// `f` (NaN when any component is NaN) exceeds the bound [`START_RESIDUAL`] times
/// `max(1, |x|)`; `None` when it is one.
pub fn off_equilibrium(problem: &dyn DynProblem, x: &[f64], p: &[f64]) -> Option<(f64, f64)> {
    let mut f = vec![0.0; x.len()];
    problem.rhs_f64(x, p, &mut f);
    let bound = START_RESIDUAL * x.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    // f64::max would drop a NaN component.
    let residual = f.iter().fold(0.0_f64, |m, v| {
        if m.is_nan() || v.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    });
    (residual.is_nan() || residual > bound).then_some((residual, bound))
}

/// Largest `|Re lambda| / max(1, |lambda|)` of the critical pair at a stored Hopf point,
/// and largest relative difference between its `Im lambda` and the stored frequency.
pub const HOPF_TOLERANCE: f64 = 1e-6;

/// Re-verifies a stored equilibrium special point (LP, H, BP of an equilibrium branch)
/// against the problem: `f(x, p)` vanishes at it, and at a Hopf point `f_x` has a pair of
/// eigenvalues on the imaginary axis at the stored frequency. Points of cycle branches
/// (PD) are not equilibria and are left to the cycle run's own start.
fn verify(from: &LoadedPoint, path: &Path) -> Result<()> {
    let point = &from.point;
    if !matches!(
        point.kind,
        SpecialKind::LP | SpecialKind::H | SpecialKind::BP
    ) || point.period.is_some()
        || point.profile.is_some()
    {
        return Ok(());
    }
    let problem = from.problem.as_ref();
    let (x, p) = (&point.x, &from.params);
    if let Some((residual, bound)) = off_equilibrium(problem, x, p) {
        bail!(
            "{}: {} is not an equilibrium of problem '{}': |f(x, p)| = {residual:.3e} at its \
             stored state and parameters (at most {:.0e} expected); the file was changed or \
             belongs to another problem",
            path.display(),
            point.label,
            problem.info().name,
            bound
        );
    }
    if point.kind != SpecialKind::H {
        return Ok(());
    }
    let Some(omega) = point.frequency else {
        return Ok(());
    };
    let n = x.len();
    let schur = nalgebra::linalg::Schur::try_new(jacobian(problem, x, p), 1e-14, 100 * n.max(10));
    let Some(schur) = schur else {
        eprintln!(
            "warning: {}: the eigenvalues at {} could not be computed to check the Hopf point",
            path.display(),
            point.label
        );
        return Ok(());
    };
    let nearest = schur
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .map(|l| (l.re.abs() / l.norm().max(1.0), *l))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let ok = nearest.is_some_and(|(distance, l)| {
        distance <= HOPF_TOLERANCE && (l.im - omega).abs() <= HOPF_TOLERANCE * omega.abs().max(1.0)
    });
    if !ok {
        let found = match nearest {
            Some((_, l)) => format!(
                "the complex pair nearest the imaginary axis is {:.6e} +- {:.6e} i",
                l.re, l.im
            ),
            None => "f_x has only real eigenvalues".to_owned(),
        };
        bail!(
            "{}: {} is not a Hopf point of problem '{}' at its stored state and parameters: \
             {found}, not +- {omega:.6e} i on the imaginary axis",
            path.display(),
            point.label,
            problem.info().name
        );
    }
    Ok(())
}

/// The Jacobian `f_x` at `(x, p)`, column by column with dual numbers (exact).
fn jacobian(problem: &dyn DynProblem, x: &[f64], p: &[f64]) -> DMatrix<f64> {
    let n = x.len();
    let p: Vec<Dual64> = p.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut f = vec![Dual64::from_re(0.0); n];
    let mut jac = DMatrix::zeros(n, n);
    for j in 0..n {
        let xd: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                if i == j {
                    Dual64::from_re(v).derivative()
                } else {
                    Dual64::from_re(v)
                }
            })
            .collect();
        problem.rhs_dual(&xd, &p, &mut f);
        for i in 0..n {
            jac[(i, j)] = f[i].eps;
        }
    }
    jac
}
