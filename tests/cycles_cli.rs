//! End to end: `bifurcar continue BRANCH.json --from H1 --cycles` and
//! `bifurcar plot --orbit` on the Brusselator, with the real binary.

use std::path::PathBuf;
use std::process::{Command, Output};

use continuation::Branch;

fn bifurcar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bifurcar"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bifurcar-cycles-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The Brusselator's equilibria in B at A = 1 (Hopf point H1 at B = 2, omega = 1).
fn equilibria(name: &str) -> PathBuf {
    let path = temp(name);
    let out = bifurcar(&[
        "continue",
        "brusselator",
        "--param",
        "B",
        "--set",
        "A=1",
        "--start",
        "x=1",
        "--start",
        "y=1",
        "--max",
        "3",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    path
}

#[test]
fn cycles_from_the_brusselator_hopf_point_and_their_orbit_figure() {
    let source = equilibria("brusselator.json");
    let cycles = temp("cycles.json");
    let out = bifurcar(&[
        "continue",
        source.to_str().unwrap(),
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--max",
        "3",
        "--ntst",
        "25",
        "--profile-every",
        "5",
        "--out",
        cycles.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("stopped: parameter bound reached"),
        "{}",
        stderr(&out)
    );
    let branch = Branch::read(&cycles).unwrap();
    assert_eq!(branch.settings["cycles"]["ntst"], 25);
    let first = &branch.points[0];
    assert!((first.parameter - 2.0).abs() < 1e-9);
    assert!((first.period.unwrap() - 2.0 * std::f64::consts::PI).abs() < 1e-9);
    for point in &branch.points[1..] {
        // Every cycle has a multiplier 1 (the trivial one) and one inside the unit circle.
        assert_eq!(point.multipliers.len(), 2);
        let near_one = point
            .multipliers
            .iter()
            .filter(|m| (m[0] - 1.0).hypot(m[1]) < 1e-6)
            .count();
        assert_eq!(near_one, 1, "{:?}", point.multipliers);
        assert!(point.stable);
        let (max_x, min_x) = (
            point.derived.get("max_x").unwrap(),
            point.derived.get("min_x").unwrap(),
        );
        // The equilibrium x = A = 1 lies inside every cycle's range.
        assert!(min_x < 1.0 && 1.0 < max_x, "{min_x} {max_x}");
        assert!(point.derived.get("l2_norm").is_some());
        assert_eq!(
            point.profile.is_some(),
            point.index % 5 == 0 || point.index == branch.points.len() - 1
        );
    }
    assert!((branch.points.last().unwrap().parameter - 3.0).abs() < 1e-9);

    let figure = temp("orbits.svg");
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--orbit",
        "5",
        "--orbit",
        "10",
        "--x",
        "x",
        "--y",
        "y",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&figure).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("#5: B = "),
        "legend names the orbits"
    );

    let figure = temp("period.svg");
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--x",
        "B",
        "--y",
        "period",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));

    // A point without a stored profile is refused with the list of those that have one.
    let out = bifurcar(&[
        "plot",
        cycles.to_str().unwrap(),
        "--orbit",
        "3",
        "--x",
        "t",
        "--y",
        "x",
        "--out",
        figure.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("point 3 has no stored orbit profile; points with profiles: 0, 5"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn cycles_need_a_hopf_point_and_valid_options() {
    let source = equilibria("brusselator-errors.json");
    let src = source.to_str().unwrap();
    let out = bifurcar(&["continue", src, "--from", "H1", "--cycles", "--param", "A"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--param B"), "{}", stderr(&out));
    let out = bifurcar(&[
        "continue", src, "--from", "H1", "--cycles", "--param", "B", "--ncol", "9", "--out", "-",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("ncol = 9 must be between 1 and 7"),
        "{}",
        stderr(&out)
    );
    let out = bifurcar(&[
        "continue",
        src,
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--direction",
        "both",
    ]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--direction"), "{}", stderr(&out));
    // A period bound ends the run at that period.
    let path = temp("bounded.json");
    let out = bifurcar(&[
        "continue",
        src,
        "--from",
        "H1",
        "--cycles",
        "--param",
        "B",
        "--max-period",
        "7",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let branch = Branch::read(&path).unwrap();
    assert_eq!(branch.termination.reason, "period bound 7 reached");
    assert!((branch.points.last().unwrap().period.unwrap() - 7.0).abs() < 1e-9);
}
