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

/// Font sizes (plotters' units: an SVG shows them at 1/1.24, so 14 is 11.3 px, 15 is 12.1 px): every
/// text of a figure drawn at its own size is at least 11 px.
const TITLE: u32 = 21;
const CAPTION: u32 = 17;
const AXIS: u32 = 16;
const TICK: u32 = 15;
const LEGEND: u32 = 15;
const NOTE: u32 = 14;

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(backend_err)?;
    let root = if fig.title.is_empty() {
        root
    } else {
        root.titled(&fig.title, ("sans-serif", TITLE))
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

/// A text's box in pixels: `(x0, y0, x1, y1)`.
type Rect = (i32, i32, i32, i32);

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

fn inside(a: Rect, area: Rect) -> bool {
    a.0 >= area.0 && a.1 >= area.1 && a.2 <= area.2 && a.3 <= area.3
}

/// The place for a label of size `(w, h)` beside the point `(px, py)`: the first of the candidate offsets
/// (right above, right below, left above, left below, then further out) whose box is inside the plot and
/// clear of the boxes already placed; else the first inside the plot.
fn place_label(px: i32, py: i32, (w, h): (i32, i32), area: Rect, placed: &[Rect]) -> (i32, i32) {
    let right = 7;
    let left = -7 - w;
    let offsets = [
        (right, -h - 5),
        (right, 5),
        (left, -h - 5),
        (left, 5),
        (right, -2 * h - 8),
        (right, h + 8),
        (left, -2 * h - 8),
        (left, h + 8),
        (-w / 2, -2 * h - 10),
        (-w / 2, h + 12),
    ];
    let rect = |(dx, dy): (i32, i32)| (px + dx, py + dy, px + dx + w, py + dy + h);
    offsets
        .iter()
        .find(|o| inside(rect(**o), area) && !placed.iter().any(|p| overlaps(rect(**o), *p)))
        .or_else(|| offsets.iter().find(|o| inside(rect(**o), area)))
        .copied()
        .unwrap_or((right, -h - 5))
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
    // the log axes' labelled values (plotters labels only from the first decade inside the range: an axis
    // from 0.3 to 3 would show 1, 2, 3 and nothing below 1)
    let (aw, ah) = area.dim_in_pixel();
    let x_ticks = crate::style::log_ticks(xr.0, xr.1, (aw as f64 - 100.0) / 70.0);
    let y_ticks = crate::style::log_ticks(yr.0, yr.1, (ah as f64 - 90.0) / 30.0);
    let x_grid = crate::style::log_grid(xr.0, xr.1);
    let y_grid = crate::style::log_grid(yr.0, yr.1);
    let mut cb = ChartBuilder::on(area);
    cb.margin(12).x_label_area_size(48).y_label_area_size(74);
    if !p.title.is_empty() {
        cb.caption(&p.title, ("sans-serif", CAPTION));
    }
    let note_font = ("sans-serif", NOTE).into_font();
    let size_of = |t: &str| -> (i32, i32) {
        area.estimate_text_size(t, &TextStyle::from(note_font.clone()))
            .map(|(w, h)| (w as i32, h as i32))
            .unwrap_or((
                (0.62 * NOTE as f64 * t.chars().count() as f64) as i32,
                NOTE as i32,
            ))
    };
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
                    tick(v, xr, p.log_x)
                }
            };
            let yfmt = |v: &f64| tick(*v, yr, p.log_y);
            chart
                .configure_mesh()
                .x_label_formatter(&xfmt)
                .y_label_formatter(&yfmt)
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style(("sans-serif", TICK))
                .axis_desc_style(("sans-serif", AXIS))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(backend_err)?;
            let (pxr, pyr) = chart.plotting_area().get_pixel_range();
            let plot_rect: Rect = (pxr.start, pyr.start, pxr.end, pyr.end);
            let mut placed: Vec<Rect> = Vec::new();
            let grey = RGBColor(120, 120, 120);
            // the band of a step (+2 %, -2 %) is two lines a few pixels apart: a label that would sit on
            // another is left out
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
                    let (px, py) = chart.backend_coord(&(xr.0, *y));
                    let (w, h) = size_of(label);
                    let r = (px + 3, py + 2, px + 3 + w, py + 2 + h);
                    if placed.iter().any(|q| overlaps(r, *q)) || !inside(r, plot_rect) {
                        continue;
                    }
                    placed.push(r);
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((xr.0, *y))
                                + Text::new(label.clone(), (3, 2), note_font.clone().color(&grey)),
                        ))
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
                    let (px, py) = chart.backend_coord(&(*x, yr.1));
                    let (w, h) = size_of(label);
                    let mut row = k as i32 % 3;
                    let rect = |row: i32| {
                        let dy = 2 + (h + 2) * row;
                        // near the right edge, the label goes left of its line
                        let dx = if px + 4 + w > plot_rect.2 { -4 - w } else { 4 };
                        (dx, dy, (px + dx, py + dy, px + dx + w, py + dy + h))
                    };
                    for r in 0..6 {
                        if !placed.iter().any(|q| overlaps(rect(r).2, *q)) {
                            row = r;
                            break;
                        }
                    }
                    let (dx, dy, r) = rect(row);
                    placed.push(r);
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((*x, yr.1))
                                + Text::new(label.clone(), (dx, dy), note_font.clone().color(&grey)),
                        ))
                        .map_err(backend_err)?;
                }
            }
            let mut legend = false;
            let mut drawn: Vec<(i32, i32)> = Vec::new();
            let mut labels: Vec<String> = Vec::new();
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
                        drawn.extend(pts.iter().map(|pt| chart.backend_coord(pt)));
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
                            drawn.extend(r.iter().map(|pt| chart.backend_coord(pt)));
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
                    labels.push(l.label.clone());
                    ann.label(l.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                }
            }
            // the legend's corner (`Best`: the one covering the fewest drawn points) and its box, kept
            // clear of the markers' labels
            let legend_font = ("sans-serif", LEGEND).into_font();
            let (lw, lh) = labels.iter().fold((0i32, 0i32), |(w, h), t| {
                let (tw, th) = area
                    .estimate_text_size(t, &TextStyle::from(legend_font.clone()))
                    .map(|(a, b)| (a as i32, b as i32))
                    .unwrap_or((9 * t.chars().count() as i32, 15));
                (w.max(tw + 40), h + th + 8)
            });
            let corner_rect = |at: LegendAt| -> Rect {
                let (l, t, r, b) = plot_rect;
                let (w, h) = (lw + 10, lh + 10);
                match at {
                    LegendAt::UpperLeft => (l, t, l + w, t + h),
                    LegendAt::LowerRight => (r - w, b - h, r, b),
                    LegendAt::LowerLeft => (l, b - h, l + w, b),
                    LegendAt::UpperRight | LegendAt::Best => (r - w, t, r, t + h),
                }
            };
            let at = match p.legend {
                LegendAt::Best => [
                    LegendAt::UpperRight,
                    LegendAt::UpperLeft,
                    LegendAt::LowerRight,
                    LegendAt::LowerLeft,
                ]
                .into_iter()
                .min_by_key(|c| {
                    let r = corner_rect(*c);
                    drawn
                        .iter()
                        .filter(|(x, y)| *x >= r.0 - 6 && *x <= r.2 + 6 && *y >= r.1 - 6 && *y <= r.3 + 6)
                        .count()
                })
                .unwrap_or(LegendAt::UpperRight),
                other => other,
            };
            if legend {
                placed.push(corner_rect(at));
            }
            for m in &p.markers {
                if m.x.is_finite() && m.y.is_finite() {
                    let xm = clamp(m.x, xr_data, p.log_x);
                    let x = if p.reverse_x { -xm } else { xm };
                    let y = clamp(m.y, yr, p.log_y);
                    let label = m.label.clone();
                    let (px, py) = chart.backend_coord(&(x, y));
                    placed.push((px - 4, py - 4, px + 4, py + 4));
                    let (w, h) = size_of(&label);
                    let (dx, dy) = place_label(px, py, (w, h), plot_rect, &placed);
                    placed.push((px + dx, py + dy, px + dx + w, py + dy + h));
                    chart
                        .draw_series(std::iter::once(
                            EmptyElement::at((x, y))
                                + Circle::new((0, 0), 4, BLACK.filled())
                                + Text::new(label, (dx, dy), note_font.clone()),
                        ))
                        .map_err(backend_err)?;
                }
            }
            if legend {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(180, 180, 180))
                    .label_font(legend_font)
                    .position(match at {
                        LegendAt::UpperRight | LegendAt::Best => SeriesLabelPosition::UpperRight,
                        LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
                        LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
                        LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
                    })
                    .draw()
                    .map_err(backend_err)?;
            }
        }};
    }
    use plotters::coord::combinators::BindKeyPoints;
    match (p.log_x, p.log_y) {
        (true, true) => body!(
            cb.build_cartesian_2d(
                (xr.0..xr.1)
                    .log_scale()
                    .with_key_points(x_ticks)
                    .with_light_points(x_grid),
                (yr.0..yr.1)
                    .log_scale()
                    .with_key_points(y_ticks)
                    .with_light_points(y_grid)
            )
            .map_err(backend_err)?
        ),
        (true, false) => body!(
            cb.build_cartesian_2d(
                (xr.0..xr.1)
                    .log_scale()
                    .with_key_points(x_ticks)
                    .with_light_points(x_grid),
                yr.0..yr.1
            )
            .map_err(backend_err)?
        ),
        (false, true) => body!(
            cb.build_cartesian_2d(
                xr.0..xr.1,
                (yr.0..yr.1)
                    .log_scale()
                    .with_key_points(y_ticks)
                    .with_light_points(y_grid)
            )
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
