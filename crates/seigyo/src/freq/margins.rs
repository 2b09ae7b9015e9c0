//! Gain, phase and delay margins: every crossing, exact for loops rational apart from one delay (polynomial
//! roots and bounded isolation on the factored response), sampled otherwise.

use core::f64::consts::PI;

use serde::Serialize;

use super::factored::{Checked, Factored};
use super::nyquist::{NyquistStability, nyquist_stability_with};
use super::response::{default_range, grid_between, logspace, unwrap_phase};
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;
use crate::roots1d::{bisect, march, zeros_bounded};
use crate::tf::Tf;

/// A gain crossover `|L(jw)| = 1` and its phase margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GainCrossing {
    /// Frequency (rad/s).
    pub w_rad_s: f64,
    /// `180° + arg L(jw)`, wrapped into `(-180°, 180°]`.
    pub phase_margin_deg: f64,
    /// Extra delay that makes this crossover reach `-180°`: `PM_rad / w` with `PM` taken in `[0°, 360°)`.
    pub delay_margin_s: f64,
}

/// A phase crossover `arg L(jw) = -180° (mod 360°)` and its gain margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseCrossing {
    /// Frequency (rad/s).
    pub w_rad_s: f64,
    /// `1/|L(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub gain_margin: f64,
}

/// Every crossing, as MATLAB's `allmargin` lists them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossings {
    /// Gain crossovers, increasing frequency.
    pub gain: Vec<GainCrossing>,
    /// Phase crossovers below [`Margins::phase_crossover_bound_rad_s`], increasing frequency.
    pub phase: Vec<PhaseCrossing>,
}

/// Gain, phase and delay margins of a loop `L(s)` under unity negative feedback.
#[derive(Clone, Debug, Serialize)]
pub struct Margins {
    /// The gain margin closest to 0 dB (ratio), `None` (`inf`) with no phase crossover.
    pub gain_margin: Option<f64>,
    /// The same in dB.
    pub gain_margin_db: Option<f64>,
    /// Its phase crossover frequency (rad/s).
    pub phase_crossover_rad_s: Option<f64>,
    /// The phase margin smallest in magnitude (degrees), `None` with no gain crossover.
    pub phase_margin_deg: Option<f64>,
    /// Its gain crossover frequency (rad/s).
    pub gain_crossover_rad_s: Option<f64>,
    /// The smallest delay margin over the gain crossovers (s); 0 when the closed loop is unstable, `None`
    /// (`inf`) with no gain crossover.
    pub delay_margin_s: Option<f64>,
    /// Closed-loop stability by the Nyquist criterion.
    pub closed_loop_stable: bool,
    /// Every crossing found.
    pub crossings: Crossings,
    /// Phase crossovers are listed up to this frequency (rad/s); a loop with dead time has infinitely many.
    pub phase_crossover_bound_rad_s: Option<f64>,
    /// Largest `|L(jw)|` seen beyond the bound (sampled up to 1000× the bound, and the limit `w -> inf`):
    /// every phase crossover there has a gain margin of at least its inverse.
    pub max_gain_beyond_bound: Option<f64>,
    /// The Nyquist details.
    pub nyquist: NyquistStability,
    /// How the crossings were found: `"exact"` (polynomial roots and a phase bound) or `"sampled"`.
    pub method: &'static str,
    /// Anything the user should know about these numbers.
    pub warnings: Vec<MarginWarning>,
}

/// What [`margins`] says about its numbers; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum MarginWarning {
    /// The crossings were found by sampling (several or internal delays).
    Sampled {
        /// The grid's upper end (rad/s).
        bound_rad_s: f64,
    },
    /// Some crossings are determined only loosely by the loop's coefficients.
    IllConditioned {
        /// How many crossings.
        count: usize,
        /// The worst one (rad/s).
        w_rad_s: f64,
        /// Its relative sensitivity to rounding-level perturbations of the coefficients.
        relative: f64,
    },
    /// `|L(jw)| = 1` at every frequency: no isolated gain crossover.
    AllPass,
    /// The gain-crossover search ran out of its evaluation budget.
    GainBudget,
    /// Phase crossovers are listed only up to a frequency below the search bound.
    PhaseListedTo {
        /// The last frequency listed (rad/s).
        listed_to_rad_s: f64,
        /// How many are listed.
        count: usize,
        /// The search bound not reached (rad/s).
        bound_rad_s: f64,
    },
    /// The closed loop is not stable, for the reason the Nyquist criterion gives
    /// ([`NyquistStability::reason`]).
    NotStable {
        /// The Nyquist criterion's reason.
        reason: String,
    },
    /// The closed loop is unstable with this many right-half-plane poles.
    Unstable {
        /// Closed-loop right-half-plane poles.
        rhp_poles: i64,
    },
}

impl core::fmt::Display for MarginWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            MarginWarning::Sampled { bound_rad_s } => write!(
                f,
                "crossings found by sampling the exact response on a fine grid up to {bound_rad_s:.4e} rad/s (the loop has several or internal delays); a crossing narrower than the grid could be missed"
            ),
            MarginWarning::IllConditioned {
                count,
                w_rad_s,
                relative,
            } => write!(
                f,
                "{count} crossing(s) are ill-conditioned: the loop's coefficients determine them only loosely (at {w_rad_s:.6e} rad/s to a relative {relative:.1e}; roots clustered near the axis or coefficients that cancel)"
            ),
            MarginWarning::AllPass => write!(
                f,
                "|L(jw)| = 1 at every frequency (an all-pass loop): no isolated gain crossover"
            ),
            MarginWarning::GainBudget => write!(
                f,
                "the gain-crossover search ran out of its evaluation budget (|L(jw)| stays near 1 over a wide band): tangential crossings may be missed"
            ),
            MarginWarning::PhaseListedTo {
                listed_to_rad_s,
                count,
                bound_rad_s,
            } => write!(
                f,
                "phase crossovers are listed up to {listed_to_rad_s:.6e} rad/s only ({count} of them; the dead time makes them dense and the search bound {bound_rad_s:.4e} rad/s was not reached): the gain margin is the best of those"
            ),
            MarginWarning::NotStable { reason } => f.write_str(reason),
            MarginWarning::Unstable { rhp_poles } => write!(
                f,
                "the closed loop is unstable ({rhp_poles} right-half-plane poles): margins describe an unstable loop"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(MarginWarning);

/// Margins of the loop `l` (see [`Margins`]). Needs a proper loop.
///
/// For a loop rational apart from one delay, `L = k N/D exp(-T s)`, the crossings are exact: gain
/// crossovers are the positive roots `x = w^2` of `N(s)N(-s) - D(s)D(-s)` (a polynomial in `s^2`); phase
/// crossovers solve `phi(w) = pi (mod 2 pi)` for the continuous phase of [`Factored::phase`], isolated on
/// intervals where a bound of `|phi'|` excludes or brackets each level, then bisected. Other loops (several
/// or internal delays) are sampled on a fine grid and refined by bisection; the result says so.
pub fn margins(l: &Tf) -> Result<Margins> {
    if !l.is_proper() {
        return Err(Error::Unsupported(format!(
            "the loop {l} is improper (more zeros than poles): margins need a proper loop"
        )));
    }
    if l.num().is_zero() {
        return Err(Error::Unsupported(
            "the loop gain is zero: no margins".into(),
        ));
    }
    let factored = Factored::new(l)?;
    let nyq = nyquist_stability_with(l, factored.as_ref())?;
    let mut warnings = Vec::new();
    let (gain_w, phase_w, bound, method) = match factored {
        Some(fac) => {
            let (n, d, _) = l
                .as_rational_delay()
                .ok_or_else(|| Error::Numerical("factoring".into()))?;
            let chk = Checked::new(&fac, n, d);
            let gw = gain_crossovers(n, d, &fac, &chk, &mut warnings)?;
            let (pw, bound) = phase_crossovers_exact(l, &fac, &chk, &gw, &mut warnings)?;
            (gw, pw, bound, "exact")
        }
        None => {
            let (gw, pw, bound) = crossings_sampled(l)?;
            warnings.push(MarginWarning::Sampled { bound_rad_s: bound });
            (gw, pw, Some(bound), "sampled")
        }
    };
    // Final polish on the model's own polynomials (Horner): the factored form keeps the search independent
    // of coefficient spreads, but a cluster of poles (an 8-fold pole) is resolved by the roots only to its
    // conditioning (3e-4 in the response of (0.01 s + 1)^8 near its crossover), while Horner is accurate
    // there. A crossing moves only where the sign change is found within a bracket too narrow to hold
    // another crossing (1e-3 relative, and a fifth of a delay period).
    let tau = l.delays().iter().cloned().fold(0.0, f64::max);
    let polish = |w: f64, f: &dyn Fn(f64) -> f64| -> f64 {
        if !(w.is_finite() && w > 0.0) {
            return w;
        }
        let mut half = 1e-3 * w;
        if tau > 0.0 {
            half = half.min(0.2 / tau);
        }
        let (a, b) = (w - half, w + half);
        let (fa, fb) = (f(a), f(b));
        if fa.is_finite() && fb.is_finite() && (fa < 0.0) != (fb < 0.0) {
            bisect(f, a, b)
        } else {
            w
        }
    };
    let mut gain_w: Vec<f64> = gain_w
        .iter()
        .map(|&w| polish(w, &|x: f64| l.eval_jw(x).norm().ln()))
        .collect();
    sort_dedup(&mut gain_w);
    let mut phase_w: Vec<f64> = phase_w
        .iter()
        .map(|&w| {
            polish(w, &|x: f64| {
                let v = l.eval_jw(x);
                if v.re < 0.0 {
                    v.im / v.norm()
                } else {
                    f64::NAN
                }
            })
        })
        .collect();
    phase_w.sort_by(f64::total_cmp);
    phase_w.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(1e-300));
    if method == "exact" {
        if let Some((n, d, _)) = l.as_rational_delay() {
            ill_conditioned(l, n, d, &gain_w, &phase_w, &mut warnings);
        }
    }
    let phase_at = |w: f64| -> f64 { l.eval_jw(w).arg() };
    let gain: Vec<GainCrossing> = gain_w
        .iter()
        .map(|&w| {
            let ph = phase_at(w).to_degrees();
            let mut pm = ph + 180.0;
            pm = pm - 360.0 * ((pm + 180.0) / 360.0).floor();
            if pm <= -180.0 {
                pm += 360.0;
            }
            let pm_pos = if pm < 0.0 { pm + 360.0 } else { pm };
            let dm = if w > 0.0 {
                pm_pos.to_radians() / w
            } else {
                f64::INFINITY
            };
            GainCrossing {
                w_rad_s: w,
                phase_margin_deg: pm,
                delay_margin_s: dm,
            }
        })
        .collect();
    let phase: Vec<PhaseCrossing> = phase_w
        .iter()
        .map(|&w| PhaseCrossing {
            w_rad_s: w,
            gain_margin: if w.is_infinite() {
                // |L(j inf)| = |k|, the high-frequency gain of a biproper rational loop
                let d0 = &l.den().terms()[0].1;
                let lead: f64 = l
                    .num()
                    .terms()
                    .iter()
                    .filter(|(_, p)| p.degree() == d0.degree())
                    .map(|(_, p)| p.leading())
                    .sum();
                (d0.leading() / lead).abs()
            } else {
                1.0 / l.eval_jw(w).norm()
            },
        })
        .collect();
    let head_gm = phase
        .iter()
        .filter(|p| p.gain_margin.is_finite())
        .min_by(|a, b| {
            a.gain_margin
                .ln()
                .abs()
                .total_cmp(&b.gain_margin.ln().abs())
        });
    let head_pm = gain.iter().min_by(|a, b| {
        a.phase_margin_deg
            .abs()
            .total_cmp(&b.phase_margin_deg.abs())
    });
    let dm = if gain.is_empty() {
        None
    } else if !nyq.stable {
        Some(0.0)
    } else {
        gain.iter()
            .map(|g| g.delay_margin_s)
            .filter(|d| d.is_finite())
            .reduce(f64::min)
    };
    let max_beyond = bound.map(|b| {
        let mut m: f64 = 0.0;
        for w in logspace(b, b * 1e3, 31) {
            m = m.max(l.eval_jw(w).norm());
        }
        m
    });
    if !nyq.stable {
        if let Some(r) = &nyq.reason {
            warnings.push(MarginWarning::NotStable { reason: r.clone() });
        } else {
            warnings.push(MarginWarning::Unstable {
                rhp_poles: nyq.closed_loop_rhp_poles.unwrap_or(0),
            });
        }
    }
    Ok(Margins {
        gain_margin: head_gm.map(|p| p.gain_margin),
        gain_margin_db: head_gm.map(|p| 20.0 * p.gain_margin.log10()),
        phase_crossover_rad_s: head_gm.map(|p| p.w_rad_s),
        phase_margin_deg: head_pm.map(|g| g.phase_margin_deg),
        gain_crossover_rad_s: head_pm.map(|g| g.w_rad_s),
        delay_margin_s: dm,
        closed_loop_stable: nyq.stable,
        crossings: Crossings { gain, phase },
        phase_crossover_bound_rad_s: bound,
        max_gain_beyond_bound: max_beyond,
        nyquist: nyq,
        method,
        warnings,
    })
}

/// The relative condition number of `L(jw) = N(jw)/D(jw)` for relative perturbations of the coefficients,
/// `sum |n_k| w^k / |N(jw)| + sum |d_k| w^k / |D(jw)|` (Higham, *Accuracy and Stability of Numerical
/// Algorithms*, 2nd ed., sec. 5.1): the unit roundoff times it is how far the stored coefficients determine
/// `L(jw)`, whatever method evaluates it.
fn coefficient_condition(n: &Poly, d: &Poly, w: f64) -> f64 {
    let abs_sum = |p: &Poly| p.raw().iter().fold(0.0, |acc, &c| acc * w + c.abs());
    abs_sum(n) / n.eval_jw(w).norm() + abs_sum(d) / d.eval_jw(w).norm()
}

/// Says which crossings the coefficients determine only loosely: a crossing of `f(w) = 0` (`ln|L|` or the
/// phase) moves by about `u cond(w) / |f'(w)|` under perturbations of the coefficients at the rounding level;
/// above `1e-6 w` the result says so (a cluster of roots near the axis, or coefficients that cancel).
fn ill_conditioned(
    l: &Tf,
    n: &Poly,
    d: &Poly,
    gain_w: &[f64],
    phase_w: &[f64],
    warnings: &mut Vec<MarginWarning>,
) {
    let tau = l.delays().iter().cloned().fold(0.0, f64::max);
    let mut worst: Option<(f64, f64)> = None;
    let mut count = 0usize;
    let mut check = |w: f64, f: &dyn Fn(f64, f64) -> f64| {
        if !(w.is_finite() && w > 0.0) {
            return;
        }
        let mut h = 1e-7 * w;
        if tau > 0.0 {
            h = h.min(1e-3 / tau);
        }
        let slope = f(w - h, w + h).abs() / (2.0 * h);
        let dw = f64::EPSILON * coefficient_condition(n, d, w) / slope;
        if dw.is_finite() && dw > 1e-6 * w || slope == 0.0 {
            count += 1;
            if worst.is_none_or(|(_, r)| dw / w > r) {
                worst = Some((w, dw / w));
            }
        }
    };
    for &w in gain_w {
        check(w, &|a, b| {
            l.eval_jw(b).norm().ln() - l.eval_jw(a).norm().ln()
        });
    }
    for &w in phase_w {
        check(w, &|a, b| (l.eval_jw(b) / l.eval_jw(a)).arg());
    }
    if let Some((w, r)) = worst {
        warnings.push(MarginWarning::IllConditioned {
            count,
            w_rad_s: w,
            relative: r,
        });
    }
}

/// `E(x)` with `E(-w^2) = p(jw) p(-jw) = |p(jw)|^2`, as a polynomial in `x = w^2`.
fn mag2_in_x(p: &Poly) -> Poly {
    let e = p * &p.mirror(); // even polynomial in s
    let deg = e.degree();
    // coefficient of s^(2m) is (-1)^m times the coefficient of x^m.
    let mut cx = vec![0.0; deg / 2 + 1];
    for m in 0..=deg / 2 {
        let c = e.coeff(2 * m);
        cx[deg / 2 - m] = if m % 2 == 0 { c } else { -c };
    }
    Poly::new(cx)
}

/// The frequency range that holds every gain crossover of a factored loop: the nonzero roots' magnitudes,
/// where the low-frequency asymptote `|K0| w^-nu` and the high-frequency one `|k| w^(m-n)` reach 1, each
/// widened by three decades (beyond them `|L|` is within a factor `1.001^n` of its asymptote, monotone).
fn crossing_range(fac: &Factored) -> (f64, f64) {
    let nz: Vec<f64> = fac
        .zeros
        .iter()
        .chain(fac.poles.iter())
        .map(|z| z.norm())
        .filter(|m| *m > 0.0 && m.is_finite())
        .collect();
    let mut lo = nz.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut hi = nz.iter().cloned().fold(0.0, f64::max);
    let origin = |v: &[C64]| v.iter().filter(|z| z.norm() == 0.0).count() as i32;
    let nu = origin(&fac.poles) - origin(&fac.zeros);
    if nu != 0 {
        let ln_k0 = fac.k.abs().ln()
            + fac
                .zeros
                .iter()
                .filter(|z| z.norm() > 0.0)
                .map(|z| z.norm().ln())
                .sum::<f64>()
            - fac
                .poles
                .iter()
                .filter(|z| z.norm() > 0.0)
                .map(|z| z.norm().ln())
                .sum::<f64>();
        let w = (ln_k0 / nu as f64).exp();
        if w.is_finite() && w > 0.0 {
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    let rel = fac.poles.len() as i32 - fac.zeros.len() as i32;
    if rel > 0 {
        let w = (fac.k.abs().ln() / rel as f64).exp();
        if w.is_finite() && w > 0.0 {
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    if !lo.is_finite() || hi == 0.0 {
        (1e-3, 1e3)
    } else {
        (
            (lo * 1e-3).max(f64::MIN_POSITIVE * 1e10),
            (hi * 1e3).min(1e300),
        )
    }
}

/// Sorted, with frequencies equal to 1e-9 (relative) merged.
fn sort_dedup(v: &mut Vec<f64>) {
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300));
}

/// Gain crossovers `|L(jw)| = 1` of a loop rational apart from one delay, by two routes merged: the positive
/// roots `x = w^2` of `|N(jw)|^2 - |D(jw)|^2` (a polynomial in `x`; only coefficients that cancel to rounding
/// are dropped, never small ones, so a spread of the poles over decades loses nothing), each polished on
/// the factored `ln|L|`, and a bounded isolation of the zeros of the factored `ln|L(jw)|` over
/// [`crossing_range`] (independent of the coefficients).
fn gain_crossovers(
    n: &Poly,
    d: &Poly,
    fac: &Factored,
    chk: &Checked,
    warnings: &mut Vec<MarginWarning>,
) -> Result<Vec<f64>> {
    let g = |w: f64| chk.log_mag(w);
    // All-pass: |L| = 1 everywhere (both routes agree).
    let (lo, hi) = crossing_range(fac);
    let probe: Vec<f64> = logspace(lo, hi, 7);
    if probe.iter().all(|&w| g(w).abs() < 1e-10) {
        warnings.push(MarginWarning::AllPass);
        return Ok(Vec::new());
    }
    let mut out: Vec<f64> = Vec::new();
    let en = mag2_in_x(n);
    let ed = mag2_in_x(d);
    let len = en.raw().len().max(ed.raw().len());
    let mut hc = vec![0.0; len];
    for (k, c) in hc.iter_mut().enumerate() {
        // coefficient of x^(len-1-k), aligned from the low end
        let i = len - 1 - k;
        let a = if i < en.raw().len() {
            en.raw()[en.raw().len() - 1 - i]
        } else {
            0.0
        };
        let b = if i < ed.raw().len() {
            ed.raw()[ed.raw().len() - 1 - i]
        } else {
            0.0
        };
        let r = a - b;
        *c = if r.abs() <= 1e-12 * a.abs().max(b.abs()) {
            0.0
        } else {
            r
        };
    }
    let h = Poly::new(hc);
    if h.degree() > 0 {
        if let Ok(roots) = h.roots() {
            for z in roots {
                if !(z.re > 0.0) || z.im.abs() > 1e-6 * z.re {
                    continue;
                }
                let w = z.re.sqrt();
                let (a, b) = (w * (1.0 - 1e-6), w * (1.0 + 1e-6));
                let wr = if (g(a) < 0.0) != (g(b) < 0.0) {
                    bisect(&g, a, b)
                } else {
                    w
                };
                if g(wr).abs() < 1e-8 {
                    out.push(wr);
                }
            }
        }
    }
    let slope = |a: f64, b: f64| fac.log_mag_slope_bound(a, b);
    if !zeros_bounded(&g, &slope, lo, hi, &fac.axis_roots(), &mut out) {
        warnings.push(MarginWarning::GainBudget);
    }
    sort_dedup(&mut out);
    Ok(out)
}

/// Most phase crossovers listed for a loop with dead time; beyond them the listing bound is where the
/// search stopped (and the result says so).
pub const MAX_PHASE_CROSSINGS: usize = 10_000;

/// Phase crossovers of a loop rational apart from one delay, with the bound up to which they are listed
/// (`None` without a delay: then every crossover is listed).
fn phase_crossovers_exact(
    l: &Tf,
    fac: &Factored,
    chk: &Checked,
    gain_w: &[f64],
    warnings: &mut Vec<MarginWarning>,
) -> Result<(Vec<f64>, Option<f64>)> {
    let mut out = Vec::new();
    // w = 0: a finite negative DC gain sits on the negative real axis.
    if let Some(k0) = l.dc_gain() {
        if k0 < 0.0 {
            out.push(0.0);
        }
    }
    let feats: Vec<f64> = fac
        .zeros
        .iter()
        .chain(fac.poles.iter())
        .map(|z| z.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let fmax = feats
        .iter()
        .cloned()
        .fold(0.0, f64::max)
        .max(gain_w.iter().cloned().fold(0.0, f64::max));
    let fmin = feats
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .min(gain_w.iter().cloned().fold(f64::INFINITY, f64::min));
    let t = fac.delay;
    if t == 0.0 {
        // Rational loop: Im L(jw) = 0 <=> the odd part of N(s)D(-s) vanishes: a polynomial in x = w^2.
        let (n, d, _) = l
            .as_rational_delay()
            .ok_or_else(|| Error::Numerical("rational".into()))?;
        let p = n * &d.mirror();
        let deg = p.degree();
        // odd part: sum over odd k of p_k s^k = s * O(s^2); at s = jw: j w O(-w^2).
        let mut ox = vec![0.0; deg / 2 + 1];
        let mut any = false;
        for m in 0..=(deg.saturating_sub(1)) / 2 {
            let c = p.coeff(2 * m + 1);
            any |= c != 0.0;
            ox[deg / 2 - m] = if m % 2 == 0 { c } else { -c };
        }
        if any {
            let o = Poly::new(ox);
            if o.degree() > 0 {
                for z in o.roots()? {
                    if z.re > 0.0 && z.im.abs() <= 1e-6 * z.re {
                        let w = z.re.sqrt();
                        let v = l.eval_jw(w);
                        if v.re < 0.0 && v.im.abs() <= 1e-6 * v.norm() {
                            // polish on Im L by bisection in a tiny bracket when it changes sign
                            let f = |w: f64| l.eval_jw(w).im;
                            let (a, b) = (w * (1.0 - 1e-7), w * (1.0 + 1e-7));
                            let wr = if f(a) * f(b) < 0.0 {
                                bisect(&f, a, b)
                            } else {
                                w
                            };
                            out.push(wr);
                        }
                    }
                }
            }
        }
        // Second route, independent of the coefficients: the factored phase isolated over the range of
        // the features (beyond it the phase is within 0.001 n rad of its asymptote and monotone).
        let (lo, hi) = crossing_range(fac);
        let level_index = |ph: f64| ((ph - PI) / (2.0 * PI)).floor();
        march_levels(fac, chk, lo, hi, &level_index, &mut out);
        out.retain(|&w| {
            let v = l.eval_jw(w);
            w == 0.0 || (v.re < 0.0 && v.im.abs() <= 1e-6 * v.norm())
        });
        sort_dedup(&mut out);
        // w = inf: a biproper loop with a negative high-frequency gain ends on the negative real axis
        // (MATLAB's margin reports such a crossover at Inf).
        if fac.zeros.len() == fac.poles.len() && fac.k < 0.0 {
            out.push(f64::INFINITY);
        }
        return Ok((out, None));
    }
    // With a delay: levels pi + 2 pi m of the continuous phase.
    let w_feature = fmax.max(1.0 / t);
    let bound = 10.0 * w_feature;
    let w_start = (if fmin.is_finite() { fmin } else { 1.0 / t }).min(1.0 / t) * 1e-6;
    let level_index = |ph: f64| ((ph - PI) / (2.0 * PI)).floor();
    let phase = |w: f64| chk.phase(w);
    let slope = |a: f64, b: f64| fac.phase_slope_bound(a, b);
    let jumps = fac.axis_roots();
    // Up to the bound, in steps over which the phase moves by at most pi/3, at most MAX_PHASE_CROSSINGS.
    let full = |out: &Vec<f64>| out.len() >= MAX_PHASE_CROSSINGS;
    let reached = march(w_start, bound, PI / 3.0, &slope, &jumps, &mut |a, b| {
        isolate_levels(&phase, &slope, a, b, 0, &mut out, &level_index);
        !full(&out)
    });
    let mut listed_to = bound;
    if full(&out) || reached < bound {
        sort_dedup(&mut out);
        out.truncate(MAX_PHASE_CROSSINGS);
        listed_to = out.last().copied().unwrap_or(reached).min(reached);
        warnings.push(MarginWarning::PhaseListedTo {
            listed_to_rad_s: listed_to,
            count: out.len(),
            bound_rad_s: bound,
        });
    } else if out.is_empty() {
        // None below the bound: the first one beyond it (the delay's phase keeps falling, so it exists).
        march(bound, 1e6 * bound, PI / 3.0, &slope, &jumps, &mut |a, b| {
            isolate_levels(&phase, &slope, a, b, 0, &mut out, &level_index);
            out.is_empty()
        });
        listed_to = bound.max(out.last().copied().unwrap_or(0.0));
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(1e-300));
    Ok((out, Some(listed_to)))
}

/// Every crossing of the phase levels on `[lo, hi]` (no delay: a bounded range): a [`march`] in steps over
/// which the phase moves by at most `pi/3`, split at roots on the axis.
fn march_levels(
    fac: &Factored,
    chk: &Checked,
    lo: f64,
    hi: f64,
    level_index: &dyn Fn(f64) -> f64,
    out: &mut Vec<f64>,
) {
    let phase = |w: f64| chk.phase(w);
    let slope = |l: f64, r: f64| fac.phase_slope_bound(l, r);
    march(lo, hi, PI / 3.0, &slope, &fac.axis_roots(), &mut |l, r| {
        isolate_levels(&phase, &slope, l, r, 0, out, level_index);
        true
    });
}

/// Finds every crossing of the levels `pi + 2 pi m` by the phase on `[a, b]`, where `|phase'| <= M`.
fn isolate_levels(
    phase: &dyn Fn(f64) -> f64,
    slope: &dyn Fn(f64, f64) -> f64,
    a: f64,
    b: f64,
    depth: usize,
    out: &mut Vec<f64>,
    level_index: &dyn Fn(f64) -> f64,
) {
    let pa = phase(a);
    let pb = phase(b);
    let m = slope(a, b);
    let h = b - a;
    // Range the phase can reach on [a, b]: within M h/2 of the endpoints' segment.
    let lo = pa.min(pb) - 0.5 * (m * h - (pb - pa).abs()).max(0.0);
    let hi = pa.max(pb) + 0.5 * (m * h - (pb - pa).abs()).max(0.0);
    let ka = level_index(pa);
    let kb = level_index(pb);
    let klo = level_index(lo);
    let khi = level_index(hi);
    let hidden = klo < ka.min(kb) || khi > ka.max(kb);
    if ka != kb && !(hidden && depth < 40 && h > 1e-13 * b) {
        // Each level strictly between is crossed (odd number of times): bisect each.
        let (k1, k2) = if ka < kb {
            (ka + 1.0, kb)
        } else {
            (kb + 1.0, ka)
        };
        let mut k = k1;
        while k <= k2 {
            let level = PI + 2.0 * PI * k;
            let f = |w: f64| phase(w) - level;
            out.push(bisect(&f, a, b));
            k += 1.0;
        }
        return;
    }
    if ka == kb && klo == ka && khi == ka {
        return; // no level reachable
    }
    if depth >= 48 || h <= 1e-13 * b {
        // Tangential touch: report if the phase is at the level to rounding.
        let level = PI + 2.0 * PI * if khi > ka { khi } else { ka };
        let mid = 0.5 * (a + b);
        if (phase(mid) - level).abs() < 1e-9 {
            out.push(mid);
        }
        return;
    }
    let mid = 0.5 * (a + b);
    isolate_levels(phase, slope, a, mid, depth + 1, out, level_index);
    isolate_levels(phase, slope, mid, b, depth + 1, out, level_index);
}

/// Gain and phase crossover frequencies of a response sampled on the grid `w` (increasing): sign changes
/// of `ln|h|` and passages of the unwrapped phase through `pi (mod 2 pi)`, each refined by
/// [`bisect`] on `eval`. Used by the sampled margin path of continuous loops and by discrete loops.
pub(crate) fn crossings_on_grid(eval: &dyn Fn(f64) -> C64, w: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let h: Vec<C64> = w.iter().map(|&x| eval(x)).collect();
    let ph = unwrap_phase(&h);
    let mut gw = Vec::new();
    let mut pw = Vec::new();
    let mag1 = |x: f64| eval(x).norm().ln();
    for i in 1..w.len() {
        let (a, b) = (w[i - 1], w[i]);
        let (ma, mb) = (h[i - 1].norm().ln(), h[i].norm().ln());
        if (ma > 0.0) != (mb > 0.0) {
            gw.push(bisect(&mag1, a, b));
        }
        let ka = ((ph[i - 1] - PI) / (2.0 * PI)).floor();
        let kb = ((ph[i] - PI) / (2.0 * PI)).floor();
        if ka != kb {
            let level = PI + 2.0 * PI * ka.max(kb);
            let base = ph[i - 1];
            let ha = h[i - 1];
            let f = |x: f64| base + (eval(x) / ha).arg() - level;
            pw.push(bisect(&f, a, b));
        }
    }
    (gw, pw)
}

fn crossings_sampled(l: &Tf) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let (lo, hi) = default_range(l);
    let bound = hi / 10.0;
    let w = grid_between(l, lo * 1e-2, bound);
    let (gw, mut pw) = crossings_on_grid(&|x| l.eval_jw(x), &w);
    if let Some(k0) = l.dc_gain() {
        if k0 < 0.0 {
            pw.insert(0, 0.0);
        }
    }
    Ok((gw, pw, bound))
}
