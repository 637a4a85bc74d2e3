//! Branch files as the commands read and write them: read with one clear error per cause
//! and checked for consistency, written through [`crate::output`].

use std::path::Path;

use anyhow::{bail, Context, Result};
use continuation::Branch;

use crate::output::Destination;

/// Reads the branch file at `path` and checks that its points agree with its header
/// ([`Branch::check_consistency`]); every error names the file.
pub fn read(path: &Path) -> Result<Branch> {
    let shown = path.display();
    if path.is_dir() {
        bail!("{shown}: is a folder, not a branch file");
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {shown}"))?;
    let branch = Branch::from_json(&text, &shown.to_string())?;
    branch
        .check_consistency()
        .map_err(|e| anyhow::anyhow!("{shown}: {e}"))?;
    Ok(branch)
}

/// Writes `branch` as JSON to `destination`; a number JSON cannot hold is refused before
/// anything is written. A file gets exactly the bytes of [`Branch::write`]; standard
/// output ends the text with a newline.
pub fn write(branch: &Branch, destination: &Destination) -> Result<()> {
    branch.check_finite(&destination.describe())?;
    let mut text = branch.to_json();
    if *destination == Destination::Stdout {
        text.push('\n');
    }
    crate::output::write(destination, text.as_bytes())
}
