//! `bifurcar reproduce`: regenerate the thesis figures of Chapter 4 (figs. 4.3, 4.4, 4.5)
//! with their branch files, the cycle families, `REPORT.md` and `summary.json`. The work is
//! [`halfcar::reproduce`]; this command writes its results (each file atomically) and
//! prints a summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use continuation::branch::write_atomically;
use halfcar::reproduce::{reproduce, Figure, Reproduction, SeedDensity};

/// Options of `bifurcar reproduce`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    bifurcar reproduce\n  \
    bifurcar reproduce --out-dir /tmp/halfcar --seeds reduced")]
pub struct Args {
    /// Folder for the branch files, the figures and REPORT.md (created if needed).
    #[arg(long = "out-dir", default_value = "output/halfcar")]
    pub out_dir: PathBuf,
    /// Curve search: `full` (the default) or `reduced` (fewer samples and guesses, for
    /// quick checks; may miss curves that the full search finds).
    #[arg(long, value_enum, default_value = "full")]
    pub seeds: Seeds,
}

/// The `--seeds` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Seeds {
    /// The search of the committed figures.
    Full,
    /// Fewer samples and guesses, for quick runs and tests.
    Reduced,
}

impl From<Seeds> for SeedDensity {
    fn from(s: Seeds) -> Self {
        match s {
            Seeds::Full => SeedDensity::Full,
            Seeds::Reduced => SeedDensity::Reduced,
        }
    }
}

/// The folder is usable: created if missing, and a folder (not a file).
fn prepare_out_dir(dir: &Path) -> Result<()> {
    if dir.as_os_str().is_empty() {
        bail!("--out-dir is empty");
    }
    if dir.exists() && !dir.is_dir() {
        bail!("--out-dir {}: exists and is not a folder", dir.display());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out-dir {}: cannot create the folder", dir.display()))?;
    Ok(())
}

/// Draws `figure` in every format, each into a temporary file renamed into place.
fn draw(dir: &Path, figure: &Figure) -> Result<()> {
    for name in figure.file_names() {
        let path = dir.join(&name);
        let tmp = dir.join(format!(".{}.{name}", std::process::id()));
        plot::render(&figure.panels, figure.columns, &tmp)
            .with_context(|| format!("cannot draw {}", path.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Removes branch files of the runs that this reproduction does not write (left by an
/// earlier run that found more curves), so that the folder holds exactly this run's curves.
fn remove_stale(dir: &Path, r: &Reproduction) -> Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        if name.to_str().is_some_and(|n| r.is_stale(n)) {
            std::fs::remove_file(entry.path())
                .with_context(|| format!("cannot remove {}", entry.path().display()))?;
        }
    }
    Ok(())
}

/// Runs the reproduction and writes its files.
pub fn run(args: &Args) -> Result<()> {
    let started = Instant::now();
    let dir = &args.out_dir;
    prepare_out_dir(dir)?;
    let r = reproduce(args.seeds.into())?;
    for run in r.runs.iter().flatten() {
        let closed = run.curves.iter().filter(|c| c.is_closed()).count();
        eprintln!(
            "{}: {} curve(s) ({closed} closed) from {} x {} guesses in {:.2} s",
            run.spec.id,
            run.curves.len(),
            run.stats.samples,
            run.options.guesses,
            run.seconds
        );
        for f in &run.cycles {
            eprintln!(
                "{}: {} cycles from curve {} {} in {:.2} s ({})",
                run.spec.id,
                f.branch.points.len(),
                f.curve,
                f.hopf,
                f.seconds,
                f.branch.termination.reason
            );
        }
        for f in &run.cycle_failures {
            eprintln!(
                "{}: curve {} {}: no cycles: {}",
                run.spec.id, f.curve, f.hopf, f.error
            );
        }
    }
    remove_stale(dir, &r)?;
    for (file, branch) in r.branch_files() {
        let path = dir.join(file);
        branch
            .write(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    for figure in &r.figures {
        draw(dir, figure)?;
    }
    let summary = serde_json::to_string_pretty(&r.summary)? + "\n";
    write_atomically(&dir.join("summary.json"), summary.as_bytes())?;
    let report_path = dir.join("REPORT.md");
    write_atomically(&report_path, r.report.as_bytes())?;
    eprintln!(
        "wrote {} ({:.1} s)",
        report_path.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
