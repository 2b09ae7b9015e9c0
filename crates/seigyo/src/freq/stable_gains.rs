//! The stabilising static gains of a loop, from its crossings of the real axis.

use serde::Serialize;

use super::margins::{Margins, margins};
use super::nyquist::nyquist_stability;
use crate::error::Result;
use crate::tf::Tf;

/// The static gains `K` for which `u = -K y` stabilises `G` (seed 002 eq. 12-16: P control of a first-order
/// plant with dead time, `s + a + K e^{-s} = 0`).
#[derive(Clone, Debug, Serialize)]
pub struct StableGains {
    /// The stabilising intervals `(lo, hi)`, increasing; an end is `±inf` (JSON `null`) only when no
    /// boundary exists beyond it (the gain never reaches `-1/G(jw)` there).
    pub intervals: Vec<[f64; 2]>,
    /// Every boundary candidate `K = -1/G(jw)` at the real-axis crossings of `G(jw)` (increasing).
    pub boundaries: Vec<f64>,
    /// Crossings are listed up to these gains: beyond them `|K G(jw)| < 1` on the crossings past the
    /// bound of [`Margins::phase_crossover_bound_rad_s`], so no further boundary exists below them in
    /// magnitude (`None` for a loop with finitely many crossings).
    pub proven_to: [Option<f64>; 2],
    /// Notes.
    pub warnings: Vec<StableGainsWarning>,
}

/// What [`stable_gains`] says about its intervals; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum StableGainsWarning {
    /// Boundaries are proven only within `[lo, hi]` (`None`: unbounded on that side).
    ProvenTo {
        /// The lower end, `None` for `-inf`.
        lo: Option<f64>,
        /// The upper end, `None` for `inf`.
        hi: Option<f64>,
    },
}

impl core::fmt::Display for StableGainsWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StableGainsWarning::ProvenTo { lo, hi } => write!(
                f,
                "boundaries are proven for gains in [{}, {}]; an interval ending there may extend further",
                lo.map_or("-inf".into(), |x| format!("{x:.6}")),
                hi.map_or("inf".into(), |x| format!("{x:.6}"))
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(StableGainsWarning);

/// The stabilising static gains of `g` (strictly proper, or proper). The closed loop `1 + K G` can change
/// stability only where a root crosses the imaginary axis, that is where `K G(jw) = -1`: at
/// `K = 1/|G(jw)|` on the crossings of the negative real axis (the phase crossovers of [`margins`]) and at
/// `K = -1/|G(jw)|` on those of the positive real axis (the phase crossovers of `-G`, including `w = 0`).
/// Between consecutive boundaries the verdict is constant; it is taken at each interval's midpoint by the
/// Nyquist criterion on `K G`. Intervals are merged where a candidate does not change the verdict.
pub fn stable_gains(g: &Tf) -> Result<StableGains> {
    let pos = margins(g)?;
    let neg = margins(&g.neg())?;
    let mut warnings = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    for c in &pos.crossings.phase {
        if c.gain_margin.is_finite() && c.gain_margin > 0.0 {
            b.push(c.gain_margin);
        }
    }
    for c in &neg.crossings.phase {
        if c.gain_margin.is_finite() && c.gain_margin > 0.0 {
            b.push(-c.gain_margin);
        }
    }
    b.sort_by(|x, y| x.total_cmp(y));
    b.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * x.abs().max(y.abs()));
    let bound = |m: &Margins| {
        m.max_gain_beyond_bound
            .filter(|x| *x > 0.0)
            .map(|x| 1.0 / x)
    };
    let proven_to = [bound(&neg).map(|x| -x), bound(&pos)];
    let lo_edge = proven_to[0].unwrap_or(f64::NEG_INFINITY);
    let hi_edge = proven_to[1].unwrap_or(f64::INFINITY);
    b.retain(|&k| k >= lo_edge && k <= hi_edge);
    // with open-loop poles on the imaginary axis, K = 0 is itself a boundary (the roots leave the axis)
    let open = nyquist_stability(g)?;
    if !open.open_loop_imaginary_poles_rad_s.is_empty() && !b.contains(&0.0) {
        b.push(0.0);
        b.sort_by(|x, y| x.total_cmp(y));
    }
    // test points: between consecutive candidates, and outside them (to the proven edges)
    let mut edges = vec![lo_edge];
    edges.extend(b.iter().copied());
    edges.push(hi_edge);
    let mid = |a: f64, c: f64| -> f64 {
        match (a.is_finite(), c.is_finite()) {
            (true, true) => 0.5 * (a + c),
            (false, true) => c - 1.0 - c.abs(),
            (true, false) => a + 1.0 + a.abs(),
            (false, false) => 0.0,
        }
    };
    let mut intervals: Vec<[f64; 2]> = Vec::new();
    for w in edges.windows(2) {
        if !(w[1] > w[0]) {
            continue;
        }
        let k = mid(w[0], w[1]);
        if k == 0.0 {
            // K = 0 is the open loop: stable iff G has no unstable poles
            if open.open_loop_rhp_poles != 0 || !open.open_loop_imaginary_poles_rad_s.is_empty() {
                continue;
            }
        } else {
            let kg = g.mul(&Tf::gain(k)?)?;
            if !nyquist_stability(&kg)?.stable {
                continue;
            }
        }
        match intervals.last_mut() {
            Some(last) if last[1] == w[0] => last[1] = w[1],
            _ => intervals.push([w[0], w[1]]),
        }
    }
    if proven_to.iter().any(|x| x.is_some()) {
        warnings.push(StableGainsWarning::ProvenTo {
            lo: proven_to[0],
            hi: proven_to[1],
        });
    }
    Ok(StableGains {
        intervals,
        boundaries: b,
        proven_to,
        warnings,
    })
}
