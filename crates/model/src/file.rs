//! Model files (TOML) and the problem they define.

use std::fmt;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::expr::{is_identifier, is_reserved, line_column, Builder, ExprError};
use crate::indexed::{
    element_name, select, BoundaryRule, Family, KeyPattern, Scope, Slot, MAX_INTEGER, MAX_UNKNOWNS,
};
use crate::lexer::{lex, Tok, Token};
use crate::program::Program;

/// Largest model file [`ModelProblem::load`] reads: 1 MiB, far above any set of equations
/// written by hand.
pub const MAX_MODEL_FILE_BYTES: u64 = 1 << 20;

/// What kind of problem a model file has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The file could not be read.
    Io,
    /// The file is not valid TOML.
    Toml,
    /// An expression does not parse.
    Syntax,
    /// An expression uses a name that is neither a variable, a parameter nor a constant.
    UnknownName,
    /// A name is used twice (or is a function or constant of the language).
    DuplicateName,
    /// A variable has no equation.
    MissingEquation,
    /// An equation (or start value) names something that is not a variable.
    ExtraEquation,
    /// A parameter or start value is infinite or NaN.
    NonFiniteValue,
    /// A key is missing, unknown, or has the wrong type.
    Invalid,
}

/// An error in a model file: the file, the line and column where there is one, and a
/// message. Displayed as `FILE: line L, column C: MESSAGE`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// The file (as given).
    pub file: String,
    /// Line and column, both from 1 (columns count characters).
    pub position: Option<(usize, usize)>,
    /// What kind of error.
    pub kind: ErrorKind,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.position {
            Some((line, column)) => write!(
                f,
                "{}: line {line}, column {column}: {}",
                self.file, self.message
            ),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for ModelError {}

/// A problem defined by a model file: its equations and derived quantities compiled once,
/// evaluated with any [`Scalar`], so the engine's Jacobians and higher derivatives are
/// exact.
#[derive(Clone, Debug)]
pub struct ModelProblem {
    info: ProblemInfo,
    rhs: Program,
    derived: Program,
    event_names: Vec<String>,
    events: Program,
    period: Option<Program>,
    sizes: Vec<(String, i64)>,
}

impl ModelProblem {
    /// Reads and compiles a model file; a file larger than `MAX_MODEL_FILE_BYTES` (or a
    /// device that never ends, such as `/dev/zero`) is refused after reading one byte past
    /// the limit.
    pub fn load(path: &Path) -> Result<ModelProblem, ModelError> {
        Self::load_with_text(path).map(|(problem, _)| problem)
    }

    /// [`load`](Self::load), also returning the text the model was compiled from (for a
    /// record that carries its model along).
    pub fn load_with_text(path: &Path) -> Result<(ModelProblem, String), ModelError> {
        Self::load_sized(path, &[])
    }

    /// [`load_with_text`](Self::load_with_text) with the sizes `sizes` in place of the
    /// file's own values (see [`parse_sized`](Self::parse_sized)).
    pub fn load_sized(
        path: &Path,
        sizes: &[(String, i64)],
    ) -> Result<(ModelProblem, String), ModelError> {
        let file = path.display().to_string();
        let io_error = |message: String| ModelError {
            file: file.clone(),
            position: None,
            kind: ErrorKind::Io,
            message,
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_MODEL_FILE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| io_error(e.to_string()))?;
        if bytes.len() as u64 > MAX_MODEL_FILE_BYTES {
            return Err(io_error(format!(
                "larger than the limit of {MAX_MODEL_FILE_BYTES} bytes (1 MiB) for a model file"
            )));
        }
        let text =
            String::from_utf8(bytes).map_err(|e| io_error(format!("not UTF-8 text: {e}")))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "model".into());
        let problem = Self::parse_sized(&text, &file, &stem, sizes)?;
        Ok((problem, text))
    }

    /// Compiles model-file text; `file` names it in errors, `default_name` is the problem's
    /// name when the file has no `name` key.
    pub fn parse(text: &str, file: &str, default_name: &str) -> Result<ModelProblem, ModelError> {
        Self::parse_sized(text, file, default_name, &[])
    }

    /// [`parse`](Self::parse) with the sizes `sizes` in place of the file's own values
    /// (each must be a size of the file's `[sizes]`).
    pub fn parse_sized(
        text: &str,
        file: &str,
        default_name: &str,
        sizes: &[(String, i64)],
    ) -> Result<ModelProblem, ModelError> {
        Reader { text, file }.read(default_name, sizes)
    }

    /// The sizes the model was compiled with, in the file's order (empty for a file
    /// without `[sizes]`).
    pub fn sizes(&self) -> &[(String, i64)] {
        &self.sizes
    }

    /// The compiled right-hand side (one output per variable).
    pub fn rhs_program(&self) -> &Program {
        &self.rhs
    }

    /// The compiled derived quantities.
    pub fn derived_program(&self) -> &Program {
        &self.derived
    }
}

impl Problem for ModelProblem {
    fn info(&self) -> &ProblemInfo {
        &self.info
    }

    #[inline]
    fn rhs<S: Scalar>(&self, x: &[S], p: &[S], f: &mut [S]) {
        self.rhs.eval(x, p, f);
    }

    #[inline]
    fn rhs_at<S: Scalar>(&self, x: &[S], t: S, p: &[S], f: &mut [S]) {
        self.rhs.eval_at(x, p, t, f);
    }

    fn forcing_period<S: Scalar>(&self, p: &[S]) -> Option<S> {
        self.period.as_ref().map(|program| {
            let mut out = [S::from(0.0)];
            program.eval(&[], p, &mut out);
            out[0]
        })
    }

    fn derived(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.derived.eval(x, p, out);
    }

    /// From the compiled equations: equation `i` has an entry in column `j` when its
    /// program reads variable `j` (parameters are not columns of `f_x`).
    fn jacobian_pattern(&self) -> Option<Pattern> {
        let n = self.info.dim();
        let reads: Vec<Vec<usize>> = self
            .rhs
            .dependencies()
            .into_iter()
            .map(|inputs| inputs.into_iter().filter(|&k| k < n).collect())
            .collect();
        Pattern::from_rows(n, &reads).ok()
    }

    fn events(&self) -> &[String] {
        &self.event_names
    }

    fn event_values(&self, x: &[f64], p: &[f64], out: &mut [f64]) {
        self.events.eval(x, p, out);
    }
}

const KEYS: [&str; 12] = [
    "name",
    "description",
    "variables",
    "sizes",
    "constants",
    "parameters",
    "equations",
    "boundary",
    "derived",
    "events",
    "forcing",
    "start",
];

/// The name of the time in the equations of a forced model.
const TIME: &str = "t";

struct Reader<'a> {
    text: &'a str,
    file: &'a str,
}

type Entry<'i> = (
    &'i Spanned<std::borrow::Cow<'i, str>>,
    &'i Spanned<DeValue<'i>>,
);

impl<'a> Reader<'a> {
    fn err_at(&self, offset: Option<usize>, kind: ErrorKind, message: String) -> ModelError {
        ModelError {
            file: self.file.to_owned(),
            position: offset.map(|o| line_column(self.text, o)),
            kind,
            message,
        }
    }

    fn err(&self, span: &Range<usize>, kind: ErrorKind, message: String) -> ModelError {
        self.err_at(Some(span.start), kind, message)
    }

    fn read(
        &self,
        default_name: &str,
        overrides: &[(String, i64)],
    ) -> Result<ModelProblem, ModelError> {
        let doc = DeTable::parse(self.text).map_err(|e| {
            let message = e.message().trim().to_owned();
            self.err_at(e.span().map(|s| s.start), ErrorKind::Toml, message)
        })?;
        let doc = doc.get_ref();
        for (key, _) in doc.iter() {
            if !KEYS.contains(&key.get_ref().as_ref()) {
                return Err(self.err(
                    &key.span(),
                    ErrorKind::Invalid,
                    format!(
                        "unknown key '{}'; a model file has: {}",
                        key.get_ref(),
                        KEYS.join(", ")
                    ),
                ));
            }
        }
        let entry = |name: &str| doc.iter().find(|(k, _)| k.get_ref() == name);

        let name = match entry("name") {
            Some((_, v)) => self.string(v, "name")?.to_owned(),
            None => default_name.to_owned(),
        };
        let description = match entry("description") {
            Some((_, v)) => self.string(v, "description")?.to_owned(),
            None => format!("model file {}", self.file),
        };

        // Names: sizes, constants, variables, parameters, derived quantities; all distinct.
        let mut names: Vec<(String, Range<usize>)> = Vec::new();
        let sizes = self.sizes(entry("sizes"), overrides, &mut names)?;
        let mut scope = Scope {
            constants: sizes.iter().map(|(k, v)| (k.clone(), *v as f64)).collect(),
            ..Scope::default()
        };
        // Evaluates the constant expressions (sizes, bounds, indices, start values).
        let mut constants = Builder::with_registers(Vec::new(), 0);
        if let Some((_, value)) = entry("constants") {
            for (key, value) in self.table(value, "constants")? {
                let cname = key.get_ref().as_ref();
                self.add_name(&mut names, cname, key.span())?;
                let what = format!("constant '{cname}'");
                let source = self.source(value, &what)?;
                let v = self.constant(&mut constants, &source, &scope, &[], &what)?;
                scope.constants.push((cname.to_owned(), v));
            }
        }

        let Some((var_key, var_value)) = entry("variables") else {
            return Err(self.err_at(
                None,
                ErrorKind::Invalid,
                "missing key 'variables' (a list of state variable names)".into(),
            ));
        };
        let DeValue::Array(array) = var_value.get_ref() else {
            return Err(self.err(
                &var_value.span(),
                ErrorKind::Invalid,
                "'variables' must be a list of names, e.g. [\"x\", \"y\"]".into(),
            ));
        };
        if array.is_empty() {
            return Err(self.err(
                &var_key.span(),
                ErrorKind::Invalid,
                "'variables' is empty: a model needs at least one variable".into(),
            ));
        }
        // The state in register order; the plain variables by name with their registers.
        let mut state: Vec<Var> = Vec::new();
        let mut plain: Vec<(String, u32)> = Vec::new();
        for item in array.iter() {
            self.declare(
                item,
                &mut constants,
                &mut scope,
                &mut names,
                &mut state,
                &mut plain,
            )?;
        }
        let n = state.len();
        let variables: Vec<String> = state
            .iter()
            .map(|v| match v {
                Var::Plain(name) => name.clone(),
                Var::Element(f, p) => {
                    let family = &scope.families[*f];
                    element_name(&family.name, &family.index(*p))
                }
            })
            .collect();
        // How the variables read in messages: the plain ones and the families.
        let mut declared: Vec<String> = plain.iter().map(|(v, _)| v.clone()).collect();
        declared.extend(scope.families.iter().map(Family::describe));
        let declared = declared.join(", ");

        let mut parameters = Vec::new();
        if let Some((_, value)) = entry("parameters") {
            for (key, value) in self.table(value, "parameters")? {
                let pname = key.get_ref().as_ref();
                self.add_name(&mut names, pname, key.span())?;
                let v = self.number(value, &format!("parameter '{pname}'"))?;
                parameters.push(Parameter::new(pname, v, "model-file parameter"));
            }
        }
        let mut inputs = plain.clone();
        inputs.extend(
            parameters
                .iter()
                .enumerate()
                .map(|(k, p)| (p.name.clone(), (n + k) as u32)),
        );
        let input_count = n + parameters.len();

        // A forced model: the period is an expression of the parameters, and the
        // equations (only they) may use the time as their last input.
        let forcing = entry("forcing");
        let period = match forcing {
            Some((key, value)) => {
                let source = self.forcing_period(key, value)?;
                let names: Vec<(String, u32)> = parameters
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (p.name.clone(), k as u32))
                    .collect();
                let constants_only = Scope {
                    constants: scope.constants.clone(),
                    ..Scope::default()
                };
                let builder = Builder::with_registers(names, parameters.len());
                Some(self.compile(builder, &[source], &constants_only, &[])?)
            }
            None => None,
        };
        let mut equation_inputs = inputs.clone();
        if forcing.is_some() {
            self.time_is_free(&names)?;
            equation_inputs.push((TIME.into(), input_count as u32));
        }
        let forced = forcing.is_some();

        // Boundary values of the out-of-range elements.
        let mut boundary: Vec<Source> = Vec::new();
        if let Some((_, value)) = entry("boundary") {
            for (key, value) in self.table(value, "boundary")? {
                let pattern = match self.key(key, &mut constants, &scope, &names, forced)? {
                    Target::Element(pattern) => pattern,
                    Target::Plain(_) => {
                        return Err(self.err(
                            &key.span(),
                            ErrorKind::Invalid,
                            format!(
                                "[boundary] gives values of indexed variables outside their \
                                 ranges, such as \"u[0]\"; '{}' is no element",
                                key.get_ref()
                            ),
                        ))
                    }
                };
                let family = &scope.families[pattern.family];
                if let Some(index) = fixed_index(&pattern) {
                    if family.position(&index).is_some() {
                        return Err(self.err(
                            &key.span(),
                            ErrorKind::Invalid,
                            format!(
                                "{} is inside {}: [boundary] gives values outside the ranges",
                                element_name(&family.name, &index),
                                family.describe()
                            ),
                        ));
                    }
                }
                let source = self.source(value, "a boundary value")?;
                scope.boundary.push(BoundaryRule {
                    key: pattern,
                    text: key.get_ref().to_string(),
                    tokens: source.tokens.clone(),
                });
                boundary.push(source);
            }
        }

        // Equations: one per plain variable and, for each element of a family, the most
        // specific key that matches it; compiled in the state's order.
        let Some((eq_key, eq_value)) = entry("equations") else {
            return Err(self.err_at(
                None,
                ErrorKind::MissingEquation,
                format!("missing table [equations] with one equation per variable ({declared})"),
            ));
        };
        let mut plain_equations: Vec<(&str, Source)> = Vec::new();
        let mut patterns: Vec<KeyPattern> = Vec::new();
        let mut pattern_equations: Vec<(Source, String, Range<usize>)> = Vec::new();
        for (key, value) in self.table(eq_value, "equations")? {
            let target = if plain.iter().any(|(v, _)| v == key.get_ref().as_ref()) {
                Target::Plain(key.get_ref().to_string())
            } else if is_identifier(key.get_ref())
                && !scope
                    .families
                    .iter()
                    .any(|f| f.name == key.get_ref().as_ref())
            {
                return Err(self.err(
                    &key.span(),
                    ErrorKind::ExtraEquation,
                    format!(
                        "equation for '{}', which is not a variable; variables: {declared}",
                        key.get_ref()
                    ),
                ));
            } else {
                self.key(key, &mut constants, &scope, &names, forced)?
            };
            match target {
                Target::Plain(v) if plain.iter().any(|(p, _)| *p == v) => {
                    let source = self.source_string(value, "an equation")?;
                    plain_equations.push((key.get_ref().as_ref(), source));
                }
                Target::Plain(v) => {
                    let family = scope.families.iter().find(|f| f.name == v);
                    let message = match family {
                        Some(f) => format!(
                            "'{v}' is an indexed variable ({}): key its equation by an \
                             element, such as \"{v}[i]\"",
                            f.describe()
                        ),
                        None => format!(
                            "equation for '{v}', which is not a variable; variables: {declared}"
                        ),
                    };
                    return Err(self.err(&key.span(), ErrorKind::ExtraEquation, message));
                }
                Target::Element(pattern) => {
                    let family = &scope.families[pattern.family];
                    for (k, slot) in pattern.slots.iter().enumerate() {
                        let (lo, hi) = family.ranges[k];
                        if let Slot::Fixed(v) = *slot {
                            if v < lo || v > hi {
                                return Err(self.err(
                                    &key.span(),
                                    ErrorKind::ExtraEquation,
                                    format!(
                                        "equation for '{}', which is no element of {} (index \
                                         {v} is outside {lo}..{hi}); out-of-range values go \
                                         in [boundary]",
                                        key.get_ref(),
                                        family.describe()
                                    ),
                                ));
                            }
                        }
                    }
                    let source = self.source_string(value, "an equation")?;
                    patterns.push(pattern);
                    pattern_equations.push((source, key.get_ref().to_string(), key.span()));
                }
            }
        }
        let mut builder =
            Builder::with_registers(equation_inputs, input_count + usize::from(forced));
        for var in &state {
            match var {
                Var::Plain(v) => {
                    let Some((_, source)) = plain_equations.iter().find(|(k, _)| k == v) else {
                        return Err(self.err(
                            &eq_key.span(),
                            ErrorKind::MissingEquation,
                            format!("no equation for variable '{v}' in [equations]"),
                        ));
                    };
                    builder
                        .add_tokens(&source.tokens, &scope, &[])
                        .map_err(|e| self.expr_error(source, &boundary, &e))?;
                }
                Var::Element(f, p) => {
                    let family = &scope.families[*f];
                    let index = family.index(*p);
                    let element = || element_name(&family.name, &index);
                    let k = match select(patterns.iter(), *f, &index) {
                        Ok(Some(k)) => k,
                        Ok(None) => {
                            return Err(self.err(
                                &eq_key.span(),
                                ErrorKind::MissingEquation,
                                format!(
                                    "no equation for {} in [equations] (a key such as \"{}[i]\" \
                                     gives every element of {} one)",
                                    element(),
                                    family.name,
                                    family.describe()
                                ),
                            ))
                        }
                        Err((a, b)) => {
                            return Err(self.err(
                                &pattern_equations[b].2,
                                ErrorKind::DuplicateName,
                                format!(
                                    "{} matches both [equations] \"{}\" and \"{}\" (as many \
                                     fixed indices); give it an equation of its own",
                                    element(),
                                    pattern_equations[a].1,
                                    pattern_equations[b].1
                                ),
                            ))
                        }
                    };
                    let bound = patterns[k].bindings(&index);
                    let source = &pattern_equations[k].0;
                    builder
                        .add_tokens(&source.tokens, &scope, &bound)
                        .map_err(|mut e| {
                            e.message = format!("{} (in the equation of {})", e.message, element());
                            self.expr_error(source, &boundary, &e)
                        })?;
                }
            }
        }
        let rhs = builder.finish();

        let mut derived_names = Vec::new();
        let mut derived_sources = Vec::new();
        if let Some((_, value)) = entry("derived") {
            for (key, value) in self.table(value, "derived")? {
                self.add_name(&mut names, key.get_ref(), key.span())?;
                derived_names.push(key.get_ref().to_string());
                derived_sources.push(value);
            }
        }
        let builder = Builder::with_registers(inputs.clone(), input_count);
        let derived = self.compile(builder, &derived_sources, &scope, &boundary)?;

        let mut event_names = Vec::new();
        let mut event_sources = Vec::new();
        if let Some((_, value)) = entry("events") {
            for (key, value) in self.table(value, "events")? {
                self.add_name(&mut names, key.get_ref(), key.span())?;
                event_names.push(key.get_ref().to_string());
                event_sources.push(value);
            }
        }
        let builder = Builder::with_registers(inputs.clone(), input_count);
        let events = self.compile(builder, &event_sources, &scope, &boundary)?;

        let start = self.start(
            entry("start"),
            &state,
            &plain,
            &declared,
            &parameters,
            &scope,
            &names,
            forced,
            &mut constants,
        )?;

        if forcing.is_some() {
            self.time_is_free(&names)?;
        }

        Ok(ModelProblem {
            info: ProblemInfo {
                name,
                description,
                variables,
                parameters,
                derived: derived_names,
                start,
            },
            rhs,
            derived,
            event_names,
            events,
            period,
            sizes,
        })
    }

    /// The `[sizes]` table (integers), with `overrides` applied; each size is a name.
    fn sizes(
        &self,
        entry: Option<Entry<'_>>,
        overrides: &[(String, i64)],
        names: &mut Vec<(String, Range<usize>)>,
    ) -> Result<Vec<(String, i64)>, ModelError> {
        let mut sizes = Vec::new();
        if let Some((_, value)) = entry {
            for (key, value) in self.table(value, "sizes")? {
                let size = key.get_ref().as_ref();
                self.add_name(names, size, key.span())?;
                let v = match value.get_ref() {
                    DeValue::Integer(i) => {
                        i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()).ok()
                    }
                    _ => None,
                };
                let Some(v) = v.filter(|v| (v.unsigned_abs() as f64) <= MAX_INTEGER) else {
                    return Err(self.err(
                        &value.span(),
                        ErrorKind::Invalid,
                        format!("size '{size}' must be an integer (at most 2^53 in magnitude)"),
                    ));
                };
                sizes.push((size.to_owned(), v));
            }
        }
        for (size, v) in overrides {
            let Some(slot) = sizes.iter_mut().find(|(k, _)| k == size) else {
                let known: Vec<&str> = sizes.iter().map(|(k, _)| k.as_str()).collect();
                let known = if known.is_empty() {
                    "the file has no [sizes]".to_owned()
                } else {
                    format!("its sizes: {}", known.join(", "))
                };
                return Err(self.err_at(
                    None,
                    ErrorKind::Invalid,
                    format!("no size '{size}' to set ({known})"),
                ));
            };
            if (v.unsigned_abs() as f64) > MAX_INTEGER {
                return Err(self.err_at(
                    None,
                    ErrorKind::Invalid,
                    format!("size {size} = {v} is too large (at most 2^53 in magnitude)"),
                ));
            }
            slot.1 = *v;
        }
        Ok(sizes)
    }

    /// One item of `variables`: a plain name, or a declaration of indexed families
    /// (`u[1..n]`, `(u, v)[1..n]`, `u[1..n, 1..m]`) appended to the state in order.
    fn declare(
        &self,
        item: &Spanned<DeValue<'_>>,
        constants: &mut Builder,
        scope: &mut Scope,
        names: &mut Vec<(String, Range<usize>)>,
        state: &mut Vec<Var>,
        plain: &mut Vec<(String, u32)>,
    ) -> Result<(), ModelError> {
        let v = self.string(item, "a variable name")?;
        let at = |offset: usize| expression_offset(self.text, &item.span(), v, offset);
        // An entry without '[' is a plain name, as in a file without indexed variables.
        if !v.contains('[') {
            self.add_name(names, v, item.span())?;
            plain.push((v.to_owned(), state.len() as u32));
            state.push(Var::Plain(v.to_owned()));
            return Ok(());
        }
        let declaration = lex(v)
            .and_then(|tokens| constants.declaration(&tokens, scope))
            .map_err(|e| self.err_at(Some(at(e.offset)), expression_kind(&e), e.message))?;
        let ranges = declaration.ranges.unwrap_or_default();
        let mut len: usize = 1;
        for &(lo, hi, offset) in &ranges {
            if hi < lo {
                let why = if hi == lo - 1 {
                    "is empty"
                } else {
                    "is reversed (its upper bound is below its lower bound)"
                };
                return Err(self.err_at(
                    Some(at(offset)),
                    ErrorKind::Invalid,
                    format!("the range {lo}..{hi} of '{v}' {why}; a range is lo..hi with lo <= hi"),
                ));
            }
            len = usize::try_from(hi - lo + 1)
                .ok()
                .and_then(|width| len.checked_mul(width))
                .unwrap_or(usize::MAX);
        }
        let members = declaration.names.len();
        let total = len
            .checked_mul(members)
            .and_then(|l| l.checked_add(state.len()))
            .filter(|&t| t <= MAX_UNKNOWNS);
        let Some(total) = total else {
            return Err(self.err(
                &item.span(),
                ErrorKind::Invalid,
                format!(
                    "'{v}' makes the model larger than {MAX_UNKNOWNS} unknowns ({len} elements \
                     per family)"
                ),
            ));
        };
        let base = state.len();
        for (m, (family, offset)) in declaration.names.iter().enumerate() {
            let offset = at(*offset);
            self.add_name(names, family, offset..offset)?;
            scope.families.push(Family {
                name: family.clone(),
                ranges: ranges.iter().map(|&(lo, hi, _)| (lo, hi)).collect(),
                base: base + m,
                stride: members,
            });
        }
        let first = scope.families.len() - members;
        state.reserve(total - base);
        for p in 0..len {
            for m in 0..members {
                state.push(Var::Element(first + m, p));
            }
        }
        Ok(())
    }

    /// A key of `[equations]`, `[boundary]` or `[start]`: a plain name, or a pattern over
    /// a family's elements whose fresh index names are no other name (nor the time `t` of
    /// a forced model).
    fn key(
        &self,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        constants: &mut Builder,
        scope: &Scope,
        names: &[(String, Range<usize>)],
        forced: bool,
    ) -> Result<Target, ModelError> {
        let text = key.get_ref().as_ref();
        let at = |offset: usize| expression_offset(self.text, &key.span(), text, offset);
        let parsed = lex(text)
            .and_then(|tokens| constants.key(&tokens, scope))
            .map_err(|e| self.err_at(Some(at(e.offset)), expression_kind(&e), e.message))?;
        let Some(slots) = parsed.slots else {
            return Ok(Target::Plain(parsed.name));
        };
        let Some(family) = scope.families.iter().position(|f| f.name == parsed.name) else {
            let families: Vec<String> = scope.families.iter().map(Family::describe).collect();
            let families = if families.is_empty() {
                "none".to_owned()
            } else {
                families.join(", ")
            };
            return Err(self.err_at(
                Some(at(parsed.at)),
                ErrorKind::ExtraEquation,
                format!(
                    "'{}' is no indexed variable; indexed variables: {families}",
                    parsed.name
                ),
            ));
        };
        let dims = scope.families[family].ranges.len();
        if slots.len() != dims {
            return Err(self.err_at(
                Some(at(parsed.at)),
                ErrorKind::Invalid,
                format!(
                    "'{}' has {dims} indices ({}), the key '{text}' has {}",
                    parsed.name,
                    scope.families[family].describe(),
                    slots.len()
                ),
            ));
        }
        let mut fresh: Vec<&str> = Vec::new();
        for (slot, offset) in &slots {
            let Slot::Any(index) = slot else { continue };
            let clash = if is_reserved(index) {
                Some("a function or constant of the expression language".to_owned())
            } else if forced && index == TIME {
                Some("the time of a forced model".to_owned())
            } else if fresh.contains(&index.as_str()) {
                Some("used twice in this key".to_owned())
            } else {
                names
                    .iter()
                    .find(|(n, _)| n == index)
                    .map(|_| "a name of the model".to_owned())
            };
            if let Some(clash) = clash {
                return Err(self.err_at(
                    Some(at(*offset)),
                    ErrorKind::DuplicateName,
                    format!("index name '{index}' is {clash}; choose another"),
                ));
            }
            fresh.push(index);
        }
        Ok(Target::Element(KeyPattern {
            family,
            slots: slots.into_iter().map(|(slot, _)| slot).collect(),
        }))
    }

    /// The expression `value` (a string, or a number where `what` allows one), lexed.
    fn source<'v>(
        &self,
        value: &'v Spanned<DeValue<'v>>,
        what: &str,
    ) -> Result<Source<'v>, ModelError> {
        if let DeValue::String(_) = value.get_ref() {
            return self.source_string(value, what);
        }
        let v = self.number(value, what)?;
        let tokens = vec![
            Token {
                tok: Tok::Num(v),
                at: 0,
            },
            Token {
                tok: Tok::End,
                at: 0,
            },
        ];
        Ok(Source {
            value,
            text: String::new(),
            tokens,
        })
    }

    /// The string expression `value`, lexed.
    fn source_string<'v>(
        &self,
        value: &'v Spanned<DeValue<'v>>,
        what: &str,
    ) -> Result<Source<'v>, ModelError> {
        let text = self.string(value, what)?.to_owned();
        let mut source = Source {
            value,
            text,
            tokens: Vec::new(),
        };
        source.tokens = lex(&source.text).map_err(|e| self.expr_error(&source, &[], &e))?;
        Ok(source)
    }

    /// The value of a constant expression (numbers, sizes, constants, `bound` indices;
    /// parameters' values when `scope` holds them).
    fn constant(
        &self,
        builder: &mut Builder,
        source: &Source<'_>,
        scope: &Scope,
        bound: &[(String, i64)],
        what: &str,
    ) -> Result<f64, ModelError> {
        let v = builder
            .evaluate(&source.tokens, scope, bound)
            .map_err(|e| self.expr_error(source, &[], &e))?;
        match v {
            Some(v) if v.is_finite() => Ok(v),
            Some(v) => Err(self.err(
                &source.value.span(),
                ErrorKind::NonFiniteValue,
                format!("{what} is {v}; it must be a finite number"),
            )),
            None => Err(self.err(
                &source.value.span(),
                ErrorKind::Invalid,
                format!("{what} must be a constant expression"),
            )),
        }
    }

    /// The `[start]` table: a number or constant expression (of the sizes, constants and
    /// parameters' values) per plain variable, and per element pattern (also of its
    /// indices); elements take the most specific matching key; the rest start at 0.
    #[allow(clippy::too_many_arguments)]
    fn start(
        &self,
        entry: Option<Entry<'_>>,
        state: &[Var],
        plain: &[(String, u32)],
        declared: &str,
        parameters: &[Parameter],
        scope: &Scope,
        names: &[(String, Range<usize>)],
        forced: bool,
        constants: &mut Builder,
    ) -> Result<Vec<f64>, ModelError> {
        let mut start = vec![0.0; state.len()];
        let Some((_, value)) = entry else {
            return Ok(start);
        };
        let mut values = Scope {
            constants: scope.constants.clone(),
            ..Scope::default()
        };
        values
            .constants
            .extend(parameters.iter().map(|p| (p.name.clone(), p.default)));
        let mut patterns = Vec::new();
        let mut sources = Vec::new();
        for (key, value) in self.table(value, "start")? {
            let what = format!("start value of '{}'", key.get_ref());
            let target = if is_identifier(key.get_ref())
                && !scope
                    .families
                    .iter()
                    .any(|f| f.name == key.get_ref().as_ref())
            {
                Target::Plain(key.get_ref().to_string())
            } else {
                self.key(key, constants, scope, names, forced)?
            };
            match target {
                Target::Plain(v) => {
                    let Some(&(_, register)) = plain.iter().find(|(p, _)| *p == v) else {
                        return Err(self.err(
                            &key.span(),
                            ErrorKind::ExtraEquation,
                            format!(
                                "start value for '{}', which is not a variable; variables: \
                                 {declared}",
                                key.get_ref()
                            ),
                        ));
                    };
                    let source = self.source(value, &what)?;
                    start[register as usize] =
                        self.constant(constants, &source, &values, &[], &what)?;
                }
                Target::Element(pattern) => {
                    patterns.push(pattern);
                    sources.push((self.source(value, &what)?, what, key.span()));
                }
            }
        }
        if patterns.is_empty() {
            return Ok(start);
        }
        for (register, var) in state.iter().enumerate() {
            let Var::Element(f, p) = var else { continue };
            let family = &scope.families[*f];
            let index = family.index(*p);
            let k = match select(patterns.iter(), *f, &index) {
                Ok(Some(k)) => k,
                Ok(None) => continue,
                Err((a, b)) => {
                    return Err(self.err(
                        &sources[b].2,
                        ErrorKind::DuplicateName,
                        format!(
                            "{} matches both [start] \"{}\" and \"{}\" (as many fixed \
                             indices); give it a value of its own",
                            element_name(&family.name, &index),
                            self.text.get(sources[a].2.clone()).unwrap_or("?"),
                            self.text.get(sources[b].2.clone()).unwrap_or("?"),
                        ),
                    ))
                }
            };
            let bound = patterns[k].bindings(&index);
            let (source, what, _) = &sources[k];
            start[register] = self.constant(constants, source, &values, &bound, what)?;
        }
        Ok(start)
    }

    /// Refuses a name `t` (the time of a forced model) among `names`.
    fn time_is_free(&self, names: &[(String, Range<usize>)]) -> Result<(), ModelError> {
        match names.iter().find(|(n, _)| n == TIME) {
            Some((_, span)) => Err(self.err(
                span,
                ErrorKind::DuplicateName,
                format!(
                    "'{TIME}' is the time in the equations of a forced model (one with \
                     [forcing]); choose another name"
                ),
            )),
            None => Ok(()),
        }
    }

    /// The `period` expression of the `[forcing]` table `value` (at `key`).
    fn forcing_period<'v>(
        &self,
        key: &Spanned<std::borrow::Cow<'_, str>>,
        value: &'v Spanned<DeValue<'v>>,
    ) -> Result<&'v Spanned<DeValue<'v>>, ModelError> {
        let mut period = None;
        for (k, v) in self.table(value, "forcing")? {
            if k.get_ref() != "period" {
                return Err(self.err(
                    &k.span(),
                    ErrorKind::Invalid,
                    format!(
                        "unknown key '{}' in [forcing]; it has one key, period = \"...\" \
                         (an expression of the parameters)",
                        k.get_ref()
                    ),
                ));
            }
            period = Some(v);
        }
        period.ok_or_else(|| {
            self.err(
                &key.span(),
                ErrorKind::Invalid,
                "[forcing] has no period = \"...\" (the forcing period, an expression of the \
                 parameters, e.g. \"2*pi/Omega\")"
                    .into(),
            )
        })
    }

    fn string<'v>(
        &self,
        value: &'v Spanned<DeValue<'_>>,
        what: &str,
    ) -> Result<&'v str, ModelError> {
        match value.get_ref() {
            DeValue::String(s) => Ok(s.as_ref()),
            other => Err(self.err(
                &value.span(),
                ErrorKind::Invalid,
                format!("{what} must be a string, found a {}", other.type_str()),
            )),
        }
    }

    fn table<'v>(
        &self,
        value: &'v Spanned<DeValue<'v>>,
        what: &str,
    ) -> Result<Vec<Entry<'v>>, ModelError> {
        match value.get_ref() {
            DeValue::Table(t) => Ok(t.iter().collect()),
            other => Err(self.err(
                &value.span(),
                ErrorKind::Invalid,
                format!("'{what}' must be a table, found a {}", other.type_str()),
            )),
        }
    }

    fn number(&self, value: &Spanned<DeValue<'_>>, what: &str) -> Result<f64, ModelError> {
        let v = match value.get_ref() {
            DeValue::Float(f) => f.as_str().replace('_', "").parse::<f64>().ok(),
            DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
                .ok()
                .map(|i| i as f64),
            other => {
                return Err(self.err(
                    &value.span(),
                    ErrorKind::Invalid,
                    format!("{what} must be a number, found a {}", other.type_str()),
                ))
            }
        };
        match v {
            Some(v) if v.is_finite() => Ok(v),
            Some(v) => Err(self.err(
                &value.span(),
                ErrorKind::NonFiniteValue,
                format!("{what} is {v}; it must be a finite number"),
            )),
            None => Err(self.err(
                &value.span(),
                ErrorKind::Invalid,
                format!("{what} is not a valid number"),
            )),
        }
    }

    fn add_name(
        &self,
        names: &mut Vec<(String, Range<usize>)>,
        name: &str,
        span: Range<usize>,
    ) -> Result<(), ModelError> {
        if !is_identifier(name) {
            return Err(self.err(
                &span,
                ErrorKind::Invalid,
                format!(
                    "'{name}' is not a valid name (a letter or '_', then letters, digits or '_')"
                ),
            ));
        }
        if is_reserved(name) {
            return Err(self.err(
                &span,
                ErrorKind::DuplicateName,
                format!("'{name}' is a function or constant of the expression language; choose another name"),
            ));
        }
        if let Some((_, first)) = names.iter().find(|(n, _)| n == name) {
            let (line, column) = line_column(self.text, first.start);
            return Err(self.err(
                &span,
                ErrorKind::DuplicateName,
                format!("name '{name}' is used twice (first at line {line}, column {column})"),
            ));
        }
        names.push((name.to_owned(), span));
        Ok(())
    }

    /// Compiles the expressions `values` as the outputs of `builder`; errors in a
    /// boundary value are placed in `boundary`'s.
    fn compile(
        &self,
        mut builder: Builder,
        values: &[&Spanned<DeValue<'_>>],
        scope: &Scope,
        boundary: &[Source<'_>],
    ) -> Result<Program, ModelError> {
        for value in values {
            let source = self.source_string(value, "an equation")?;
            builder
                .add_tokens(&source.tokens, scope, &[])
                .map_err(|e| self.expr_error(&source, boundary, &e))?;
        }
        Ok(builder.finish())
    }

    /// The error `e` of the expression `source` (or of the boundary value it names) at
    /// its line and column.
    fn expr_error(
        &self,
        source: &Source<'_>,
        boundary: &[Source<'_>],
        e: &ExprError,
    ) -> ModelError {
        let source = match e.boundary.and_then(|k| boundary.get(k)) {
            Some(rule) => rule,
            None => source,
        };
        let span = source.value.span();
        let offset = expression_offset(self.text, &span, &source.text, e.offset);
        self.err_at(Some(offset), expression_kind(e), e.message.clone())
    }
}

/// One state variable: a plain one, or the element of a family at a position.
enum Var {
    Plain(String),
    Element(usize, usize),
}

/// What a key of a table over variables names.
enum Target {
    Plain(String),
    Element(KeyPattern),
}

/// An expression of the file: its TOML value, its decoded text and its tokens.
struct Source<'v> {
    value: &'v Spanned<DeValue<'v>>,
    text: String,
    tokens: Vec<Token>,
}

/// The element a pattern names when all its indices are fixed.
fn fixed_index(pattern: &KeyPattern) -> Option<Vec<i64>> {
    pattern
        .slots
        .iter()
        .map(|slot| match slot {
            Slot::Fixed(v) => Some(*v),
            Slot::Any(_) => None,
        })
        .collect()
}

/// The kind of an expression's error.
fn expression_kind(e: &ExprError) -> ErrorKind {
    if e.unknown_name {
        ErrorKind::UnknownName
    } else {
        ErrorKind::Syntax
    }
}

/// File byte offset of byte `offset` of the decoded string whose TOML value spans `span`.
/// Exact when the string has no escape sequences (then the raw text between the quotes is
/// the decoded text); otherwise the start of the string.
fn expression_offset(text: &str, span: &Range<usize>, decoded: &str, offset: usize) -> usize {
    let Some(raw) = text.get(span.clone()) else {
        return span.start;
    };
    let delim = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
        3
    } else {
        1
    };
    if raw.len() < 2 * delim {
        return span.start;
    }
    let Some(mut content) = raw.get(delim..raw.len() - delim) else {
        return span.start;
    };
    let mut skip = delim;
    if delim == 3 {
        // TOML drops a newline right after the opening quotes.
        if let Some(rest) = content.strip_prefix("\r\n") {
            content = rest;
            skip += 2;
        } else if let Some(rest) = content.strip_prefix('\n') {
            content = rest;
            skip += 1;
        }
    }
    if content == decoded {
        span.start + skip + offset.min(decoded.len())
    } else {
        span.start
    }
}
