//! End-to-end tests of `bifurcar plot` and `bifurcar export` on branch files written here.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use continuation::branch::BRANCH_SCHEMA;
use continuation::{Branch, NamedValues, Point, SpecialKind, SpecialPoint, Termination};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bifurcar"))
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bifurcar-plot-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A fold-shaped branch of `x' = mu + x - x^3` written as a branch file: the S curve
/// `mu = x^3 - x` for x from -1.5 to 1.5, unstable between the folds at x = +-1/sqrt 3.
fn s_curve(problem: &str) -> Branch {
    let xf = 1.0 / 3f64.sqrt();
    let points = (0..=60)
        .map(|i| {
            let x = -1.5 + 3.0 * i as f64 / 60.0;
            let stable = x.abs() > xf;
            Point {
                index: i,
                parameter: x * x * x - x,
                x: vec![x],
                derived: NamedValues(vec![("amp".into(), x.abs())]),
                stable,
                unstable: usize::from(!stable),
                eigenvalues: vec![[1.0 - 3.0 * x * x, 0.0]],
                parameters: None,
                period: None,
                multipliers: vec![],
                profile: None,
                trivial_multiplier_error: None,
                multipliers_trusted: None,
            }
        })
        .collect();
    let fold = |label: &str, x: f64, index: usize| SpecialPoint {
        kind: SpecialKind::LP,
        label: label.into(),
        index,
        parameter: x * x * x - x,
        x: vec![x],
        derived: NamedValues(vec![("amp".into(), x.abs())]),
        residual: 1e-13,
        normal_form: NamedValues(vec![("a".into(), -3.0 * x)]),
        frequency: None,
        eigenvalues: vec![[0.0, 0.0]],
        parameters: None,
        period: None,
        multipliers: vec![],
        profile: None,
        trivial_multiplier_error: None,
        multipliers_trusted: None,
    };
    Branch {
        schema: BRANCH_SCHEMA.into(),
        problem: problem.into(),
        variables: vec!["x".into()],
        derived: vec!["amp".into()],
        parameters: NamedValues(vec![("mu".into(), 0.0), ("lambda".into(), 1.0)]),
        continuation_parameter: "mu".into(),
        continuation_parameters: None,
        settings: serde_json::json!({"ds": 0.05}),
        points,
        special_points: vec![fold("LP1", -xf, 12), fold("LP2", xf, 41)],
        termination: Termination {
            reason: "parameter bound reached".into(),
            steps: 60,
            ends: vec![],
        },
    }
}

fn write_branch(d: &Path, file: &str, problem: &str) -> PathBuf {
    let path = d.join(file);
    s_curve(problem).write(&path).unwrap();
    path
}

/// The trimmed contents of every `<text>` element of an SVG document.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let body = &rest[rest.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_owned())
        })
        .collect()
}

#[test]
fn plot_svg_with_two_branches_has_legend_labels_and_title() {
    let d = dir("svg");
    let a = write_branch(&d, "cusp-a.json", "cusp");
    let b = write_branch(&d, "cusp-b.json", "cusp-model");
    let out = d.join("fig.svg");
    let result = run(bin()
        .args(["plot"])
        .arg(&a)
        .arg(&b)
        .args(["--x", "mu", "--y", "x", "--title", "S curve"])
        .arg("--out")
        .arg(&out));
    assert!(result.status.success(), "{}", stderr(&result));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let texts = svg_texts(&svg);
    for label in [
        "S curve",
        "mu",
        "x",
        "LP1",
        "LP2",
        "cusp-a.json",
        "cusp-b.json",
        "stable",
        "unstable",
    ] {
        assert!(
            texts.iter().any(|t| t == label),
            "{label} missing: {texts:?}"
        );
    }
    // Dashed unstable part: many short segments in the unstable colour.
    assert!(svg.matches("<polyline").count() > 40);
}

#[test]
fn plot_png_has_signature_and_size() {
    let d = dir("png");
    let a = write_branch(&d, "cusp.json", "cusp");
    let out = d.join("fig.png");
    let result = run(bin()
        .arg("plot")
        .arg(&a)
        .args(["--x", "mu", "--y", "amp"])
        .arg("--out")
        .arg(&out));
    assert!(result.status.success(), "{}", stderr(&result));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (800, 560));
    assert!(bytes.len() > 10_000);
}

#[test]
fn plot_default_output_is_beside_the_branch() {
    let d = dir("default");
    let a = write_branch(&d, "b.json", "cusp");
    let result = run(bin().arg("plot").arg(&a).args(["--x", "mu", "--y", "x"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let svg = std::fs::read_to_string(d.join("b.svg")).unwrap();
    // The default title is the problem name.
    assert!(svg_texts(&svg).iter().any(|t| t == "cusp"));
}

#[test]
fn plot_errors_exit_non_zero_with_a_cause() {
    let d = dir("errors");
    let a = write_branch(&d, "b.json", "cusp");
    let result = run(bin().arg("plot").arg(&a).args(["--x", "mu", "--y", "nope"]));
    assert!(!result.status.success());
    let err = stderr(&result);
    assert!(
        err.contains("no quantity 'nope'") && err.contains("available: mu, x, amp, lambda"),
        "{err}"
    );

    let result = run(bin()
        .arg("plot")
        .arg(&a)
        .args(["--x", "mu", "--y", "x", "--out"])
        .arg(d.join("f.pdf")));
    assert!(!result.status.success());
    assert!(
        stderr(&result).contains("must end in .svg or .png"),
        "{}",
        stderr(&result)
    );

    let missing = d.join("missing.json");
    let result = run(bin()
        .arg("plot")
        .arg(&missing)
        .args(["--x", "mu", "--y", "x"]));
    assert!(!result.status.success());
    assert!(
        stderr(&result).contains("missing.json"),
        "{}",
        stderr(&result)
    );

    let bad = d.join("bad.json");
    std::fs::write(&bad, "{\"schema\": ").unwrap();
    let result = run(bin().arg("plot").arg(&bad).args(["--x", "mu", "--y", "x"]));
    assert!(!result.status.success());
    assert!(
        stderr(&result).contains("bad.json: line 1"),
        "{}",
        stderr(&result)
    );
}

#[test]
fn export_writes_one_row_per_point_and_a_stability_column() {
    let d = dir("export");
    let a = write_branch(&d, "b.json", "cusp");
    let csv = d.join("b.csv");
    let result = run(bin().arg("export").arg(&a).arg("--csv").arg(&csv));
    assert!(result.status.success(), "{}", stderr(&result));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "mu,x,amp,stable,unstable");
    assert_eq!(lines.len(), 62);
    // Compare with the file as read back (JSON parsing may differ from the written value
    // in the last bit; the CSV must carry what the file says).
    let branch = Branch::read(&a).unwrap();
    for (line, point) in lines[1..].iter().zip(&branch.points) {
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(cols.len(), 5, "{line}");
        assert_eq!(cols[0].parse::<f64>().unwrap(), point.parameter);
        assert_eq!(cols[1].parse::<f64>().unwrap(), point.x[0]);
        assert_eq!(cols[2].parse::<f64>().unwrap(), point.x[0].abs());
        assert_eq!(cols[3], if point.stable { "1" } else { "0" });
        assert_eq!(cols[4].parse::<usize>().unwrap(), point.unstable);
    }
    // To stdout with `-`.
    let result = run(bin().arg("export").arg(&a).args(["--csv", "-"]));
    assert!(result.status.success());
    assert_eq!(String::from_utf8(result.stdout).unwrap(), text);
}

#[test]
fn export_of_a_missing_file_fails() {
    let d = dir("export-missing");
    let result = run(bin()
        .arg("export")
        .arg(d.join("none.json"))
        .arg("--csv")
        .arg(d.join("x.csv")));
    assert!(!result.status.success());
    assert!(stderr(&result).contains("none.json"));
    assert!(!d.join("x.csv").exists());
}
