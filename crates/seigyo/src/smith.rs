//! The Smith predictor and IMC (seed 001 §4.3–4.4, seed 002 §3): loops, and robustness to a delay
//! mismatch — the exact stable range from the crossing delays of the characteristic quasi-polynomial,
//! Palmor/Yamanaka's sufficient bound (seed 002 eqs. 22–24) and the delay margin.
//!
//! Structure (seed 002 Fig. 5, with the output filter of Fig. 7): the primary controller `Gc` acts on
//! `e' = r - H y - Gm (1 - e^{-Lm s}) u`, where `Gm e^{-Lm s}` is the model and `H` a filter of the
//! measurement (`H = 1` for the plain predictor). With the plant `P`, the controller seen by the plant is
//! `C_eq = Gc/(1 + Gc Gm (1 - e^{-Lm s}))` (feedback through `H`), and the characteristic equation is
//! `1 + Gc Gm (1 - e^{-Lm s}) + Gc H P = 0`.

use serde::Serialize;

use crate::delay::QuasiPoly;
use crate::design::LoopAnalysis;
use crate::error::{Error, Result};
/// The real part of the rightmost characteristic root for each delay mismatch `dL` in `dl` (plant delay
/// `Lm + dL`, `dL > -Lm`): the picture of [`MismatchAnalysis::delay_mismatch_range_s`] (it crosses zero at the
/// range's ends). `NaN` where the roots cannot be computed.
pub fn rightmost_root_against_mismatch(sp: &SmithPredictor, dl: &[f64]) -> Result<Vec<f64>> {
    dl.iter()
        .map(|&d| {
            let tau = sp.model_delay + d;
            if !(tau >= 0.0) {
                return Err(Error::InvalidInput(format!(
                    "the mismatch {d} s makes the plant delay negative"
                )));
            }
            let q = sp.characteristic(tau)?;
            Ok(crate::stability::characteristic_roots(&q, 1)
                .map(|r| r.spectral_abscissa)
                .unwrap_or(f64::NAN))
        })
        .collect()
}

#[cfg(test)]
use crate::linalg::C64;
use crate::poly::Poly;
use crate::tf::Tf;

/// A Smith predictor.
#[derive(Clone, Debug)]
pub struct SmithPredictor {
    /// The primary controller `Gc` (rational), designed for the delay-free model.
    pub controller: Tf,
    /// The model's rational part `Gm`.
    pub model: Tf,
    /// The model's delay `Lm` (s).
    pub model_delay: f64,
    /// The measurement filter `H` (rational; `1` for the plain predictor).
    pub filter: Tf,
}

fn rational_parts(t: &Tf, what: &str) -> Result<(Poly, Poly)> {
    match (t.num().as_poly(), t.den().as_poly()) {
        (Some(n), Some(d)) => Ok((n, d)),
        _ => Err(Error::InvalidInput(format!(
            "the {what} must be rational (no delay), got {t}"
        ))),
    }
}

impl SmithPredictor {
    /// A predictor for the model `model` (rational times one delay) around the controller `controller`.
    pub fn new(controller: Tf, model: &Tf) -> Result<SmithPredictor> {
        let (n, d, l) = model.as_rational_delay().ok_or_else(|| {
            Error::InvalidInput(format!(
                "the Smith predictor's model must be rational times one delay, got {model}"
            ))
        })?;
        rational_parts(&controller, "primary controller")?;
        Ok(SmithPredictor {
            controller,
            model: Tf::rational(n.clone(), d.clone())?,
            model_delay: l,
            filter: Tf::gain(1.0)?,
        })
    }

    /// With a measurement filter `H` (seed 002 Fig. 7, eq. 26: `H = K/(T s + 1)`).
    pub fn with_filter(mut self, h: Tf) -> Result<SmithPredictor> {
        rational_parts(&h, "measurement filter")?;
        self.filter = h;
        Ok(self)
    }

    /// The controller seen from the measurement, `C_eq = Gc/(1 + Gc Gm (1 - e^{-Lm s}))`, and the
    /// reference path (the same, fed by `r` instead of `H y`).
    pub fn equivalent_controller(&self) -> Result<Tf> {
        let one_minus = Tf::gain(1.0)?.sub(&Tf::delay(self.model_delay)?)?;
        let inner = self.controller.mul(&self.model)?.mul(&one_minus)?;
        self.controller.div(&Tf::gain(1.0)?.add(&inner)?)
    }

    /// The characteristic quasi-polynomial for the plant `Gm e^{-tau s}` (the model with the delay
    /// `tau`): `A(s) + B(s) e^{-tau s}` with `A = Dc Dm Dh + Nc Nm Dh (1 - e^{-Lm s})`, `B = Nc Nm Nh`.
    fn char_parts(&self) -> Result<(QuasiPoly, Poly)> {
        let (nc, dc) = rational_parts(&self.controller, "primary controller")?;
        let (nm, dm) = rational_parts(&self.model, "model")?;
        let (nh, dh) = rational_parts(&self.filter, "measurement filter")?;
        let ncm = &nc * &nm;
        let a_rat = QuasiPoly::from_poly(&(&dc * &dm) * &dh);
        let b0 = &ncm * &dh;
        let one_minus =
            QuasiPoly::from_terms(vec![(0.0, b0.clone()), (self.model_delay, b0.scale(-1.0))]);
        Ok((&a_rat + &one_minus, &ncm * &nh))
    }

    /// The characteristic quasi-polynomial with the plant `Gm e^{-tau s}`.
    pub fn characteristic(&self, tau: f64) -> Result<QuasiPoly> {
        let (a, b) = self.char_parts()?;
        Ok(&a + &QuasiPoly::delayed(b, tau))
    }
}

/// Drops delayed terms whose coefficients cancelled to rounding level (a perfect model makes the delay
/// vanish from the characteristic equation, seed 002 eq. 18).
fn clean(q: QuasiPoly) -> QuasiPoly {
    let scale = q
        .terms()
        .iter()
        .flat_map(|(_, p)| p.coeffs().iter().map(|c| c.abs()))
        .fold(0.0f64, f64::max);
    QuasiPoly::from_terms(
        q.terms()
            .iter()
            .filter(|(_, p)| p.coeffs().iter().any(|c| c.abs() > 1e-13 * scale))
            .cloned()
            .collect(),
    )
}

/// If `a = r b` for a constant `r`, returns `r`.
fn proportional(a: &Poly, b: &Poly) -> Option<f64> {
    if a.degree() != b.degree() || b.is_zero() {
        return None;
    }
    let r = a.leading() / b.leading();
    let scale = a.coeffs().iter().fold(0.0f64, |m, c| m.max(c.abs()));
    a.coeffs()
        .iter()
        .zip(b.coeffs())
        .all(|(x, y)| (x - r * y).abs() <= 1e-12 * scale)
        .then_some(r)
}

/// The loops of `sp` around the plant `p` (rational times one delay; delays exact). With `Gc = Nc/Dc`,
/// `Gm = Nm/Dm`, `H = Nh/Dh`, `P = Np/Dp e^{-tau s}` and `Aeq = Dc Dm + Nc Nm (1 - e^{-Lm s})`, the common
/// factor `g` of `Dm` and `Dp` (all of it when the model's rational part is the plant's) is cancelled:
/// `Dm = g Dm'`, `Dp = g Dp'`, characteristic `X = Aeq Dh Dp' + Nc Nh Np Dm' e^{-tau s}`; reference
/// `Nc Dm' Np Dh e^{-tau s}/X`, disturbance `Np Aeq Dh e^{-tau s}/(g X)`, control `Nc Dm' Dp Dh/X`,
/// open loop `Nc Dm' Nh Np e^{-tau s}/(Aeq Dh Dp')`: one [`Loop`](crate::design::Loop) whose Smith
/// predictor ([`crate::design::Loop::smith`]) makes its verdict include the hidden modes `g`.
///
/// ```
/// use seigyo::{Tf, smith::{SmithPredictor, loops}};
/// // Seed 002 eq. 17: with a perfect model the delay leaves the characteristic equation, and the reference
/// // loop is C G/(1 + C G) e^{-L s} with the delay-free G: here C = 2, G = 1/(s + 1), 2/(s + 3) e^{-s}.
/// let p: Tf = "exp(-s)/(s+1)".parse()?;
/// let l = loops(&p, &SmithPredictor::new(Tf::gain(2.0)?, &p)?)?;
/// assert!(!l.reference.has_internal_delays());
/// let want: Tf = "2*exp(-s)/(s+3)".parse()?;
/// assert!((l.reference.eval_jw(1.3) - want.eval_jw(1.3)).norm() < 1e-14);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn loops(p: &Tf, sp: &SmithPredictor) -> Result<crate::design::Loop> {
    let lp = loop_parts(p, sp)?;
    let LoopParts {
        ref np,
        ref dp,
        tau,
        ref nc,
        ref dm1,
        ref dp1,
        ref nh,
        ref dh,
        ref g,
        ref aeq,
        ref x,
        ..
    } = lp;
    let q = QuasiPoly::from_poly;
    let e = |x: Poly| QuasiPoly::delayed(x, tau);
    Ok(crate::design::Loop {
        plant: p.clone(),
        // `C_eq H P` with `C_eq = Gc/(1 + Gc Gm (1 - e^{-Lm s}))`, the controller seen from `H y`
        open_loop: Tf::new(e(&(&(nc * dm1) * nh) * np), aeq * &q(dh * dp1))?,
        // `C_eq P/(1 + C_eq H P)` (seed 002 eq. 17 with a perfect model and `H = 1`)
        reference: Tf::new(e(&(&(nc * dm1) * np) * dh), x.clone())?,
        // `P/(1 + C_eq H P)` (seed 002 eq. 19)
        disturbance: Tf::new(&e(np * dh) * aeq, &q(g.clone()) * x)?,
        // `C_eq/(1 + C_eq H P)`
        control: Tf::new(q(&(&(nc * dm1) * dp) * dh), x.clone())?,
        // no single rational controller: the predictor holds a delay
        controller: None,
        reference_controller: None,
        smith: Some(sp.clone()),
        characteristic: x.clone(),
    })
}

/// The pieces of a Smith-predictor loop (see [`loops`]): `X = A + B e^{-tau s}` with
/// `A = Aeq Dh Dp'` and `B = Nc Nh Np Dm'`.
struct LoopParts {
    np: Poly,
    dp: Poly,
    tau: f64,
    nc: Poly,
    dm1: Poly,
    dp1: Poly,
    nh: Poly,
    dh: Poly,
    g: Poly,
    aeq: QuasiPoly,
    a: QuasiPoly,
    b: Poly,
    x: QuasiPoly,
}

fn loop_parts(p: &Tf, sp: &SmithPredictor) -> Result<LoopParts> {
    let (np, dp, tau) = p.as_rational_delay().ok_or_else(|| {
        Error::InvalidInput(format!(
            "the Smith-predictor analysis needs a plant rational times one delay, got {p}"
        ))
    })?;
    let (nc, dc) = rational_parts(&sp.controller, "primary controller")?;
    let (nm, dm) = rational_parts(&sp.model, "model")?;
    let (nh, dh) = rational_parts(&sp.filter, "measurement filter")?;
    let (g, dm1, dp1) = match proportional(&dm, dp) {
        Some(r) => (dp.clone(), Poly::constant(r), Poly::constant(1.0)),
        None => (Poly::constant(1.0), dm.clone(), dp.clone()),
    };
    let ncnm = &nc * &nm;
    let aeq = clean(QuasiPoly::from_terms(vec![
        (0.0, &(&dc * &dm) + &ncnm),
        (sp.model_delay, ncnm.scale(-1.0)),
    ]));
    let a = &aeq * &QuasiPoly::from_poly(&dh * &dp1);
    let b = &(&(&nc * &nh) * np) * &dm1;
    let x = clean(&a + &QuasiPoly::delayed(b.clone(), tau));
    Ok(LoopParts {
        np: np.clone(),
        dp: dp.clone(),
        tau,
        nc,
        dm1,
        dp1,
        nh,
        dh,
        g,
        aeq,
        a,
        b,
        x,
    })
}

/// The one stability verdict of a Smith predictor around a plant, hidden modes included, and the delay
/// margin of the loop as it is (see [`verdict`]).
#[derive(Clone, Debug, Serialize)]
pub struct SmithVerdict {
    /// Internally (asymptotically) stable: every root of the characteristic quasi-polynomial
    /// `g X` (`X` of [`loops`], `g` the hidden plant poles) in the open left half-plane.
    pub stable: bool,
    /// The rightmost roots of `X` (the hidden poles are listed separately).
    pub roots: crate::stability::CharacteristicRoots,
    /// The plant poles the predictor cannot move (roots of `g`).
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub hidden_poles: Vec<crate::linalg::C64>,
    /// The largest real part over the roots of `X` and the hidden poles (1/s).
    pub spectral_abscissa: f64,
    /// The plant's delay (s).
    pub plant_delay_s: f64,
    /// The model's delay (s).
    pub model_delay_s: f64,
    /// The current delay mismatch `plant delay - model delay` (s).
    pub current_mismatch_s: f64,
    /// The delay margin of the actual loop: the smallest extra plant delay at which a root of
    /// `X = A + B e^{-tau s}` reaches the imaginary axis (`inf` when none does; `None` when the loop is
    /// not stable; JSON `null` for both, `stable` tells them apart).
    pub delay_margin_s: Option<f64>,
    /// The frequency (rad/s) of that crossing.
    pub delay_margin_rad_s: Option<f64>,
    /// The verdict in words.
    pub reason: SmithStability,
    /// Notes.
    pub warnings: Vec<SmithWarning>,
}

/// The stability verdict of a Smith predictor loop, in words (serialised as its sentence).
#[derive(Clone, Debug, PartialEq)]
pub enum SmithStability {
    /// The plant's integrator is a hidden mode: not asymptotically stable whatever the controller.
    HiddenIntegrator,
    /// An unstable plant pole is a hidden mode: not stable whatever the controller.
    HiddenUnstablePole {
        /// The pole.
        pole: crate::linalg::C64,
    },
    /// A characteristic root in the closed right half-plane.
    Unstable {
        /// The rightmost root's real part (1/s).
        spectral_abscissa: f64,
    },
    /// Every root (hidden modes included) in the open left half-plane.
    Stable {
        /// The largest real part over the roots and the hidden poles (1/s).
        spectral_abscissa: f64,
    },
}

impl core::fmt::Display for SmithStability {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SmithStability::HiddenIntegrator => f.write_str("NOT asymptotically stable: the plant pole at 0 (an integrator) is a hidden mode of the Smith predictor (a root of the characteristic equation whatever the controller); an input-disturbance step leaves a non-decaying error"),
            SmithStability::HiddenUnstablePole { pole } => write!(
                f,
                "NOT stable: the unstable plant pole {} is a hidden mode of the Smith predictor (a root of the characteristic equation whatever the controller)",
                show(*pole)
            ),
            SmithStability::Unstable { spectral_abscissa } => write!(
                f,
                "NOT stable: rightmost characteristic root at Re s = {spectral_abscissa:.6} 1/s"
            ),
            SmithStability::Stable { spectral_abscissa } => write!(
                f,
                "stable: rightmost characteristic root at Re s = {spectral_abscissa:.6} 1/s"
            ),
        }
    }
}

/// What limits a Smith predictor's delay margin or mismatch analysis (serialised as its sentence).
#[derive(Clone, Debug, PartialEq)]
pub enum SmithWarning {
    /// `|B/A|` is large at the top of the frequency grid: crossings beyond it may exist.
    HighFrequencyGain {
        /// `|B/A|` there.
        ratio: f64,
        /// The top of the grid (rad/s).
        w_rad_s: f64,
    },
    /// `|T0| >= 1/2` up to the top of the grid: the seed 002 bound does not exist.
    NoMismatchBound,
    /// The seed 002 bound is derived for `H = 1`; with a filter only the exact range applies.
    BoundNeedsPlainPredictor,
}

impl core::fmt::Display for SmithWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SmithWarning::HighFrequencyGain { ratio, w_rad_s } => write!(
                f,
                "|B/A| = {ratio:.3} at {w_rad_s:.3e} rad/s: the loop's high-frequency gain is large, crossings beyond the grid may exist"
            ),
            SmithWarning::NoMismatchBound => {
                f.write_str("|T0| >= 1/2 up to the top of the grid: no mismatch bound")
            }
            SmithWarning::BoundNeedsPlainPredictor => f.write_str("the bound of seed 002 eqs. 22–24 is derived for the plain predictor (H = 1); with a filter only the exact range applies"),
        }
    }
}

/// Why a part of a [`SmithAnalysis`] is missing (serialised as its sentence).
#[derive(Clone, Debug, PartialEq)]
pub enum SmithNote {
    /// [`mismatch`] found no stable mismatch range.
    NoMismatchRange {
        /// Why (the core's message).
        why: String,
    },
    /// The loop is not stable: no step responses.
    NoSteps {
        /// The verdict.
        verdict: SmithStability,
    },
}

impl core::fmt::Display for SmithNote {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SmithNote::NoMismatchRange { why } => write!(f, "no mismatch range: {why}"),
            SmithNote::NoSteps { verdict } => {
                write!(f, "no step responses: the closed loop is {verdict}")
            }
        }
    }
}

crate::serde_util::serialize_as_text!(SmithStability, SmithWarning, SmithNote);

/// The stability verdict of `sp` around the plant `p` (rational times one delay) from one computation:
/// the rightmost roots of the exact characteristic quasi-polynomial `X = A + B e^{-tau s}` of the loop and
/// the hidden plant poles `g` (the full characteristic equation is `g X = 0`: with `Dm = g Dm'`,
/// `Dp = g Dp'`, `Dc Dm Dp Dh (1 + Gc Gm (1 - e^{-Lm s}) + Gc H P) = g X`). A Smith predictor around a plant
/// with an unstable or integrating pole that the model shares is therefore never internally stable
/// (for an integrator: not asymptotically stable, an input-disturbance step leaves a non-decaying error).
///
/// The delay margin is that of the loop as it is, with the plant's own delay `tau` (not the model's):
/// the smallest `dt > 0` for which `A + B e^{-(tau + dt) s}` has a root on the imaginary axis
/// (`crossing_delays`); its agreement with the first loss of stability found by bisection on the roots
/// is tested.
pub fn verdict(p: &Tf, sp: &SmithPredictor) -> Result<SmithVerdict> {
    let lp = loop_parts(p, sp)?;
    let mut hidden = lp.g.roots()?;
    crate::poly::sort_roots(&mut hidden);
    let roots = crate::stability::characteristic_roots(&lp.x, 6)?;
    let hidden_bad: Vec<_> = hidden
        .iter()
        .filter(|z| z.re.is_nan() || z.re >= 0.0)
        .copied()
        .collect();
    let spectral_abscissa = hidden
        .iter()
        .map(|z| z.re)
        .fold(roots.spectral_abscissa, f64::max);
    let stable = roots.stable && hidden_bad.is_empty();
    let mut warnings = Vec::new();
    let reason = if let Some(z) = hidden_bad.first() {
        if z.norm() <= 1e-12 {
            SmithStability::HiddenIntegrator
        } else {
            SmithStability::HiddenUnstablePole { pole: *z }
        }
    } else if !roots.stable {
        SmithStability::Unstable {
            spectral_abscissa: roots.spectral_abscissa,
        }
    } else {
        SmithStability::Stable { spectral_abscissa }
    };
    let (delay_margin_s, delay_margin_rad_s) = if stable {
        let (f_lo, f_hi) = feature_band(sp)?;
        let (_, (above, w)) = crossing_delays(
            &lp.a,
            &lp.b,
            lp.tau,
            sp.model_delay,
            f_lo,
            f_hi,
            &mut warnings,
        );
        (Some(above - lp.tau), w)
    } else {
        (None, None)
    };
    Ok(SmithVerdict {
        stable,
        roots,
        hidden_poles: hidden,
        spectral_abscissa,
        plant_delay_s: lp.tau,
        model_delay_s: sp.model_delay,
        current_mismatch_s: lp.tau - sp.model_delay,
        delay_margin_s,
        delay_margin_rad_s,
        reason,
        warnings,
    })
}

/// IMC (seed 001 §4.3) for a stable, minimum-phase model `Gm e^{-Ls}`: `Q = Gm^{-1}/(lambda s + 1)^r`
/// (`r` the model's relative degree, so `Q` is proper), realised as a Smith predictor with the primary
/// controller `Gc = Q/(1 - Q Gm) = Gm^{-1}/((lambda s + 1)^r - 1)`. With a perfect model the reference
/// loop is `e^{-Ls}/(lambda s + 1)^r` (tested).
///
/// ```
/// use seigyo::{C64, Tf, smith::{imc, loops}};
/// // A perfect model: the reference loop is e^{-L s}/(lambda s + 1)^r, here e^{-0.5 s}/(0.5 s + 1).
/// let g: Tf = "exp(-0.5*s)/(s+1)".parse()?;
/// let r = loops(&g, &imc(&g, 0.5)?)?.reference;
/// let jw = C64::new(0.0, 2.0);
/// assert!((r.eval(jw) - (-0.5 * jw).exp() / (0.5 * jw + 1.0)).norm() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn imc(model: &Tf, lambda: f64) -> Result<SmithPredictor> {
    if !(lambda > 0.0 && lambda.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the IMC filter time constant lambda must be positive, got {lambda}"
        )));
    }
    let (n, d, _) = model.as_rational_delay().ok_or_else(|| {
        Error::InvalidInput(format!(
            "the IMC model must be rational times one delay, got {model}"
        ))
    })?;
    for z in n.roots()? {
        if z.re >= 0.0 {
            return Err(Error::Unsupported(format!(
                "IMC as implemented inverts the model: its zero {z} is not in the left half-plane"
            )));
        }
    }
    for p in d.roots()? {
        if p.re >= 0.0 {
            return Err(Error::Unsupported(format!(
                "IMC (and the Smith predictor) need a stable plant model; {model} has the pole {p}"
            )));
        }
    }
    let r = d.degree().saturating_sub(n.degree()).max(1) as u32;
    let f_den = Poly::new([lambda, 1.0]).pow(r);
    let minus_one = &f_den - &Poly::constant(1.0);
    // Gc = (D/N) / ((lambda s + 1)^r - 1): numerator D, denominator N ((lambda s + 1)^r - 1)
    let gc = Tf::rational(d.clone(), n * &minus_one)?;
    SmithPredictor::new(gc, model)
}

/// Robustness of a Smith predictor to a delay mismatch (plant `Gm e^{-(Lm + dL) s}`).
#[derive(Clone, Debug, Serialize)]
pub struct MismatchAnalysis {
    /// The exact stable interval of `dL` containing 0, `[lo, hi]` (s): from the delays at which a root of
    /// `A + B e^{-tau s}` crosses the imaginary axis (`|A(jw)| = |B(jw)|`, `tau = (2 pi m - arg(-A/B))/w`).
    /// `lo = -Lm` when the loop stays stable down to no delay; `hi = inf` when no crossing exists.
    pub delay_mismatch_range_s: [f64; 2],
    /// The frequencies (rad/s) at which roots cross at the two ends of the range.
    pub crossing_rad_s: [Option<f64>; 2],
    /// Seed 002 eqs. 22–24 applied to the delay-free closed loop `T0 = Gc Gm/(1 + Gc Gm)`: with `w0` the
    /// highest frequency where `|T0| >= 1/2` and `beta = max_{w <= w0} |T0|`, every
    /// `|dL| < (2/w0) asin(1/(2 beta))` is stable (`inf` when `|T0| < 1/2` everywhere). Only meaningful for
    /// `H = 1`.
    pub mismatch_bound_s: Option<f64>,
    /// `w0` and `beta` of the bound.
    pub bound_w0_rad_s: Option<f64>,
    /// `beta`.
    pub bound_beta: Option<f64>,
    /// Notes.
    pub warnings: Vec<SmithWarning>,
}

/// A root for messages: `1.5`, `-0.5 + 2j`.
fn show(z: crate::linalg::C64) -> String {
    if z.im == 0.0 {
        format!("{}", z.re)
    } else {
        format!(
            "{} {} {}j",
            z.re,
            if z.im < 0.0 { "-" } else { "+" },
            z.im.abs()
        )
    }
}

/// The frequency band `[f_lo, f_hi]` (rad/s) searched for crossings: three decades beyond the features
/// (poles, zeros) of `Gc Gm H`.
fn feature_band(sp: &SmithPredictor) -> Result<(f64, f64)> {
    let g0 = sp.controller.mul(&sp.model)?.mul(&sp.filter)?;
    let feat = crate::freq::feature_frequencies(&g0);
    let f_hi = feat.iter().cloned().fold(1.0f64, f64::max) * 1e3;
    let f_lo = feat.iter().cloned().fold(f64::INFINITY, f64::min).min(1.0) * 1e-3;
    Ok((f_lo, f_hi))
}

/// The delays nearest to `tau` at which a root of `A(s) + B(s) e^{-t s}` lies on the imaginary axis, `t`
/// the (plant) delay: `((t_below, w), (t_above, w))` with `t_below < tau < t_above`, `t_below = 0` and
/// `t_above = inf` (frequency `None`) when there is no crossing on that side.
///
/// At a crossing `s = j w` (`w > 0`) both `|A(jw)| = |B(jw)|` and `e^{-j w t} = -A(jw)/B(jw)`, so
/// `t = (2 pi m - arg(-A/B))/w`, `m` integer (Walton & Marshall's direct method). `A` may hold the model's
/// delay `lm` (its term oscillates with period `2 pi/lm` in `w`): the sign changes of `|A|^2 - |B|^2` are
/// searched on a logarithmic grid over `[f_lo, f_hi]` joined with a uniform grid of step `pi/(16 lm)`,
/// then bisected.
#[allow(clippy::type_complexity)]
fn crossing_delays(
    a: &QuasiPoly,
    b: &Poly,
    tau: f64,
    lm: f64,
    f_lo: f64,
    f_hi: f64,
    warnings: &mut Vec<SmithWarning>,
) -> ((f64, Option<f64>), (f64, Option<f64>)) {
    let mut w = crate::freq::logspace(f_lo, f_hi, 4000);
    if lm > 0.0 {
        let dw = core::f64::consts::PI / (16.0 * lm);
        let n = ((f_hi / dw) as usize).min(40_000);
        w.extend((1..=n).map(|k| k as f64 * dw));
        w.sort_by(f64::total_cmp);
        w.dedup();
    }
    let f = |x: f64| a.eval_jw(x).norm_sqr() - b.eval_jw(x).norm_sqr();
    let mut crossings = Vec::new();
    let mut prev = (w[0], f(w[0]));
    for &x in &w[1..] {
        let fx = f(x);
        if (fx > 0.0) != (prev.1 > 0.0) {
            crossings.push(crate::freq::bisect(&f, prev.0, x));
        }
        prev = (x, fx);
    }
    let top = b.eval_jw(f_hi).norm() / a.eval_jw(f_hi).norm();
    if top > 0.5 {
        warnings.push(SmithWarning::HighFrequencyGain {
            ratio: top,
            w_rad_s: f_hi,
        });
    }
    let period = 2.0 * core::f64::consts::PI;
    let (mut above, mut below): ((f64, Option<f64>), (f64, Option<f64>)) =
        ((f64::INFINITY, None), (0.0, None));
    for &wc in &crossings {
        let phi = (-a.eval_jw(wc) / b.eval_jw(wc)).arg();
        // t = (base + 2 pi m)/w >= 0
        let base = (-phi).rem_euclid(period);
        let m_above = ((tau * wc - base) / period).floor() + 1.0;
        let t_above = (base + m_above * period) / wc;
        let t_above = if t_above <= tau {
            t_above + period / wc
        } else {
            t_above
        };
        if t_above < above.0 {
            above = (t_above, Some(wc));
        }
        let m_below = ((tau * wc - base) / period).ceil() - 1.0;
        if m_below >= 0.0 {
            let t_below = (base + m_below * period) / wc;
            if t_below < tau && t_below > below.0 {
                below = (t_below, Some(wc));
            }
        }
    }
    (below, above)
}

/// The stable range of the delay mismatch and the sufficient bound (see [`MismatchAnalysis`]).
///
/// Why `T0` and not `Gc G` (as seed 002 writes eqs. 22–24): with the plant delay `L + dL` the
/// characteristic equation is `1 + Gc G + Gc G e^{-Ls} (e^{-dL s} - 1) = 0`, i.e.
/// `1 + T0 e^{-Ls} (e^{-dL s} - 1) = 0`; as `|e^{-j w dL} - 1| = 2 |sin(w dL/2)|`, the small-gain theorem
/// gives stability if `2 |T0(jw)| |sin(w dL/2)| < 1` for all `w`, whence the bound. Applied to the open loop
/// `Gc G`, which is unbounded at low frequency with integral action, `beta` is infinite and the bound is 0.
pub fn mismatch(sp: &SmithPredictor) -> Result<MismatchAnalysis> {
    let lm = sp.model_delay;
    let (a, b) = sp.char_parts()?;
    let mut warnings = Vec::new();
    // the plant of this analysis is the model itself: its poles are hidden modes of the predictor
    let (_, dm) = rational_parts(&sp.model, "model")?;
    if let Some(z) = dm.roots()?.into_iter().find(|z| z.re >= 0.0) {
        return Err(Error::Unsupported(format!(
            "the model has the pole {}: around a plant with that pole the Smith predictor is not internally stable for any delay (the pole is a hidden mode of the predictor, a root of the characteristic equation), so there is no stable mismatch range",
            show(z)
        )));
    }
    let nominal =
        crate::stability::characteristic_roots(&(&a + &QuasiPoly::delayed(b.clone(), lm)), 3)?;
    if !nominal.stable {
        return Err(Error::Unsupported(
            "the nominal Smith-predictor loop is unstable: there is no stable mismatch range"
                .into(),
        ));
    }
    let (f_lo, f_hi) = feature_band(sp)?;
    let ((below, below_w), (above, above_w)) =
        crossing_delays(&a, &b, lm, lm, f_lo, f_hi, &mut warnings);
    let (below, above) = ((below.max(0.0) - lm, below_w), (above - lm, above_w));
    // Seed 002 eqs. 22–24 on T0 = Gc Gm / (1 + Gc Gm)
    let g0 = sp.controller.mul(&sp.model)?;
    let t0 = g0.feedback_unity()?;
    let grid = crate::freq::logspace(f_lo, f_hi, 4000);
    let mag: Vec<f64> = grid.iter().map(|&x| t0.eval_jw(x).norm()).collect();
    let (bound, w0, beta) = match (0..grid.len()).rev().find(|&i| mag[i] >= 0.5) {
        None => (Some(f64::INFINITY), None, None),
        Some(i) if i + 1 == grid.len() => {
            warnings.push(SmithWarning::NoMismatchBound);
            (None, None, None)
        }
        Some(i) => {
            let g = |x: f64| t0.eval_jw(x).norm() - 0.5;
            let w0 = crate::freq::bisect(&g, grid[i], grid[i + 1]);
            // the largest |T0| on [0, w0]: the grid's maximum refined by golden section around it
            let k = (0..=i)
                .max_by(|&p, &q| mag[p].total_cmp(&mag[q]))
                .unwrap_or(0);
            let (_, peak) = crate::freq::refine_peak(
                &|x: f64| t0.eval_jw(x).norm(),
                grid[k.saturating_sub(1)],
                grid[(k + 1).min(i + 1)].min(w0),
            );
            let beta = peak.max(mag[k]).max(t0.eval_jw(0.0).norm()).max(0.5);
            (
                Some(2.0 / w0 * (1.0 / (2.0 * beta)).min(1.0).asin()),
                Some(w0),
                Some(beta),
            )
        }
    };
    if sp
        .filter
        .as_rational_delay()
        .map(|(n, d, _)| n.degree() != 0 || d.degree() != 0 || n.leading() != d.leading())
        .unwrap_or(true)
    {
        warnings.push(SmithWarning::BoundNeedsPlainPredictor);
    }
    Ok(MismatchAnalysis {
        delay_mismatch_range_s: [below.0, above.0],
        crossing_rad_s: [below.1, above.1],
        mismatch_bound_s: bound,
        bound_w0_rad_s: w0,
        bound_beta: beta,
        warnings,
    })
}

/// A Smith-predictor loop analysed with the exact delay: the design layer's one [`LoopAnalysis`] of its
/// loop (verdict with the hidden modes, margins, steps, control signal) and what only a predictor has, its
/// robustness to a delay mismatch.
#[derive(Clone, Debug, Serialize)]
pub struct SmithAnalysis {
    /// The loop's analysis; its [`LoopAnalysis::verdict`] is the one stability verdict (hidden modes
    /// included) and its responses are there only when that verdict is stable.
    pub analysis: LoopAnalysis,
    /// Robustness of the predictor to a delay mismatch (the model's rational part as the plant, delay
    /// `Lm + dL`); `None` when that loop is not internally stable (the reason in [`Self::notes`]).
    pub mismatch: Option<MismatchAnalysis>,
    /// Why a part is missing.
    pub notes: Vec<SmithNote>,
}

impl SmithAnalysis {
    /// The one stability verdict (hidden modes included).
    pub fn verdict(&self) -> Result<&SmithVerdict> {
        self.analysis.verdict.as_ref().ok_or_else(|| {
            Error::Numerical("a Smith predictor's analysis without its verdict".into())
        })
    }
}

/// Analyses the Smith predictor `sp` around the plant `p`: the loop's [`LoopAnalysis`] (the verdict first;
/// steps and control signal on `points` points only when the loop is stable) and the mismatch range.
pub fn analyze(
    p: &Tf,
    sp: &SmithPredictor,
    opts: &crate::time::StepOptions,
    points: usize,
) -> Result<SmithAnalysis> {
    let analysis = crate::design::Loop::smith(p, sp)?.analyze(&crate::design::AnalysisOptions {
        step: *opts,
        spec: None,
        roots: 4,
        responses: Some(points),
    })?;
    let mut notes = Vec::new();
    let mismatch = match mismatch(sp) {
        Ok(m) => Some(m),
        Err(Error::Unsupported(why)) => {
            notes.push(SmithNote::NoMismatchRange { why });
            None
        }
        Err(e) => return Err(e),
    };
    match (&analysis.verdict, &analysis.step_error) {
        (Some(v), _) if !v.stable => notes.push(SmithNote::NoSteps {
            verdict: v.reason.clone(),
        }),
        // a stable loop whose responses could not be simulated: that is the answer
        (_, Some(crate::design::StepProblem::Failed(e))) => return Err(e.clone()),
        _ => {}
    }
    Ok(SmithAnalysis {
        analysis,
        mismatch,
        notes,
    })
}

#[cfg(test)]
mod tests;
