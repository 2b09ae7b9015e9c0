//! The discrete-time transfer function [`DiscreteTf`] and its analysis: stability, zeros, simulation,
//! and the margins of a sampled loop on the unit circle.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::freq::{Crossings, GainCrossing, Margins, NyquistStability, PhaseCrossing};
use crate::linalg::C64;
use crate::poly::Poly;

/// A discrete-time SISO transfer function in `z` (descending powers), with its sample time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiscreteTf {
    /// Numerator in `z`, descending.
    #[serde(serialize_with = "ser_poly")]
    pub(crate) num: Poly,
    /// Denominator in `z`, descending (leading coefficient 1).
    #[serde(serialize_with = "ser_poly")]
    pub(crate) den: Poly,
    /// Sample time (s).
    pub(crate) ts: f64,
}

fn ser_poly<S: serde::Serializer>(p: &Poly, s: S) -> core::result::Result<S::Ok, S::Error> {
    use serde::Serialize;
    p.coeffs().serialize(s)
}

impl DiscreteTf {
    /// `num/den` normalised so that the denominator's leading coefficient is 1.
    pub fn new(num: Poly, den: Poly, ts: f64) -> Result<Self> {
        if den.is_zero() {
            return Err(Error::InvalidInput("zero denominator".into()));
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(Error::InvalidInput(format!(
                "the sample time must be positive, got {ts}"
            )));
        }
        let k = den.leading();
        Ok(DiscreteTf {
            num: num.scale(1.0 / k),
            den: den.scale(1.0 / k),
            ts,
        })
    }

    /// Numerator in `z`, descending.
    pub fn num(&self) -> &Poly {
        &self.num
    }

    /// Denominator in `z`, descending (leading coefficient 1).
    pub fn den(&self) -> &Poly {
        &self.den
    }

    /// Sample time (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// `H(z)` at a complex point.
    pub fn eval(&self, z: C64) -> C64 {
        self.num.eval_c(z) / self.den.eval_c(z)
    }

    /// Frequency response `H(e^{j w T})`.
    pub fn eval_w(&self, w: f64) -> C64 {
        self.eval(C64::new(0.0, w * self.ts).exp())
    }

    /// DC gain `H(1)`, `None` for a pole at `z = 1`.
    pub fn dc_gain(&self) -> Option<f64> {
        let d = self.den.eval(1.0);
        if d == 0.0 {
            None
        } else {
            Some(self.num.eval(1.0) / d)
        }
    }
}

// -------------------------------------------------------------------------------------------------------
// Analysis of discrete-time models
// -------------------------------------------------------------------------------------------------------

/// Stability of a discrete-time model: every pole strictly inside the unit circle.
#[derive(Clone, Debug, Serialize)]
pub struct DiscreteStability {
    /// Poles (`{re, im}`), largest modulus first.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub poles: Vec<C64>,
    /// Largest pole modulus (the spectral radius).
    pub spectral_radius: f64,
    /// `spectral_radius < 1`.
    pub stable: bool,
}

impl DiscreteTf {
    /// Poles, largest modulus first, and the verdict.
    pub fn stability(&self) -> Result<DiscreteStability> {
        let mut p = self.den.roots()?;
        p.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let rho = p.first().map(|z| z.norm()).unwrap_or(0.0);
        Ok(DiscreteStability {
            poles: p,
            spectral_radius: rho,
            stable: rho < 1.0 - 1e-12,
        })
    }

    /// Zeros.
    pub fn zeros(&self) -> Result<Vec<C64>> {
        if self.num.is_zero() {
            Ok(Vec::new())
        } else {
            self.num.roots()
        }
    }

    /// The response to `u` (zero initial conditions): the difference equation.
    pub fn simulate(&self, u: &[f64]) -> Vec<f64> {
        let a = self.den.coeffs();
        let n = a.len();
        let mut b = vec![0.0; n.saturating_sub(self.num.coeffs().len())];
        b.extend_from_slice(self.num.coeffs());
        let mut y = vec![0.0; u.len()];
        for k in 0..u.len() {
            let mut acc = 0.0;
            for (i, bi) in b.iter().enumerate() {
                if k >= i {
                    acc += bi * u[k - i];
                }
            }
            for (i, ai) in a.iter().enumerate().skip(1) {
                if k >= i {
                    acc -= ai * y[k - i];
                }
            }
            y[k] = acc / a[0];
        }
        y
    }

    /// Unit step response on `n` samples.
    pub fn step(&self, n: usize) -> Vec<f64> {
        self.simulate(&vec![1.0; n])
    }

    /// Frequencies from `1e-4 pi/T` to the Nyquist frequency `pi/T`, logarithmically spaced.
    pub fn grid(&self, points: usize) -> Vec<f64> {
        let wn = core::f64::consts::PI / self.ts;
        crate::freq::logspace(wn * 1e-4, wn, points.max(2))
    }
}

/// Margins of a discrete loop `L(z)` under unity negative feedback, from its frequency response on the unit
/// circle (`w` up to the Nyquist frequency `pi/T`), crossings found on a dense grid (4000 points) and refined
/// by bisection; closed-loop stability from the poles of `L/(1+L)`.
///
/// The margins are the continuous ones' type, [`Margins`] (issue 14: continuous and discrete results share
/// their types), read for the unit circle: `method` is `"sampled"`; the phase crossovers are all listed
/// (`phase_crossover_bound_rad_s` is the Nyquist frequency `pi/T`, beyond which the response repeats, so
/// `max_gain_beyond_bound` is `None`); in `nyquist` the "right half-plane" is the outside of the unit circle
/// and the "imaginary axis" the unit circle (as frequencies `arg z / T`), `P` and `Z` are counted from the
/// poles of `L` and of `L/(1+L)`, and the encirclements are `N = Z - P` (the argument principle).
#[derive(Clone, Debug, Serialize)]
pub struct DiscreteMargins {
    /// The margins, crossings and stability verdict (serialised flat, as the continuous ones).
    #[serde(flatten)]
    pub margins: Margins,
    /// The sample time `T` (s).
    pub ts: f64,
}

/// Poles of `den` outside the unit circle (`|z| > 1 + 1e-12`) and those on it as frequencies `arg z / T >= 0`.
fn outside_and_on_circle(den: &Poly, ts: f64) -> Result<(i64, Vec<f64>)> {
    let p = den.roots()?;
    let outside = p.iter().filter(|z| z.norm() > 1.0 + 1e-12).count() as i64;
    let on: Vec<f64> = p
        .iter()
        .filter(|z| (z.norm() - 1.0).abs() <= 1e-12 && z.im >= 0.0)
        .map(|z| z.arg() / ts)
        .collect();
    Ok((outside, on))
}

/// See [`DiscreteMargins`].
pub fn discrete_margins(l: &DiscreteTf) -> Result<DiscreteMargins> {
    let w = l.grid(4000);
    let pi = core::f64::consts::PI;
    let (gw, pw) = crate::freq::crossings_on_grid(&|x| l.eval_w(x), &w);
    let gains: Vec<(f64, f64)> = gw
        .into_iter()
        .map(|wc| {
            let mut pm = l.eval_w(wc).arg().to_degrees() + 180.0;
            pm -= 360.0 * ((pm + 180.0) / 360.0).floor();
            (wc, pm)
        })
        .collect();
    let mut phases: Vec<(f64, f64)> = pw
        .into_iter()
        .map(|wp| (wp, 1.0 / l.eval_w(wp).norm()))
        .collect();
    // At the Nyquist frequency the response is real: a crossing there if it is negative.
    let hn = l.eval_w(pi / l.ts);
    if hn.re < 0.0
        && hn.im.abs() <= 1e-9 * hn.norm()
        && !phases.iter().any(|p| (p.0 - pi / l.ts).abs() < 1e-9 * p.0)
    {
        phases.push((pi / l.ts, 1.0 / hn.norm()));
    }
    let cl_den = &l.den + &l.num;
    let cl = DiscreteTf::new(l.num.clone(), cl_den, l.ts)?;
    let stable = cl.stability()?.stable;
    let gm = phases
        .iter()
        .filter(|p| p.1.is_finite())
        .min_by(|a, b| a.1.ln().abs().total_cmp(&b.1.ln().abs()))
        .copied();
    let pm = gains
        .iter()
        .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .copied();
    // the delay margin of one crossover: the phase margin taken in [0, 360) deg over its frequency
    let crossing_dm = |w: f64, p: f64| (if p < 0.0 { p + 360.0 } else { p }).to_radians() / w;
    let dm = if gains.is_empty() {
        None
    } else if !stable {
        Some(0.0)
    } else {
        gains
            .iter()
            .map(|&(w, p)| crossing_dm(w, p))
            .reduce(f64::min)
    };
    let (p_out, p_on) = outside_and_on_circle(&l.den, l.ts)?;
    let (z_out, _) = outside_and_on_circle(&cl.den, l.ts)?;
    let margins = Margins {
        gain_margin: gm.map(|p| p.1),
        gain_margin_db: gm.map(|p| 20.0 * p.1.log10()),
        phase_crossover_rad_s: gm.map(|p| p.0),
        phase_margin_deg: pm.map(|p| p.1),
        gain_crossover_rad_s: pm.map(|p| p.0),
        delay_margin_s: dm,
        closed_loop_stable: stable,
        crossings: Crossings {
            gain: gains
                .iter()
                .map(|&(w, p)| GainCrossing {
                    w_rad_s: w,
                    phase_margin_deg: p,
                    delay_margin_s: crossing_dm(w, p),
                })
                .collect(),
            phase: phases
                .iter()
                .map(|&(w, g)| PhaseCrossing {
                    w_rad_s: w,
                    gain_margin: g,
                })
                .collect(),
        },
        phase_crossover_bound_rad_s: Some(pi / l.ts),
        max_gain_beyond_bound: None,
        nyquist: NyquistStability {
            open_loop_rhp_poles: p_out,
            open_loop_imaginary_poles_rad_s: p_on,
            encirclements_cw: z_out - p_out,
            closed_loop_rhp_poles: Some(z_out),
            stable,
            reason: None,
        },
        method: "sampled",
        warnings: Vec::new(),
    };
    Ok(DiscreteMargins { margins, ts: l.ts })
}

#[cfg(test)]
#[path = "analysis_tests.rs"]
mod tests;
