//! The data model of a plot: a [`Figure`] is panels of [`Line`]s, [`Marker`]s and reference lines.
//! Serialised (JSON), it is what a browser front end draws itself (the studio): pairs are arrays, a
//! non-finite value is `null` (a gap), the grey of [`Line::dashed`]`(usize::MAX)` is the colour `-1`.

use serde::Serialize;

fn colour<S: serde::Serializer>(c: &Option<usize>, s: S) -> Result<S::Ok, S::Error> {
    match c {
        Some(usize::MAX) => s.serialize_i64(-1),
        Some(k) => s.serialize_u64(*k as u64),
        None => s.serialize_none(),
    }
}

/// A line (or, with `points`, a scatter) in a panel.
#[derive(Clone, Debug, Serialize)]
pub struct Line {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (non-finite values break the line).
    pub y: Vec<f64>,
    /// Draw markers instead of a line (pole-zero maps).
    pub points: Option<Glyph>,
    /// Dashed (a mirror image, a reference curve).
    pub dashed: bool,
    /// The colour of the line `k` of the palette (default: its own index); `usize::MAX` for grey.
    #[serde(serialize_with = "colour")]
    pub color: Option<usize>,
}

impl Line {
    /// A solid line in its own colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Line {
        Line {
            label: label.into(),
            x,
            y,
            points: None,
            dashed: false,
            color: None,
        }
    }

    /// Markers instead of a line.
    pub fn points(mut self, g: Glyph) -> Line {
        self.points = Some(g);
        self
    }

    /// Dashed, in the colour of palette entry `color` (`usize::MAX`: grey).
    pub fn dashed(mut self, color: usize) -> Line {
        self.dashed = true;
        self.color = Some(color);
        self
    }
}

/// Marker shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Glyph {
    /// A cross (poles).
    Cross,
    /// A circle (zeros).
    Circle,
    /// A filled dot (marked points).
    Dot,
}

/// A labelled point (a crossover, a peak).
#[derive(Clone, Debug, Serialize)]
pub struct Marker {
    /// Text beside the point.
    pub label: String,
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
}

/// One panel.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Panel {
    /// Title above the panel (empty: none).
    pub title: String,
    /// Abscissa label, with its unit.
    pub x_label: String,
    /// Ordinate label, with its unit.
    pub y_label: String,
    /// Logarithmic abscissa.
    pub log_x: bool,
    /// Logarithmic ordinate.
    pub log_y: bool,
    /// The lines.
    pub lines: Vec<Line>,
    /// Labelled points.
    pub markers: Vec<Marker>,
    /// Horizontal reference lines `(y, label)`.
    pub hlines: Vec<(f64, String)>,
    /// Vertical reference lines `(x, label)`.
    pub vlines: Vec<(f64, String)>,
    /// Fixed ranges (else from the data).
    pub x_range: Option<(f64, f64)>,
    /// Fixed ranges (else from the data).
    pub y_range: Option<(f64, f64)>,
    /// Equal scales on both axes (Nyquist, pole–zero map).
    pub equal_aspect: bool,
    /// Abscissa increasing to the left (the coefficient diagram puts `a_0` on the right).
    pub reverse_x: bool,
    /// Integer abscissa ticks only.
    pub integer_x: bool,
    /// Where the legend goes.
    pub legend: LegendAt,
}

/// Legend placement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegendAt {
    /// Upper right (default).
    #[default]
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
    /// The corner whose legend box covers the fewest drawn points (a root map, whose points may lie
    /// anywhere).
    Best,
}

/// A figure: panels stacked vertically.
#[derive(Clone, Debug, Serialize)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Size in pixels.
    pub size: (u32, u32),
}
