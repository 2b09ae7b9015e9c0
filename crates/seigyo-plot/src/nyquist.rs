//! Nyquist plots: the curve, its mirror image, the unit circle and the `-1` point.

use crate::figure::{Figure, Line, Marker, Panel};

/// Nyquist plot: `L(jw)` for the given frequencies and its mirror image, the `-1` point, the unit circle.
pub fn nyquist_figure(title: &str, series: &[(String, Vec<f64>, Vec<f64>)]) -> Figure {
    let mut lines: Vec<Line> = Vec::new();
    for (k, (label, re, im)) in series.iter().enumerate() {
        // solid, in the colour of series k (`dashed(k)` sets the colour; its mirror image is dashed)
        let mut positive = Line::new(format!("{label} (w > 0)"), re.clone(), im.clone()).dashed(k);
        positive.dashed = false;
        lines.push(positive);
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

/// Nyquist plot of measured data (an FRD) with models over it: the data at the measured lines
/// (`w > 0` only: no mirror image is drawn for data) as dots joined by a line in colour 0, each model
/// as in [`nyquist_figure`] in the next colours, the `-1` point and the unit circle.
pub fn nyquist_data_figure(
    title: &str,
    data: &(String, Vec<f64>, Vec<f64>),
    models: &[(String, Vec<f64>, Vec<f64>)],
) -> Figure {
    let mut fig = nyquist_figure(title, models);
    let panel = &mut fig.panels[0];
    for l in panel.lines.iter_mut() {
        if let Some(c) = l.color.as_mut().filter(|c| **c != usize::MAX) {
            *c += 1;
        }
    }
    let mut lines = crate::bode::data_lines(&format!("{} (w > 0)", data.0), &data.1, &data.2);
    lines.append(&mut panel.lines);
    panel.lines = lines;
    fig
}
