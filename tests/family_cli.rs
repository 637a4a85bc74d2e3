//! End-to-end tests of `bifurcar continue PROBLEM --family NAME=VALUES`: the members'
//! files equal single runs, the Duffing folds move with the forcing as the closed form
//! says, and a failing member is reported without losing the others.

mod common;

use std::path::Path;

use common::{bifurcar, stderr, temp_path};
use continuation::{Branch, SpecialKind};

const DUFFING: [&str; 8] = [
    "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3",
];

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

/// Branches equal to 1e-12 in every number a point or special point carries.
fn assert_same(a: &Branch, b: &Branch) {
    assert_eq!(a.parameters, b.parameters);
    assert_eq!(a.points.len(), b.points.len());
    for (p, q) in a.points.iter().zip(&b.points) {
        assert!(close(p.parameter, q.parameter), "{p:?} vs {q:?}");
        assert!(p.x.iter().zip(&q.x).all(|(u, v)| close(*u, *v)));
        assert_eq!((p.stable, p.unstable), (q.stable, q.unstable));
        for (u, v) in p.eigenvalues.iter().zip(&q.eigenvalues) {
            assert!(close(u[0], v[0]) && close(u[1], v[1]));
        }
    }
    assert_eq!(a.special_points.len(), b.special_points.len());
    for (s, t) in a.special_points.iter().zip(&b.special_points) {
        assert_eq!((s.kind, &s.label, s.index), (t.kind, &t.label, t.index));
        assert!(close(s.parameter, t.parameter));
        assert!(s.x.iter().zip(&t.x).all(|(u, v)| close(*u, *v)));
    }
    assert_eq!(a.termination, b.termination);
}

/// Fold values of sigma of the Duffing slow flow (defaults mu = 0.1, alpha = 1) at forcing
/// `k`, with the squared amplitude there, in increasing sigma.
///
/// Derivation. With `r^2 = rho` and `D = sigma - beta rho`, `beta = 3 alpha / 8`, the
/// equilibria satisfy `mu p + D q = 0` and `D p - mu q = k/2`; adding the squares gives
/// the frequency response `G = rho (mu^2 + D^2) - k^2/4 = 0`. The Jacobian of the slow
/// flow has determinant `mu^2 + D (D - 2 beta rho)` = `dG/drho` at fixed sigma, so folds
/// are where also `mu^2 + D^2 = 2 beta rho D`. Then `G = 0` gives `D = k^2 / (8 beta rho^2)`,
/// and substituting into the fold condition:
/// `h(rho) = 64 beta^2 mu^2 rho^4 - 16 beta^2 k^2 rho^3 + k^4 = 0`, `sigma = D + beta rho`.
/// `h` is decreasing then increasing with its minimum at `rho* = 3 k^2 / (16 mu^2)`; it has
/// two positive roots iff `h(rho*) < 0`, i.e. `k^4 > 1024 mu^6 / (27 beta^2)` (k > 0.128).
fn duffing_folds(k: f64) -> Vec<(f64, f64)> {
    let (mu, beta) = (0.1f64, 3.0 / 8.0);
    let h = |rho: f64| {
        64.0 * beta * beta * mu * mu * rho.powi(4) - 16.0 * beta * beta * k * k * rho.powi(3)
            + k.powi(4)
    };
    let bisect = |mut lo: f64, mut hi: f64| {
        let rising = h(hi) > h(lo);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (h(mid) > 0.0) == rising {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let star = 3.0 * k * k / (16.0 * mu * mu);
    if h(star) >= 0.0 {
        return Vec::new();
    }
    let mut big = 2.0 * star;
    while h(big) < 0.0 {
        big *= 2.0;
    }
    let mut folds: Vec<(f64, f64)> = [bisect(0.0, star), bisect(star, big)]
        .iter()
        .map(|&rho| (k * k / (8.0 * beta * rho * rho) + beta * rho, rho))
        .collect();
    folds.sort_by(|a, b| a.0.total_cmp(&b.0));
    folds
}

#[test]
fn members_equal_single_runs_and_their_folds_follow_the_closed_form() {
    let dir = temp_path("duffing");
    let mut args = DUFFING.to_vec();
    args.extend([
        "--family",
        "k=0.1:0.4:4",
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    let out = bifurcar(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stderr(&out);
    let ks = ["0.1", "0.2", "0.3", "0.4"];
    // Summaries in the order of the values.
    let positions: Vec<usize> = ks
        .iter()
        .map(|k| summary.find(&format!("duffing-sigma-k={k}.json")).unwrap())
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{summary}");
    for k in ks {
        let file = dir.join(format!("duffing-sigma-k={k}.json"));
        let member = Branch::read(&file).unwrap();
        let single_file = temp_path(&format!("single-{k}.json"));
        let set = format!("k={k}");
        let mut args = DUFFING.to_vec();
        args.extend(["--set", &set, "--out", single_file.to_str().unwrap()]);
        let out = bifurcar(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        assert_same(&member, &Branch::read(&single_file).unwrap());
        std::fs::remove_file(single_file).unwrap();

        let kv: f64 = k.parse().unwrap();
        assert_eq!(member.parameters.get("k"), Some(kv));
        let mut folds: Vec<(f64, f64)> = member
            .special_points
            .iter()
            .filter(|s| s.kind == SpecialKind::LP)
            .map(|s| (s.parameter, s.derived.get("a").unwrap()))
            .collect();
        folds.sort_by(|a, b| a.0.total_cmp(&b.0));
        let expected = duffing_folds(kv);
        assert_eq!(
            folds.len(),
            expected.len(),
            "k = {k}: {folds:?} vs {expected:?}"
        );
        for ((sigma, a), (sigma_ref, rho)) in folds.iter().zip(&expected) {
            assert!(
                (sigma - sigma_ref).abs() < 1e-8,
                "k = {k}: {sigma} vs {sigma_ref}"
            );
            assert!(
                (a - rho.sqrt()).abs() < 1e-8,
                "k = {k}: a = {a} vs {}",
                rho.sqrt()
            );
        }
    }
    // The closed form has no fold below k = 0.128, two above, and they move apart.
    assert!(duffing_folds(0.1).is_empty() && duffing_folds(0.2).len() == 2);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_failing_member_is_named_and_the_others_are_written() {
    let dir = temp_path("brusselator");
    let out = bifurcar(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--max",
        "6",
        "--family",
        "A=1,0,2",
        "--out-dir",
        dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(
        text.contains("A=0: error") && text.contains("A = 0"),
        "{text}"
    );
    assert!(text.contains("1 of 3 family members failed: A=0"), "{text}");
    let written = |a: &str| dir.join(format!("brusselator-B-A={a}.json"));
    assert!(!Path::new(&written("0")).exists());
    for a in ["1", "2"] {
        let branch = Branch::read(&written(a)).unwrap();
        // Hopf at B = 1 + A^2.
        let hopf = branch
            .special_points
            .iter()
            .find(|s| s.kind == SpecialKind::H)
            .unwrap();
        let a: f64 = a.parse().unwrap();
        assert!((hopf.parameter - (1.0 + a * a)).abs() < 1e-8, "{hopf:?}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn family_options_that_contradict_each_other_are_refused() {
    for (extra, message) in [
        (
            &["--family", "sigma=0,1"][..],
            "must differ from the continuation parameter",
        ),
        (&["--family", "kk=0,1"][..], "no parameter 'kk'"),
        (
            &["--family", "k=0,1", "--set", "k=2"][..],
            "--family k and --set k",
        ),
        (
            &["--family", "k=0,1", "--out", "x.json"][..],
            "--out-dir, not --out",
        ),
        (
            &["--out-dir", "x"][..],
            "--out-dir names the folder of a --family run",
        ),
        (&["--family", "k=1:2"][..], "FROM:TO:COUNT"),
    ] {
        let mut args = DUFFING.to_vec();
        args.extend_from_slice(extra);
        let out = bifurcar(&args);
        assert!(!out.status.success(), "{extra:?}");
        assert!(
            stderr(&out).contains(message),
            "{extra:?}: {}",
            stderr(&out)
        );
    }
}
