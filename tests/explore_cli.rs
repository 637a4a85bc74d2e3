//! End-to-end tests of `bifurcar explore`: the real binary on a model file with an isola
//! known in closed form (problems/models/isola.toml) and on the built-in duffing and
//! pitchfork samples, checking the number of curves, their kinds and their points
//! against closed-form equilibrium sets.

mod common;

use std::path::Path;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, SpecialKind};

/// Runs `explore` into `dir` and returns the index and the curves it lists.
fn explore(dir: &Path, args: &[&str]) -> (serde_json::Value, Vec<(String, Branch)>) {
    let mut all = vec!["explore"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out-dir", dir.to_str().unwrap()]);
    let out = bifurcar(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    let index_path = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("-index.json"))
        .expect("an index file");
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&index_path).unwrap()).unwrap();
    assert_eq!(index["schema"], "bifurcar.explore/1");
    let curves = index["curves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let kind = c["kind"].as_str().unwrap().to_owned();
            let branch = Branch::read(&dir.join(c["file"].as_str().unwrap())).unwrap();
            assert_eq!(c["points"], branch.points.len());
            (kind, branch)
        })
        .collect();
    (index, curves)
}

const ISOLA_ARGS: [&str; 13] = [
    "problems/models/isola.toml",
    "--param",
    "mu",
    "--min",
    "-1",
    "--max",
    "1",
    "--samples",
    "8",
    "--box",
    "x=-1:4",
    "--box",
    "y=-1:10",
];

#[test]
fn the_isola_and_the_open_branch_are_found_once_each() {
    // isola.toml: x' = ((x - 2)^2 + 4 mu^2 - 1)(x + mu), y' = r (x^2 - y). Equilibria:
    // y = x^2 and either the ellipse (x - 2)^2 + 4 mu^2 = 1 (semi-axes 1 in x, 1/2 in mu,
    // folds at mu = +-1/2, x = 2) or the line x = -mu; the first factor is
    // 5 mu^2 + 4 mu + 3 > 0 on the line, so they are disjoint.
    let dir = temp_path("isola");
    let (index, curves) = explore(&dir, &ISOLA_ARGS);
    assert_eq!(curves.len(), 2, "{index:#}");
    let closed: Vec<&Branch> = curves
        .iter()
        .filter(|(k, _)| k == "closed")
        .map(|c| &c.1)
        .collect();
    let open: Vec<&Branch> = curves
        .iter()
        .filter(|(k, _)| k == "open")
        .map(|c| &c.1)
        .collect();
    assert_eq!((closed.len(), open.len()), (1, 1), "{index:#}");

    let ellipse = closed[0];
    for p in &ellipse.points {
        let (x, y, mu) = (p.x[0], p.x[1], p.parameter);
        assert!(
            ((x - 2.0).powi(2) + 4.0 * mu * mu - 1.0).abs() < 1e-9,
            "{x} {mu}"
        );
        assert!((y - x * x).abs() < 1e-9);
    }
    // Once around: the (x, mu) polyline is as long as the ellipse, whose perimeter for
    // semi-axes 1 and 1/2 is pi (3 (a + b) - sqrt((3a + b)(a + 3b))) = 4.84422 by
    // Ramanujan's formula (relative error below 1e-5 at this eccentricity). The driver
    // stops on the step that passes the start, so the last segment may overlap the first:
    // the length is at most one perimeter plus that segment (not two perimeters).
    let seg =
        |w: &[continuation::Point]| (w[1].x[0] - w[0].x[0]).hypot(w[1].parameter - w[0].parameter);
    let length: f64 = ellipse.points.windows(2).map(seg).sum();
    let last = seg(&ellipse.points[ellipse.points.len() - 2..]);
    let perimeter = std::f64::consts::PI * (4.5 - (3.5f64 * 2.5).sqrt());
    assert!(
        length > 0.99 * perimeter && length < 1.01 * perimeter + last,
        "{length} vs {perimeter} (last segment {last})"
    );
    let mut folds: Vec<f64> = ellipse
        .special_points
        .iter()
        .map(|s| {
            assert_eq!(s.kind, SpecialKind::LP);
            assert!((s.x[0] - 2.0).abs() < 1e-6 && (s.x[1] - 4.0).abs() < 1e-5);
            s.parameter
        })
        .collect();
    folds.sort_by(f64::total_cmp);
    assert_eq!(folds.len(), 2);
    assert!((folds[0] + 0.5).abs() < 1e-10 && (folds[1] - 0.5).abs() < 1e-10);
    let entry = index["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["kind"] == "closed")
        .unwrap();
    assert!(
        entry["termination"]
            .as_str()
            .unwrap()
            .starts_with("backward: closed curve"),
        "{entry}"
    );
    assert!((entry["parameter_range"][0].as_f64().unwrap() + 0.5).abs() < 1e-10);
    assert!((entry["parameter_range"][1].as_f64().unwrap() - 0.5).abs() < 1e-10);

    let line = open[0];
    for p in &line.points {
        let (x, y, mu) = (p.x[0], p.x[1], p.parameter);
        assert!(
            (x + mu).abs() < 1e-9 && (y - x * x).abs() < 1e-9,
            "{x} {mu}"
        );
    }
    assert!(line.special_points.is_empty());
    let first = line.points.first().unwrap().parameter;
    let last = line.points.last().unwrap().parameter;
    assert_eq!((first.min(last), first.max(last)), (-1.0, 1.0));
}

#[test]
fn the_result_is_the_same_with_one_or_two_threads() {
    let one = temp_path("threads-1");
    let two = temp_path("threads-2");
    let mut args = ISOLA_ARGS.to_vec();
    args.extend_from_slice(&["--threads", "1"]);
    let (_, a) = explore(&one, &args);
    *args.last_mut().unwrap() = "2";
    let (_, b) = explore(&two, &args);
    assert_eq!(a.len(), b.len());
    for ((ka, ba), (kb, bb)) in a.iter().zip(&b) {
        assert_eq!(ka, kb);
        assert_eq!(ba.to_json(), bb.to_json());
    }
}

#[test]
fn duffing_has_one_s_shaped_branch() {
    // Slow flow p' = -mu p - s q, q' = -mu q + s p - k/2 with s = sigma - 3 alpha a^2/8,
    // a^2 = p^2 + q^2. At an equilibrium mu p + s q = 0 and s p - mu q = k/2; squaring and
    // adding gives (mu^2 + s^2) a^2 = k^2/4 (mu = 0.1, alpha = 1, k = 0.3 by default).
    let dir = temp_path("duffing");
    let (index, curves) = explore(
        &dir,
        &["duffing", "--param", "sigma", "--min", "-1", "--max", "3"],
    );
    assert_eq!(curves.len(), 1, "{index:#}");
    let (kind, branch) = &curves[0];
    assert_eq!(kind, "open");
    for p in &branch.points {
        let a2 = p.x[0] * p.x[0] + p.x[1] * p.x[1];
        let s = p.parameter - 3.0 / 8.0 * a2;
        assert!(((0.01 + s * s) * a2 - 0.0225).abs() < 1e-10, "{p:?}");
    }
    let kinds: Vec<SpecialKind> = branch.special_points.iter().map(|s| s.kind).collect();
    assert_eq!(kinds, vec![SpecialKind::LP, SpecialKind::LP]);
    let ends = [
        branch.points.first().unwrap().parameter,
        branch.points.last().unwrap().parameter,
    ];
    assert_eq!(ends, [-1.0, 3.0]);
    // Three roots at every sample between the folds, all but the first on the traced curve.
    assert!(index["stats"]["on_known_curve"].as_u64().unwrap() >= 2);
}

#[test]
fn pitchfork_gives_the_trivial_branch_and_the_parabola_separately() {
    // x' = mu x - x^3: equilibria x = 0 and mu = x^2, crossing at the branch point (0, 0).
    // They are two curves: the continuation passes straight through the branch point on
    // each, and a root is merged only with a curve it lies on.
    let dir = temp_path("pitchfork");
    let (index, curves) = explore(
        &dir,
        &["pitchfork", "--param", "mu", "--min", "-1", "--max", "1"],
    );
    assert_eq!(curves.len(), 2, "{index:#}");
    let trivial: Vec<&Branch> = curves
        .iter()
        .filter(|(_, b)| b.points.iter().all(|p| p.x[0].abs() < 1e-12))
        .map(|c| &c.1)
        .collect();
    let parabola: Vec<&Branch> = curves
        .iter()
        .filter(|(_, b)| {
            b.points
                .iter()
                .all(|p| (p.parameter - p.x[0] * p.x[0]).abs() < 1e-9)
        })
        .map(|c| &c.1)
        .collect();
    assert_eq!((trivial.len(), parabola.len()), (1, 1), "{index:#}");
    assert!(curves.iter().all(|(k, _)| k == "open"));
    // The parabola is traced from x = -1 to x = 1 through the branch point.
    let xs: Vec<f64> = parabola[0].points.iter().map(|p| p.x[0]).collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    assert!(
        (lo + 1.0).abs() < 1e-9 && (hi - 1.0).abs() < 1e-9,
        "{lo} {hi}"
    );
    let ends: Vec<f64> = trivial[0].points.iter().map(|p| p.parameter).collect();
    assert_eq!(
        (
            ends[0].min(ends[ends.len() - 1]),
            ends[0].max(ends[ends.len() - 1])
        ),
        (-1.0, 1.0)
    );
}

#[test]
fn bad_input_is_named() {
    let out = bifurcar(&[
        "explore", "duffing", "--param", "nope", "--min", "0", "--max", "1",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no parameter 'nope'"),
        "{}",
        stderr(&out)
    );
    let out = bifurcar(&[
        "explore", "duffing", "--param", "sigma", "--min", "1", "--max", "0",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("--min 1 must be below --max 0"),
        "{}",
        stderr(&out)
    );
    let out = bifurcar(&[
        "explore", "duffing", "--param", "sigma", "--min", "0", "--max", "1", "--box", "z=0:1",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no state variable 'z'"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn free_parameter_newton_finds_the_isola_between_two_samples() {
    // Samples at mu = -1 and 1 (midpoints of the cells of [-2, 2]) both miss the isola
    // (|mu| <= 1/2): deflated Newton at the sample values finds the line only, Newton
    // with mu free lands on the ellipse as well.
    let args = [
        "problems/models/isola.toml",
        "--param",
        "mu",
        "--min",
        "-2",
        "--max",
        "2",
        "--samples",
        "2",
        "--box",
        "x=-1:4",
        "--box",
        "y=-1:10",
    ];
    let dir = temp_path("free");
    let (_, with_free) = explore(&dir, &args);
    let kinds: Vec<&str> = with_free.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(kinds.len(), 2, "{kinds:?}");
    assert!(kinds.contains(&"closed") && kinds.contains(&"open"));
    let mut fixed_only = args.to_vec();
    fixed_only.push("--no-free-newton");
    // Into the same folder: the second curve file of the first run is stale and removed.
    let (index, without) = explore(&dir, &fixed_only);
    assert_eq!(without.len(), 1, "{index:#}");
    assert!(dir.join("isola-mu-1.json").exists());
    assert!(!dir.join("isola-mu-2.json").exists());
    assert_eq!(without[0].0, "open");
    assert_eq!(index["stats"]["free_roots"], 0);
}
