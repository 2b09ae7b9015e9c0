//! Root maps: poles and zeros (the characteristic roots of a delay system included).

use crate::figure::{Figure, Glyph, Line, Panel};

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
