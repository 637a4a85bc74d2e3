//! Snapshot tests (insta) of the CLI's text output: the `problems` listing, the summary
//! `continue` prints, and the CSV of `export`. The snapshots live in `tests/snapshots/`;
//! after an intended change, review and accept them with `cargo insta review` (or run
//! with `INSTA_UPDATE=always` and read the diff).

mod common;

use common::{bifurcar, ok, stdout, temp_dir, write_s_curve};

#[test]
fn problems_listing() {
    let out = bifurcar(&["problems"]);
    assert!(out.status.success());
    insta::assert_snapshot!(stdout(&out));
}

/// The summary with what may change between correct runs filtered out: the output path
/// (a temporary folder) and the location residuals, which must be tiny but whose digits
/// are rounding noise.
fn stable_summary(summary: &str, out: &str) -> String {
    summary
        .replace(out, "[out]")
        .lines()
        .map(|line| match line.find(" (residual ") {
            Some(at) => {
                let value: f64 = line[at + 11..line.len() - 1].parse().unwrap();
                assert!(value < 1e-9, "{line}");
                format!("{} (residual [< 1e-9])", &line[..at])
            }
            None => line.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn continue_summary_of_the_duffing_folds() {
    let dir = temp_dir("summary");
    let out = dir.join("duffing.json");
    let out = out.to_str().unwrap();
    let summary = ok(&[
        "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3", "--out", out,
    ]);
    insta::assert_snapshot!(stable_summary(&summary, out));
}

#[test]
fn continue_summary_of_the_brusselator_hopf_point() {
    let dir = temp_dir("summary-hopf");
    let out = dir.join("brusselator.json");
    let out = out.to_str().unwrap();
    let summary = ok(&[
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
        out,
    ]);
    insta::assert_snapshot!(stable_summary(&summary, out));
}

#[test]
fn csv_export_of_a_hand_made_branch() {
    let dir = temp_dir("csv");
    let branch = write_s_curve(&dir, "b.json", "cusp");
    let out = bifurcar(&["export", branch.to_str().unwrap(), "--csv", "-"]);
    assert!(out.status.success());
    insta::assert_snapshot!(stdout(&out));
}
