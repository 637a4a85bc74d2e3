//! `bifurcar problems`: list the built-in problems.

use anyhow::Result;

/// Options of `bifurcar problems`.
#[derive(clap::Args)]
#[command(after_help = "Example:\n  bifurcar problems")]
pub struct Args {}

/// Prints each problem's name, description, variables, parameters and defaults.
pub fn run(_args: &Args) -> Result<()> {
    for problem in crate::registry::builtin() {
        let info = problem.info();
        println!("{}", info.name);
        println!("  {}", info.description);
        println!("  variables: {}", info.variables.join(", "));
        if !info.derived.is_empty() {
            println!("  derived:   {}", info.derived.join(", "));
        }
        println!("  parameters:");
        for p in &info.parameters {
            println!("    {:<10} = {:<12} {}", p.name, p.default, p.description);
        }
        let start: Vec<String> = info
            .variables
            .iter()
            .zip(&info.start)
            .map(|(v, x)| format!("{v}={x}"))
            .collect();
        println!("  start:     {}", start.join(", "));
        println!();
    }
    Ok(())
}
