//! Discretization: `c2d` and `d2c` for transfer functions and state space.
//!
//! Methods (names as in MATLAB/python-control): zero-order hold, first-order (triangle) hold, impulse
//! invariant, forward and backward Euler, Tustin, Tustin prewarped at a frequency, matched pole–zero.
//! Delays: whole samples exactly (`z^-d`); a fractional part exactly under zero-order hold (the modified
//! z-transform: Åström & Wittenmark, *Computer-Controlled Systems*, 3rd ed., §2.3), and under the other
//! methods by a first-order Thiran all-pass or by rounding to whole samples (said in the result).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::freq::{Crossings, GainCrossing, Margins, NyquistStability, PhaseCrossing};
use crate::linalg::{self, C64, Mat};
use crate::poly::Poly;
use crate::ss::StateSpace;
use crate::tf::Tf;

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

/// A discretization method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Zero-order hold.
    Zoh,
    /// First-order (triangle, non-causal) hold.
    Foh,
    /// Impulse invariance scaled by the sample time: `h_d[k] = T h(kT)`.
    Impulse,
    /// Forward Euler, `s = (z - 1)/T`.
    Forward,
    /// Backward Euler (backward difference), `s = (z - 1)/(T z)`.
    Backward,
    /// Tustin (bilinear), `s = (2/T)(z - 1)/(z + 1)`.
    Tustin,
    /// Tustin prewarped at `w` rad/s: `s = (w / tan(w T/2)) (z - 1)/(z + 1)`.
    Prewarp(f64),
    /// Matched pole–zero: `z = e^{sT}` for poles and finite zeros, DC gain matched.
    Matched,
}

impl Method {
    /// Parses `zoh|foh|impulse|forward|backward|tustin|prewarp|matched` (prewarp needs its frequency).
    pub fn parse(name: &str, prewarp_rad_s: Option<f64>) -> Result<Method> {
        Ok(match name {
            "zoh" => Method::Zoh,
            "foh" => Method::Foh,
            "impulse" => Method::Impulse,
            "forward" | "euler" => Method::Forward,
            "backward" => Method::Backward,
            "tustin" | "bilinear" => Method::Tustin,
            "matched" => Method::Matched,
            "prewarp" => match prewarp_rad_s {
                Some(w) if w.is_finite() && w > 0.0 => Method::Prewarp(w),
                Some(w) => {
                    return Err(Error::InvalidInput(format!(
                        "the prewarp frequency must be positive, got {w}"
                    )));
                }
                None => {
                    return Err(Error::InvalidInput(
                        "the prewarp method needs its frequency (rad/s)".into(),
                    ));
                }
            },
            other => {
                return Err(Error::InvalidInput(format!(
                    "unknown method '{other}' (zoh, foh, impulse, forward, backward, tustin, prewarp, matched)"
                )));
            }
        })
    }

    /// The bilinear map `s = (a z + b)/(c z + d)` of the substitution methods.
    fn mobius(self, ts: f64) -> Option<[f64; 4]> {
        match self {
            Method::Forward => Some([1.0 / ts, -1.0 / ts, 0.0, 1.0]),
            Method::Backward => Some([1.0 / ts, -1.0 / ts, 1.0, 0.0]),
            Method::Tustin => Some([2.0 / ts, -2.0 / ts, 1.0, 1.0]),
            Method::Prewarp(w) => {
                let k = w / (w * ts / 2.0).tan();
                Some([k, -k, 1.0, 1.0])
            }
            _ => None,
        }
    }

    /// `alpha` of the generalized bilinear transform and the effective sample time.
    fn gbt(self, ts: f64) -> Option<(f64, f64)> {
        match self {
            Method::Forward => Some((0.0, ts)),
            Method::Backward => Some((1.0, ts)),
            Method::Tustin => Some((0.5, ts)),
            Method::Prewarp(w) => Some((0.5, 2.0 * (w * ts / 2.0).tan() / w)),
            _ => None,
        }
    }
}

/// Refuses a prewarp frequency at or above the Nyquist frequency `pi/T`: the map
/// `s = (w / tan(w T/2)) (z - 1)/(z + 1)` has `tan(w T/2) <= 0` or infinite there, which folds the left
/// half-plane outside the unit circle (`1/(s+1)` at `w = 1.01 pi/T` gave a pole at `z = 1.0005`).
pub fn check_prewarp(method: Method, ts: f64) -> Result<()> {
    if let Method::Prewarp(w) = method {
        let nyq = core::f64::consts::PI / ts;
        if !(w.is_finite() && w > 0.0 && w < nyq) {
            return Err(Error::InvalidInput(format!(
                "the prewarp frequency must be positive and below the Nyquist frequency pi/Ts = {} rad/s, got {w}",
                crate::poly::fmt_num(nyq)
            )));
        }
    }
    Ok(())
}

/// How a fractional part of a delay is handled by methods other than zero-order hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FractionalDelay {
    /// A first-order Thiran all-pass `(a + z^-1)/(1 + a z^-1)`, `a = (1 - D)/(1 + D)` (Thiran 1971).
    #[default]
    Thiran,
    /// Rounded to the nearest whole number of samples.
    Round,
}

/// Scalings of `B` and `C` in the state-space Tustin (and Euler, prewarp) transform. All give the same
/// transfer function; they differ in the state coordinates.
///
/// Which convention each tool uses: MATLAB's `c2d` documents for Tustin the discrete state
/// `w[k] = x[k] - (T/2)(A x[k] + B u[k])` (MathWorks, "Continuous-Discrete Conversion Methods", Tustin
/// approximation); with the trapezoidal rule `x[k+1] = x[k] + (T/2)(A x[k] + B u[k] + A x[k+1] + B u[k+1])`
/// this gives `A_d = (I - T A/2)^-1 (I + T A/2)`, `B_d = T (I - T A/2)^-1 B`, `C_d = C (I - T A/2)^-1`,
/// `D_d = D + (T/2) C (I - T A/2)^-1 B`: the [`ScaledB`](Self::ScaledB) form (prewarp: `T` replaced by
/// `2 tan(w T/2)/w`). scipy's `cont2discrete(..., 'bilinear'/'gbt')` and python-control use the same form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BilinearScaling {
    /// `B_d = (I - a T A)^-1 T B`, `C_d = C (I - a T A)^-1`: MATLAB `c2d` (Tustin, prewarp), scipy
    /// `cont2discrete`, python-control. The default.
    #[default]
    ScaledB,
    /// `B_d = sqrt(T) (I - a T A)^-1 B`, `C_d = sqrt(T) C (I - a T A)^-1`: the balanced form of the bilinear
    /// transform (SLICOT `AB04MD` with `alpha = 1`, `beta = 2/T`, used by GNU Octave's control package); not
    /// MATLAB's.
    Symmetric,
    /// `B_d = (I - a T A)^-1 B`, `C_d = T C (I - a T A)^-1`.
    ScaledC,
}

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
    /// Notes.
    pub warnings: Vec<String>,
}

fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

fn inv(m: &Mat<f64>) -> Result<Mat<f64>> {
    let n = m.nrows();
    let mut out = Mat::zeros(n, n);
    for j in 0..n {
        let e: Vec<f64> = (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
        let col = linalg::solve(m.as_ref(), &e, 1e-14)?;
        for i in 0..n {
            out[(i, j)] = col[i];
        }
    }
    Ok(out)
}

/// The blocks of `expm([[A T, B T, 0], [0, 0, I], [0, 0, 0]])`: `Phi = e^{AT}`, `G0 = int_0^T e^{As} ds B`,
/// `G1 = (1/T) int_0^T e^{A(T-s)} B s ds` (scipy's `ms13`).
fn hold_blocks(a: &Mat<f64>, b: &Mat<f64>, t: f64) -> Result<(Mat<f64>, Mat<f64>, Mat<f64>)> {
    let (n, m) = (a.nrows(), b.ncols());
    let dim = n + 2 * m;
    let mut em = Mat::<f64>::zeros(dim, dim);
    for i in 0..n {
        for j in 0..n {
            em[(i, j)] = a[(i, j)] * t;
        }
        for j in 0..m {
            em[(i, n + j)] = b[(i, j)] * t;
        }
    }
    for j in 0..m {
        em[(n + j, n + m + j)] = 1.0;
    }
    let e = linalg::expm(em.as_ref())?;
    let phi = Mat::from_fn(n, n, |i, j| e[(i, j)]);
    let g0 = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
    let g1 = Mat::from_fn(n, m, |i, j| e[(i, n + m + j)]);
    Ok((phi, g0, g1))
}

/// `c2d` of a delay-free state-space model.
pub fn c2d_ss(
    sys: &StateSpace,
    ts: f64,
    method: Method,
    scaling: BilinearScaling,
) -> Result<StateSpace> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(Error::InvalidInput(format!(
            "the sample time must be positive, got {ts}"
        )));
    }
    check_prewarp(method, ts)?;
    let (a, b, c, d) = (sys.a_mat(), sys.b_mat(), sys.c_mat(), sys.d_mat());
    let n = a.nrows();
    match method {
        Method::Zoh => {
            let (phi, g0, _) = hold_blocks(a, b, ts)?;
            StateSpace::from_mats(phi, g0, c.clone(), d.clone())
        }
        Method::Foh => {
            let (phi, g0, g1) = hold_blocks(a, b, ts)?;
            let bd = &g0 - &g1 + &phi * &g1;
            let dd = d + c * &g1;
            StateSpace::from_mats(phi, bd, c.clone(), dd)
        }
        Method::Impulse => {
            let (phi, _, _) = hold_blocks(a, b, ts)?;
            let bd = (&phi * b) * ts;
            let dd = d + (c * b) * ts;
            StateSpace::from_mats(phi, bd, c.clone(), dd)
        }
        Method::Matched => Err(Error::Unsupported(
            "matched pole-zero needs a SISO transfer function (use c2d on the transfer function)"
                .into(),
        )),
        m => {
            let (alpha, t) = m.gbt(ts).ok_or_else(|| Error::Numerical("method".into()))?;
            let ima = &eye(n) - &(a * (alpha * t));
            let imai = inv(&ima).map_err(|_| {
                Error::Unsupported(format!(
                    "I - {alpha} T A is singular: a pole at s = 1/({alpha} T) maps to infinity"
                ))
            })?;
            let ad = &imai * &(&eye(n) + &(a * ((1.0 - alpha) * t)));
            let bd0 = &imai * b; // (I - a T A)^-1 B
            let cd0 = c * &imai;
            let dd = d + &(c * &bd0) * (alpha * t);
            let (bd, cd) = match scaling {
                BilinearScaling::ScaledB => (&bd0 * t, cd0),
                BilinearScaling::Symmetric => (&bd0 * t.sqrt(), &cd0 * t.sqrt()),
                BilinearScaling::ScaledC => (bd0, &cd0 * t),
            };
            StateSpace::from_mats(ad, bd, cd, dd)
        }
    }
}

/// `d2c` of a state-space model: zero-order hold by the matrix logarithm of `[[Phi, Gamma], [0, I]]`, and
/// the generalized bilinear methods (forward, backward, Tustin, prewarp) by inverting their formulas (the
/// default `ScaledB` scaling of [`c2d_ss`]).
pub fn d2c_ss(sys: &StateSpace, ts: f64, method: Method) -> Result<StateSpace> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(Error::InvalidInput(format!(
            "the sample time must be positive, got {ts}"
        )));
    }
    check_prewarp(method, ts)?;
    let (a, b, c, d) = (sys.a_mat(), sys.b_mat(), sys.c_mat(), sys.d_mat());
    let (n, m) = (a.nrows(), b.ncols());
    match method {
        Method::Foh | Method::Impulse => {
            // A = log(Phi)/T; then B from the hold's linear map of B (blocks of expm with B = I).
            let ac = &linalg::logm(a.as_ref())? * (1.0 / ts);
            let (phi, f0, f1) = hold_blocks(&ac, &eye(n), ts)?;
            let (bc, dc) = if method == Method::Foh {
                // Bd = (F0 - F1 + Phi F1) B, Dd = D + C F1 B
                let mmap = &(&f0 - &f1) + &(&phi * &f1);
                let bc = &inv(&mmap)? * b;
                let dc = d - &(&(c * &f1) * &bc);
                (bc, dc)
            } else {
                // Bd = Phi B T, Dd = D + C B T
                let bc = &(&inv(&phi)? * b) * (1.0 / ts);
                let dc = d - &(&(c * &bc) * ts);
                (bc, dc)
            };
            StateSpace::from_mats(ac, bc, c.clone(), dc)
        }
        Method::Zoh => {
            let big = Mat::from_fn(n + m, n + m, |i, j| {
                if i < n && j < n {
                    a[(i, j)]
                } else if i < n {
                    b[(i, j - n)]
                } else if i == j {
                    1.0
                } else {
                    0.0
                }
            });
            let l = linalg::logm(big.as_ref())?;
            let ac = Mat::from_fn(n, n, |i, j| l[(i, j)] / ts);
            let bc = Mat::from_fn(n, m, |i, j| l[(i, n + j)] / ts);
            StateSpace::from_mats(ac, bc, c.clone(), d.clone())
        }
        meth => {
            let (alpha, t) = meth.gbt(ts).ok_or_else(|| {
                Error::Unsupported(format!("d2c by {meth:?} is not available for state space; use zoh, tustin, prewarp, forward or backward"))
            })?;
            // Ad = (I - aTA)^-1 (I + (1-a)TA)  =>  A = (Ad - I) / (T (I + a (Ad - I)))  written as
            // A = (1/T) (I + a (Ad - I))^-1 (Ad - I); then (I - aTA)^-1 = I + a (Ad - I).
            let adm = a - &eye(n);
            let w = &eye(n) + &(&adm * alpha);
            let wi = inv(&w)
                .map_err(|_| Error::Unsupported("d2c: I + alpha (Ad - I) is singular".into()))?;
            let ac = &(&wi * &adm) * (1.0 / t);
            // Bd = W T B  =>  B = W^-1 Bd / T ;  Cd = C W  =>  C = Cd W^-1 ;  Dd = D + a C W T B = D + a C Bd
            let bc = &(&wi * b) * (1.0 / t);
            let cc = c * &wi;
            let dc = d - &(&(&cc * b) * alpha);
            StateSpace::from_mats(ac, bc, cc, dc)
        }
    }
}

/// `sum_k p_k (a z + b)^k (c z + d)^(deg - k)`: a polynomial under the Möbius substitution.
fn substitute(p: &Poly, deg: usize, m: [f64; 4]) -> Poly {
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
                warnings.push("impulse invariance of a direct feedthrough D: D is kept as the impulse's weight at k = 0".into());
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
        warnings.push(
            "the branches' denominators differ: H(z) is their plain sum (not reduced)".into(),
        );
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
fn matched(n: &Poly, d: &Poly, ts: f64, warnings: &mut Vec<String>) -> Result<(Poly, Poly)> {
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
        warnings.push(format!(
            "a pole or zero at s = 0: the gain is matched at {w:.6} rad/s instead of DC"
        ));
        let sign = if (gc / hz).re < 0.0 { -1.0 } else { 1.0 };
        sign * gc.norm() / hz.norm()
    };
    Ok((nz.scale(k), pz))
}

/// `d2c` by matched pole–zero: `s = ln(z)/T` for poles and zeros, the DC gain matched (python-control's
/// `c2d` convention run backwards; zeros at infinity stay there).
fn d2c_matched(h: &DiscreteTf) -> Result<Tf> {
    let map = |z: &C64| -> Result<C64> {
        if z.norm() == 0.0 || (z.im == 0.0 && z.re < 0.0) {
            return Err(Error::Unsupported(format!(
                "d2c matched: the root {z} has no continuous counterpart (z <= 0)"
            )));
        }
        Ok(z.ln() / h.ts)
    };
    let zs: Vec<C64> = h.zeros()?.iter().map(map).collect::<Result<_>>()?;
    let ps: Vec<C64> = h.den.roots()?.iter().map(map).collect::<Result<_>>()?;
    let n = Poly::from_roots(&zs, 1.0);
    let d = Poly::from_roots(&ps, 1.0);
    let k = match (h.dc_gain(), n.eval(0.0), d.eval(0.0)) {
        (Some(g), n0, d0) if n0 != 0.0 && d0 != 0.0 => g * d0 / n0,
        _ => {
            let w = 0.1 * core::f64::consts::PI / h.ts;
            let hz = h.eval_w(w);
            let gc = n.eval_c(C64::new(0.0, w)) / d.eval_c(C64::new(0.0, w));
            let sign = if (hz / gc).re < 0.0 { -1.0 } else { 1.0 };
            sign * hz.norm() / gc.norm()
        }
    };
    Tf::rational(n.scale(k), d)
}

/// `d2c` by zero-order hold: the matrix logarithm of `[[Phi, Gamma], [0, I]]` divided by `T` gives
/// `[[A, B], [0, 0]]` (the inverse of the ZOH's matrix exponential). Poles at `z = 0` (whole-sample delays
/// `z^-d`) become the delay `d T`; other poles on the closed negative real axis have no continuous
/// counterpart and are refused.
fn d2c_zoh(h: &DiscreteTf) -> Result<Tf> {
    let d = h.den.zero_root_multiplicity();
    let den = h.den.deflate_zero_roots(d);
    let (num, d_extra) = {
        // Numerator factors z^j cancel against the delay first.
        let j = h.num.zero_root_multiplicity().min(d);
        (h.num.deflate_zero_roots(j), d - j)
    };
    if num.degree() > den.degree() {
        return Err(Error::Unsupported(
            "d2c: the model without its z^-d delay is not causal".into(),
        ));
    }
    if let Some(g) = d2c_zoh_residues(&num, &den, h.ts)? {
        return Tf::with_delay(g.0, g.1, d_extra as f64 * h.ts);
    }
    let ss = StateSpace::from_polys(&num, &den)?;
    let n = ss.nstates();
    let m = Mat::from_fn(n + 1, n + 1, |i, j| {
        if i < n && j < n {
            ss.a_mat()[(i, j)]
        } else if i < n {
            ss.b_mat()[(i, 0)]
        } else if j == n {
            1.0
        } else {
            0.0
        }
    });
    let l = linalg::logm(m.as_ref())?;
    let a = Mat::from_fn(n, n, |i, j| l[(i, j)] / h.ts);
    let b = Mat::from_fn(n, 1, |i, _| l[(i, n)] / h.ts);
    let cont = StateSpace::from_mats(a, b, ss.c_mat().clone(), ss.d_mat().clone())?;
    let g = cont.to_tf(0, 0)?;
    let delay = d_extra as f64 * h.ts;
    let (gn, gd) = (
        g.num().as_poly().unwrap_or_default(),
        g.den().as_poly().unwrap_or_default(),
    );
    let s = gd.norm_inf().max(gn.norm_inf());
    let clean = |p: Poly| -> Poly {
        Poly::new(
            p.raw()
                .iter()
                .map(|c| if c.abs() <= 1e-12 * s { 0.0 } else { *c })
                .collect::<Vec<_>>(),
        )
    };
    Tf::with_delay(clean(gn), clean(gd), delay)
}

/// `d2c` by zero-order hold for distinct poles, term by term: the zero-order hold of `r/(s - a)` is
/// `r (e^{aT} - 1)/a / (z - e^{aT})` (`(1 - z^-1) Z{r/(s(s - a))}`; `r T/(z - 1)` for `a = 0`), so a pole
/// `p` of `H(z) = D + sum R/(z - p)` maps to `a = ln(p)/T` exactly with `r = R a/(p - 1)`. This avoids the
/// matrix logarithm, whose inverse scaling and squaring lost a pole at `z = 1e-100` (`T = 0.1`: `-679`
/// instead of `ln(1e-100)/0.1 = -2302.585`). Used only when a pole lies within 1e-3 of `z = 0`; `None`
/// otherwise and when poles are repeated (the matrix logarithm handles those).
fn d2c_zoh_residues(num: &Poly, den: &Poly, ts: f64) -> Result<Option<(Poly, Poly)>> {
    let n = den.degree();
    if n == 0 || num.degree() > n {
        return Ok(None);
    }
    let poles = den.roots()?;
    // Only where the matrix logarithm fails (poles near z = 0): for close poles the residues are
    // ill-conditioned (three poles 2 % apart lost 1e-4 in a c2d/d2c round trip), the logarithm is not.
    if poles.iter().all(|p| p.norm() >= 1e-3) {
        return Ok(None);
    }
    for (i, p) in poles.iter().enumerate() {
        if p.im == 0.0 && p.re < 0.0 || p.norm() == 0.0 {
            return Err(Error::Unsupported(format!(
                "d2c zoh: the pole {p} has no continuous counterpart (z <= 0)"
            )));
        }
        for q in &poles[..i] {
            if (p - q).norm() <= 1e-6 * (1.0 + p.norm()) {
                return Ok(None);
            }
        }
    }
    let lead = den.leading();
    let dd = if num.degree() == n {
        num.leading() / lead
    } else {
        0.0
    };
    let rest = num - &den.scale(dd);
    let dden = den.derivative();
    let one = C64::new(1.0, 0.0);
    let mut terms = Vec::with_capacity(n);
    for p in &poles {
        let big_r = rest.eval_c(*p) / dden.eval_c(*p);
        let a = p.ln() / ts;
        let r = if (p - one).norm() <= 1e-12 {
            big_r / ts
        } else {
            big_r * a / (p - one)
        };
        terms.push((a, r));
    }
    // G(s) = D + sum r_i / (s - a_i) over the common denominator prod (s - a_i) (real: conjugate pairs).
    let cpoly_mul = |x: &[C64], root: C64| -> Vec<C64> {
        let mut y = vec![C64::new(0.0, 0.0); x.len() + 1];
        for (k, c) in x.iter().enumerate() {
            y[k] += c;
            y[k + 1] -= c * root;
        }
        y
    };
    let mut gden = vec![one];
    for (a, _) in &terms {
        gden = cpoly_mul(&gden, *a);
    }
    let mut gnum: Vec<C64> = gden.iter().map(|c| c * dd).collect();
    for (i, (_, r)) in terms.iter().enumerate() {
        let mut prod = vec![one];
        for (j, (a, _)) in terms.iter().enumerate() {
            if j != i {
                prod = cpoly_mul(&prod, *a);
            }
        }
        let off = gnum.len() - prod.len();
        for (k, c) in prod.iter().enumerate() {
            gnum[off + k] += c * r;
        }
    }
    let real = |v: &[C64]| -> Result<Poly> {
        let m = v.iter().fold(0.0f64, |m, c| m.max(c.norm()));
        if v.iter().any(|c| c.im.abs() > 1e-8 * m.max(1e-300)) {
            return Err(Error::Numerical(
                "d2c zoh: the continuous model is not real".into(),
            ));
        }
        Ok(Poly::new(v.iter().map(|c| c.re).collect::<Vec<_>>()))
    };
    Ok(Some((real(&gnum)?, real(&gden)?)))
}

/// `d2c` for zero-order hold (matrix logarithm) and for the invertible substitution methods (forward,
/// backward, Tustin, prewarp: the inverse Möbius map `z = (d s - b)/(a - c s)`).
///
/// ```
/// use seigyo::{Poly, discrete::{DiscreteTf, Method, d2c}};
/// // The ZOH image of 1/(s + 1) at T = 0.1 is (1 - a)/(z - a), a = e^{-0.1}; d2c maps it back (pole at
/// // ln(a)/T = -1, DC gain 1).
/// let a = (-0.1f64).exp();
/// let h = DiscreteTf::new(Poly::constant(1.0 - a), Poly::new([1.0, -a]), 0.1)?;
/// let g = d2c(&h, Method::Zoh)?;
/// assert!((g.poles()?[0].re + 1.0).abs() < 1e-12 && (g.dc_gain().unwrap() - 1.0).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn d2c(h: &DiscreteTf, method: Method) -> Result<Tf> {
    check_prewarp(method, h.ts)?;
    if method == Method::Zoh {
        return d2c_zoh(h);
    }
    if method == Method::Foh || method == Method::Impulse {
        let ss = StateSpace::from_polys(&h.num, &h.den)?;
        return d2c_ss(&ss, h.ts, method)?.to_tf(0, 0);
    }
    if method == Method::Matched {
        return d2c_matched(h);
    }
    let m = method.mobius(h.ts).ok_or_else(|| {
        Error::Unsupported(format!("d2c by {method:?} is not available (it is not invertible in closed form); use zoh, tustin, prewarp, forward or backward"))
    })?;
    // s = (a z + b)/(c z + d)  =>  z = (d s - b)/(-c s + a)
    let inv = [m[3], -m[1], -m[2], m[0]];
    let deg = h.num.degree().max(h.den.degree());
    let num = substitute(&h.num, deg, inv);
    let den = substitute(&h.den, deg, inv);
    let k = den.leading();
    let s = den.norm_inf().max(num.norm_inf());
    let clean = |p: Poly| -> Poly {
        Poly::new(
            p.raw()
                .iter()
                .map(|c| if c.abs() <= 1e-13 * s { 0.0 } else { *c })
                .collect::<Vec<_>>(),
        )
    };
    Tf::rational(clean(num.scale(1.0 / k)), clean(den.scale(1.0 / k)))
}

#[cfg(test)]
mod tests;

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
mod analysis_tests;
