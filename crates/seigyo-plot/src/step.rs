//! Time responses: steps with their settling band and marked points; held signals as staircases.

use crate::figure::{Figure, LegendAt, Line, Marker, Panel};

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
        // one label for the band: its two lines are a few pixels apart
        let (hi, lo) = if yss >= 0.0 {
            (yss * (1.0 + b), yss * (1.0 - b))
        } else {
            (yss * (1.0 - b), yss * (1.0 + b))
        };
        hlines.push((
            hi,
            format!(
                "±{} % band",
                crate::style::tick(100.0 * b, (0.0, 100.0), false)
            ),
        ));
        hlines.push((lo, String::new()));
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
