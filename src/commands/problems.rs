//! `bifurcar problems`: list the built-in problems.

use std::fmt::Write as _;

use anyhow::Result;

/// Options of `bifurcar problems`.
#[derive(clap::Args)]
#[command(after_help = "Example:\n  bifurcar problems")]
pub struct Args {}

/// Prints the listing to stdout ([`crate::output::print`]: a closed pipe, as in
/// `bifurcar problems | head`, ends it quietly).
pub fn run(_args: &Args) -> Result<()> {
    crate::output::print(listing().as_bytes())
}

/// Each built-in problem's name, description, variables, the harmonics a forced problem
/// records, parameters and defaults.
pub fn listing() -> String {
    let mut out = String::new();
    for problem in crate::registry::builtin() {
        let info = problem.info();
        let _ = writeln!(out, "{}", info.name);
        let _ = writeln!(out, "  {}", info.description);
        let _ = writeln!(out, "  variables: {}", abbreviated(&info.variables));
        if !info.derived.is_empty() {
            let _ = writeln!(out, "  derived:   {}", info.derived.join(", "));
        }
        let harmonics = problem.response_harmonics();
        if !harmonics.is_empty() {
            let listed: Vec<String> = harmonics
                .iter()
                .map(|h| {
                    format!(
                        "{} ({} at {} x the forcing frequency)",
                        h.name, info.variables[h.variable], h.multiple
                    )
                })
                .collect();
            let _ = writeln!(
                out,
                "  harmonics: {}; with phases {}_phase",
                listed.join(", "),
                harmonics
                    .iter()
                    .map(|h| h.name.as_str())
                    .collect::<Vec<_>>()
                    .join("_phase, ")
            );
        }
        let _ = writeln!(out, "  parameters:");
        for p in &info.parameters {
            let _ = writeln!(
                out,
                "    {:<10} = {:<12} {}",
                p.name, p.default, p.description
            );
        }
        let start: Vec<String> = info
            .variables
            .iter()
            .zip(&info.start)
            .map(|(v, x)| format!("{v}={x}"))
            .collect();
        let _ = writeln!(out, "  start:     {}", abbreviated(&start));
        let _ = writeln!(out);
    }
    out
}

/// Lists longer than this are shown by their first entries and the last.
const LISTED_IN_FULL: usize = 8;

/// The entries joined by commas; a long list (a discretised problem's grid values) as its
/// first three entries, `...`, the last one and the count.
fn abbreviated(entries: &[String]) -> String {
    if entries.len() <= LISTED_IN_FULL {
        return entries.join(", ");
    }
    format!(
        "{}, ..., {} ({} entries)",
        entries[..3].join(", "),
        entries[entries.len() - 1],
        entries.len()
    )
}
