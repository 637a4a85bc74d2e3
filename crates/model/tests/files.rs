//! Model files: loading, and errors that name the file, line and column.

use std::path::{Path, PathBuf};

use continuation::{DynProblem, Problem};
use model::{ErrorKind, ModelError, ModelProblem};

const GOOD: &str = r#"name = "duffing-slow-flow"
variables = ["p", "q"]
[parameters]
sigma = -1.0
mu = 0.1
alpha = 1
k = 1.0
[equations]
p = "-mu*p - (sigma - 3*alpha/8*(p^2 + q^2))*q"
q = "-mu*q + (sigma - 3*alpha/8*(p^2 + q^2))*p - k/2"
[derived]
a = "sqrt(p^2 + q^2)"
[start]
q = 0.5
"#;

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bifurcar-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load_err(name: &str, text: &str) -> ModelError {
    let path = write(name, text);
    match ModelProblem::load(&path) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e,
    }
}

/// Asserts the error's kind, position and that its message contains `text`, and that the
/// displayed form starts with `FILE: line L, column C:`.
fn check(err: &ModelError, kind: ErrorKind, line: usize, column: usize, text: &str) {
    assert_eq!(err.kind, kind, "{err}");
    assert_eq!(err.position, Some((line, column)), "{err}");
    let shown = err.to_string();
    assert!(shown.contains(text), "{shown}");
    let prefix = format!("{}: line {line}, column {column}: ", err.file);
    assert!(shown.starts_with(&prefix), "{shown}");
    assert!(err.file.ends_with(".toml"));
}

#[test]
fn the_design_example_loads_in_order() {
    let path = write("good.toml", GOOD);
    let m = ModelProblem::load(&path).unwrap();
    let info = Problem::info(&m);
    assert_eq!(info.name, "duffing-slow-flow");
    assert_eq!(info.variables, ["p", "q"]);
    let params: Vec<(&str, f64)> = info
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), p.default))
        .collect();
    assert_eq!(
        params,
        [("sigma", -1.0), ("mu", 0.1), ("alpha", 1.0), ("k", 1.0)]
    );
    assert_eq!(info.derived, ["a"]);
    assert_eq!(info.start, [0.0, 0.5]);
    let mut f = [0.0; 2];
    m.rhs_f64(&[0.3, 0.4], &info.default_parameters(), &mut f);
    let d = -1.0 - 3.0 / 8.0 * 0.25;
    assert!((f[0] - (-0.1 * 0.3 - d * 0.4)).abs() < 1e-15);
    assert!((f[1] - (-0.1 * 0.4 + d * 0.3 - 0.5)).abs() < 1e-15);
    let mut a = [0.0];
    DynProblem::derived(&m, &[0.3, 0.4], &info.default_parameters(), &mut a);
    assert!((a[0] - 0.5).abs() < 1e-15);
}

#[test]
fn name_defaults_to_the_file_stem() {
    let text = GOOD.replace("name = \"duffing-slow-flow\"\n", "");
    let m = ModelProblem::load(&write("my-system.toml", &text)).unwrap();
    assert_eq!(Problem::info(&m).name, "my-system");
}

#[test]
fn syntax_error_in_an_equation() {
    let text = GOOD.replace("- k/2\"", "- k/\"");
    let err = load_err("syntax.toml", &text);
    // Line 10: q = "-mu*q + ... - k/" ; the end of the expression is just before the quote.
    let col = text.lines().nth(9).unwrap().rfind('"').unwrap() + 1;
    check(&err, ErrorKind::Syntax, 10, col, "expected a number");
}

#[test]
fn unknown_name_points_at_the_name() {
    let text = GOOD.replace(
        "(sigma - 3*alpha/8*(p^2 + q^2))*q",
        "(sigma - 3*beta/8*(p^2 + q^2))*q",
    );
    let err = load_err("unknown.toml", &text);
    let col = text.lines().nth(8).unwrap().find("beta").unwrap() + 1;
    check(&err, ErrorKind::UnknownName, 9, col, "unknown name 'beta'");
    assert!(err.message.contains("sigma, mu, alpha, k"), "{err}");
}

#[test]
fn multi_line_equations_map_to_the_right_line() {
    let text = GOOD.replace(
        "q = \"-mu*q + (sigma - 3*alpha/8*(p^2 + q^2))*p - k/2\"",
        "q = \"\"\"\n  -mu*q\n  + (sigma - 3*alpha/8*(p^2 + q^2))*p\n  - kk/2\"\"\"",
    );
    let err = load_err("multiline.toml", &text);
    check(&err, ErrorKind::UnknownName, 13, 5, "'kk'");
    // Literal strings too: the error is at the closing quote.
    let text = GOOD
        .replace("p = \"-mu*p", "p = '-mu*p")
        .replace("*q\"\nq", "*q +'\nq");
    let err = load_err("literal.toml", &text);
    let col = text.lines().nth(8).unwrap().rfind('\'').unwrap() + 1;
    check(&err, ErrorKind::Syntax, 9, col, "expected a number");
}

#[test]
fn a_name_used_twice() {
    let text = GOOD.replace("mu = 0.1", "mu = 0.1\np = 2.0");
    let err = load_err("dup.toml", &text);
    check(
        &err,
        ErrorKind::DuplicateName,
        6,
        1,
        "name 'p' is used twice (first at line 2, column 14)",
    );
    let err = load_err(
        "dupvar.toml",
        &GOOD.replace("[\"p\", \"q\"]", "[\"p\", \"p\"]"),
    );
    check(&err, ErrorKind::DuplicateName, 2, 19, "'p' is used twice");
    let err = load_err(
        "reserved.toml",
        &GOOD.replace("alpha = 1\n", "alpha = 1\npi = 3\n"),
    );
    check(
        &err,
        ErrorKind::DuplicateName,
        7,
        1,
        "'pi' is a function or constant",
    );
    let err = load_err("dupderived.toml", &GOOD.replace("a = \"sqrt", "k = \"sqrt"));
    check(&err, ErrorKind::DuplicateName, 12, 1, "'k' is used twice");
}

#[test]
fn missing_and_extra_equations() {
    let text = GOOD.replace(
        "q = \"-mu*q + (sigma - 3*alpha/8*(p^2 + q^2))*p - k/2\"\n",
        "",
    );
    let err = load_err("missing.toml", &text);
    check(
        &err,
        ErrorKind::MissingEquation,
        8,
        2,
        "no equation for variable 'q'",
    );
    let text = GOOD.replace("[derived]", "r = \"p\"\n[derived]");
    let err = load_err("extra.toml", &text);
    check(
        &err,
        ErrorKind::ExtraEquation,
        11,
        1,
        "equation for 'r', which is not a variable",
    );
    let err = load_err("start.toml", &GOOD.replace("q = 0.5", "z = 0.5"));
    check(&err, ErrorKind::ExtraEquation, 14, 1, "start value for 'z'");
    let err = load_err("noeq.toml", &GOOD[..GOOD.find("[equations]").unwrap()]);
    assert_eq!(err.kind, ErrorKind::MissingEquation);
    assert!(err
        .to_string()
        .starts_with(&format!("{}: missing table [equations]", err.file)));
}

#[test]
fn non_finite_values() {
    for (bad, shown) in [("inf", "inf"), ("-inf", "-inf"), ("nan", "NaN")] {
        let err = load_err(
            "nonfinite.toml",
            &GOOD.replace("sigma = -1.0", &format!("sigma = {bad}")),
        );
        check(
            &err,
            ErrorKind::NonFiniteValue,
            4,
            9,
            &format!("parameter 'sigma' is {shown}"),
        );
    }
    let err = load_err("nonfinite-start.toml", &GOOD.replace("q = 0.5", "q = nan"));
    check(&err, ErrorKind::NonFiniteValue, 14, 5, "start value of 'q'");
}

#[test]
fn bad_toml_and_wrong_types() {
    let err = load_err("bad.toml", &GOOD.replace("mu = 0.1", "mu = = 0.1"));
    assert_eq!(err.kind, ErrorKind::Toml);
    assert_eq!(err.position.map(|p| p.0), Some(5), "{err}");
    let err = load_err(
        "dupkey.toml",
        &GOOD.replace("mu = 0.1", "mu = 0.1\nmu = 0.2"),
    );
    assert_eq!(err.kind, ErrorKind::Toml, "{err}");
    assert_eq!(err.position.map(|p| p.0), Some(6), "{err}");
    let err = load_err("type.toml", &GOOD.replace("mu = 0.1", "mu = \"0.1\""));
    check(
        &err,
        ErrorKind::Invalid,
        5,
        6,
        "parameter 'mu' must be a number, found a string",
    );
    let err = load_err("eqtype.toml", &GOOD.replace("p = \"-mu*p", "p = 3 #"));
    check(
        &err,
        ErrorKind::Invalid,
        9,
        5,
        "an equation must be a string",
    );
    let err = load_err("key.toml", &format!("colour = 1\n{GOOD}"));
    check(&err, ErrorKind::Invalid, 1, 1, "unknown key 'colour'");
    let err = load_err("vars.toml", &GOOD.replace("[\"p\", \"q\"]", "\"p\""));
    check(
        &err,
        ErrorKind::Invalid,
        2,
        13,
        "'variables' must be a list",
    );
    let err = load_err(
        "badname.toml",
        &GOOD.replace("[\"p\", \"q\"]", "[\"p\", \"2q\"]"),
    );
    check(&err, ErrorKind::Invalid, 2, 19, "'2q' is not a valid name");
}

#[test]
fn a_missing_file_is_an_io_error() {
    let err = ModelProblem::load(Path::new("/nonexistent/model.toml")).unwrap_err();
    assert_eq!(err.kind, ErrorKind::Io);
    assert!(
        err.to_string().starts_with("/nonexistent/model.toml: "),
        "{err}"
    );
}

const FORCED: &str = r#"name = "forced"
variables = ["x", "v"]
[parameters]
Omega = 2.0
F = 0.5
[equations]
x = "v"
v = "-x + F*cos(Omega*t)"
[forcing]
period = "2*pi/Omega"
"#;

#[test]
fn a_forced_model_has_its_time_and_period() {
    let m = ModelProblem::load(&write("forced.toml", FORCED)).unwrap();
    let p = [2.0, 0.5];
    let period: f64 = Problem::forcing_period(&m, &p).unwrap();
    assert!((period - std::f64::consts::PI).abs() < 1e-15);
    let mut f = [0.0; 2];
    m.rhs_at_f64(&[0.25, 1.5], 0.3, &p, &mut f);
    assert_eq!(f[0], 1.5);
    assert!((f[1] - (-0.25 + 0.5 * 0.6f64.cos())).abs() < 1e-15);
    // Its value at t = 0 is the autonomous view.
    m.rhs_f64(&[0.25, 1.5], &p, &mut f);
    assert!((f[1] - (-0.25 + 0.5)).abs() < 1e-15);
    // The derivative in t is exact: d/dt F cos(Omega t) = -F Omega sin(Omega t).
    let t = num_dual::Dual64::new(0.3, 1.0);
    let x = [0.25, 1.5].map(num_dual::Dual64::from);
    let pd = p.map(num_dual::Dual64::from);
    let mut fd = [num_dual::Dual64::from(0.0); 2];
    m.rhs_at_dual(&x, t, &pd, &mut fd);
    assert!((fd[1].eps + 0.5 * 2.0 * 0.6f64.sin()).abs() < 1e-15);
    // An autonomous model declares no period.
    let m = ModelProblem::load(&write("autonomous.toml", GOOD)).unwrap();
    assert!(DynProblem::forcing_period_f64(&m, &[-1.0, 0.1, 1.0, 1.0]).is_none());
}

#[test]
fn forcing_errors_name_line_and_column() {
    // The time without [forcing] is an unknown name.
    let text = FORCED.replace("[forcing]\nperiod = \"2*pi/Omega\"\n", "");
    let err = load_err("no-forcing.toml", &text);
    let col = text.lines().nth(7).unwrap().find("t)").unwrap() + 1;
    check(&err, ErrorKind::UnknownName, 8, col, "unknown name 't'");
    // The period is a function of the parameters only.
    let text = FORCED.replace("2*pi/Omega", "2*pi/x");
    let err = load_err("state-period.toml", &text);
    let col = text.lines().nth(9).unwrap().find("x\"").unwrap() + 1;
    check(&err, ErrorKind::UnknownName, 10, col, "unknown name 'x'");
    // [forcing] needs its period and nothing else.
    let text = FORCED.replace("period = ", "periode = ");
    let err = load_err("bad-key.toml", &text);
    check(
        &err,
        ErrorKind::Invalid,
        10,
        1,
        "unknown key 'periode' in [forcing]",
    );
    let text = FORCED.replace("period = \"2*pi/Omega\"\n", "");
    let err = load_err("no-period.toml", &text);
    check(&err, ErrorKind::Invalid, 9, 2, "no period");
    // In a forced model, t is the time and no other name.
    let text = FORCED.replace("F = 0.5", "t = 0.5");
    let err = load_err("t-parameter.toml", &text);
    check(&err, ErrorKind::DuplicateName, 5, 1, "'t' is the time");
}
