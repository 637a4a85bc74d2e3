//! Placeholder, replaced by its owner.

use anyhow::{bail, Result};
use continuation::Branch;

use super::continue_cmd::Args;
use super::continue_from::FromPoint;

/// Runs from the special point.
pub fn run(_from: &FromPoint, _args: &Args) -> Result<Branch> {
    bail!("not built yet")
}
