//! SVG and PNG figures of continuation branches.
//!
//! Two layers:
//! - a generic one: [`Panel`]s of [`Series`] (lines, solid or dashed) and [`Marker`]s
//!   (labelled points), drawn by [`render`] into one SVG or PNG file, several panels in a
//!   grid;
//! - a branch one on top: [`branch_panel`] turns branch files into a panel with stable parts
//!   solid, unstable parts dashed and special points marked and labelled (`LP1`, `H1`, ...);
//!   [`orbit_panel`] draws the stored profiles of periodic orbits of a cycle branch;
//! - layout helpers for figures of many curves: [`curve_color`], [`group_by_magnitude`],
//!   [`recenter`];
//! - [`Figure`]: named panels written in every format; in SVG ([`svg_string`]) every marker
//!   carries its label and coordinates as a tooltip (an SVG `<title>`);
//! - [`html_page`]: a self-contained HTML page from a Markdown report, SVG figures inline.
//!
//! SVG and PNG come from the same drawing code (plotters). Text is laid out and, in PNG,
//! rasterised with a font bundled into the binary (DejaVu Sans, see
//! `assets/DejaVuSans-LICENSE.txt`), so figures render the same on a machine without any
//! system fonts.

#![warn(missing_docs)]

mod branch;
mod figure;
mod html;
mod layout;
mod orbit;
mod render;

pub use branch::{available_quantities, branch_panel};
pub use figure::{Figure, FORMATS};
pub use html::html_page;
pub use layout::{curve_color, group_by_magnitude, recenter};
pub use orbit::orbit_panel;
pub use render::{render, svg_string, PALETTE};

/// One chart: axes with labels, lines and labelled points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Caption above the chart; empty for none.
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Lines, drawn in order.
    pub series: Vec<Series>,
    /// Labelled points, drawn on top of the lines.
    pub markers: Vec<Marker>,
}

/// A polyline. A point with a non-finite coordinate (NaN), or one beyond +-1e100, breaks
/// the line.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// Legend entry; empty for none. A series with a label and no points is a legend-only
    /// entry (useful to explain the line styles).
    pub label: String,
    /// The points `(x, y)` in order.
    pub points: Vec<(f64, f64)>,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Index into [`PALETTE`] (taken modulo its length); 0 is black.
    pub color: usize,
}

/// A labelled point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marker {
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate.
    pub y: f64,
    /// Text written next to the point.
    pub label: String,
}

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output file name does not end in `.svg` or `.png`.
    #[error("{0}: unknown figure format; the file name must end in .svg or .png")]
    UnknownFormat(String),
    /// Nothing to draw.
    #[error("no panels to draw")]
    NoPanels,
    /// The folder of the output file could not be created.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The drawing backend failed (for example the file could not be written).
    #[error("{path}: drawing failed: {message}")]
    Draw {
        /// The file.
        path: String,
        /// The backend's message.
        message: String,
    },
    /// An axis names a quantity the branch does not have.
    #[error("{branch}: no quantity '{name}'; available: {}", available.join(", "))]
    UnknownQuantity {
        /// The branch (file or problem name).
        branch: String,
        /// The name asked for.
        name: String,
        /// The names that can be axes.
        available: Vec<String>,
    },
    /// An orbit selector names no cycle with a stored profile.
    #[error("{branch}: {message}")]
    NoOrbit {
        /// The branch (file or problem name).
        branch: String,
        /// What is missing and what is available.
        message: String,
    },
}
