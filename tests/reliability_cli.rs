//! End to end: the CLI defects of issue 16 beyond the output (4, 8, 10, 11, 12 and the
//! cosmetic ones), each refused with a clear error that names the problem.

mod common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::{bifurcar, ok, s_curve, stderr, temp_dir};

/// Runs `bifurcar ARGS`, asserts that it failed without a panic, and returns its stderr.
fn fails(args: &[&str]) -> String {
    let out = bifurcar(args);
    let err = stderr(&out);
    assert!(!out.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// The Brusselator's equilibria in B at A = 1 (Hopf point H1 at B = 2, omega = 1).
fn brusselator(dir: &Path) -> PathBuf {
    let path = dir.join("brusselator.json");
    ok(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--set",
        "A=1",
        "--set",
        "B=1",
        "--start",
        "x=1",
        "--start",
        "y=1",
        "--max",
        "3",
        "--out",
        path.to_str().unwrap(),
    ]);
    path
}

/// Rewrites the first special point of the branch file at `from` with `edit` into `to`.
fn edited(from: &Path, to: &Path, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(from).unwrap()).unwrap();
    edit(&mut json["special_points"][0]);
    std::fs::write(to, serde_json::to_string(&json).unwrap()).unwrap();
    to.to_str().unwrap().to_owned()
}

#[test]
fn an_edited_special_point_is_refused_with_its_label_and_residual() {
    let dir = temp_dir("from");
    let source = brusselator(&dir);
    let cycles = |file: &str| {
        vec![
            "continue".to_owned(),
            file.to_owned(),
            "--from".into(),
            "H1".into(),
            "--cycles".into(),
            "--param".into(),
            "B".into(),
            "--max".into(),
            "2.2".into(),
            "--out".into(),
            dir.join("cycles.json").to_str().unwrap().to_owned(),
        ]
    };
    let args = cycles(source.to_str().unwrap());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&args);

    let moved_x = edited(&source, &dir.join("x.json"), |h1| h1["x"][0] = 1e6.into());
    let args = cycles(&moved_x);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let err = fails(&args);
    assert!(
        err.contains("H1 is not an equilibrium") && err.contains("|f(x, p)| = "),
        "{err}"
    );

    let moved_b = edited(&source, &dir.join("b.json"), |h1| {
        h1["parameter"] = 2.5.into()
    });
    let args = cycles(&moved_b);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let err = fails(&args);
    assert!(err.contains("H1 is not an equilibrium"), "{err}");
}

#[test]
fn a_fold_relabelled_as_hopf_point_is_refused_for_its_real_eigenvalues() {
    let dir = temp_dir("relabel");
    let source = dir.join("duffing.json");
    ok(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--out",
        source.to_str().unwrap(),
    ]);
    let fake = edited(&source, &dir.join("fake.json"), |lp| {
        lp["kind"] = "H".into();
        lp["label"] = "H1".into();
        lp["frequency"] = 1.0.into();
    });
    let err = fails(&[
        "continue", &fake, "--from", "H1", "--param", "sigma", "--param2", "k",
    ]);
    assert!(err.contains("H1 is not a Hopf point"), "{err}");
}

#[test]
fn an_inconsistent_branch_file_is_refused_with_file_point_and_field() {
    let dir = temp_dir("consistency");
    /// A file name, how its branch is spoiled, and the error expected.
    type Case = (&'static str, fn(&mut continuation::Branch), &'static str);
    let cases: [Case; 3] = [
        (
            "x.json",
            |b| b.points[5].x.push(0.5),
            "x.json: point 5: x: 2 values, but the branch has 1 variables (x)",
        ),
        (
            "derived.json",
            |b| b.points[7].derived.0.push(("energy".into(), 1.0)),
            "derived.json: point 7: derived: 'energy' is not a derived quantity",
        ),
        (
            "index.json",
            |b| b.special_points[1].index = 999,
            "index.json: special point LP2: index: 999 is not a point of the branch",
        ),
    ];
    for (file, spoil, message) in cases {
        let mut branch = s_curve("cusp");
        spoil(&mut branch);
        let path = dir.join(file);
        branch.write(&path).unwrap();
        let path = path.to_str().unwrap();
        let csv = dir.join("out.csv");
        let err = fails(&["export", path, "--csv", csv.to_str().unwrap()]);
        assert!(err.contains(message), "{err}");
        assert!(!csv.exists());
        let err = fails(&["plot", path, "--x", "mu", "--y", "x"]);
        assert!(err.contains(message), "{err}");
        let err = fails(&["continue", path, "--from", "LP1", "--param", "mu"]);
        assert!(err.contains(message), "{err}");
    }
}

#[test]
fn a_negative_step_is_read_as_a_number_and_refused() {
    for ds in [&["--ds", "-0.01"][..], &["--ds=-0.01"]] {
        let mut args = vec!["continue", "duffing", "--param", "sigma", "--max", "3"];
        args.extend_from_slice(ds);
        let err = fails(&args);
        assert!(
            err.contains("--ds -0.01 must be a positive number") && err.contains("--direction"),
            "{err}"
        );
    }
    let err = fails(&[
        "explore", "duffing", "--param", "sigma", "--min", "-1", "--max", "3", "--ds-max", "-0.5",
    ]);
    assert!(
        err.contains("--ds-max -0.5 must be a positive number"),
        "{err}"
    );
    // A negative number after a space is a value for any numeric option.
    let out = bifurcar(&[
        "random-road-mc",
        "quarter",
        "--current",
        "1",
        "--speed",
        "20",
        "--paths",
        "2",
        "--dt",
        "-1",
    ]);
    assert!(
        !stderr(&out).contains("unexpected argument"),
        "{}",
        stderr(&out)
    );
}

/// Runs `bifurcar ARGS`, which must fail within a few seconds; returns its stderr.
fn fails_fast(args: &[&str]) -> String {
    let started = Instant::now();
    let err = fails(args);
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "{args:?} took {:?}",
        started.elapsed()
    );
    err
}

#[test]
fn unbounded_work_is_refused_with_the_option_and_its_cap() {
    let err = fails_fast(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--family",
        "k=0:1:100000000",
    ]);
    assert!(
        err.contains("k=0:1:100000000") && err.contains("cap of 1000 family members"),
        "{err}"
    );
    let err = fails_fast(&[
        "explore",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--samples",
        "100000000",
    ]);
    assert!(
        err.contains("--samples 100000000 x --guesses 40") && err.contains("cap of 1000000"),
        "{err}"
    );
    let err = fails_fast(&[
        "random-road-mc",
        "quarter",
        "--current",
        "1",
        "--speed",
        "20",
        "--paths",
        "1000000",
    ]);
    assert!(
        err.contains("--paths 1000000") && err.contains("cap of 1e10"),
        "{err}"
    );
    let err = fails_fast(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--max-steps",
        "10000000",
    ]);
    assert!(
        err.contains("--max-steps 10000000 is above the cap of 1000000"),
        "{err}"
    );
}

#[test]
fn a_model_file_above_the_size_limit_is_refused_fast() {
    let dir = temp_dir("model-size");
    let zero = dir.join("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let err = fails_fast(&["continue", zero.to_str().unwrap(), "--param", "mu"]);
    assert!(err.contains("zero.toml") && err.contains("1 MiB"), "{err}");
    let big = dir.join("big.toml");
    std::fs::write(&big, "#".repeat((1 << 20) + 1)).unwrap();
    let err = fails_fast(&["continue", big.to_str().unwrap(), "--param", "mu"]);
    assert!(err.contains("big.toml") && err.contains("limit"), "{err}");
}

#[test]
fn a_branch_file_that_never_ends_is_refused_fast() {
    // Found by the campaign's rerun: `continue /dev/zero --from H1` read forever.
    for args in [
        &["continue", "/dev/zero", "--from", "H1", "--param", "mu"][..],
        &["export", "/dev/zero", "--csv", "-"][..],
        &["plot", "/dev/zero", "--x", "mu", "--y", "x"][..],
    ] {
        let err = fails_fast(args);
        assert!(
            err.contains("/dev/zero") && err.contains("not a regular file"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn messages_name_the_cause_once_and_in_words() {
    let dir = temp_dir("messages");
    let missing = dir.join("missing.json");
    let err = fails(&[
        "export",
        missing.to_str().unwrap(),
        "--csv",
        dir.join("x.csv").to_str().unwrap(),
    ]);
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");
    let err = fails(&["plot", missing.to_str().unwrap(), "--x", "mu", "--y", "x"]);
    assert_eq!(err.matches("No such file or directory").count(), 1, "{err}");

    let err = fails(&["continue", "duffing", "--from", "LP1", "--param", "sigma"]);
    assert!(
        err.contains("needs a branch file") && !err.contains("No such file"),
        "{err}"
    );

    let err = fails(&[
        "explore",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--threads",
        "0",
    ]);
    assert!(
        err.contains("--threads must be at least 1") && !err.contains("Some("),
        "{err}"
    );

    let err = fails(&[
        "explore",
        "duffing",
        "--param",
        "sigma",
        "--min",
        "-1",
        "--max",
        "3",
        "--scale=-1e300",
    ]);
    assert!(
        err.contains("--scale -1e300 must be a positive number"),
        "{err}"
    );
    assert!(err.len() < 200, "{err}");
}
