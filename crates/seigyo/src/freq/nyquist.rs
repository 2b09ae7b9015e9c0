//! Closed-loop stability by the Nyquist criterion (the argument principle on the Nyquist contour), with the
//! delays exact.
//!
//! For a loop with a polynomial denominator, `L(s) = sum_k N_k(s)/D(s) e^{-tau_k s}`, every term is used in
//! factored form, `k_k prod(s - z_i)/prod(s - p_j)`, so that neither the evaluation nor the bounds depend on
//! the spread of the coefficients (poles over many decades, `1e-300 s + 1`).
//!
//! The count. Let `f = 1 + L`, `c = 1 + sum` of the high-frequency gains of the undelayed biproper terms and
//! `rho = sum |k|` of the delayed biproper ones. Beyond a radius `W` (found from a bound of the strictly
//! proper rest, [`LoopFactors::tail_bound`]) `f` stays in the disk `|f - c| <= rho + delta < |c|` on the
//! closed right half-plane, so the large arc changes `arg f` by `2 arg(f(jW)/c)` exactly (principal value).
//! With `Delta` the continuous change of `arg f` from `0` to `jW` along the (indented) axis, the conjugate
//! symmetry gives `Z - P = (arg(f(jW)/c) - Delta) / pi` (argument principle, counter-clockwise contour).
//! When `rho >= |c|` the closed loop is neutral with a difference operator that is not (provably) stable,
//! and when `c = 0` it is not well posed (`1 + L(j inf) = 0`): both are reported as not stable with the
//! reason.

use core::f64::consts::PI;

use serde::Serialize;

use super::Factored;
use crate::delay::QuasiPoly;
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;
use crate::tf::Tf;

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
    /// Why, in words, when the count alone does not tell (neutral loop, pole on the axis, ill-posed, ...).
    pub reason: Option<String>,
}

impl NyquistStability {
    fn not_stable(p: i64, axis: Vec<f64>, why: String) -> Self {
        NyquistStability {
            open_loop_rhp_poles: p,
            open_loop_imaginary_poles_rad_s: axis,
            encirclements_cw: 0,
            closed_loop_rhp_poles: None,
            stable: false,
            reason: Some(why),
        }
    }
}

/// Upper bound of `sum_i |c_i| r^i` for a polynomial (for bounds on a circle of radius `r`).
fn abs_poly_at(p: &Poly, r: f64) -> f64 {
    p.raw().iter().fold(0.0, |acc, c| acc * r + c.abs())
}

/// One sample of the integrand: `f`, and, on the imaginary axis of a loop with delays, the split
/// `f = u + v` into the undelayed part `u = 1 + sum_{tau=0} L_k` and the delayed one, with
/// `ratio = sum_{tau>0} |L_k| / |u|` (`inf` when no split is available).
#[derive(Clone, Copy)]
struct Sample {
    f: C64,
    u: C64,
    ratio: f64,
}

/// What the argument integration needs of a function.
trait ArgFn {
    /// The sample at `s`; `on_axis` when `s = j Im s` exactly.
    fn sample(&self, s: C64, on_axis: bool) -> Sample;
    /// Longest step from `j w` in the general mode (the principal increment of `arg f` must stay small).
    fn max_step(&self, w: f64) -> f64;
    /// In a zone where `ratio < 1`: the longest step from `j w` over which `ratio` provably stays below 1
    /// (a bound of `|d ln ratio / dw|`), and the rational part rotates by less than about 0.4 rad.
    fn safe_step(&self, w: f64, ratio: f64) -> f64;
}

/// Hard limit on evaluations of one argument integration.
const MAX_STEPS: usize = 4_000_000;

/// Accumulates the continuous change of `arg f(s)` along the upper imaginary axis from `0` to `j w_end`,
/// indented to the right (radius `rho`) around the points `j b` in `indent` (poles of `f` on the axis,
/// `b >= 0`; `b = 0` gives a quarter circle starting on the positive real axis). General steps keep the
/// principal increment below 0.4 rad. Where the delayed part is provably smaller than the undelayed one
/// (`ratio < 1` on the whole step), `arg f = arg u + arg(f/u)` with `Re(f/u) > 0`, so the second increment is
/// exact whatever its size and the step only has to resolve the rational part (a long delay then costs
/// nothing there). Fails if `f` vanishes on the path.
fn accumulate_arg(g: &dyn ArgFn, indent: &[f64], w_end: f64) -> Result<(f64, C64)> {
    let scale = w_end.max(1e-300);
    let rho_of = |b: f64| 1e-7 * b.max(1e-3 * scale).max(1e-300);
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
    let mut guard = 0usize;
    for (is_arc, b, t0, t1) in pieces {
        let rho = rho_of(b);
        let at = |t: f64| -> C64 {
            if is_arc {
                C64::new(0.0, b) + rho * C64::new(t.cos(), t.sin())
            } else {
                C64::new(0.0, t)
            }
        };
        let sample = |t: f64| g.sample(at(t), !is_arc);
        let bad = |z: C64| !(z.norm_sqr() > 0.0) || !z.re.is_finite() || !z.im.is_finite();
        let vanishes = |s: C64| {
            Error::Numerical(format!(
                "the function vanishes on the imaginary axis near s = {:.6e}j (a closed-loop pole on the axis)",
                s.im
            ))
        };
        let mut t = t0;
        let mut st = sample(t);
        if bad(st.f) {
            return Err(Error::Numerical(format!(
                "the function vanishes or is singular at s = {}",
                at(t)
            )));
        }
        last = st.f;
        let span = t1 - t0;
        if span <= 0.0 {
            continue;
        }
        let mut h = if is_arc {
            span / 32.0
        } else {
            g.max_step(t).min(span / 8.0).max(span * 1e-9)
        };
        while t < t1 {
            guard += 1;
            if guard % 4096 == 0 {
                crate::cancel::check()?;
            }
            if guard > MAX_STEPS {
                return Err(Error::Numerical(format!(
                    "the argument integration needs more than {MAX_STEPS} steps (up to {w_end:.4e} rad/s)"
                )));
            }
            let general = if is_arc { span / 6.0 } else { g.max_step(t) };
            let safe = if !is_arc && st.ratio < 1.0 {
                g.safe_step(t, st.ratio)
            } else {
                0.0
            };
            h = h.min(general.max(safe)).min(t1 - t);
            let tn = t + h;
            let sn = sample(tn);
            let small = h <= 1e-13 * (1.0 + t.abs());
            if bad(sn.f) {
                if small {
                    return Err(vanishes(at(t)));
                }
                h /= 2.0;
                continue;
            }
            let d = if h <= safe && sn.ratio < 1.0 {
                // arg f = arg u + arg(f/u), Re(f/u) > 0 on the whole step.
                let du = (sn.u * st.u.conj()).arg();
                if du.abs() > 0.4 && !small {
                    h /= 2.0;
                    continue;
                }
                du + ((sn.f / sn.u) * (st.f / st.u).conj()).arg()
            } else {
                // arg(f_new / f_old) without the division: arg(f_new * conj(f_old)).
                let d = (sn.f * st.f.conj()).arg();
                if d.abs() > 0.4 {
                    if small {
                        return Err(vanishes(at(t)));
                    }
                    h /= 2.0;
                    continue;
                }
                d
            };
            total += d;
            t = tn;
            st = sn;
            h *= 1.6;
        }
        last = st.f;
    }
    Ok((total, last))
}

/// `Z - P` from the argument principle (module docs): `(arg(f(jW)/c) - Delta)/pi`.
fn rhp_excess(g: &dyn ArgFn, indent: &[f64], w_end: f64, c: C64) -> Result<i64> {
    let (delta, f_end) = accumulate_arg(g, indent, w_end)?;
    let x = ((f_end / c).arg() - delta) / PI;
    let k = x.round();
    if (x - k).abs() > 0.05 {
        return Err(Error::Numerical(format!(
            "winding number {x:.3} is not an integer"
        )));
    }
    Ok(k as i64)
}

/// The general step cap: resolve the rotation of the delays and of roots near the axis.
fn general_cap(w: f64, w_lo: f64, tau_max: f64, roots: &[C64]) -> f64 {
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

/// `a / b` by Smith's algorithm (Smith, CACM 5, 1962): no intermediate `|b|^2`, so no overflow for
/// `|b|` up to the largest float.
fn cdiv(a: C64, b: C64) -> C64 {
    if b.re.abs() >= b.im.abs() {
        if b.re == 0.0 {
            return a / b;
        }
        let r = b.im / b.re;
        let d = b.re + b.im * r;
        C64::new((a.re + a.im * r) / d, (a.im - a.re * r) / d)
    } else {
        let r = b.re / b.im;
        let d = b.re * r + b.im;
        C64::new((a.re * r + a.im) / d, (a.im * r - a.re) / d)
    }
}

/// One term `k prod_i (s - z_i) / prod_j (s - p_j) e^{-tau s}` of a loop (the poles are shared).
#[derive(Clone, Debug)]
struct Term {
    k: f64,
    zeros: Vec<C64>,
    tau: f64,
}

/// A loop with a polynomial denominator, factored: `L(s) = sum_k Term_k(s)`.
#[derive(Clone, Debug)]
pub(crate) struct LoopFactors {
    poles: Vec<C64>,
    terms: Vec<Term>,
    /// Roots of `D + sum_{tau=0} N_k` (zeros of the undelayed part `u = 1 + sum_{tau=0} L_k`), when the
    /// loop has delayed terms.
    u_zeros: Vec<C64>,
    /// Every root that shapes the response (poles, zeros, zeros of `u`): for step control.
    all_roots: Vec<C64>,
    tau_max: f64,
    w_lo: f64,
}

impl LoopFactors {
    /// Factors `l` (polynomial denominator). `pre` reuses a factorisation of a one-term loop.
    pub(crate) fn new(l: &Tf, pre: Option<&Factored>) -> Result<Option<LoopFactors>> {
        let Some(d) = l.den().as_poly() else {
            return Ok(None);
        };
        let n = d.degree();
        let poles = match pre {
            Some(f) => f.poles.clone(),
            None => d.roots()?,
        };
        let mut terms = Vec::new();
        for (tau, p) in l.num().terms() {
            if p.is_zero() {
                continue;
            }
            if p.degree() > n {
                return Err(Error::Unsupported(format!(
                    "the loop {l} is improper (more zeros than poles)"
                )));
            }
            let zeros = match pre {
                Some(f) if l.num().terms().len() == 1 => f.zeros.clone(),
                _ => p.roots()?,
            };
            terms.push(Term {
                k: p.leading() / d.leading(),
                zeros,
                tau: *tau,
            });
        }
        let delayed = terms.iter().any(|t| t.tau > 0.0);
        let u_zeros = if delayed {
            let mut q = d.clone();
            for (tau, p) in l.num().terms() {
                if *tau == 0.0 {
                    q = &q + p;
                }
            }
            q.roots()?
        } else {
            Vec::new()
        };
        let mut all_roots: Vec<C64> = poles.clone();
        for t in &terms {
            all_roots.extend(t.zeros.iter().copied());
        }
        all_roots.extend(u_zeros.iter().copied());
        let tau_max = terms.iter().map(|t| t.tau).fold(0.0, f64::max);
        let w_lo = all_roots
            .iter()
            .map(|z| z.norm())
            .filter(|m| *m > 0.0)
            .chain(terms.iter().filter(|t| t.tau > 0.0).map(|t| 1.0 / t.tau))
            .fold(f64::INFINITY, f64::min)
            .min(1.0)
            * 1e-2;
        Ok(Some(LoopFactors {
            poles,
            terms,
            u_zeros,
            all_roots,
            tau_max,
            w_lo,
        }))
    }

    /// The rational part of a term at `s`, zeros paired with poles so that no partial product overflows
    /// (and each quotient by Smith's scaled division: `1e300/(1e300 + 0j)` is 1, not NaN).
    fn term_rational(&self, t: &Term, s: C64) -> C64 {
        let mut r = C64::new(t.k, 0.0);
        for (i, p) in self.poles.iter().enumerate() {
            match t.zeros.get(i) {
                Some(z) => r *= cdiv(s - z, s - p),
                None => r = cdiv(r, s - p),
            }
        }
        r
    }

    /// `1 + L(s)`, split into undelayed and delayed parts on the axis.
    fn sample_at(&self, s: C64, on_axis: bool) -> Sample {
        let mut u = C64::new(1.0, 0.0);
        let mut v = C64::new(0.0, 0.0);
        let mut vmag = 0.0;
        for t in &self.terms {
            let r = self.term_rational(t, s);
            if t.tau == 0.0 {
                u += r;
            } else {
                vmag += r.norm();
                v += r * (-t.tau * s).exp();
            }
        }
        let ratio = if on_axis && self.tau_max > 0.0 {
            vmag / u.norm()
        } else {
            f64::INFINITY
        };
        Sample { f: u + v, u, ratio }
    }

    /// High-frequency data: `c = 1 + sum` of undelayed biproper gains and `rho = sum |k|` of delayed ones.
    fn at_infinity(&self) -> (f64, f64) {
        let n = self.poles.len();
        let mut c = 1.0;
        let mut rho = 0.0;
        for t in self.terms.iter().filter(|t| t.zeros.len() == n) {
            if t.tau == 0.0 {
                c += t.k;
            } else {
                rho += t.k.abs();
            }
        }
        (c, rho)
    }

    /// For `R > max |p_j|`: a bound of `|L(s) - (biproper gains) e^{-tau s}|` on `|s| >= R`, `Re s >= 0`.
    /// Each term is `k prod (1 + (p_i - z_i)/(s - p_i)) prod_{i > m} 1/(s - p_i)`, and
    /// `|prod(1 + a_i) - 1| <= prod(1 + |a_i|) - 1` with `|a_i| <= |p_i - z_i| / (R - |p_i|)`; every factor
    /// decreases with `R`, so the bound holds on the whole outside of the circle.
    fn tail_bound(&self, r: f64) -> f64 {
        let n = self.poles.len();
        let mut total = 0.0;
        for t in &self.terms {
            let mut b = t.k.abs();
            for (i, p) in self.poles.iter().enumerate() {
                let gap = r - p.norm();
                match t.zeros.get(i) {
                    Some(z) => b *= 1.0 + (p - z).norm() / gap,
                    None => b /= gap,
                }
            }
            if t.zeros.len() == n {
                b -= t.k.abs();
            }
            total += b.max(0.0);
        }
        total
    }

    /// Smallest `R` (by doubling, then a few bisections) with `tail_bound(R) <= delta`.
    fn radius_for(&self, delta: f64) -> Result<f64> {
        let pmax = self.poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let feat = self
            .all_roots
            .iter()
            .map(|z| z.norm())
            .chain(
                self.terms
                    .iter()
                    .filter(|t| t.tau > 0.0)
                    .map(|t| 1.0 / t.tau),
            )
            .fold(0.0, f64::max);
        let mut r = (2.0 * pmax).max(feat).max(1e-300);
        if r == 1e-300 {
            r = 1.0;
        }
        for _ in 0..2200 {
            if r.is_infinite() {
                break;
            }
            if self.tail_bound(r) <= delta {
                return Ok(r);
            }
            r *= 2.0;
        }
        Err(Error::Numerical(
            "could not bound the loop at high frequency".into(),
        ))
    }
}

impl ArgFn for LoopFactors {
    fn sample(&self, s: C64, on_axis: bool) -> Sample {
        self.sample_at(s, on_axis)
    }
    fn max_step(&self, w: f64) -> f64 {
        general_cap(w, self.w_lo, self.tau_max, &self.all_roots)
    }
    fn safe_step(&self, w: f64, ratio: f64) -> f64 {
        // |d ln ratio/dw| <= max_k sum_{z in N_k} 1/|jw - z| + 2 sum_p 1/|jw - p| + sum_{u zeros} 1/|jw - z|;
        // a step of at most half the smallest distance keeps every distance above half its value.
        let s = C64::new(0.0, w);
        let mut dmin = f64::INFINITY;
        let mut lam = 0.0;
        let mut add = |z: &C64, weight: f64| {
            let d = (s - z).norm();
            dmin = dmin.min(d);
            lam += weight / d;
        };
        for p in &self.poles {
            add(p, 2.0);
        }
        for t in self.terms.iter().filter(|t| t.tau > 0.0) {
            for z in &t.zeros {
                add(z, 1.0);
            }
        }
        for z in &self.u_zeros {
            add(z, 1.0);
        }
        if !(dmin > 0.0) {
            return 0.0;
        }
        let by_ratio = if lam > 0.0 {
            0.9 * (-ratio.ln()) / (2.0 * lam)
        } else {
            f64::INFINITY
        };
        // and arg u turns by at most sum h/d <= 0.4
        let by_rot = if lam > 0.0 { 0.2 / lam } else { f64::INFINITY };
        (0.5 * dmin).min(by_ratio).min(by_rot)
    }
}

/// A plain function for the argument integration (no split).
struct Plain<'a> {
    f: &'a dyn Fn(C64) -> C64,
    cap: &'a dyn Fn(f64) -> f64,
}

impl ArgFn for Plain<'_> {
    fn sample(&self, s: C64, _on_axis: bool) -> Sample {
        let f = (self.f)(s);
        Sample {
            f,
            u: f,
            ratio: f64::INFINITY,
        }
    }
    fn max_step(&self, w: f64) -> f64 {
        (self.cap)(w)
    }
    fn safe_step(&self, _w: f64, _ratio: f64) -> f64 {
        0.0
    }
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

/// Nyquist criterion for the unity-feedback loop with open loop `l`, valid with exact delays.
///
/// `P` is counted from the open-loop poles (roots of a polynomial denominator, or the argument principle on
/// a quasi-polynomial one). `N` is the winding of `1 + L(jw)` on the Nyquist contour, indented around
/// imaginary-axis poles (module docs for the formula). A closed loop of neutral type whose difference
/// operator is not provably stable (`sum |k_tau| >= |1 + k_0|` for the high-frequency gains) has roots
/// accumulating on or right of the axis (Hale & Verduyn Lunel 1993, §9.1); a loop with `1 + L(j inf) = 0`
/// is not well posed. Both are reported as not stable.
pub fn nyquist_stability(l: &Tf) -> Result<NyquistStability> {
    nyquist_stability_with(l, None)
}

/// [`nyquist_stability`] reusing a factorisation the caller already has.
pub(crate) fn nyquist_stability_with(l: &Tf, pre: Option<&Factored>) -> Result<NyquistStability> {
    if !l.is_proper() {
        return Err(Error::Unsupported(format!(
            "the loop {l} is improper (more zeros than poles): the Nyquist criterion needs a proper loop"
        )));
    }
    let Some(lf) = LoopFactors::new(l, pre)? else {
        return nyquist_internal_delays(l);
    };
    // Open-loop poles.
    let tol = |z: &C64| 1e-9 * z.norm().max(1e-300).max(lf.w_lo * 1e-3);
    let p_rhp = lf.poles.iter().filter(|z| z.re > tol(z)).count() as i64;
    let mut axis: Vec<f64> = lf
        .poles
        .iter()
        .filter(|z| z.re.abs() <= tol(z) && z.im >= 0.0)
        .map(|z| z.im)
        .collect();
    axis.sort_by(f64::total_cmp);
    axis.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * a.abs().max(1e-300));
    let (c, rho) = lf.at_infinity();
    let big = 1.0
        + lf.terms
            .iter()
            .filter(|t| t.zeros.len() == lf.poles.len())
            .map(|t| t.k.abs())
            .sum::<f64>();
    if rho == 0.0 && c.abs() <= 1e-12 * big {
        return Ok(NyquistStability::not_stable(
            p_rhp,
            axis,
            "1 + L(j inf) = 0: the closed loop is not well posed (improper: L -> -1 at high frequency)".into(),
        ));
    }
    if rho > 0.0 && rho >= c.abs() * (1.0 - 1e-12) {
        let single = lf
            .terms
            .iter()
            .filter(|t| t.tau > 0.0 && t.zeros.len() == lf.poles.len())
            .count()
            == 1;
        let what = if single {
            "its difference operator has spectral radius"
        } else {
            "the bound sum |k_tau| / |1 + k_0| of its difference operator's spectral radius is"
        };
        return Ok(NyquistStability::not_stable(
            p_rhp,
            axis,
            format!(
                "the closed loop is of neutral type and {what} {:.4} >= 1 (|L(j inf)| reaches |1 + L_0(inf)|): infinitely many roots approach or cross the imaginary axis",
                rho / c.abs()
            ),
        ));
    }
    let delta = (c.abs() - rho) / 2.0;
    let w_end = lf.radius_for(delta)?;
    match rhp_excess(&lf, &axis, w_end, C64::new(c, 0.0)) {
        Ok(excess) => {
            let z = excess + p_rhp;
            if z < 0 {
                return Err(Error::Numerical(format!(
                    "the Nyquist count gave a negative number of closed-loop poles ({z}); the open-loop poles are not resolved"
                )));
            }
            Ok(NyquistStability {
                open_loop_rhp_poles: p_rhp,
                open_loop_imaginary_poles_rad_s: axis,
                encirclements_cw: excess,
                closed_loop_rhp_poles: Some(z),
                stable: z == 0,
                reason: None,
            })
        }
        Err(e) => Ok(NyquistStability::not_stable(
            p_rhp,
            axis,
            format!("not asymptotically stable: {e}"),
        )),
    }
}

/// The Nyquist count for a loop whose denominator has delays (an internal delay in the open loop):
/// `1 + L = (D + N)/D`, so the encirclements of `-1` are `N = Z - P` with `Z` and `P` the right-half-plane
/// zeros of the quasi-polynomials `D + N` and `D`, each counted by the argument principle
/// ([`rhp_zeros_quasi`]).
fn nyquist_internal_delays(l: &Tf) -> Result<NyquistStability> {
    let p = match rhp_zeros_quasi(l.den()) {
        Ok(p) => p,
        Err(e) => {
            return Ok(NyquistStability::not_stable(
                0,
                Vec::new(),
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
        Err(e) => Ok(NyquistStability::not_stable(
            p,
            Vec::new(),
            format!("not asymptotically stable: {e}"),
        )),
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
    let roots = p0.roots()?;
    let w0 = roots.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let w_end = radius_for_bound(&refs, &sp1n, delta, w0)? * 1.5;
    let tau_max = q.delays().iter().cloned().fold(0.0, f64::max);
    let cap = |w: f64| general_cap(w, 1e-3, tau_max, &roots);
    let f = |s: C64| q.eval(s) / ((s + 1.0).powi(n as i32) * lead);
    rhp_excess(&Plain { f: &f, cap: &cap }, &[], w_end, C64::new(1.0, 0.0))
}
