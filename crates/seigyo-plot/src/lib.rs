//! Plots of seigyo's analyses as SVG and PNG (plotters; DejaVu Sans embedded so that PNG text renders on a
//! machine without fonts). The functions draw data computed by the `seigyo` core and compute no control
//! theory: a [`Figure`] is panels of lines, markers and reference lines; the `*_figure` builders arrange the
//! usual kinds (Bode, Nyquist, step, pole–zero map, coefficient diagram, gain sweep).

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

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

/// A line (or, with `points`, a scatter) in a panel.
#[derive(Clone, Debug)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Glyph {
    /// A cross (poles).
    Cross,
    /// A circle (zeros).
    Circle,
    /// A filled dot (marked points).
    Dot,
}

/// A labelled point (a crossover, a peak).
#[derive(Clone, Debug)]
pub struct Marker {
    /// Text beside the point.
    pub label: String,
    /// Position.
    pub x: f64,
    /// Position.
    pub y: f64,
}

/// One panel.
#[derive(Clone, Debug, Default)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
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
}

/// A figure: panels stacked vertically.
#[derive(Clone, Debug)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Size in pixels.
    pub size: (u32, u32),
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans; registering can only fail on a corrupt font, which this is not.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn backend_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Backend(format!("{e:?}"))
}

/// The finite range of values (positive only for a log axis), padded by 5 % (a decade fraction in log).
fn range_of<'a>(vals: impl Iterator<Item = &'a f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in vals {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    // lo, hi start at +inf, -inf and only take finite values: lo > hi means none was finite
    if lo > hi {
        return None;
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = ((b - a) * 0.02).max(0.05);
        Some((10f64.powf(a - pad), 10f64.powf(b + pad)))
    } else {
        let pad = if hi > lo {
            0.05 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1.0)
        };
        Some((lo - pad, hi + pad))
    }
}

fn check(fig: &Figure) -> Result<()> {
    if fig.panels.is_empty() {
        return Err(PlotError::Data("a figure needs at least one panel".into()));
    }
    if !(fig.size.0 >= 200 && fig.size.1 >= 150 && fig.size.0 <= 8000 && fig.size.1 <= 8000) {
        return Err(PlotError::Data(format!(
            "the size must be between 200x150 and 8000x8000 pixels, got {}x{}",
            fig.size.0, fig.size.1
        )));
    }
    for p in &fig.panels {
        for l in &p.lines {
            if l.x.len() != l.y.len() {
                return Err(PlotError::Data(format!(
                    "the series '{}' has {} x and {} y values",
                    l.label,
                    l.x.len(),
                    l.y.len()
                )));
            }
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(backend_err)?;
    let root = if fig.title.is_empty() {
        root
    } else {
        root.titled(&fig.title, ("sans-serif", 20))
            .map_err(backend_err)?
    };
    let n = fig.panels.len();
    let areas = root.split_evenly((n, 1));
    for (panel, area) in fig.panels.iter().zip(areas) {
        draw_panel(&area, panel)?;
    }
    root.present().map_err(backend_err)?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let xs = p
        .lines
        .iter()
        .flat_map(|l| l.x.iter())
        .chain(p.markers.iter().map(|m| &m.x));
    let ys = p
        .lines
        .iter()
        .flat_map(|l| l.y.iter())
        .chain(p.markers.iter().map(|m| &m.y));
    // a panel is named by its title, else by its axes (an untitled panel is no '' panel)
    let name = if p.title.is_empty() {
        format!("the panel of {} against {}", p.y_label, p.x_label)
    } else {
        format!("the panel '{}'", p.title)
    };
    let none = |axis: &str, label: &str, log: bool| {
        PlotError::Data(format!(
            "{name} has nothing to draw: no finite {}value of {label} ({axis} axis)",
            if log { "positive " } else { "" }
        ))
    };
    let mut xr = p
        .x_range
        .or_else(|| range_of(xs, p.log_x))
        .ok_or_else(|| none("x", &p.x_label, p.log_x))?;
    let mut yr = p
        .y_range
        .or_else(|| range_of(ys.chain(p.hlines.iter().map(|h| &h.0)), p.log_y))
        .ok_or_else(|| none("y", &p.y_label, p.log_y))?;
    if p.reverse_x {
        xr = (-xr.1, -xr.0);
    }
    if p.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let (dx, dy) = (xr.1 - xr.0, yr.1 - yr.0);
        let want = dx / dy * (h as f64 - 60.0) / (w as f64 - 80.0).max(1.0);
        if want > 1.0 {
            let c = 0.5 * (yr.0 + yr.1);
            yr = (c - 0.5 * dy * want, c + 0.5 * dy * want);
        } else {
            let c = 0.5 * (xr.0 + xr.1);
            xr = (c - 0.5 * dx / want, c + 0.5 * dx / want);
        }
    }
    // values far outside the panel are clamped (the drawing clips them; pixel coordinates must stay within
    // the backend's integers)
    fn clamp(v: f64, (a, b): (f64, f64), log: bool) -> f64 {
        let (lo, hi) = if log {
            let r = (b / a).powi(2);
            (a / r, b * r)
        } else {
            let sp = b - a;
            (a - 2.0 * sp, b + 2.0 * sp)
        };
        v.clamp(lo, hi)
    }
    let xr_data = if p.reverse_x { (-xr.1, -xr.0) } else { xr };
    let mut cb = ChartBuilder::on(area);
    cb.margin(12).x_label_area_size(42).y_label_area_size(64);
    if !p.title.is_empty() {
        cb.caption(&p.title, ("sans-serif", 16));
    }
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let xfmt = |v: &f64| {
                let v = if p.reverse_x { -*v } else { *v };
                if p.integer_x {
                    if (v - v.round()).abs() < 1e-6 {
                        format!("{}", v.round() as i64)
                    } else {
                        String::new()
                    }
                } else {
                    tick(v, xr)
                }
            };
            let yfmt = |v: &f64| tick(*v, yr);
            chart
                .configure_mesh()
                .x_label_formatter(&xfmt)
                .y_label_formatter(&yfmt)
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(backend_err)?;
            let grey = RGBColor(120, 120, 120);
            for (y, label) in &p.hlines {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(xr.0, *y), (xr.1, *y)],
                        6,
                        4,
                        grey.stroke_width(1),
                    ))
                    .map_err(backend_err)?;
                if !label.is_empty() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            label.clone(),
                            (xr.0, *y),
                            ("sans-serif", 12).into_font().color(&grey),
                        )))
                        .map_err(backend_err)?;
                }
            }
            for (k, (x, label)) in p.vlines.iter().enumerate() {
                let x = &if p.reverse_x { -*x } else { *x };
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(*x, yr.0), (*x, yr.1)],
                        6,
                        4,
                        grey.stroke_width(1),
                    ))
                    .map_err(backend_err)?;
                if !label.is_empty() {
                    // staggered so that neighbouring lines' labels do not overlap
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((*x, yr.1))
                                + Text::new(
                                    label.clone(),
                                    (4, 2 + 14 * (k as i32 % 3)),
                                    ("sans-serif", 12).into_font().color(&grey),
                                ),
                        ))
                        .map_err(backend_err)?;
                }
            }
            let mut legend = false;
            for (k, l) in p.lines.iter().enumerate() {
                let color = match l.color {
                    Some(usize::MAX) => RGBColor(150, 150, 150),
                    Some(c) => PALETTE[c % PALETTE.len()],
                    None => PALETTE[k % PALETTE.len()],
                };
                // split at non-finite values (and at non-positive ones on log axes)
                let ok = |x: f64, y: f64| {
                    x.is_finite() && y.is_finite() && (!p.log_x || x > 0.0) && (!p.log_y || y > 0.0)
                };
                let ann = match l.points {
                    Some(g) => {
                        let pts: Vec<(f64, f64)> =
                            l.x.iter()
                                .zip(&l.y)
                                .filter(|(x, y)| ok(**x, **y))
                                .map(|(x, y)| {
                                    let xc = clamp(*x, xr_data, p.log_x);
                                    (if p.reverse_x { -xc } else { xc }, clamp(*y, yr, p.log_y))
                                })
                                .collect();
                        match g {
                            Glyph::Cross => chart
                                .draw_series(
                                    pts.iter()
                                        .map(|pt| Cross::new(*pt, 5, color.stroke_width(2))),
                                )
                                .map_err(backend_err)?,
                            Glyph::Circle => chart
                                .draw_series(
                                    pts.iter()
                                        .map(|pt| Circle::new(*pt, 5, color.stroke_width(2))),
                                )
                                .map_err(backend_err)?,
                            Glyph::Dot => chart
                                .draw_series(
                                    pts.iter().map(|pt| Circle::new(*pt, 4, color.filled())),
                                )
                                .map_err(backend_err)?,
                        }
                    }
                    None => {
                        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
                        let mut last_clipped = false;
                        for (x, y) in l.x.iter().zip(&l.y) {
                            if ok(*x, *y) {
                                let xc = clamp(*x, xr_data, p.log_x);
                                let clipped = xc != *x;
                                let x = if p.reverse_x { -xc } else { xc };
                                let yc = clamp(*y, yr, p.log_y);
                                let clipped = clipped || yc != *y;
                                // two clamped points in a row are not joined along the edge
                                if clipped && last_clipped {
                                    runs.push(Vec::new());
                                }
                                last_clipped = clipped;
                                runs.last_mut().expect("one run").push((x, yc));
                            } else if !runs.last().expect("one run").is_empty() {
                                runs.push(Vec::new());
                            }
                        }
                        let mut a = None;
                        for r in runs.into_iter().filter(|r| !r.is_empty()) {
                            a = Some(if l.dashed {
                                chart
                                    .draw_series(DashedLineSeries::new(
                                        r,
                                        8,
                                        5,
                                        color.stroke_width(2),
                                    ))
                                    .map_err(backend_err)?
                            } else {
                                chart
                                    .draw_series(LineSeries::new(r, color.stroke_width(2)))
                                    .map_err(backend_err)?
                            });
                        }
                        match a {
                            Some(a) => a,
                            None => continue,
                        }
                    }
                };
                if !l.label.is_empty() {
                    legend = true;
                    ann.label(l.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                }
            }
            for m in &p.markers {
                if m.x.is_finite() && m.y.is_finite() {
                    let xm = clamp(m.x, xr_data, p.log_x);
                    let x = if p.reverse_x { -xm } else { xm };
                    let y = clamp(m.y, yr, p.log_y);
                    let label = m.label.clone();
                    // where the point sits in the panel (0..1), so that its label stays inside
                    let frac = |v: f64, r: (f64, f64), log: bool| {
                        let (v, a, b) = if log {
                            (v.log10(), r.0.log10(), r.1.log10())
                        } else {
                            (v, r.0, r.1)
                        };
                        if b > a { (v - a) / (b - a) } else { 0.5 }
                    };
                    let fx = frac(xm, xr_data, p.log_x);
                    let fx = if p.reverse_x { 1.0 - fx } else { fx };
                    let fy = frac(y, yr, p.log_y);
                    // DejaVu Sans at 12 px: about 6.6 px per character
                    let width = (6.6 * label.chars().count() as f64) as i32;
                    let dx = if fx > 0.7 { -6 - width } else { 6 };
                    let dy = if fy > 0.9 { 6 } else { -16 };
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((x, y))
                                + Circle::new((0, 0), 4, BLACK.filled())
                                + Text::new(label, (dx, dy), ("sans-serif", 12).into_font()),
                        ))
                        .map_err(backend_err)?;
                }
            }
            if legend {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(180, 180, 180))
                    .label_font(("sans-serif", 13))
                    .position(match p.legend {
                        LegendAt::UpperRight => SeriesLabelPosition::UpperRight,
                        LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
                        LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
                        LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
                    })
                    .draw()
                    .map_err(backend_err)?;
            }
        }};
    }
    match (p.log_x, p.log_y) {
        (true, true) => body!(
            cb.build_cartesian_2d((xr.0..xr.1).log_scale(), (yr.0..yr.1).log_scale())
                .map_err(backend_err)?
        ),
        (true, false) => body!(
            cb.build_cartesian_2d((xr.0..xr.1).log_scale(), yr.0..yr.1)
                .map_err(backend_err)?
        ),
        (false, true) => body!(
            cb.build_cartesian_2d(xr.0..xr.1, (yr.0..yr.1).log_scale())
                .map_err(backend_err)?
        ),
        (false, false) => body!(
            cb.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(backend_err)?
        ),
    }
    Ok(())
}

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String> {
    check(fig)?;
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, fig.size).into_drawing_area();
        draw(root, fig)?;
    }
    Ok(s)
}

/// The figure as a PNG image (RGB, 8 bit).
pub fn render_png(fig: &Figure) -> Result<Vec<u8>> {
    check(fig)?;
    register_font();
    let (w, h) = fig.size;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(root, fig)?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(backend_err)?;
        wr.write_image_data(&buf).map_err(backend_err)?;
    }
    Ok(out)
}

// -------------------------------------------------------------------------------------------------------
// The usual kinds
// -------------------------------------------------------------------------------------------------------

/// One frequency response for [`bode_figure`]: magnitude in dB and unwrapped phase in degrees.
#[derive(Clone, Debug)]
pub struct BodeSeries {
    /// Legend.
    pub label: String,
    /// Frequencies (rad/s, or Hz when the figure says so).
    pub w: Vec<f64>,
    /// Magnitude (dB).
    pub mag_db: Vec<f64>,
    /// Phase (deg).
    pub phase_deg: Vec<f64>,
}

/// Margins to mark on a Bode plot: `(frequency, label)` on the magnitude (gain crossover) and the phase
/// (phase crossover) panels.
#[derive(Clone, Debug, Default)]
pub struct BodeMarks {
    /// Gain crossovers: `(w, phase_deg_there, label)`.
    pub gain_crossovers: Vec<(f64, f64, String)>,
    /// Phase crossovers: `(w, mag_db_there, label)`.
    pub phase_crossovers: Vec<(f64, f64, String)>,
}

/// Bode plot: magnitude (dB) over phase (deg), frequency in rad/s or Hz (labelled so), margins marked.
pub fn bode_figure(title: &str, series: &[BodeSeries], hz: bool, marks: &BodeMarks) -> Figure {
    let unit = if hz {
        "frequency (Hz)"
    } else {
        "frequency (rad/s)"
    };
    let mag = Panel {
        title: String::new(),
        x_label: unit.into(),
        y_label: "magnitude (dB)".into(),
        log_x: true,
        lines: series
            .iter()
            .map(|s| Line::new(s.label.clone(), s.w.clone(), s.mag_db.clone()))
            .collect(),
        hlines: vec![(0.0, "0 dB".into())],
        markers: marks
            .gain_crossovers
            .iter()
            .map(|(w, _, l)| Marker {
                label: l.clone(),
                x: *w,
                y: 0.0,
            })
            .collect(),
        ..Panel::default()
    };
    let phase = Panel {
        x_label: unit.into(),
        y_label: "phase (deg)".into(),
        log_x: true,
        lines: series
            .iter()
            .map(|s| Line::new(String::new(), s.w.clone(), s.phase_deg.clone()))
            .collect(),
        hlines: vec![(-180.0, "-180 deg".into())],
        markers: marks
            .gain_crossovers
            .iter()
            .map(|(w, ph, l)| Marker {
                label: l.clone(),
                x: *w,
                y: *ph,
            })
            .chain(marks.phase_crossovers.iter().map(|(w, _, l)| Marker {
                label: l.clone(),
                x: *w,
                y: -180.0,
            }))
            .collect(),
        ..Panel::default()
    };
    Figure {
        title: title.into(),
        panels: vec![mag, phase],
        size: (900, 700),
    }
}

/// Nyquist plot: `L(jw)` for the given frequencies and its mirror image, the `-1` point, the unit circle.
pub fn nyquist_figure(title: &str, series: &[(String, Vec<f64>, Vec<f64>)]) -> Figure {
    let mut lines: Vec<Line> = Vec::new();
    for (k, (label, re, im)) in series.iter().enumerate() {
        lines.push(Line::new(format!("{label} (w > 0)"), re.clone(), im.clone()).dashed(k));
        lines.last_mut().expect("pushed").dashed = false;
        lines.push(
            Line::new(
                format!("{label} (w < 0)"),
                re.clone(),
                im.iter().map(|v| -v).collect(),
            )
            .dashed(k),
        );
    }
    let t: Vec<f64> = (0..=180)
        .map(|k| k as f64 * std::f64::consts::PI / 90.0)
        .collect();
    lines.push(
        Line::new(
            "unit circle",
            t.iter().map(|a| a.cos()).collect(),
            t.iter().map(|a| a.sin()).collect(),
        )
        .dashed(usize::MAX),
    );
    Figure {
        title: title.into(),
        panels: vec![Panel {
            x_label: "real part".into(),
            y_label: "imaginary part".into(),
            lines,
            markers: vec![Marker {
                label: "-1".into(),
                x: -1.0,
                y: 0.0,
            }],
            equal_aspect: true,
            ..Panel::default()
        }],
        size: (800, 700),
    }
}

/// A tick label: 0 for values within rounding of zero (never "-0"), scientific notation outside
/// `[1e-3, 1e5)`, else up to six decimals.
fn tick(v: f64, range: (f64, f64)) -> String {
    let v = if v.abs() < 1e-9 * (range.1 - range.0).abs() {
        0.0
    } else {
        v
    };
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        sci(v)
    } else {
        let r = (v * 1e6).round() / 1e6;
        format!("{}", if r == 0.0 { 0.0 } else { r })
    }
}

/// `v` in scientific notation with up to three significant digits and no trailing zeros (`1.5e-4`, `2e-4`):
/// ticks a step apart must not print alike.
fn sci(v: f64) -> String {
    let t = format!("{v:.2e}");
    match t.split_once('e') {
        Some((m, e)) => {
            let m = if m.contains('.') {
                m.trim_end_matches('0').trim_end_matches('.')
            } else {
                m
            };
            format!("{m}e{e}")
        }
        None => t,
    }
}

/// A held signal drawn as a staircase: `u[k]` over `[t[k], t[k+1])` (the last sample held for one more
/// interval of the same length).
pub fn stairs(t: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(u.len());
    let mut x = Vec::with_capacity(2 * n);
    let mut y = Vec::with_capacity(2 * n);
    for k in 0..n {
        let t1 = if k + 1 < n {
            t[k + 1]
        } else if n > 1 {
            t[k] + (t[k] - t[k - 1])
        } else {
            t[k]
        };
        x.push(t[k]);
        y.push(u[k]);
        x.push(t1);
        y.push(u[k]);
    }
    (x, y)
}

/// A time response (reference or disturbance steps, overlaid), with the settling band around `final_value`
/// and marked points (rise, peak).
pub fn step_figure(
    title: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
    band: Option<(f64, f64)>,
    markers: Vec<Marker>,
) -> Figure {
    let mut hlines = Vec::new();
    if let Some((yss, b)) = band {
        hlines.push((yss * (1.0 + b), format!("+{:.0} %", 100.0 * b)));
        hlines.push((yss * (1.0 - b), format!("-{:.0} %", 100.0 * b)));
    }
    Figure {
        title: title.into(),
        panels: vec![Panel {
            x_label: "time (s)".into(),
            y_label: "output".into(),
            lines: series
                .iter()
                .map(|(l, t, y)| Line::new(l.clone(), t.clone(), y.clone()))
                .collect(),
            hlines,
            markers,
            legend: LegendAt::LowerRight,
            ..Panel::default()
        }],
        size: (900, 500),
    }
}

/// Pole–zero map (poles as crosses, zeros as circles), the characteristic roots of a delay system included.
pub fn pzmap_figure(title: &str, poles: &[(f64, f64)], zeros: &[(f64, f64)]) -> Figure {
    let mut lines = vec![
        Line::new(
            "poles",
            poles.iter().map(|p| p.0).collect(),
            poles.iter().map(|p| p.1).collect(),
        )
        .points(Glyph::Cross),
    ];
    if !zeros.is_empty() {
        lines.push(
            Line::new(
                "zeros",
                zeros.iter().map(|p| p.0).collect(),
                zeros.iter().map(|p| p.1).collect(),
            )
            .points(Glyph::Circle),
        );
    }
    Figure {
        title: title.into(),
        panels: vec![Panel {
            x_label: "real part (1/s)".into(),
            y_label: "imaginary part (rad/s)".into(),
            lines,
            vlines: vec![(0.0, String::new())],
            ..Panel::default()
        }],
        size: (800, 650),
    }
}

/// The coefficient diagram (seed 003 Fig. 2): `a_i` on a log axis against `i` (decreasing to the right, so
/// that the rightmost segment's slope is `tau = a_1/a_0`), with `gamma_i` and `gamma_i*` (also log) below.
pub fn coefficient_diagram_figure(
    title: &str,
    coeffs_asc: &[f64],
    gamma: &[f64],
    gamma_limit: &[f64],
) -> Figure {
    let i: Vec<f64> = (0..coeffs_asc.len()).map(|k| k as f64).collect();
    let ig: Vec<f64> = (1..=gamma.len()).map(|k| k as f64).collect();
    let a = Panel {
        x_label: "i (power of s)".into(),
        y_label: "a_i".into(),
        log_y: true,
        reverse_x: true,
        integer_x: true,
        legend: LegendAt::LowerRight,
        lines: vec![Line::new(
            "a_i",
            i.clone(),
            coeffs_asc.iter().map(|c| c.abs()).collect(),
        )],
        ..Panel::default()
    };
    let g = Panel {
        x_label: "i".into(),
        y_label: "gamma_i".into(),
        log_y: true,
        reverse_x: true,
        integer_x: true,
        legend: LegendAt::UpperLeft,
        x_range: Some((-0.2, coeffs_asc.len() as f64 - 0.8)),
        lines: vec![
            Line::new("gamma_i", ig.clone(), gamma.to_vec()),
            Line::new("gamma_i* (stability limit)", ig, gamma_limit.to_vec()),
        ],
        ..Panel::default()
    };
    Figure {
        title: title.into(),
        panels: vec![a, g],
        size: (800, 700),
    }
}

/// The pole-placement sweep (seed 000 Fig. 7): `Kp`, `Ki`, `Kd`, `tau_d` against the pole frequency (Hz),
/// one panel each (their scales differ by decades), zero lines, sign changes and asymptotes marked.
pub fn sweep_figure(
    title: &str,
    f_hz: &[f64],
    gains: [&[f64]; 4],
    sign_changes_hz: [&[f64]; 4],
    asymptote_hz: &[f64],
) -> Figure {
    let names = ["Kp", "Ki (1/s)", "Kd (s)", "tau_d (s)"];
    let panels = (0..4)
        .map(|k| {
            // clip the poles of the asymptote: show the central 96 % of the values
            let mut v: Vec<f64> = gains[k].iter().cloned().filter(|x| x.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            let q = |p: f64| {
                v.get(((v.len().max(1) - 1) as f64 * p) as usize)
                    .copied()
                    .unwrap_or(0.0)
            };
            let (lo, hi) = (q(0.02), q(0.98));
            let pad = 0.1 * (hi - lo).abs().max(1e-12);
            Panel {
                x_label: "pole frequency (Hz)".into(),
                y_label: names[k].into(),
                lines: vec![Line::new(names[k], f_hz.to_vec(), gains[k].to_vec())],
                hlines: vec![(0.0, String::new())],
                vlines: sign_changes_hz[k]
                    .iter()
                    .map(|f| (*f, format!("{f:.2} Hz")))
                    .chain(
                        asymptote_hz
                            .iter()
                            .map(|f| (*f, format!("asymptote {f:.2} Hz"))),
                    )
                    .collect(),
                y_range: Some((lo.min(0.0) - pad, hi.max(0.0) + pad)),
                ..Panel::default()
            }
        })
        .collect();
    Figure {
        title: title.into(),
        panels,
        size: (900, 1100),
    }
}

/// Limits against the delay (seed 000 Fig. 8): for each limit a line of frequency (Hz) against delay (s).
pub fn limits_figure(title: &str, delay_s: &[f64], limits: &[(String, Vec<f64>)]) -> Figure {
    Figure {
        title: title.into(),
        panels: vec![Panel {
            x_label: "delay (s)".into(),
            y_label: "pole frequency (Hz)".into(),
            log_y: true,
            lines: limits
                .iter()
                .map(|(l, f)| Line::new(l.clone(), delay_s.to_vec(), f.clone()))
                .collect(),
            ..Panel::default()
        }],
        size: (900, 600),
    }
}

#[cfg(test)]
mod tests;
