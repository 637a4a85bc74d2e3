//! Figures written like every other output: drawn to a temporary file beside the target,
//! then renamed over it ([`crate::output::write_file_with`]), so a failure never leaves a
//! truncated figure at the final name.

use std::path::Path;

use anyhow::Result;
use plot::{Panel, PlotError};

/// Draws `panels` (`columns` a row) as an SVG or PNG figure at `path`, by its extension.
pub fn write(panels: &[Panel], columns: usize, path: &Path) -> Result<()> {
    crate::output::write_file_with(path, |temp| {
        plot::render(panels, columns, temp).map_err(|e| without_temporary_path(e).into())
    })
}

/// The plot error's message without the temporary file's name (the caller names the
/// target).
fn without_temporary_path(error: PlotError) -> String {
    match error {
        PlotError::UnknownFormat(_) => {
            "unknown figure format; the file name must end in .svg or .png".to_owned()
        }
        PlotError::Io { source, .. } => source.to_string(),
        PlotError::Draw { message, .. } => format!("drawing failed: {message}"),
        other => other.to_string(),
    }
}
