//! The coefficient diagram of the coefficient diagram method (seed 003).

use crate::figure::{Figure, LegendAt, Line, Panel};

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
