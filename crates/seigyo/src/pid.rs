//! PID controllers: forms and their conversions, structures (PID, PI-D, I-PD, 2-DOF), the loops they make
//! with a plant, and classical tuning rules (seed 001 §3.1, §4.1–4.2).
//!
//! The canonical form is parallel with a first-order derivative filter,
//! `C(s) = kp + ki/s + kd s/(tf s + 1)` (`tf = 0`: the ideal derivative). The digital algorithms that run on
//! the target are in the `seigyo-runtime` crate.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::poly::Poly;
use crate::tf::Tf;

/// A PID in parallel form with a derivative filter: `kp + ki/s + kd s/(tf s + 1)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (1/s).
    pub ki: f64,
    /// Derivative gain (s).
    pub kd: f64,
    /// Derivative filter time constant (s); 0 for the ideal derivative.
    pub tf: f64,
}

/// Standard (ISA, non-interacting) form `K (1 + 1/(Ti s) + Td s/((Td/N) s + 1))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StandardForm {
    /// Gain `K`.
    pub k: f64,
    /// Integral time `Ti` (s); `None` without integral action.
    pub ti: Option<f64>,
    /// Derivative time `Td` (s).
    pub td: f64,
    /// Filter divisor `N`; `None` for the ideal derivative.
    pub n: Option<f64>,
}

/// Series (interacting) form `K' (1 + 1/(Ti' s)) (1 + Td' s)` (ideal derivative).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SeriesForm {
    /// Gain `K'`.
    pub k: f64,
    /// Integral time `Ti'` (s).
    pub ti: f64,
    /// Derivative time `Td'` (s).
    pub td: f64,
}

/// Where the reference enters (seed 001 §4.1, §4.6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Structure {
    /// All three actions on the error `r - y`.
    Pid,
    /// Derivative on the output only (seed 001 eq. 47).
    PiD,
    /// Proportional and derivative on the output, integral on the error (seed 001 eq. 48).
    IPd,
    /// Set-point weights: `kp (b r - y) + ki/s (r - y) + D(s) (c r - y)`.
    TwoDof {
        /// Weight of `r` in P.
        b: f64,
        /// Weight of `r` in D.
        c: f64,
    },
}

impl Structure {
    /// The set-point weights `(b, c)` of the structure.
    pub fn weights(self) -> (f64, f64) {
        match self {
            Structure::Pid => (1.0, 1.0),
            Structure::PiD => (1.0, 0.0),
            Structure::IPd => (0.0, 0.0),
            Structure::TwoDof { b, c } => (b, c),
        }
    }
}

fn check(x: f64, what: &str) -> Result<f64> {
    if !x.is_finite() {
        return Err(Error::InvalidInput(format!(
            "{what} must be finite, got {x}"
        )));
    }
    Ok(x)
}

impl Pid {
    /// A PID from its parallel gains (all finite, `tf >= 0`).
    pub fn new(kp: f64, ki: f64, kd: f64, tf: f64) -> Result<Pid> {
        check(kp, "kp")?;
        check(ki, "ki")?;
        check(kd, "kd")?;
        if !(tf.is_finite() && tf >= 0.0) {
            return Err(Error::InvalidInput(format!(
                "the derivative filter constant tf must be >= 0, got {tf}"
            )));
        }
        Ok(Pid { kp, ki, kd, tf })
    }

    /// From the standard form: `kp = K`, `ki = K/Ti`, `kd = K Td`, `tf = Td/N`.
    pub fn from_standard(f: StandardForm) -> Result<Pid> {
        let ki = match f.ti {
            Some(ti) if ti > 0.0 && ti.is_finite() => f.k / ti,
            Some(ti) if ti.is_infinite() => 0.0,
            Some(ti) => {
                return Err(Error::InvalidInput(format!(
                    "the integral time Ti must be positive, got {ti}"
                )));
            }
            None => 0.0,
        };
        if f.td < 0.0 {
            return Err(Error::InvalidInput(format!(
                "the derivative time Td must be >= 0, got {}",
                f.td
            )));
        }
        let tf = match f.n {
            Some(n) if n > 0.0 => f.td / n,
            Some(n) => {
                return Err(Error::InvalidInput(format!(
                    "the filter divisor N must be positive, got {n}"
                )));
            }
            None => 0.0,
        };
        Pid::new(f.k, ki, f.k * f.td, tf)
    }

    /// The standard form (`None` for `Ti` without integral action, for `N` with the ideal derivative).
    pub fn standard(&self) -> StandardForm {
        StandardForm {
            k: self.kp,
            ti: (self.ki != 0.0).then(|| self.kp / self.ki),
            td: if self.kp != 0.0 {
                self.kd / self.kp
            } else {
                f64::NAN
            },
            n: (self.tf > 0.0 && self.kd != 0.0).then(|| self.kd / self.kp / self.tf),
        }
    }

    /// From the series form: `kp = K'(1 + Td'/Ti')`, `ki = K'/Ti'`, `kd = K' Td'`.
    pub fn from_series(f: SeriesForm) -> Result<Pid> {
        if !(f.ti > 0.0) || f.td < 0.0 {
            return Err(Error::InvalidInput(
                "the series form needs Ti' > 0 and Td' >= 0".into(),
            ));
        }
        Pid::new(f.k * (1.0 + f.td / f.ti), f.k / f.ti, f.k * f.td, 0.0)
    }

    /// The series form, which exists when `Ti >= 4 Td` (real zeros): `K' = K (1 + sqrt(1 - 4 Td/Ti))/2`,
    /// `Ti' = Ti (1 + sqrt(1 - 4 Td/Ti))/2`, `Td' = Ti (1 - sqrt(1 - 4 Td/Ti))/2` (Åström & Hägglund 2006,
    /// §3.4). `None` otherwise (complex zeros) or with a filter.
    pub fn series(&self) -> Option<SeriesForm> {
        if self.ki == 0.0 || self.tf != 0.0 {
            return None;
        }
        let st = self.standard();
        let (k, ti, td) = (st.k, st.ti?, st.td);
        let disc = 1.0 - 4.0 * td / ti;
        if disc < 0.0 {
            return None;
        }
        let r = disc.sqrt();
        Some(SeriesForm {
            k: k * (1.0 + r) / 2.0,
            ti: ti * (1.0 + r) / 2.0,
            td: ti * (1.0 - r) / 2.0,
        })
    }

    /// The controller's common denominator: `s (tf s + 1)` with integral action, `tf s + 1` without.
    fn den(&self) -> Poly {
        let filt = Poly::new([self.tf, 1.0]);
        if self.ki != 0.0 {
            &filt * &Poly::s()
        } else {
            filt
        }
    }

    /// Numerator over [`Pid::den`] of `b kp + ki/s + c kd s/(tf s + 1)`.
    fn num_weighted(&self, b: f64, c: f64) -> Poly {
        let filt = Poly::new([self.tf, 1.0]);
        let s = Poly::s();
        if self.ki != 0.0 {
            // (b kp s (tf s + 1) + ki (tf s + 1) + c kd s^2)
            &(&(&filt * &s).scale(b * self.kp) + &filt.scale(self.ki))
                + &(&s * &s).scale(c * self.kd)
        } else {
            &filt.scale(b * self.kp) + &s.scale(c * self.kd)
        }
    }

    /// The controller seen from the measurement: `kp + ki/s + kd s/(tf s + 1)`.
    pub fn tf(&self) -> Result<Tf> {
        self.weighted(1.0, 1.0)
    }

    /// `b kp + ki/s + c kd s/(tf s + 1)`: the reference path of a 2-DOF PID (same denominator as [`Pid::tf`]).
    pub fn weighted(&self, b: f64, c: f64) -> Result<Tf> {
        Tf::rational(self.num_weighted(b, c), self.den())
    }
}

/// The loops a PID of a given structure makes with a plant `G` under `u = C_r r - C_y y`.
#[derive(Clone, Debug)]
pub struct PidLoops {
    /// Loop transfer `L = C_y G` (for margins).
    pub open_loop: Tf,
    /// Reference to output `G C_r / (1 + G C_y)`.
    pub reference: Tf,
    /// Input disturbance to output `G / (1 + G C_y)`.
    pub disturbance: Tf,
    /// Reference to control signal `C_r / (1 + G C_y)`.
    pub control: Tf,
}

/// The loops of `pid` with structure `s` around the plant `g`. With `G = Ng/Dg` and the controller's common
/// denominator `Dc`, every closed loop has the characteristic quasi-polynomial `Dg Dc + Ng Ncy` (no
/// cancelled factors): reference `Ng Ncr / char`, disturbance `Ng Dc / char`, control `Ncr Dg / char`.
pub fn loops(g: &Tf, pid: &Pid, s: Structure) -> Result<PidLoops> {
    use crate::delay::QuasiPoly;
    let (b, c) = s.weights();
    let dc = QuasiPoly::from_poly(pid.den());
    let ncy = QuasiPoly::from_poly(pid.num_weighted(1.0, 1.0));
    let ncr = QuasiPoly::from_poly(pid.num_weighted(b, c));
    let (ng, dg) = (g.num(), g.den());
    let chr = &(dg * &dc) + &(ng * &ncy);
    if chr.is_zero() {
        return Err(Error::InvalidInput(
            "1 + C G is identically zero: the loop is ill-posed".into(),
        ));
    }
    Ok(PidLoops {
        open_loop: Tf::new(ng * &ncy, dg * &dc)?,
        reference: Tf::new(ng * &ncr, chr.clone())?,
        disturbance: Tf::new(ng * &dc, chr.clone())?,
        control: Tf::new(&ncr * dg, chr)?,
    })
}

// ---------------------------------------------------------------------------------------------------------
// Tuning rules
// ---------------------------------------------------------------------------------------------------------

/// Controller forms the rules produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    /// P.
    P,
    /// PI.
    Pi,
    /// PD.
    Pd,
    /// PID.
    Pid,
}

impl Form {
    /// Parses `p|pi|pd|pid`.
    pub fn parse(s: &str) -> Result<Form> {
        Ok(match s {
            "p" => Form::P,
            "pi" => Form::Pi,
            "pd" => Form::Pd,
            "pid" => Form::Pid,
            other => {
                return Err(Error::InvalidInput(format!(
                    "unknown controller form '{other}' (p, pi, pd, pid)"
                )));
            }
        })
    }
}

/// A tuning result.
#[derive(Clone, Debug, Serialize)]
pub struct Tuning {
    /// The controller.
    pub pid: Pid,
    /// Its standard form.
    pub standard: StandardForm,
    /// The rule and its source.
    pub method: String,
    /// Ultimate gain (Ziegler–Nichols ultimate-sensitivity rule).
    pub ultimate_gain: Option<f64>,
    /// Ultimate period (s).
    pub ultimate_period_s: Option<f64>,
    /// Notes.
    pub warnings: Vec<String>,
}

fn tuning(
    k: f64,
    ti: Option<f64>,
    td: f64,
    method: String,
    warnings: Vec<String>,
) -> Result<Tuning> {
    let pid = Pid::from_standard(StandardForm { k, ti, td, n: None })?;
    Ok(Tuning {
        standard: pid.standard(),
        pid,
        method,
        ultimate_gain: None,
        ultimate_period_s: None,
        warnings,
    })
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
pub fn zn_ultimate(g: &Tf, form: Form) -> Result<Tuning> {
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
            return Err(Error::Unsupported(
                "the Ziegler-Nichols ultimate rule has no PD setting".into(),
            ));
        }
    };
    t.ultimate_gain = Some(ku);
    t.ultimate_period_s = Some(tu);
    Ok(t)
}

/// `(R, L)` of a plant that is exactly an integrator with delay `R/s e^{-Ls}`, or `(K/T, L)` of a first order
/// plus delay `K e^{-Ls}/(T s + 1)` (the steepest slope of its step response, as the step-response rule
/// reads it).
fn step_model(g: &Tf) -> Result<(f64, f64, &'static str)> {
    let (n, d, l) = g.as_rational_delay().ok_or_else(|| {
        Error::Unsupported(
            "the step-response rule needs a plant rational apart from one delay".into(),
        )
    })?;
    if n.degree() != 0 || n.is_zero() {
        return Err(Error::Unsupported(format!(
            "the step-response rule reads an integrator or first-order lag plus delay; {g} is neither (fit a model first)"
        )));
    }
    let k = n.leading();
    match (d.degree(), d.coeffs()) {
        (1, [a, 0.0]) => Ok((k / a, l, "integrator plus delay")),
        (1, [t, c]) if *c != 0.0 && t / c > 0.0 => {
            let kk = k / c;
            Ok((
                kk / (t / c),
                l,
                "first order plus delay (steepest slope K/T)",
            ))
        }
        _ => Err(Error::Unsupported(format!(
            "the step-response rule reads an integrator or a stable first-order lag plus delay; {g} is neither (fit a model first)"
        ))),
    }
}

/// Ziegler–Nichols step response for `R/s e^{-Ls}` (seed 001 §3.1 table): P `1/(RL)`; PI `0.9/(RL)`,
/// `Ti = L/0.3`; PID `1.2/(RL)`, `Ti = 2L`, `Td = 0.5L`.
pub fn zn_step(g: &Tf, form: Form) -> Result<Tuning> {
    let (r, l, kind) = step_model(g)?;
    if !(l > 0.0) {
        return Err(Error::Unsupported(
            "the step-response rule needs a dead time L > 0".into(),
        ));
    }
    let rl = r * l;
    let m = format!("Ziegler-Nichols step response (1942), {kind}");
    match form {
        Form::P => tuning(1.0 / rl, None, 0.0, m, vec![]),
        Form::Pi => tuning(0.9 / rl, Some(l / 0.3), 0.0, m, vec![]),
        Form::Pid => tuning(1.2 / rl, Some(2.0 * l), 0.5 * l, m, vec![]),
        Form::Pd => Err(Error::Unsupported(
            "the Ziegler-Nichols step rule has no PD setting".into(),
        )),
    }
}

/// SIMC for a first order plus delay `K e^{-Ls}/(T s + 1)` (Skogestad, J. Process Control 13, 2003):
/// PI `Kc = T/(K (tau_c + L))`, `Ti = min(T, 4 (tau_c + L))`, with `tau_c = L` by default.
pub fn simc(g: &Tf, tau_c: Option<f64>) -> Result<Tuning> {
    let (n, d, l) = g
        .as_rational_delay()
        .ok_or_else(|| Error::Unsupported("SIMC needs a first order plus delay plant".into()))?;
    let (k, t) = match (n.degree(), d.coeffs()) {
        (0, [t, c]) if *c != 0.0 && t / c > 0.0 && !n.is_zero() => (n.leading() / c, t / c),
        _ => {
            return Err(Error::Unsupported(format!(
                "SIMC (as implemented) needs a stable first order plus delay plant; {g} is not"
            )));
        }
    };
    let tc = tau_c.unwrap_or(l);
    if !(tc > 0.0) {
        return Err(Error::InvalidInput(
            "the closed-loop time constant tau_c must be positive".into(),
        ));
    }
    let kc = t / (k * (tc + l));
    let ti = t.min(4.0 * (tc + l));
    tuning(
        kc,
        Some(ti),
        0.0,
        format!("SIMC (Skogestad 2003), PI, tau_c = {tc}"),
        vec![],
    )
}

/// Kitamori's standard reference-model coefficients `alpha_2..alpha_5` (Kitamori, Trans. SICE 15, 1979):
/// `1/M(s) = 1 + sigma s + 0.5 (sigma s)^2 + 0.15 (sigma s)^3 + 0.03 (sigma s)^4 + 0.003 (sigma s)^5`.
pub const KITAMORI_ALPHA: [f64; 4] = [0.5, 0.15, 0.03, 0.003];

/// Kitamori partial model matching (seed 001 §4.2.1) for the PID (`C = ki/s + kp + kd s` on the error) and
/// I-PD structures: the Maclaurin series of the closed loop's `1/T(s)`, delay included, is matched to
/// `1 + sigma s + alpha_2 (sigma s)^2 + ...`, with `sigma` given or fixed by the next matching condition.
///
/// Derivation (ours, from `1/G(s) = a_0 + a_1 s + ...`, [`crate::approx::denominator_series`]):
/// - PID: `1/T = 1 + (1/G) s/(ki + kp s + kd s^2)`, so `a(s) = (ki + kp s + kd s^2)(sigma + alpha_2 sigma^2 s
///   + alpha_3 sigma^3 s^2 + ...)`: `ki = a_0/sigma`, `kp = a_1/sigma - a_0 alpha_2`,
///   `kd = a_2/sigma - a_1 alpha_2 + a_0 (alpha_2^2 - alpha_3) sigma`, and the `s^3` condition
///   `a_0 (alpha_4 - 2 alpha_2 alpha_3 + alpha_2^3) sigma^3 + a_1 (alpha_3 - alpha_2^2) sigma^2 + a_2 alpha_2 sigma
///   - a_3 = 0` gives `sigma` (the smallest positive root with positive gains).
/// - I-PD (`u = ki/s (r - y) - kp y - kd s y`): `1/T = 1 + (kp/ki) s + (kd/ki) s^2 + (s/ki) a(s)`:
///   `sigma = (a_3/a_2)(alpha_3/alpha_4)`, `ki = a_2/(alpha_3 sigma^3)`, `kp = sigma ki - a_0`,
///   `kd = alpha_2 sigma^2 ki - a_1`.
///
/// The tests check each design by expanding the designed closed loop and comparing its coefficients.
pub fn kitamori(
    g: &Tf,
    structure: Structure,
    sigma: Option<f64>,
    alpha: Option<[f64; 4]>,
) -> Result<Tuning> {
    let [a2, a3, a4, _a5] = alpha.unwrap_or(KITAMORI_ALPHA);
    let a = crate::approx::denominator_series(g, 4)?;
    if let Some(sg) = sigma {
        if !(sg > 0.0 && sg.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "the reference model's sigma must be positive, got {sg}"
            )));
        }
    }
    let (kp, ki, kd, sg) = match structure {
        Structure::Pid => {
            let sg = match sigma {
                Some(s) => s,
                None => {
                    let cubic = Poly::new([
                        a[0] * (a4 - 2.0 * a2 * a3 + a2 * a2 * a2),
                        a[1] * (a3 - a2 * a2),
                        a[2] * a2,
                        -a[3],
                    ]);
                    let mut cands: Vec<f64> = cubic
                        .real_roots()?
                        .into_iter()
                        .filter(|x| *x > 0.0)
                        .collect();
                    cands.sort_by(f64::total_cmp);
                    let gains = |s: f64| {
                        (
                            a[1] / s - a[0] * a2,
                            a[0] / s,
                            a[2] / s - a[1] * a2 + a[0] * (a2 * a2 - a3) * s,
                        )
                    };
                    cands
                        .iter()
                        .copied()
                        .find(|&s| {
                            let (p, i, d) = gains(s);
                            p > 0.0 && i > 0.0 && d >= 0.0
                        })
                        .or(cands.first().copied())
                        .ok_or_else(|| {
                            Error::Unsupported(format!(
                                "no positive sigma matches the s^3 term for {g}: give sigma"
                            ))
                        })?
                }
            };
            (
                a[1] / sg - a[0] * a2,
                a[0] / sg,
                a[2] / sg - a[1] * a2 + a[0] * (a2 * a2 - a3) * sg,
                sg,
            )
        }
        Structure::IPd => {
            let sg = match sigma {
                Some(s) => s,
                None => {
                    if a[2] == 0.0 {
                        return Err(Error::Unsupported(
                            "I-PD matching needs a_2 != 0: give sigma".into(),
                        ));
                    }
                    (a[3] / a[2]) * (a3 / a4)
                }
            };
            if !(sg > 0.0) {
                return Err(Error::Unsupported(format!(
                    "I-PD matching gives sigma = {sg} <= 0 for {g}: give sigma"
                )));
            }
            let ki = a[2] / (a3 * sg.powi(3));
            (sg * ki - a[0], ki, a2 * sg * sg * ki - a[1], sg)
        }
        _ => return Err(Error::Unsupported(
            "Kitamori matching is implemented for the PID and I-PD structures (PI-D is not yet)"
                .into(),
        )),
    };
    let mut warnings = Vec::new();
    if kp < 0.0 || ki <= 0.0 || kd < 0.0 {
        warnings.push(format!(
            "the matched gains are not all positive (kp {kp:.4}, ki {ki:.4}, kd {kd:.4})"
        ));
    }
    let pid = Pid::new(kp, ki, kd, 0.0)?;
    Ok(Tuning {
        standard: pid.standard(),
        pid,
        method: format!(
            "Kitamori partial model matching ({structure:?}), sigma = {sg}, alpha = [{a2}, {a3}, {a4}]"
        ),
        ultimate_gain: None,
        ultimate_period_s: None,
        warnings,
    })
}

/// Closed-loop pole patterns for pole placement (seed 000 eqs. 2–3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// All poles at `-wp`: `(s + wp)^n`.
    Multiple,
    /// Butterworth: `prod (s^2 + 2 cos(theta_k) wp s + wp^2)`, `theta_k = (2k-1) pi/(2n)` (for n = 4:
    /// `a = 2 cos(3 pi/8), 2 cos(pi/8)` as in seed 000 eq. 3).
    Butterworth,
}

impl Placement {
    /// The monic target polynomial of degree `n` (even for Butterworth) at `wp` rad/s.
    pub fn polynomial(self, n: usize, wp: f64) -> Result<Poly> {
        match self {
            Placement::Multiple => Ok(Poly::new([1.0, wp]).pow(n as u32)),
            Placement::Butterworth => {
                if n % 2 != 0 {
                    return Err(Error::Unsupported(
                        "Butterworth placement is implemented for an even order".into(),
                    ));
                }
                let mut p = Poly::constant(1.0);
                for k in 1..=n / 2 {
                    let th = (2 * k - 1) as f64 * core::f64::consts::PI / (2 * n) as f64;
                    p = &p * &Poly::new([1.0, 2.0 * th.cos() * wp, wp * wp]);
                }
                Ok(p)
            }
        }
    }
}

/// A pole-placement design (seed 000 §3): the controller `Nc/Dc`, `Dc = s (d_m s^{m-1} + ... + d_1)`, and,
/// for the second-order case, the PID gains with pseudo-derivative.
#[derive(Clone, Debug, Serialize)]
pub struct PolePlacement {
    /// Controller numerator (descending).
    pub num: Vec<f64>,
    /// Controller denominator (descending), with the integrator.
    pub den: Vec<f64>,
    /// `Kp` (seed 000 eq. 5), for a second-order controller.
    pub kp: Option<f64>,
    /// `Ki`.
    pub ki: Option<f64>,
    /// `Kd`.
    pub kd: Option<f64>,
    /// `tau_d = d_2/d_1`.
    pub tau_d: Option<f64>,
    /// The Padé order used for the delay.
    pub pade_order: usize,
}

/// Pole placement on a Padé model: the plant's delay replaced by its `[n/n]` approximant, the controller
/// with an integrator and the model's order `m` solves `Dg Dc + Ng Nc = target` (degree `2m`, monic),
/// a square linear system. For `m = 2` (the seed's case, `C = (n2 s^2 + n1 s + n0)/(d2 s^2 + d1 s)`) the
/// gains are `Ki = n0/d1`, `Kp = (n1 d1 - n0 d2)/d1^2`, `Kd = (n2 d1^2 - n1 d1 d2 + n0 d2^2)/d1^3`,
/// `tau_d = d2/d1` — seed 000 eq. (5), whose `Kd` line lacks the parentheses around the numerator (derived
/// here from `C = Kp + Ki/s + Kd s/(tau_d s + 1)`).
pub fn pole_placement(
    g: &Tf,
    placement: Placement,
    wp: f64,
    pade_order: usize,
) -> Result<PolePlacement> {
    if !(wp > 0.0 && wp.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the pole frequency must be positive, got {wp}"
        )));
    }
    let model = crate::approx::pade(g, pade_order, None)?.model;
    let (ng, dg) = match (model.num().as_poly(), model.den().as_poly()) {
        (Some(n), Some(d)) => (n, d),
        _ => return Err(Error::Numerical("Padé model is not rational".into())),
    };
    let m = dg.degree();
    if m == 0 || ng.degree() > m {
        return Err(Error::Unsupported(
            "pole placement needs a proper plant model of order >= 1".into(),
        ));
    }
    let target = placement.polynomial(2 * m, wp)?;
    // Unknowns: d_m..d_1 (Dc = s * (d_m s^{m-1} + ... + d_1)), n_m..n_0. Equations: coefficients of s^0..s^{2m}.
    let nunk = 2 * m + 1;
    let mut a = crate::linalg::Mat::<f64>::zeros(nunk, nunk);
    let mut rhs = vec![0.0; nunk];
    for k in 0..=2 * m {
        rhs[k] = target.coeff(k);
    }
    // column j < m: d_{j+1} multiplies s^{j+1} * Dg
    for j in 0..m {
        for i in 0..=dg.degree() {
            let pw = i + j + 1;
            if pw <= 2 * m {
                a[(pw, j)] += dg.coeff(i);
            }
        }
    }
    // column m + j: n_j multiplies s^j * Ng
    for j in 0..=m {
        for i in 0..=ng.degree() {
            let pw = i + j;
            if pw <= 2 * m {
                a[(pw, m + j)] += ng.coeff(i);
            }
        }
    }
    let x = crate::linalg::solve(a.as_ref(), &rhs, 1e-14).map_err(|_| {
        Error::Unsupported(
            "the placement equations are singular (plant numerator and denominator share a root)"
                .into(),
        )
    })?;
    let dcoef: Vec<f64> = (0..m).rev().map(|j| x[j]).collect(); // d_m .. d_1
    let mut den = dcoef.clone();
    den.push(0.0);
    let num: Vec<f64> = (0..=m).rev().map(|j| x[m + j]).collect(); // n_m .. n_0
    let (kp, ki, kd, tau_d) = if m == 2 {
        let (d2, d1) = (x[1], x[0]);
        let (n2, n1, n0) = (x[4], x[3], x[2]);
        (
            Some((n1 * d1 - n0 * d2) / (d1 * d1)),
            Some(n0 / d1),
            Some((n2 * d1 * d1 - n1 * d1 * d2 + n0 * d2 * d2) / (d1 * d1 * d1)),
            Some(d2 / d1),
        )
    } else {
        (None, None, None, None)
    };
    Ok(PolePlacement {
        num,
        den,
        kp,
        ki,
        kd,
        tau_d,
        pade_order,
    })
}

/// A pole-placement sweep over the pole frequency (seed 000 Fig. 7).
#[derive(Clone, Debug, Serialize)]
pub struct PoleSweep {
    /// Pole frequencies (Hz).
    pub f_hz: Vec<f64>,
    /// `Kp` at each frequency.
    pub kp: Vec<f64>,
    /// `Ki`.
    pub ki: Vec<f64>,
    /// `Kd`.
    pub kd: Vec<f64>,
    /// `tau_d`.
    pub tau_d: Vec<f64>,
    /// Closed-loop stability of each design with the exact delay (Nyquist).
    pub closed_loop_stable: Vec<bool>,
    /// Frequencies (Hz) where each gain crosses zero, refined by bisection: `[kp, ki, kd, tau_d]`.
    pub sign_changes_hz: [Vec<f64>; 4],
    /// Frequencies (Hz) where the gains pass through infinity (`d1 = 0`: the controller's second pole at
    /// the origin), refined by bisection.
    pub asymptote_hz: Vec<f64>,
    /// Intervals `[lo, hi]` (Hz) where all four are positive.
    pub admissible_hz: Vec<[f64; 2]>,
}

/// Sweeps [`pole_placement`] (second-order controller) from `f_lo` to `f_hi` Hz in steps of `df`; every sign
/// change and asymptote is located by bisection on the design itself, not to the grid's resolution.
pub fn pole_placement_sweep(
    g: &Tf,
    placement: Placement,
    f_lo: f64,
    f_hi: f64,
    df: f64,
    pade_order: usize,
) -> Result<PoleSweep> {
    if !(f_lo > 0.0 && f_hi > f_lo && df > 0.0 && ((f_hi - f_lo) / df) < 1e6) {
        return Err(Error::InvalidInput(format!(
            "the sweep needs 0 < from < to and a step > 0 (at most 1e6 points), got {f_lo}, {f_hi}, {df}"
        )));
    }
    let two_pi = 2.0 * core::f64::consts::PI;
    let n = ((f_hi - f_lo) / df).round() as usize + 1;
    let design = |hz: f64| -> Result<[f64; 5]> {
        let d = pole_placement(g, placement, two_pi * hz, pade_order)?;
        match (d.kp, d.ki, d.kd, d.tau_d) {
            (Some(kp), Some(ki), Some(kd), Some(td)) => Ok([kp, ki, kd, td, d.den[1]]),
            _ => Err(Error::Unsupported(
                "the sweep needs a second-order controller (Padé order 2 of a static plant)".into(),
            )),
        }
    };
    let mut out = PoleSweep {
        f_hz: Vec::with_capacity(n),
        kp: Vec::with_capacity(n),
        ki: Vec::with_capacity(n),
        kd: Vec::with_capacity(n),
        tau_d: Vec::with_capacity(n),
        closed_loop_stable: Vec::with_capacity(n),
        sign_changes_hz: Default::default(),
        asymptote_hz: Vec::new(),
        admissible_hz: Vec::new(),
    };
    let mut prev: Option<(f64, [f64; 5])> = None;
    let refine = |which: usize, mut a: f64, mut b: f64| -> Result<f64> {
        let fa = design(a)?[which];
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if (design(m)?[which] > 0.0) == (fa > 0.0) {
                a = m
            } else {
                b = m
            }
        }
        Ok(0.5 * (a + b))
    };
    let mut open_lo: Option<f64> = None;
    let mut last_event = f_lo; // the latest refined sign change or asymptote
    for i in 0..n {
        let hz = f_lo + df * i as f64;
        let d = design(hz)?;
        // The designed controller (Kp + Ki/s + Kd s/(tau_d s + 1) over s (tau_d s + 1)) around the exact plant.
        let cz = Tf::rational(
            Poly::new([d[0] * d[3] + d[2], d[0] + d[1] * d[3], d[1]]),
            Poly::new([d[3], 1.0, 0.0]),
        )?;
        let stable = crate::freq::nyquist_stability(&cz.mul(g)?)
            .map(|r| r.stable)
            .unwrap_or(false);
        out.f_hz.push(hz);
        out.kp.push(d[0]);
        out.ki.push(d[1]);
        out.kd.push(d[2]);
        out.tau_d.push(d[3]);
        out.closed_loop_stable.push(stable);
        if let Some((ph, pd)) = prev {
            let asym = (pd[4] > 0.0) != (d[4] > 0.0);
            if asym {
                let a = refine(4, ph, hz)?;
                out.asymptote_hz.push(a);
                last_event = last_event.max(a);
            }
            for k in 0..4 {
                if (pd[k] > 0.0) != (d[k] > 0.0) {
                    // a sign change through infinity is the asymptote, not a zero
                    let z = refine(k, ph, hz)?;
                    let through_infinity = asym
                        && out
                            .asymptote_hz
                            .last()
                            .map(|a| (a - z).abs() < 1e-6 * z)
                            .unwrap_or(false);
                    if !through_infinity {
                        out.sign_changes_hz[k].push(z);
                    }
                    last_event = last_event.max(z);
                }
            }
        }
        let all_pos = d[..4].iter().all(|x| *x > 0.0);
        match (all_pos, open_lo) {
            (true, None) => open_lo = Some(if i == 0 { hz } else { last_event }),
            (false, Some(lo)) => {
                out.admissible_hz.push([lo, last_event]);
                open_lo = None;
            }
            _ => {}
        }
        prev = Some((hz, d));
    }
    if let Some(lo) = open_lo {
        out.admissible_hz.push([lo, f_hi]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse;
    use crate::linalg::C64;

    #[test]
    fn form_conversions_round_trip() {
        let p = Pid::from_standard(StandardForm {
            k: 2.0,
            ti: Some(1.5),
            td: 0.2,
            n: Some(10.0),
        })
        .unwrap();
        assert_eq!((p.kp, p.ki, p.kd), (2.0, 2.0 / 1.5, 0.4));
        assert!((p.tf - 0.02).abs() < 1e-15);
        let st = p.standard();
        assert!(
            (st.ti.unwrap() - 1.5).abs() < 1e-14
                && (st.td - 0.2).abs() < 1e-15
                && (st.n.unwrap() - 10.0).abs() < 1e-12
        );
        // series <-> parallel (ideal derivative), Ti >= 4 Td
        let ideal = Pid::from_standard(StandardForm {
            k: 2.0,
            ti: Some(1.5),
            td: 0.2,
            n: None,
        })
        .unwrap();
        let s = ideal.series().unwrap();
        let back = Pid::from_series(s).unwrap();
        assert!(
            (back.kp - ideal.kp).abs() < 1e-12
                && (back.ki - ideal.ki).abs() < 1e-12
                && (back.kd - ideal.kd).abs() < 1e-12
        );
        // the two forms are the same transfer function
        let a = ideal.tf().unwrap();
        let z = C64::new(0.3, 1.7);
        let series_value = s.k * (1.0 + 1.0 / (s.ti * z)) * (1.0 + s.td * z);
        assert!((a.eval(z) - series_value).norm() < 1e-12);
        // complex zeros: no series form
        assert!(
            Pid::from_standard(StandardForm {
                k: 1.0,
                ti: Some(1.0),
                td: 0.5,
                n: None
            })
            .unwrap()
            .series()
            .is_none()
        );
    }

    /// Seed 001 §4.1: I-PD equals PID with the reference filtered by `1/(Ti Td s^2 + Ti s + 1)` (ideal
    /// derivative): `C_r/C_y = (K/(Ti s)) / (K (1 + 1/(Ti s) + Td s)) = 1/(Ti Td s^2 + Ti s + 1)`.
    #[test]
    fn i_pd_equals_filtered_pid() {
        let g = parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
        let (k, ti, td) = (0.8, 1.0, 0.1);
        let pid = Pid::from_standard(StandardForm {
            k,
            ti: Some(ti),
            td,
            n: None,
        })
        .unwrap();
        let ipd = loops(&g, &pid, Structure::IPd).unwrap().reference;
        let full = loops(&g, &pid, Structure::Pid).unwrap().reference;
        let filt = Tf::rational(Poly::constant(1.0), Poly::new([ti * td, ti, 1.0])).unwrap();
        let want = full.mul(&filt).unwrap();
        for w in [0.05, 0.7, 3.0, 20.0, 90.0] {
            let (a, b) = (ipd.eval_jw(w), want.eval_jw(w));
            assert!(
                (a - b).norm() < 1e-12 * b.norm().max(1e-6),
                "{w}: {a} vs {b}"
            );
        }
        // the disturbance loop is the same for every structure
        let d1 = loops(&g, &pid, Structure::IPd).unwrap().disturbance;
        let d2 = loops(&g, &pid, Structure::PiD).unwrap().disturbance;
        assert!((d1.eval_jw(2.0) - d2.eval_jw(2.0)).norm() < 1e-14);
    }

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
        assert!(zn_ultimate(&parse("1/(s-1)").unwrap(), Form::Pid).is_err());
        assert!(zn_ultimate(&parse("1/(s+1)").unwrap(), Form::Pid).is_err());
    }

    /// Kitamori designs verified by expanding the designed closed loop: the Maclaurin series of `1/T(s)`
    /// (delay included) must be `1, sigma, alpha_2 sigma^2, alpha_3 sigma^3` (PID) and also
    /// `alpha_4 sigma^4` (I-PD).
    #[test]
    fn kitamori_matching_by_series_expansion() {
        for plant in [
            "exp(-0.1*s)/(0.1*s+1)",
            "2*exp(-0.3*s)/((s+1)*(0.5*s+1))",
            "exp(-1*s)/(3*s+1)^2",
        ] {
            let g = parse(plant).unwrap();
            for st in [Structure::Pid, Structure::IPd] {
                let t = kitamori(&g, st, None, None).unwrap();
                let sg = t
                    .method
                    .split("sigma = ")
                    .nth(1)
                    .unwrap()
                    .split(',')
                    .next()
                    .unwrap()
                    .parse::<f64>()
                    .unwrap();
                let cl = loops(&g, &t.pid, st).unwrap().reference;
                let inv = crate::approx::denominator_series(&cl, 4).unwrap();
                let al = KITAMORI_ALPHA;
                let want = [
                    1.0,
                    sg,
                    al[0] * sg.powi(2),
                    al[1] * sg.powi(3),
                    al[2] * sg.powi(4),
                ];
                let upto = if st == Structure::Pid { 4 } else { 5 };
                for k in 0..upto {
                    assert!(
                        (inv[k] - want[k]).abs() < 1e-9 * want[k].abs().max(1e-12),
                        "{plant} {st:?} s^{k}: {} vs {}",
                        inv[k],
                        want[k]
                    );
                }
            }
        }
        assert!(kitamori(&parse("1/(s+1)").unwrap(), Structure::PiD, None, None).is_err());
    }

    /// Seed 000: `G = 0.4 e^{-0.008 s}`, second-order Padé, multiple-root placement. The design is checked
    /// by substitution (`Dg Dc + Ng Nc = (s + wp)^4`), the gains by rebuilding the controller from eq. (5),
    /// and the seed's closed forms of §3.2.2 by the exact sign changes: `tau_d = 0` at `wp = 2 sqrt(3)/tau`
    /// (68.9 Hz) and the common asymptote (`d1 = 0`) at `wp = (sqrt(3)(1 + sqrt(2)) - 3)/tau` (23.5 Hz; the
    /// seed writes `sqrt(3 + 2 sqrt 2)`, which is `1 + sqrt 2`).
    #[test]
    fn seed_000_pole_placement() {
        let g = parse("0.4*exp(-0.008*s)").unwrap();
        let tau = 0.008;
        let two_pi = 2.0 * core::f64::consts::PI;
        for hz in [40.0, 50.0] {
            let wp = two_pi * hz;
            let d = pole_placement(&g, Placement::Multiple, wp, 2).unwrap();
            let model = crate::approx::pade(&g, 2, None).unwrap().model;
            let (ng, dg) = (
                model.num().as_poly().unwrap(),
                model.den().as_poly().unwrap(),
            );
            let cl = &(&dg * &Poly::new(d.den.clone())) + &(&ng * &Poly::new(d.num.clone()));
            let want = Poly::new([1.0, wp]).pow(4);
            for k in 0..=4 {
                assert!(
                    (cl.coeff(k) - want.coeff(k)).abs() <= 1e-9 * want.coeff(k).abs().max(1.0),
                    "{hz} Hz s^{k}"
                );
            }
            // eq. (5) rebuilds the controller: Kp + Ki/s + Kd s/(tau_d s + 1) = Nc/Dc
            let (kp, ki, kd, td) = (
                d.kp.unwrap(),
                d.ki.unwrap(),
                d.kd.unwrap(),
                d.tau_d.unwrap(),
            );
            let c = Pid::new(kp, ki, kd, td).unwrap().tf().unwrap();
            let cz = Tf::rational(Poly::new(d.num.clone()), Poly::new(d.den.clone())).unwrap();
            for w in [1.0, 100.0, 1000.0] {
                assert!((c.eval_jw(w) - cz.eval_jw(w)).norm() < 1e-9 * cz.eval_jw(w).norm());
            }
            // 40 and 50 Hz are in the admissible interval: all four positive
            assert!(
                kp > 0.0 && ki > 0.0 && kd > 0.0 && td > 0.0,
                "{hz} Hz: {kp} {ki} {kd} {td}"
            );
            // and the loop with the exact delay is stable
            let l = c.mul(&g).unwrap();
            assert!(
                crate::freq::nyquist_stability(&l).unwrap().stable,
                "{hz} Hz"
            );
        }
        // the closed forms of §3.2.2, against sign changes found by bisection on the designs
        let f = |wp: f64, which: usize| -> f64 {
            let d = pole_placement(&g, Placement::Multiple, wp, 2).unwrap();
            match which {
                0 => d.tau_d.unwrap(),
                _ => d.den[1], // d1
            }
        };
        let bis = |which: usize, mut a: f64, mut b: f64| -> f64 {
            let fa = f(a, which);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if (f(m, which) > 0.0) == (fa > 0.0) {
                    a = m
                } else {
                    b = m
                }
            }
            0.5 * (a + b)
        };
        let td_zero = bis(0, two_pi * 60.0, two_pi * 80.0);
        assert!(
            (td_zero - 2.0 * 3f64.sqrt() / tau).abs() < 1e-6 * td_zero,
            "{} vs {}",
            td_zero / two_pi,
            2.0 * 3f64.sqrt() / tau / two_pi
        );
        let asym = bis(1, two_pi * 15.0, two_pi * 26.0);
        let closed = (3f64.sqrt() * (1.0 + 2f64.sqrt()) - 3.0) / tau;
        assert!(
            (asym - closed).abs() < 1e-6 * closed,
            "{} vs {}",
            asym / two_pi,
            closed / two_pi
        );
        // Kp changes sign at 27.7 Hz (multiple roots) and 36.0 Hz (Butterworth), as the seed reports
        let kp_zero = |pl: Placement, lo: f64, hi: f64| -> f64 {
            let k = |wp: f64| pole_placement(&g, pl, wp, 2).unwrap().kp.unwrap();
            let (mut a, mut b) = (two_pi * lo, two_pi * hi);
            let ka = k(a);
            for _ in 0..100 {
                let m = 0.5 * (a + b);
                if (k(m) > 0.0) == (ka > 0.0) {
                    a = m
                } else {
                    b = m
                }
            }
            0.5 * (a + b) / two_pi
        };
        assert!((kp_zero(Placement::Multiple, 24.0, 40.0) - 27.7).abs() < 0.05);
        // The seed reports 36.0 Hz for Butterworth placement; the exact sign change of Kp is at 35.09 Hz
        // (Kp(35 Hz) = -0.04 < 0 < Kp(35.5 Hz) = 0.16). The test holds the exact value.
        assert!((kp_zero(Placement::Butterworth, 30.0, 45.0) - 35.0936).abs() < 1e-3);
        // A second route to the same design: the Sylvester-matrix Diophantine solver of `poly`.
        let wp = two_pi * 36.0;
        let model = crate::approx::pade(&g, 2, None).unwrap().model;
        let (ng, dg) = (
            model.num().as_poly().unwrap(),
            model.den().as_poly().unwrap(),
        );
        let target = Placement::Butterworth.polynomial(4, wp).unwrap();
        let (x, y) = crate::poly::diophantine(&(&dg * &Poly::s()), &ng, &target).unwrap();
        let d = pole_placement(&g, Placement::Butterworth, wp, 2).unwrap();
        let dd = &x * &Poly::s();
        for (a, b) in dd.coeffs().iter().zip(&d.den) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{dd:?} vs {:?}",
                d.den
            );
        }
        for (a, b) in y.coeffs().iter().zip(&d.num) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{y:?} vs {:?}",
                d.num
            );
        }
        assert!(pole_placement(&g, Placement::Multiple, 0.0, 2).is_err());
    }

    /// Seed 000 Fig. 7 and §3.2.1: the multiple-root sweep 1–200 Hz has its asymptote at 23.5 Hz, Kp
    /// positive from 27.65 Hz and tau_d negative from 68.9 Hz: the admissible interval is 27.65–68.92 Hz
    /// (seed: 27.7–68.9 Hz). Every sign change is refined below the 0.1 Hz grid.
    #[test]
    fn seed_000_sweep() {
        let g = parse("0.4*exp(-0.008*s)").unwrap();
        let sw = pole_placement_sweep(&g, Placement::Multiple, 1.0, 200.0, 0.1, 2).unwrap();
        assert_eq!(sw.f_hz.len(), 1991);
        let asym =
            (3f64.sqrt() * (1.0 + 2f64.sqrt()) - 3.0) / 0.008 / (2.0 * core::f64::consts::PI);
        assert_eq!(sw.asymptote_hz.len(), 1);
        assert!(
            (sw.asymptote_hz[0] - asym).abs() < 1e-6,
            "{:?} vs {asym}",
            sw.asymptote_hz
        );
        let td0 = 2.0 * 3f64.sqrt() / 0.008 / (2.0 * core::f64::consts::PI);
        assert_eq!(sw.admissible_hz.len(), 1, "{:?}", sw.admissible_hz);
        let [lo, hi] = sw.admissible_hz[0];
        assert!(
            (lo - 27.6534).abs() < 1e-3 && (hi - td0).abs() < 1e-6,
            "{lo} {hi}"
        );
        assert!(sw.sign_changes_hz[3].iter().any(|f| (f - td0).abs() < 1e-6));
        // the exact-delay verdict: designs at 40 and 50 Hz are stable, at 70 Hz not
        let at = |hz: f64| sw.closed_loop_stable[((hz - 1.0) / 0.1).round() as usize];
        assert!(at(40.0) && at(50.0) && !at(70.0));
    }

    #[test]
    fn zn_step_and_simc() {
        let t = zn_step(&parse("2*exp(-0.5*s)/s").unwrap(), Form::Pid).unwrap();
        assert!(
            (t.standard.k - 1.2).abs() < 1e-12
                && (t.standard.ti.unwrap() - 1.0).abs() < 1e-12
                && (t.standard.td - 0.25).abs() < 1e-12
        );
        assert!(zn_step(&parse("1/(s^2+s+1)").unwrap(), Form::Pi).is_err());
        assert!(zn_step(&parse("1/s").unwrap(), Form::Pi).is_err());
        let s = simc(&parse("2*exp(-0.5*s)/(3*s+1)").unwrap(), None).unwrap();
        // Kc = 3 / (2 * 1.0) = 1.5, Ti = min(3, 4) = 3
        assert!((s.standard.k - 1.5).abs() < 1e-12 && (s.standard.ti.unwrap() - 3.0).abs() < 1e-12);
        assert!(simc(&parse("1/(s-1)").unwrap(), None).is_err());
    }
}
