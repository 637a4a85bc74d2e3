//! Placeholder, replaced by its owner.

use anyhow::{bail, Result};

/// Options of `bifurcar explore`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in problem name or model file (.toml).
    pub problem: String,
}

/// Runs the exploration.
pub fn run(_args: &Args) -> Result<()> {
    bail!("not built yet")
}
