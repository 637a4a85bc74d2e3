//! End-to-end tests of `bifurcar problems` and `bifurcar continue`: the real binary, its
//! files, its exit codes and its error messages.

mod common;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, SpecialKind};

#[test]
fn problems_lists_every_sample_with_its_parameters() {
    let out = bifurcar(&["problems"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for name in [
        "duffing",
        "cusp",
        "pitchfork",
        "pitchfork-imperfect",
        "transcritical",
        "brusselator",
    ] {
        assert!(text.lines().any(|l| l == name), "{name} missing:\n{text}");
    }
    assert!(text.contains("sigma") && text.contains("alpha"));
}

#[test]
fn continue_writes_a_branch_file_and_summarises_the_folds() {
    let path = temp_path("duffing.json");
    let out = bifurcar(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stderr(&out);
    assert!(
        summary.contains("LP1") && summary.contains("LP2"),
        "{summary}"
    );
    let branch = Branch::read(&path).unwrap();
    assert_eq!(branch.schema, "bifurcar.branch/1");
    assert_eq!(branch.continuation_parameter, "sigma");
    assert_eq!(branch.variables, ["p", "q"]);
    assert_eq!(branch.derived, ["a"]);
    let kinds: Vec<_> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, [SpecialKind::LP, SpecialKind::LP]);
    assert!(branch
        .special_points
        .iter()
        .all(|s| s.normal_form.get("a").is_some()));
    assert!(branch.termination.reason.contains("parameter bound"));
    std::fs::remove_file(path).unwrap();
}

#[test]
fn set_start_direction_and_stdout_output() {
    let out = bifurcar(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--set",
        "A=2",
        "--set",
        "B=3",
        "--start",
        "x=2",
        "--start",
        "y=1.5",
        "--direction",
        "both",
        "--min",
        "2",
        "--max",
        "8",
        "--out",
        "-",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = Branch::from_json(&String::from_utf8(out.stdout).unwrap(), "stdout").unwrap();
    assert_eq!(branch.parameters.get("A"), Some(2.0));
    assert_eq!(branch.points.first().unwrap().parameter, 2.0);
    assert_eq!(branch.points.last().unwrap().parameter, 8.0);
    let h = &branch.special_points[0];
    assert_eq!((h.kind, h.label.as_str()), (SpecialKind::H, "H1"));
    assert!((h.parameter - 5.0).abs() < 1e-9 && (h.frequency.unwrap() - 2.0).abs() < 1e-9);
    assert!(h.normal_form.get("l1").unwrap() < 0.0);
}

#[test]
fn bad_input_gives_a_clear_error_and_a_nonzero_exit() {
    let cases: [(&[&str], &str); 7] = [
        (
            &["continue", "nosuch", "--param", "x"],
            "unknown problem 'nosuch'",
        ),
        (
            &["continue", "duffing", "--param", "omega"],
            "no parameter 'omega'",
        ),
        (
            &["continue", "duffing", "--param", "sigma", "--set", "k=NaN"],
            "not a finite number",
        ),
        (
            &["continue", "duffing", "--param", "sigma", "--set", "zeta=1"],
            "no parameter 'zeta'",
        ),
        (
            &["continue", "duffing", "--param", "sigma", "--start", "r=1"],
            "no state variable 'r'",
        ),
        (
            &[
                "continue",
                "transcritical",
                "--param",
                "mu",
                "--set",
                "mu=0.5",
                "--start",
                "x=1e300",
            ],
            "did not converge",
        ),
        (
            &[
                "continue", "duffing", "--param", "sigma", "--min", "2", "--max", "1",
            ],
            "bounds",
        ),
    ];
    for (args, expected) in cases {
        let out = bifurcar(args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = stderr(&out);
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn an_unwritable_output_names_the_file() {
    let out = bifurcar(&[
        "continue",
        "cusp",
        "--param",
        "mu",
        "--max",
        "0",
        "--out",
        "/proc/no/such/dir/b.json",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("/proc/no/such/dir"),
        "{}",
        stderr(&out)
    );
}
