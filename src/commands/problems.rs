//! `bifurcar problems`: list the built-in problems.

use std::io::Write;

use anyhow::Result;

/// Options of `bifurcar problems`.
#[derive(clap::Args)]
#[command(after_help = "Example:\n  bifurcar problems")]
pub struct Args {}

/// Prints each problem's name, description, variables, parameters and defaults.
/// A closed pipe (`bifurcar problems | head`) ends the listing quietly.
pub fn run(_args: &Args) -> Result<()> {
    match write_listing(&mut std::io::stdout().lock()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

fn write_listing(out: &mut impl Write) -> std::io::Result<()> {
    for problem in crate::registry::builtin() {
        let info = problem.info();
        writeln!(out, "{}", info.name)?;
        writeln!(out, "  {}", info.description)?;
        writeln!(out, "  variables: {}", info.variables.join(", "))?;
        if !info.derived.is_empty() {
            writeln!(out, "  derived:   {}", info.derived.join(", "))?;
        }
        writeln!(out, "  parameters:")?;
        for p in &info.parameters {
            writeln!(
                out,
                "    {:<10} = {:<12} {}",
                p.name, p.default, p.description
            )?;
        }
        let start: Vec<String> = info
            .variables
            .iter()
            .zip(&info.start)
            .map(|(v, x)| format!("{v}={x}"))
            .collect();
        writeln!(out, "  start:     {}", start.join(", "))?;
        writeln!(out)?;
    }
    Ok(())
}
