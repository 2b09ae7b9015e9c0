//! `c2d` of transfer functions with delays: hold equivalents, substitution methods, matched pole–zero,
//! fractional delays and parallel delayed branches.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::linalg::{C64, Mat};
use crate::poly::Poly;
use crate::ss::StateSpace;
use crate::tf::Tf;

use super::state_space::hold_blocks;
use super::{BilinearScaling, DiscreteTf, FractionalDelay, Method, c2d_ss, check_prewarp};

/// A discretized transfer function and what was done.
#[derive(Clone, Debug, Serialize)]
pub struct C2d {
    /// The result (with the delay's samples in the denominator as `z^d`).
    pub tf: DiscreteTf,
    /// Whole samples of delay (`z^-d`).
    pub delay_samples: usize,
    /// The method.
    pub method: Method,
    /// How a fractional delay was handled (`None` if there was none).
    pub fractional_delay: Option<String>,
    /// What the result does not do exactly (serialised as their sentences).
    pub warnings: Vec<C2dWarning>,
}

/// A warning of [`c2d`] ([`C2d::warnings`]); its `Display` (and JSON) form is the sentence users read.
#[derive(Clone, Debug, PartialEq)]
pub enum C2dWarning {
    /// Impulse invariance of a model with a direct feedthrough `D`: `D` is kept as the weight of the
    /// impulse at `k = 0`.
    ImpulseFeedthrough,
    /// Matched pole–zero with a pole or zero at `s = 0`: the gain is matched at `w_rad_s` (`0.1 pi/T`)
    /// instead of at DC.
    GainMatchedAt {
        /// The frequency where the gains are matched (rad/s).
        w_rad_s: f64,
    },
    /// Parallel delayed branches whose discretized denominators differ: `H(z)` is their plain sum, not
    /// reduced.
    BranchesNotReduced,
}

impl std::fmt::Display for C2dWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            C2dWarning::ImpulseFeedthrough => f.write_str(
                "impulse invariance of a direct feedthrough D: D is kept as the impulse's weight at k = 0",
            ),
            C2dWarning::GainMatchedAt { w_rad_s } => write!(
                f,
                "a pole or zero at s = 0: the gain is matched at {w_rad_s:.6} rad/s instead of DC"
            ),
            C2dWarning::BranchesNotReduced => f.write_str(
                "the branches' denominators differ: H(z) is their plain sum (not reduced)",
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(C2dWarning);

/// `sum_k p_k (a z + b)^k (c z + d)^(deg - k)`: a polynomial under the Möbius substitution.
pub(super) fn substitute(p: &Poly, deg: usize, m: [f64; 4]) -> Poly {
    let num = Poly::new([m[0], m[1]]);
    let den = Poly::new([m[2], m[3]]);
    let mut acc = Poly::zero();
    for k in 0..=p.degree().min(deg) {
        let ck = p.coeff(k);
        if ck == 0.0 {
            continue;
        }
        acc = &acc + &(&num.pow(k as u32) * &den.pow((deg - k) as u32)).scale(ck);
    }
    acc
}

/// `c2d` of a SISO model rational apart from one input/output delay.
///
/// ```
/// use seigyo::discrete::{FractionalDelay, Method, c2d};
/// // ZOH of 1/(s + 1) at T = 0.1: (1 - e^{-T})/(z - e^{-T}) (Franklin, Powell & Workman, Digital Control,
/// // table of z-transforms); a 0.2 s delay adds z^-2.
/// let a = (-0.1f64).exp();
/// let h = c2d(&"1/(s+1)".parse()?, 0.1, Method::Zoh, FractionalDelay::default())?.tf;
/// assert!((h.num().coeffs()[0] - (1.0 - a)).abs() < 1e-15 && (h.den().coeffs()[1] + a).abs() < 1e-15);
/// let d = c2d(&"exp(-0.2*s)/(s+1)".parse()?, 0.1, Method::Zoh, FractionalDelay::default())?;
/// assert_eq!((d.delay_samples, d.tf.den().degree()), (2, 3));
/// // Tustin of the integrator 1/s: (T/2)(z + 1)/(z - 1).
/// let h = c2d(&"1/s".parse()?, 0.1, Method::Tustin, FractionalDelay::default())?.tf;
/// assert!(h.num().coeffs().iter().all(|c| (c - 0.05).abs() < 1e-15) && h.ts() == 0.1);
/// assert_eq!(h.den().coeffs(), &[1.0, -1.0]);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn c2d(g: &Tf, ts: f64, method: Method, fractional: FractionalDelay) -> Result<C2d> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(Error::InvalidInput(format!(
            "the sample time must be positive, got {ts}"
        )));
    }
    check_prewarp(method, ts)?;
    let Some((n, d, tau)) = g.as_rational_delay() else {
        return match g.io_delay_branches() {
            Some(b) if b.len() > 1 => c2d_branches(g, &b, ts, method, fractional),
            _ => Err(Error::Unsupported(
                "c2d needs a model rational apart from input/output delays (no internal delays)"
                    .into(),
            )),
        };
    };
    if !g.is_proper() {
        return Err(Error::Unsupported(format!(
            "the model {g} is improper: no causal discretization"
        )));
    }
    let mut warnings = Vec::new();
    let samples = tau / ts;
    let mut whole = samples.floor();
    let mut frac = samples - whole;
    if frac > 1.0 - 1e-9 {
        whole += 1.0;
        frac = 0.0;
    }
    if frac < 1e-9 {
        frac = 0.0;
    }
    let mut frac_note = None;
    let (mut num, mut den) = match method {
        Method::Zoh if frac > 0.0 => {
            // Modified z-transform: delay = whole T + frac T; augmented state [x; u(k-1)].
            let ss = StateSpace::from_polys(n, d)?;
            let nx = ss.nstates();
            let (phi_a, g_a, _) = hold_blocks(ss.a_mat(), ss.b_mat(), ts * (1.0 - frac))?; // over T - fT
            let (_, g_b, _) = hold_blocks(ss.a_mat(), ss.b_mat(), ts * frac)?; // over fT
            let g0 = g_a; // int_0^{T-fT} e^{As} ds B
            let g1 = &phi_a * &g_b; // e^{A(T-fT)} int_0^{fT} e^{As} ds B
            let (phi, _, _) = hold_blocks(ss.a_mat(), ss.b_mat(), ts)?;
            let ad = Mat::from_fn(nx + 1, nx + 1, |i, j| {
                if i < nx && j < nx {
                    phi[(i, j)]
                } else if i < nx {
                    g1[(i, 0)]
                } else {
                    0.0
                }
            });
            let bd = Mat::from_fn(nx + 1, 1, |i, _| if i < nx { g0[(i, 0)] } else { 1.0 });
            let cd = Mat::from_fn(1, nx + 1, |_, j| {
                if j < nx {
                    ss.c_mat()[(0, j)]
                } else {
                    ss.d_mat()[(0, 0)]
                }
            });
            let dd = Mat::zeros(1, 1);
            let dss = StateSpace::from_mats(ad, bd, cd, dd)?;
            frac_note = Some(format!(
                "fractional delay {frac:.6} T exact (modified z-transform)"
            ));
            let t = dss.to_tf(0, 0)?;
            (
                t.num().as_poly().unwrap_or_default(),
                t.den().as_poly().unwrap_or_default(),
            )
        }
        Method::Zoh | Method::Foh | Method::Impulse => {
            if method == Method::Impulse && !g.is_strictly_proper() {
                warnings.push(C2dWarning::ImpulseFeedthrough);
            }
            let ss = StateSpace::from_polys(n, d)?;
            let dss = c2d_ss(&ss, ts, method, BilinearScaling::ScaledB)?;
            let t = dss.to_tf(0, 0)?;
            (
                t.num().as_poly().unwrap_or_default(),
                t.den().as_poly().unwrap_or_default(),
            )
        }
        Method::Matched => matched(n, d, ts, &mut warnings)?,
        m => {
            let mob = m
                .mobius(ts)
                .ok_or_else(|| Error::Numerical("method".into()))?;
            let deg = n.degree().max(d.degree());
            (substitute(n, deg, mob), substitute(d, deg, mob))
        }
    };
    if frac > 0.0 && method != Method::Zoh {
        match fractional {
            FractionalDelay::Round => {
                let r = samples.round();
                frac_note = Some(format!(
                    "fractional delay {frac:.6} T rounded: {r} samples in all"
                ));
                whole = r;
            }
            FractionalDelay::Thiran => {
                // First-order Thiran for D' in [0.5, 1.5): D' = frac (+1 borrowed from the whole part).
                let dprime = if frac < 0.5 && whole >= 1.0 {
                    whole -= 1.0;
                    1.0 + frac
                } else {
                    frac
                };
                let a = (1.0 - dprime) / (1.0 + dprime);
                // (a z + 1)/(z + a)
                num = &num * &Poly::new([a, 1.0]);
                den = &den * &Poly::new([1.0, a]);
                frac_note = Some(format!(
                    "fractional delay {dprime:.6} T by a first-order Thiran all-pass (a = {a:.6})"
                ));
            }
        }
    }
    // checked on the f64: `as usize` saturates (1e30 samples would be shown as 18446744073709551615)
    if whole > 10_000.0 {
        return Err(Error::InvalidInput(format!(
            "the delay is {whole:.4e} samples of {ts} s: at most 10000 are modelled (use a longer sample time)"
        )));
    }
    let delay_samples = whole as usize;
    let zd = {
        let mut c = vec![0.0; delay_samples + 1];
        c[0] = 1.0;
        Poly::new(c)
    };
    let den = &den * &zd;
    // Clean rounding-level coefficients.
    let clean = |p: Poly| -> Poly {
        let s = p.norm_inf();
        Poly::new(
            p.raw()
                .iter()
                .map(|c| if c.abs() <= 1e-14 * s { 0.0 } else { *c })
                .collect::<Vec<_>>(),
        )
    };
    Ok(C2d {
        tf: DiscreteTf::new(clean(num), clean(den), ts)?,
        delay_samples,
        method,
        fractional_delay: frac_note,
        warnings,
    })
}

/// `c2d` of parallel branches `sum_k n_k(s)/d(s) exp(-tau_k s)` (several input/output delays, e.g.
/// `1/(s+1) + exp(-s)/(s+2)`). Zero-order hold is linear in the model (`H(z) = (1 - z^-1) Z{G(s)/s}`,
/// Åström & Wittenmark §2.3) and exact for each branch with its own delay, so the sum of the branches'
/// discretizations is the exact discretization of the sum. Over a common denominator `Q(z) z^M` (every
/// branch has the poles `e^{p T}` of `d`, times `z^{m_k}` for its delay). The other methods are not linear
/// in this sense once delays are rounded or approximated, and are refused.
fn c2d_branches(
    g: &Tf,
    branches: &[(Poly, Poly, f64)],
    ts: f64,
    method: Method,
    fractional: FractionalDelay,
) -> Result<C2d> {
    if method != Method::Zoh {
        return Err(Error::InvalidInput(format!(
            "the model {g} has {} input/output delays on parallel branches: only zoh discretizes it exactly \
             (branch by branch); {method:?} is refused",
            branches.len()
        )));
    }
    if !g.is_proper() {
        return Err(Error::Unsupported(format!(
            "the model {g} is improper: no causal discretization"
        )));
    }
    let strip_z = |p: &Poly| -> (Poly, usize) {
        let m = p.zero_root_multiplicity();
        (p.deflate_zero_roots(m), m)
    };
    let mut parts = Vec::with_capacity(branches.len());
    let mut warnings = Vec::new();
    for (n, d, tau) in branches {
        let r = c2d(
            &Tf::with_delay(n.clone(), d.clone(), *tau)?,
            ts,
            method,
            fractional,
        )?;
        warnings.extend(r.warnings.iter().cloned());
        let (q, m) = strip_z(&r.tf.den);
        parts.push((r.tf.num.clone(), q, m, r.delay_samples));
    }
    let q0 = parts[0].1.clone();
    let same = |q: &Poly| {
        q.degree() == q0.degree()
            && q.coeffs()
                .iter()
                .zip(q0.coeffs())
                .all(|(a, b)| (a - b).abs() <= 1e-10 * (1.0 + b.abs()))
    };
    let (num, den) = if parts.iter().all(|(_, q, _, _)| same(q)) {
        let mmax = parts.iter().map(|x| x.2).max().unwrap_or(0);
        let mut num = Poly::zero();
        for (nk, _, m, _) in &parts {
            let mut zc = vec![0.0; mmax - m + 1];
            zc[0] = 1.0;
            num = &num + &(nk * &Poly::new(zc));
        }
        let mut zc = vec![0.0; mmax + 1];
        zc[0] = 1.0;
        (num, &q0 * &Poly::new(zc))
    } else {
        // Branches whose poles differ (a pole cancelled in one of them): the plain sum of fractions.
        let mut num = Poly::zero();
        let mut den = Poly::constant(1.0);
        for (nk, q, m, _) in &parts {
            let mut zc = vec![0.0; m + 1];
            zc[0] = 1.0;
            let dk = q * &Poly::new(zc);
            num = &(&num * &dk) + &(nk * &den);
            den = &den * &dk;
        }
        warnings.push(C2dWarning::BranchesNotReduced);
        (num, den)
    };
    Ok(C2d {
        tf: DiscreteTf::new(num, den, ts)?,
        delay_samples: parts.iter().map(|x| x.3).min().unwrap_or(0),
        method,
        fractional_delay: Some(format!(
            "{} parallel branches with delays {:?} s, each discretized exactly by zoh; delay_samples is the \
             smallest whole-sample delay, already included in the denominator",
            branches.len(),
            branches.iter().map(|b| b.2).collect::<Vec<_>>()
        )),
        warnings,
    })
}

/// Matched pole–zero (python-control's convention): finite poles and zeros map by `z = e^{sT}`, zeros at
/// infinity stay there, and the DC gain is matched; with a pole or zero at `s = 0` the gain is matched at
/// `w = 0.1 pi / T` instead (said in the warnings).
fn matched(n: &Poly, d: &Poly, ts: f64, warnings: &mut Vec<C2dWarning>) -> Result<(Poly, Poly)> {
    let zs: Vec<C64> = n.roots()?.iter().map(|z| (z * ts).exp()).collect();
    let ps: Vec<C64> = d.roots()?.iter().map(|p| (p * ts).exp()).collect();
    let nz = Poly::from_roots(&zs, 1.0);
    let pz = Poly::from_roots(&ps, 1.0);
    let (g0n, g0d) = (n.eval(0.0), d.eval(0.0));
    let (hn, hd) = (nz.eval(1.0), pz.eval(1.0));
    let k = if g0n != 0.0 && g0d != 0.0 && hn != 0.0 && hd != 0.0 {
        (g0n / g0d) / (hn / hd)
    } else {
        let w = 0.1 * core::f64::consts::PI / ts;
        let gc = n.eval_c(C64::new(0.0, w)) / d.eval_c(C64::new(0.0, w));
        let z = C64::new(0.0, w * ts).exp();
        let hz = nz.eval_c(z) / pz.eval_c(z);
        warnings.push(C2dWarning::GainMatchedAt { w_rad_s: w });
        let sign = if (gc / hz).re < 0.0 { -1.0 } else { 1.0 };
        sign * gc.norm() / hz.norm()
    };
    Ok((nz.scale(k), pz))
}

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
