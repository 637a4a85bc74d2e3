//! End-to-end tests of `bifurcar plot` and `bifurcar export` on branch files written here.

mod common;

use common::{bin, run, stderr, temp_dir, write_s_curve};
use continuation::Branch;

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
    let d = temp_dir("svg");
    let a = write_s_curve(&d, "cusp-a.json", "cusp");
    let b = write_s_curve(&d, "cusp-b.json", "cusp-model");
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
    let d = temp_dir("png");
    let a = write_s_curve(&d, "cusp.json", "cusp");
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
    let d = temp_dir("default");
    let a = write_s_curve(&d, "b.json", "cusp");
    let result = run(bin().arg("plot").arg(&a).args(["--x", "mu", "--y", "x"]));
    assert!(result.status.success(), "{}", stderr(&result));
    let svg = std::fs::read_to_string(d.join("b.svg")).unwrap();
    // The default title is the problem name.
    assert!(svg_texts(&svg).iter().any(|t| t == "cusp"));
}

#[test]
fn plot_errors_exit_non_zero_with_a_cause() {
    let d = temp_dir("errors");
    let a = write_s_curve(&d, "b.json", "cusp");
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
    let d = temp_dir("export");
    let a = write_s_curve(&d, "b.json", "cusp");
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
    let d = temp_dir("export-missing");
    let result = run(bin()
        .arg("export")
        .arg(d.join("none.json"))
        .arg("--csv")
        .arg(d.join("x.csv")));
    assert!(!result.status.success());
    assert!(stderr(&result).contains("none.json"));
    assert!(!d.join("x.csv").exists());
}
