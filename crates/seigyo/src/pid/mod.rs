//! PID controllers: forms and their conversions, structures (PID, PI-D, I-PD, 2-DOF), the loops they make
//! with a plant, and classical tuning rules (seed 001 §3.1, §4.1–4.2).
//!
//! The canonical form is parallel with a first-order derivative filter,
//! `C(s) = kp + ki/s + kd s/(tf s + 1)` (`tf = 0`: the ideal derivative). The digital algorithms that run on
//! the target are in the `seigyo-runtime` crate.

use serde::Serialize;

mod analysis;
pub mod digital;
mod kitamori;
mod optimize;
mod placement;
mod rules;

pub use analysis::analyze;
pub use kitamori::{KITAMORI_ALPHA, kitamori};
pub use optimize::{
    ConstraintReport, Criterion, Optimization, Problem, Spec, StepInput, loopshape, optimize,
    uncertainty_samples,
};
pub use placement::{
    DelayLimits, Placement, PlacementWarning, PolePlacement, PoleSweep, SweepLimits, lowpass2,
    pole_placement, pole_placement_at, pole_placement_delay_sweep, pole_placement_sweep,
};
pub use rules::{Rule, check_closed_loop, low_frequency_sign, rule, ultimate_point, zn_ultimate};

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
    /// The name used on the command line and in design files: `pid`, `pi-d`, `i-pd`, `2dof`.
    pub fn name(self) -> &'static str {
        match self {
            Structure::Pid => "pid",
            Structure::PiD => "pi-d",
            Structure::IPd => "i-pd",
            Structure::TwoDof { .. } => "2dof",
        }
    }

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
    ///
    /// ```
    /// use seigyo::pid::{Pid, StandardForm};
    /// // K = 2, Ti = 4, Td = 0.5: kp = K = 2, ki = K/Ti = 0.5, kd = K Td = 1.
    /// let p = Pid::from_standard(StandardForm { k: 2.0, ti: Some(4.0), td: 0.5, n: None })?;
    /// assert_eq!((p.kp, p.ki, p.kd, p.tf), (2.0, 0.5, 1.0, 0.0));
    /// assert_eq!(p.standard().ti, Some(4.0)); // and back
    /// # Ok::<(), seigyo::Error>(())
    /// ```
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

    /// The PID a transfer function is, if it is one: `C = (n2 s^2 + n1 s + n0)/(d2 s^2 + d1 s + d0)` with
    /// `d0 = 0` (integral action) or `d2 = 0`, read as `kp + ki/s + kd s/(tf s + 1)` by partial
    /// fractions: with an integrator `ki = n0/d1`, `tau = d2/d1`, `kp = (n1 d1 - n0 d2)/d1^2`,
    /// `kd = (n2 d1^2 - n1 d1 d2 + n0 d2^2)/d1^3` (seed 000 eq. 5, parenthesised); without one
    /// (`C = (n1 s + n0)/(d1 s + d0)`) `kp = n0/d0`, `tf = d1/d0`, `kd = n1/d0 - kp tf`. An error names what
    /// is not PID (a delay, an order above 2, an improper or unstable filter, a lag: `kp` and `kd` of
    /// opposite signs, such as `2/(s + 1) = 2 - 2 s/(s + 1)`).
    ///
    /// ```
    /// use seigyo::pid::Pid;
    /// let p = Pid::new(2.0, 0.5, 0.3, 0.05)?;
    /// let q = Pid::from_tf(&p.tf()?)?;
    /// assert!((q.kp - 2.0).abs() < 1e-12 && (q.ki - 0.5).abs() < 1e-12);
    /// assert!((q.kd - 0.3).abs() < 1e-12 && (q.tf - 0.05).abs() < 1e-12);
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn from_tf(c: &Tf) -> Result<Pid> {
        let not_pid =
            |why: &str| Error::InvalidInput(format!("{c} is not a PID controller: {why}"));
        let (n, d, delay) = c
            .as_rational_delay()
            .ok_or_else(|| not_pid("it is not rational"))?;
        if delay != 0.0 {
            return Err(not_pid("it has a delay"));
        }
        let (n, d) = (n.coeffs(), d.coeffs());
        // an ideal PID `(kd s^2 + kp s + ki)/s` is improper: allowed
        let ideal = d.len() == 2 && d[1] == 0.0 && n.len() == 3;
        if d.len() > 3 || (n.len() > d.len().max(2) && !ideal) || d.is_empty() {
            return Err(not_pid("its order is above 2, or it is improper"));
        }
        // ascending coefficients, zero-padded to degree 2
        let asc = |v: &[f64]| -> [f64; 3] {
            let mut a = [0.0; 3];
            for (k, x) in v.iter().rev().enumerate() {
                a[k] = *x;
            }
            a
        };
        let (nn, dd) = (asc(n), asc(d));
        let pid = if dd[0] == 0.0 {
            // integral action: d2 s^2 + d1 s
            let (d1, d2) = (dd[1], dd[2]);
            if d1 == 0.0 {
                return Err(not_pid("a double integrator"));
            }
            let tau = d2 / d1;
            Pid::new(
                (nn[1] * d1 - nn[0] * d2) / (d1 * d1),
                nn[0] / d1,
                (nn[2] * d1 * d1 - nn[1] * d1 * d2 + nn[0] * d2 * d2) / (d1 * d1 * d1),
                tau,
            )
        } else if dd[2] == 0.0 && nn[2] == 0.0 {
            let (d0, d1) = (dd[0], dd[1]);
            let kp = nn[0] / d0;
            let tf = d1 / d0;
            Pid::new(kp, 0.0, nn[1] / d0 - kp * tf, tf)
        } else {
            return Err(not_pid("a second-order denominator without an integrator"));
        };
        match pid {
            Ok(p) if p.kd * p.kp < 0.0 => Err(not_pid(&format!(
                "read as a PID its kp = {} and kd = {} have opposite signs (a lag, not a derivative)",
                p.kp, p.kd
            ))),
            Ok(p) if p.tf >= 0.0 => Ok(p),
            Ok(p) => Err(not_pid(&format!(
                "its derivative filter time constant {} is negative (an unstable filter)",
                p.tf
            ))),
            Err(e) => Err(e),
        }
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
    ///
    /// ```
    /// use seigyo::{C64, pid::Pid};
    /// // C(j1) = kp + ki/j + kd j/(tf j + 1) = 2 - 0.5j + 1j with the ideal derivative.
    /// let c = Pid::new(2.0, 0.5, 1.0, 0.0)?.tf()?;
    /// assert!((c.eval_jw(1.0) - C64::new(2.0, 0.5)).norm() < 1e-15);
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn tf(&self) -> Result<Tf> {
        self.weighted(1.0, 1.0)
    }

    /// `b kp + ki/s + c kd s/(tf s + 1)`: the reference path of a 2-DOF PID (same denominator as [`Pid::tf`]).
    pub fn weighted(&self, b: f64, c: f64) -> Result<Tf> {
        Tf::rational(self.num_weighted(b, c), self.den())
    }
}

/// The loop of `pid` with structure `s` around the plant `g` (`u = C_r r - C_y y`): with `G = Ng/Dg` and
/// the controller's common denominator `Dc`, every closed loop has the characteristic quasi-polynomial
/// `Dg Dc + Ng Ncy` (no cancelled factors): reference `Ng Ncr / char`, disturbance `Ng Dc / char`, control
/// `Ncr Dg / char` ([`crate::design::Loop::two_dof`]).
pub fn loops(g: &Tf, pid: &Pid, s: Structure) -> Result<crate::design::Loop> {
    let (b, c) = s.weights();
    let mut lp = crate::design::Loop::two_dof(
        g,
        &pid.num_weighted(b, c),
        &pid.num_weighted(1.0, 1.0),
        &pid.den(),
    )?;
    lp.controller = pid.tf().ok();
    Ok(lp)
}

/// The loops of PID control with feedforward (seed 001 §4.3, eq. 53): the plant `Y = P_U U + P_W W` with a
/// measurable disturbance `W`, and `U = C_R R + C_W W + C_B (R - Y)`.
#[derive(Clone, Debug)]
pub struct FeedforwardLoops {
    /// `Y/R = P_U (C_R + C_B)/(1 + P_U C_B)`.
    pub reference: Tf,
    /// `Y/W = (P_W + P_U C_W)/(1 + P_U C_B)`; zero for the ideal `C_W = -P_W/P_U`.
    pub measured_disturbance: Tf,
}

/// Builds [`FeedforwardLoops`] for the feedback PID `cb` (on the error), reference feedforward `cr` and
/// disturbance feedforward `cw` (delays exact).
pub fn feedforward_loops(pu: &Tf, pw: &Tf, cb: &Pid, cr: &Tf, cw: &Tf) -> Result<FeedforwardLoops> {
    let c = cb.tf()?;
    let one_plus = Tf::gain(1.0)?.add(&pu.mul(&c)?)?;
    Ok(FeedforwardLoops {
        reference: pu.mul(&cr.add(&c)?)?.div(&one_plus)?,
        measured_disturbance: pw.add(&pu.mul(cw)?)?.div(&one_plus)?,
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
    /// The structure the design is meant for (the rule's recommendation, e.g. AMIGO's set-point weight).
    pub structure: Structure,
    /// The low-order model the rule was applied to, when the plant had to be fitted first.
    pub model: Option<crate::fit::Fit>,
    /// The optimiser's report (optimisation-based tuning).
    pub optimization: Option<Optimization>,
    /// Notes.
    pub warnings: Vec<TuningWarning>,
}

/// What a [`Tuning`] says about itself (rules, Kitamori matching, optimisation, loop shaping);
/// serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum TuningWarning {
    /// A warning of the low-order fit the rule was applied to, forwarded.
    Fit(crate::fit::FitWarning),
    /// The IMC closed-loop time constant is below the recommended one.
    LambdaLow {
        /// The `lambda` used (s).
        lambda: f64,
        /// The recommended least value (s).
        least: f64,
    },
    /// Kitamori matching gave gains that are not all positive.
    NotPositive {
        /// Proportional gain.
        kp: f64,
        /// Integral gain.
        ki: f64,
        /// Derivative gain.
        kd: f64,
    },
    /// The optimiser's best compromise misses some specifications.
    SpecNotMet {
        /// The names of the constraints missed.
        failed: Vec<&'static str>,
    },
    /// The loop-shaping design's loop has several gain crossovers.
    SeveralCrossovers {
        /// How many.
        count: usize,
    },
}

impl core::fmt::Display for TuningWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TuningWarning::Fit(w) => w.fmt(f),
            TuningWarning::LambdaLow { lambda, least } => write!(
                f,
                "lambda = {lambda} is below the recommended {least} (Rivera et al. 1986: lambda/L > 1.7 for PI, > 0.8 for PID): the loop may be poorly damped"
            ),
            TuningWarning::NotPositive { kp, ki, kd } => write!(
                f,
                "the matched gains are not all positive (kp {kp:.4}, ki {ki:.4}, kd {kd:.4})"
            ),
            TuningWarning::SpecNotMet { failed } => write!(
                f,
                "not every specification is met: {} (the optimiser's best compromise is returned)",
                failed.join(", ")
            ),
            TuningWarning::SeveralCrossovers { count } => write!(
                f,
                "the loop has {count} gain crossovers: the requested one is not the only one (margins as reported)"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(TuningWarning);

impl Tuning {
    /// A tuning of the PID structure from a controller, with no model.
    pub fn new(pid: Pid, method: String, warnings: Vec<TuningWarning>) -> Tuning {
        Tuning {
            standard: pid.standard(),
            pid,
            method,
            ultimate_gain: None,
            ultimate_period_s: None,
            structure: Structure::Pid,
            model: None,
            optimization: None,
            warnings,
        }
    }
}

fn tuning(
    k: f64,
    ti: Option<f64>,
    td: f64,
    method: String,
    warnings: Vec<TuningWarning>,
) -> Result<Tuning> {
    let pid = Pid::from_standard(StandardForm { k, ti, td, n: None })?;
    Ok(Tuning::new(pid, method, warnings))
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

    /// Seed 001 §4.3: with the ideal disturbance feedforward `C_W = -P_W/P_U` the measured disturbance does
    /// not reach the output; with `C_R = 1/P_U` (realizable for a delay-free lag) the reference is followed
    /// exactly (`Y/R = 1`).
    #[test]
    fn feedforward_cancels() {
        let pu = parse("2/(s+1)").unwrap();
        let pw = parse("exp(-0.5*s)/(3*s+1)").unwrap();
        let cb = Pid::new(1.0, 0.5, 0.0, 0.0).unwrap();
        let cw = pw.div(&pu).unwrap().neg();
        // (C_R = 1/P_U is improper: the identity is checked on the frequency response)
        let cr = pu.inv().unwrap();
        let ff = feedforward_loops(&pu, &pw, &cb, &cr, &cw).unwrap();
        for w in [0.01, 0.3, 2.0, 40.0] {
            assert!(ff.measured_disturbance.eval_jw(w).norm() < 1e-14, "{w}");
            assert!(
                (ff.reference.eval_jw(w) - C64::new(1.0, 0.0)).norm() < 1e-13,
                "{w}"
            );
        }
        // without feedforward: the usual loops
        let zero = Tf::gain(0.0).unwrap();
        let ff0 = feedforward_loops(&pu, &pw, &cb, &zero, &zero).unwrap();
        let want = pw
            .div(
                &Tf::gain(1.0)
                    .unwrap()
                    .add(&pu.mul(&cb.tf().unwrap()).unwrap())
                    .unwrap(),
            )
            .unwrap();
        assert!((ff0.measured_disturbance.eval_jw(1.3) - want.eval_jw(1.3)).norm() < 1e-14);
    }

    /// IMC on `e^{-s}/(2 s + 1)` (`L = 1`) with `lambda = 0.5 < 1.7 L` (Rivera et al. 1986's PI bound)
    /// warns with both numbers; a fitted plant forwards the fit's own warning unchanged (same variant,
    /// same sentence). The sentences are pinned as text.
    #[test]
    fn tuning_warnings_are_typed_and_keep_their_sentences() {
        let t = rule(
            &parse("exp(-s)/(2*s+1)").unwrap(),
            Rule::Imc { lambda: Some(0.5) },
            Form::Pi,
            crate::fit::FitMethod::HalfRule,
        )
        .unwrap();
        assert_eq!(
            t.warnings,
            vec![TuningWarning::LambdaLow {
                lambda: 0.5,
                least: 1.7
            }]
        );
        assert_eq!(
            t.warnings[0].to_string(),
            "lambda = 0.5 is below the recommended 1.7 (Rivera et al. 1986: lambda/L > 1.7 for PI, > 0.8 for PID): the loop may be poorly damped"
        );
        let fitted = rule(
            &parse("exp(-0.1*s)/((2*s+1)*(s+1))").unwrap(),
            Rule::Imc { lambda: None },
            Form::Pi,
            crate::fit::FitMethod::HalfRule,
        )
        .unwrap();
        let w = TuningWarning::Fit(crate::fit::FitWarning::HalfRule);
        assert_eq!(fitted.warnings.first(), Some(&w), "{:?}", fitted.warnings);
        assert_eq!(w.to_string(), crate::fit::FitWarning::HalfRule.to_string());
        assert_eq!(
            TuningWarning::SpecNotMet {
                failed: vec!["overshoot", "settling_time"]
            }
            .to_string(),
            "not every specification is met: overshoot, settling_time (the optimiser's best compromise is returned)"
        );
        assert_eq!(
            serde_json::to_string(&TuningWarning::SeveralCrossovers { count: 3 }).unwrap(),
            "\"the loop has 3 gain crossovers: the requested one is not the only one (margins as reported)\""
        );
    }
}
