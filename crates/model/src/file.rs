//! Model files (TOML) and the problem they define.

use std::fmt;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

use continuation::sparsity::Pattern;
use continuation::{Parameter, Problem, ProblemInfo, Scalar};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::expr::{compile, is_identifier, is_reserved, line_column, ExprError};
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
        let problem = Self::parse(&text, &file, &stem)?;
        Ok((problem, text))
    }

    /// Compiles model-file text; `file` names it in errors, `default_name` is the problem's
    /// name when the file has no `name` key.
    pub fn parse(text: &str, file: &str, default_name: &str) -> Result<ModelProblem, ModelError> {
        Reader { text, file }.read(default_name)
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

const KEYS: [&str; 9] = [
    "name",
    "description",
    "variables",
    "parameters",
    "equations",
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

    fn read(&self, default_name: &str) -> Result<ModelProblem, ModelError> {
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

        // Names: variables, parameters, derived quantities; all distinct.
        let mut names: Vec<(String, Range<usize>)> = Vec::new();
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
        let mut variables = Vec::new();
        for item in array.iter() {
            let v = self.string(item, "a variable name")?;
            self.add_name(&mut names, v, item.span())?;
            variables.push(v.to_owned());
        }

        let mut parameters = Vec::new();
        if let Some((_, value)) = entry("parameters") {
            for (key, value) in self.table(value, "parameters")? {
                let pname = key.get_ref().as_ref();
                self.add_name(&mut names, pname, key.span())?;
                let v = self.number(value, &format!("parameter '{pname}'"))?;
                parameters.push(Parameter::new(pname, v, "model-file parameter"));
            }
        }

        let mut inputs = variables.clone();
        inputs.extend(parameters.iter().map(|p| p.name.clone()));
        // A forced model: the period is an expression of the parameters, and the
        // equations (only they) may use the time as their last input.
        let forcing = entry("forcing");
        let period = match forcing {
            Some((key, value)) => {
                let source = self.forcing_period(key, value)?;
                let names: Vec<String> = parameters.iter().map(|p| p.name.clone()).collect();
                Some(self.compile(&[source], &names)?)
            }
            None => None,
        };
        let mut equation_inputs = inputs.clone();
        if forcing.is_some() {
            self.time_is_free(&names)?;
            equation_inputs.push(TIME.into());
        }

        // Equations: exactly one per variable, compiled in the variables' order.
        let Some((eq_key, eq_value)) = entry("equations") else {
            return Err(self.err_at(
                None,
                ErrorKind::MissingEquation,
                format!(
                    "missing table [equations] with one equation per variable ({})",
                    variables.join(", ")
                ),
            ));
        };
        let equations = self.table(eq_value, "equations")?;
        for (key, _) in &equations {
            if !variables.iter().any(|v| v == key.get_ref().as_ref()) {
                return Err(self.err(
                    &key.span(),
                    ErrorKind::ExtraEquation,
                    format!(
                        "equation for '{}', which is not a variable; variables: {}",
                        key.get_ref(),
                        variables.join(", ")
                    ),
                ));
            }
        }
        let mut sources = Vec::new();
        for v in &variables {
            let Some((_, value)) = equations.iter().find(|(k, _)| k.get_ref() == v.as_str()) else {
                return Err(self.err(
                    &eq_key.span(),
                    ErrorKind::MissingEquation,
                    format!("no equation for variable '{v}' in [equations]"),
                ));
            };
            sources.push(*value);
        }
        let rhs = self.compile(&sources, &equation_inputs)?;

        let mut derived_names = Vec::new();
        let mut derived_sources = Vec::new();
        if let Some((_, value)) = entry("derived") {
            for (key, value) in self.table(value, "derived")? {
                self.add_name(&mut names, key.get_ref(), key.span())?;
                derived_names.push(key.get_ref().to_string());
                derived_sources.push(value);
            }
        }
        let derived = self.compile(&derived_sources, &inputs)?;

        let mut event_names = Vec::new();
        let mut event_sources = Vec::new();
        if let Some((_, value)) = entry("events") {
            for (key, value) in self.table(value, "events")? {
                self.add_name(&mut names, key.get_ref(), key.span())?;
                event_names.push(key.get_ref().to_string());
                event_sources.push(value);
            }
        }
        let events = self.compile(&event_sources, &inputs)?;

        let mut start = vec![0.0; variables.len()];
        if let Some((_, value)) = entry("start") {
            for (key, value) in self.table(value, "start")? {
                let Some(i) = variables.iter().position(|v| v == key.get_ref().as_ref()) else {
                    return Err(self.err(
                        &key.span(),
                        ErrorKind::ExtraEquation,
                        format!(
                            "start value for '{}', which is not a variable; variables: {}",
                            key.get_ref(),
                            variables.join(", ")
                        ),
                    ));
                };
                start[i] = self.number(value, &format!("start value of '{}'", key.get_ref()))?;
            }
        }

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
        })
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

    fn compile(
        &self,
        values: &[&Spanned<DeValue<'_>>],
        inputs: &[String],
    ) -> Result<Program, ModelError> {
        let mut sources = Vec::new();
        for value in values {
            sources.push(self.string(value, "an equation")?);
        }
        compile(&sources, inputs).map_err(|(i, e)| self.expr_error(values[i], sources[i], &e))
    }

    fn expr_error(&self, value: &Spanned<DeValue<'_>>, decoded: &str, e: &ExprError) -> ModelError {
        let span = value.span();
        let offset = expression_offset(self.text, &span, decoded, e.offset);
        let kind = if e.unknown_name {
            ErrorKind::UnknownName
        } else {
            ErrorKind::Syntax
        };
        self.err_at(Some(offset), kind, e.message.clone())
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
