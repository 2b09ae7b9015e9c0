//! Differential test of the crossings behind the margins: `freq::margins` against a dense logarithmic scan
//! of the frequency response itself, on seeded random loops `k prod(s - z)/prod(s - p) e^{-tau s}`, with a
//! third, high-precision arbiter where the two disagree.
//!
//! - **Scan** (the generated model): `ln|L|` and the continuous phase evaluated from the poles and zeros
//!   the loop was built from (not from the expanded polynomials the library sees), on 6 000 log-spaced
//!   frequencies over the features' range (and the asymptotes' unit-gain points) widened by four decades,
//!   plus, with a delay, a uniform grid of step `1/tau` up to the library's listing bound (so that the
//!   delay's phase moves by at most 1 rad between points). Every sign change of `ln|L|` and every passage
//!   of the phase through `pi (mod 2 pi)` is refined by bisection.
//! - **Arbiter** (the model the library was given): the expanded polynomials evaluated at `jw` by Horner's
//!   rule in double-double arithmetic (`qd`, about 32 digits), so that rounding in the evaluation plays no
//!   part.
//!
//! Checks: every scan crossing is in the library's list, within `1e-6 w + 3 rho`, where `rho` is the
//! conditioning tolerance: the measured difference between the generated and the given model at that
//! frequency (arbiter against scan, in `ln|L|` or in phase) divided by the slope of the crossing function.
//! Where `rho > 1e-7 w` the crossing is counted as ill-conditioned (the expanded coefficients determine it
//! only to `rho`). A scan crossing that is not listed is a failure unless the arbiter shows no crossing of
//! the given model near it (the rounding of the coefficients removed it; counted as dropped, with the
//! reason). Every listed crossing must satisfy its equation on the arbiter to a frequency error of `1e-9 w`,
//! the delay listing bound must be `10 max(features, 1/tau)` unless the library says it truncated the list,
//! and the headline margins must be the list's extremes. 500 loops by default (about 7 s of CPU in a debug
//! build); `SEIGYO_DIFF_CASES=N` runs N/5 loops (the table below is from N = 10 000).
//!
//! ## Disagreements of the former scan (2 000 loops, seed `0x5e16_0003`), and who was right
//!
//! | class | loops | crossings | arbiter's verdict | resolution |
//! | --- | --- | --- | --- | --- |
//! | dense delay crossings, gain crossover at 5e7 and 1e11 rad/s (`tau` 2.4e-3, 1.05e-3): the library stopped after 1 000 000 march steps (166 499 crossings, up to 4.3e8 and 9.9e8 rad/s) but claimed the bound 5.0e8 and 1.0e12 | 2 | 404 (all the scan could see past the stop) | the crossings exist: **library miss** (a bound it had not reached) | `freq`: the delay search is the shared `march`, at most `MAX_PHASE_CROSSINGS` (10 000) crossings; the bound is where the list is complete, and a warning says it was truncated |
//! | cluster of six zeros and four poles within 0.01 of -4.54: phase crossover listed at 8.389805 (`L = -7.787 - 0.0058i` on the arbiter), the scan and the arbiter have 8.398285 (`Im L = -1.7e-10`) | 1 | 1 (+1 listed crossing off its equation) | **library miss**: the factored phase was off by 7.4e-4 rad (the cluster's computed roots), and the final polish bracket (1e-3 relative) was too narrow to reach the true crossing | `freq::Checked`: the crossing searches use the factored response corrected by the polynomials wherever Horner's error bound is below the discrepancy |
//! | the generated model is not the given one (the expanded coefficients are rounded) | 1 + 1 | 1 compared at a conditioning tolerance above 1e-7 w; 1 scan crossing with no crossing of the given model near it | the arbiter sides with the library both times (the rounding of the coefficients moved or removed the crossing) | counted and printed: "compared at a conditioning tolerance", "dropped" |
//!
//! After the fixes, the same 2 000 loops (`SEIGYO_DIFF_CASES=10000`): 1 651 gain and 197 877 phase crossings
//! compared, 199 553 listed crossings checked on the arbiter, 10 listings truncated at 10 000, no disagreement.
//!
//! The former count of "377 disagreements on 425 loops" was the first loop of class 1 (the test stopped at
//! 20 failing loops, and one loop gave 377 lines); there were no disagreements from root clusters in the
//! gain crossovers.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use std::f64::consts::PI;
use std::io::Write;

mod common;
use common::Rng;

use num_complex::Complex;
use qd::Quad;
use seigyo::freq::{MAX_PHASE_CROSSINGS, MarginWarning, margins};
use seigyo::{C64, Poly, Tf};

type Cq = Complex<Quad>;

fn roots(rng: &mut Rng, count: usize, lo: f64, spread: f64, p_rhp: f64) -> Vec<C64> {
    let mut v = Vec::new();
    while v.len() < count {
        let mag = 10f64.powf(rng.range(lo, lo + spread));
        let sign = if rng.chance(p_rhp) { 1.0 } else { -1.0 };
        if count - v.len() >= 2 && rng.chance(0.4) {
            let zeta = rng.range(0.1, 0.95);
            let (re, im) = (sign * zeta * mag, mag * (1.0 - zeta * zeta).sqrt());
            v.push(C64::new(re, im));
            v.push(C64::new(re, -im));
        } else {
            v.push(C64::new(sign * mag, 0.0));
        }
    }
    v
}

/// The generated model, from its roots.
struct Loop {
    k: f64,
    zeros: Vec<C64>,
    poles: Vec<C64>,
    tau: f64,
}

impl Loop {
    fn log_mag(&self, w: f64) -> f64 {
        let s = C64::new(0.0, w);
        self.k.abs().ln() + self.zeros.iter().map(|z| (s - z).norm().ln()).sum::<f64>()
            - self.poles.iter().map(|p| (s - p).norm().ln()).sum::<f64>()
    }
    /// Continuous phase: each factor's argument is continuous in w (no root on the axis here).
    fn phase(&self, w: f64) -> f64 {
        // continuous in w: a root right of the axis turns from -pi/2 to -3pi/2 through -pi
        let arg = |z: &C64| {
            if z.re > 0.0 {
                -PI - ((w - z.im) / z.re).atan()
            } else {
                (w - z.im).atan2(-z.re)
            }
        };
        let base = if self.k < 0.0 { -PI } else { 0.0 };
        base + self.zeros.iter().map(arg).sum::<f64>()
            - self.poles.iter().map(arg).sum::<f64>()
            - w * self.tau
    }
    /// `d ln|L(jw)|/dw = sum (w - Im z)/|jw - z|^2` over zeros minus poles.
    fn log_mag_slope(&self, w: f64) -> f64 {
        let t = |z: &C64| (w - z.im) / ((w - z.im).powi(2) + z.re * z.re);
        self.zeros.iter().map(t).sum::<f64>() - self.poles.iter().map(t).sum::<f64>()
    }
    /// `d arg L(jw)/dw = sum (-Re z)/|jw - z|^2` over zeros minus poles, minus `tau`.
    fn phase_slope(&self, w: f64) -> f64 {
        let t = |z: &C64| -z.re / ((w - z.im).powi(2) + z.re * z.re);
        self.zeros.iter().map(t).sum::<f64>() - self.poles.iter().map(t).sum::<f64>() - self.tau
    }
}

/// The given model (the expanded polynomials the library sees), evaluated in double-double.
struct Given<'a> {
    num: &'a Poly,
    den: &'a Poly,
    tau: f64,
}

fn horner_dd(p: &Poly, w: f64) -> Cq {
    let z = Quad::from(0.0);
    let s = Cq::new(z, Quad::from(w));
    p.raw()
        .iter()
        .fold(Cq::new(z, z), |acc, &c| acc * s + Cq::new(Quad::from(c), z))
}

impl Given<'_> {
    /// `L(jw)` (the rational part in double-double, rounded once; the delay factor in f64).
    fn eval(&self, w: f64) -> C64 {
        let (n, d) = (horner_dd(self.num, w), horner_dd(self.den, w));
        let q = n * d.conj();
        let dd = d.norm_sqr();
        C64::new((q.re / dd).0, (q.im / dd).0) * C64::from_polar(1.0, -w * self.tau)
    }
    fn log_mag(&self, w: f64) -> f64 {
        let (n, d) = (horner_dd(self.num, w), horner_dd(self.den, w));
        0.5 * (n.norm_sqr() / d.norm_sqr()).0.ln()
    }
    /// A sign change of `Im L` with `Re L < 0` on `[a, b]` (a crossing of the negative real axis).
    fn phase_crossing_in(&self, a: f64, b: f64) -> bool {
        let (va, vb) = (self.eval(a), self.eval(b));
        (va.im < 0.0) != (vb.im < 0.0) && va.re < 0.0 && vb.re < 0.0
    }
    fn gain_crossing_in(&self, a: f64, b: f64) -> bool {
        (self.log_mag(a) < 0.0) != (self.log_mag(b) < 0.0)
    }
}

fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m
        } else {
            b = m
        }
        if b - a <= 1e-15 * b {
            break;
        }
    }
    0.5 * (a + b)
}

fn nearest(list: &[f64], w: f64) -> f64 {
    list.iter()
        .copied()
        .min_by(|a, b| (a - w).abs().total_cmp(&(b - w).abs()))
        .unwrap_or(f64::NAN)
}

#[derive(Default)]
struct Counts {
    loops: usize,
    gain: usize,
    phase: usize,
    listed: usize,
    ill_conditioned: usize,
    dropped_rounding: usize,
    truncated: usize,
    flagged: usize,
    skipped_build: usize,
}

#[test]
fn margins_agree_with_a_dense_scan() {
    let count = std::env::var("SEIGYO_DIFF_CASES")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .map(|n| n / 5)
        .unwrap_or(500);
    let mut rng = Rng(0x5e16_0003);
    let mut failures: Vec<String> = Vec::new();
    let mut c = Counts::default();
    while c.loops < count {
        let top = if rng.chance(0.7) { 6 } else { 14 };
        let n = 1 + rng.below(top);
        let spread = if rng.chance(0.4) {
            rng.range(0.0, 8.0)
        } else {
            rng.range(0.0, 2.0)
        };
        let lo = rng.range(-2.0, 1.0);
        let p_rhp = if rng.chance(0.2) { 0.3 } else { 0.0 };
        let poles = roots(&mut rng, n, lo, spread, p_rhp);
        let m = if rng.chance(0.2) { n } else { rng.below(n) };
        let z_rhp = if rng.chance(0.3) { 0.5 } else { 0.0 };
        let zeros = roots(&mut rng, m, lo, spread, z_rhp);
        let tau = if rng.chance(0.5) {
            10f64.powf(rng.range(-2.0, 0.5)) / 10f64.powf(lo + 0.5 * spread)
        } else {
            0.0
        };
        let mut lp = Loop {
            k: 1.0,
            zeros,
            poles,
            tau,
        };
        let wf = 10f64.powf(rng.range(lo - 0.5, lo + spread + 0.5));
        lp.k = 10f64.powf(rng.range(-1.0, 1.0)) / lp.log_mag(wf).exp();
        if rng.chance(0.25) {
            lp.k = -lp.k;
        }
        let num = Poly::from_roots(&lp.zeros, lp.k);
        let den = Poly::from_roots(&lp.poles, 1.0);
        let Ok(g) = Tf::with_delay(num.clone(), den.clone(), tau) else {
            c.skipped_build += 1;
            continue;
        };
        let given = Given {
            num: &num,
            den: &den,
            tau,
        };
        let text = format!(
            "L = {g} (k {:e}, zeros {:?}, poles {:?})",
            lp.k, lp.zeros, lp.poles
        );
        c.loops += 1;
        let mg = match margins(&g) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{text}: margins failed: {e}"));
                continue;
            }
        };
        let gains: Vec<f64> = mg.crossings.gain.iter().map(|c| c.w_rad_s).collect();
        let phases: Vec<f64> = mg.crossings.phase.iter().map(|c| c.w_rad_s).collect();
        let mut fail = Vec::new();
        // Scan range: the roots' magnitudes, 1/tau, and where the asymptotes |k| w^(m-n) reach 1.
        let mut mags: Vec<f64> = lp
            .zeros
            .iter()
            .chain(lp.poles.iter())
            .map(|z| z.norm())
            .collect();
        let rel = lp.poles.len() as i32 - lp.zeros.len() as i32;
        if rel > 0 {
            mags.push(lp.k.abs().powf(1.0 / rel as f64));
        }
        let fmin = mags.iter().cloned().fold(f64::INFINITY, f64::min);
        let fmax = mags.iter().cloned().fold(0.0, f64::max);
        let (a, mut b) = (fmin * 1e-4, fmax * 1e4);
        // The listing bound: 10 max(features, 1/tau), unless the library says it truncated the list.
        let bound = mg.phase_crossover_bound_rad_s.unwrap_or(f64::INFINITY);
        let truncated = mg
            .warnings
            .iter()
            .any(|w| matches!(w, MarginWarning::PhaseListedTo { .. }));
        if tau > 0.0 {
            let feat = lp
                .zeros
                .iter()
                .chain(lp.poles.iter())
                .map(|z| z.norm())
                .fold(1.0 / tau, f64::max);
            if truncated {
                c.truncated += 1;
                if phases.len() != MAX_PHASE_CROSSINGS {
                    fail.push(format!(
                        "truncation warning with {} crossings listed",
                        phases.len()
                    ));
                }
            } else if bound.is_nan() || bound < 9.0 * feat {
                fail.push(format!(
                    "listing bound {bound:e} below 10 x the highest feature {feat:e}"
                ));
            }
            b = b.max(bound);
        }
        let npts = 6000;
        let mut w: Vec<f64> = (0..npts)
            .map(|i| a * (b / a).powf(i as f64 / (npts - 1) as f64))
            .collect();
        if tau > 0.0 {
            let top = bound.min(b);
            let k = (top * tau).ceil() as usize;
            w.extend((1..k).map(|i| i as f64 / tau).filter(|&x| x > a));
            w.sort_by(f64::total_cmp);
        }
        let gm: Vec<f64> = w.iter().map(|&x| lp.log_mag(x)).collect();
        let ph: Vec<f64> = w.iter().map(|&x| lp.phase(x)).collect();
        for i in 1..w.len() {
            if (gm[i - 1] > 0.0) != (gm[i] > 0.0) {
                let wc = bisect(&|x| lp.log_mag(x), w[i - 1], w[i]);
                c.gain += 1;
                let rho = (given.log_mag(wc) - lp.log_mag(wc)).abs() / lp.log_mag_slope(wc).abs();
                if rho > 1e-7 * wc {
                    c.ill_conditioned += 1;
                }
                let tol = 1e-6 * wc + 3.0 * rho;
                if (nearest(&gains, wc) - wc).abs() > tol {
                    if given.gain_crossing_in(wc - tol, wc + tol) {
                        fail.push(format!(
                            "gain crossover at {wc:.9e} missed (nearest listed {:e}, tolerance {tol:e})",
                            nearest(&gains, wc)
                        ));
                    } else {
                        c.dropped_rounding += 1;
                    }
                }
            }
            let ka = ((ph[i - 1] - PI) / (2.0 * PI)).floor();
            let kb = ((ph[i] - PI) / (2.0 * PI)).floor();
            if ka != kb && w[i] < bound {
                let level = PI + 2.0 * PI * ka.max(kb);
                let wc = bisect(&|x| lp.phase(x) - level, w[i - 1], w[i]);
                c.phase += 1;
                let v = given.eval(wc);
                let dphi = (v / C64::from_polar(1.0, lp.phase(wc))).arg();
                let rho = dphi.abs() / lp.phase_slope(wc).abs();
                if rho > 1e-7 * wc {
                    c.ill_conditioned += 1;
                }
                let tol = 1e-6 * wc + 3.0 * rho;
                if (nearest(&phases, wc) - wc).abs() > tol {
                    if given.phase_crossing_in(wc - tol, wc + tol) {
                        fail.push(format!(
                            "phase crossover at {wc:.9e} missed (nearest listed {:e}, tolerance {tol:e})",
                            nearest(&phases, wc)
                        ));
                    } else {
                        c.dropped_rounding += 1;
                    }
                }
            }
        }
        // Every listed crossing satisfies its equation on the given model (frequency error 1e-9 w).
        for &wc in &gains {
            c.listed += 1;
            let e = 1e-9 * wc;
            if !given.gain_crossing_in(wc - e, wc + e) && given.log_mag(wc).abs() > 1e-13 {
                fail.push(format!(
                    "listed gain crossover {wc:e} has ln|L| = {:e} on the given model",
                    given.log_mag(wc)
                ));
            }
        }
        for &wc in phases.iter().filter(|w| w.is_finite() && **w > 0.0) {
            c.listed += 1;
            let e = 1e-9 * wc;
            let v = given.eval(wc);
            let on_axis = v.re < 0.0 && v.im.abs() <= 1e-13 * v.norm();
            if !(given.phase_crossing_in(wc - e, wc + e) || on_axis) {
                fail.push(format!(
                    "listed phase crossover {wc:e} has L = {v} on the given model"
                ));
            }
        }
        // Headline margins = extremes of the list.
        if let Some(pm) = mg.phase_margin_deg {
            let best = mg
                .crossings
                .gain
                .iter()
                .map(|c| c.phase_margin_deg.abs())
                .fold(f64::INFINITY, f64::min);
            if (pm.abs() - best).abs() > 1e-12 * best.max(1.0) {
                fail.push(format!("headline PM {pm} is not the smallest |PM| {best}"));
            }
        }
        if let Some(gmh) = mg.gain_margin {
            let best = mg
                .crossings
                .phase
                .iter()
                .map(|c| c.gain_margin.ln().abs())
                .filter(|x| x.is_finite())
                .fold(f64::INFINITY, f64::min);
            if (gmh.ln().abs() - best).abs() > 1e-12 * best.max(1.0) {
                fail.push(format!(
                    "headline GM {gmh} is not the one closest to 1 (|ln| {best})"
                ));
            }
        }
        if mg
            .warnings
            .iter()
            .any(|w| matches!(w, MarginWarning::IllConditioned { .. }))
        {
            c.flagged += 1;
        }
        if !fail.is_empty() {
            let n = fail.len();
            fail.truncate(5);
            failures.push(format!("{text}: {n} disagreements: {}", fail.join("; ")));
        }
    }
    let _ = writeln!(
        std::io::stderr(),
        "margins vs dense scan: {} loops ({} not built), crossings compared: {} gain and {} phase found by the scan, {} listed checked on the double-double model; {} compared at a conditioning tolerance above 1e-7 w, {} dropped (no crossing of the given model there: the coefficients' rounding removed it), {} listings truncated at {MAX_PHASE_CROSSINGS}, {} loops flagged ill-conditioned by the library; {} loops disagree",
        c.loops,
        c.skipped_build,
        c.gain,
        c.phase,
        c.listed,
        c.ill_conditioned,
        c.dropped_rounding,
        c.truncated,
        c.flagged,
        failures.len()
    );
    for f in failures.iter().take(5) {
        let _ = writeln!(std::io::stderr(), "  {f}");
    }
    assert!(failures.is_empty(), "{} loops disagree", failures.len());
}
