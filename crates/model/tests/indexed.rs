//! Indexed model files (`problems/models/bratu-1d.toml`, `brusselator-1d.toml`,
//! `bratu-2d.toml`) against the built-in sized problems they are the twins of: names,
//! start, residual and Jacobian at a point, the exact sparsity pattern; the size override;
//! the time to compile 10^5 unknowns; and every error of the indexed syntax with its line
//! and column.

use std::path::Path;
use std::time::Instant;

use continuation::eval::Evaluator;
use continuation::Problem;
use model::{ErrorKind, ModelError, ModelProblem};

fn load(file: &str, sizes: &[(&str, i64)]) -> ModelProblem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../problems/models")
        .join(file);
    let sizes: Vec<(String, i64)> = sizes.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    ModelProblem::load_sized(&path, &sizes)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// Residual and Jacobian `[f_x f_p]` of `problem` at `x`, parameters `p`, free parameter
/// `free`: `(f, jac)` with `jac` column-major `n x (n + 1)`.
fn evaluate<P: Problem>(problem: &P, x: &[f64], p: &[f64], free: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut eval = Evaluator::new(problem, p, free);
    let y: Vec<f64> = x.iter().copied().chain([p[free]]).collect();
    let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * (n + 1)]);
    eval.jacobian(&y, &mut f, &mut jac, n, n + 1);
    (f, jac)
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())),
            "{what}[{k}]: {x} vs {y}"
        );
    }
}

/// The non-zero entries of a column-major `n x n` matrix, as (row, column).
fn non_zeros(jac: &[f64], n: usize) -> Vec<(usize, usize)> {
    let mut entries = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if jac[j * n + i] != 0.0 {
                entries.push((i, j));
            }
        }
    }
    entries
}

/// The entries of a pattern, as (row, column).
fn entries(pattern: &continuation::sparsity::Pattern) -> Vec<(usize, usize)> {
    let n = pattern.dim();
    let mut entries: Vec<(usize, usize)> = (0..n)
        .flat_map(|j| pattern.column(j).iter().map(move |&i| (i, j)))
        .collect();
    entries.sort_by_key(|&(i, j)| (j, i));
    entries
}

#[test]
fn the_1d_bratu_file_is_the_builtin_problem() {
    let n = 9;
    let model = load("bratu-1d.toml", &[("n", n as i64)]);
    let native = samples::Bratu1d::new(n);
    let info = model.info();
    assert_eq!(info.name, "bratu-1d-model");
    assert_eq!(model.sizes(), [("n".to_string(), 9)]);
    assert_eq!(info.dim(), n);
    assert_eq!(info.variables[0], "u[1]");
    assert_eq!(info.variables[n - 1], "u[9]");
    let x: Vec<f64> = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    let (fm, jm) = evaluate(&model, &x, &[1.7], 0);
    let (fn_, jn) = evaluate(&native, &x, &[1.7], 0);
    assert_close(&fm, &fn_, 1e-15, "f");
    assert_close(&jm, &jn, 1e-15, "jacobian");
    // The pattern is exactly tridiagonal: the Jacobian's non-zeros, 3n - 2 of them.
    let pattern = Problem::jacobian_pattern(&model).unwrap();
    assert_eq!(pattern.nnz(), 3 * n - 2);
    assert_eq!(entries(&pattern), non_zeros(&jm[..n * n], n));
    assert_eq!(
        entries(&pattern),
        entries(&Problem::jacobian_pattern(&native).unwrap())
    );
}

#[test]
fn the_1d_brusselator_file_is_the_builtin_problem_interleaved() {
    let n = 6;
    let model = load("brusselator-1d.toml", &[("n", n as i64)]);
    let native = samples::Brusselator1d::new(n);
    let (mi, ni) = (model.info(), native.info());
    assert_eq!(mi.dim(), 2 * n);
    assert_eq!(mi.variables[..4], ["u[1]", "v[1]", "u[2]", "v[2]"]);
    assert_eq!(mi.start, ni.start);
    let p = ni.default_parameters();
    let pm = mi.default_parameters();
    assert_eq!(p, pm);
    let x: Vec<f64> = (0..2 * n).map(|i| 0.7 + 0.1 * i as f64).collect();
    let (fm, jm) = evaluate(&model, &x, &p, 1);
    let (fn_, jn) = evaluate(&native, &x, &p, 1);
    assert_close(&fm, &fn_, 1e-12, "f");
    assert_close(&jm, &jn, 1e-12, "jacobian");
    assert_eq!(
        entries(&Problem::jacobian_pattern(&model).unwrap()),
        entries(&Problem::jacobian_pattern(&native).unwrap())
    );
}

#[test]
fn the_2d_bratu_file_is_the_builtin_problem_transposed() {
    let n = 5;
    let model = load("bratu-2d.toml", &[("n", n as i64)]);
    let native = samples::Bratu2d::new(n);
    assert_eq!(model.info().variables[1], "u[1,2]");
    // The file orders u[i,j] with j fastest, the built-in u_ij at i + n j.
    let native_index = |k: usize| (k / n) + n * (k % n);
    let x: Vec<f64> = (0..n * n).map(|k| 0.1 + 0.03 * k as f64).collect();
    let xn: Vec<f64> = (0..n * n)
        .map(|k| x[(0..n * n).find(|&m| native_index(m) == k).unwrap()])
        .collect();
    let (fm, jm) = evaluate(&model, &x, &[2.5], 0);
    let (fn_, _) = evaluate(&native, &xn, &[2.5], 0);
    let fn_model: Vec<f64> = (0..n * n).map(|k| fn_[native_index(k)]).collect();
    assert_close(&fm, &fn_model, 1e-15, "f");
    let pattern = Problem::jacobian_pattern(&model).unwrap();
    assert_eq!(pattern.nnz(), 5 * n * n - 4 * n);
    assert_eq!(entries(&pattern), non_zeros(&jm[..n * n * n * n], n * n));
}

#[test]
fn a_size_override_must_name_a_size() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/models/bratu-1d.toml");
    let err = ModelProblem::load_sized(&path, &[("m".into(), 3)]).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("no size 'm' to set (its sizes: n)"),
        "{err}"
    );
    let duffing = path.with_file_name("duffing.toml");
    let err = ModelProblem::load_sized(&duffing, &[("n".into(), 3)]).unwrap_err();
    assert!(
        err.to_string()
            .ends_with("no size 'n' to set (the file has no [sizes])"),
        "{err}"
    );
}

/// Compiling 10^5 unknowns is linear in n: measured (and printed) here, asserted loosely
/// (the dev profile; `cargo test --release -p model --test indexed -- --nocapture` prints
/// the release time the README quotes).
#[test]
fn a_hundred_thousand_unknowns_compile_quickly_with_a_tridiagonal_pattern() {
    let n = 100_000;
    let started = Instant::now();
    let model = load("bratu-1d.toml", &[("n", n)]);
    let loaded = started.elapsed();
    let pattern = Problem::jacobian_pattern(&model).unwrap();
    let total = started.elapsed();
    println!(
        "bratu-1d.toml at n = {n}: compiled in {:.1} ms, with its pattern {:.1} ms, {} \
         instructions",
        loaded.as_secs_f64() * 1e3,
        total.as_secs_f64() * 1e3,
        model.rhs_program().ops().len()
    );
    assert_eq!(pattern.nnz(), 3 * n as usize - 2);
    assert!(total.as_secs_f64() < 10.0, "{total:?}");
}

fn parse_err(text: &str) -> ModelError {
    match ModelProblem::parse(text, "m.toml", "m") {
        Ok(_) => panic!("parsed:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts kind, line and column, and that the message contains `part`.
fn check(text: &str, kind: ErrorKind, at: (usize, usize), part: &str) {
    let e = parse_err(text);
    assert_eq!(e.kind, kind, "{e}");
    assert_eq!(e.position, Some(at), "{e}");
    assert!(e.message.contains(part), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("m.toml: line {}, column {}: ", at.0, at.1)),
        "{e}"
    );
}

const BRATU: &str = r#"variables = ["u[1..n]"]
[sizes]
n = 4
[parameters]
lambda = 1.0
[equations]
"u[i]" = "u[i-1] - 2*u[i] + u[i+1] + lambda*exp(u[i])"
"#;

#[test]
fn an_out_of_range_reference_without_a_boundary_value_names_the_index() {
    check(
        BRATU,
        ErrorKind::Syntax,
        (7, 11),
        "u[0] is outside u[1..4] (index 0) and no [boundary] entry gives its value (in the equation of u[1])",
    );
    let one_end = format!("{BRATU}[boundary]\n\"u[0]\" = 0\n");
    check(
        &one_end,
        ErrorKind::Syntax,
        (7, 29),
        "u[5] is outside u[1..4] (index 5)",
    );
}

#[test]
fn boundary_values_may_read_elements_inside_the_range_only() {
    // A reflecting end (u[0] = u[2]) is an element inside; u[-1] is not.
    let reflecting = format!("{BRATU}[boundary]\n\"u[0]\" = \"u[2]\"\n\"u[5]\" = \"u[3]\"\n");
    let model = ModelProblem::parse(&reflecting, "m.toml", "m").unwrap();
    let pattern = Problem::jacobian_pattern(&model).unwrap();
    assert_eq!(pattern.column(1), [0, 1, 2]);
    let nested = format!("{BRATU}[boundary]\n\"u[0]\" = \"u[-1]\"\n\"u[5]\" = 0\n");
    check(
        &nested,
        ErrorKind::Syntax,
        (9, 11),
        "u[-1] is outside u[1..4]: the value of [boundary] \"u[0]\" may use only elements inside",
    );
    let inside = format!("{BRATU}[boundary]\n\"u[2]\" = 0\n");
    check(
        &inside,
        ErrorKind::Invalid,
        (9, 1),
        "u[2] is inside u[1..4]",
    );
    let tie = BRATU.replace("u[1..n]", "u[1..n, 1..n]").replace(
        "\"u[i]\" = \"u[i-1] - 2*u[i] + u[i+1] + lambda*exp(u[i])\"",
        "\"u[i, j]\" = \"u[i-1, j-1]\"",
    ) + "[boundary]\n\"u[0, j]\" = 0\n\"u[i, 0]\" = 1\n";
    check(
        &tie,
        ErrorKind::Syntax,
        (7, 14),
        "u[0,0] matches both [boundary] \"u[0, j]\" and \"u[i, 0]\" (as many fixed indices)",
    );
}

#[test]
fn ranges_must_be_non_empty_integer_and_not_absurdly_large() {
    let with = |decl: &str| BRATU.replace("u[1..n]", decl);
    check(
        &with("u[1..0]"),
        ErrorKind::Invalid,
        (1, 17),
        "the range 1..0 of 'u[1..0]' is empty",
    );
    check(&with("u[5..1]"), ErrorKind::Invalid, (1, 17), "is reversed");
    check(
        &with("u[1..n/3]"),
        ErrorKind::Syntax,
        (1, 20),
        "the upper bound of a range is 1.3333333333333333, which is not an integer",
    );
    check(
        &with("u[1..lambda]"),
        ErrorKind::UnknownName,
        (1, 20),
        "unknown name 'lambda'",
    );
    check(
        &with("u[1..10^8]"),
        ErrorKind::Invalid,
        (1, 14),
        "larger than 10000000 unknowns",
    );
    check(
        &with("u[1..10^7, 1..10^7]"),
        ErrorKind::Invalid,
        (1, 14),
        "larger than 10000000 unknowns",
    );
    check(&with("u[1 n]"), ErrorKind::Syntax, (1, 19), "expected '..'");
    check(
        &with("(u, v)"),
        ErrorKind::Invalid,
        (1, 14),
        "'(u, v)' is not a valid name",
    );
    check(
        &with("(u, v)[1]"),
        ErrorKind::Syntax,
        (1, 23),
        "expected '..'",
    );
    let e = ModelProblem::parse_sized(BRATU, "m.toml", "m", &[("n".into(), 0)]).unwrap_err();
    assert_eq!(e.position, Some((1, 17)), "{e}");
    assert!(
        e.message.contains("the range 1..0 of 'u[1..n]' is empty"),
        "{e}"
    );
}

#[test]
fn indices_must_be_integers_of_sizes_and_indices() {
    let eq = |rhs: &str| {
        BRATU.replace("u[i-1] - 2*u[i] + u[i+1] + lambda*exp(u[i])", rhs)
            + "[boundary]\n\"u[k]\" = 0\n"
    };
    check(
        &eq("u[i/2]"),
        ErrorKind::Syntax,
        (7, 13),
        "an index is 0.5, which is not an integer",
    );
    check(
        &eq("u[lambda]"),
        ErrorKind::Syntax,
        (7, 13),
        "reads a variable or parameter",
    );
    check(
        &eq("u[i, 1]"),
        ErrorKind::Syntax,
        (7, 11),
        "'u' has 1 index (u[1..4]), found 2",
    );
    check(
        &eq("u"),
        ErrorKind::Syntax,
        (7, 11),
        "'u' is an indexed variable (u[1..4]): write one element",
    );
    check(
        &eq("u[j]"),
        ErrorKind::UnknownName,
        (7, 13),
        "unknown name 'j'; known names: lambda, u[...], i, n, pi, e",
    );
}

#[test]
fn equation_keys_cover_every_row_once() {
    // A row of its own overrides the general equation.
    let row = BRATU.replace("\"u[i]\" =", "\"u[1]\" = \"u[1]\"\n\"u[i]\" =")
        + "[boundary]\n\"u[k]\" = 0\n";
    let model = ModelProblem::parse(&row, "m.toml", "m").unwrap();
    assert_eq!(Problem::jacobian_pattern(&model).unwrap().column(1), [1, 2]);
    let only_row = BRATU.replace(
        "\"u[i]\" = \"u[i-1] - 2*u[i] + u[i+1] + lambda*exp(u[i])\"",
        "\"u[1]\" = \"u[1]\"",
    );
    check(
        &only_row,
        ErrorKind::MissingEquation,
        (6, 2),
        "no equation for u[2] in [equations]",
    );
    let outside = BRATU.replace("\"u[i]\"", "\"u[9]\"");
    check(
        &outside,
        ErrorKind::ExtraEquation,
        (7, 1),
        "index 9 is outside 1..4",
    );
    let plain = BRATU.replace("\"u[i]\"", "u");
    check(
        &plain,
        ErrorKind::ExtraEquation,
        (7, 1),
        "'u' is an indexed variable (u[1..4])",
    );
    let clash = BRATU.replace("\"u[i]\"", "\"u[lambda]\"");
    check(
        &clash,
        ErrorKind::DuplicateName,
        (7, 4),
        "index name 'lambda' is a name of the model",
    );
    let not_family = BRATU.replace("\"u[i]\"", "\"w[i]\"");
    check(
        &not_family,
        ErrorKind::ExtraEquation,
        (7, 2),
        "'w' is no indexed variable",
    );
}

#[test]
fn sizes_and_constants_are_checked() {
    check(
        &BRATU.replace("n = 4", "n = 4.5"),
        ErrorKind::Invalid,
        (3, 5),
        "size 'n' must be an integer",
    );
    check(
        &BRATU.replace("n = 4", "n = 4\n[constants]\nh = \"1/m\""),
        ErrorKind::UnknownName,
        (5, 8),
        "unknown name 'm'",
    );
    check(
        &BRATU.replace("n = 4", "n = 4\n[constants]\nh = \"1/(n-4)\""),
        ErrorKind::NonFiniteValue,
        (5, 5),
        "constant 'h' is inf",
    );
    check(
        &BRATU.replace("n = 4", "n = 4\nlambda = 2"),
        ErrorKind::DuplicateName,
        (6, 1),
        "name 'lambda' is used twice",
    );
}

#[test]
fn derived_quantities_name_elements_with_fixed_indices() {
    let text = format!("{BRATU}[boundary]\n\"u[k]\" = 0\n[derived]\nmiddle = \"u[n/2]\"\n");
    let model = ModelProblem::parse(&text, "m.toml", "m").unwrap();
    let mut out = [0.0];
    model
        .derived_program()
        .eval(&[1.0, 2.0, 3.0, 4.0], &[0.5], &mut out);
    assert_eq!(out, [2.0]);
}

#[test]
fn start_values_take_expressions_of_parameters_and_indices() {
    let text = format!(
        "{BRATU}[boundary]\n\"u[k]\" = 0\n[start]\n\"u[i]\" = \"lambda*i\"\n\"u[4]\" = -1\n"
    );
    let model = ModelProblem::parse(&text, "m.toml", "m").unwrap();
    assert_eq!(model.info().start, [1.0, 2.0, 3.0, -1.0]);
}
