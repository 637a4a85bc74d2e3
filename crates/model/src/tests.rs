//! Parser and evaluator unit tests.

use num_dual::{Dual64, HyperDual64};

use crate::{compile, Op};

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// Value of `src` over inputs named x, y, z with the given values.
fn eval(src: &str, vals: [f64; 3]) -> f64 {
    let program = compile(&[src], &names(&["x", "y", "z"])).unwrap_or_else(|e| panic!("{e:?}"));
    let mut out = [0.0];
    program.eval(&vals, &[], &mut out);
    out[0]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn precedence_and_associativity() {
    let v = [2.0, 3.0, 5.0];
    assert_eq!(eval("x + y * z", v), 17.0);
    assert_eq!(eval("(x + y) * z", v), 25.0);
    assert_eq!(eval("x - y - z", v), -6.0);
    assert_eq!(eval("z / x / y", v), 5.0 / 6.0);
    assert_eq!(eval("z / x * y", v), 7.5);
    assert_eq!(eval("x ^ y ^ 2", v), 512.0);
    assert_eq!(eval("-x ^ 2", v), -4.0);
    assert_eq!(eval("(-x) ^ 2", v), 4.0);
    assert_eq!(eval("x ^ -1", v), 0.5);
    assert_eq!(eval("--x", v), 2.0);
    assert_eq!(eval("+x - -y", v), 5.0);
    assert_eq!(eval("2 * -x", v), -4.0);
    assert_eq!(eval("x*y^2/z", v), 2.0 * 9.0 / 5.0);
    assert_eq!(eval("1e-3 + .5 + 2. + 1.5E+1", v), 17.501);
    assert_eq!(eval("  x\n +\ty  ", v), 5.0);
}

#[test]
fn functions_and_constants() {
    let v: [f64; 3] = [0.3, -0.7, 2.0];
    let (x, y, z) = (v[0], v[1], v[2]);
    let cases: [(&str, f64); 20] = [
        ("sin(x)", x.sin()),
        ("cos(x)", x.cos()),
        ("tan(x)", x.tan()),
        ("exp(y)", y.exp()),
        ("ln(z)", z.ln()),
        ("log(z)", z.ln()),
        ("sqrt(z)", z.sqrt()),
        ("abs(y)", 0.7),
        ("sinh(y)", y.sinh()),
        ("cosh(y)", y.cosh()),
        ("tanh(y)", y.tanh()),
        ("atan(y)", y.atan()),
        ("atan2(y, x)", y.atan2(x)),
        ("pow(z, x)", z.powf(x)),
        ("z ^ x", z.powf(x)),
        ("z ^ 0.5", z.sqrt()),
        ("min(x, y)", y),
        ("max(x, y)", x),
        ("pi", std::f64::consts::PI),
        ("e ^ x", x.exp()),
    ];
    for (src, want) in cases {
        assert!(
            close(eval(src, v), want),
            "{src}: {} vs {want}",
            eval(src, v)
        );
    }
    assert_eq!(eval("y ^ 3", v), y * y * y);
    assert_eq!(eval("pow(y, 2)", v), y * y);
}

#[test]
fn constants_fold_and_common_subexpressions_are_shared() {
    let p = compile(&["2 * 3 + sin(0)"], &[]).unwrap();
    assert!(p.ops().is_empty(), "{:?}", p.ops());
    assert_eq!(p.constants(), &[6.0]);
    let p = compile(
        &["(x*x + y) * y", "sin(x*x + y) - (x*x + y)"],
        &names(&["x", "y"]),
    )
    .unwrap();
    // x*x, +y, *y, sin, -  : the shared sum is computed once.
    assert_eq!(p.ops().len(), 5, "{:?}", p.ops());
    assert_eq!(
        p.ops().iter().filter(|o| matches!(o, Op::Mul(..))).count(),
        2
    );
    // Unused expressions are dropped; integer powers become PowI.
    let p = compile(&["x^2"], &names(&["x", "unused"])).unwrap();
    assert_eq!(p.ops(), &[Op::PowI(0, 2)]);
}

#[test]
fn derivatives_are_exact() {
    let program = compile(
        &[
            "x^2*y + sin(x) + exp(y)/x",
            "abs(x - y) + max(x, y) + min(x, 1)",
        ],
        &names(&["x", "y"]),
    )
    .unwrap();
    let (x, y) = (0.4, 1.3);
    let mut out = [Dual64::from(0.0); 2];
    program.eval(&[Dual64::new(x, 1.0), Dual64::new(y, 0.0)], &[], &mut out);
    let d0 = 2.0 * x * y + x.cos() - y.exp() / (x * x);
    assert!(close(out[0].eps, d0), "{} vs {d0}", out[0].eps);
    // d/dx |x - y| = -1 (x < y), max picks y (0), min picks x (1).
    assert_eq!(out[1].eps, 0.0);
    // Second derivative d2/dx2 of x^2 y + sin x + exp(y)/x.
    let mut out = [HyperDual64::from(0.0); 2];
    let xs = HyperDual64::new(x, 1.0, 1.0, 0.0);
    program.eval(&[xs, HyperDual64::from(y)], &[], &mut out);
    let d2 = 2.0 * y - x.sin() + 2.0 * y.exp() / (x * x * x);
    assert!(close(out[0].eps1eps2, d2), "{} vs {d2}", out[0].eps1eps2);
    // x^2 at x = 0 has derivative 0 and second derivative 2 (no NaN from powf).
    let sq = compile(&["x^2"], &names(&["x"])).unwrap();
    let mut out = [HyperDual64::from(0.0)];
    sq.eval(&[HyperDual64::new(0.0, 1.0, 1.0, 0.0)], &[], &mut out);
    assert_eq!((out[0].re, out[0].eps1, out[0].eps1eps2), (0.0, 0.0, 2.0));
}

#[test]
fn abs_min_max_take_the_branch_at_the_point() {
    let program = compile(&["abs(x)", "min(x, y)", "max(x, y)"], &names(&["x", "y"])).unwrap();
    let mut out = [Dual64::from(0.0); 3];
    // At x = 0: abs' = +1; on the tie x = y, min and max take the first argument (x).
    program.eval(
        &[Dual64::new(0.0, 1.0), Dual64::new(0.0, 0.0)],
        &[],
        &mut out,
    );
    assert_eq!([out[0].eps, out[1].eps, out[2].eps], [1.0, 1.0, 1.0]);
    program.eval(
        &[Dual64::new(-1.0, 1.0), Dual64::new(2.0, 0.0)],
        &[],
        &mut out,
    );
    assert_eq!([out[0].eps, out[1].eps, out[2].eps], [-1.0, 1.0, 0.0]);
}

#[test]
fn large_programs_use_the_reusable_buffer() {
    // More than 256 registers.
    let src: Vec<String> = (0..300).map(|i| format!("sin(x + {i})")).collect();
    let sum = src.join(" + ");
    let program = compile(&[sum.as_str()], &names(&["x"])).unwrap();
    assert!(program.registers() > 256);
    let want: f64 = (0..300).map(|i| (0.5 + i as f64).sin()).sum();
    for _ in 0..3 {
        let mut out = [0.0];
        program.eval(&[0.5], &[], &mut out);
        assert!(close(out[0], want));
        let mut out = [Dual64::from(0.0)];
        program.eval(&[Dual64::new(0.5, 1.0)], &[], &mut out);
        let d: f64 = (0..300).map(|i| (0.5 + i as f64).cos()).sum();
        assert!(close(out[0].eps, d));
    }
}

#[test]
fn syntax_errors_point_at_the_token() {
    let inputs = names(&["x", "y"]);
    let cases: [(&str, usize, &str); 16] = [
        ("", 0, "expected a number"),
        ("x +", 3, "expected a number"),
        ("x + * y", 4, "expected a number"),
        ("(x + y", 6, "expected ')'"),
        ("x + y)", 5, "unmatched ')'"),
        ("2x", 1, "expected an operator"),
        ("x y", 2, "expected an operator"),
        ("sin x", 0, "is a function"),
        ("sin(x, y)", 0, "takes 1 argument"),
        ("atan2(x)", 0, "takes 2 arguments"),
        ("max()", 0, "takes 2 arguments"),
        ("x(2)", 0, "is not a function"),
        ("foo(x)", 0, "is not a function"),
        ("x $ y", 2, "unexpected character"),
        ("sin(x,", 6, "expected a number"),
        ("1e+ 2", 0, "malformed number"),
    ];
    for (src, offset, text) in cases {
        let (_, err) = compile(&[src], &inputs).unwrap_err();
        assert_eq!(err.offset, offset, "{src}: {err:?}");
        assert!(err.message.contains(text), "{src}: {}", err.message);
        assert!(!err.unknown_name, "{src}");
    }
    let (i, err) = compile(&["x", "x + zz"], &inputs).unwrap_err();
    assert_eq!((i, err.offset), (1, 4));
    assert!(err.unknown_name);
    assert!(
        err.message.contains("'zz'") && err.message.contains("x, y"),
        "{}",
        err.message
    );
}

#[test]
fn nesting_is_bounded() {
    let deep = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
    let (_, err) = compile(&[deep.as_str()], &names(&["x"])).unwrap_err();
    assert!(err.message.contains("nested"), "{}", err.message);
    let minus = format!("{}x", "-".repeat(100_000));
    assert!(compile(&[minus.as_str()], &names(&["x"])).is_err());
    // Long flat sums are fine (no recursion per term).
    let long = vec!["x"; 100_000].join("+");
    let p = compile(&[long.as_str()], &names(&["x"])).unwrap();
    let mut out = [0.0];
    p.eval(&[1.0], &[], &mut out);
    assert_eq!(out[0], 100_000.0);
}

#[test]
fn duffing_program_is_small() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../problems/models/duffing.toml"
    ))
    .unwrap();
    let m = crate::ModelProblem::parse(&text, "duffing.toml", "duffing").unwrap();
    let p = m.rhs_program();
    // 6 inputs, the constants 3, 8, 2, and the shared detuning computed once.
    assert_eq!(p.constants(), &[3.0, 8.0, 2.0]);
    assert_eq!(p.registers(), 6 + 3 + p.ops().len());
    assert!(p.ops().len() <= 16, "{:?}", p.ops());
}

#[test]
fn events_compile_evaluate_and_report_errors_with_their_position() {
    use continuation::Problem;
    let text = "variables = [\"x\", \"y\"]\n[parameters]\nc = 2.0\n[equations]\nx = \"y\"\n\
                y = \"-x\"\n[events]\nhigh = \"x - c\"\nquadrant = \"x*y\"\n";
    let m = crate::ModelProblem::parse(text, "events.toml", "events").unwrap();
    assert_eq!(m.events(), ["high".to_string(), "quadrant".to_string()]);
    let mut out = [0.0; 2];
    m.event_values(&[3.0, -0.5], &[2.0], &mut out);
    assert_eq!(out, [1.0, -1.5]);
    // A model without events has none.
    let plain = crate::ModelProblem::parse(
        "variables = [\"x\"]\n[equations]\nx = \"-x\"\n",
        "plain.toml",
        "plain",
    )
    .unwrap();
    assert!(plain.events().is_empty());
    let bad = text.replace("x*y", "x*z");
    let err = crate::ModelProblem::parse(&bad, "events.toml", "events")
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("events.toml: line 9, column"), "{err}");
    assert!(err.contains("'z'"), "{err}");
}

#[test]
fn dependencies_follow_every_instruction_and_ignore_constants() {
    // Inputs x, y, z, then the parameter p (index 3).
    let inputs = names(&["x", "y", "z", "p"]);
    let program = compile(
        &["2 * x + sin(z) ^ 2", "p * y", "3 + 4", "atan2(y, x) - x"],
        &inputs,
    )
    .unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(
        program.dependencies(),
        [vec![0, 2], vec![1, 3], vec![], vec![0, 1]]
    );
}

#[test]
fn a_model_declares_the_pattern_its_equations_read() {
    use continuation::Problem;
    let text = r#"
variables = ["a", "b", "c"]
[parameters]
k = 1.0
[equations]
a = "-a + k*b"
b = "k"
c = "sin(c) * a"
"#;
    let model = crate::ModelProblem::parse(text, "chain.toml", "chain").unwrap();
    let pattern = model.jacobian_pattern().unwrap();
    assert_eq!(pattern.dim(), 3);
    // Column by column: a is read by equations a and c, b by a, c by c.
    assert_eq!(pattern.column(0), [0, 2]);
    assert_eq!(pattern.column(1), [0]);
    assert_eq!(pattern.column(2), [2]);
}
