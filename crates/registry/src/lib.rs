//! The built-in problems of bifurcar, gathered from the problem crates, and the lookup of
//! a problem by name or model-file path. The command line and the Python package both use
//! this one list.

#![warn(missing_docs)]

use std::path::Path;

use continuation::branch::ModelSource;
use continuation::DynProblem;
use sha2::{Digest, Sha256};

/// Why no problem was found.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// No built-in problem has this name.
    #[error("unknown problem '{name}'; built-in problems: {}", known.join(", "))]
    Unknown {
        /// The name asked for.
        name: String,
        /// The built-in names, in listing order.
        known: Vec<String>,
    },
    /// A sized family's name with a size that is no usable grid size.
    #[error("problem '{name}': {reason} (write the size as {family}:n=N, N from 1 to {max})")]
    Size {
        /// The name asked for.
        name: String,
        /// The family's name.
        family: String,
        /// The family's largest grid size.
        max: usize,
        /// What is wrong with the size.
        reason: String,
    },
    /// The model file does not read or compile.
    #[error(transparent)]
    Model(#[from] model::ModelError),
    /// The sizes after a model file's name (`FILE.toml:n=1000`) do not read.
    #[error("'{argument}': {reason} (write sizes as FILE.toml:n=1000 or FILE.toml:n=40,m=60)")]
    ModelSizes {
        /// The argument as given.
        argument: String,
        /// What is wrong with the sizes.
        reason: String,
    },
}

/// A model file's path and the sizes to compile it with, as [`model_argument`] reads them.
pub type ModelArgument<'a> = (&'a Path, Vec<(String, i64)>);

/// A model file named on the command line, with the sizes to compile it with: the
/// argument ends in `.toml` or names an existing file (no sizes), or is such a name
/// followed by `:SIZE=N[,SIZE=N...]`, as `bratu-1d.toml:n=1000` (the way built-in sized
/// problems take theirs). `None` when the argument names no model file.
pub fn model_argument(name_or_path: &str) -> Option<Result<ModelArgument<'_>, RegistryError>> {
    let path = Path::new(name_or_path);
    if name_or_path.ends_with(".toml") || path.is_file() {
        return Some(Ok((path, Vec::new())));
    }
    let cut = name_or_path.rfind(".toml:")? + ".toml".len();
    let (file, options) = (&name_or_path[..cut], &name_or_path[cut + 1..]);
    let error = |reason: String| RegistryError::ModelSizes {
        argument: name_or_path.to_owned(),
        reason,
    };
    let mut sizes: Vec<(String, i64)> = Vec::new();
    for option in options.split(',') {
        let Some((size, value)) = option.split_once('=') else {
            return Some(Err(error(format!("'{option}' is no SIZE=N"))));
        };
        let Ok(value) = value.parse::<i64>() else {
            return Some(Err(error(format!("size {size} = '{value}' is no integer"))));
        };
        if sizes.iter().any(|(s, _)| s == size) {
            return Some(Err(error(format!("size {size} is given twice"))));
        }
        sizes.push((size.to_owned(), value));
    }
    Some(Ok((Path::new(file), sizes)))
}

/// The record a branch file carries of the model file it was computed from: the text and
/// its SHA-256 (the command line and the Python package write the same bytes).
pub fn embed_model(text: String) -> ModelSource {
    let sha256 = model_sha256(&text);
    ModelSource {
        text,
        sha256,
        sizes: Vec::new(),
    }
}

/// SHA-256 of the UTF-8 bytes of a model text, in lowercase hexadecimal.
pub fn model_sha256(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Every built-in problem, in listing order.
pub fn builtin() -> Vec<Box<dyn DynProblem>> {
    let mut v = samples::all();
    v.extend(halfcar::all());
    v
}

/// The equations of motion whose slow flow a built-in problem is, with the map from a
/// slow-flow point to the leading-order periodic response that starts their forced
/// continuation (`continue SLOWFLOW.json --from LABEL --forced`). The equations of
/// motion have the slow flow's parameters, by the same names.
pub struct EquationsOfMotion {
    /// The forced problem `y' = f(y, t, p)`.
    pub problem: Box<dyn DynProblem>,
    /// Which slow flow's leading order starts it.
    leading_order: LeadingOrder,
}

/// The slow flows with built-in equations of motion, each with its leading-order map.
#[derive(Clone, Copy, Debug)]
enum LeadingOrder {
    /// The `duffing` slow flow and `duffing-eom`: [`samples::DuffingEom::leading_order`].
    Duffing,
    /// A half-car slow flow and `halfcar-eom-*`: [`halfcar::initial_state`].
    HalfCar(halfcar::Case),
}

impl LeadingOrder {
    /// Every slow flow with equations of motion, in listing order.
    const ALL: [LeadingOrder; 4] = [
        LeadingOrder::Duffing,
        LeadingOrder::HalfCar(halfcar::Case::OneToOne),
        LeadingOrder::HalfCar(halfcar::Case::OneToThreePrimary),
        LeadingOrder::HalfCar(halfcar::Case::OneToThreeSuperharmonic),
    ];

    /// The name of the slow flow.
    fn slow_flow(self) -> &'static str {
        match self {
            LeadingOrder::Duffing => samples::Duffing::NAME,
            LeadingOrder::HalfCar(case) => case.name(),
        }
    }

    /// Its equations of motion.
    fn problem(self) -> Box<dyn DynProblem> {
        match self {
            LeadingOrder::Duffing => Box::new(samples::DuffingEom::default()),
            LeadingOrder::HalfCar(case) => Box::new(halfcar::HalfCarEom::new(case)),
        }
    }
}

impl EquationsOfMotion {
    /// Writes into `y` the leading-order response at time `t` of the slow-flow state `x`
    /// (the slow flow's dimension) at the parameters `p` (in the equations of motion's
    /// order): [`samples::DuffingEom::leading_order`] for the Duffing oscillator,
    /// [`halfcar::initial_state`] for the half car.
    pub fn leading_order(&self, p: &[f64], x: &[f64], t: f64, y: &mut [f64]) {
        match self.leading_order {
            LeadingOrder::Duffing => {
                y.copy_from_slice(&samples::DuffingEom::leading_order(p, [x[0], x[1]], t));
            }
            LeadingOrder::HalfCar(case) => {
                let x = [x[0], x[1], x[2], x[3]];
                y.copy_from_slice(&halfcar::initial_state(case, p, &x, t));
            }
        }
    }
}

/// The names of the built-in slow flows that have built-in equations of motion
/// ([`equations_of_motion`]), in listing order.
pub fn slow_flows_with_equations_of_motion() -> Vec<&'static str> {
    LeadingOrder::ALL.map(LeadingOrder::slow_flow).to_vec()
}

/// The equations of motion of the built-in slow flow called `slow_flow`: `duffing-eom`
/// for `duffing`, `halfcar-eom-*` for the half-car slow flows `halfcar-1to1`,
/// `halfcar-1to3-primary`, `halfcar-1to3-superharmonic`; `None` for every other problem.
pub fn equations_of_motion(slow_flow: &str) -> Option<EquationsOfMotion> {
    let leading_order = LeadingOrder::ALL
        .into_iter()
        .find(|l| l.slow_flow() == slow_flow)?;
    Some(EquationsOfMotion {
        problem: leading_order.problem(),
        leading_order,
    })
}

/// Largest number of unknowns of a problem of a sized family (the state vector and its
/// names must fit in memory).
pub const MAX_UNKNOWNS: usize = 10_000_000;

/// A built-in family of discretised problems, one per grid size.
struct SizedFamily {
    name: &'static str,
    default_size: usize,
    /// Largest grid size: [`MAX_UNKNOWNS`] unknowns at most.
    max_size: usize,
    build: fn(usize) -> Box<dyn DynProblem>,
}

/// The sized families: `FAMILY` alone is the default size, `FAMILY:n=N` size `N`.
const SIZED: [SizedFamily; 4] = [
    SizedFamily {
        name: samples::Bratu1d::FAMILY,
        default_size: samples::Bratu1d::DEFAULT_SIZE,
        max_size: MAX_UNKNOWNS,
        build: |n| Box::new(samples::Bratu1d::new(n)),
    },
    SizedFamily {
        name: samples::Bratu2d::FAMILY,
        default_size: samples::Bratu2d::DEFAULT_SIZE,
        // n^2 unknowns.
        max_size: 3162,
        build: |n| Box::new(samples::Bratu2d::new(n)),
    },
    SizedFamily {
        name: samples::Brusselator1d::FAMILY,
        default_size: samples::Brusselator1d::DEFAULT_SIZE,
        // 2 n unknowns.
        max_size: MAX_UNKNOWNS / 2,
        build: |n| Box::new(samples::Brusselator1d::new(n)),
    },
    SizedFamily {
        name: samples::SwiftHohenberg1d::FAMILY,
        default_size: samples::SwiftHohenberg1d::DEFAULT_SIZE,
        max_size: MAX_UNKNOWNS,
        build: |n| Box::new(samples::SwiftHohenberg1d::new(n)),
    },
];

/// The problem of a sized family when `name` is `FAMILY` or `FAMILY:n=N`; `None` when it
/// names no sized family.
fn find_sized(name: &str) -> Option<Result<Box<dyn DynProblem>, RegistryError>> {
    let (family_name, options) = match name.split_once(':') {
        Some((family, options)) => (family, Some(options)),
        None => (name, None),
    };
    let family = SIZED.iter().find(|f| f.name == family_name)?;
    let size = match options {
        None => Ok(family.default_size),
        Some(options) => parse_size(options, family.max_size),
    };
    Some(
        size.map(family.build)
            .map_err(|reason| RegistryError::Size {
                name: name.to_owned(),
                family: family.name.to_owned(),
                max: family.max_size,
                reason,
            }),
    )
}

/// The grid size of `n=N`, at most `max`, or what is wrong with it.
fn parse_size(options: &str, max: usize) -> Result<usize, String> {
    let Some(value) = options.strip_prefix("n=") else {
        return Err(format!("unknown size option '{options}'"));
    };
    match value.parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        Ok(n) => Err(format!("grid size n = {n} is out of range")),
        Err(_) => Err(format!("grid size '{value}' is no positive integer")),
    }
}

/// The built-in problem called `name`, or an error listing the known names. Sized
/// families take their grid size in the name: `bratu-1d:n=200` (`bratu-1d` alone is the
/// default size); their problems are named that way, so branch files find them again.
pub fn find(name: &str) -> Result<Box<dyn DynProblem>, RegistryError> {
    if let Some(sized) = find_sized(name) {
        return sized;
    }
    let all = builtin();
    let known: Vec<String> = all.iter().map(|p| p.info().name.clone()).collect();
    match all.into_iter().find(|p| p.info().name == name) {
        Some(problem) => Ok(problem),
        None => Err(RegistryError::Unknown {
            name: name.to_owned(),
            known,
        }),
    }
}

/// A model file when `name_or_path` ends in `.toml` or names an existing file (errors then
/// give the file, line and column), or is one with sizes (`FILE.toml:n=1000`, see
/// [`model_argument`]), otherwise the built-in problem of that name.
pub fn resolve(name_or_path: &str) -> Result<Box<dyn DynProblem>, RegistryError> {
    if let Some(model) = model_argument(name_or_path) {
        let (path, sizes) = model?;
        return Ok(Box::new(model::ModelProblem::load_sized(path, &sizes)?.0));
    }
    find(name_or_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_is_found_by_its_name_and_names_are_distinct() {
        let names: Vec<String> = builtin().iter().map(|p| p.info().name.clone()).collect();
        assert!(names.contains(&"duffing".to_owned()));
        assert!(names.contains(&"halfcar-1to1".to_owned()));
        for (i, name) in names.iter().enumerate() {
            assert!(!names[..i].contains(name), "{name} is listed twice");
            assert_eq!(find(name).unwrap().info().name, *name);
        }
    }

    /// Each slow flow with equations of motion is a built-in problem, and so are its
    /// equations of motion, which have every one of its parameters.
    #[test]
    fn equations_of_motion_have_the_slow_flows_parameters() {
        let names = slow_flows_with_equations_of_motion();
        assert_eq!(names[0], "duffing");
        for name in names {
            let slow = find(name).unwrap();
            let eom = equations_of_motion(name).unwrap();
            let info = eom.problem.info();
            assert!(find(&info.name).is_ok(), "{} is not listed", info.name);
            let period = eom.problem.forcing_period_f64(&info.default_parameters());
            assert!(period.is_some_and(f64::is_finite), "{name}: {period:?}");
            for parameter in &slow.info().parameters {
                assert!(
                    info.parameter_index(&parameter.name).is_some(),
                    "{name}: {}",
                    parameter.name
                );
            }
        }
        assert_eq!(
            equations_of_motion("duffing").unwrap().problem.info().name,
            "duffing-eom"
        );
        assert!(equations_of_motion("cusp").is_none());
        assert!(equations_of_motion("duffing-eom").is_none());
    }

    /// The Duffing leading order through the registry is the sample's.
    #[test]
    fn the_duffing_leading_order_is_the_samples() {
        let eom = equations_of_motion("duffing").unwrap();
        let p = eom.problem.info().default_parameters();
        let mut y = [0.0; 2];
        eom.leading_order(&p, &[0.3, -0.4], 1.3, &mut y);
        assert_eq!(y, samples::DuffingEom::leading_order(&p, [0.3, -0.4], 1.3));
    }

    #[test]
    fn a_model_file_takes_its_sizes_after_a_colon() {
        let (path, sizes) = model_argument("m/bratu.toml:n=1000,m=-2").unwrap().unwrap();
        assert_eq!(path, Path::new("m/bratu.toml"));
        assert_eq!(sizes, [("n".to_owned(), 1000), ("m".to_owned(), -2)]);
        let (path, sizes) = model_argument("bratu.toml").unwrap().unwrap();
        assert_eq!((path, sizes.len()), (Path::new("bratu.toml"), 0));
        assert!(model_argument("bratu-1d:n=10").is_none());
        for (argument, reason) in [
            ("b.toml:n", "'n' is no SIZE=N"),
            ("b.toml:n=1.5", "size n = '1.5' is no integer"),
            ("b.toml:n=1,n=2", "size n is given twice"),
            ("b.toml:", "'' is no SIZE=N"),
        ] {
            let err = model_argument(argument).unwrap().unwrap_err().to_string();
            assert_eq!(
                err,
                format!("'{argument}': {reason} (write sizes as FILE.toml:n=1000 or FILE.toml:n=40,m=60)")
            );
        }
    }

    #[test]
    fn unknown_names_list_the_known_ones() {
        let err = find("nope").err().unwrap().to_string();
        assert!(err.starts_with("unknown problem 'nope'; built-in problems: "));
        assert!(err.contains("duffing"), "{err}");
    }

    #[test]
    fn sized_families_take_their_grid_size_from_the_name() {
        assert_eq!(find("bratu-1d:n=200").unwrap().info().dim(), 200);
        let default = find("bratu-1d").unwrap();
        assert_eq!(default.info().name, "bratu-1d:n=100");
        assert_eq!(default.info().dim(), 100);
        for (name, reason) in [
            ("bratu-1d:n=abc", "grid size 'abc' is no positive integer"),
            ("bratu-1d:n=0", "grid size n = 0 is out of range"),
            ("bratu-1d:n=-3", "grid size '-3' is no positive integer"),
            ("bratu-1d:m=3", "unknown size option 'm=3'"),
        ] {
            let err = find(name).err().unwrap().to_string();
            assert_eq!(
                err,
                format!("problem '{name}': {reason} (write the size as bratu-1d:n=N, N from 1 to 10000000)")
            );
        }
        let err = find("bratu-2d:n=4000").err().unwrap().to_string();
        assert_eq!(
            err,
            "problem 'bratu-2d:n=4000': grid size n = 4000 is out of range (write the size as \
             bratu-2d:n=N, N from 1 to 3162)"
        );
        assert_eq!(find("bratu-2d:n=30").unwrap().info().dim(), 900);
        assert!(matches!(
            find("duffing:n=3"),
            Err(RegistryError::Unknown { .. })
        ));
    }

    #[test]
    fn model_files_resolve_by_path_and_errors_name_the_file() {
        let dir = env!("CARGO_MANIFEST_DIR");
        let file = format!("{dir}/../../problems/models/brusselator.toml");
        assert_eq!(resolve(&file).unwrap().info().variables, ["x", "y"]);
        let err = resolve("no/such/file.toml").err().unwrap();
        assert!(matches!(err, RegistryError::Model(_)));
        assert!(err.to_string().starts_with("no/such/file.toml: "), "{err}");
    }
}
