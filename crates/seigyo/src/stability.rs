//! Stability of delay systems: the rightmost roots of a characteristic quasi-polynomial
//! `q(s) = sum_k p_k(s) exp(-tau_k s)`, the spectral abscissa, the neutral difference operator, and a verdict.
//!
//! Method. Candidates come from a rational model of the equation: every `exp(-tau s)` is replaced by its
//! `[N/N]` Padé approximant and the numerators are cleared, giving a polynomial whose roots near the origin
//! (`|tau s|` well inside the approximant's accurate disk) approximate the true roots. Each candidate is then
//! refined by Newton's method on the *exact* quasi-polynomial and kept only if it converges to a small
//! residual; spurious roots of the approximation are discarded that way. Completeness is then checked by an
//! independent count: the number of zeros right of a vertical line between the last reported root and the
//! next is counted by the argument principle on the shifted quasi-polynomial `q(s + sigma)`
//! ([`crate::freq::rhp_zeros_quasi`]); if the counts differ the Padé order is raised.

use serde::Serialize;

use crate::delay::{DelayClass, QuasiPoly};
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;

/// Coefficients of the Padé polynomial `P_N(x) = sum_k (2N-k)! N! / ((2N)! k! (N-k)!) x^k`, so that
/// `exp(-x) ≈ P_N(-x) / P_N(x)` (ascending powers).
fn pade_poly(n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n + 1];
    c[0] = 1.0;
    for k in 1..=n {
        // ratio c_k / c_{k-1} = (N - k + 1) / (k (2N - k + 1))
        c[k] = c[k - 1] * (n - k + 1) as f64 / (k as f64 * (2 * n - k + 1) as f64);
    }
    c
}

/// `P_N(tau s)` (sign = +1) or `P_N(-tau s)` (sign = -1) as a polynomial in `s`, descending.
fn pade_in_s(n: usize, tau: f64, sign: f64) -> Poly {
    let c = pade_poly(n);
    let mut desc: Vec<f64> = (0..=n)
        .rev()
        .map(|k| c[k] * (sign * tau).powi(k as i32))
        .collect();
    if desc.is_empty() {
        desc.push(1.0);
    }
    Poly::new(desc)
}

/// One characteristic root with its residual.
#[derive(Clone, Debug, Serialize)]
pub struct Root {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// `|q(s)| / sum_k |p_k|(|s|) e^{-tau_k Re s}`: the residual relative to the size of the terms.
    pub relative_residual: f64,
}

/// The rightmost characteristic roots and what they say.
#[derive(Clone, Debug, Serialize)]
pub struct CharacteristicRoots {
    /// Rightmost first.
    pub roots: Vec<Root>,
    /// Largest real part among the roots (and of the neutral chain, when that is further right).
    pub spectral_abscissa: f64,
    /// The verdict.
    pub stable: bool,
    /// `"rational"`, `"retarded"` or `"neutral"`.
    pub kind: DelayClass,
    /// For a neutral equation: the spectral radius of its difference operator (exact for one delay; for
    /// several, the bound `sum |c_k|`), else `None`.
    pub neutral_radius: Option<f64>,
    /// Right-half-plane roots counted independently by the argument principle (`None` if not countable).
    pub rhp_count: Option<i64>,
    /// The Padé order used for the candidates.
    pub pade_order: usize,
    /// Notes and warnings.
    pub notes: Vec<StabilityNote>,
}

/// What [`CharacteristicRoots`] says about its roots and verdict; serialised as the sentence of its
/// `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum StabilityNote {
    /// Fewer roots were asked for than a polynomial has.
    FewerRoots {
        /// The polynomial's degree (and number of roots).
        degree: usize,
    },
    /// The argument-principle count did not confirm that the list is complete to its right.
    Unconfirmed,
    /// A neutral equation whose difference operator has spectral radius `>= 1`.
    NeutralUnstable {
        /// The spectral radius.
        radius: f64,
    },
    /// The argument-principle count overrode the verdict of the computed roots.
    CountOverrides {
        /// Right-half-plane roots counted.
        rhp_roots: i64,
    },
}

impl core::fmt::Display for StabilityNote {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StabilityNote::FewerRoots { degree } => {
                write!(f, "a polynomial of degree {degree} has only {degree} roots")
            }
            StabilityNote::Unconfirmed => write!(
                f,
                "the independent argument-principle count did not confirm that no root is missing right of the last one listed"
            ),
            StabilityNote::NeutralUnstable { radius } => write!(
                f,
                "neutral equation with difference-operator spectral radius {radius:.6} >= 1: infinitely many roots lie on or approach the imaginary axis from the right; unstable whatever the finitely many computed roots show"
            ),
            StabilityNote::CountOverrides { rhp_roots } => write!(
                f,
                "the argument-principle count finds {rhp_roots} right-half-plane roots"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(StabilityNote);

fn residual_scale(q: &QuasiPoly, s: C64) -> f64 {
    let r = s.norm();
    q.terms()
        .iter()
        .map(|(t, p)| p.raw().iter().fold(0.0, |acc, c| acc * r + c.abs()) * (-t * s.re).exp())
        .sum()
}

fn newton(q: &QuasiPoly, dq: &QuasiPoly, mut s: C64) -> Option<(C64, f64)> {
    for _ in 0..60 {
        let f = q.eval(s);
        let df = dq.eval(s);
        if !(df.norm() > 0.0) || !f.re.is_finite() {
            return None;
        }
        let step = f / df;
        s -= step;
        if !(s.re.is_finite() && s.im.is_finite()) {
            return None;
        }
        if step.norm() <= 1e-14 * s.norm().max(1e-8) {
            break;
        }
    }
    let res = q.eval(s).norm() / residual_scale(q, s).max(f64::MIN_POSITIVE);
    Some((s, res))
}

/// `q(s + sigma)` as a quasi-polynomial in `s`.
pub fn shift_quasi(q: &QuasiPoly, sigma: f64) -> QuasiPoly {
    let sp = Poly::new([1.0, sigma]);
    QuasiPoly::from_terms(
        q.terms()
            .iter()
            .map(|(t, p)| (*t, p.compose(&sp).scale((-t * sigma).exp())))
            .collect(),
    )
}

/// The spectral radius of the neutral difference operator `1 + sum_k c_k e^{-tau_k s}` on the imaginary
/// axis: exactly `|c_1|` for one delay; the bound `sum |c_k|` for several.
fn neutral_radius(q: &QuasiPoly) -> Option<f64> {
    let c = q.neutral_coefficients();
    match c.len() {
        0 => None,
        1 => Some(c[0].1.abs()),
        _ => Some(c.iter().map(|x| x.1.abs()).sum()),
    }
}

/// The `count` rightmost roots of the characteristic quasi-polynomial `q`.
///
/// ```
/// use seigyo::{C64, Poly, delay::QuasiPoly, stability::{characteristic_roots, lambert_w}};
/// // x'(t) = -x(t - 1) (seed 002 §2): s + e^{-s} = 0, i.e. s e^{s} = -1, so s = W_k(-1); the rightmost
/// // pair is W_0(-1) = -0.318132 +- 1.337236j (Corless et al. 1996).
/// let q = QuasiPoly::from_terms(vec![(0.0, Poly::s()), (1.0, Poly::constant(1.0))]);
/// let r = characteristic_roots(&q, 3)?;
/// let w = lambert_w(0, C64::new(-1.0, 0.0));
/// assert!((r.roots[0].re - w.re).abs() < 1e-10 && (r.roots[0].im.abs() - w.im.abs()).abs() < 1e-10);
/// assert!((w.re + 0.3181315052).abs() < 1e-9 && (w.im.abs() - 1.3372357014).abs() < 1e-9);
/// assert!(r.stable && (r.spectral_abscissa - w.re).abs() < 1e-10);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn characteristic_roots(q: &QuasiPoly, count: usize) -> Result<CharacteristicRoots> {
    if q.is_zero() {
        return Err(Error::InvalidInput(
            "the characteristic equation is identically zero".into(),
        ));
    }
    if count == 0 || count > 500 {
        return Err(Error::InvalidInput(format!(
            "the number of roots must be between 1 and 500, got {count}"
        )));
    }
    let kind = q.classify();
    if kind == DelayClass::Advanced {
        return Err(Error::Unsupported(
            "the characteristic equation is of advanced type (a delayed term of higher degree than the undelayed one): it has infinitely many right-half-plane roots".into(),
        ));
    }
    let mut notes = Vec::new();
    if kind == DelayClass::Rational {
        let p = &q.terms()[0].1;
        let mut r = p.roots()?;
        crate::poly::sort_roots(&mut r);
        let total = r.len();
        r.truncate(count);
        let abscissa = r.first().map(|z| z.re).unwrap_or(f64::NEG_INFINITY);
        let rhp = p.roots()?.iter().filter(|z| z.re > 0.0).count() as i64;
        let stable = p.roots()?.iter().all(|z| z.re < 0.0);
        if total < count {
            notes.push(StabilityNote::FewerRoots { degree: total });
        }
        return Ok(CharacteristicRoots {
            roots: r
                .iter()
                .map(|z| Root {
                    re: z.re,
                    im: z.im,
                    relative_residual: p.eval_c(*z).norm()
                        / residual_scale(q, *z).max(f64::MIN_POSITIVE),
                })
                .collect(),
            spectral_abscissa: abscissa,
            stable,
            kind,
            neutral_radius: None,
            rhp_count: Some(rhp),
            pade_order: 0,
            notes,
        });
    }
    let dq = q.derivative();
    let tau_max = q.delays().iter().cloned().fold(0.0, f64::max);
    let n0 = q.terms()[0].1.degree();
    let nrad = if kind == DelayClass::Neutral {
        neutral_radius(q)
    } else {
        None
    };
    // One delay: the far roots lie on the branches of the logarithm (below), so a low Padé order
    // suffices for the roots near the origin; with several delays the Padé model has to reach them all.
    let single = q.terms().len() == 2;
    let mut order = if single {
        (8 + count).min(60)
    } else {
        (12 + 3 * count).min(120)
    };
    let mut best: Option<(Vec<Root>, bool)> = None;
    for _attempt in 0..4 {
        crate::cancel::check()?;
        let radius = 0.5 * order as f64 / tau_max.max(1e-300);
        let mut cands: Vec<C64> = pade_candidates(q, order)?
            .into_iter()
            .filter(|c| c.norm() <= radius)
            .collect();
        if single {
            cands.extend(branch_candidates(q, count + 4));
        }
        // Far right-half-plane roots (beyond the Padé radius) approach the roots of the undelayed term,
        // where e^{-tau s} vanishes: a controller pole pushed into the RHP, for instance.
        if let Ok(r0) = q.terms()[0].1.roots() {
            cands.extend(r0.into_iter().filter(|z| z.re > 0.0 && z.norm() > radius));
        }
        let mut found: Vec<Root> = Vec::new();
        for (i, c) in cands.into_iter().enumerate() {
            if i % 16 == 0 {
                crate::cancel::check()?;
            }
            if let Some((s, res)) = newton(q, &dq, c) {
                if res < 1e-9
                    && !found
                        .iter()
                        .any(|r| (C64::new(r.re, r.im) - s).norm() <= 1e-7 * s.norm().max(1e-6))
                {
                    let s = if s.im.abs() <= 1e-12 * s.norm() {
                        C64::new(s.re, 0.0)
                    } else {
                        s
                    };
                    found.push(Root {
                        re: s.re,
                        im: s.im,
                        relative_residual: res,
                    });
                }
            }
        }
        // Conjugates: every complex root's mirror image.
        let mut extra = Vec::new();
        for r in &found {
            if r.im != 0.0
                && !found.iter().any(|o| {
                    (o.re - r.re).abs() <= 1e-7 * (1.0 + r.re.abs())
                        && (o.im + r.im).abs() <= 1e-7 * (1.0 + r.im.abs())
                })
            {
                extra.push(Root {
                    re: r.re,
                    im: -r.im,
                    relative_residual: r.relative_residual,
                });
            }
        }
        found.extend(extra);
        found.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        // Independent completeness check: count the zeros right of a line between root `count` and the next.
        // The line goes between distinct real parts (a conjugate pair shares one), or just left of the
        // last root found.
        let verified = if found.len() >= count.min(found.len()) && !found.is_empty() {
            let last = found[count.min(found.len()) - 1].re;
            let next = found
                .iter()
                .map(|r| r.re)
                .find(|&re| re < last - 1e-9 * (1.0 + last.abs()));
            let mut sigma = match next {
                Some(nx) => 0.5 * (last + nx),
                None => last - 1f64.max(0.1 * last.abs()),
            };
            // A neutral chain accumulates at Re s = ln(rho)/tau: count only right of it, far enough that the
            // shifted difference operator's radius e^{-(sigma - chain) tau} <= e^{-0.3} keeps the count's
            // frequency range short (its high-frequency bound grows like 1/(1 - radius)).
            if let (Some(rho), [(tau1, _)]) = (nrad, q.neutral_coefficients().as_slice()) {
                if rho > 0.0 {
                    let chain = rho.ln() / tau1;
                    sigma = sigma.max(chain + (0.05 * (1.0 + chain.abs())).max(0.3 / tau1));
                }
            }
            match crate::freq::rhp_zeros_quasi(&shift_quasi(q, sigma)) {
                Err(e) if e.is_cancelled() => return Err(e),
                Ok(k) => {
                    k == found.iter().filter(|r| r.re > sigma).count() as i64
                        && found.len() >= count
                }
                Err(_) => false,
            }
        } else {
            false
        };
        let done = verified;
        best = Some((found, verified));
        if done {
            break;
        }
        order = (order * 2).min(240);
    }
    let (mut found, verified) = best.unwrap_or((Vec::new(), false));
    if !verified {
        notes.push(StabilityNote::Unconfirmed);
    }
    found.truncate(count);
    let rhp_count = match crate::freq::rhp_zeros_quasi(q) {
        Err(e) if e.is_cancelled() => return Err(e),
        r => r.ok(),
    };
    let mut abscissa = found.first().map(|r| r.re).unwrap_or(f64::NEG_INFINITY);
    if let (Some(rho), Some((tau1, _))) = (nrad, q.neutral_coefficients().first()) {
        // Chain of roots approaching Re s = ln(rho)/tau (one delay).
        if q.neutral_coefficients().len() == 1 && rho > 0.0 {
            abscissa = abscissa.max(rho.ln() / tau1);
        }
    }
    let mut stable = found.first().map(|r| r.re < 0.0).unwrap_or(true);
    if let Some(rho) = nrad {
        if rho >= 1.0 {
            stable = false;
            notes.push(StabilityNote::NeutralUnstable { radius: rho });
        }
    }
    if let Some(k) = rhp_count {
        if (k == 0) != stable && nrad.map(|r| r < 1.0).unwrap_or(true) {
            notes.push(StabilityNote::CountOverrides { rhp_roots: k });
            stable = k == 0;
        }
    }
    let _ = n0;
    Ok(CharacteristicRoots {
        roots: found,
        spectral_abscissa: abscissa,
        stable,
        kind,
        neutral_radius: nrad,
        rhp_count,
        pade_order: order,
        notes,
    })
}

/// Candidates on the branches of the logarithm for `p0(s) + p1(s) e^{-tau s} = 0`:
/// `s = (2 pi j m - Ln(-p0(s)/p1(s)))/tau` for `m = 0, 1, ..., branches`, by fixed-point iteration (a
/// contraction for large `|s|`, where the far roots of a delay equation lie; Bellman & Cooke 1963, ch. 12).
/// The upper half-plane suffices (conjugates are added later).
fn branch_candidates(q: &QuasiPoly, branches: usize) -> Vec<C64> {
    let [(_, p0), (tau, p1)] = q.terms() else {
        return Vec::new();
    };
    let tau = *tau;
    let mut out = Vec::with_capacity(branches + 1);
    for m in 0..=branches {
        let mut s = C64::new(
            0.0,
            2.0 * core::f64::consts::PI * m as f64 / tau + 1.0 / tau,
        );
        for _ in 0..40 {
            let r = -p0.eval_c(s) / p1.eval_c(s);
            if !(r.norm() > 0.0) || !r.re.is_finite() {
                break;
            }
            let next = (C64::new(0.0, 2.0 * core::f64::consts::PI * m as f64) - r.ln()) / tau;
            let done = (next - s).norm() <= 1e-10 * next.norm().max(1.0);
            s = next;
            if done {
                break;
            }
        }
        if s.re.is_finite() && s.im.is_finite() {
            out.push(s);
        }
    }
    out
}

/// Roots of the Padé-cleared polynomial `sum_k p_k(s) P(-tau_k s) prod_{j != k} P(tau_j s)`.
fn pade_candidates(q: &QuasiPoly, order: usize) -> Result<Vec<C64>> {
    let delays: Vec<f64> = q.terms().iter().map(|t| t.0).filter(|t| *t > 0.0).collect();
    let plus: Vec<Poly> = delays.iter().map(|&t| pade_in_s(order, t, 1.0)).collect();
    let minus: Vec<Poly> = delays.iter().map(|&t| pade_in_s(order, t, -1.0)).collect();
    let mut acc = Poly::zero();
    let mut di = 0;
    for (t, p) in q.terms() {
        let mut term = p.clone();
        let this = if *t > 0.0 {
            let i = di;
            di += 1;
            Some(i)
        } else {
            None
        };
        for j in 0..delays.len() {
            term = if Some(j) == this {
                &term * &minus[j]
            } else {
                &term * &plus[j]
            };
        }
        acc = &acc + &term;
    }
    let acc = acc.trim_relative(1e-300);
    if acc.degree() == 0 {
        return Ok(Vec::new());
    }
    acc.roots()
}

/// The rightmost characteristic roots of a family `q(s; p)` over a parameter grid (seed 002 §2: the roots of
/// `s + exp(-L s) = 0` against `L`), and the parameter values where the spectral abscissa crosses zero.
#[derive(Clone, Debug, Serialize)]
pub struct RootStudy {
    /// The parameter values, as given.
    pub values: Vec<f64>,
    /// For each value, the `count` rightmost roots (rightmost first).
    pub roots: Vec<Vec<Root>>,
    /// For each value, the spectral abscissa.
    pub abscissa: Vec<f64>,
    /// For each value, the verdict.
    pub stable: Vec<bool>,
    /// Parameter values where the verdict changes, refined by bisection on the spectral abscissa to a
    /// relative `1e-10` of the grid spacing (between grid points whose verdicts differ).
    pub boundaries: Vec<f64>,
}

/// The rightmost roots of `family(p)` for every `p` in `values` (increasing), with the stability boundaries
/// refined between grid points where the verdict changes. The family is built by the caller (a parsed
/// expression with the parameter substituted, say); each evaluation is one [`characteristic_roots`].
pub fn root_study(
    family: &dyn Fn(f64) -> Result<QuasiPoly>,
    values: &[f64],
    count: usize,
) -> Result<RootStudy> {
    if values.len() < 2 || values.len() > 2000 {
        return Err(Error::InvalidInput(format!(
            "a root study needs 2 to 2000 parameter values, got {}",
            values.len()
        )));
    }
    if values.iter().any(|v| !v.is_finite()) || values.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(Error::InvalidInput(
            "the parameter values of a root study must be finite and increasing".into(),
        ));
    }
    let mut study = RootStudy {
        values: values.to_vec(),
        roots: Vec::with_capacity(values.len()),
        abscissa: Vec::with_capacity(values.len()),
        stable: Vec::with_capacity(values.len()),
        boundaries: Vec::new(),
    };
    for &p in values {
        crate::cancel::check()?;
        let r = characteristic_roots(&family(p)?, count)?;
        study.roots.push(r.roots);
        study.abscissa.push(r.spectral_abscissa);
        study.stable.push(r.stable);
    }
    for k in 1..values.len() {
        if study.stable[k] == study.stable[k - 1] {
            continue;
        }
        // The verdict is `abscissa < 0`; bisect on it (the abscissa of a retarded family is continuous in
        // the parameter; a neutral one may jump, and the bisection then finds the jump).
        let (mut a, mut b) = (values[k - 1], values[k]);
        let sa = study.stable[k - 1];
        let tol = 1e-10 * (b - a);
        while b - a > tol {
            crate::cancel::check()?;
            let m = 0.5 * (a + b);
            let sm = characteristic_roots(&family(m)?, 1)?.stable;
            if sm == sa {
                a = m;
            } else {
                b = m;
            }
        }
        study.boundaries.push(0.5 * (a + b));
    }
    Ok(study)
}

/// The principal branch (`k = 0`) and the others of the Lambert W function, `W e^W = z`, for complex `z`:
/// Halley's iteration from the asymptotic or branch-point series (Corless et al., Adv. Comput. Math. 5, 1996).
///
/// ```
/// use seigyo::{C64, stability::lambert_w};
/// // The omega constant W_0(1) = 0.5671432904097838 solves w e^w = 1; W_0(-1/e) = -1 (the branch point).
/// let w = lambert_w(0, C64::new(1.0, 0.0));
/// assert!((w.re - 0.5671432904097838).abs() < 1e-15 && w.im.abs() < 1e-15);
/// let b = lambert_w(0, C64::new(-(-1.0f64).exp(), 0.0));
/// assert!((b.re + 1.0).abs() < 1e-7);
/// ```
pub fn lambert_w(k: i32, z: C64) -> C64 {
    if z.norm() == 0.0 {
        return if k == 0 {
            C64::new(0.0, 0.0)
        } else {
            C64::new(f64::NEG_INFINITY, 0.0)
        };
    }
    let two_pi_k = C64::new(0.0, 2.0 * core::f64::consts::PI * k as f64);
    let e = core::f64::consts::E;
    // Initial guess.
    let near_branch = (z + 1.0 / e).norm() < 1.5;
    let mut w = if near_branch && (k == 0 || k == -1) {
        let p = (2.0 * (e * z + 1.0)).sqrt();
        // choose the sign of p for the branch: +p for W0, -p for W-1 (with Im z <= 0 convention)
        let p = if k == 0 { p } else { -p };
        C64::new(-1.0, 0.0) + p - p * p / 3.0 + p * p * p * (11.0 / 72.0)
    } else if k == 0 && z.norm() < 3.0 {
        // Away from the branch point and not large: ln(1 + z) is a safe start for |1 + z| not small.
        (1.0 + z).ln()
    } else {
        let l1 = z.ln() + two_pi_k;
        l1 - l1.ln()
    };
    for _ in 0..100 {
        let ew = w.exp();
        let f = w * ew - z;
        let wp1 = w + 1.0;
        if wp1.norm() == 0.0 {
            break;
        }
        let denom = ew * wp1 - (w + 2.0) * f / (2.0 * wp1);
        let dw = f / denom;
        w -= dw;
        if dw.norm() <= 1e-15 * (1.0 + w.norm()) {
            break;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_w_branches() {
        // W0(1) = Omega = 0.5671432904097838, W0(-1/e) = -1, W-1(-0.1) = -3.577152063957297
        assert!(
            (lambert_w(0, C64::new(1.0, 0.0)) - C64::new(0.5671432904097838, 0.0)).norm() < 1e-14
        );
        let w = lambert_w(-1, C64::new(-0.1, 0.0));
        assert!(
            (w.re + 3.577152063957297).abs() < 1e-12 && w.im.abs() < 1e-12,
            "{w}"
        );
        for k in -3..=3 {
            for z in [
                C64::new(-2.0, 0.0),
                C64::new(0.3, 0.7),
                C64::new(-0.2, 0.0),
                C64::new(5.0, -1.0),
            ] {
                let w = lambert_w(k, z);
                assert!(
                    (w * w.exp() - z).norm() < 1e-12 * (1.0 + z.norm()),
                    "k={k}, z={z}: {w}"
                );
            }
        }
    }

    /// `(s + 1)(s + 2)` has two roots: asking for five says so, with the degree as a field and in the
    /// sentence.
    #[test]
    fn fewer_roots_note_is_typed_and_keeps_its_sentence() {
        let q = crate::expr::parse("1/(s^2+3*s+2)").unwrap();
        let r = characteristic_roots(q.den(), 5).unwrap();
        assert_eq!(r.roots.len(), 2);
        assert_eq!(r.notes, vec![StabilityNote::FewerRoots { degree: 2 }]);
        assert_eq!(
            r.notes[0].to_string(),
            "a polynomial of degree 2 has only 2 roots"
        );
        assert_eq!(
            StabilityNote::CountOverrides { rhp_roots: 3 }.to_string(),
            "the argument-principle count finds 3 right-half-plane roots"
        );
    }
}
