//! End to end: where the commands write (issue 16, defects 1-3). Regular files are replaced
//! atomically, symbolic links are followed and stay links, devices and FIFOs are written in
//! place and never replaced, a failed write leaves no temporary file, figures are renamed
//! into place, and a closed stdout pipe ends the output quietly with status 0.

mod common;

use std::io::Read;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};
use std::process::Stdio;

use common::{bifurcar, bin, s_curve, stderr, temp_dir, write_s_curve};

/// `continue cusp` over a short range, written to `out`.
fn continue_to(out: &Path) -> std::process::Output {
    bifurcar(&[
        "continue",
        "cusp",
        "--param",
        "mu",
        "--max",
        "0",
        "--out",
        out.to_str().unwrap(),
    ])
}

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A character device like `/dev/null` (`1, 3`) or `/dev/full` (`1, 7`): a private node
/// made with `mknod` in `dir` when this user may (root), so that a wrong rename could
/// only replace the copy; otherwise the system's device, which a user who may not
/// create nodes cannot replace either (`/dev` is not writable for them).
fn device(dir: &Path, name: &str, minor: u32) -> PathBuf {
    let node = dir.join(name);
    let made = std::process::Command::new("mknod")
        .arg(&node)
        .args(["c", "1", &minor.to_string()])
        .status()
        .is_ok_and(|s| s.success());
    if made {
        node
    } else {
        PathBuf::from("/dev").join(name)
    }
}

#[test]
fn a_device_is_written_in_place_and_never_replaced() {
    let dir = temp_dir("devices");
    let null = device(&dir, "null", 3);
    let out = continue_to(&null);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::metadata(&null)
        .unwrap()
        .file_type()
        .is_char_device());

    let full = device(&dir, "full", 7);
    let out = continue_to(&full);
    assert!(
        !out.status.success(),
        "writing to {} succeeded",
        full.display()
    );
    let err = stderr(&out);
    assert!(
        err.contains(&format!("cannot write {}", full.display()))
            && err.contains("No space left on device"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(std::fs::metadata(&full)
        .unwrap()
        .file_type()
        .is_char_device());
    let names = entries(&dir);
    assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
}

#[test]
fn a_fifo_is_written_in_place() {
    let dir = temp_dir("fifo");
    let fifo = dir.join("branch.fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = continue_to(&fifo);
    assert!(out.status.success(), "{}", stderr(&out));
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "the FIFO was replaced by {kind:?}");
    let text = reader.join().unwrap();
    let branch = continuation::Branch::from_json(&text, "fifo").unwrap();
    assert_eq!(branch.problem, "cusp");
}

#[test]
fn a_symbolic_link_is_followed_and_its_target_replaced_atomically() {
    let dir = temp_dir("link");
    std::fs::create_dir_all(dir.join("real")).unwrap();
    let target = dir.join("real/b.json");
    std::fs::write(&target, "old").unwrap();
    let inode = std::fs::metadata(&target).unwrap().ino();
    let link = dir.join("b.json");
    std::os::unix::fs::symlink("real/b.json", &link).unwrap();
    let out = continue_to(&link);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_ne!(std::fs::metadata(&target).unwrap().ino(), inode);
    let branch = continuation::Branch::read(&target).unwrap();
    assert_eq!(branch.problem, "cusp");
    assert_eq!(entries(&dir.join("real")), ["b.json"]);
}

#[test]
fn a_figure_is_renamed_into_place_and_a_failed_one_leaves_nothing() {
    let dir = temp_dir("figure");
    let branch = write_s_curve(&dir, "b.json", "cusp");
    let figure = dir.join("f.svg");
    std::fs::write(&figure, "old").unwrap();
    let inode = std::fs::metadata(&figure).unwrap().ino();
    let plot = |out: &Path| {
        common::run(
            bin()
                .arg("plot")
                .arg(&branch)
                .args(["--x", "mu", "--y", "x", "--out"])
                .arg(out),
        )
    };
    let out = plot(&figure);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_ne!(
        std::fs::metadata(&figure).unwrap().ino(),
        inode,
        "the figure was written in place"
    );
    assert!(std::fs::read_to_string(&figure).unwrap().contains("</svg>"));
    // A folder in the way: an error, and no temporary file left beside it.
    std::fs::create_dir_all(dir.join("taken.svg")).unwrap();
    let out = plot(&dir.join("taken.svg"));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("taken.svg"), "{}", stderr(&out));
    assert_eq!(entries(&dir), ["b.json", "f.svg", "taken.svg"]);
}

#[test]
fn random_road_leaves_no_temporary_file_when_the_write_fails() {
    let dir = temp_dir("random-road");
    std::fs::create_dir_all(dir.join("taken.json")).unwrap();
    let out = common::run(
        bin()
            .args([
                "random-road",
                "quarter",
                "--speeds",
                "20",
                "--current",
                "1",
                "--out",
            ])
            .arg(dir.join("taken.json")),
    );
    assert!(!out.status.success());
    assert!(stderr(&out).contains("taken.json"), "{}", stderr(&out));
    assert_eq!(entries(&dir), ["taken.json"]);
}

/// Runs the binary with stdout a pipe whose reader takes one byte and closes it, as
/// `| head -c1` does; returns the exit status and stderr.
fn with_closed_pipe(args: &[&str]) -> (std::process::ExitStatus, String) {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut byte = [0u8; 1];
    stdout.read_exact(&mut byte).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    (out.status, stderr(&out))
}

#[test]
fn a_closed_stdout_pipe_ends_the_output_quietly_with_status_0() {
    let dir = temp_dir("pipe");
    // 10,001 points: several hundred kilobytes of CSV, far more than a pipe holds.
    let mut branch = s_curve("cusp");
    branch.points = (0..=10_000)
        .map(|i| {
            let mut p = branch.points[i % 61].clone();
            p.index = i;
            p
        })
        .collect();
    let path = dir.join("long.json");
    branch.write(&path).unwrap();
    let path = path.to_str().unwrap();
    for args in [
        &["export", path, "--csv", "-"][..],
        &[
            "continue", "duffing", "--param", "sigma", "--min", "-1", "--max", "3", "--ds-max",
            "0.01", "--out", "-",
        ],
    ] {
        let (status, err) = with_closed_pipe(args);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn a_branch_file_has_exactly_the_bytes_of_the_engines_writer() {
    let dir = temp_dir("bytes");
    let cli = dir.join("cli.json");
    let out = continue_to(&cli);
    assert!(out.status.success(), "{}", stderr(&out));
    let engine = dir.join("engine.json");
    continuation::Branch::read(&cli)
        .unwrap()
        .write(&engine)
        .unwrap();
    assert_eq!(
        std::fs::read(&cli).unwrap(),
        std::fs::read(&engine).unwrap()
    );
}
