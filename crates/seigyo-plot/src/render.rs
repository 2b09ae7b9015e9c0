//! Drawing a [`Figure`] with plotters: the panel layout, lines split at gaps and clamped to the panel,
//! markers, legends; SVG and PNG output.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{Figure, Glyph, LegendAt, Panel};
use crate::style::{PALETTE, range_of, register_font, tick};
use crate::{PlotError, Result};

fn backend_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Backend(format!("{e:?}"))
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
                                match runs.last_mut() {
                                    Some(run) => run.push((x, yc)),
                                    None => runs.push(vec![(x, yc)]),
                                }
                            } else if runs.last().is_some_and(|run| !run.is_empty()) {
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
