//! A named figure (panels in a grid) and writing it in every format.

use std::path::{Path, PathBuf};

use crate::{render, svg_string, Panel, PlotError};

/// The formats every [`Figure`] is written in.
pub const FORMATS: [&str; 2] = ["svg", "png"];

/// A figure to draw: panels in a grid, saved as `<stem>.svg` and `<stem>.png`.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File stem; the files are `<stem>.<format>` for each of [`FORMATS`].
    pub stem: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
}

impl Figure {
    /// The file names of the figure, one per format.
    pub fn file_names(&self) -> Vec<String> {
        FORMATS
            .iter()
            .map(|e| format!("{}.{e}", self.stem))
            .collect()
    }

    /// The SVG document of the figure, markers with tooltips ([`svg_string`]).
    pub fn svg(&self) -> Result<String, PlotError> {
        svg_string(&self.panels, self.columns)
    }

    /// Writes the figure into `dir` in every format, each into a temporary file renamed into
    /// place (a reader never sees half a figure); returns the paths written.
    pub fn write_into(&self, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
        let mut written = Vec::new();
        for name in self.file_names() {
            let path = dir.join(&name);
            let tmp = dir.join(format!(".{}.{name}", std::process::id()));
            render(&self.panels, self.columns, &tmp)?;
            std::fs::rename(&tmp, &path).map_err(|source| PlotError::Io {
                path: path.display().to_string(),
                source,
            })?;
            written.push(path);
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Marker, Series};

    fn figure() -> Figure {
        Figure {
            stem: "demo".into(),
            panels: vec![Panel {
                title: "demo".into(),
                x_label: "sigma".into(),
                y_label: "a1 < 1".into(),
                series: vec![Series {
                    label: "curve".into(),
                    points: vec![(0.0, 0.0), (1.0, 0.5), (2.0, 0.25)],
                    dashed: false,
                    color: 1,
                }],
                markers: vec![Marker {
                    x: 1.0,
                    y: 0.5,
                    label: "LP1".into(),
                }],
            }],
            columns: 1,
        }
    }

    #[test]
    fn svg_markers_carry_their_values_as_escaped_titles() {
        let svg = figure().svg().unwrap();
        assert!(
            svg.contains("<title>LP1: sigma = 1, a1 &lt; 1 = 0.5</title>"),
            "{svg}"
        );
        assert_eq!(svg.matches("<title>").count(), 1);
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn write_into_writes_every_format_and_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("plot-figure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let written = figure().write_into(&dir).unwrap();
        assert_eq!(written, vec![dir.join("demo.svg"), dir.join("demo.png")]);
        let svg = std::fs::read_to_string(&written[0]).unwrap();
        assert!(svg.contains("<title>LP1"));
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
