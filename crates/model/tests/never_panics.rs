//! Property tests: any text either compiles or gives an error (never a panic), and
//! generated valid expressions evaluate to the same value as direct Rust code.

use model::{compile, ModelProblem};
use proptest::prelude::*;

fn inputs() -> Vec<String> {
    vec!["x".into(), "y".into(), "k".into()]
}

/// Characters the language uses, plus some it does not.
fn token_soup() -> impl Strategy<Value = String> {
    proptest::collection::vec(
        prop_oneof![
            Just("x".to_string()),
            Just("y".to_string()),
            Just("sin".to_string()),
            Just("atan2".to_string()),
            Just("pi".to_string()),
            Just("e".to_string()),
            Just("1e".to_string()),
            Just("2.5".to_string()),
            Just(".".to_string()),
            Just("(".to_string()),
            Just(")".to_string()),
            Just(",".to_string()),
            Just("+".to_string()),
            Just("-".to_string()),
            Just("*".to_string()),
            Just("/".to_string()),
            Just("^".to_string()),
            Just(" ".to_string()),
            Just("\n".to_string()),
            Just("é".to_string()),
            Just("#".to_string()),
        ],
        0..40,
    )
    .prop_map(|v| v.concat())
}

#[derive(Clone, Debug)]
enum E {
    Num(f64),
    Var(usize),
    Neg(Box<E>),
    Bin(char, Box<E>, Box<E>),
    PowI(Box<E>, i32),
    F1(&'static str, Box<E>),
    F2(&'static str, Box<E>, Box<E>),
}

impl E {
    fn text(&self) -> String {
        match self {
            E::Num(v) => format!("{v:?}"),
            E::Var(i) => ["x", "y", "k"][*i].to_string(),
            E::Neg(a) => format!("-({})", a.text()),
            E::Bin(op, a, b) => format!("({}) {op} ({})", a.text(), b.text()),
            E::PowI(a, n) => format!("({})^{n}", a.text()),
            E::F1(f, a) => format!("{f}({})", a.text()),
            E::F2(f, a, b) => format!("{f}({}, {})", a.text(), b.text()),
        }
    }

    fn eval(&self, v: &[f64; 3]) -> f64 {
        match self {
            E::Num(c) => *c,
            E::Var(i) => v[*i],
            E::Neg(a) => -a.eval(v),
            E::Bin(op, a, b) => {
                let (a, b) = (a.eval(v), b.eval(v));
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    _ => a / b,
                }
            }
            E::PowI(a, n) => a.eval(v).powi(*n),
            E::F1(f, a) => {
                let a = a.eval(v);
                match *f {
                    "sin" => a.sin(),
                    "cos" => a.cos(),
                    "exp" => a.exp(),
                    "tanh" => a.tanh(),
                    "atan" => a.atan(),
                    "abs" => a.abs(),
                    "sqrt" => a.sqrt(),
                    _ => a.ln(),
                }
            }
            E::F2(f, a, b) => {
                let (a, b) = (a.eval(v), b.eval(v));
                match *f {
                    "atan2" => a.atan2(b),
                    "min" => {
                        if b < a {
                            b
                        } else {
                            a
                        }
                    }
                    _ => {
                        if b > a {
                            b
                        } else {
                            a
                        }
                    }
                }
            }
        }
    }
}

fn expr() -> impl Strategy<Value = E> {
    let leaf = prop_oneof![
        (0.0f64..10.0).prop_map(E::Num),
        (0usize..3).prop_map(E::Var),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| E::Neg(Box::new(a))),
            (
                prop_oneof![Just('+'), Just('-'), Just('*'), Just('/')],
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, a, b)| E::Bin(op, Box::new(a), Box::new(b))),
            (inner.clone(), -3i32..5).prop_map(|(a, n)| E::PowI(Box::new(a), n)),
            (
                prop_oneof![
                    Just("sin"),
                    Just("cos"),
                    Just("exp"),
                    Just("tanh"),
                    Just("atan"),
                    Just("abs"),
                    Just("sqrt"),
                    Just("ln")
                ],
                inner.clone()
            )
                .prop_map(|(f, a)| E::F1(f, Box::new(a))),
            (
                prop_oneof![Just("atan2"), Just("min"), Just("max")],
                inner.clone(),
                inner
            )
                .prop_map(|(f, a, b)| E::F2(f, Box::new(a), Box::new(b))),
        ]
    })
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_text_never_panics(s in any::<String>()) {
        let _ = compile(&[s.as_str()], &inputs());
        let _ = ModelProblem::parse(&s, "fuzz.toml", "fuzz");
    }

    #[test]
    fn token_soup_never_panics(s in token_soup()) {
        if let Ok(p) = compile(&[s.as_str()], &inputs()) {
            let mut out = [0.0];
            p.eval(&[0.5, -0.25, 2.0], &[], &mut out);
        }
        let file = format!("variables = [\"x\"]\n[equations]\nx = '''{s}'''\n");
        if let Err(e) = ModelProblem::parse(&file, "soup.toml", "soup") {
            prop_assert!(e.to_string().starts_with("soup.toml: "));
        }
    }

    #[test]
    fn generated_expressions_match_rust(e in expr(), v in proptest::array::uniform3(-3.0f64..3.0)) {
        let text = e.text();
        let program = compile(&[text.as_str()], &inputs()).map_err(|err| {
            TestCaseError::fail(format!("{text}: {err:?}"))
        })?;
        let mut out = [0.0];
        program.eval(&v, &[], &mut out);
        let want = e.eval(&v);
        prop_assert!(same(out[0], want), "{text} at {v:?}: {} vs {want}", out[0]);
    }
}

#[test]
fn generator_covers_every_variant_in_text() {
    // The generated texts really use the language's syntax (guards the generator itself).
    let e = E::F2(
        "atan2",
        Box::new(E::PowI(Box::new(E::Var(0)), -2)),
        Box::new(E::Neg(Box::new(E::Bin(
            '/',
            Box::new(E::Num(1.5)),
            Box::new(E::Var(2)),
        )))),
    );
    assert_eq!(e.text(), "atan2((x)^-2, -((1.5) / (k)))");
    let p = compile(&[e.text().as_str()], &inputs()).unwrap();
    let mut out = [0.0];
    p.eval(&[2.0, 0.0, 3.0], &[], &mut out);
    assert_eq!(out[0], e.eval(&[2.0, 0.0, 3.0]));
}
