//! `bifurcar export`: a branch file as CSV, for spreadsheets and gnuplot.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use continuation::Branch;

use crate::output::Destination;

/// Options of `bifurcar export`.
#[derive(clap::Args)]
#[command(
    after_help = "One row per computed point; columns: the continuation parameter(s), \
    the variables, the derived quantities, then `stable` (1 or 0) and `unstable` (the number \
    of eigenvalues with positive real part).\n\nExample:\n  \
    bifurcar export output/duffing-sigma.json --csv duffing.csv"
)]
pub struct Args {
    /// Branch file (JSON, schema bifurcar.branch/1).
    #[arg(value_name = "BRANCH.json")]
    pub branch: PathBuf,
    /// Output CSV file; `-` writes to stdout.
    #[arg(long, value_name = "FILE")]
    pub csv: String,
}

/// Quotes a CSV field when it needs it (RFC 4180).
fn field(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_owned()
    }
}

/// The CSV text of a branch: a header line, then one line per point. Numbers are written
/// with Rust's shortest round-trip formatting; a missing value is an empty field.
pub fn to_csv(branch: &Branch) -> String {
    let mut params = vec![branch.continuation_parameter.clone()];
    for p in branch.continuation_parameters.iter().flatten() {
        if !params.contains(p) {
            params.push(p.clone());
        }
    }
    let columns: Vec<&String> = params
        .iter()
        .chain(&branch.variables)
        .chain(&branch.derived)
        .collect();
    let mut out = String::new();
    let header: Vec<String> = columns
        .iter()
        .map(|c| field(c))
        .chain(["stable".to_string(), "unstable".to_string()])
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for point in &branch.points {
        for name in &columns {
            match branch.quantity(point, name) {
                Some(v) => {
                    let _ = write!(out, "{v:?},");
                }
                None => out.push(','),
            }
        }
        let _ = writeln!(out, "{},{}", u8::from(point.stable), point.unstable);
    }
    out
}

/// Reads the branch and writes its CSV.
pub fn run(args: &Args) -> Result<()> {
    let branch = crate::branch_file::read(&args.branch)?;
    let destination = Destination::parse(&args.csv, "--csv")?;
    crate::output::write(&destination, to_csv(&branch).as_bytes())?;
    if destination != Destination::Stdout {
        eprintln!(
            "{} points of {} -> {}",
            branch.points.len(),
            args.branch.display(),
            args.csv
        );
    }
    Ok(())
}
