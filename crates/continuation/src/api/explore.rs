//! The search for every branch of equilibria in a parameter range, isolas included
//! ([`crate::explore::explore`]), set up by name: the guess box around the start state
//! or per variable, the seeds, the parallelism and the continuation settings.

use crate::deflation::RootSearch;
use crate::error::ContinuationError;
use crate::explore::{explore, Exploration, ExploreOptions};
use crate::problem::DynProblem;

use super::names::{parameter_index, parameters, start_state, variable_index};

/// Every branch of equilibria of a problem over a range of one parameter. The guesses of
/// deflated Newton fill a box: by default `start +- scale max(1, |start|)` per variable
/// (the problem's start state, changed by [`start`](Self::start)), or the interval given
/// by [`guess_box`](Self::guess_box).
///
/// The isola `(x - 2)^2 + (mu / 0.5)^2 = 1` of `x' = 1 - (x - 2)^2 - 4 mu^2`, away from
/// the guess box's centre, is found and closed:
///
/// ```
/// use continuation::explore::CurveKind;
/// use continuation::{Explore, Problem, ProblemInfo, Scalar};
///
/// struct Isola(ProblemInfo);
/// impl Problem for Isola {
///     fn info(&self) -> &ProblemInfo { &self.0 }
///     fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
///         let d = x[0] - 2.0;
///         f[0] = -(d * d) - p[0] * p[0] * 4.0 + 1.0;
///     }
/// }
/// let isola = Isola(ProblemInfo::builder("isola").variable("x", 0.0).parameter("mu", 0.0, "").build()?);
/// let found = Explore::new(&isola, "mu", -1.0, 1.0).guess_box("x", -1.0, 4.0).samples(8).run()?;
/// assert_eq!(found.curves.len(), 1);
/// assert_eq!(found.curves[0].kind, CurveKind::Closed);
/// # Ok::<(), continuation::ContinuationError>(())
/// ```
#[derive(Clone)]
pub struct Explore<'a> {
    problem: &'a dyn DynProblem,
    parameter: String,
    sets: Vec<(String, f64)>,
    starts: Vec<(String, f64)>,
    boxes: Vec<(String, f64, f64)>,
    scale: f64,
    options: ExploreOptions,
}

impl<'a> Explore<'a> {
    /// The exploration of `problem` in the parameter `parameter` over `[min, max]` (both
    /// finite), with the default options of [`ExploreOptions`].
    pub fn new(problem: &'a dyn DynProblem, parameter: &str, min: f64, max: f64) -> Self {
        Explore {
            problem,
            parameter: parameter.to_owned(),
            sets: Vec::new(),
            starts: Vec::new(),
            boxes: Vec::new(),
            scale: 1.0,
            options: ExploreOptions::new(Vec::new(), min, max),
        }
    }

    /// Sets the parameter `name` (the parameters other than the explored one keep their
    /// value throughout).
    pub fn set(mut self, name: &str, value: f64) -> Self {
        self.sets.push((name.to_owned(), value));
        self
    }

    /// Moves the centre of the default guess box of the variable `name`.
    pub fn start(mut self, name: &str, value: f64) -> Self {
        self.starts.push((name.to_owned(), value));
        self
    }

    /// Half-width of the default guess box: `start +- scale max(1, |start|)` (default 1).
    pub fn scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// The guesses of the variable `name` lie in `[low, high]` (replaces its default box).
    pub fn guess_box(mut self, name: &str, low: f64, high: f64) -> Self {
        self.boxes.push((name.to_owned(), low, high));
        self
    }

    /// Parameter values at which roots are sought ([`ExploreOptions::samples`]).
    pub fn samples(mut self, samples: usize) -> Self {
        self.options.samples = samples;
        self
    }

    /// Starting guesses per parameter value ([`ExploreOptions::guesses`]).
    pub fn guesses(mut self, guesses: usize) -> Self {
        self.options.guesses = guesses;
        self
    }

    /// Seed of the pseudo-random guesses ([`ExploreOptions::seed`]).
    pub fn seed(mut self, seed: u64) -> Self {
        self.options.seed = seed;
        self
    }

    /// Options of deflated Newton ([`ExploreOptions::search`]).
    pub fn search(mut self, search: RootSearch) -> Self {
        self.options.search = search;
        self
    }

    /// A root within this many segment lengths of a traced curve lies on it
    /// ([`ExploreOptions::merge_tolerance`]).
    pub fn merge_tolerance(mut self, tolerance: f64) -> Self {
        self.options.merge_tolerance = tolerance;
        self
    }

    /// Whether Newton also runs with the parameter free from every guess
    /// ([`ExploreOptions::free_parameter`]).
    pub fn free_parameter(mut self, free: bool) -> Self {
        self.options.free_parameter = free;
        self
    }

    /// Continuations started together ([`ExploreOptions::batch`]).
    pub fn batch(mut self, batch: usize) -> Self {
        self.options.batch = batch;
        self
    }

    /// Worker threads ([`ExploreOptions::threads`]; default: the current rayon pool).
    pub fn threads(mut self, threads: usize) -> Self {
        self.options.threads = Some(threads);
        self
    }

    /// Replaces the continuation settings by `settings`, except the range (the one given
    /// to [`new`](Self::new)) and the direction (always both ways).
    pub fn settings(mut self, settings: crate::Settings) -> Self {
        let old = &self.options.settings;
        self.options.settings = crate::Settings {
            param_min: old.param_min,
            param_max: old.param_max,
            direction: old.direction,
            ..settings
        };
        self
    }

    step_setters!();

    /// Runs the exploration. Errors only for unusable input (an unknown name, an empty
    /// range or box, a bad option); a root whose continuation cannot start is counted in
    /// the statistics.
    pub fn run(&self) -> Result<Exploration, ContinuationError> {
        let info = self.problem.info();
        let free = parameter_index(info, &self.parameter)?;
        let params = parameters(info, &self.sets)?;
        explore(self.problem, &params, free, &self.options()?)
    }

    /// The engine options the run uses, with the guess box worked out: what a caller
    /// records beside the curves. Errors for a bad scale or an unknown variable.
    pub fn options(&self) -> Result<ExploreOptions, ContinuationError> {
        let info = self.problem.info();
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(ContinuationError::InvalidSetting {
                name: "scale".into(),
                value: self.scale,
                requirement: "positive and finite".into(),
            });
        }
        let mut bounds: Vec<(f64, f64)> = start_state(info, &self.starts)?
            .iter()
            .map(|&s| {
                let h = self.scale * s.abs().max(1.0);
                (s - h, s + h)
            })
            .collect();
        for (name, low, high) in &self.boxes {
            bounds[variable_index(info, name)?] = (*low, *high);
        }
        Ok(ExploreOptions {
            bounds,
            ..self.options.clone()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::test_problems::cusp;

    #[test]
    fn the_default_box_surrounds_the_start_and_a_named_box_replaces_it() {
        let problem = cusp();
        let setup = Explore::new(&problem, "mu", -1.0, 1.0)
            .set("lambda", 1.0)
            .start("x", 0.5)
            .scale(2.0)
            .samples(4)
            .guesses(6)
            .threads(1);
        let found = setup.run().unwrap();
        // start 0.5 +- 2 max(1, 0.5): the box [-1.5, 2.5].
        let mut options = ExploreOptions::new(vec![(-1.5, 2.5)], -1.0, 1.0);
        options.samples = 4;
        options.guesses = 6;
        options.threads = Some(1);
        let direct = explore(&problem, &[-1.0, 1.0], 0, &options).unwrap();
        assert_eq!(found.stats, direct.stats);
        assert_eq!(setup.options().unwrap().bounds, options.bounds);
        assert_eq!(found.curves.len(), direct.curves.len());
        for (a, b) in found.curves.iter().zip(&direct.curves) {
            assert_eq!(a.branch, b.branch);
        }
        // The S-shaped branch of the cusp at lambda = 1 is one curve.
        assert_eq!(found.curves.len(), 1);
        let boxed = setup
            .clone()
            .guess_box("x", -1.5, 2.5)
            .scale(7.0)
            .run()
            .unwrap();
        assert_eq!(boxed.stats, direct.stats);
    }

    #[test]
    fn bad_names_and_options_are_typed_errors() {
        let problem = cusp();
        let setup = Explore::new(&problem, "mu", -1.0, 1.0);
        assert!(matches!(
            setup.clone().scale(0.0).run().unwrap_err(),
            ContinuationError::InvalidSetting { name, .. } if name == "scale"
        ));
        assert!(matches!(
            setup.clone().guess_box("y", 0.0, 1.0).run().unwrap_err(),
            ContinuationError::UnknownVariable { name, .. } if name == "y"
        ));
        assert!(matches!(
            setup.clone().guess_box("x", 1.0, 0.0).run().unwrap_err(),
            ContinuationError::EmptyRange { what, .. } if what == "guess box of x"
        ));
        assert!(matches!(
            Explore::new(&problem, "mu", 1.0, -1.0).run().unwrap_err(),
            ContinuationError::EmptyRange { what, .. } if what == "explored range"
        ));
        assert!(matches!(
            setup.samples(0).run().unwrap_err(),
            ContinuationError::InvalidSetting { name, .. } if name == "samples"
        ));
    }
}
