//! The curves of one run, found by [`continuation::explore::explore`]: deflated Newton at
//! sample values of the parameter and Newton with the parameter free, from pseudo-random
//! guesses in the box `[-1, 1]^4` of `(p1, q1, p2, q2)`; every root not on a traced curve
//! is continued both ways. The curves are then put in a canonical order (open before
//! closed, each group by its largest front amplitude), so that their numbers and file names
//! do not depend on which guess reached a curve first.

use std::time::Instant;

use continuation::explore::{explore, CurveKind, ExploreOptions, ExploreStats};
use continuation::{Branch, DynProblem};

use super::thesis::RunSpec;
use super::ReproduceError;
use crate::HalfCar;

/// How many guesses the curve search uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeedDensity {
    /// The search of the committed figures.
    Full,
    /// Fewer samples and guesses, for quick runs and tests (may miss a curve the full
    /// search finds).
    Reduced,
}

/// Half-width of the guess box around the zero state (the `explore` command's default box
/// for the half cars, whose start is the zero state).
pub const GUESS_BOX: f64 = 1.0;
/// Continuation steps per direction.
pub const MAX_STEPS: usize = 20_000;

/// The options of the search of `spec`.
pub fn explore_options(spec: &RunSpec, density: SeedDensity) -> ExploreOptions {
    let mut o = ExploreOptions::new(vec![(-GUESS_BOX, GUESS_BOX); 4], spec.min, spec.max);
    match density {
        SeedDensity::Full => {
            o.samples = 20;
            o.guesses = 100;
        }
        SeedDensity::Reduced => {
            o.samples = 10;
            o.guesses = 40;
        }
    }
    let s = &mut o.settings;
    s.ds = spec.ds;
    s.ds_max = spec.ds_max;
    s.max_steps = MAX_STEPS;
    o
}

/// One traced curve.
#[derive(Clone, Debug)]
pub struct Curve {
    /// The branch.
    pub branch: Branch,
    /// Open or closed, as `explore` reports it.
    pub kind: CurveKind,
    /// The root it was continued from, `(p1, q1, p2, q2, parameter)`.
    pub seed: Vec<f64>,
    /// Its branch file name: `<run id>-curve<k>.json`, `k` from 1 in the canonical order.
    pub file: String,
}

impl Curve {
    /// Whether the curve is closed (an isola when not connected to another branch).
    pub fn is_closed(&self) -> bool {
        self.kind == CurveKind::Closed
    }

    /// Largest value of the derived quantity `name` on the curve.
    pub fn largest(&self, name: &str) -> f64 {
        self.branch
            .points
            .iter()
            .filter_map(|p| self.branch.quantity(p, name))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The curves of one run.
#[derive(Clone, Debug)]
pub struct RunCurves {
    /// The curves in canonical order.
    pub curves: Vec<Curve>,
    /// The options of the search.
    pub options: ExploreOptions,
    /// The counts of the search.
    pub stats: ExploreStats,
    /// Wall-clock time of the search.
    pub seconds: f64,
}

/// The problem of `spec` and its parameter vector (the fixed parameters set) with the index
/// of the free parameter.
pub fn problem_of(spec: &RunSpec) -> Result<(HalfCar, Vec<f64>, usize), ReproduceError> {
    let problem = HalfCar::new(spec.case);
    let info = problem.info();
    let unknown = |name: &str| ReproduceError::UnknownParameter {
        run: spec.id,
        name: name.to_owned(),
    };
    let free = info
        .parameter_index(spec.free)
        .ok_or_else(|| unknown(spec.free))?;
    let mut params = info.default_parameters();
    for (name, value) in spec.fixed {
        let i = info.parameter_index(name).ok_or_else(|| unknown(name))?;
        params[i] = *value;
    }
    Ok((problem, params, free))
}

/// Finds and traces every curve of `spec`.
pub fn search(spec: &RunSpec, density: SeedDensity) -> Result<RunCurves, ReproduceError> {
    let started = Instant::now();
    let (problem, params, free) = problem_of(spec)?;
    let options = explore_options(spec, density);
    let found =
        explore(&problem, &params, free, &options).map_err(|source| ReproduceError::Explore {
            run: spec.id,
            source,
        })?;
    let mut curves: Vec<Curve> = found
        .curves
        .into_iter()
        .map(|c| Curve {
            branch: c.branch,
            kind: c.kind,
            seed: c.seed,
            file: String::new(),
        })
        .collect();
    canonical_order(&mut curves);
    for (k, c) in curves.iter_mut().enumerate() {
        c.file = curve_file(spec, k);
    }
    Ok(RunCurves {
        curves,
        options,
        stats: found.stats,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Open curves before closed ones; within each, by the largest front amplitude, then by the
/// lowest parameter value reached.
fn canonical_order(curves: &mut [Curve]) {
    let lowest = |c: &Curve| {
        c.branch
            .points
            .iter()
            .map(|p| p.parameter)
            .fold(f64::INFINITY, f64::min)
    };
    curves.sort_by(|a, b| {
        a.is_closed()
            .cmp(&b.is_closed())
            .then(a.largest("a1").total_cmp(&b.largest("a1")))
            .then(lowest(a).total_cmp(&lowest(b)))
    });
}

/// Branch file name of curve `k` (from 0) of `spec`.
pub fn curve_file(spec: &RunSpec, k: usize) -> String {
    format!("{}-curve{}.json", spec.id, k + 1)
}

/// Branch file name of the cycle family from the Hopf point `label` on curve `k` (from 0).
pub fn cycle_file(spec: &RunSpec, k: usize, label: &str) -> String {
    format!("{}-curve{}-{label}-cycles.json", spec.id, k + 1)
}

/// Whether `name` is a branch file of `spec` by the naming above (curve or cycle family),
/// so that the files of an earlier run with more curves can be recognised and removed.
pub fn is_run_file(spec: &RunSpec, name: &str) -> bool {
    name.strip_prefix(spec.id)
        .and_then(|rest| rest.strip_prefix("-curve"))
        .and_then(|rest| rest.strip_suffix(".json"))
        .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::thesis::figures;

    #[test]
    fn file_names_are_recognised_and_others_are_not() {
        let spec = &figures()[0].runs[0];
        assert_eq!(curve_file(spec, 0), "halfcar-1to1-sigma-curve1.json");
        assert!(is_run_file(spec, &curve_file(spec, 11)));
        assert!(is_run_file(spec, &cycle_file(spec, 1, "H1")));
        for other in [
            "halfcar-1to1-sigma-curveX.json",
            "halfcar-1to1-sigma-curve1.json.tmp",
            "halfcar-1to3-primary-sigma1-curve1.json",
            "REPORT.md",
        ] {
            assert!(!is_run_file(spec, other), "{other}");
        }
    }
}
