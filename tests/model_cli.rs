//! End-to-end: `bifurcar continue` on the shipped model files gives the same special points
//! as on their built-in twins, and a broken model file fails with file, line and column.

mod common;

use std::path::Path;

use common::{bin, model, temp_dir};
use continuation::Branch;

fn continue_to(problem: &str, args: &[&str], out: &Path) -> Branch {
    let result = bin()
        .arg("continue")
        .arg(problem)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{problem}: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    Branch::read(out).unwrap()
}

#[test]
fn model_files_give_the_same_special_points_as_their_twins() {
    let d = temp_dir("twins");
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "duffing.toml",
            "duffing",
            &["--param", "sigma", "--min", "-1", "--max", "3"],
        ),
        (
            "cusp.toml",
            "cusp",
            &["--param", "mu", "--min", "-1", "--max", "1"],
        ),
        (
            "pitchfork.toml",
            "pitchfork",
            &["--param", "mu", "--min", "-1", "--max", "1"],
        ),
        (
            "transcritical.toml",
            "transcritical",
            &["--param", "mu", "--min", "-1", "--max", "1"],
        ),
        (
            "brusselator.toml",
            "brusselator",
            &["--param", "B", "--min", "1", "--max", "3"],
        ),
    ];
    let mut found = 0;
    for (file, native, args) in cases {
        let path = model(file);
        let bm = continue_to(
            path.to_str().unwrap(),
            args,
            &d.join(format!("{native}-model.json")),
        );
        let bn = continue_to(native, args, &d.join(format!("{native}.json")));
        let labels = |b: &Branch| -> Vec<String> {
            b.special_points.iter().map(|s| s.label.clone()).collect()
        };
        assert_eq!(labels(&bm), labels(&bn), "{file}");
        for (sm, sn) in bm.special_points.iter().zip(&bn.special_points) {
            assert!(
                (sm.parameter - sn.parameter).abs() <= 1e-7 * (1.0 + sn.parameter.abs()),
                "{file} {}: {} vs {}",
                sn.label,
                sm.parameter,
                sn.parameter
            );
        }
        assert_eq!(bm.variables, bn.variables);
        assert_eq!(bm.derived, bn.derived);
        found += bn.special_points.len();
    }
    assert!(found >= 6, "{found}");
}

#[test]
fn a_broken_model_file_fails_with_its_position() {
    let d = temp_dir("broken");
    let path = d.join("broken.toml");
    std::fs::write(
        &path,
        "variables = [\"x\"]\n[parameters]\nmu = 1.0\n[equations]\nx = \"mu*x - x^^3\"\n",
    )
    .unwrap();
    let result = bin()
        .arg("continue")
        .arg(&path)
        .args(["--param", "mu", "--out"])
        .arg(d.join("b.json"))
        .output()
        .unwrap();
    assert!(!result.status.success());
    let err = String::from_utf8_lossy(&result.stderr);
    let want = format!("{}: line 5, column 15: ", path.display());
    assert!(err.contains(&want), "{err}");
    assert!(err.lines().count() == 1, "one-line cause: {err}");
    assert!(!d.join("b.json").exists());
}
