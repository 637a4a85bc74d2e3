//! Control of a run from the command line: Newton tolerances as options, branch files that
//! carry their model file, and Ctrl-C that ends a long run with what it computed.

mod common;

use std::process::Stdio;
use std::time::Duration;

use common::{bifurcar, bin, ok, read_branch, read_json, stderr, temp_dir};
use sha2::{Digest, Sha256};

#[test]
fn newton_tolerances_reach_the_settings_and_bad_ones_are_refused() {
    let dir = temp_dir("tolerances");
    let out = dir.join("duffing.json");
    ok(&[
        "continue",
        "duffing",
        "--param",
        "sigma",
        "--max",
        "3",
        "--tolerance",
        "1e-6",
        "--residual-tolerance",
        "1e-5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let settings = &read_json(&out)["settings"];
    assert_eq!(settings["tolerance"], 1e-6);
    assert_eq!(settings["residual_tolerance"], 1e-5);
    for (flag, value) in [
        ("--tolerance", "0"),
        ("--tolerance", "-0.5"),
        ("--residual-tolerance", "inf"),
        ("--residual-tolerance", "NaN"),
    ] {
        for command in ["continue", "explore"] {
            let out = bifurcar(&[
                command, "duffing", "--param", "sigma", "--min", "0", "--max", "3", flag, value,
            ]);
            let err = stderr(&out);
            assert!(
                !out.status.success()
                    && err.contains(&format!("{flag} {value} must be a positive number")),
                "{command} {flag} {value}: {err}"
            );
        }
    }
}

/// Computes the Brusselator's branch from a copy of its model file in `dir` and returns
/// the branch file and the model file's text.
fn brusselator_branch(dir: &std::path::Path) -> (std::path::PathBuf, String) {
    let model = dir.join("brusselator.toml");
    let text = std::fs::read_to_string(common::model("brusselator.toml")).unwrap();
    std::fs::write(&model, &text).unwrap();
    let branch = dir.join("b.json");
    ok(&[
        "continue",
        model.to_str().unwrap(),
        "--param",
        "B",
        "--max",
        "3",
        "--out",
        branch.to_str().unwrap(),
    ]);
    (branch, text)
}

#[test]
fn a_branch_file_carries_its_model_and_runs_from_it_without_the_file() {
    let dir = temp_dir("self-contained");
    let (branch, text) = brusselator_branch(&dir);
    let written = read_branch(&branch);
    let model = written.model.as_ref().expect("the branch embeds its model");
    assert_eq!(model.text, text);
    let sha: String = Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(model.sha256, sha);
    std::fs::remove_file(dir.join("brusselator.toml")).unwrap();

    // The Hopf curve from H1 without --model, and its branch carries the model on.
    let curve = dir.join("h.json");
    let summary = ok(&[
        "continue",
        branch.to_str().unwrap(),
        "--from",
        "H1",
        "--param",
        "B",
        "--param2",
        "A",
        "--max",
        "3",
        "--max2",
        "2",
        "--out",
        curve.to_str().unwrap(),
    ]);
    assert!(summary.contains("stopped:"), "{summary}");
    let curve = read_branch(&curve);
    assert_eq!(curve.model.as_ref(), Some(model));
    // On the Brusselator's Hopf curve B = 1 + A^2.
    for p in &curve.points {
        let (a, b) = (
            curve.quantity(p, "A").unwrap(),
            curve.quantity(p, "B").unwrap(),
        );
        assert!((b - 1.0 - a * a).abs() < 1e-8, "A = {a}, B = {b}");
    }

    // The same text given as --model is accepted; another text is refused at its line.
    let same = dir.join("same.toml");
    std::fs::write(&same, &text).unwrap();
    let from = |model: &std::path::Path| {
        bifurcar(&[
            "continue",
            branch.to_str().unwrap(),
            "--from",
            "H1",
            "--param",
            "B",
            "--param2",
            "A",
            "--max",
            "3",
            "--max2",
            "2",
            "--model",
            model.to_str().unwrap(),
            "--out",
            dir.join("h2.json").to_str().unwrap(),
        ])
    };
    assert!(from(&same).status.success());
    let (line, old) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.starts_with("A ="))
        .expect("the model sets A");
    let edited = dir.join("edited.toml");
    std::fs::write(&edited, text.replacen(old, "A = 1.5", 1)).unwrap();
    let err = stderr(&from(&edited));
    assert!(
        err.contains(&format!(
            "is not the model the branch was computed from: line {}: the embedded model has `{old}`, the file has `A = 1.5`",
            line + 1
        )),
        "{err}"
    );
}

#[test]
fn an_edited_embedded_model_is_caught_by_its_hash() {
    let dir = temp_dir("edited-embedded");
    let (branch, _) = brusselator_branch(&dir);
    let mut json = read_json(&branch);
    let text = json["model"]["text"]
        .as_str()
        .unwrap()
        .replacen("A", "A ", 1);
    json["model"]["text"] = text.into();
    std::fs::write(&branch, serde_json::to_string(&json).unwrap()).unwrap();
    let out = bifurcar(&[
        "continue",
        branch.to_str().unwrap(),
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
    ]);
    let err = stderr(&out);
    assert!(
        !out.status.success() && err.contains("the embedded model text does not match its sha256"),
        "{err}"
    );
    // export and plot read the file as before.
    let csv = dir.join("b.csv");
    ok(&[
        "export",
        branch.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("B,x,y,"));
}

#[test]
fn ctrl_c_ends_a_long_cycle_run_and_writes_what_it_computed() {
    let dir = temp_dir("ctrl-c");
    let (branch, _) = brusselator_branch(&dir);
    let out = dir.join("cycles.json");
    // About 10^6 steps of at most 1e-4: minutes of work, cut short after a second.
    let child = bin()
        .args([
            "continue",
            branch.to_str().unwrap(),
            "--from",
            "H1",
            "--cycles",
            "--param",
            "B",
            "--ds-max",
            "1e-4",
            "--max-steps",
            "1000000",
            "--out",
            out.to_str().unwrap(),
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    let signal = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(signal.success());
    let output = child.wait_with_output().unwrap();
    let err = common::text(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(err.contains("stopped: interrupted"), "{err}");
    assert!(
        err.contains("interrupted: what was computed is written"),
        "{err}"
    );
    let cycles = read_branch(&out);
    assert!(
        cycles.termination.is_interrupted(),
        "{:?}",
        cycles.termination
    );
    assert!(cycles.points.len() > 1 && cycles.points.len() < 1_000_000);
    cycles.check_consistency().unwrap();
    assert!(cycles.model.is_some());
}
