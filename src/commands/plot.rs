//! `bifurcar plot`: draw branch files as an SVG or PNG figure.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use continuation::Branch;

/// Options of `bifurcar plot`.
#[derive(clap::Args)]
#[command(
    after_help = "Stable parts are solid, unstable parts dashed; special points are \
    marked and labelled (LP1, H1, ...). Any variable, derived quantity or parameter can be an \
    axis.\n\nExamples:\n  \
    bifurcar plot output/duffing-sigma.json --x sigma --y a\n  \
    bifurcar plot a.json b.json --x sigma --y a --out figure.png --title 'Frequency response'\n\n\
    Cycle branches: amplitude or period against the parameter, or the orbits themselves:\n  \
    bifurcar plot output/brusselator-H1-cycles.json --x B --y period\n  \
    bifurcar plot output/brusselator-H1-cycles.json --orbit 10 --orbit 20 --x x --y y\n  \
    bifurcar plot output/brusselator-H1-cycles.json --orbit all --x t --y x"
)]
pub struct Args {
    /// Branch files (JSON, schema bifurcar.branch/1); several go into one figure.
    #[arg(required = true, value_name = "BRANCH.json")]
    pub branches: Vec<PathBuf>,
    /// Quantity on the horizontal axis.
    #[arg(long)]
    pub x: String,
    /// Quantity on the vertical axis.
    #[arg(long)]
    pub y: String,
    /// Output figure, .svg or .png. Default: the first branch file with the extension .svg.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Title above the chart. Default: the problem name(s).
    #[arg(long)]
    pub title: Option<String>,
    /// Draw the orbits of a cycle branch instead of the branch: a special point label
    /// (`LPC1`), a point index with a stored profile, or `all`; repeatable. `--x`/`--y`
    /// are then state variables or `t` (time over one period).
    #[arg(long, value_name = "LABEL_OR_INDEX")]
    pub orbit: Vec<String>,
}

/// Legend names: the file name, or the full path when two files share a name.
fn legend_names(paths: &[PathBuf]) -> Vec<String> {
    let short: Vec<String> = paths
        .iter()
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| p.display().to_string())
        })
        .collect();
    short
        .iter()
        .zip(paths)
        .map(|(s, p)| {
            if short.iter().filter(|t| *t == s).count() > 1 {
                p.display().to_string()
            } else {
                s.clone()
            }
        })
        .collect()
}

/// The default output file: the first branch file with the extension `.svg`.
fn default_out(first: &Path) -> PathBuf {
    first.with_extension("svg")
}

/// Reads the branch files, draws them and writes the figure.
pub fn run(args: &Args) -> Result<()> {
    let branches = args
        .branches
        .iter()
        .map(|p| crate::branch_file::read(p))
        .collect::<Result<Vec<_>>>()?;
    let names = legend_names(&args.branches);
    let mut panel = if args.orbit.is_empty() {
        let pairs: Vec<(&str, &Branch)> = names.iter().map(|n| n.as_str()).zip(&branches).collect();
        plot::branch_panel(&pairs, &args.x, &args.y)?
    } else {
        if branches.len() != 1 {
            anyhow::bail!(
                "--orbit draws the cycles of one branch file; {} were given",
                branches.len()
            );
        }
        plot::orbit_panel(&names[0], &branches[0], &args.orbit, &args.x, &args.y)?
    };
    panel.title = match &args.title {
        Some(t) => t.clone(),
        None => {
            let mut problems: Vec<&str> = Vec::new();
            for b in &branches {
                if !problems.contains(&b.problem.as_str()) {
                    problems.push(&b.problem);
                }
            }
            problems.join(", ")
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.branches[0]));
    crate::figure::write(&[panel], 1, &out).context("cannot draw the figure")?;
    eprintln!(
        "{} branch file(s), {} against {} -> {}",
        branches.len(),
        args.y,
        args.x,
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_names_are_short_unless_ambiguous() {
        let paths = [PathBuf::from("a/x.json"), PathBuf::from("b/y.json")];
        assert_eq!(legend_names(&paths), ["x.json", "y.json"]);
        let paths = [PathBuf::from("a/x.json"), PathBuf::from("b/x.json")];
        assert_eq!(legend_names(&paths), ["a/x.json", "b/x.json"]);
        assert_eq!(default_out(Path::new("o/b.json")), PathBuf::from("o/b.svg"));
    }
}
