//! Plots of seigyo's analyses as SVG and PNG (plotters; DejaVu Sans embedded so that PNG text renders on a
//! machine without fonts). The functions draw data computed by the `seigyo` core and compute no control
//! theory: a [`Figure`] is panels of lines, markers and reference lines; the `*_figure` builders arrange the
//! usual kinds (Bode, Nyquist, step, pole–zero map, coefficient diagram, gain sweep).
//!
//! Source layout: one module per figure kind (`bode`, `nyquist`, `step`, `pzmap`, `cdm`, `sweep`) on the
//! data model of `figure`, drawn by `render` with the common axes and style of `style`; the public items
//! are all at the crate root.

use thiserror::Error;

mod bode;
mod cdm;
mod figure;
mod nyquist;
mod pzmap;
mod render;
mod step;
mod style;
mod sweep;

pub use bode::{BodeData, BodeMarks, BodeSeries, bode_data_figure, bode_figure, phase_range};
pub use cdm::coefficient_diagram_figure;
pub use figure::{Figure, Glyph, LegendAt, Line, Marker, Panel};
pub use nyquist::{nyquist_data_figure, nyquist_figure};
pub use pzmap::{fit_root_map, pzmap_figure, root_map_ranges};
pub use render::{render_png, render_svg};
pub use step::{stairs, step_figure};
#[cfg(test)]
use style::{log_ticks, sci, tick};
pub use sweep::{limits_figure, sweep_figure};

/// Plotting errors.
#[derive(Debug, Error)]
pub enum PlotError {
    /// Data that cannot be drawn (empty, mismatched lengths, nothing finite).
    #[error("cannot plot: {0}")]
    Data(String),
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Backend(String),
}

/// Result alias.
pub type Result<T> = core::result::Result<T, PlotError>;

#[cfg(test)]
mod tests;
