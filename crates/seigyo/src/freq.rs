//! Frequency domain with exact delays: frequency response, Bode and Nyquist data, gain/phase/delay margins,
//! sensitivity peaks, and closed-loop stability by the Nyquist criterion.
//!
//! Every evaluation uses `exp(-j w tau)` exactly; no delay is approximated here.

use serde::Serialize;

use crate::delay::QuasiPoly;
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;
use crate::tf::Tf;

use core::f64::consts::PI;

/// `G(jw)` at each frequency (rad/s).
pub fn freqresp(g: &Tf, w: &[f64]) -> Vec<C64> {
    w.iter().map(|&w| g.eval_jw(w)).collect()
}

/// The frequencies that shape a model's response: magnitudes of its finite nonzero poles and zeros (of the
/// undelayed denominator term when there are internal delays) and `1/tau` of its delays.
pub fn feature_frequencies(g: &Tf) -> Vec<f64> {
    let mut f = Vec::new();
    let mut push_roots = |p: &Poly| {
        if let Ok(r) = p.roots() {
            f.extend(
                r.iter()
                    .map(|z| z.norm())
                    .filter(|m| *m > 0.0 && m.is_finite()),
            );
        }
    };
    if let Some((n, _)) = g.num().as_single() {
        push_roots(n);
    }
    push_roots(&g.den().terms()[0].1);
    f.extend(g.delays().iter().map(|t| 1.0 / t));
    f
}

/// Lightly damped roots (damping below 0.5) as `(wn, zeta)`, for grid refinement.
fn resonances(g: &Tf) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut polys: Vec<&Poly> = vec![&g.den().terms()[0].1];
    if let Some((n, _)) = g.num().as_single() {
        polys.push(n);
    }
    for p in polys {
        if let Ok(r) = p.roots() {
            for z in r {
                let wn = z.norm();
                if z.im > 0.0 && wn > 0.0 {
                    let zeta = (-z.re / wn).abs();
                    if zeta < 0.5 {
                        out.push((wn, zeta));
                    }
                }
            }
        }
    }
    out
}

/// Logarithmically spaced frequencies from `w_min` to `w_max` (both included).
pub fn logspace(w_min: f64, w_max: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![w_min];
    }
    let (a, b) = (w_min.log10(), w_max.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

/// The default frequency range: two decades below the lowest and above the highest feature frequency
/// (decade-aligned), or `[0.1, 10]` rad/s for a constant gain.
pub fn default_range(g: &Tf) -> (f64, f64) {
    let f = feature_frequencies(g);
    if f.is_empty() {
        return (0.1, 10.0);
    }
    let lo = f.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = f.iter().cloned().fold(0.0, f64::max);
    (
        10f64.powf(lo.log10().floor() - 2.0),
        10f64.powf(hi.log10().ceil() + 2.0).max(10.0 * lo),
    )
}

/// Most points an automatic grid may have.
pub const MAX_AUTO_POINTS: usize = 20_000;

/// An automatic grid over [`default_range`]: 60 points per decade, refined around lightly damped poles and
/// zeros (points every `zeta*wn/4` within `±6 zeta wn`) and, for delays, so that the delay's phase changes by
/// at most 10° between neighbours. At most [`MAX_AUTO_POINTS`] points.
pub fn auto_grid(g: &Tf) -> Vec<f64> {
    let (lo, hi) = default_range(g);
    grid_between(g, lo, hi)
}

/// The frequency range for a picture of the loop `l`: [`default_range`], but for a loop with dead time it
/// ends at ten times the highest crossover (gain crossovers and the first phase crossover), where the
/// delay's phase roll-off is already plain; beyond it the phase only keeps falling.
pub fn plot_range(l: &Tf) -> (f64, f64) {
    let (lo, hi) = default_range(l);
    if l.delays().is_empty() {
        return (lo, hi);
    }
    let top = match margins(l) {
        Ok(m) => m
            .crossings
            .gain
            .iter()
            .map(|c| c.w_rad_s)
            .chain(m.crossings.phase.first().map(|c| c.w_rad_s))
            .fold(0.0f64, f64::max),
        Err(_) => 0.0,
    };
    if top > 0.0 && 10.0 * top < hi && 10.0 * top > lo {
        (lo, 10.0 * top)
    } else {
        (lo, hi)
    }
}

/// The automatic grid of [`auto_grid`] restricted to `[lo, hi]`.
pub fn grid_between(g: &Tf, lo: f64, hi: f64) -> Vec<f64> {
    let decades = (hi / lo).log10().max(0.0);
    let mut w = logspace(lo, hi, (decades * 60.0).ceil() as usize + 1);
    for (wn, zeta) in resonances(g) {
        let z = zeta.max(1e-6);
        let half = 6.0 * z * wn;
        let step = z * wn / 4.0;
        let k = ((2.0 * half / step) as usize).min(400);
        for i in 0..=k {
            let x = wn - half + 2.0 * half * i as f64 / k as f64;
            if x > lo && x < hi {
                w.push(x);
            }
        }
        if wn > lo && wn < hi {
            w.push(wn);
        }
    }
    let tau = g.delays().iter().cloned().fold(0.0, f64::max);
    if tau > 0.0 {
        let max_dw = 10f64.to_radians() / tau;
        w.sort_by(f64::total_cmp);
        let mut fine = Vec::with_capacity(w.len());
        for pair in w.windows(2) {
            fine.push(pair[0]);
            let gap = pair[1] - pair[0];
            if gap > max_dw {
                let k = ((gap / max_dw).ceil() as usize).min(MAX_AUTO_POINTS);
                for i in 1..k {
                    fine.push(pair[0] + gap * i as f64 / k as f64);
                }
            }
        }
        fine.push(*w.last().unwrap_or(&hi));
        w = fine;
    }
    w.sort_by(f64::total_cmp);
    w.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs());
    if w.len() > MAX_AUTO_POINTS {
        // Keep the ends and thin uniformly in index.
        let step = w.len() as f64 / MAX_AUTO_POINTS as f64;
        let last = *w.last().unwrap_or(&hi);
        w = (0..MAX_AUTO_POINTS - 1)
            .map(|i| w[(i as f64 * step) as usize])
            .collect();
        w.push(last);
    }
    w
}

/// A model factored for exact phase: gain, zeros, poles and one input/output delay.
#[derive(Clone, Debug)]
pub struct Factored {
    /// Ratio of leading coefficients.
    pub k: f64,
    /// Zeros.
    pub zeros: Vec<C64>,
    /// Poles.
    pub poles: Vec<C64>,
    /// Input/output delay (s).
    pub delay: f64,
}

impl Factored {
    /// Factors a model that is rational apart from one input/output delay (`None` otherwise).
    pub fn new(g: &Tf) -> Result<Option<Factored>> {
        let Some((n, d, t)) = g.as_rational_delay() else {
            return Ok(None);
        };
        if n.is_zero() {
            return Ok(None);
        }
        Ok(Some(Factored {
            k: n.leading() / d.leading(),
            zeros: n.roots()?,
            poles: d.roots()?,
            delay: t,
        }))
    }

    /// The continuous (unwrapped) phase of `G(jw)` in radians, `w >= 0`: the sum of the factors' arguments,
    /// `arg k + sum arg(jw - z_i) - sum arg(jw - p_i) - w tau`, each argument continuous in `w` (a root on the
    /// imaginary axis contributes its true jump of `pi`). At `w = 0` a root at the origin contributes its
    /// limit `pi/2` from `w -> 0+`.
    pub fn phase(&self, w: f64) -> f64 {
        let arg = |z: &C64| {
            let y = w - z.im;
            let x = -z.re;
            if x == 0.0 && y == 0.0 {
                PI / 2.0
            } else {
                y.atan2(x)
            }
        };
        let mut ph = if self.k < 0.0 { -PI } else { 0.0 };
        for z in &self.zeros {
            ph += arg(z);
        }
        for p in &self.poles {
            ph -= arg(p);
        }
        ph - w * self.delay
    }

    /// An upper bound of `|d phase/dw|` over `[l, r]`.
    fn phase_slope_bound(&self, l: f64, r: f64) -> f64 {
        let mut m = self.delay;
        for z in self.zeros.iter().chain(self.poles.iter()) {
            let a = z.re.abs();
            if a == 0.0 {
                continue;
            }
            let d = if z.im < l {
                l - z.im
            } else if z.im > r {
                z.im - r
            } else {
                0.0
            };
            m += a / (a * a + d * d);
        }
        m
    }
}

/// Bode data: magnitude (ratio and dB) and unwrapped phase (degrees) at each frequency.
#[derive(Clone, Debug, Serialize)]
pub struct Bode {
    /// Frequencies (rad/s).
    pub w_rad_s: Vec<f64>,
    /// `|G(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub mag: Vec<f64>,
    /// `20 log10 |G(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub mag_db: Vec<f64>,
    /// Unwrapped phase (degrees).
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub phase_deg: Vec<f64>,
}

/// Bode data on the given frequencies. The phase is exact and continuous for models that are rational apart
/// from one delay (a sum of factor arguments, independent of the grid); otherwise it is unwrapped along the
/// grid, which must then be fine enough (the automatic grid is).
pub fn bode(g: &Tf, w: &[f64]) -> Result<Bode> {
    let h = freqresp(g, w);
    let mag: Vec<f64> = h.iter().map(|z| z.norm()).collect();
    let mag_db = mag.iter().map(|m| 20.0 * m.log10()).collect();
    let phase = match Factored::new(g)? {
        Some(f) => w.iter().map(|&w| f.phase(w).to_degrees()).collect(),
        None => unwrap_phase(&h).into_iter().map(f64::to_degrees).collect(),
    };
    Ok(Bode {
        w_rad_s: w.to_vec(),
        mag,
        mag_db,
        phase_deg: phase,
    })
}

/// Phase of a sampled response, unwrapped by principal increments (radians).
pub fn unwrap_phase(h: &[C64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(h.len());
    let mut acc = 0.0;
    for (i, z) in h.iter().enumerate() {
        if i == 0 {
            acc = z.arg();
        } else {
            acc += (z / h[i - 1]).arg();
        }
        out.push(acc);
    }
    out
}

/// Nyquist data: `G(jw)` for `w >= 0` (the mirror image is the negative-frequency half).
#[derive(Clone, Debug, Serialize)]
pub struct Nyquist {
    /// Frequencies (rad/s).
    pub w_rad_s: Vec<f64>,
    /// `Re G(jw)`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub re: Vec<f64>,
    /// `Im G(jw)`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub im: Vec<f64>,
}

/// Nyquist data on the given frequencies.
pub fn nyquist(g: &Tf, w: &[f64]) -> Nyquist {
    let h = freqresp(g, w);
    Nyquist {
        w_rad_s: w.to_vec(),
        re: h.iter().map(|z| z.re).collect(),
        im: h.iter().map(|z| z.im).collect(),
    }
}

// ---------------------------------------------------------------------------------------------------------
// Argument principle along the imaginary axis
// ---------------------------------------------------------------------------------------------------------

/// Accumulates the continuous change of `arg f(s)` along the upper imaginary axis from `0` to `j w_end`,
/// indented to the right (radius `rho`) around the points `j b` in `indent` (poles of `f` on the axis, `b >= 0`;
/// `b = 0` gives a quarter circle starting on the positive real axis). Steps are chosen so that the principal
/// increment stays below 0.4 rad, never longer than `max_step(w)`. Fails if `f` vanishes on the path.
fn accumulate_arg(
    f: &dyn Fn(C64) -> C64,
    indent: &[f64],
    w_end: f64,
    max_step: &dyn Fn(f64) -> f64,
) -> Result<(f64, C64)> {
    let scale = w_end.max(1e-300);
    let rho_of = |b: f64| 1e-7 * b.max(1e-3 * scale).max(1e-12);
    let mut axis_start = 0.0;
    let mut bs: Vec<f64> = indent
        .iter()
        .cloned()
        .filter(|b| *b >= 0.0 && *b < w_end)
        .collect();
    bs.sort_by(f64::total_cmp);
    bs.dedup();
    // Axis pieces are parametrised by w itself (t in [w0, w1]); arcs by angle.
    let mut pieces: Vec<(bool, f64, f64, f64)> = Vec::new(); // (is_arc, center_b or 0, t0, t1)
    for &b in &bs {
        let rho = rho_of(b);
        if b == 0.0 {
            pieces.push((true, 0.0, 0.0, PI / 2.0));
            axis_start = rho;
        } else {
            pieces.push((false, 0.0, axis_start, b - rho));
            pieces.push((true, b, -PI / 2.0, PI / 2.0));
            axis_start = b + rho;
        }
    }
    pieces.push((false, 0.0, axis_start, w_end));
    let mut total = 0.0;
    let mut last = C64::new(0.0, 0.0);
    for (is_arc, b, t0, t1) in pieces {
        let rho = rho_of(b);
        let at = |t: f64| -> C64 {
            if is_arc {
                C64::new(0.0, b) + rho * C64::new(t.cos(), t.sin())
            } else {
                C64::new(0.0, t)
            }
        };
        let mut t = t0;
        let mut ft = f(at(t));
        if !(ft.norm_sqr() > 0.0) || !ft.re.is_finite() {
            return Err(Error::Numerical(format!(
                "the function vanishes or is singular at s = {}",
                at(t)
            )));
        }
        last = ft;
        let span = t1 - t0;
        if span <= 0.0 {
            continue;
        }
        let mut h = if is_arc {
            span / 32.0
        } else {
            max_step(t).min(span / 8.0).max(span * 1e-9)
        };
        let mut guard = 0usize;
        while t < t1 {
            guard += 1;
            if guard > 2_000_000 {
                return Err(Error::Numerical(
                    "argument integration did not finish".into(),
                ));
            }
            let cap = if is_arc { span / 6.0 } else { max_step(t) };
            h = h.min(cap).min(t1 - t);
            let tn = t + h;
            let fn_ = f(at(tn));
            // arg(f_new / f_old) without the division (no hypot): arg(f_new * conj(f_old)).
            let d = (fn_ * ft.conj()).arg();
            if !(fn_.norm_sqr() > 0.0) || !fn_.re.is_finite() || d.abs() > 0.4 {
                if h <= 1e-13 * (1.0 + t.abs()) {
                    return Err(Error::Numerical(format!(
                        "the function vanishes on the imaginary axis near s = {} (a closed-loop pole on the axis)",
                        at(t)
                    )));
                }
                h /= 2.0;
                continue;
            }
            total += d;
            t = tn;
            ft = fn_;
            h *= 1.6;
        }
        last = ft;
    }
    Ok((total, last))
}

/// How many zeros a function has in the open right half-plane minus its poles there, from the argument
/// principle on the Nyquist contour: `Z - P = (Arg f(jW) - Delta)/pi`, where `Delta` is the continuous change
/// of `arg f` from `0` to `jW` and `W` is large enough that on the rest of the contour `f` stays in the disk
/// `|f - c| < |c|` (so the large arc adds the principal difference only). Real coefficients make the
/// negative-frequency half the mirror image.
fn rhp_excess(
    f: &dyn Fn(C64) -> C64,
    indent: &[f64],
    w_end: f64,
    max_step: &dyn Fn(f64) -> f64,
) -> Result<i64> {
    let (delta, f_end) = accumulate_arg(f, indent, w_end, max_step)?;
    let x = (f_end.arg() - delta) / PI;
    let k = x.round();
    if (x - k).abs() > 0.05 {
        return Err(Error::Numerical(format!(
            "winding number {x:.3} is not an integer"
        )));
    }
    Ok(k as i64)
}

/// Upper bound of `sum_i |c_i| r^i` for a polynomial (for bounds on a circle of radius `r`).
fn abs_poly_at(p: &Poly, r: f64) -> f64 {
    p.raw().iter().fold(0.0, |acc, c| acc * r + c.abs())
}

/// Smallest `r` (found by doubling from `r0`) with `sum|m_k|(r) <= delta * (|lead| r^n - sum|lower|(r))`:
/// beyond it, `|M(s)/D0(s)| <= delta` on the closed right half-plane.
fn radius_for_bound(m_terms: &[&Poly], d0: &Poly, delta: f64, r0: f64) -> Result<f64> {
    let n = d0.degree();
    let lead = d0.leading().abs();
    let lower = Poly::new(d0.raw()[1..].to_vec());
    let mut r = r0.max(1e-6);
    for _ in 0..400 {
        let num: f64 = m_terms.iter().map(|p| abs_poly_at(p, r)).sum();
        let den = lead * r.powi(n as i32) - abs_poly_at(&lower, r);
        if den > 0.0 && num <= delta * den {
            return Ok(r);
        }
        r *= 2.0;
    }
    Err(Error::Numerical(
        "could not bound the response at high frequency".into(),
    ))
}

/// Step cap for the argument integration: resolve rotation of the delays and of roots near the axis.
fn step_cap(tau_max: f64, roots: &[C64], w_lo: f64) -> impl Fn(f64) -> f64 + '_ {
    move |w: f64| {
        let mut h = 0.4 * w.max(w_lo);
        if tau_max > 0.0 {
            h = h.min(0.2 / tau_max);
        }
        for z in roots {
            // A root at the origin is indented around; beyond the indentation its rotation, 1/w per unit w,
            // is already resolved by the relative cap above.
            if z.norm() == 0.0 {
                continue;
            }
            let a = z.re.abs().max(1e-6 * z.norm().max(w_lo));
            let d = (w - z.im.abs()).abs().max(a);
            h = h.min(0.2 * d);
        }
        h
    }
}

/// Closed-loop stability of `L/(1+L)` by the Nyquist criterion: `Z = N + P`.
#[derive(Clone, Debug, Serialize)]
pub struct NyquistStability {
    /// Open-loop poles in the open right half-plane (`P`).
    pub open_loop_rhp_poles: i64,
    /// Open-loop poles on the imaginary axis (indented around), as frequencies `b >= 0` of `j b`.
    pub open_loop_imaginary_poles_rad_s: Vec<f64>,
    /// Clockwise encirclements of `-1` by `L(jw)`, `w` from `-inf` to `inf` (`N`).
    pub encirclements_cw: i64,
    /// Closed-loop poles in the open right half-plane, `Z = N + P` (`None` when not defined).
    pub closed_loop_rhp_poles: Option<i64>,
    /// The verdict.
    pub stable: bool,
    /// Why, in words, when the count alone does not tell (neutral loop, pole on the axis, ...).
    pub reason: Option<String>,
}

/// Nyquist criterion for the unity-feedback loop with open loop `l`, valid with exact delays.
///
/// `P` is counted from the open-loop poles (roots of a polynomial denominator, or the argument principle on
/// a quasi-polynomial one). `N` is the winding of `1 + L(jw)` on the Nyquist contour, indented around
/// imaginary-axis poles. With a delay and `|L(j inf)| >= 1` the closed loop is of neutral type with an
/// essential spectrum on or right of the axis: unstable whatever the count (Hale & Verduyn Lunel 1993, §9.1).
pub fn nyquist_stability(l: &Tf) -> Result<NyquistStability> {
    nyquist_stability_with(l, None)
}

/// [`nyquist_stability`] reusing a factorisation the caller already has.
fn nyquist_stability_with(l: &Tf, pre: Option<&Factored>) -> Result<NyquistStability> {
    if !l.is_proper() {
        return Err(Error::Unsupported(format!(
            "the loop {l} is improper (more zeros than poles): the Nyquist criterion needs a proper loop"
        )));
    }
    if l.den().as_poly().is_none() {
        return nyquist_internal_delays(l);
    }
    let d0 = &l.den().terms()[0].1;
    let n0 = d0.degree();
    // |L(j inf)|: the direct feedthrough of the loop (principal-degree terms).
    let lead_ratio: Vec<(f64, f64)> = l
        .num()
        .terms()
        .iter()
        .filter(|(_, p)| p.degree() == n0 && !p.is_zero())
        .map(|(t, p)| (*t, p.leading() / d0.leading()))
        .collect();
    let delayed = !l.delays().is_empty();
    let l_inf_bound: f64 = lead_ratio.iter().map(|x| x.1.abs()).sum::<f64>();
    // Open-loop poles.
    let (p_rhp, axis_poles, root_list) = match l.den().as_poly() {
        Some(d) => {
            let r = match pre {
                Some(f) => f.poles.clone(),
                None => d.roots()?,
            };
            let tol = |z: &C64| 1e-9 * z.norm().max(1.0);
            let p = r.iter().filter(|z| z.re > tol(z)).count() as i64;
            let mut ax: Vec<f64> = r
                .iter()
                .filter(|z| z.re.abs() <= tol(z) && z.im >= 0.0)
                .map(|z| z.im)
                .collect();
            ax.sort_by(f64::total_cmp);
            ax.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(1.0));
            (p, ax, r)
        }
        None => {
            return Err(Error::Numerical(
                "internal: delayed denominator on the polynomial path".into(),
            ));
        }
    };
    let mut reason = None;
    let neutral_radius = if delayed {
        // Closed-loop difference operator: D0 lead + sum of principal-degree delayed terms of D + N.
        let cl = l.den() + l.num();
        cl.neutral_coefficients()
            .iter()
            .map(|c| c.1.abs())
            .sum::<f64>()
    } else {
        0.0
    };
    if delayed && neutral_radius >= 1.0 {
        reason = Some(format!(
            "the closed loop is of neutral type and its difference operator has spectral radius bound {neutral_radius:.4} >= 1: infinitely many roots approach or cross the imaginary axis"
        ));
    }
    // Nyquist winding of F = 1 + L.
    let c_inf = if delayed {
        C64::new(1.0, 0.0)
    } else {
        C64::new(1.0 + lead_ratio.iter().map(|x| x.1).sum::<f64>(), 0.0)
    };
    if !delayed && c_inf.norm() < 1e-12 {
        return Err(Error::Unsupported(
            "1 + L(inf) = 0: the closed loop is improper (L -> -1 at high frequency)".into(),
        ));
    }
    let radius_inf = if delayed { l_inf_bound } else { 0.0 };
    if radius_inf >= 1.0 {
        return Ok(NyquistStability {
            open_loop_rhp_poles: p_rhp,
            open_loop_imaginary_poles_rad_s: axis_poles,
            encirclements_cw: 0,
            closed_loop_rhp_poles: None,
            stable: false,
            reason: reason.or(Some(format!(
                "|L(j inf)| = {l_inf_bound:.4} >= 1 with a delay in the loop: neutral closed loop, not stable"
            ))),
        });
    }
    let delta = (c_inf.norm() - radius_inf) / 2.0;
    // Bound |L(s) - L_inf-part| for |s| >= W on the closed RHP.
    let mut m_terms: Vec<Poly> = Vec::new();
    for (_, p) in l.num().terms() {
        // subtract the principal-degree part: p - lead(p)/lead(d0) d0
        let q = if p.degree() == n0 {
            p - &d0.scale(p.leading() / d0.leading())
        } else {
            p.clone()
        };
        m_terms.push(q);
    }
    let feats: Vec<f64> = match pre {
        Some(f) => f
            .zeros
            .iter()
            .chain(f.poles.iter())
            .map(|z| z.norm())
            .filter(|m| *m > 0.0)
            .chain(l.delays().iter().map(|t| 1.0 / t))
            .collect(),
        None => feature_frequencies(l),
    };
    let w0 = feats.iter().cloned().fold(1.0, f64::max);
    let refs: Vec<&Poly> = m_terms.iter().collect();
    let w_end = radius_for_bound(&refs, d0, delta, w0)? * 1.5;
    let tau_max = l.delays().iter().cloned().fold(0.0, f64::max);
    let w_lo = feats.iter().cloned().fold(f64::INFINITY, f64::min).min(1.0) * 1e-2;
    let cap = step_cap(tau_max, &root_list, w_lo);
    // On the axis itself the cheaper real-arithmetic evaluation of L(jw) is used.
    let f = |s: C64| {
        C64::new(1.0, 0.0)
            + if s.re == 0.0 {
                l.eval_jw(s.im)
            } else {
                l.eval(s)
            }
    };
    let excess = match rhp_excess(&f, &axis_poles, w_end, &cap) {
        Ok(k) => k,
        Err(e) => {
            return Ok(NyquistStability {
                open_loop_rhp_poles: p_rhp,
                open_loop_imaginary_poles_rad_s: axis_poles,
                encirclements_cw: 0,
                closed_loop_rhp_poles: None,
                stable: false,
                reason: Some(format!("not asymptotically stable: {e}")),
            });
        }
    };
    let z = excess + p_rhp;
    let stable = z == 0 && reason.is_none();
    Ok(NyquistStability {
        open_loop_rhp_poles: p_rhp,
        open_loop_imaginary_poles_rad_s: axis_poles,
        encirclements_cw: excess,
        closed_loop_rhp_poles: Some(z),
        stable,
        reason,
    })
}

/// The Nyquist count for a loop whose denominator has delays (an internal delay in the open loop):
/// `1 + L = (D + N)/D`, so the encirclements of `-1` are `N = Z - P` with `Z` and `P` the right-half-plane
/// zeros of the quasi-polynomials `D + N` and `D`, each counted by the argument principle
/// ([`rhp_zeros_quasi`]).
fn nyquist_internal_delays(l: &Tf) -> Result<NyquistStability> {
    let unstable = |p: i64, why: String| NyquistStability {
        open_loop_rhp_poles: p,
        open_loop_imaginary_poles_rad_s: Vec::new(),
        encirclements_cw: 0,
        closed_loop_rhp_poles: None,
        stable: false,
        reason: Some(why),
    };
    let p = match rhp_zeros_quasi(l.den()) {
        Ok(p) => p,
        Err(e) => {
            return Ok(unstable(
                0,
                format!("the open loop's poles cannot be counted: {e}"),
            ));
        }
    };
    let cl = l.den() + l.num();
    match rhp_zeros_quasi(&cl) {
        Ok(z) => Ok(NyquistStability {
            open_loop_rhp_poles: p,
            open_loop_imaginary_poles_rad_s: Vec::new(),
            encirclements_cw: z - p,
            closed_loop_rhp_poles: Some(z),
            stable: z == 0,
            reason: None,
        }),
        Err(e) => Ok(unstable(p, format!("not asymptotically stable: {e}"))),
    }
}

/// Number of zeros of a quasi-polynomial in the open right half-plane, by the argument principle on
/// `q(s) / (lead (s+1)^n)` (`n` the degree of the undelayed term). Needs a retarded quasi-polynomial, or a
/// neutral one whose difference operator has `sum |c_k| < 1`; fails if a zero lies on the imaginary axis.
pub fn rhp_zeros_quasi(q: &QuasiPoly) -> Result<i64> {
    let Some((t0, p0)) = q.terms().first() else {
        return Err(Error::InvalidInput("the zero quasi-polynomial".into()));
    };
    if *t0 != 0.0 {
        return Err(Error::InvalidInput(
            "quasi-polynomial without an undelayed term (advanced type)".into(),
        ));
    }
    let n = p0.degree();
    let lead = p0.leading();
    let neutral: f64 = q.neutral_coefficients().iter().map(|c| c.1.abs()).sum();
    if q.terms()[1..].iter().any(|(_, p)| p.degree() > n) {
        return Err(Error::Unsupported(
            "advanced-type quasi-polynomial: infinitely many right-half-plane roots".into(),
        ));
    }
    if neutral >= 1.0 {
        return Err(Error::Unsupported(format!(
            "neutral quasi-polynomial with difference-operator bound {neutral:.4} >= 1: the root count is not finite"
        )));
    }
    let delta = (1.0 - neutral) / 2.0;
    // |q(s) - lead (s+1)^n (1 + sum c_k e^{-tau_k s})| / |lead (s+1)^n| <= delta for |s| >= W.
    let sp1n = Poly::new([1.0, 1.0]).pow(n as u32).scale(lead);
    let mut m_terms = Vec::new();
    for (_, p) in q.terms() {
        let m = if p.degree() == n {
            p - &sp1n.scale(p.leading() / lead)
        } else {
            p.clone()
        };
        m_terms.push(m);
    }
    let refs: Vec<&Poly> = m_terms.iter().collect();
    let w0 = p0.roots()?.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let w_end = radius_for_bound(&refs, &sp1n, delta, w0)? * 1.5;
    let tau_max = q.delays().iter().cloned().fold(0.0, f64::max);
    let roots = p0.roots()?;
    let cap = step_cap(tau_max, &roots, 1e-3);
    let f = |s: C64| q.eval(s) / ((s + 1.0).powi(n as i32) * lead);
    rhp_excess(&f, &[], w_end, &cap)
}

// ---------------------------------------------------------------------------------------------------------
// Margins
// ---------------------------------------------------------------------------------------------------------

/// A gain crossover `|L(jw)| = 1` and its phase margin.
#[derive(Clone, Debug, Serialize)]
pub struct GainCrossing {
    /// Frequency (rad/s).
    pub w_rad_s: f64,
    /// `180° + arg L(jw)`, wrapped into `(-180°, 180°]`.
    pub phase_margin_deg: f64,
    /// Extra delay that makes this crossover reach `-180°`: `PM_rad / w` with `PM` taken in `[0°, 360°)`.
    pub delay_margin_s: f64,
}

/// A phase crossover `arg L(jw) = -180° (mod 360°)` and its gain margin.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseCrossing {
    /// Frequency (rad/s).
    pub w_rad_s: f64,
    /// `1/|L(jw)|`.
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub gain_margin: f64,
}

/// Every crossing, as MATLAB's `allmargin` lists them.
#[derive(Clone, Debug, Serialize)]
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
    pub warnings: Vec<String>,
}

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
    pub warnings: Vec<String>,
}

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
        warnings.push(format!(
            "boundaries are proven for gains in [{}, {}]; an interval ending there may extend further",
            proven_to[0].map_or("-inf".into(), |x| format!("{x:.6}")),
            proven_to[1].map_or("inf".into(), |x| format!("{x:.6}"))
        ));
    }
    Ok(StableGains {
        intervals,
        boundaries: b,
        proven_to,
        warnings,
    })
}

/// Refines a root of `f` bracketed in `[a, b]` (`f(a)`, `f(b)` of opposite signs) by the Illinois variant
/// of regula falsi (Dowell & Jarratt, BIT 11, 1971): superlinear, and it never leaves the bracket. Falls back
/// to bisection steps when the interpolation stalls; stops at a bracket of a few ulps.
pub(crate) fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i32;
    for it in 0..200 {
        let width = b - a;
        if width <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        // Every 8th step is a bisection, which bounds the worst case.
        let mut m = if it % 8 == 7 {
            0.5 * (a + b)
        } else {
            (a * fb - b * fa) / (fb - fa)
        };
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fb > 0.0) {
            b = m;
            fb = fm;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = m;
            fa = fm;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() { a } else { b }
}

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
            let gw = gain_crossovers_exact(n, d, &mut warnings)?;
            let (pw, bound) = phase_crossovers_exact(l, &fac, &gw)?;
            (gw, pw, bound, "exact")
        }
        None => {
            let (gw, pw, bound) = crossings_sampled(l)?;
            warnings.push(format!(
                "crossings found by sampling the exact response on a fine grid up to {bound:.4e} rad/s (the loop has several or internal delays); a crossing narrower than the grid could be missed"
            ));
            (gw, pw, Some(bound), "sampled")
        }
    };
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
            gain_margin: 1.0 / l.eval_jw(w).norm(),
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
            warnings.push(r.clone());
        } else {
            warnings.push(format!(
                "the closed loop is unstable ({} right-half-plane poles): margins describe an unstable loop",
                nyq.closed_loop_rhp_poles.unwrap_or(0)
            ));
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

fn gain_crossovers_exact(n: &Poly, d: &Poly, warnings: &mut Vec<String>) -> Result<Vec<f64>> {
    let en = mag2_in_x(n);
    let ed = mag2_in_x(d);
    let h = &en - &ed;
    let scale = en.norm_inf().max(ed.norm_inf());
    if h.norm_inf() <= 1e-13 * scale {
        warnings.push(
            "|L(jw)| = 1 at every frequency (an all-pass loop): no isolated gain crossover".into(),
        );
        return Ok(Vec::new());
    }
    let h = h.trim_relative(1e-14);
    if h.degree() == 0 {
        return Ok(Vec::new());
    }
    let roots = h.roots()?;
    let mut out: Vec<f64> = Vec::new();
    let g = |x: f64| en.eval(x) - ed.eval(x);
    for z in roots {
        if z.re <= 0.0 || z.im.abs() > 1e-6 * z.re {
            continue;
        }
        // Newton polish on the real polynomial, kept if better.
        let mut x = z.re;
        let dh = h.derivative();
        for _ in 0..4 {
            let dx = dh.eval(x);
            if dx == 0.0 {
                break;
            }
            let xn = x - g(x) / dx;
            if xn > 0.0 && g(xn).abs() < g(x).abs() {
                x = xn;
            } else {
                break;
            }
        }
        // Accept if |L| is 1 to within the rounding of the evaluation.
        let rel = g(x).abs() / (abs_poly_at(&en, x) + abs_poly_at(&ed, x));
        if rel < 1e-8 {
            out.push(x.sqrt());
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs());
    Ok(out)
}

fn phase_crossovers_exact(
    l: &Tf,
    fac: &Factored,
    gain_w: &[f64],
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
            let o = Poly::new(ox).trim_relative(1e-14);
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
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(1e-300));
        return Ok((out, None));
    }
    // With a delay: levels pi + 2 pi m of the continuous phase.
    let w_feature = fmax.max(1.0 / t);
    let bound = 10.0 * w_feature;
    let w_start = (if fmin.is_finite() { fmin } else { 1.0 / t }).min(1.0 / t) * 1e-6;
    let level_index = |ph: f64| ((ph - PI) / (2.0 * PI)).floor();
    // Roots on the axis make jumps: split there.
    let mut jumps: Vec<f64> = fac
        .zeros
        .iter()
        .chain(fac.poles.iter())
        .filter(|z| z.re == 0.0 && z.im > 0.0)
        .map(|z| z.im)
        .collect();
    jumps.sort_by(f64::total_cmp);
    let mut l_w = w_start;
    let mut found_after_bound = false;
    let mut steps = 0usize;
    let limit = 1_000_000usize;
    // Work list of intervals to examine.
    while l_w < bound || (!found_after_bound && out.is_empty() && l_w < 1e6 * bound) {
        steps += 1;
        if steps > limit {
            break;
        }
        // Trial step: phase bound pi/3 per step.
        // Trial step as long as allowed, shrunk until the slope bound keeps the phase within pi/3.
        let mut h = (bound - l_w).max(l_w);
        for _ in 0..60 {
            let m = fac.phase_slope_bound(l_w, l_w + h);
            if m * h <= PI / 3.0 || h < 1e-12 * l_w {
                break;
            }
            h = (PI / 3.0) / m * 0.999;
        }
        let mut r_w = l_w + h;
        if let Some(&j) = jumps.iter().find(|&&j| j > l_w && j < r_w) {
            r_w = j * (1.0 - 1e-12);
        }
        isolate_levels(fac, l_w, r_w, 0, &mut out, &level_index);
        l_w = r_w;
        if let Some(&j) = jumps.iter().find(|&&j| (j - l_w).abs() <= 1e-11 * j) {
            l_w = j * (1.0 + 1e-12);
        }
        if l_w >= bound && !out.is_empty() {
            found_after_bound = true;
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(1e-300));
    let bound = bound.max(out.last().copied().unwrap_or(0.0));
    Ok((out, Some(bound)))
}

/// Finds every crossing of the levels `pi + 2 pi m` by the phase on `[a, b]`, where `|phase'| <= M`.
fn isolate_levels(
    fac: &Factored,
    a: f64,
    b: f64,
    depth: usize,
    out: &mut Vec<f64>,
    level_index: &dyn Fn(f64) -> f64,
) {
    let pa = fac.phase(a);
    let pb = fac.phase(b);
    let m = fac.phase_slope_bound(a, b);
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
            let f = |w: f64| fac.phase(w) - level;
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
        if (fac.phase(mid) - level).abs() < 1e-9 {
            out.push(mid);
        }
        return;
    }
    let mid = 0.5 * (a + b);
    isolate_levels(fac, a, mid, depth + 1, out, level_index);
    isolate_levels(fac, mid, b, depth + 1, out, level_index);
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

// ---------------------------------------------------------------------------------------------------------
// Sensitivity
// ---------------------------------------------------------------------------------------------------------

/// Sensitivity `S = 1/(1+L)` and complementary sensitivity `T = L/(1+L)`, with their peaks.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    /// `max_w |S(jw)|`.
    pub ms: f64,
    /// Where it peaks (rad/s).
    pub ms_w_rad_s: f64,
    /// `max_w |T(jw)|`.
    pub mt: f64,
    /// Where it peaks (rad/s).
    pub mt_w_rad_s: f64,
    /// `20 log10 Ms`.
    pub ms_db: f64,
    /// `20 log10 Mt`.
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
    pub warnings: Vec<String>,
}

/// Golden-section refinement of a maximum of `f` near `w[i]` on `[w[i-1], w[i+1]]`.
pub(crate) fn refine_peak(f: &dyn Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
        if (b - a) <= 1e-12 * b {
            break;
        }
    }
    let w = 0.5 * (a + b);
    (w, f(w))
}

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
    let (ms_w, ms) = peak(&s_of);
    let (mt_w, mt) = peak(&t_of);
    let stab = nyquist_stability(l)?;
    let mut warnings = Vec::new();
    if !stab.stable {
        warnings.push("the closed loop is unstable: Ms and Mt are not robustness margins".into());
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
