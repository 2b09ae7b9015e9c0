//! Sensitivity `S = 1/(1+L)` and complementary sensitivity `T = L/(1+L)`, with their peaks.

use core::f64::consts::PI;

use serde::Serialize;

use super::margins::margins;
use super::nyquist::nyquist_stability;
use super::response::{auto_grid, default_range, grid_between};
use crate::error::{Error, Result};
use crate::roots1d::refine_peak;
use crate::tf::Tf;

/// Sensitivity `S = 1/(1+L)` and complementary sensitivity `T = L/(1+L)`, with their peaks.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    /// `max_w |S(jw)|` (`inf`, JSON `null`, when `1 + L` vanishes on the axis).
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub ms: f64,
    /// Where it peaks (rad/s).
    pub ms_w_rad_s: f64,
    /// `max_w |T(jw)|` (`inf`, JSON `null`, when `1 + L` vanishes on the axis).
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub mt: f64,
    /// Where it peaks (rad/s).
    pub mt_w_rad_s: f64,
    /// `20 log10 Ms`.
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub ms_db: f64,
    /// `20 log10 Mt`.
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub mt_db: f64,
    /// Frequencies of the curves (rad/s).
    pub w_rad_s: Vec<f64>,
    /// `|S(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub s_mag: Vec<f64>,
    /// `|T(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub t_mag: Vec<f64>,
    /// Notes (an unstable loop makes the peaks meaningless as robustness measures).
    pub warnings: Vec<SensitivityWarning>,
}

/// What [`sensitivity`] says about its peaks; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum SensitivityWarning {
    /// Beyond the phase-crossover listing bound the peaks are bounded, not computed.
    BoundedBeyond {
        /// The listing bound (rad/s).
        bound_rad_s: f64,
        /// The bound `1/(1 - max |L|)` of `|S|` there.
        s_bound: f64,
    },
    /// `1 + L(jw) = 0` on the axis: `|S|` and `|T|` are unbounded.
    Unbounded {
        /// Where (rad/s).
        w_rad_s: f64,
    },
    /// The closed loop is unstable.
    Unstable,
}

impl core::fmt::Display for SensitivityWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SensitivityWarning::BoundedBeyond {
                bound_rad_s,
                s_bound,
            } => write!(
                f,
                "beyond {bound_rad_s:.4e} rad/s the peaks are bounded, not computed: |S| <= {s_bound:.6}"
            ),
            SensitivityWarning::Unbounded { w_rad_s } => write!(
                f,
                "1 + L(jw) = 0 at w = {w_rad_s:.6e} rad/s (a closed-loop pole on the imaginary axis): |S| and |T| are unbounded"
            ),
            SensitivityWarning::Unstable => write!(
                f,
                "the closed loop is unstable: Ms and Mt are not robustness margins"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(SensitivityWarning);

/// Sensitivity curves on the automatic grid (or `w` if given) and peaks refined on the exact response.
pub fn sensitivity(l: &Tf, w: Option<&[f64]>) -> Result<Sensitivity> {
    if !l.is_proper() {
        return Err(Error::Unsupported(format!(
            "the loop {l} is improper: sensitivity needs a proper loop"
        )));
    }
    let grid: Vec<f64> = match w {
        Some(w) => w.to_vec(),
        None => auto_grid(l),
    };
    // Peaks are searched on the automatic grid from near DC, whatever grid the curves use.
    let search = {
        let (lo, hi) = default_range(l);
        grid_between(l, lo, hi)
    };
    let s_of = |w: f64| 1.0 / (1.0 + l.eval_jw(w)).norm();
    let t_of = |w: f64| {
        let v = l.eval_jw(w);
        (v / (1.0 + v)).norm()
    };
    let peak = |f: &dyn Fn(f64) -> f64| -> (f64, f64) {
        let vals: Vec<f64> = search.iter().map(|&w| f(w)).collect();
        let (i, _) = vals
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (i, v)| {
                if *v > acc.1 { (i, *v) } else { acc }
            });
        let a = search[i.saturating_sub(1)];
        let b = search[(i + 1).min(search.len() - 1)];
        let (wp, fp) = if b > a {
            refine_peak(f, a, b)
        } else {
            (search[i], vals[i])
        };
        // Also compare with the high-frequency limit (biproper loops).
        if fp >= vals[i] {
            (wp, fp)
        } else {
            (search[i], vals[i])
        }
    };
    let (mut ms_w, mut ms) = peak(&s_of);
    let (mut mt_w, mut mt) = peak(&t_of);
    let mut warnings = Vec::new();
    // |S| and |T| peak where L(jw) passes closest to -1: next to the phase crossovers, which a grid misses
    // when a long delay makes the Nyquist curve spiral. Each listed crossover is refined locally; beyond
    // the listing bound |L| < max_gain_beyond_bound, so |S| <= 1/(1 - that) there.
    if let Ok(m) = margins(l) {
        let tau = l.delays().iter().cloned().fold(0.0, f64::max);
        for pc in m
            .crossings
            .phase
            .iter()
            .filter(|p| p.w_rad_s.is_finite() && p.w_rad_s > 0.0)
        {
            let w = pc.w_rad_s;
            // near the crossover |S| is about 1/|1 - |L||: refine only crossovers that can beat the best
            let lw = 1.0 / pc.gain_margin;
            if 1.0 / (1.0 - lw).abs() < 0.9 * ms && lw / (1.0 - lw).abs() < 0.9 * mt {
                continue;
            }
            let dw = if tau > 0.0 {
                (0.5 * PI / tau).min(0.05 * w)
            } else {
                0.05 * w
            };
            for (f, best_w, best) in [
                (&s_of as &dyn Fn(f64) -> f64, &mut ms_w, &mut ms),
                (&t_of, &mut mt_w, &mut mt),
            ] {
                let (wp, fp) = refine_peak(f, w - dw, w + dw);
                let (wp, fp) = if f(w) > fp { (w, f(w)) } else { (wp, fp) };
                if fp > *best {
                    *best = fp;
                    *best_w = wp;
                }
            }
        }
        if let (Some(bound), Some(g)) = (m.phase_crossover_bound_rad_s, m.max_gain_beyond_bound) {
            if g < 1.0 && 1.0 / (1.0 - g) > ms {
                warnings.push(SensitivityWarning::BoundedBeyond {
                    bound_rad_s: bound,
                    s_bound: 1.0 / (1.0 - g),
                });
            }
        }
    }
    // 1 + L(jw) = 0 to rounding: a closed-loop pole on the axis, |S| is unbounded (not a large number).
    let unbounded = |w: f64| {
        let v = l.eval_jw(w);
        (1.0 + v).norm() <= 1e-12 * (1.0 + v.norm())
    };
    if unbounded(ms_w) || !ms.is_finite() {
        warnings.push(SensitivityWarning::Unbounded { w_rad_s: ms_w });
        ms = f64::INFINITY;
        mt = f64::INFINITY;
        mt_w = ms_w;
    }
    let stab = nyquist_stability(l)?;
    if !stab.stable {
        warnings.push(SensitivityWarning::Unstable);
    }
    Ok(Sensitivity {
        ms,
        ms_w_rad_s: ms_w,
        mt,
        mt_w_rad_s: mt_w,
        ms_db: 20.0 * ms.log10(),
        mt_db: 20.0 * mt.log10(),
        s_mag: grid.iter().map(|&w| s_of(w)).collect(),
        t_mag: grid.iter().map(|&w| t_of(w)).collect(),
        w_rad_s: grid,
        warnings,
    })
}
