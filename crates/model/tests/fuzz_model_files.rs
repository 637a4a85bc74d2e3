//! Fuzz target for the model-file reader, as a property test that runs inside `cargo
//! test`: the shipped model files (`problems/models/*.toml`) mutated byte by byte and line
//! by line either compile or give an error naming the file (never a panic), and a model
//! that compiles evaluates its right-hand side, derived quantities and events without
//! panicking. Random indexed files (families over ranges, element keys, boundary values,
//! sizes set from outside) do the same.
//!
//! By default 20,000 cases (about a second); run longer with, e.g.,
//! `PROPTEST_CASES=200000 cargo test -p model --test fuzz_model_files`.

use std::path::Path;

use continuation::Problem;
use model::ModelProblem;
use proptest::prelude::*;

/// Cases per target: `PROPTEST_CASES`, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The texts of the shipped model files, in name order.
fn shipped() -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../problems/models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

/// One edit of a text.
#[derive(Clone, Debug)]
enum Edit {
    /// Remove the bytes in `[at, at + len)` (positions taken modulo the length).
    Delete { at: usize, len: usize },
    /// Insert a snippet at a position.
    Insert { at: usize, snippet: &'static str },
    /// Swap two lines.
    SwapLines { a: usize, b: usize },
    /// Duplicate a line.
    DuplicateLine { line: usize },
}

/// Snippets that the format gives meaning to, and some it does not.
const SNIPPETS: &[&str] = &[
    "=",
    "[",
    "]",
    "\"",
    "'''",
    "\n",
    "#",
    ",",
    "{",
    "}",
    "x",
    "p",
    "1e999",
    "-",
    "nan",
    "inf",
    "^",
    "(",
    ")",
    "/0",
    "[equations]",
    "[parameters]",
    "[forcing]",
    "period = \"t\"",
    "t",
    "variables = []",
    "é",
    "\\",
    "\0",
    "[i-1]",
    "[i, j]",
    "..",
    "u[0]",
    "(u, v)",
    "[1..n]",
    "[boundary]",
    "[sizes]",
    "[constants]",
    "n",
    "i",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..20).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), proptest::sample::select(SNIPPETS))
            .prop_map(|(at, snippet)| Edit::Insert { at, snippet }),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines { a, b }),
        any::<usize>().prop_map(|line| Edit::DuplicateLine { line }),
    ]
}

/// `text` with `edit` applied; positions fall back to character boundaries.
fn apply(text: &str, edit: &Edit) -> String {
    let boundary = |at: usize| {
        let mut at = at % (text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    match *edit {
        Edit::Delete { at, len } => {
            let start = boundary(at);
            let end = boundary((start + len).min(text.len()));
            format!("{}{}", &text[..start], &text[end.max(start)..])
        }
        Edit::Insert { at, snippet } => {
            let at = boundary(at);
            format!("{}{snippet}{}", &text[..at], &text[at..])
        }
        Edit::SwapLines { a, b } => {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let n = lines.len();
            lines.swap(a % n, b % n);
            lines.join("\n")
        }
        Edit::DuplicateLine { line } => {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let i = line % lines.len();
            lines.insert(i, lines[i]);
            lines.join("\n")
        }
    }
}

/// Compiles `text`; a model that compiles is evaluated (right-hand side, also at a time,
/// derived quantities, events, forcing period) at its start and defaults.
fn exercise(text: &str) -> Result<(), TestCaseError> {
    match ModelProblem::parse(text, "fuzz.toml", "fuzz") {
        Err(e) => prop_assert!(e.to_string().starts_with("fuzz.toml: "), "{e}"),
        Ok(problem) => {
            let info = problem.info();
            let params = info.default_parameters();
            let mut f = vec![0.0; info.variables.len()];
            problem.rhs(&info.start, &params, &mut f);
            problem.rhs_at(&info.start, 0.7, &params, &mut f);
            let _ = problem.forcing_period(&params);
            let mut derived = vec![0.0; info.derived.len()];
            problem.derived(&info.start, &params, &mut derived);
            let mut events = vec![0.0; problem.events().len()];
            problem.event_values(&info.start, &params, &mut events);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(20000)))]

    #[test]
    fn mutated_model_files_compile_or_give_an_error(
        file in any::<prop::sample::Index>(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let texts = shipped();
        let mut text = texts[file.index(texts.len())].clone();
        for e in &edits {
            text = apply(&text, e);
        }
        exercise(&text)?;
    }
}

/// One piece of an indexed file, from lists of valid and invalid forms.
fn pick(options: &'static [&'static str]) -> impl Strategy<Value = &'static str> {
    proptest::sample::select(options)
}

/// A random indexed model file: declarations, equations, boundary and start entries drawn
/// from forms that are valid, out of range, reversed, non-integer, too large or malformed.
fn indexed_file() -> impl Strategy<Value = String> {
    let declaration = pick(&[
        "u[1..n]",
        "u[0..n+1]",
        "(u, v)[1..n]",
        "u[1..n, 1..n]",
        "u[n..1]",
        "u[1..n/2]",
        "u[1..n]\", \"v[1..n]",
        "u[1..10^9]",
        "u[1..x]",
        "u[1..n, 1..10^7+1]",
        "(u)[1..n",
        "u[]",
    ]);
    let key = pick(&[
        "u[i]",
        "u[1]",
        "u[i, j]",
        "v[i]",
        "u[k]",
        "u[n]",
        "u",
        "u[i, 1]",
        "u[lambda]",
    ]);
    let term = pick(&[
        "u[i-1]",
        "u[i+1]",
        "u[i]",
        "v[i]",
        "u[i, j-1]",
        "u[2*i]",
        "u[i/2]",
        "lambda",
        "i*h",
        "exp(u[i])",
        "u[0]",
        "u[-100]",
        "u[n+1, j]",
        "u",
        "u[i",
    ]);
    let boundary_key = pick(&[
        "u[0]", "u[n+1]", "u[k]", "u[0, j]", "u[i, 0]", "v[k]", "u[1]", "x",
    ]);
    let boundary_value = pick(&[
        "0",
        "\"u[1]\"",
        "\"u[-1]\"",
        "\"lambda\"",
        "\"k\"",
        "\"u[k]\"",
        "\"1/0\"",
    ]);
    (
        prop_oneof![0i64..8, Just(-5i64), Just(10_000_001i64)],
        declaration,
        proptest::collection::vec((key, proptest::collection::vec(term, 1..4)), 1..4),
        proptest::collection::vec((boundary_key, boundary_value), 0..4),
        any::<bool>(),
    )
        .prop_map(|(n, declaration, equations, boundary, start)| {
            let mut text = format!(
                "variables = [\"{declaration}\"]\n[sizes]\nn = {n}\n[constants]\nh = \"1/(n+1)\"\n\
                 [parameters]\nlambda = 1.5\n[equations]\n"
            );
            for (key, terms) in equations {
                text.push_str(&format!("\"{key}\" = \"{}\"\n", terms.join(" + ")));
            }
            text.push_str("[boundary]\n");
            for (key, value) in boundary {
                text.push_str(&format!("\"{key}\" = {value}\n"));
            }
            if start {
                text.push_str("[start]\n\"u[i]\" = \"i*lambda\"\n");
            }
            text
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(5000)))]

    #[test]
    fn random_indexed_files_compile_or_give_an_error(
        text in indexed_file(),
        size in prop_oneof![Just(None), (-3i64..30).prop_map(Some)],
    ) {
        exercise(&text)?;
        if let Some(n) = size {
            if let Err(e) = ModelProblem::parse_sized(&text, "fuzz.toml", "fuzz", &[("n".into(), n)]) {
                prop_assert!(e.to_string().starts_with("fuzz.toml: "), "{e}");
            }
        }
    }
}

#[test]
fn the_shipped_files_compile_unmutated_and_edits_change_them() {
    let texts = shipped();
    assert!(texts.len() >= 5, "{} model files", texts.len());
    for text in &texts {
        exercise(text).unwrap();
        assert!(ModelProblem::parse(text, "fuzz.toml", "fuzz").is_ok());
        // Each kind of edit really changes a text (guards the generator).
        assert_ne!(apply(text, &Edit::Delete { at: 3, len: 2 }), *text);
        assert_ne!(
            apply(
                text,
                &Edit::Insert {
                    at: 5,
                    snippet: "="
                }
            ),
            *text
        );
        assert_ne!(apply(text, &Edit::DuplicateLine { line: 0 }), *text);
    }
}
