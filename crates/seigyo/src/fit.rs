//! Low-order models of a plant: first order plus dead time (FOPTD), second order plus dead time (SOPTD)
//! and integrator plus dead time (IPDT), so that every table rule applies to every plant.
//!
//! Three routes, each reported with the fit's error on the step response:
//! - **exact**: the plant already has the form (recognised structurally, no approximation);
//! - **half rule** (Skogestad, J. Process Control 13, 2003, §3): for a plant with real poles, RHP real
//!   zeros and one delay; the largest neglected lag is split half to the kept lag and half to the delay,
//!   the smaller lags and the inverse-response time constants go to the delay;
//! - **least squares** on the exact step response (delays simulated exactly) or on the frequency response up
//!   to the plant's phase crossover, minimised by COBYLA with the static gain held at its exact value.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::poly::Poly;
use crate::tf::Tf;

/// The form of the low-order model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// `K e^{-Ls}/(T s + 1)`.
    Foptd,
    /// `K e^{-Ls}/((T1 s + 1)(T2 s + 1))`.
    Soptd,
    /// `K e^{-Ls}/s`.
    Ipdt,
}

impl ModelKind {
    /// Parses `foptd|soptd|ipdt`.
    pub fn parse(s: &str) -> Result<ModelKind> {
        Ok(match s {
            "foptd" => ModelKind::Foptd,
            "soptd" => ModelKind::Soptd,
            "ipdt" => ModelKind::Ipdt,
            o => {
                return Err(Error::InvalidInput(format!(
                    "unknown model form '{o}' (foptd, soptd, ipdt)"
                )));
            }
        })
    }
}

/// How the model was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitMethod {
    /// The plant has the form already.
    Exact,
    /// Skogestad's half rule.
    HalfRule,
    /// Least squares on the step response.
    Step,
    /// Least squares on the frequency response.
    Frequency,
}

impl FitMethod {
    /// Parses `half-rule|step|frequency`.
    pub fn parse(s: &str) -> Result<FitMethod> {
        Ok(match s {
            "half-rule" => FitMethod::HalfRule,
            "step" => FitMethod::Step,
            "frequency" => FitMethod::Frequency,
            o => {
                return Err(Error::InvalidInput(format!(
                    "unknown fit method '{o}' (half-rule, step, frequency)"
                )));
            }
        })
    }
}

/// A low-order model with dead time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum LowOrder {
    /// `gain e^{-delay s}/(time_constant s + 1)`.
    Foptd {
        /// Static gain `K`.
        gain: f64,
        /// Time constant `T` (s).
        time_constant: f64,
        /// Dead time `L` (s).
        delay: f64,
    },
    /// `gain e^{-delay s}/((t1 s + 1)(t2 s + 1))`, `t1 >= t2`.
    Soptd {
        /// Static gain `K`.
        gain: f64,
        /// Larger time constant (s).
        t1: f64,
        /// Smaller time constant (s).
        t2: f64,
        /// Dead time (s).
        delay: f64,
    },
    /// `gain e^{-delay s}/s` (`gain` is the velocity gain, 1/s per unit input).
    Ipdt {
        /// Velocity gain.
        gain: f64,
        /// Dead time (s).
        delay: f64,
    },
}

impl LowOrder {
    /// The model as a transfer function.
    pub fn tf(&self) -> Result<Tf> {
        match *self {
            LowOrder::Foptd {
                gain,
                time_constant,
                delay,
            } => Tf::with_delay(Poly::constant(gain), Poly::new([time_constant, 1.0]), delay),
            LowOrder::Soptd {
                gain,
                t1,
                t2,
                delay,
            } => Tf::with_delay(
                Poly::constant(gain),
                &Poly::new([t1, 1.0]) * &Poly::new([t2, 1.0]),
                delay,
            ),
            LowOrder::Ipdt { gain, delay } => {
                Tf::with_delay(Poly::constant(gain), Poly::new([1.0, 0.0]), delay)
            }
        }
    }

    /// The dead time.
    pub fn delay(&self) -> f64 {
        match *self {
            LowOrder::Foptd { delay, .. }
            | LowOrder::Soptd { delay, .. }
            | LowOrder::Ipdt { delay, .. } => delay,
        }
    }

    /// The (static or velocity) gain.
    pub fn gain(&self) -> f64 {
        match *self {
            LowOrder::Foptd { gain, .. }
            | LowOrder::Soptd { gain, .. }
            | LowOrder::Ipdt { gain, .. } => gain,
        }
    }

    /// The unit-step response at `t` in closed form.
    pub fn step_at(&self, t: f64) -> f64 {
        let tp = t - self.delay();
        if tp <= 0.0 {
            return 0.0;
        }
        match *self {
            LowOrder::Foptd {
                gain,
                time_constant,
                ..
            } => gain * -(-tp / time_constant).exp_m1(),
            LowOrder::Soptd { gain, t1, t2, .. } => gain * soptd_step(t1, t2, tp),
            LowOrder::Ipdt { gain, .. } => gain * tp,
        }
    }
}

/// `1 - (T1 e^{-t/T1} - T2 e^{-t/T2})/(T1 - T2)`, and its limit `1 - (1 + t/T) e^{-t/T}` for `T1 = T2`
/// (the two forms agree to ~1e-8 at the switch).
fn soptd_step(t1: f64, t2: f64, t: f64) -> f64 {
    if (t1 - t2).abs() <= 1e-5 * t1.max(t2) {
        let tm = 0.5 * (t1 + t2);
        1.0 - (1.0 + t / tm) * (-t / tm).exp()
    } else {
        1.0 - (t1 * (-t / t1).exp() - t2 * (-t / t2).exp()) / (t1 - t2)
    }
}

/// A fitted model with its provenance and quality.
#[derive(Clone, Debug, Serialize)]
pub struct Fit {
    /// The model.
    pub model: LowOrder,
    /// How it was obtained.
    pub method: FitMethod,
    /// RMS of the step-response difference (model minus plant, exact delays) over the plant's horizon,
    /// relative to the largest |step response| of the plant.
    pub step_rms_error: f64,
    /// The horizon of that comparison (s).
    pub horizon_s: f64,
    /// Notes (e.g. approximations the half rule made).
    pub warnings: Vec<FitWarning>,
}

/// What a [`Fit`] says about its model; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum FitWarning {
    /// The half rule approximates for tuning; it does not fit the response.
    HalfRule,
    /// The model's step response is far from the plant's.
    PoorFit {
        /// The model's form.
        kind: ModelKind,
        /// RMS of the step-response difference, relative (a fraction, printed in %).
        rms_error: f64,
    },
}

impl core::fmt::Display for FitWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FitWarning::HalfRule => write!(
                f,
                "half rule: an approximation made for tuning (Skogestad 2003), not a best fit of the response"
            ),
            FitWarning::PoorFit { kind, rms_error } => write!(
                f,
                "the {kind:?} model's step response differs from the plant's by {:.1} % RMS: rules tuned on it may not suit the plant",
                100.0 * rms_error
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(FitWarning);

/// Recognises a plant that has the form already (up to scaling of numerator and denominator).
///
/// ```
/// use seigyo::fit::{LowOrder, ModelKind, as_low_order};
/// // 4 e^{-0.1 s}/(s + 2) is the FOPTD 2 e^{-0.1 s}/(0.5 s + 1): K = G(0) = 2, T = 1/2.
/// let m = as_low_order(&"4*exp(-0.1*s)/(s+2)".parse()?, ModelKind::Foptd);
/// let Some(LowOrder::Foptd { gain, time_constant, delay }) = m else { panic!("{m:?}") };
/// assert!((gain - 2.0).abs() < 1e-15 && (time_constant - 0.5).abs() < 1e-15 && delay == 0.1);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn as_low_order(g: &Tf, kind: ModelKind) -> Option<LowOrder> {
    let (n, d, l) = g.as_rational_delay()?;
    if n.degree() != 0 || n.is_zero() {
        return None;
    }
    let k = n.leading();
    let c = d.coeffs();
    match (kind, c.len()) {
        (ModelKind::Ipdt, 2) if c[1] == 0.0 && c[0] != 0.0 => Some(LowOrder::Ipdt {
            gain: k / c[0],
            delay: l,
        }),
        (ModelKind::Foptd, 2) if c[1] != 0.0 && c[0] / c[1] > 0.0 => Some(LowOrder::Foptd {
            gain: k / c[1],
            time_constant: c[0] / c[1],
            delay: l,
        }),
        (ModelKind::Soptd, 3) if c[2] != 0.0 => {
            // c0 s^2 + c1 s + c2 = c2 (T1 s + 1)(T2 s + 1): T1 T2 = c0/c2, T1 + T2 = c1/c2, both real > 0
            let (p, q) = (c[0] / c[2], c[1] / c[2]);
            let disc = q * q - 4.0 * p;
            if !(p > 0.0 && q > 0.0 && disc >= 0.0) {
                return None;
            }
            let t1 = 0.5 * (q + disc.sqrt());
            Some(LowOrder::Soptd {
                gain: k / c[2],
                t1,
                t2: p / t1,
                delay: l,
            })
        }
        _ => None,
    }
}

/// Poles and zeros of a rational-times-delay plant, classified for the half rule.
struct Factors {
    lags: Vec<f64>,
    integrators: usize,
    inverse_response: Vec<f64>,
    delay: f64,
}

fn factors(g: &Tf) -> Result<Factors> {
    let (n, d, l) = g.as_rational_delay().ok_or_else(|| {
        Error::Unsupported(format!(
            "the half rule needs a plant rational apart from one delay; {g} is not (use a least-squares fit)"
        ))
    })?;
    let real = |z: &crate::linalg::C64| z.im.abs() <= 1e-9 * z.norm().max(1e-300);
    let mut f = Factors {
        lags: Vec::new(),
        integrators: 0,
        inverse_response: Vec::new(),
        delay: l,
    };
    for p in d.roots()? {
        if !real(&p) {
            return Err(Error::Unsupported(format!(
                "the half rule needs real poles; {g} has the complex pair {:.6} ± {:.6}j (use a least-squares fit)",
                p.re,
                p.im.abs()
            )));
        }
        if p.norm() == 0.0 {
            f.integrators += 1;
        } else if p.re < 0.0 {
            f.lags.push(-1.0 / p.re);
        } else {
            return Err(Error::Unsupported(format!(
                "{g} is unstable (pole at {}): the low-order models here describe stable or integrating plants",
                p.re
            )));
        }
    }
    for z in n.roots()? {
        if !real(&z) || z.re <= 0.0 {
            return Err(Error::Unsupported(format!(
                "{g} has the zero {:.6}{:+.6}j: the half rule is implemented for right-half-plane real zeros only (Skogestad's cancellation rules for other zeros are not); use a least-squares fit",
                z.re, z.im
            )));
        }
        f.inverse_response.push(1.0 / z.re);
    }
    if f.integrators > 1 {
        return Err(Error::Unsupported(format!(
            "{g} has {} integrators: no FOPTD/SOPTD/IPDT model describes it",
            f.integrators
        )));
    }
    f.lags.sort_by(|a, b| b.total_cmp(a));
    Ok(f)
}

/// Skogestad's half rule. With the lags sorted `tau_1 >= tau_2 >= ...`, the delay `theta_0` and the
/// inverse-response time constants `T_j` (RHP zeros at `1/T_j`):
/// - FOPTD: `T = tau_1 + tau_2/2`, `L = theta_0 + tau_2/2 + sum_{i>=3} tau_i + sum T_j`;
/// - SOPTD: `T1 = tau_1`, `T2 = tau_2 + tau_3/2`, `L = theta_0 + tau_3/2 + sum_{i>=4} tau_i + sum T_j`;
/// - IPDT (one integrator, the limit `tau_1 -> inf` of the FOPTD rule): `L = theta_0 + tau_2/2 +
///   sum_{i>=3} tau_i + sum T_j`, with `tau_2` the largest lag.
///
/// The gain is exact: `G(0)`, or `lim s G(s)` for the integrator.
pub fn half_rule(g: &Tf, kind: ModelKind) -> Result<LowOrder> {
    let f = factors(g)?;
    let tau = |i: usize| f.lags.get(i).copied().unwrap_or(0.0);
    let rest = |from: usize| f.lags.iter().skip(from).sum::<f64>();
    let base = f.delay + f.inverse_response.iter().sum::<f64>();
    match (kind, f.integrators) {
        (ModelKind::Ipdt, 1) => {
            let gain = integrator_gain(g)?;
            Ok(LowOrder::Ipdt {
                gain,
                delay: base + tau(0) / 2.0 + rest(1),
            })
        }
        (ModelKind::Ipdt, _) => Err(Error::Unsupported(format!(
            "{g} has no integrator: fit a FOPTD or SOPTD model"
        ))),
        (_, 1) => Err(Error::Unsupported(format!(
            "{g} has an integrator: fit an IPDT model"
        ))),
        (ModelKind::Foptd, _) => {
            if f.lags.is_empty() {
                return Err(Error::Unsupported(format!(
                    "{g} has no lag: a FOPTD model needs a time constant"
                )));
            }
            Ok(LowOrder::Foptd {
                gain: static_gain(g)?,
                time_constant: tau(0) + tau(1) / 2.0,
                delay: base + tau(1) / 2.0 + rest(2),
            })
        }
        (ModelKind::Soptd, _) => {
            if f.lags.len() < 2 {
                return Err(Error::Unsupported(format!(
                    "{g} has fewer than two lags: fit a FOPTD model"
                )));
            }
            Ok(LowOrder::Soptd {
                gain: static_gain(g)?,
                t1: tau(0),
                t2: tau(1) + tau(2) / 2.0,
                delay: base + tau(2) / 2.0 + rest(3),
            })
        }
    }
}

fn static_gain(g: &Tf) -> Result<f64> {
    match g.dc_gain() {
        Some(k) if k.is_finite() && k != 0.0 => Ok(k),
        _ => Err(Error::Unsupported(format!(
            "{g} has no finite nonzero static gain"
        ))),
    }
}

fn integrator_gain(g: &Tf) -> Result<f64> {
    let sg = Tf::s().mul(g)?;
    match sg.dc_gain() {
        Some(k) if k.is_finite() && k != 0.0 => Ok(k),
        _ => Err(Error::Unsupported(format!(
            "{g} is not a single integrator times a stable part"
        ))),
    }
}

/// The plant's step response on `n` points over a horizon long enough to settle (stable plants) or to show
/// the ramp (an integrator).
fn plant_step(g: &Tf, n: usize) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let a = crate::time::StepRequest::new(g).points(n).run()?;
    let h = a.response.horizon_s;
    Ok((a.response.t, a.response.y, h))
}

fn step_rms(model: &LowOrder, t: &[f64], y: &[f64]) -> f64 {
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let s: f64 = t
        .iter()
        .zip(y)
        .map(|(&ti, &yi)| (model.step_at(ti) - yi).powi(2))
        .sum();
    (s / t.len() as f64).sqrt() / scale
}

/// Fits a model of `kind` to `g` by `method`; a plant that has the form already is returned exactly
/// (method [`FitMethod::Exact`]) whatever the method asked.
pub fn fit(g: &Tf, kind: ModelKind, method: FitMethod) -> Result<Fit> {
    const N: usize = 400;
    let roots = crate::stability::characteristic_roots(g.den(), 3)?;
    if roots.spectral_abscissa > 1e-9 {
        return Err(Error::Unsupported(format!(
            "{g} is unstable (a characteristic root at Re s = {:.6}): open-loop step and frequency models describe stable or integrating plants",
            roots.spectral_abscissa
        )));
    }
    let (t, y, horizon) = plant_step(g, N)?;
    let mut warnings = Vec::new();
    if let Some(m) = as_low_order(g, kind) {
        return Ok(Fit {
            step_rms_error: step_rms(&m, &t, &y),
            model: m,
            method: FitMethod::Exact,
            horizon_s: horizon,
            warnings,
        });
    }
    let model = match method {
        FitMethod::Exact => {
            return Err(Error::Unsupported(format!(
                "{g} is not of the {kind:?} form: choose a fit (half-rule, step, frequency)"
            )));
        }
        FitMethod::HalfRule => {
            warnings.push(FitWarning::HalfRule);
            half_rule(g, kind)?
        }
        FitMethod::Step => least_squares(g, kind, |m| step_rms(m, &t, &y).powi(2))?,
        FitMethod::Frequency => {
            let w = fit_band(g)?;
            let h = crate::freq::freqresp(g, &w);
            least_squares(g, kind, |m| match m.tf() {
                Ok(gm) => {
                    w.iter()
                        .zip(&h)
                        .map(|(&wi, hi)| (gm.eval_jw(wi) - hi).norm_sqr() / hi.norm_sqr())
                        .sum::<f64>()
                        / w.len() as f64
                }
                Err(_) => f64::INFINITY,
            })?
        }
    };
    let err = step_rms(&model, &t, &y);
    if err > 0.05 {
        warnings.push(FitWarning::PoorFit {
            kind,
            rms_error: err,
        });
    }
    Ok(Fit {
        model,
        method,
        step_rms_error: err,
        horizon_s: horizon,
        warnings,
    })
}

/// 60 log-spaced frequencies from a hundredth of the plant's phase crossover (or of `1/T_ar`) up to it:
/// the band a loop tuned on the model will use.
fn fit_band(g: &Tf) -> Result<Vec<f64>> {
    let m = crate::freq::margins(g)?;
    let wu = m
        .crossings
        .phase
        .iter()
        .map(|p| p.w_rad_s)
        .filter(|w| *w > 0.0)
        .fold(f64::INFINITY, f64::min);
    let hi = if wu.is_finite() {
        wu
    } else {
        10.0 / mean_residence(g)?.max(1e-12)
    };
    Ok(crate::freq::logspace(hi / 100.0, hi, 60))
}

/// `T_ar = -G'(0)/G(0) = a_1/a_0` from the denominator series `1/G = a_0 + a_1 s + ...` (stable plant), or
/// the ramp's lag for an integrator.
fn mean_residence(g: &Tf) -> Result<f64> {
    let a = crate::approx::denominator_series(g, 2)?;
    if a[0] != 0.0 {
        Ok(a[1] / a[0])
    } else {
        // 1/G = a1 s + a2 s^2 + ...: s G = 1/(a1 + a2 s + ...) = (1/a1)(1 - (a2/a1) s + ...)
        Ok(a[2] / a[1])
    }
}

/// Minimises `cost` over the free parameters of `kind` with COBYLA, the gain held at its exact value;
/// started from the moments (`T + L = T_ar`).
fn least_squares(g: &Tf, kind: ModelKind, cost: impl Fn(&LowOrder) -> f64) -> Result<LowOrder> {
    let tar = mean_residence(g)?;
    if !(tar > 0.0 && tar.is_finite()) {
        return Err(Error::Unsupported(format!(
            "{g} has a non-positive mean residence time ({tar}): no low-order lag model fits it"
        )));
    }
    let lmax = 10.0 * tar;
    let build = |x: &[f64], k: f64| -> LowOrder {
        match kind {
            ModelKind::Foptd => LowOrder::Foptd {
                gain: k,
                time_constant: x[0].exp(),
                delay: x[1] * tar,
            },
            ModelKind::Soptd => {
                // mean and relative spread of the time constants: smooth through T1 = T2
                let m = x[0].exp();
                LowOrder::Soptd {
                    gain: k,
                    t1: m * (1.0 + x[1]),
                    t2: m * (1.0 - x[1]),
                    delay: x[2] * tar,
                }
            }
            ModelKind::Ipdt => LowOrder::Ipdt {
                gain: k,
                delay: x[0] * tar,
            },
        }
    };
    let (k, x0, bounds): (f64, Vec<f64>, Vec<(f64, f64)>) = match kind {
        ModelKind::Ipdt => {
            let k = integrator_gain(g)?;
            (k, vec![0.5], vec![(0.0, lmax / tar)])
        }
        _ => {
            if g.poles()?.iter().any(|p| p.norm() == 0.0) {
                return Err(Error::Unsupported(format!(
                    "{g} has an integrator: fit an IPDT model"
                )));
            }
            let k = static_gain(g)?;
            let lt = (0.5 * tar).ln();
            let (lo, hi) = ((1e-6 * tar).ln(), (100.0 * tar).ln());
            if kind == ModelKind::Foptd {
                (k, vec![lt, 0.5], vec![(lo, hi), (0.0, lmax / tar)])
            } else {
                (
                    k,
                    vec![(0.25 * tar).ln(), 0.3, 0.5],
                    vec![(lo, hi), (0.0, 0.999_999), (0.0, lmax / tar)],
                )
            }
        }
    };
    let f = |x: &[f64], _: &mut ()| cost(&build(x, k));
    let cons: [fn(&[f64], &mut ()) -> f64; 0] = [];
    let tol = cobyla::StopTols {
        ftol_rel: 1e-12,
        xtol_rel: 1e-9,
        ..Default::default()
    };
    let (x, _) = match cobyla::minimize(
        f,
        &x0,
        &bounds,
        &cons,
        (),
        2000,
        cobyla::RhoBeg::All(0.25),
        Some(tol),
    ) {
        Ok((_, x, fx)) => (x, fx),
        Err((status, x, fx)) if fx.is_finite() => {
            let _ = status;
            (x, fx)
        }
        Err((status, _, _)) => {
            return Err(Error::Numerical(format!(
                "the least-squares fit failed ({status:?})"
            )));
        }
    };
    Ok(build(&x, k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse;

    #[test]
    fn exact_forms_are_recognised() {
        let f = fit(
            &parse("2*exp(-0.5*s)/(3*s+1)").unwrap(),
            ModelKind::Foptd,
            FitMethod::Step,
        )
        .unwrap();
        assert_eq!(f.method, FitMethod::Exact);
        assert_eq!(
            f.model,
            LowOrder::Foptd {
                gain: 2.0,
                time_constant: 3.0,
                delay: 0.5
            }
        );
        // the closed-form step agrees with the exact simulation
        assert!(f.step_rms_error < 1e-7, "{}", f.step_rms_error);
        let s = as_low_order(
            &parse("exp(-0.2*s)/((2*s+1)*(0.5*s+1))").unwrap(),
            ModelKind::Soptd,
        )
        .unwrap();
        match s {
            LowOrder::Soptd {
                gain,
                t1,
                t2,
                delay,
            } => assert!(
                (gain - 1.0).abs() < 1e-15
                    && (t1 - 2.0).abs() < 1e-14
                    && (t2 - 0.5).abs() < 1e-14
                    && delay == 0.2
            ),
            _ => panic!(),
        }
        let i = as_low_order(&parse("0.7*exp(-0.3*s)/(2*s)").unwrap(), ModelKind::Ipdt).unwrap();
        assert_eq!(
            i,
            LowOrder::Ipdt {
                gain: 0.35,
                delay: 0.3
            }
        );
    }

    /// Skogestad 2003, Example E1 style: `(-0.3 s + 1) e^{-0.1 s}/((2 s + 1)(s + 1)(0.4 s + 1)(0.2 s + 1))`
    /// by hand: FOPTD `T = 2 + 0.5 = 2.5`, `L = 0.1 + 0.5 + 0.4 + 0.2 + 0.3 = 1.5`; SOPTD `T1 = 2`,
    /// `T2 = 1 + 0.2 = 1.2`, `L = 0.1 + 0.2 + 0.2 + 0.3 = 0.8`.
    #[test]
    fn half_rule_by_hand() {
        let g = parse("(-0.3*s+1)*exp(-0.1*s)/((2*s+1)*(s+1)*(0.4*s+1)*(0.2*s+1))").unwrap();
        match half_rule(&g, ModelKind::Foptd).unwrap() {
            LowOrder::Foptd {
                gain,
                time_constant,
                delay,
            } => assert!(
                (gain - 1.0).abs() < 1e-12
                    && (time_constant - 2.5).abs() < 1e-9
                    && (delay - 1.5).abs() < 1e-9,
                "{gain} {time_constant} {delay}"
            ),
            _ => panic!(),
        }
        match half_rule(&g, ModelKind::Soptd).unwrap() {
            LowOrder::Soptd { t1, t2, delay, .. } => assert!(
                (t1 - 2.0).abs() < 1e-9 && (t2 - 1.2).abs() < 1e-9 && (delay - 0.8).abs() < 1e-9,
                "{t1} {t2} {delay}"
            ),
            _ => panic!(),
        }
        // integrating: 3/(s (s+1)(0.2 s+1)) e^{-0.1 s} -> L = 0.1 + 0.5 + 0.2
        let gi = parse("3*exp(-0.1*s)/(s*(s+1)*(0.2*s+1))").unwrap();
        match half_rule(&gi, ModelKind::Ipdt).unwrap() {
            LowOrder::Ipdt { gain, delay } => {
                assert!((gain - 3.0).abs() < 1e-12 && (delay - 0.8).abs() < 1e-9)
            }
            _ => panic!(),
        }
        // refusals name the reason
        for (e, k) in [
            ("1/(s^2+s+1)", ModelKind::Foptd),
            ("1/(s-1)", ModelKind::Foptd),
            ("(s+2)/((s+1)*(3*s+1))", ModelKind::Foptd),
            ("1/s^2", ModelKind::Ipdt),
            ("1/(s+1)", ModelKind::Ipdt),
        ] {
            // a plant outside the rule's model class: a computation without an answer, not bad input
            let r = half_rule(&parse(e).unwrap(), k);
            assert!(matches!(r, Err(Error::Unsupported(_))), "{e}: {r:?}");
        }
    }

    /// Least squares recovers a model the plant is (up to a negligible fast lag), from both the step and
    /// the frequency response; on a genuinely high-order plant the fit is better than the half rule's in the
    /// step-response error it minimises.
    #[test]
    fn least_squares_fits() {
        let g = parse("2*exp(-0.5*s)/((3*s+1)*(0.001*s+1))").unwrap();
        for m in [FitMethod::Step, FitMethod::Frequency] {
            let f = fit(&g, ModelKind::Foptd, m).unwrap();
            match f.model {
                LowOrder::Foptd {
                    gain,
                    time_constant,
                    delay,
                } => assert!(
                    (gain - 2.0).abs() < 1e-12
                        && (time_constant - 3.0).abs() < 3e-3
                        && (delay - 0.501).abs() < 3e-3,
                    "{m:?}: {time_constant} {delay}"
                ),
                _ => panic!(),
            }
        }
        let g = parse("exp(-0.1*s)/((s+1)^4)").unwrap();
        let ls = fit(&g, ModelKind::Foptd, FitMethod::Step).unwrap();
        let hr = fit(&g, ModelKind::Foptd, FitMethod::HalfRule).unwrap();
        assert!(ls.step_rms_error < hr.step_rms_error, "{ls:?} {hr:?}");
        // Reference: scipy.optimize.least_squares (xtol = ftol = 1e-14) on the same 400 samples of the closed
        // form 1 - e^{-t'}(1 + t' + t'^2/2 + t'^3/6), t' = t - 0.1, over [0, 14.4] s: T = 2.337693,
        // L = 1.932334, RMS 0.0289233; SOPTD T1 = T2 = 1.4950, L = 1.18012, RMS 0.0114528.
        assert_eq!(ls.horizon_s, 14.4);
        match ls.model {
            LowOrder::Foptd {
                time_constant,
                delay,
                ..
            } => assert!(
                (time_constant - 2.337693).abs() < 1e-4 && (delay - 1.932334).abs() < 1e-4,
                "{ls:?}"
            ),
            _ => panic!(),
        }
        // (our RMS is relative to max |y| = 0.99963 on this horizon)
        assert!(
            (ls.step_rms_error * 0.99963 - 0.0289233).abs() < 2e-6,
            "{ls:?}"
        );
        let so = fit(&g, ModelKind::Soptd, FitMethod::Step).unwrap();
        assert!(
            (so.step_rms_error * 0.99963 - 0.0114528).abs() < 1e-5,
            "{so:?}"
        );
        // complex poles: only least squares applies
        let osc = parse("exp(-0.2*s)/(s^2+0.8*s+1)").unwrap();
        let r = fit(&osc, ModelKind::Foptd, FitMethod::HalfRule);
        assert!(matches!(r, Err(Error::Unsupported(_))), "{r:?}");
        assert!(fit(&osc, ModelKind::Soptd, FitMethod::Step).is_ok());
        // an integrator with lags: IPDT by least squares on the ramp
        let gi = parse("3*exp(-0.1*s)/(s*(s+1)*(0.2*s+1))").unwrap();
        let fi = fit(&gi, ModelKind::Ipdt, FitMethod::Step).unwrap();
        // Truth (closed form, partial fractions by hand): the step response of
        // 3 e^{-0.1 s}/(s (s+1)(0.2 s+1)) is y(t) = 3 (t' - 1.2 + 1.25 e^{-t'} - 0.05 e^{-5 t'}), t' = t - 0.1
        // >= 0 (0 before): ramp asymptote 3 (t - 1.3). The fit minimises sum_k (3 max(0, t_k - L) - y(t_k))^2
        // over the 400 samples t_k = k H/399 of the reported horizon H, with the gain fixed at 3; that 1-D
        // minimum, found here by golden-section search on the closed form, is L* = 1.2799391627 (scipy's
        // minimize_scalar on the same sums: 1.27993916275). Tolerance 1e-6 s (seen 2e-9).
        let h = fi.horizon_s;
        let y = |t: f64| {
            let tp = t - 0.1;
            if tp <= 0.0 {
                0.0
            } else {
                3.0 * (tp - 1.2 + 1.25 * (-tp).exp() - 0.05 * (-5.0 * tp).exp())
            }
        };
        let cost = |l: f64| -> f64 {
            (0..400)
                .map(|k| {
                    let t = h * k as f64 / 399.0;
                    (3.0 * (t - l).max(0.0) - y(t)).powi(2)
                })
                .sum()
        };
        let (mut a, mut b) = (0.8, 1.35);
        let phi = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            let (c, d) = (b - phi * (b - a), a + phi * (b - a));
            if cost(c) < cost(d) { b = d } else { a = c }
        }
        let l_star = 0.5 * (a + b);
        assert!((l_star - 1.279_939_162_7).abs() < 1e-7, "{l_star}");
        match fi.model {
            LowOrder::Ipdt { gain, delay } => {
                assert!(
                    (gain - 3.0).abs() < 1e-12 && (delay - l_star).abs() < 1e-6,
                    "{delay} vs {l_star} (horizon {h})"
                )
            }
            _ => panic!(),
        }
    }

    /// The half rule says it is an approximation (a variant to match on, the sentence in JSON); the
    /// sentences are pinned as text: 0.0734 relative RMS prints as 7.3 %.
    #[test]
    fn fit_warnings_are_typed_and_keep_their_sentences() {
        let g = parse("(-0.3*s+1)*exp(-0.1*s)/((2*s+1)*(s+1)*(0.4*s+1)*(0.2*s+1))").unwrap();
        let f = fit(&g, ModelKind::Foptd, FitMethod::HalfRule).unwrap();
        assert_eq!(
            f.warnings.first(),
            Some(&FitWarning::HalfRule),
            "{:?}",
            f.warnings
        );
        assert_eq!(
            serde_json::to_value(&f.warnings[0]).unwrap(),
            serde_json::json!(
                "half rule: an approximation made for tuning (Skogestad 2003), not a best fit of the response"
            )
        );
        assert_eq!(
            FitWarning::PoorFit {
                kind: ModelKind::Foptd,
                rms_error: 0.0734
            }
            .to_string(),
            "the Foptd model's step response differs from the plant's by 7.3 % RMS: rules tuned on it may not suit the plant"
        );
    }
}
