//! Pole placement on a Padé model and its sweep over the pole frequency (seed 000).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::poly::Poly;
use crate::tf::Tf;

/// Closed-loop pole patterns for pole placement (seed 000 eqs. 2–3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// All poles at `-wp`: `(s + wp)^n`.
    Multiple,
    /// Butterworth: `prod (s^2 + 2 cos(theta_k) wp s + wp^2)`, `theta_k = (2k-1) pi/(2n)` (for n = 4:
    /// `a = 2 cos(3 pi/8), 2 cos(pi/8)` as in seed 000 eq. 3).
    Butterworth,
    /// Bessel: the reverse Bessel polynomial `theta_n`, scaled so that its constant term is `wp^n` (the
    /// poles' geometric mean is `wp`, as for the other patterns): `theta_n(s) = sum_k (2n-k)!/(2^(n-k) k!
    /// (n-k)!) s^k`, e.g. `theta_4 = s^4 + 10 s^3 + 45 s^2 + 105 s + 105`.
    Bessel,
    /// The ITAE standard forms (Graham & Lathrop, Trans. AIEE 72, 1953), orders 1–6, e.g. for n = 4
    /// `s^4 + 2.1 wp s^3 + 3.4 wp^2 s^2 + 2.7 wp^3 s + wp^4`.
    Itae,
}

impl Placement {
    /// The monic target polynomial of degree `n` (even for Butterworth) at `wp` rad/s.
    pub fn polynomial(self, n: usize, wp: f64) -> Result<Poly> {
        match self {
            Placement::Multiple => Ok(Poly::new([1.0, wp]).pow(n as u32)),
            Placement::Bessel => {
                if n == 0 || n > 20 {
                    return Err(Error::Unsupported(format!(
                        "Bessel placement of order {n} (1 to 20)"
                    )));
                }
                // coefficients of s^k, k = 0..n, by the recurrence a_k = a_{k-1} 2 (n-k+1)/(k (2n-k+1))
                // from a_0 = (2n)!/(2^n n!)
                let mut a = vec![0.0; n + 1];
                a[0] = (1..=n).map(|j| (n + j) as f64 / 2.0).product::<f64>();
                for k in 1..=n {
                    a[k] =
                        a[k - 1] * 2.0 * (n - k + 1) as f64 / (k as f64 * (2 * n - k + 1) as f64);
                }
                // s -> s c / wp with c = a_0^(1/n): the constant term becomes wp^n after making it monic
                let c = a[0].powf(1.0 / n as f64);
                let desc: Vec<f64> = (0..=n)
                    .rev()
                    .map(|k| a[k] * (wp / c).powi((n - k) as i32))
                    .collect();
                Ok(Poly::new(desc))
            }
            Placement::Itae => {
                let c: &[f64] = match n {
                    1 => &[1.0, 1.0],
                    2 => &[1.0, 1.4, 1.0],
                    3 => &[1.0, 1.75, 2.15, 1.0],
                    4 => &[1.0, 2.1, 3.4, 2.7, 1.0],
                    5 => &[1.0, 2.8, 5.0, 5.5, 3.4, 1.0],
                    6 => &[1.0, 3.25, 6.60, 8.60, 7.45, 3.95, 1.0],
                    _ => {
                        return Err(Error::Unsupported(format!(
                            "the ITAE standard forms are tabulated for orders 1 to 6, not {n}"
                        )));
                    }
                };
                Ok(Poly::new(
                    c.iter()
                        .enumerate()
                        .map(|(k, x)| x * wp.powi(k as i32))
                        .collect::<Vec<_>>(),
                ))
            }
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

/// The second-order Butterworth low-pass `wf^2/(s^2 + sqrt(2) wf s + wf^2)`, `wf = 2 pi hz` (seed 000 §3
/// puts a 160 Hz one in series with the controller; the seed gives no damping, Butterworth is assumed).
pub fn lowpass2(hz: f64) -> Result<Tf> {
    if !(hz > 0.0 && hz.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the filter frequency must be positive, got {hz}"
        )));
    }
    let wf = 2.0 * core::f64::consts::PI * hz;
    Tf::rational(
        Poly::constant(wf * wf),
        Poly::new([1.0, core::f64::consts::SQRT_2 * wf, wf * wf]),
    )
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

/// What a pole-placement design says about its controller (serialised as its sentence).
#[derive(Clone, Debug, PartialEq)]
pub enum PlacementWarning {
    /// `tau_d < 0`: the derivative term `Kd s/(tau_d s + 1)` has its pole at `s = -1/tau_d > 0`.
    NegativeFilter {
        /// The derivative-filter constant (s).
        tau_d: f64,
    },
    /// Controller poles in the right half-plane (a controller of any order; for the PID case see
    /// [`PlacementWarning::NegativeFilter`]).
    UnstableController {
        /// Their real parts (1/s).
        poles: Vec<f64>,
    },
}

impl core::fmt::Display for PlacementWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let rate = |x: f64| {
            if x.abs() >= 1e4 || x.abs() < 1e-2 {
                format!("{x:.3e}")
            } else {
                format!("{x:.4}")
            }
        };
        match self {
            PlacementWarning::NegativeFilter { tau_d } => write!(
                f,
                "the derivative-filter constant tau_d = {} s is negative: Kd s/(tau_d s + 1) has its pole at s = +{} 1/s, an unstable controller: with a saturating actuator the loop opens and that mode runs away; choose a pole frequency where tau_d > 0 (the pole-placement sweep shows the range)",
                rate(*tau_d),
                rate(-1.0 / tau_d)
            ),
            PlacementWarning::UnstableController { poles } => write!(
                f,
                "the controller has poles in the right half-plane (Re s = +{} 1/s): an unstable controller; with a saturating actuator the loop opens and that mode runs away",
                poles
                    .iter()
                    .map(|p| rate(*p))
                    .collect::<Vec<_>>()
                    .join(", +")
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(PlacementWarning);

/// Pole placement on a Padé model: the plant's delay replaced by its `[n/n]` approximant, the controller
/// with an integrator and the model's order `m` solves `Dg Dc + Ng Nc = target` (degree `2m`, monic),
/// a square linear system. For `m = 2` (the seed's case, `C = (n2 s^2 + n1 s + n0)/(d2 s^2 + d1 s)`) the
/// gains are `Ki = n0/d1`, `Kp = (n1 d1 - n0 d2)/d1^2`, `Kd = (n2 d1^2 - n1 d1 d2 + n0 d2^2)/d1^3`,
/// `tau_d = d2/d1` — seed 000 eq. (5), whose `Kd` line lacks the parentheses around the numerator (derived
/// here from `C = Kp + Ki/s + Kd s/(tau_d s + 1)`).
///
/// ```
/// use seigyo::{Poly, approx::pade_delay, pid::{Placement, pole_placement}};
/// // Seed 000: G = 0.4 e^{-0.008 s} with the [2/2] Padé model, all four closed-loop poles at -wp,
/// // wp = 2 pi 20 rad/s. Independent check: with the Padé model built here, Dg Dc + Ng Nc must be
/// // proportional to (s + wp)^4.
/// let wp = 2.0 * std::f64::consts::PI * 20.0;
/// let d = pole_placement(&"0.4*exp(-0.008*s)".parse()?, Placement::Multiple, wp, 2)?;
/// let (pn, pd) = pade_delay(0.008, 2, 2)?;
/// let p = &(&pd * &Poly::new(d.den.clone())) + &(&pn.scale(0.4) * &Poly::new(d.num.clone()));
/// let want = Poly::new([1.0, wp]).pow(4);
/// let k = p.leading();
/// assert!(p.coeffs().iter().zip(want.coeffs()).all(|(a, b)| (a / k - b).abs() <= 1e-9 * b.abs()));
/// assert!(d.kp.is_some() && d.tau_d.is_some()); // the second-order case has the PID gains
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn pole_placement(
    g: &Tf,
    placement: Placement,
    wp: f64,
    pade_order: usize,
) -> Result<PolePlacement> {
    let (ng, dg) = pade_model(g, pade_order)?;
    place_pattern(&ng, &dg, placement, wp, pade_order)
}

/// The placement `placement` at `wp` (rad/s) on the Padé model `Ng/Dg` (made once by a sweep).
fn place_pattern(
    ng: &Poly,
    dg: &Poly,
    placement: Placement,
    wp: f64,
    pade_order: usize,
) -> Result<PolePlacement> {
    if !(wp > 0.0 && wp.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "the pole frequency must be positive, got {wp}"
        )));
    }
    let target = placement.polynomial(2 * dg.degree(), wp)?;
    place(ng, dg, &target, pade_order)
}

/// The plant's Padé model `Ng/Dg` for pole placement.
fn pade_model(g: &Tf, pade_order: usize) -> Result<(Poly, Poly)> {
    let model = crate::approx::pade(g, pade_order, None)?.model;
    let (ng, dg) = match (model.num().as_poly(), model.den().as_poly()) {
        (Some(n), Some(d)) => (n, d),
        _ => return Err(Error::Numerical("Padé model is not rational".into())),
    };
    if dg.degree() == 0 || ng.degree() > dg.degree() {
        return Err(Error::Unsupported(
            "pole placement needs a proper plant model of order >= 1".into(),
        ));
    }
    Ok((ng, dg))
}

/// Pole placement at given closed-loop poles (complex ones with their conjugates); their number must be
/// twice the Padé model's order.
pub fn pole_placement_at(
    g: &Tf,
    poles: &[crate::linalg::C64],
    pade_order: usize,
) -> Result<PolePlacement> {
    let (ng, dg) = pade_model(g, pade_order)?;
    if poles.len() != 2 * dg.degree() {
        return Err(Error::InvalidInput(format!(
            "the Padé({pade_order}) model of order {} needs {} closed-loop poles, got {}",
            dg.degree(),
            2 * dg.degree(),
            poles.len()
        )));
    }
    for p in poles {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(Error::InvalidInput(format!("the pole {p} is not finite")));
        }
        if p.im != 0.0
            && !poles
                .iter()
                .any(|q| (q - p.conj()).norm() <= 1e-12 * p.norm())
        {
            return Err(Error::InvalidInput(format!(
                "the pole {p} needs its conjugate for a real controller"
            )));
        }
    }
    let target = Poly::from_roots(poles, 1.0);
    place(&ng, &dg, &target, pade_order)
}

/// Solves `Dg Dc + Ng Nc = target` for the controller with an integrator.
fn place(ng: &Poly, dg: &Poly, target: &Poly, pade_order: usize) -> Result<PolePlacement> {
    let m = dg.degree();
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
            "the placement equations are singular to working precision (a root shared by the Padé model's \
             numerator and denominator makes them singular; so do coefficients spanning too many decades)"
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
    /// Where the gains change sign and the admissible intervals.
    #[serde(flatten)]
    pub limits: SweepLimits,
}

/// The limits of a pole-placement sweep: where the gains change sign, where they pass through infinity,
/// and where all four are positive (seed 000 §3.2).
#[derive(Clone, Debug, Default)]
pub struct SweepLimits {
    /// Frequencies (Hz) where each gain crosses zero, refined by bisection: `[kp, ki, kd, tau_d]`.
    pub sign_changes_hz: [Vec<f64>; 4],
    /// Frequencies (Hz) where the gains pass through infinity (`d1 = 0`: the controller's second pole at
    /// the origin), refined by bisection.
    pub asymptote_hz: Vec<f64>,
    /// Intervals `[lo, hi]` (Hz) where all four are positive.
    pub admissible_hz: Vec<[f64; 2]>,
}

impl Serialize for SweepLimits {
    /// `{"sign_changes_hz": {"kp": [..], "ki": [..], "kd": [..], "tau_d": [..]}, "asymptote_hz": [..],
    /// "admissible_hz": [[lo, hi], ..]}`.
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        #[derive(Serialize)]
        struct Signs<'a> {
            kp: &'a [f64],
            ki: &'a [f64],
            kd: &'a [f64],
            tau_d: &'a [f64],
        }
        let c = &self.sign_changes_hz;
        let mut st = s.serialize_struct("SweepLimits", 3)?;
        st.serialize_field(
            "sign_changes_hz",
            &Signs {
                kp: &c[0],
                ki: &c[1],
                kd: &c[2],
                tau_d: &c[3],
            },
        )?;
        st.serialize_field("asymptote_hz", &self.asymptote_hz)?;
        st.serialize_field("admissible_hz", &self.admissible_hz)?;
        st.end()
    }
}

/// Sweeps [`pole_placement`] (second-order controller) from `f_lo` to `f_hi` Hz in steps of `df`, with every
/// design's closed-loop verdict with the exact delay (Nyquist), the optional `filter` in series (seed 000's
/// 160 Hz low-pass; it is not part of the design). Every sign change and asymptote is located by bisection
/// on the design itself, not to the grid's resolution.
pub fn pole_placement_sweep(
    g: &Tf,
    placement: Placement,
    (f_lo, f_hi, df): (f64, f64, f64),
    pade_order: usize,
    filter: Option<&Tf>,
) -> Result<PoleSweep> {
    sweep(g, placement, f_lo, f_hi, df, pade_order, true, filter)
}

/// The limits of a sweep (sign changes, asymptotes, admissible intervals) for one delay.
#[derive(Clone, Debug, Serialize)]
pub struct DelayLimits {
    /// The plant's delay (s).
    pub delay_s: f64,
    /// The sweep's limits at that delay.
    #[serde(flatten)]
    pub limits: SweepLimits,
}

/// How the sweep's limits move with the plant's delay (seed 000 Fig. 8): the plant's delay replaced by each
/// of `delays`, the sweep's sign changes, asymptotes and admissible intervals (no stability verdicts).
/// For a static plant `K e^{-tau s}` every limit is `c/tau` (the design depends on `wp tau` only).
pub fn pole_placement_delay_sweep(
    g: &Tf,
    placement: Placement,
    f_lo: f64,
    f_hi: f64,
    df: f64,
    pade_order: usize,
    delays: &[f64],
) -> Result<Vec<DelayLimits>> {
    let (n, d, _) = g.as_rational_delay().ok_or_else(|| {
        Error::Unsupported(format!(
            "the delay sweep replaces the plant's one delay; {g} is not rational times one delay"
        ))
    })?;
    delays
        .iter()
        .map(|&tau| {
            crate::cancel::check()?;
            if !(tau > 0.0 && tau.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "the swept delays must be positive, got {tau}"
                )));
            }
            let gt = Tf::with_delay(n.clone(), d.clone(), tau)?;
            let sw = sweep(&gt, placement, f_lo, f_hi, df, pade_order, false, None)?;
            Ok(DelayLimits {
                delay_s: tau,
                limits: sw.limits,
            })
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    g: &Tf,
    placement: Placement,
    f_lo: f64,
    f_hi: f64,
    df: f64,
    pade_order: usize,
    with_stability: bool,
    filter: Option<&Tf>,
) -> Result<PoleSweep> {
    if !(f_lo > 0.0 && f_hi > f_lo && df > 0.0 && ((f_hi - f_lo) / df) < 1e6) {
        return Err(Error::InvalidInput(format!(
            "the sweep needs 0 < from < to and a step > 0 (at most 1e6 points), got {f_lo}, {f_hi}, {df}"
        )));
    }
    let two_pi = 2.0 * core::f64::consts::PI;
    let n = ((f_hi - f_lo) / df).round() as usize + 1;
    // the Padé model is the same at every frequency: made once
    let (ng, dg) = pade_model(g, pade_order)?;
    let design = |hz: f64| -> Result<[f64; 5]> {
        let d = place_pattern(&ng, &dg, placement, two_pi * hz, pade_order)?;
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
        limits: SweepLimits::default(),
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
        crate::cancel::check()?;
        let hz = f_lo + df * i as f64;
        let d = design(hz)?;
        // The designed controller (Kp + Ki/s + Kd s/(tau_d s + 1) over s (tau_d s + 1)) around the exact plant.
        let stable = if with_stability {
            let cz = Tf::rational(
                Poly::new([d[0] * d[3] + d[2], d[0] + d[1] * d[3], d[1]]),
                Poly::new([d[3], 1.0, 0.0]),
            )?;
            let l = match filter {
                Some(f) => cz.mul(f)?.mul(g)?,
                None => cz.mul(g)?,
            };
            crate::freq::nyquist_stability(&l)
                .map(|r| r.stable)
                .unwrap_or(false)
        } else {
            false
        };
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
                out.limits.asymptote_hz.push(a);
                last_event = last_event.max(a);
            }
            for k in 0..4 {
                if (pd[k] > 0.0) != (d[k] > 0.0) {
                    // a sign change through infinity is the asymptote, not a zero
                    let z = refine(k, ph, hz)?;
                    let through_infinity = asym
                        && out
                            .limits
                            .asymptote_hz
                            .last()
                            .map(|a| (a - z).abs() < 1e-6 * z)
                            .unwrap_or(false);
                    if !through_infinity {
                        out.limits.sign_changes_hz[k].push(z);
                    }
                    last_event = last_event.max(z);
                }
            }
        }
        let all_pos = d[..4].iter().all(|x| *x > 0.0);
        match (all_pos, open_lo) {
            (true, None) => open_lo = Some(if i == 0 { hz } else { last_event }),
            (false, Some(lo)) => {
                out.limits.admissible_hz.push([lo, last_event]);
                open_lo = None;
            }
            _ => {}
        }
        prev = Some((hz, d));
    }
    if let Some(lo) = open_lo {
        out.limits.admissible_hz.push([lo, f_hi]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
