//! Root maps: poles and zeros (the characteristic roots of a delay system included).

use crate::figure::{Figure, Glyph, LegendAt, Line, Panel};

/// The ranges of a root map that show every point whole and the imaginary axis: the real parts and 0,
/// the imaginary parts symmetric about 0 (both roots of each conjugate pair), each padded by 12 % (and by
/// half the real span when every root is real), so that no glyph is cut at an edge.
pub fn root_map_ranges(points: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    let fin = points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
    let (lo, hi) = fin
        .clone()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let span = (hi - lo).max(1e-9);
    let im = fin.fold(0.0f64, |m, p| m.max(p.1.abs()));
    let im = if im > 1e-12 * span { im } else { 0.5 * span };
    let pad = 0.12 * span;
    ((lo - pad, hi + pad), (-1.12 * im, 1.12 * im))
}

/// Sets a root map panel's ranges from its point series ([`root_map_ranges`]) and puts its legend where
/// it covers the fewest roots.
pub fn fit_root_map(panel: &mut Panel) {
    let pts: Vec<(f64, f64)> = panel
        .lines
        .iter()
        .flat_map(|l| l.x.iter().copied().zip(l.y.iter().copied()))
        .collect();
    let (x, y) = root_map_ranges(&pts);
    panel.x_range = Some(x);
    panel.y_range = Some(y);
    panel.legend = LegendAt::Best;
}

/// Pole–zero map (poles as crosses, zeros as circles), the characteristic roots of a delay system included;
/// the ranges show every point whole and the imaginary axis ([`fit_root_map`]; call it again after
/// changing the lines).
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
    let mut panel = Panel {
        x_label: "real part (1/s)".into(),
        y_label: "imaginary part (rad/s)".into(),
        lines,
        vlines: vec![(0.0, String::new())],
        hlines: vec![(0.0, String::new())],
        ..Panel::default()
    };
    fit_root_map(&mut panel);
    Figure {
        title: title.into(),
        panels: vec![panel],
        size: (800, 650),
    }
}
