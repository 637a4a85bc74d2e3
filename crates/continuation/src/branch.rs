//! Branches of solutions and the branch JSON file format (schema `bifurcar.branch/1`).
//!
//! One file holds one branch: the problem's names, the fixed parameter values, every
//! computed point with its stability, the located special points and the reason the run
//! stopped. Files are written atomically (a temporary file in the same folder, then a
//! rename), so a reader never sees half a file.

use std::collections::HashMap;
use std::fmt;
use std::io::{Read, Write};
use std::path::Path;

use nalgebra::Complex;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use crate::special_kind::SpecialKind;
pub use crate::termination::Termination;

/// The schema tag written into every branch file.
pub const BRANCH_SCHEMA: &str = "bifurcar.branch/1";

/// Named numbers that keep their order; serialized as a JSON object.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NamedValues(pub Vec<(String, f64)>);

impl NamedValues {
    /// Pairs each name with its value.
    pub fn from_names(names: &[String], values: &[f64]) -> Self {
        NamedValues(names.iter().cloned().zip(values.iter().copied()).collect())
    }

    /// The value called `name`, if present.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl Serialize for NamedValues {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in &self.0 {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for NamedValues {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NamedValuesVisitor;
        impl<'de> Visitor<'de> for NamedValuesVisitor {
            type Value = NamedValues;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of named numbers")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<NamedValues, A::Error> {
                let mut values = Vec::new();
                // A NaN is written as null (JSON has no NaN) and read back as NaN.
                while let Some((name, value)) = access.next_entry::<String, Option<f64>>()? {
                    values.push((name, value.unwrap_or(f64::NAN)));
                }
                Ok(NamedValues(values))
            }
        }
        deserializer.deserialize_map(NamedValuesVisitor)
    }
}

/// Most bytes [`Branch::read`] takes from a path that is no regular file (a device, a
/// FIFO) before it gives up.
pub const MAX_STREAMED_BRANCH_BYTES: u64 = 256 << 20;

/// Labels special points in the order they are found, numbered per kind: `LP1`, `H1`,
/// `LP2`, ...
#[derive(Debug, Default)]
pub struct Labeler {
    counts: HashMap<SpecialKind, usize>,
}

impl Labeler {
    /// The label of the next special point of `kind`: its code and its count (`LP2`),
    /// with an underscore between them when the code ends in a digit (`R1_2`).
    pub fn next(&mut self, kind: SpecialKind) -> String {
        let count = self.counts.entry(kind).or_insert(0);
        *count += 1;
        let code = kind.code();
        if code.ends_with(|c: char| c.is_ascii_digit()) {
            format!("{code}_{count}")
        } else {
            format!("{code}{count}")
        }
    }
}

/// Complex numbers as the `[re, im]` pairs the branch format stores.
pub fn complex_pairs(values: &[Complex<f64>]) -> Vec<[f64; 2]> {
    values.iter().map(|z| [z.re, z.im]).collect()
}

/// The profile of a periodic orbit `u(t)`, `0 <= t <= T`, on its collocation mesh: the
/// time is rescaled to `t / T` in `[0, 1]`; on each of the `NTST` mesh intervals the orbit
/// is the polynomial of degree `NCOL` through its `NCOL + 1` equidistant nodes (the ends
/// are mesh points, shared with the neighbouring intervals).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Collocation points per mesh interval (`NCOL`).
    pub ncol: usize,
    /// Mesh points in rescaled time, `NTST + 1` values from 0 to 1.
    pub mesh: Vec<f64>,
    /// Rescaled time of every node, `NTST * NCOL + 1` values from 0 to 1.
    pub t: Vec<f64>,
    /// State at every node, in the order of the branch's variables.
    pub x: Vec<Vec<f64>>,
}

/// A function of a curve's points whose zeros a run locates as `UZ` points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum UserFunction {
    /// A continuation parameter minus a value (`--at sigma=-60`).
    ParameterValue {
        /// The parameter.
        parameter: String,
        /// The value.
        value: f64,
    },
    /// An event the problem declares (a model file's `[events]`).
    Event {
        /// The event's name.
        name: String,
    },
}

impl fmt::Display for UserFunction {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            UserFunction::ParameterValue { parameter, value } => write!(f, "{parameter} = {value}"),
            UserFunction::Event { name } => write!(f, "event {name}"),
        }
    }
}

/// One computed point of a branch.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Position in the branch, from 0.
    pub index: usize,
    /// Value of the (first) continuation parameter.
    pub parameter: f64,
    /// State, in the order of the file's `variables`.
    pub x: Vec<f64>,
    /// Derived quantities by name.
    #[serde(default)]
    pub derived: NamedValues,
    /// Whether every eigenvalue has a negative real part (a cycle: every non-trivial
    /// multiplier inside the unit circle, and the trivial one within 1e-3 of 1).
    pub stable: bool,
    /// Number of eigenvalues with a positive real part.
    #[serde(default)]
    pub unstable: usize,
    /// Eigenvalues of the Jacobian `f_x` as `[re, im]` pairs.
    #[serde(default)]
    pub eigenvalues: Vec<[f64; 2]>,
    /// Whether stability was not computed at this point (the sparse path of large
    /// systems): `stable` and `unstable` then carry no information.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stability_unknown: bool,
    /// Both parameter values on a codim-2 branch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<NamedValues>,
    /// Period of a periodic orbit (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Floquet multipliers of a periodic orbit as `[re, im]` pairs, one of them the
    /// trivial multiplier 1 (cycle branches only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub multipliers: Vec<[f64; 2]>,
    /// The orbit itself on its collocation mesh (cycle branches, at special points and
    /// at every k-th point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Profile>,
    /// How far the computed trivial multiplier is from 1: the accuracy of the multipliers
    /// (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trivial_multiplier_error: Option<f64>,
    /// Whether the multipliers are accurate enough to judge stability and to detect
    /// period doublings and torus bifurcations (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multipliers_trusted: Option<bool>,
}

/// A located special point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpecialPoint {
    /// What kind of point.
    pub kind: SpecialKind,
    /// Label in branch order, per kind: `LP1`, `LP2`, `H1`, ...
    pub label: String,
    /// Index of the nearest computed point before the special point.
    pub index: usize,
    /// Value of the (first) continuation parameter.
    pub parameter: f64,
    /// State at the special point.
    pub x: Vec<f64>,
    /// Derived quantities by name.
    #[serde(default)]
    pub derived: NamedValues,
    /// Norm of the residual of the defining system at the located point.
    pub residual: f64,
    /// Normal-form coefficients: `a` at LP, `l1` at H (Kuznetsov's normalisation).
    #[serde(default, skip_serializing_if = "NamedValues::is_empty")]
    pub normal_form: NamedValues,
    /// Angular frequency of the critical eigenvalue pair at a Hopf point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Eigenvalues of `f_x` at the located point.
    #[serde(default)]
    pub eigenvalues: Vec<[f64; 2]>,
    /// Both parameter values on a codim-2 branch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<NamedValues>,
    /// Period of a periodic orbit (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// Floquet multipliers of a periodic orbit as `[re, im]` pairs, one of them the
    /// trivial multiplier 1 (cycle branches only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub multipliers: Vec<[f64; 2]>,
    /// The orbit itself on its collocation mesh (cycle branches, at special points and
    /// at every k-th point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Profile>,
    /// The user function whose zero a `UZ` point is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub user: Option<UserFunction>,
    /// How far the computed trivial multiplier is from 1: the accuracy of the multipliers
    /// (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trivial_multiplier_error: Option<f64>,
    /// Whether the multipliers are accurate enough to judge stability and to detect
    /// period doublings and torus bifurcations (cycle branches only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multipliers_trusted: Option<bool>,
}

impl SpecialPoint {
    /// A special point of `kind` labelled `label` after the point `index`, at parameter
    /// `parameter` and state `x`, located with residual `residual`; the optional records
    /// (derived values, normal form, eigenvalues, cycle data) are empty.
    pub fn new(
        kind: SpecialKind,
        label: String,
        index: usize,
        (parameter, x): (f64, Vec<f64>),
        residual: f64,
    ) -> Self {
        SpecialPoint {
            kind,
            label,
            index,
            parameter,
            x,
            derived: NamedValues::default(),
            residual,
            normal_form: NamedValues::default(),
            frequency: None,
            eigenvalues: Vec::new(),
            parameters: None,
            period: None,
            multipliers: Vec::new(),
            profile: None,
            trivial_multiplier_error: None,
            multipliers_trusted: None,
            user: None,
        }
    }
}

/// What a branch is a curve of, where its other fields do not say it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchKind {
    /// Periodic responses of a forced system `x' = f(x, t, p)`, period fixed by the
    /// forcing (points carry `period` and `multipliers` like a cycle branch's).
    Forced,
    /// Folds of cycles (`LPC`) in two parameters: every point a cycle at a fold.
    CycleFolds,
    /// Period doublings of cycles (`PD`) in two parameters: every point a cycle with a
    /// multiplier `-1`.
    CyclePeriodDoublings,
    /// Neimark-Sacker bifurcations of cycles (`NS`) in two parameters: every point a
    /// cycle with multipliers `e^(+-i theta)`, `kappa = cos theta` among its derived
    /// quantities (`|kappa| > 1`: a neutral saddle cycle, real multipliers `mu`, `1/mu`).
    CycleNeimarkSackers,
    /// Homoclinic orbits to a saddle in two parameters: every point the saddle (`x`, its
    /// eigenvalues) and the orbit on a truncated interval (its profile every k-th point).
    Homoclinic,
}

/// A branch with everything needed to plot and restart it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// Always [`BRANCH_SCHEMA`].
    pub schema: String,
    /// Name of the problem (built-in name or model-file name).
    pub problem: String,
    /// What the branch is a curve of, where its other fields do not tell (absent: an
    /// equilibrium branch, a codim-2 curve or a cycle family, told apart by their fields).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<BranchKind>,
    /// State variable names.
    pub variables: Vec<String>,
    /// Derived quantity names.
    #[serde(default)]
    pub derived: Vec<String>,
    /// All parameter values at the start of the run.
    pub parameters: NamedValues,
    /// Name of the (first) continuation parameter.
    pub continuation_parameter: String,
    /// Both continuation parameters, in order, on a codim-2 branch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuation_parameters: Option<Vec<String>>,
    /// The settings the run used.
    #[serde(default)]
    pub settings: serde_json::Value,
    /// Computed points in branch order.
    pub points: Vec<Point>,
    /// Located special points in branch order.
    pub special_points: Vec<SpecialPoint>,
    /// Why the run stopped.
    pub termination: Termination,
    /// The model file the problem was compiled from, when it came from one (absent for a
    /// built-in problem and in files written before the field existed), so that a run
    /// from a special point needs no other file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelSource>,
}

/// The full text of a model file and its SHA-256, as a branch file embeds it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelSource {
    /// The model file's text, byte for byte.
    pub text: String,
    /// SHA-256 of `text` (its UTF-8 bytes) in lowercase hexadecimal.
    pub sha256: String,
    /// The sizes the model was compiled with (its `[sizes]`, after any given on the
    /// command line), so that the same problem is compiled again; absent for a model
    /// without sizes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sizes: Vec<(String, i64)>,
}

/// Error reading or writing a branch file; names the file.
#[derive(Debug, thiserror::Error)]
pub enum BranchFileError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not valid branch JSON.
    #[error("{path}: line {line}, column {column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// Line of the error.
        line: usize,
        /// Column of the error.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The file has another schema.
    #[error("{path}: schema '{found}' is not {BRANCH_SCHEMA}")]
    Schema {
        /// The file.
        path: String,
        /// The schema found.
        found: String,
    },
    /// A path that is no regular file (a device, a FIFO) gave more than
    /// [`MAX_STREAMED_BRANCH_BYTES`].
    #[error(
        "{path}: not a regular file, and more than {} MiB read from it: no branch file",
        MAX_STREAMED_BRANCH_BYTES >> 20
    )]
    Endless {
        /// The path.
        path: String,
    },
    /// The branch holds a NaN or infinity where JSON needs a number.
    #[error("{path}: not written: {place} is not a finite number (a NaN or infinity)")]
    NonFinite {
        /// The destination.
        path: String,
        /// The point and field, as `point 49: multipliers[5]`.
        place: String,
    },
}

impl Branch {
    /// Index of a quantity that can be an axis: a variable, a derived quantity, `period`
    /// on a cycle branch, or a parameter name (the continuation parameter, or either one on a codim-2 branch).
    pub fn quantity(&self, point: &Point, name: &str) -> Option<f64> {
        if let Some(i) = self.variables.iter().position(|v| v == name) {
            return point.x.get(i).copied();
        }
        if let Some(v) = point.derived.get(name) {
            return Some(v);
        }
        if name == "period" {
            if let Some(v) = point.period {
                return Some(v);
            }
        }
        if let Some(v) = point.parameters.as_ref().and_then(|p| p.get(name)) {
            return Some(v);
        }
        if name == self.continuation_parameter {
            return Some(point.parameter);
        }
        self.parameters.get(name)
    }

    /// Pretty JSON text of the branch.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a branch always serializes")
    }

    /// Writes the branch atomically: a temporary file beside `path`, then a rename. Refuses
    /// a branch with a number JSON cannot hold ([`Branch::check_finite`]).
    pub fn write(&self, path: &Path) -> Result<(), BranchFileError> {
        self.check_finite(&path.display().to_string())?;
        write_atomically(path, self.to_json().as_bytes())
    }

    /// Checks that every number outside the named values is finite: JSON has no NaN or
    /// infinity (serde_json would write `null`, which no reader takes for a number). Named
    /// values (derived quantities, normal-form coefficients) may be NaN: they are written
    /// as `null` and read back as NaN. `path` names the destination in the error.
    pub fn check_finite(&self, path: &str) -> Result<(), BranchFileError> {
        fn find<'a>(field: &str, values: impl IntoIterator<Item = &'a f64>) -> Option<String> {
            values
                .into_iter()
                .position(|v| !v.is_finite())
                .map(|i| format!("{field}[{i}]"))
        }
        fn find_pair(field: &str, pairs: &[[f64; 2]]) -> Option<String> {
            pairs
                .iter()
                .position(|z| !(z[0].is_finite() && z[1].is_finite()))
                .map(|i| format!("{field}[{i}]"))
        }
        let fields = |parameter: &f64,
                      x: &[f64],
                      eigenvalues: &[[f64; 2]],
                      period: &Option<f64>,
                      multipliers: &[[f64; 2]],
                      profile: &Option<Profile>| {
            find("parameter", std::iter::once(parameter))
                .or_else(|| find("x", x.iter()))
                .or_else(|| find_pair("eigenvalues", eigenvalues))
                .or_else(|| find("period", period.iter()))
                .or_else(|| find_pair("multipliers", multipliers))
                .or_else(|| {
                    profile.as_ref().and_then(|p| {
                        find("profile.mesh", p.mesh.iter())
                            .or_else(|| find("profile.t", p.t.iter()))
                            .or_else(|| find("profile.x", p.x.iter().flatten()))
                    })
                })
        };
        let points = self.points.iter().filter_map(|p| {
            fields(
                &p.parameter,
                &p.x,
                &p.eigenvalues,
                &p.period,
                &p.multipliers,
                &p.profile,
            )
            .map(|field| format!("point {}: {field}", p.index))
        });
        let specials = self.special_points.iter().filter_map(|s| {
            fields(
                &s.parameter,
                &s.x,
                &s.eigenvalues,
                &s.period,
                &s.multipliers,
                &s.profile,
            )
            .or_else(|| find("residual", std::iter::once(&s.residual)))
            .or_else(|| find("frequency", s.frequency.iter()))
            .map(|field| format!("special point {}: {field}", s.label))
        });
        match points.chain(specials).next() {
            Some(place) => Err(BranchFileError::NonFinite {
                path: path.to_owned(),
                place,
            }),
            None => Ok(()),
        }
    }

    /// Reads and checks a branch file; a path that is no regular file is read up to
    /// [`MAX_STREAMED_BRANCH_BYTES`].
    pub fn read(path: &Path) -> Result<Branch, BranchFileError> {
        let shown = path.display().to_string();
        let io = |source| BranchFileError::Io {
            path: shown.clone(),
            source,
        };
        // A regular file's length is known; `/dev/zero` never ends.
        let regular = std::fs::metadata(path).is_ok_and(|m| m.is_file());
        let limit = if regular {
            u64::MAX
        } else {
            MAX_STREAMED_BRANCH_BYTES
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(limit).read_to_end(&mut bytes))
            .map_err(io)?;
        if bytes.len() as u64 >= limit {
            return Err(BranchFileError::Endless { path: shown });
        }
        let text = String::from_utf8(bytes)
            .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))?;
        Self::from_json(&text, &shown)
    }

    /// Parses branch JSON; `origin` names the source in error messages.
    pub fn from_json(text: &str, origin: &str) -> Result<Branch, BranchFileError> {
        let branch: Branch = serde_json::from_str(text).map_err(|e| BranchFileError::Parse {
            path: origin.to_owned(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        if branch.schema != BRANCH_SCHEMA {
            return Err(BranchFileError::Schema {
                path: origin.to_owned(),
                found: branch.schema,
            });
        }
        Ok(branch)
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename,
/// creating the folder if needed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), BranchFileError> {
    let io = |source| BranchFileError::Io {
        path: path.display().to_string(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(io)?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "branch".into());
    let tmp = dir.join(format!(".{file_name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// A branch file whose parts disagree with its header: where ([`Inconsistency::place`],
/// e.g. `point 3: x`) and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{place}: {message}")]
pub struct Inconsistency {
    /// The point (or special point) and field, as `point 3: x` or `special point LP1: index`.
    pub place: String,
    /// What is wrong.
    pub message: String,
}

impl Branch {
    /// Checks that every point agrees with the header: each state (and each node of an
    /// orbit profile) has one value per variable, derived quantities are among the
    /// branch's `derived` names, and each special point's `index` is a point of the
    /// branch. The first disagreement is returned.
    pub fn check_consistency(&self) -> Result<(), Inconsistency> {
        let n = self.variables.len();
        let fail = |place: String, message: String| Err(Inconsistency { place, message });
        let check = |place: &str,
                     x: &[f64],
                     derived: &NamedValues,
                     profile: &Option<Profile>|
         -> Result<(), Inconsistency> {
            if x.len() != n {
                return fail(
                    format!("{place}: x"),
                    format!(
                        "{} values, but the branch has {n} variables ({})",
                        x.len(),
                        self.variables.join(", ")
                    ),
                );
            }
            if let Some((name, _)) = derived.0.iter().find(|(d, _)| !self.derived.contains(d)) {
                return fail(
                    format!("{place}: derived"),
                    format!(
                        "'{name}' is not a derived quantity of the branch ({})",
                        if self.derived.is_empty() {
                            "it has none".to_owned()
                        } else {
                            self.derived.join(", ")
                        }
                    ),
                );
            }
            if let Some(p) = profile {
                if p.t.len() != p.x.len() {
                    return fail(
                        format!("{place}: profile"),
                        format!("{} times but {} states", p.t.len(), p.x.len()),
                    );
                }
                if let Some(k) = p.x.iter().position(|row| row.len() != n) {
                    return fail(
                        format!("{place}: profile.x[{k}]"),
                        format!("{} values, but the branch has {n} variables", p.x[k].len()),
                    );
                }
            }
            Ok(())
        };
        for (k, p) in self.points.iter().enumerate() {
            check(&format!("point {k}"), &p.x, &p.derived, &p.profile)?;
        }
        for s in &self.special_points {
            let place = format!("special point {}", s.label);
            check(&place, &s.x, &s.derived, &s.profile)?;
            if s.index >= self.points.len() {
                return fail(
                    format!("{place}: index"),
                    format!(
                        "{} is not a point of the branch, which has {} points",
                        s.index,
                        self.points.len()
                    ),
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Branch {
        Branch {
            schema: BRANCH_SCHEMA.into(),
            problem: "duffing".into(),
            kind: None,
            variables: vec!["p".into(), "q".into()],
            derived: vec!["a".into()],
            parameters: NamedValues(vec![("sigma".into(), -1.0), ("k".into(), 0.3)]),
            continuation_parameter: "sigma".into(),
            continuation_parameters: None,
            settings: serde_json::json!({"ds": 0.01}),
            points: vec![Point {
                index: 0,
                parameter: -1.0,
                x: vec![0.1, 0.2],
                derived: NamedValues(vec![("a".into(), 0.5f64.sqrt())]),
                stable: true,
                unstable: 0,
                eigenvalues: vec![[-0.1, 1.0], [-0.1, -1.0]],
                stability_unknown: false,
                parameters: None,
                period: None,
                multipliers: vec![],
                profile: None,
                trivial_multiplier_error: None,
                multipliers_trusted: None,
            }],
            special_points: vec![SpecialPoint {
                kind: SpecialKind::LP,
                label: "LP1".into(),
                index: 0,
                parameter: 0.5,
                x: vec![0.0, 1.0],
                derived: NamedValues::default(),
                residual: 1e-13,
                normal_form: NamedValues(vec![("a".into(), 0.25)]),
                frequency: None,
                eigenvalues: vec![],
                parameters: None,
                period: None,
                multipliers: vec![],
                profile: None,
                trivial_multiplier_error: None,
                multipliers_trusted: None,
                user: None,
            }],
            termination: Termination {
                reason: "parameter bound reached".into(),
                steps: 1,
                ends: vec![],
            },
            model: None,
        }
    }

    #[test]
    fn json_round_trip_keeps_everything_and_parameter_order() {
        let branch = sample();
        let text = branch.to_json();
        assert!(text.find("\"sigma\"").unwrap() < text.find("\"k\"").unwrap());
        assert!(text.contains("\"kind\": \"LP\""));
        let back = Branch::from_json(&text, "test").unwrap();
        assert_eq!(back, branch);
    }

    #[test]
    fn wrong_schema_and_bad_json_name_the_source() {
        let text = sample().to_json().replace(BRANCH_SCHEMA, "other/2");
        let err = Branch::from_json(&text, "f.json").unwrap_err().to_string();
        assert!(err.contains("f.json") && err.contains("other/2"), "{err}");
        let err = Branch::from_json("{\n  \"schema\": ", "g.json")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("g.json: line 2"), "{err}");
    }

    #[test]
    fn quantity_finds_variables_derived_and_parameters() {
        let branch = sample();
        let point = &branch.points[0];
        assert_eq!(branch.quantity(point, "q"), Some(0.2));
        assert_eq!(branch.quantity(point, "sigma"), Some(-1.0));
        assert_eq!(branch.quantity(point, "k"), Some(0.3));
        assert!(branch.quantity(point, "nope").is_none());
        assert!((branch.quantity(point, "a").unwrap() - 0.5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn atomic_write_then_read() {
        let dir = std::env::temp_dir().join(format!("bifurcar-branch-{}", std::process::id()));
        let path = dir.join("sub").join("b.json");
        sample().write(&path).unwrap();
        assert_eq!(Branch::read(&path).unwrap(), sample());
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name() != "b.json")
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_non_finite_number_is_refused_with_its_place_and_a_nan_named_value_round_trips() {
        let mut b = sample();
        b.points[0].multipliers = vec![[0.5, 0.0], [f64::NAN, 0.0]];
        let e = b.check_finite("out.json").unwrap_err().to_string();
        assert!(
            e.contains("out.json") && e.contains("point 0: multipliers[1]"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("bifurcar-nan-{}", std::process::id()));
        let path = dir.join("b.json");
        assert!(b.write(&path).is_err() && !path.exists());
        let mut b = sample();
        b.special_points[0].frequency = Some(f64::INFINITY);
        let e = b.check_finite("-").unwrap_err().to_string();
        assert!(e.contains("special point LP1: frequency[0]"), "{e}");

        let mut b = sample();
        b.points[0].derived = NamedValues(vec![("a".into(), f64::NAN)]);
        let back = Branch::from_json(&b.to_json(), "test").unwrap();
        assert!(back.points[0].derived.get("a").unwrap().is_nan());
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn labels_count_per_kind_and_pairs_split_complex_numbers() {
        let mut labels = Labeler::default();
        let got: Vec<String> = [
            SpecialKind::LP,
            SpecialKind::H,
            SpecialKind::LP,
            SpecialKind::R1,
            SpecialKind::R1,
        ]
        .into_iter()
        .map(|k| labels.next(k))
        .collect();
        assert_eq!(got, ["LP1", "H1", "LP2", "R1_1", "R1_2"]);
        assert_eq!(complex_pairs(&[Complex::new(1.0, -2.0)]), vec![[1.0, -2.0]]);
    }
}
