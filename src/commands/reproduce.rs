//! `bifurcar reproduce`: regenerate the thesis figures of Chapters 2-4 (figs. 2.2-2.4,
//! 3.2-3.5, 4.2-4.5 and the cycle figures) with their branch files, `REPORT.md` and
//! `summary.json`. The work is [`random_road::thesis`] (Chapters 2-3) and
//! [`halfcar::reproduce`] (Chapter 4); this command writes their results (each file
//! atomically) and prints a summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use continuation::branch::write_atomically;
use halfcar::reproduce::{reproduce_with_progress, Figure, Reproduction, SeedDensity};
use random_road::params::Parameters;
use random_road::thesis::{chapter2, chapter3, Effort};

use crate::progress::Progress;

/// Options of `bifurcar reproduce`.
#[derive(clap::Args)]
#[command(after_help = "Examples:\n  \
    bifurcar reproduce\n  \
    bifurcar reproduce --chapter 4 --out-dir /tmp/halfcar\n  \
    bifurcar reproduce --quick --out-dir /tmp/thesis")]
pub struct Args {
    /// Folder for the branch files, the figures and REPORT.md (created if needed).
    #[arg(long = "out-dir", default_value = "output/thesis")]
    pub out_dir: PathBuf,
    /// `full` (the default) or `reduced`: fewer samples and guesses in the curve search
    /// (may miss curves that the full search finds) and a short Monte Carlo check, for
    /// quick checks (a few seconds).
    #[arg(long, value_enum, default_value = "full")]
    pub seeds: Seeds,
    /// Same as --seeds reduced.
    #[arg(long, conflicts_with = "seeds")]
    pub quick: bool,
    /// Run only this chapter (2, 3 or 4; repeatable); default all three.
    #[arg(long = "chapter", value_parser = clap::value_parser!(u8).range(2..=4))]
    pub chapters: Vec<u8>,
}

/// The `--seeds` choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Seeds {
    /// The search of the committed figures.
    Full,
    /// Fewer samples and guesses and a short Monte Carlo, for quick runs and tests.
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

/// Draws `figure` in every format into `dir`.
fn draw(dir: &Path, figure: &Figure) -> Result<()> {
    figure
        .write_into(dir)
        .with_context(|| format!("cannot draw {} in {}", figure.stem, dir.display()))?;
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

/// Chapter 4: runs [`halfcar::reproduce::reproduce`], prints what each curve search found, writes the branch
/// files (removing stale ones), the figures and `summary.json`; returns the report text.
fn chapter4(dir: &Path, density: SeedDensity, progress: &Progress) -> Result<String> {
    let r = reproduce_with_progress(density, &|s, d, t| progress.update(s, d, t))?;
    progress.finish();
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
        for plane in &run.planes {
            for c in plane.curves() {
                eprintln!(
                    "{}: {} curve from {} in ({}, F): {} points in {:.2} s ({})",
                    run.spec.id,
                    c.kind,
                    c.from,
                    run.spec.free,
                    c.branch.points.len(),
                    c.seconds,
                    c.branch.termination.reason
                );
            }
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
    draw_all(dir, &r.figures)?;
    let summary = serde_json::to_string_pretty(&r.summary)? + "\n";
    write_atomically(&dir.join("summary.json"), summary.as_bytes())?;
    Ok(r.report)
}

/// Writes `figures` into `dir`.
fn draw_all(dir: &Path, figures: &[Figure]) -> Result<()> {
    figures.iter().try_for_each(|f| draw(dir, f))
}

/// Runs the reproduction and writes its files.
pub fn run(args: &Args) -> Result<()> {
    let started = Instant::now();
    let dir = &args.out_dir;
    prepare_out_dir(dir)?;
    let wanted = |c: u8| args.chapters.is_empty() || args.chapters.contains(&c);
    let seeds = if args.quick {
        Seeds::Reduced
    } else {
        args.seeds
    };
    let effort = match seeds {
        Seeds::Full => Effort::Full,
        Seeds::Reduced => Effort::Quick,
    };
    let params = Parameters::thesis();
    let progress = Progress::new();
    let observe = |s: &str, d: usize, t: usize| progress.update(s, d, t);
    let mut report = String::from(
        "# Thesis figures, regenerated by `bifurcar reproduce`\n\n\
         Every number below is computed by this program except those marked *printed* (the \
         thesis's values, quoted as reference data).\n\n",
    );
    if wanted(2) {
        let c = chapter2(&params, effort, &observe)?;
        draw_all(dir, &c.figures)?;
        report.push_str("# Chapter 2: MR damper, quarter car on a random road\n\n");
        report.push_str(&c.report);
    }
    if wanted(3) {
        let c = chapter3(&params, effort, &observe)?;
        draw_all(dir, &c.figures)?;
        report.push_str("# Chapter 3: half car on a random road\n\n");
        report.push_str(&c.report);
    }
    if wanted(4) {
        report.push_str(&chapter4(dir, seeds.into(), &progress)?);
    }
    progress.finish();
    report.push_str(&derivation_links(dir));
    let report_path = dir.join("REPORT.md");
    write_atomically(&report_path, report.as_bytes())?;
    let page = plot::html_page("Thesis figures, regenerated", &report, &|target| {
        // Only figures of this folder are put inline.
        let plain = !target.contains(['/', '\\']) && target.ends_with(".svg");
        plain
            .then(|| std::fs::read_to_string(dir.join(target)).ok())
            .flatten()
    });
    let page_path = dir.join("index.html");
    write_atomically(&page_path, page.as_bytes())?;
    eprintln!(
        "wrote {} and {} ({:.1} s)",
        report_path.display(),
        page_path.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The derivations behind the models, relative to the repository root.
const DERIVATIONS: [(&str, &str); 2] = [
    (
        "crates/random-road/MODEL.md",
        "Chapters 2-3: the MR-damper models, deviations from the print, measured tables",
    ),
    (
        "problems/halfcar/DERIVATION.md",
        "Chapter 4: the multiple-scales derivation and the corrected slow flows",
    ),
];

/// A section linking the derivations, relative to `dir` when the command runs in the
/// repository (the files exist under the current folder); otherwise naming them.
fn derivation_links(dir: &Path) -> String {
    let mut out = String::from("# Derivations\n\n");
    for (file, what) in DERIVATIONS {
        let link = relative_path(dir, Path::new(file));
        match link {
            Some(rel) => out.push_str(&format!("- [`{file}`]({rel}): {what}\n")),
            None => out.push_str(&format!("- `{file}` (in the repository): {what}\n")),
        }
    }
    out.push('\n');
    out
}

/// The path of `file` (relative to the current folder) as seen from `dir`, with `/`
/// separators, when both exist.
fn relative_path(dir: &Path, file: &Path) -> Option<String> {
    let dir = dir.canonicalize().ok()?;
    let file = file.canonicalize().ok()?;
    let common = dir
        .components()
        .zip(file.components())
        .take_while(|(a, b)| a == b)
        .count();
    let ups = dir.components().count() - common;
    let rest: Vec<String> = file
        .components()
        .skip(common)
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    Some(
        std::iter::repeat_n("..".to_owned(), ups)
            .chain(rest)
            .collect::<Vec<_>>()
            .join("/"),
    )
}
