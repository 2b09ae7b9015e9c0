//! Classical tuning rules from tables (seed 001 §3.1).

use serde::Serialize;

use super::{Form, Pid, Structure, Tuning, TuningWarning, tuning};
use crate::error::{Error, Result};
use crate::fit::{Fit, FitMethod, LowOrder, ModelKind};
use crate::tf::Tf;

/// The sign of a plant's low-frequency gain: of `lim_{s->0} s^k G(s)`, `k` the number of integrators
/// (the first nonzero derivatives of numerator and denominator at 0: `N^(i)(0)/D^(j)(0)`, the factorials
/// being positive). `None` for a gain that is zero to all orders checked (20).
pub fn low_frequency_sign(g: &Tf) -> Option<f64> {
    let first = |q: &crate::delay::QuasiPoly| {
        (0..=20)
            .map(|k| q.derivative_at_zero(k))
            .find(|v| *v != 0.0 && v.is_finite())
    };
    let (n, d) = (first(g.num())?, first(g.den())?);
    Some((n / d).signum())
}

/// `-C` for `C`: the loop `C G` with a negative-gain plant is the loop `(-C)(-G)`.
pub(crate) fn negated(mut t: Tuning, why: &str) -> Tuning {
    t.pid = Pid {
        kp: -t.pid.kp,
        ki: -t.pid.ki,
        kd: -t.pid.kd,
        tf: t.pid.tf,
    };
    t.standard = t.pid.standard();
    t.ultimate_gain = t.ultimate_gain.map(|k| -k);
    t.method = format!("{} (designed for -G and negated: {why})", t.method);
    t
}

/// Runs `design` on `-g` when the plant's low-frequency gain is negative (and negates the controller: the
/// loop `C G` is unchanged), else on `g`.
pub(crate) fn sign_handled(g: &Tf, design: impl Fn(&Tf) -> Result<Tuning>) -> Result<Tuning> {
    match low_frequency_sign(g) {
        Some(s) if s < 0.0 => Ok(negated(
            design(&g.neg())?,
            "the plant's low-frequency gain is negative",
        )),
        _ => design(g),
    }
}

/// The closed-loop check every tuning result passes before it is handed back: the rightmost roots of the
/// characteristic quasi-polynomial `Dc Dg + Nc Ng` (exact delay). An unstable (or not asymptotically
/// stable) result is an error, never a success.
pub fn check_closed_loop(g: &Tf, t: Tuning) -> Result<Tuning> {
    let lp = super::loops(g, &t.pid, t.structure)?;
    let r = crate::stability::characteristic_roots(lp.reference.den(), 3)?;
    if !r.stable {
        return Err(Error::Unsupported(format!(
            "{} gives kp = {}, ki = {}, kd = {}, an UNSTABLE closed loop on {g} (rightmost characteristic root at Re s = {:.6} 1/s): no design",
            t.method, t.pid.kp, t.pid.ki, t.pid.kd, r.spectral_abscissa
        )));
    }
    Ok(t)
}

/// The ultimate point of a stable plant under P control: the smallest gain `Ku > 0` at which the closed
/// loop reaches the stability limit, and the period `Tu = 2 pi / w` of the oscillation there, from the
/// exact phase crossovers of `G(jw)` (delays exact).
pub fn ultimate_point(g: &Tf) -> Result<(f64, f64)> {
    let m = crate::freq::margins(g)?;
    let roots = crate::stability::characteristic_roots(g.den(), 3)?;
    if !roots.stable {
        return Err(Error::Unsupported(format!(
            "the ultimate-sensitivity rule needs a stable plant; {g} has characteristic roots in the right half-plane or on the axis"
        )));
    }
    let best = m
        .crossings
        .phase
        .iter()
        .filter(|p| p.w_rad_s > 0.0 && p.gain_margin.is_finite())
        .min_by(|a, b| a.gain_margin.total_cmp(&b.gain_margin))
        .ok_or_else(|| {
            Error::Unsupported(format!(
                "{g} has no phase crossover: P control never reaches a stability limit"
            ))
        })?;
    Ok((best.gain_margin, 2.0 * core::f64::consts::PI / best.w_rad_s))
}

/// Ziegler–Nichols ultimate sensitivity (Ziegler & Nichols, Trans. ASME 64, 1942; seed 001 §3.1 table):
/// P `0.5 Ku`; PI `0.45 Ku`, `Ti = Tu/1.2`; PID `0.6 Ku`, `Ti = 0.5 Tu`, `Td = 0.125 Tu`.
/// (The seed prints `Ti = 0.833 Tc` for PI: `1/1.2` rounded.)
///
/// ```
/// use seigyo::pid::{Form, zn_ultimate};
/// // 1/(s + 1)^3: the phase is -180 deg at w = sqrt(3) where |G| = 1/8, so Ku = 8 and Tu = 2 pi/sqrt(3).
/// // PID: K = 0.6 Ku = 4.8, Ti = Tu/2 = 1.813799, Td = Tu/8 = 0.453450.
/// let t = zn_ultimate(&"1/(s+1)^3".parse()?, Form::Pid)?;
/// let tu = 2.0 * std::f64::consts::PI / 3f64.sqrt();
/// assert!((t.ultimate_gain.unwrap() - 8.0).abs() < 1e-10);
/// assert!((t.ultimate_period_s.unwrap() - tu).abs() < 1e-10);
/// assert!((t.standard.k - 4.8).abs() < 1e-9 && (t.standard.ti.unwrap() - tu / 2.0).abs() < 1e-9);
/// assert!((t.standard.td - tu / 8.0).abs() < 1e-9);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn zn_ultimate(g: &Tf, form: Form) -> Result<Tuning> {
    check_closed_loop(g, sign_handled(g, |g| zn_ultimate_positive(g, form))?)
}

fn zn_ultimate_positive(g: &Tf, form: Form) -> Result<Tuning> {
    let (ku, tu) = ultimate_point(g)?;
    let mut t = match form {
        Form::P => tuning(
            0.5 * ku,
            None,
            0.0,
            "Ziegler-Nichols ultimate sensitivity (1942), P".into(),
            vec![],
        )?,
        Form::Pi => tuning(
            0.45 * ku,
            Some(tu / 1.2),
            0.0,
            "Ziegler-Nichols ultimate sensitivity (1942), PI".into(),
            vec![],
        )?,
        Form::Pid => tuning(
            0.6 * ku,
            Some(0.5 * tu),
            0.125 * tu,
            "Ziegler-Nichols ultimate sensitivity (1942), PID".into(),
            vec![],
        )?,
        Form::Pd => {
            return Err(Error::InvalidInput(
                "the Ziegler-Nichols ultimate rule has no PD setting".into(),
            ));
        }
    };
    t.ultimate_gain = Some(ku);
    t.ultimate_period_s = Some(tu);
    Ok(t)
}

/// The table rules that read a low-order model of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "rule")]
pub enum Rule {
    /// Ziegler–Nichols step response (1942): IPDT `R/s e^{-Ls}`, or a FOPTD read by its steepest slope
    /// `R = K/T`.
    ZnStep,
    /// Takahashi's IAE-optimal settings for a load step on `R/s e^{-Ls}` (seed 001 §3.1 table).
    Takahashi,
    /// Cohen & Coon (Trans. ASME 75, 1953), FOPTD.
    CohenCoon,
    /// Chien, Hrones & Reswick (Trans. ASME 74, 1952), FOPTD.
    Chr {
        /// Tuned for set-point steps (else load disturbances).
        setpoint: bool,
        /// The 20 % overshoot table (else the fastest response without overshoot).
        overshoot_20: bool,
    },
    /// IMC (Rivera, Morari & Skogestad, Ind. Eng. Chem. Process Des. Dev. 25, 1986), FOPTD, closed-loop
    /// time constant `lambda`.
    Imc {
        /// `lambda` (s); default `1.7 L` (PI) or `0.8 L` (PID), the paper's lower recommendations.
        lambda: Option<f64>,
    },
    /// SIMC (Skogestad 2003): FOPTD or IPDT (PI), SOPTD (PID in series form).
    Simc {
        /// `tau_c` (s); default `L` (the "tight control" choice).
        tau_c: Option<f64>,
    },
    /// AMIGO (Åström & Hägglund, Advanced PID Control, 2006, §7.6–7.7): FOPTD or IPDT.
    Amigo,
}

impl Rule {
    fn name(self) -> &'static str {
        match self {
            Rule::ZnStep => "Ziegler-Nichols step response (1942)",
            Rule::Takahashi => "Takahashi (IAE-optimal for a load step; seed 001 §3.1)",
            Rule::CohenCoon => "Cohen-Coon (1953)",
            Rule::Chr { .. } => "Chien-Hrones-Reswick (1952)",
            Rule::Imc { .. } => "IMC (Rivera, Morari & Skogestad 1986)",
            Rule::Simc { .. } => "SIMC (Skogestad 2003)",
            Rule::Amigo => "AMIGO (Åström & Hägglund 2006)",
        }
    }
}

/// The low-order model a rule reads: the plant itself when it has the form, else a fit by `fit`.
fn model_of(g: &Tf, want: &[ModelKind], fit: FitMethod) -> Result<(LowOrder, Option<Fit>)> {
    let integrating = g
        .den()
        .as_poly()
        .map(|d| d.zero_root_multiplicity() > 0)
        .unwrap_or(false);
    let kinds: Vec<ModelKind> = want
        .iter()
        .copied()
        .filter(|k| (*k == ModelKind::Ipdt) == integrating)
        .collect();
    for &k in &kinds {
        if let Some(m) = crate::fit::as_low_order(g, k) {
            return Ok((m, None));
        }
    }
    let k = *kinds.first().ok_or_else(|| {
        Error::Unsupported(if integrating {
            format!("this rule needs a stable plant; {g} has an integrator")
        } else {
            format!("this rule is for integrating plants; {g} has no integrator")
        })
    })?;
    let f = crate::fit::fit(g, k, fit)?;
    Ok((f.model, Some(f)))
}

fn no_form(rule: Rule, form: Form) -> Error {
    // a form the rule's table does not have: the option is the user's mistake
    Error::InvalidInput(format!("{} has no {form:?} setting", rule.name()))
}

fn positive(x: f64, what: &str) -> Result<f64> {
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(Error::InvalidInput(format!(
            "{what} must be positive, got {x}"
        )))
    }
}

/// Tunes a PID by a table rule. A plant that is not of the rule's model form is fitted first by `fit`
/// ([`crate::fit::fit`]); the fit is reported in [`Tuning::model`], with a warning when it is poor.
///
/// Tables (standard form `K (1 + 1/(Ti s) + Td s)`; `a = K L/T`, `r = L/T`):
/// - Ziegler–Nichols step, with `R L` (`R = K/T` for a FOPTD): P `1/(RL)`; PI `0.9/(RL)`, `Ti = L/0.3`;
///   PID `1.2/(RL)`, `Ti = 2L`, `Td = 0.5L` (seed 001 §3.1).
/// - Takahashi: P `0.9/(RL)`; PD `1.1/(RL)`, `Td = 0.44L`; PI `0.9/(RL)`, `Ti = 3.3L`; PID `1.3/(RL)`,
///   `Ti = 2.2L`, `Td = 0.45L` (seed 001 §3.1; the seed's column header "K_I" is the integral *time*).
/// - Cohen–Coon: P `(1 + r/3)/a`; PI `(0.9 + r/12)/a`, `Ti = L (30 + 3r)/(9 + 20r)`; PD
///   `(1.25 + r/6)/a`, `Td = L (6 - 2r)/(22 + 3r)`; PID `(4/3 + r/4)/a`, `Ti = L (32 + 6r)/(13 + 8r)`,
///   `Td = 4L/(11 + 2r)`.
/// - CHR, load 0 %: P `0.3/a`; PI `0.6/a`, `4L`; PID `0.95/a`, `2.4L`, `0.42L`. Load 20 %: P `0.7/a`; PI
///   `0.7/a`, `2.3L`; PID `1.2/a`, `2L`, `0.42L`. Set point 0 %: P `0.3/a`; PI `0.35/a`, `1.2T`; PID `0.6/a`,
///   `T`, `0.5L`. Set point 20 %: P `0.7/a`; PI `0.6/a`, `T`; PID `0.95/a`, `1.4T`, `0.47L`.
/// - IMC, derived here: with `e^{-Ls} ~ 1 - Ls` the IMC controller `q = (Ts+1)/(K(lambda s+1))` gives
///   the PI `K_c = T/(K (lambda + L))`, `Ti = T`; with the [1/1] Padé approximant it gives the PID
///   `K_c = (2T + L)/(K (2 lambda + L))`, `Ti = T + L/2`, `Td = T L/(2T + L)` — exactly, the loop with the
///   Padé model is then `(1 - Ls/2)/(lambda s + 1)` (tested).
/// - SIMC: FOPTD PI `K_c = T/(K (tau_c + L))`, `Ti = min(T, 4 (tau_c + L))`; IPDT PI
///   `K_c = 1/(K (tau_c + L))`, `Ti = 4 (tau_c + L)`; SOPTD PID in series form with `Td' = T2`.
/// - AMIGO, FOPTD: PI `K K_c = 0.15 + (0.35 - LT/(L + T)^2) T/L`, `Ti = 0.35L + 13LT^2/(T^2 + 12LT + 7L^2)`;
///   PID `K K_c = 0.2 + 0.45 T/L`, `Ti = L (0.4L + 0.8T)/(L + 0.1T)`, `Td = 0.5LT/(0.3L + T)`; set-point
///   weight `b = 0` for `tau = L/(L + T) <= 0.5`, else 1 (and `c = 0`). IPDT: PI `0.35/(K L)`, `13.4L`; PID
///   `0.45/(K L)`, `8L`, `0.5L`.
///
/// ```
/// use seigyo::{fit::FitMethod, pid::{Form, Rule, rule}};
/// // Ziegler–Nichols step response on R/s e^{-Ls} with R = 1, L = 1: PID K = 1.2/(RL), Ti = 2L, Td = L/2.
/// let t = rule(&"exp(-s)/s".parse()?, Rule::ZnStep, Form::Pid, FitMethod::HalfRule)?;
/// assert!((t.standard.k - 1.2).abs() < 1e-12 && (t.standard.ti.unwrap() - 2.0).abs() < 1e-12);
/// assert!((t.standard.td - 0.5).abs() < 1e-12);
/// // AMIGO PI on e^{-s}/(s + 1) (K = T = L = 1): K Kc = 0.15 + (0.35 - 1/4) = 0.25,
/// // Ti = 0.35 + 13/(1 + 12 + 7) = 1.
/// let t = rule(&"exp(-s)/(s+1)".parse()?, Rule::Amigo, Form::Pi, FitMethod::HalfRule)?;
/// assert!((t.standard.k - 0.25).abs() < 1e-12 && (t.standard.ti.unwrap() - 1.0).abs() < 1e-12);
/// // IMC PI on e^{-0.5 s}/(2 s + 1) with lambda = 1: Kc = T/(K (lambda + L)) = 2/1.5, Ti = T = 2.
/// let imc = Rule::Imc { lambda: Some(1.0) };
/// let t = rule(&"exp(-0.5*s)/(2*s+1)".parse()?, imc, Form::Pi, FitMethod::HalfRule)?;
/// assert!((t.standard.k - 2.0 / 1.5).abs() < 1e-12 && (t.standard.ti.unwrap() - 2.0).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn rule(g: &Tf, rule: Rule, form: Form, fit: FitMethod) -> Result<Tuning> {
    check_closed_loop(g, sign_handled(g, |g| rule_positive(g, rule, form, fit))?)
}

fn rule_positive(g: &Tf, rule: Rule, form: Form, fit: FitMethod) -> Result<Tuning> {
    use ModelKind::{Foptd, Ipdt, Soptd};
    let want: &[ModelKind] = match rule {
        Rule::ZnStep | Rule::Takahashi | Rule::Amigo => &[Ipdt, Foptd],
        Rule::CohenCoon | Rule::Chr { .. } | Rule::Imc { .. } => &[Foptd],
        Rule::Simc { .. } => match form {
            Form::Pid => &[Soptd],
            _ => &[Ipdt, Foptd],
        },
    };
    let (m, fitted) = model_of(g, want, fit)?;
    let mut warnings: Vec<TuningWarning> = fitted
        .iter()
        .flat_map(|f| f.warnings.iter().cloned().map(TuningWarning::Fit))
        .collect();
    let l = m.delay();
    let k = m.gain();
    if k == 0.0 || !k.is_finite() {
        return Err(Error::Unsupported(format!(
            "the model's gain is {k}: no rule applies"
        )));
    }
    let needs_delay = !matches!(rule, Rule::Simc { .. } | Rule::Imc { .. });
    if needs_delay && !(l > 0.0) {
        return Err(Error::Unsupported(format!(
            "{} needs a dead time L > 0; the model has L = {l}",
            rule.name()
        )));
    }
    let (t, rl) = match m {
        LowOrder::Foptd { time_constant, .. } => (time_constant, k / time_constant * l),
        LowOrder::Ipdt { .. } => (f64::INFINITY, k * l),
        LowOrder::Soptd { t1, .. } => (t1, k / t1 * l),
    };
    let integrating = matches!(m, LowOrder::Ipdt { .. });
    let mut structure = Structure::Pid;
    // (K, Ti, Td) in the standard form
    let (kc, ti, td): (f64, Option<f64>, f64) = match (rule, form) {
        (Rule::ZnStep, Form::P) => (1.0 / rl, None, 0.0),
        (Rule::ZnStep, Form::Pi) => (0.9 / rl, Some(l / 0.3), 0.0),
        (Rule::ZnStep, Form::Pid) => (1.2 / rl, Some(2.0 * l), 0.5 * l),
        (Rule::Takahashi, Form::P) => (0.9 / rl, None, 0.0),
        (Rule::Takahashi, Form::Pd) => (1.1 / rl, None, 0.44 * l),
        (Rule::Takahashi, Form::Pi) => (0.9 / rl, Some(3.3 * l), 0.0),
        (Rule::Takahashi, Form::Pid) => (1.3 / rl, Some(2.2 * l), 0.45 * l),
        (Rule::CohenCoon, f) => {
            let r = l / t;
            let a = k * l / t;
            match f {
                Form::P => ((1.0 + r / 3.0) / a, None, 0.0),
                Form::Pi => (
                    (0.9 + r / 12.0) / a,
                    Some(l * (30.0 + 3.0 * r) / (9.0 + 20.0 * r)),
                    0.0,
                ),
                Form::Pd => {
                    if r >= 3.0 {
                        return Err(Error::Unsupported(format!(
                            "Cohen-Coon PD gives Td <= 0 for L/T = {r} >= 3"
                        )));
                    }
                    (
                        (1.25 + r / 6.0) / a,
                        None,
                        l * (6.0 - 2.0 * r) / (22.0 + 3.0 * r),
                    )
                }
                Form::Pid => (
                    (4.0 / 3.0 + r / 4.0) / a,
                    Some(l * (32.0 + 6.0 * r) / (13.0 + 8.0 * r)),
                    4.0 * l / (11.0 + 2.0 * r),
                ),
            }
        }
        (
            Rule::Chr {
                setpoint,
                overshoot_20,
            },
            f,
        ) => {
            let a = k * l / t;
            match (setpoint, overshoot_20, f) {
                (_, false, Form::P) => (0.3 / a, None, 0.0),
                (_, true, Form::P) => (0.7 / a, None, 0.0),
                (false, false, Form::Pi) => (0.6 / a, Some(4.0 * l), 0.0),
                (false, true, Form::Pi) => (0.7 / a, Some(2.3 * l), 0.0),
                (false, false, Form::Pid) => (0.95 / a, Some(2.4 * l), 0.42 * l),
                (false, true, Form::Pid) => (1.2 / a, Some(2.0 * l), 0.42 * l),
                (true, false, Form::Pi) => (0.35 / a, Some(1.2 * t), 0.0),
                (true, true, Form::Pi) => (0.6 / a, Some(t), 0.0),
                (true, false, Form::Pid) => (0.6 / a, Some(t), 0.5 * l),
                (true, true, Form::Pid) => (0.95 / a, Some(1.4 * t), 0.47 * l),
                (_, _, Form::Pd) => return Err(no_form(rule, form)),
            }
        }
        (Rule::Imc { lambda }, f) => {
            let (lam, least) = match f {
                Form::Pi => (lambda.unwrap_or(1.7 * l), 1.7 * l),
                Form::Pid => (lambda.unwrap_or(0.8 * l), 0.8 * l),
                _ => return Err(no_form(rule, form)),
            };
            let lam = positive(
                lam,
                "the IMC closed-loop time constant lambda (for L = 0 give it)",
            )?;
            if lam < least {
                warnings.push(TuningWarning::LambdaLow { lambda: lam, least });
            }
            match f {
                Form::Pi => (t / (k * (lam + l)), Some(t), 0.0),
                _ => (
                    (2.0 * t + l) / (k * (2.0 * lam + l)),
                    Some(t + l / 2.0),
                    t * l / (2.0 * t + l),
                ),
            }
        }
        (Rule::Simc { tau_c }, f) => {
            let tc = positive(
                tau_c.unwrap_or(l),
                "the SIMC closed-loop time constant tau_c (for L = 0 give it)",
            )?;
            match (m, f) {
                (LowOrder::Ipdt { .. }, Form::Pi) => {
                    (1.0 / (k * (tc + l)), Some(4.0 * (tc + l)), 0.0)
                }
                (LowOrder::Foptd { .. }, Form::Pi) => {
                    (t / (k * (tc + l)), Some(t.min(4.0 * (tc + l))), 0.0)
                }
                (LowOrder::Soptd { t1, t2, .. }, Form::Pid) => {
                    let series = super::SeriesForm {
                        k: t1 / (k * (tc + l)),
                        ti: t1.min(4.0 * (tc + l)),
                        td: t2,
                    };
                    let p = Pid::from_series(series)?;
                    let st = p.standard();
                    (st.k, st.ti, st.td)
                }
                _ => return Err(no_form(rule, form)),
            }
        }
        (Rule::Amigo, f) => {
            if integrating {
                match f {
                    Form::Pi => (0.35 / rl, Some(13.4 * l), 0.0),
                    Form::Pid => (0.45 / rl, Some(8.0 * l), 0.5 * l),
                    _ => return Err(no_form(rule, form)),
                }
            } else {
                let tau = l / (l + t);
                let b = if tau <= 0.5 { 0.0 } else { 1.0 };
                structure = Structure::TwoDof { b, c: 0.0 };
                match f {
                    Form::Pi => (
                        (0.15 + (0.35 - l * t / (l + t).powi(2)) * t / l) / k,
                        Some(0.35 * l + 13.0 * l * t * t / (t * t + 12.0 * l * t + 7.0 * l * l)),
                        0.0,
                    ),
                    Form::Pid => (
                        (0.2 + 0.45 * t / l) / k,
                        Some(l * (0.4 * l + 0.8 * t) / (l + 0.1 * t)),
                        0.5 * l * t / (0.3 * l + t),
                    ),
                    _ => return Err(no_form(rule, form)),
                }
            }
        }
        _ => return Err(no_form(rule, form)),
    };
    let kind = match m {
        LowOrder::Foptd { .. } => "FOPTD",
        LowOrder::Soptd { .. } => "SOPTD",
        LowOrder::Ipdt { .. } => "IPDT",
    };
    let detail = match rule {
        Rule::Chr {
            setpoint,
            overshoot_20,
        } => format!(
            ", {} response, {} % overshoot",
            if setpoint { "set-point" } else { "load" },
            if overshoot_20 { 20 } else { 0 }
        ),
        Rule::ZnStep | Rule::Takahashi if !integrating => {
            ", R = K/T (steepest slope of the FOPTD step)".to_string()
        }
        _ => String::new(),
    };
    let source = match &fitted {
        None => format!("the plant is {kind}"),
        Some(f) => format!("{kind} model by {:?} fit", f.method),
    };
    let mut t = tuning(
        kc,
        ti,
        td,
        format!("{}, {form:?}{detail}; {source}", rule.name()),
        warnings,
    )?;
    t.structure = structure;
    t.model = fitted;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse;

    /// Seed 001's plant `exp(-0.1 s)/(0.1 s + 1)`: the ultimate point from seed 002 eq. (16) in scaled time
    /// (`a = 1`): `y1` the root of `tan y = -y` in `(pi/2, pi)`, `Ku = sqrt(1 + y1^2)`, `wu = y1/0.1`.
    #[test]
    fn zn_ultimate_for_seed_001_plant() {
        let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
        let (mut a, mut b) = (core::f64::consts::FRAC_PI_2, core::f64::consts::PI);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if (m.sin() + m * m.cos()) > 0.0 {
                a = m
            } else {
                b = m
            }
        }
        let y1 = 0.5 * (a + b);
        let ku = (1.0 + y1 * y1).sqrt();
        let tu = 2.0 * core::f64::consts::PI / (y1 / 0.1);
        let t = zn_ultimate(&g, Form::Pid).unwrap();
        assert!(
            (t.ultimate_gain.unwrap() - ku).abs() < 1e-10
                && (t.ultimate_period_s.unwrap() - tu).abs() < 1e-12
        );
        assert!((t.standard.k - 0.6 * ku).abs() < 1e-10);
        assert!(
            (t.standard.ti.unwrap() - 0.5 * tu).abs() < 1e-12
                && (t.standard.td - 0.125 * tu).abs() < 1e-12
        );
        // refusals: an unstable plant, a plant with no phase crossover
        let e = zn_ultimate(&parse("1/(s-1)").unwrap(), Form::Pid).err();
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains("needs a stable plant")),
            "{e:?}"
        );
        let e = zn_ultimate(&parse("1/(s+1)").unwrap(), Form::Pid).err();
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains("no phase crossover")),
            "{e:?}"
        );
    }

    fn std3(t: &Tuning) -> (f64, f64, f64) {
        (
            t.standard.k,
            t.standard.ti.unwrap_or(f64::INFINITY),
            t.standard.td,
        )
    }

    fn close(a: (f64, f64, f64), b: (f64, f64, f64)) -> bool {
        let c = |x: f64, y: f64| (x == y) || (x - y).abs() <= 1e-12 * y.abs().max(1e-300) + 1e-15;
        c(a.0, b.0) && c(a.1, b.1) && c(a.2, b.2)
    }

    /// Table values computed by hand for `R = 2, L = 0.5` (`RL = 1`) and the FOPTD `K = 2, T = 3, L = 0.5`
    /// (`a = 1/3`, `r = 1/6`, `tau = 1/7`).
    #[test]
    fn table_rules_by_hand() {
        let ip = parse("2*exp(-0.5*s)/s").unwrap();
        let fo = parse("2*exp(-0.5*s)/(3*s+1)").unwrap();
        let run = |g: &Tf, r: Rule, f: Form| rule(g, r, f, FitMethod::Step).unwrap();
        let inf = f64::INFINITY;
        let cases: Vec<(&Tf, Rule, Form, (f64, f64, f64))> = vec![
            (&ip, Rule::ZnStep, Form::Pid, (1.2, 1.0, 0.25)),
            (&ip, Rule::ZnStep, Form::Pi, (0.9, 0.5 / 0.3, 0.0)),
            // FOPTD read by its steepest slope R = K/T = 2/3: RL = 1/3
            (&fo, Rule::ZnStep, Form::Pid, (3.6, 1.0, 0.25)),
            (&ip, Rule::Takahashi, Form::P, (0.9, inf, 0.0)),
            (&ip, Rule::Takahashi, Form::Pd, (1.1, inf, 0.22)),
            (&ip, Rule::Takahashi, Form::Pi, (0.9, 1.65, 0.0)),
            (&ip, Rule::Takahashi, Form::Pid, (1.3, 1.1, 0.225)),
            // (4/3 + 1/24) * 3 = 4.125; 0.5 * 33 / (13 + 4/3); 2 / (11 + 1/3)
            (
                &fo,
                Rule::CohenCoon,
                Form::Pid,
                (4.125, 16.5 / (43.0 / 3.0), 2.0 / (34.0 / 3.0)),
            ),
            // (0.9 + 1/72) * 3; 0.5 * 30.5 / (9 + 10/3)
            (
                &fo,
                Rule::CohenCoon,
                Form::Pi,
                (2.741666666666667, 15.25 / (37.0 / 3.0), 0.0),
            ),
            (
                &fo,
                Rule::CohenCoon,
                Form::P,
                (3.0 * (1.0 + 1.0 / 18.0), inf, 0.0),
            ),
            // 0.5 * (6 - 1/3) / (22 + 1/2)
            (
                &fo,
                Rule::CohenCoon,
                Form::Pd,
                (3.0 * (1.25 + 1.0 / 36.0), inf, 0.5 * (17.0 / 3.0) / 22.5),
            ),
            (
                &fo,
                Rule::Chr {
                    setpoint: false,
                    overshoot_20: false,
                },
                Form::Pid,
                (2.85, 1.2, 0.21),
            ),
            (
                &fo,
                Rule::Chr {
                    setpoint: false,
                    overshoot_20: true,
                },
                Form::Pi,
                (2.1, 1.15, 0.0),
            ),
            (
                &fo,
                Rule::Chr {
                    setpoint: true,
                    overshoot_20: false,
                },
                Form::Pi,
                (1.05, 3.6, 0.0),
            ),
            (
                &fo,
                Rule::Chr {
                    setpoint: true,
                    overshoot_20: true,
                },
                Form::Pid,
                (2.85, 4.2, 0.235),
            ),
            // IMC PID, lambda = 0.8 L = 0.4: (6.5)/(2 * 1.3); Ti = 3.25; Td = 1.5/6.5
            (
                &fo,
                Rule::Imc { lambda: None },
                Form::Pid,
                (6.5 / 2.6, 3.25, 1.5 / 6.5),
            ),
            (
                &fo,
                Rule::Imc { lambda: Some(1.0) },
                Form::Pi,
                (1.0, 3.0, 0.0),
            ),
            (&fo, Rule::Simc { tau_c: None }, Form::Pi, (1.5, 3.0, 0.0)),
            (
                &ip,
                Rule::Simc { tau_c: Some(1.0) },
                Form::Pi,
                (1.0 / 3.0, 6.0, 0.0),
            ),
            // AMIGO PID: (0.2 + 0.45 * 6) / 2; 0.5 (0.2 + 2.4) / (0.5 + 0.3); 0.75 / (0.15 + 3)
            (&fo, Rule::Amigo, Form::Pid, (1.45, 1.3 / 0.8, 0.75 / 3.15)),
            // AMIGO PI: (0.15 + (0.35 - 1.5/12.25) * 6) / 2; 0.175 + 13 * 0.5 * 9 / (9 + 18 + 1.75)
            (
                &fo,
                Rule::Amigo,
                Form::Pi,
                (
                    (0.15 + (0.35 - 1.5 / 12.25) * 6.0) / 2.0,
                    0.175 + 58.5 / 28.75,
                    0.0,
                ),
            ),
            (&ip, Rule::Amigo, Form::Pid, (0.45, 4.0, 0.25)),
            (&ip, Rule::Amigo, Form::Pi, (0.35, 6.7, 0.0)),
        ];
        for (g, r, f, want) in cases {
            let t = run(g, r, f);
            assert!(
                close(std3(&t), want),
                "{r:?} {f:?}: {:?} vs {want:?}",
                std3(&t)
            );
            assert!(t.model.is_none(), "{r:?}: the plant has the form");
        }
        // AMIGO recommends b = 0 for tau = 1/7 <= 0.5 (c = 0)
        assert_eq!(
            run(&fo, Rule::Amigo, Form::Pi).structure,
            Structure::TwoDof { b: 0.0, c: 0.0 }
        );
    }

    /// IMC PID: with the [1/1] Padé model in place of the delay, the loop is exactly
    /// `(1 - Ls/2)/(lambda s + 1)`; SIMC PID on a SOPTD is `Kc (1 + 1/(Ti s))(1 + T2 s)`.
    #[test]
    fn imc_and_simc_closed_forms() {
        let g = parse("2*exp(-0.5*s)/(3*s+1)").unwrap();
        let lam = 0.7;
        let t = rule(
            &g,
            Rule::Imc { lambda: Some(lam) },
            Form::Pid,
            FitMethod::Step,
        )
        .unwrap();
        let model = crate::approx::pade(&g, 1, None).unwrap().model;
        let c = t.pid.tf().unwrap();
        let cl = c.mul(&model).unwrap().feedback_unity().unwrap();
        for w in [0.1, 1.0, 5.0, 30.0] {
            let s = crate::linalg::C64::new(0.0, w);
            let want = (1.0 - 0.25 * s) / (lam * s + 1.0);
            assert!((cl.eval_jw(w) - want).norm() < 1e-12, "{w}");
        }
        let g2 = parse("2*exp(-0.5*s)/((3*s+1)*(0.5*s+1))").unwrap();
        let t = rule(&g2, Rule::Simc { tau_c: None }, Form::Pid, FitMethod::Step).unwrap();
        let c = t.pid.tf().unwrap();
        for w in [0.1, 1.0, 5.0] {
            let s = crate::linalg::C64::new(0.0, w);
            let want = 1.5 * (1.0 + 1.0 / (3.0 * s)) * (1.0 + 0.5 * s);
            assert!((c.eval_jw(w) - want).norm() < 1e-12 * want.norm());
        }
    }

    /// AMIGO was designed for a maximum sensitivity of about 1.4 (Åström & Hägglund 2006, §7.6): on
    /// FOPTD plants across the normalised delay `tau = L/(L + T)` the exact-delay Ms stays near it.
    #[test]
    fn amigo_robustness_on_foptd() {
        for tau in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let (l, t) = (tau, 1.0 - tau);
            let g = parse(&format!("exp(-{l}*s)/({t}*s+1)")).unwrap();
            for f in [Form::Pi, Form::Pid] {
                let tu = rule(&g, Rule::Amigo, f, FitMethod::Step).unwrap();
                let lp = tu.pid.tf().unwrap().mul(&g).unwrap();
                let ms = crate::freq::sensitivity(&lp, None).unwrap().ms;
                // PID: 1.387..1.437; PI (a conservative fit of the optimal gains): 1.216..1.468
                let (lo, hi) = if f == Form::Pid {
                    (1.35, 1.45)
                } else {
                    (1.2, 1.5)
                };
                assert!(ms > lo && ms < hi, "tau {tau} {f:?}: Ms {ms}");
            }
        }
    }

    /// Any plant: the rule applies to a fitted model, reported with its error; plants a rule cannot serve
    /// are refused with the reason.
    #[test]
    fn rules_on_fitted_models_and_refusals() {
        let g = parse("exp(-0.1*s)/(s+1)^4").unwrap();
        let t = rule(&g, Rule::CohenCoon, Form::Pid, FitMethod::Step).unwrap();
        let f = t.model.as_ref().unwrap();
        assert_eq!(f.method, FitMethod::Step);
        assert!(t.method.contains("FOPTD model by Step fit"), "{}", t.method);
        let h = rule(&g, Rule::CohenCoon, Form::Pid, FitMethod::HalfRule).unwrap();
        assert!(
            matches!(h.model.unwrap().model, LowOrder::Foptd { time_constant, delay, .. }
            if (time_constant - 1.5).abs() < 1e-9 && (delay - 2.6).abs() < 1e-9)
        );
        // an integrator for a rule that needs a stable plant
        let e = rule(
            &parse("exp(-s)/s").unwrap(),
            Rule::CohenCoon,
            Form::Pi,
            FitMethod::Step,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("stable plant"), "{e}");
        // an unstable plant for an open-loop step rule
        let e = rule(
            &parse("exp(-s)/(s-1)").unwrap(),
            Rule::ZnStep,
            Form::Pi,
            FitMethod::Step,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unstable"), "{e}");
        // forms a table lacks
        // a form the rule has no setting for: the user's choice (CLI exit code 2)
        let e = rule(
            &g,
            Rule::Chr {
                setpoint: true,
                overshoot_20: false,
            },
            Form::Pd,
            FitMethod::Step,
        )
        .err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("no Pd setting")),
            "{e:?}"
        );
        let e = rule(&g, Rule::Amigo, Form::P, FitMethod::Step).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("no P setting")),
            "{e:?}"
        );
        // no dead time: the rule is not defined for this (valid) plant
        let e = rule(
            &parse("1/(s+1)").unwrap(),
            Rule::ZnStep,
            Form::Pi,
            FitMethod::Step,
        )
        .err();
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains("L = 0")),
            "{e:?}"
        );
    }
}
