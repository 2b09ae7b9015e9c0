//! Common axes and style: the palette, the embedded font, data ranges and tick labels.

use plotters::prelude::*;

pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

pub(crate) fn register_font() {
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

/// The finite range of values (positive only for a log axis), padded by 5 % (a decade fraction in log).
pub(crate) fn range_of<'a>(vals: impl Iterator<Item = &'a f64>, log: bool) -> Option<(f64, f64)> {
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

/// A tick label: 0 for values within rounding of zero (never "-0"), scientific notation outside
/// `[1e-3, 1e5)`, else up to six decimals.
pub(crate) fn tick(v: f64, range: (f64, f64)) -> String {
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
pub(crate) fn sci(v: f64) -> String {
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
