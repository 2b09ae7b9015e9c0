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

/// A tick label: 0 for values within rounding of zero on a linear axis (never "-0"; a log axis has no zero,
/// its 1 stays 1), scientific notation outside `[1e-3, 1e5)`, else up to six decimals.
pub(crate) fn tick(v: f64, range: (f64, f64), log: bool) -> String {
    let v = if !log && v.abs() < 1e-9 * (range.1 - range.0).abs() {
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

/// The labelled values of a log axis over `[lo, hi]` with room for `slots` evenly spaced labels: the
/// densest of every integer multiple of the decades, 1-2-5, the decades, every 2nd, 3rd, 5th, 10th ...
/// decade whose closest two labels are at least one slot apart (on a log axis 8 and 9 are far closer than
/// 1 and 2), and at least two values whenever a set has two inside the range (an axis within a decade,
/// such as stability indices from 0.3 to 3, is labelled below 1 too: 0.5, 1, 2). A range narrower than any
/// set (within one multiple) gets its ends.
pub(crate) fn log_ticks(lo: f64, hi: f64, slots: f64) -> Vec<f64> {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if !(lo > 0.0 && hi.is_finite() && hi > lo) {
        return vec![];
    }
    let (e0, e1) = (lo.log10().floor() as i64, hi.log10().ceil() as i64);
    let inside = |x: f64| x >= lo * (1.0 - 1e-9) && x <= hi * (1.0 + 1e-9);
    let set = |mult: &[f64], step: i64| -> Vec<f64> {
        let mut v = Vec::new();
        let mut e = e0.div_euclid(step) * step;
        while e <= e1 {
            for m in mult {
                // m 10^e from its decimal text: 2e-1 is 0.2 exactly as printed
                let x: f64 = format!("{m}e{e}").parse().unwrap_or(f64::NAN);
                if inside(x) {
                    v.push(x);
                }
            }
            e += step;
        }
        v
    };
    let gap = (hi / lo).log10() / slots.max(1.0);
    let fits = |v: &[f64]| v.windows(2).all(|w| (w[1] / w[0]).log10() >= gap * 0.999);
    let all: [f64; 9] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    let mut candidates = vec![set(&all, 1), set(&[1.0, 2.0, 5.0], 1), set(&[1.0, 3.0], 1)];
    for step in [1, 2, 3, 5, 10, 20, 50, 100] {
        candidates.push(set(&[1.0], step));
    }
    // the densest set that fits; if it has fewer than two values, the sparsest with two or more
    match candidates.iter().find(|c| fits(c)) {
        Some(c) if c.len() >= 2 => c.clone(),
        _ => match candidates.iter().rev().find(|c| c.len() >= 2) {
            Some(c) => c.clone(),
            None => vec![lo, hi],
        },
    }
}

/// The grid lines of a log axis: every integer multiple of the decades when there are not too many,
/// else the decades.
pub(crate) fn log_grid(lo: f64, hi: f64) -> Vec<f64> {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    if !(lo > 0.0 && hi.is_finite() && hi > lo) {
        return vec![];
    }
    let decades = (hi / lo).log10();
    // every multiple when at most 12 decades (108 lines), else the decades' own ticks
    if decades <= 12.0 {
        log_ticks(lo, hi, 1e9)
    } else {
        log_ticks(lo, hi, 20.0)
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
