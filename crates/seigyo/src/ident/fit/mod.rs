//! Parametric models with an exact dead time fitted to frequency-response data ([`fit_frd`]) or to a
//! time-domain record ([`fit_time`]), with parameter uncertainty, information criteria ([`select_order`])
//! and notes on what limits the result; free-form models written as expressions with named parameters
//! (`K*exp(-tau*s)/(T*s+1)`) by [`fit_frd_expr`] and [`fit_time_expr`] ([`ParamExpr`]). No Padé approximation anywhere: the delay is `e^{-j w tau}` on the
//! frequency lines and an exact shift in time.
//!
//! # Forms and parameter names
//! | [`Form`] | model | parameters |
//! |---|---|---|
//! | `k-delay` | `K e^{-tau s}` | `k`, `tau_s` |
//! | `fopdt` | `K e^{-tau s}/(T1 s + 1)` | `k`, `tau_s`, `t1_s` |
//! | `sopdt` | `K e^{-tau s}/((T1 s + 1)(T2 s + 1))` | `k`, `tau_s`, `t1_s`, `t2_s` |
//! | `ipdt` | `K e^{-tau s}/s` | `k`, `tau_s` |
//! | `tf:M/N` | `(b0 s^M + .. + bM)/(s^N + a1 s^{N-1} + .. + aN) e^{-tau s}` | `b0..bM`, `a1..aN`, `tau_s` |
//!
//! `tf:M/N` has a monic denominator (MATLAB `tfest`'s normalisation); `tf:M/N:nodelay` has no delay.
//!
//! # FRD fit
//! The cost is the weighted complex least squares `V = sum_k w_k |G(j w_k) - H_k|^2`.
//! 1. **Delay guess**: the slope of the unwrapped phase over the upper half of the lines.
//! 2. **Scan**: for a fixed delay the data are de-delayed, `H~_k = H_k e^{j w_k tau}`, and the rational part
//!    is linear after Levy's linearisation `B(jw) - H~ A(jw) = 0` (Levy, IRE Trans. AC-4, 1959); its bias
//!    toward high frequencies is removed by the Sanathanan–Koerner iteration, which divides each equation by
//!    the previous `|A(jw_k)|` (Sanathanan & Koerner, IEEE TAC 8, 1963, eq. 9). The true cost `V(tau)` of
//!    the fitted model is multimodal in `tau`, with local minima about `2 pi/w_max` apart (the phase
//!    error at the highest lines wraps), so it is evaluated on a grid of step `pi/(4 w_max)` over the
//!    delay range (the bounds, or `[0, 2 tau0 + 8 pi/w_max]` around the guess `tau0`).
//! 3. **Refinement**: the three best local minima of the scan are refined, every parameter together, by
//!    Levenberg–Marquardt (Marquardt, J. SIAM 11, 1963; diagonal scaling `diag(J^T J)`) on the true weighted
//!    residual with the analytic Jacobian (`dG/dtau = -s G`, `dG/db_i = s^{M-i} e^{-tau s}/A`,
//!    `dG/da_i = -G s^{N-i}/A`); the lowest cost wins, and a runner-up within 10 % of it is named in the
//!    notes. Frequencies are scaled by `w_s = sqrt(w_min w_max)` inside the fit, for conditioning.
//!
//! Lines on a uniform grid `w_k = k dw` cannot distinguish delays `2 pi/dw` apart; the unwrapped phase is
//! reliable only while the delay turns less than `pi` between adjacent lines. Both limits are named in the
//! notes when the search range reaches them.
//!
//! # Uncertainty
//! With the whitened residual `r` (real and imaginary parts stacked, `2N` values) and its Jacobian `J` at
//! the optimum, the covariance is `sigma^2 (J^T J)^{-1}` (Ljung, *System Identification*, 2nd ed., 1999,
//! eq. 9.18, 9.37). When the weights are `1/std^2` from the FRD the variances are known: each of the two
//! components of the residual has variance `1/2` (the FRD's `std_dev` is that of the complex value), so
//! `sigma^2 = 1/2` and the intervals use the normal quantile. Otherwise `sigma^2 = V/(n - p)` is estimated
//! from the residual and the intervals use Student's t with `n - p` degrees of freedom.
//! `AIC = n ln(V/n) + 2p` and `AICc = AIC + 2p(p+1)/(n - p - 1)` (Akaike, IEEE TAC 19, 1974; Hurvich &
//! Tsai, Biometrika 76, 1989), `n` the number of real residuals and `p` counting the delay.

use core::fmt;

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use num_complex::Complex64 as C64;
use serde::Serialize;

use super::{Frd, Record};

pub mod expression;
use crate::error::{Error, Result};
use crate::linalg::Matrix;
use crate::poly::Poly;
use crate::tf::Tf;
use crate::time::{Input, simulate};
pub use expression::{ParamExpr, Role, fit_frd_expr, fit_time_expr};

/// The parametric form of the model (see the module table for the parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Form {
    /// `K e^{-tau s}`.
    KDelay,
    /// `K e^{-tau s}/(T1 s + 1)`.
    Fopdt,
    /// `K e^{-tau s}/((T1 s + 1)(T2 s + 1))`, real poles, `T1 >= T2`.
    Sopdt,
    /// `K e^{-tau s}/s`.
    Ipdt,
    /// `B(s)/A(s) e^{-tau s}` with `deg B = zeros`, `deg A = poles` (monic), the delay when `delay`.
    Rational {
        /// Numerator order.
        zeros: usize,
        /// Denominator order.
        poles: usize,
        /// Whether the model has a delay parameter.
        delay: bool,
    },
}

const FORMS: &str = "k-delay, fopdt, sopdt, ipdt, tf:N/D (numerator/denominator orders, N <= D, e.g. tf:1/2), tf:N/D:nodelay";

impl Form {
    /// Parses `k-delay|fopdt|sopdt|ipdt|tf:N/D|tf:N/D:nodelay`.
    pub fn parse(s: &str) -> Result<Form> {
        let t = s.trim().to_ascii_lowercase();
        Ok(match t.as_str() {
            "k-delay" | "kdelay" => Form::KDelay,
            "fopdt" | "foptd" => Form::Fopdt,
            "sopdt" | "soptd" => Form::Sopdt,
            "ipdt" => Form::Ipdt,
            o => {
                let bad =
                    || Error::InvalidInput(format!("unknown model form '{s}' (valid: {FORMS})"));
                let rest = o.strip_prefix("tf:").ok_or_else(bad)?;
                let (orders, delay) = match rest.strip_suffix(":nodelay") {
                    Some(r) => (r, false),
                    None => (rest, true),
                };
                let (n, d) = orders.split_once('/').ok_or_else(bad)?;
                let zeros: usize = n.trim().parse().map_err(|_| bad())?;
                let poles: usize = d.trim().parse().map_err(|_| bad())?;
                if zeros > poles || poles == 0 || poles > 12 {
                    return Err(Error::InvalidInput(format!(
                        "model form '{s}': the orders must satisfy numerator <= denominator, 1 <= denominator <= 12 (valid: {FORMS})"
                    )));
                }
                Form::Rational {
                    zeros,
                    poles,
                    delay,
                }
            }
        })
    }

    /// Number of parameters (the delay included).
    pub fn n_params(&self) -> usize {
        match *self {
            Form::KDelay | Form::Ipdt => 2,
            Form::Fopdt => 3,
            Form::Sopdt => 4,
            Form::Rational {
                zeros,
                poles,
                delay,
            } => zeros + 1 + poles + usize::from(delay),
        }
    }

    /// Parameter names in the order of [`ModelFit::parameters`].
    pub fn param_names(&self) -> Vec<String> {
        let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect();
        match *self {
            Form::KDelay | Form::Ipdt => v(&["k", "tau_s"]),
            Form::Fopdt => v(&["k", "tau_s", "t1_s"]),
            Form::Sopdt => v(&["k", "tau_s", "t1_s", "t2_s"]),
            Form::Rational {
                zeros,
                poles,
                delay,
            } => {
                let mut n: Vec<String> = (0..=zeros).map(|i| format!("b{i}")).collect();
                n.extend((1..=poles).map(|i| format!("a{i}")));
                if delay {
                    n.push("tau_s".into());
                }
                n
            }
        }
    }

    /// Index of the delay parameter.
    fn delay_index(&self) -> Option<usize> {
        match *self {
            Form::KDelay | Form::Ipdt | Form::Fopdt | Form::Sopdt => Some(1),
            Form::Rational {
                zeros,
                poles,
                delay,
            } => delay.then_some(zeros + 1 + poles),
        }
    }
}

impl fmt::Display for Form {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Form::KDelay => write!(f, "k-delay"),
            Form::Fopdt => write!(f, "fopdt"),
            Form::Sopdt => write!(f, "sopdt"),
            Form::Ipdt => write!(f, "ipdt"),
            Form::Rational {
                zeros,
                poles,
                delay,
            } => {
                write!(f, "tf:{zeros}/{poles}")?;
                if !delay {
                    write!(f, ":nodelay")?;
                }
                Ok(())
            }
        }
    }
}

/// What a [`ModelFit`] fitted: one of the standard [`Form`]s, or a parametric expression
/// ([`ParamExpr`], fitted by [`fit_frd_expr`] / [`fit_time_expr`]). Serialised as the form itself, or as
/// `{"kind": "expression", "expression": TEXT}`.
#[derive(Clone, Debug, PartialEq)]
pub enum FittedForm {
    /// A standard form.
    Standard(Form),
    /// A parametric expression, as the user wrote it.
    Expression(String),
}

impl Serialize for FittedForm {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        match self {
            FittedForm::Standard(f) => f.serialize(s),
            FittedForm::Expression(t) => {
                let mut m = s.serialize_struct("FittedForm", 2)?;
                m.serialize_field("kind", "expression")?;
                m.serialize_field("expression", t)?;
                m.end()
            }
        }
    }
}

impl fmt::Display for FittedForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FittedForm::Standard(x) => x.fmt(f),
            FittedForm::Expression(t) => write!(f, "{t}"),
        }
    }
}

impl PartialEq<Form> for FittedForm {
    fn eq(&self, o: &Form) -> bool {
        matches!(self, FittedForm::Standard(f) if f == o)
    }
}

/// The weights `w_k` of the FRD cost `sum w_k |G - H_k|^2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// `1/std_k^2` when the FRD has a positive `std_dev` at every line (known variances), else
    /// [`Weighting::Relative`] (a noiseless estimate has std 0; the fit's notes say so).
    #[default]
    Auto,
    /// `w_k = 1`.
    Uniform,
    /// Relative errors: `w_k = 1/|H_k|^2` for the search, then `1/|G(j w_k)|^2` of the fitted model for two
    /// reweighted refinements (weighting by the noisy data biases the gain toward the smaller `|H_k|`).
    Relative,
}

/// How a time-domain fit reads the input between its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum InputHold {
    /// Linear between samples (a sampled smooth signal).
    #[default]
    Linear,
    /// Held from each sample to the next: a zero-order hold, what a DAC puts out (the jumps simulated
    /// exactly).
    Zoh,
}

/// Options of [`fit_frd`], [`fit_time`] and [`select_order`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitOptions {
    /// Levenberg–Marquardt iterations at most (per start). Default 100.
    pub max_iterations: usize,
    /// Bounds on the delay (s), `lo <= tau <= hi`; default `tau >= 0` and the search range of the module
    /// documentation.
    pub delay_bounds_s: Option<(f64, f64)>,
    /// FRD weights (time-domain fits are unweighted).
    pub weighting: Weighting,
    /// Confidence level of the intervals, in (0, 1). Default 0.95.
    pub confidence: f64,
    /// Time-domain fits: the input between samples. Default linear.
    pub input_hold: InputHold,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iterations: 100,
            delay_bounds_s: None,
            weighting: Weighting::Auto,
            confidence: 0.95,
            input_hold: InputHold::Linear,
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Param {
    /// Name (`k`, `tau_s`, `t1_s`, `t2_s`, `b0`.., `a1`.., `y_offset`).
    pub name: String,
    /// Estimate.
    pub value: f64,
    /// Standard error (square root of the covariance's diagonal); infinite when not identifiable.
    pub std_err: f64,
    /// Confidence interval at [`ModelFit::confidence`]: `value -+ q std_err`.
    pub ci: (f64, f64),
}

/// A fitted model with its uncertainty.
#[derive(Clone, Debug, Serialize)]
pub struct ModelFit {
    /// The form fitted.
    pub form: FittedForm,
    /// The model (the time-domain output offset is not part of it).
    pub model: Tf,
    /// Parameters in the order of [`Form::param_names`] or [`ParamExpr::names`] (time fits add `y_offset`
    /// last).
    pub parameters: Vec<Param>,
    /// Parameter covariance, row-major `p x p`, same order.
    pub covariance: Vec<Vec<f64>>,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// The quantile `q` of the intervals (normal or Student's t, see `notes`).
    pub quantile: f64,
    /// The minimised cost: `sum w_k |G(j w_k) - H_k|^2` (FRD) or `sum (y_i - y^_i)^2` (time).
    pub cost: f64,
    /// `sqrt(cost/N)`, N the lines or samples: weighted units for an FRD, output units in time.
    pub rms_residual: f64,
    /// Normalised residuals: per FRD line `sqrt(w_k)|G - H_k|/sigma_c` (sigma_c the complex residual
    /// standard deviation, known or estimated), per time sample `(y_i - y^_i)/sigma`.
    pub residuals: Vec<f64>,
    /// Number of real residuals (`2 x` lines for an FRD, samples in time).
    pub n_data: usize,
    /// Akaike's criterion `n ln(cost/n) + 2p`.
    pub aic: f64,
    /// Corrected AIC `AIC + 2p(p+1)/(n - p - 1)`.
    pub aicc: f64,
    /// Levenberg–Marquardt iterations of the winning start.
    pub iterations: usize,
    /// What limits the result (delay at a bound, ambiguity, conditioning, whiteness), in words.
    pub notes: Vec<String>,
}

/// One candidate of [`select_order`].
#[derive(Clone, Debug, Serialize)]
pub struct OrderCandidate {
    /// The form (`tf:M/N`).
    pub form: Form,
    /// Parameters (the delay included).
    pub n_params: usize,
    /// Cost on the estimation lines.
    pub cost: f64,
    /// AIC on the estimation lines.
    pub aic: f64,
    /// AICc on the estimation lines.
    pub aicc: f64,
    /// RMS weighted error on the held-out lines (every 4th line), fitted without them.
    pub validation_rms: f64,
}

/// The result of [`select_order`].
#[derive(Clone, Debug, Serialize)]
pub struct OrderSelection {
    /// Every candidate that could be fitted, in order of `(zeros, poles)`.
    pub candidates: Vec<OrderCandidate>,
    /// The form of least AICc.
    pub chosen: Form,
    /// The chosen form fitted to all lines.
    pub fit: ModelFit,
    /// The form of least validation error (may differ from the AICc choice).
    pub best_validation: Form,
    /// Candidates that failed and why.
    pub notes: Vec<String>,
}

// ---------------------------------------------------------------------------------------------------
// model evaluation (normalised units: s = j nu, nu = w / w_s, tau^ = tau w_s)

/// Physical value of internal parameter `i` = internal value times this factor.
fn phys_scale(form: Form, ws: f64) -> Vec<f64> {
    match form {
        Form::KDelay => vec![1.0, 1.0 / ws],
        Form::Ipdt => vec![ws, 1.0 / ws],
        Form::Fopdt => vec![1.0, 1.0 / ws, 1.0 / ws],
        Form::Sopdt => vec![1.0, 1.0 / ws, 1.0 / ws, 1.0 / ws],
        Form::Rational {
            zeros,
            poles,
            delay,
        } => {
            let mut c: Vec<f64> = (0..=zeros)
                .map(|i| ws.powi((poles - zeros + i) as i32))
                .collect();
            c.extend((1..=poles).map(|i| ws.powi(i as i32)));
            if delay {
                c.push(1.0 / ws);
            }
            c
        }
    }
}

/// `G(j nu)` for internal parameters `th`, and `dG/dth` into `grad`.
fn eval_grad(form: Form, th: &[f64], nu: f64, grad: &mut [C64]) -> C64 {
    let s = C64::new(0.0, nu);
    match form {
        Form::KDelay => {
            let e = (-s * th[1]).exp();
            let g = e * th[0];
            grad[0] = e;
            grad[1] = -s * g;
            g
        }
        Form::Ipdt => {
            let e = (-s * th[1]).exp() / s;
            let g = e * th[0];
            grad[0] = e;
            grad[1] = -s * g;
            g
        }
        Form::Fopdt => {
            let e = (-s * th[1]).exp();
            let d = (s * th[2] + 1.0).inv();
            let g = e * d * th[0];
            grad[0] = e * d;
            grad[1] = -s * g;
            grad[2] = -g * s * d;
            g
        }
        Form::Sopdt => {
            let e = (-s * th[1]).exp();
            let d1 = (s * th[2] + 1.0).inv();
            let d2 = (s * th[3] + 1.0).inv();
            let g = e * d1 * d2 * th[0];
            grad[0] = e * d1 * d2;
            grad[1] = -s * g;
            grad[2] = -g * s * d1;
            grad[3] = -g * s * d2;
            g
        }
        Form::Rational {
            zeros,
            poles,
            delay,
        } => {
            let e = if delay {
                (-s * th[zeros + 1 + poles]).exp()
            } else {
                C64::new(1.0, 0.0)
            };
            let mut b = C64::new(0.0, 0.0);
            for &c in &th[..=zeros] {
                b = b * s + c;
            }
            let mut a = C64::new(1.0, 0.0);
            for &c in &th[zeros + 1..zeros + 1 + poles] {
                a = a * s + c;
            }
            let ea = e / a;
            let g = b * ea;
            // d/db_i: s^{zeros-i} e/A; d/da_i: -G s^{poles-i}/A
            let mut p = C64::new(1.0, 0.0);
            for i in (0..=zeros).rev() {
                grad[i] = p * ea;
                p *= s;
            }
            let ga = -g / a;
            let mut p = C64::new(1.0, 0.0);
            for i in (0..poles).rev() {
                grad[zeros + 1 + i] = p * ga;
                p *= s;
            }
            if delay {
                grad[zeros + 1 + poles] = -s * g;
            }
            g
        }
    }
}

/// The model from physical parameters.
fn build_tf(form: Form, p: &[f64]) -> Result<Tf> {
    let tau = form.delay_index().map_or(0.0, |i| p[i]);
    let (num, den) = match form {
        Form::KDelay => (vec![p[0]], vec![1.0]),
        Form::Ipdt => (vec![p[0]], vec![1.0, 0.0]),
        Form::Fopdt => (vec![p[0]], vec![p[2], 1.0]),
        Form::Sopdt => (vec![p[0]], vec![p[2] * p[3], p[2] + p[3], 1.0]),
        Form::Rational { zeros, poles, .. } => {
            let mut den = vec![1.0];
            den.extend_from_slice(&p[zeros + 1..zeros + 1 + poles]);
            (p[..=zeros].to_vec(), den)
        }
    };
    Tf::with_delay(Poly::new(num), Poly::new(den), tau)
}

// ---------------------------------------------------------------------------------------------------
// small dense kernels

/// Solves the symmetric positive definite `a x = b` (`p x p`, row-major) in place by Cholesky; false
/// when not positive definite.
fn chol_solve(a: &mut [f64], p: usize, b: &mut [f64]) -> bool {
    for j in 0..p {
        let mut d = a[j * p + j];
        for k in 0..j {
            d -= a[j * p + k] * a[j * p + k];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[j * p + j] = d;
        for i in j + 1..p {
            let mut v = a[i * p + j];
            for k in 0..j {
                v -= a[i * p + k] * a[j * p + k];
            }
            a[i * p + j] = v / d;
        }
    }
    for i in 0..p {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * p + k] * b[k];
        }
        b[i] = v / a[i * p + i];
    }
    for i in (0..p).rev() {
        let mut v = b[i];
        for k in i + 1..p {
            v -= a[k * p + i] * b[k];
        }
        b[i] = v / a[i * p + i];
    }
    true
}

/// The Levenberg–Marquardt minimiser of `|r(th)|^2` on the box `lo <= th <= hi`.
/// `f(th, r, jac)` fills `r` (length `n`) and, when given, `jac` (`n x p`, row-major).
struct Lm {
    th: Vec<f64>,
    cost: f64,
    iterations: usize,
    r: Vec<f64>,
    jac: Vec<f64>,
}

fn levenberg_marquardt<F>(
    th0: &[f64],
    lo: &[f64],
    hi: &[f64],
    n: usize,
    max_iter: usize,
    mut f: F,
) -> Result<Lm>
where
    F: FnMut(&[f64], &mut [f64], Option<&mut [f64]>) -> Result<()>,
{
    let p = th0.len();
    let mut th: Vec<f64> = th0
        .iter()
        .zip(lo.iter().zip(hi))
        .map(|(&x, (&l, &h))| x.clamp(l, h))
        .collect();
    let mut r = vec![0.0; n];
    let mut jac = vec![0.0; n * p];
    f(&th, &mut r, Some(&mut jac))?;
    let mut cost: f64 = r.iter().map(|x| x * x).sum();
    if !cost.is_finite() {
        return Err(Error::Numerical(
            "the model's residual is not finite at the initial guess".into(),
        ));
    }
    let mut a = vec![0.0; p * p];
    let mut m = vec![0.0; p * p];
    let mut g = vec![0.0; p];
    let mut d = vec![0.0; p];
    let mut tn = vec![0.0; p];
    let mut rn = vec![0.0; n];
    let mut lambda = -1.0f64;
    let mut it = 0;
    while it < max_iter {
        it += 1;
        if crate::cancel::cancelled() {
            break;
        }
        // normal equations J^T J, J^T r
        a.iter_mut().for_each(|x| *x = 0.0);
        g.iter_mut().for_each(|x| *x = 0.0);
        for i in 0..n {
            let row = &jac[i * p..(i + 1) * p];
            for j in 0..p {
                g[j] += row[j] * r[i];
                for k in 0..=j {
                    a[j * p + k] += row[j] * row[k];
                }
            }
        }
        for j in 0..p {
            for k in 0..j {
                a[k * p + j] = a[j * p + k];
            }
        }
        // parameters fixed by lo == hi drop out of the step
        for j in 0..p {
            if lo[j] == hi[j] {
                for k in 0..p {
                    a[j * p + k] = 0.0;
                    a[k * p + j] = 0.0;
                }
                a[j * p + j] = 1.0;
                g[j] = 0.0;
            }
        }
        let dmax = (0..p).fold(0.0f64, |m, j| m.max(a[j * p + j]));
        if !(dmax > 0.0) {
            break;
        }
        if lambda < 0.0 {
            lambda = 1e-3;
        }
        let mut accepted = false;
        let mut small_step = false;
        for _ in 0..40 {
            m.copy_from_slice(&a);
            for j in 0..p {
                m[j * p + j] += lambda * a[j * p + j].max(1e-12 * dmax);
                d[j] = -g[j];
            }
            if !chol_solve(&mut m, p, &mut d) {
                lambda *= 10.0;
                continue;
            }
            for j in 0..p {
                tn[j] = (th[j] + d[j]).clamp(lo[j], hi[j]);
            }
            small_step = (0..p).all(|j| (tn[j] - th[j]).abs() <= 1e-13 * (th[j].abs() + 1e-10));
            if f(&tn, &mut rn, None).is_ok() {
                let cn: f64 = rn.iter().map(|x| x * x).sum();
                if cn.is_finite() && cn <= cost {
                    let drop = cost - cn;
                    th.copy_from_slice(&tn);
                    core::mem::swap(&mut r, &mut rn);
                    cost = cn;
                    lambda = (lambda / 5.0).max(1e-14);
                    accepted = true;
                    if drop <= 1e-15 * cost && !small_step {
                        small_step = drop == 0.0;
                    }
                    break;
                }
            }
            if small_step {
                break;
            }
            lambda *= 8.0;
            if lambda > 1e16 {
                break;
            }
        }
        if !accepted || small_step {
            break;
        }
        f(&th, &mut r, Some(&mut jac))?;
        if cost == 0.0 {
            break;
        }
    }
    f(&th, &mut r, Some(&mut jac))?;
    cost = r.iter().map(|x| x * x).sum();
    Ok(Lm {
        th,
        cost,
        iterations: it,
        r,
        jac,
    })
}

/// `(J^T J)^{-1}` (`p x p`) from the SVD of the column-scaled `J`, and the scaled condition number.
fn inv_normal(jac: &[f64], n: usize, p: usize) -> Result<(Vec<Vec<f64>>, f64)> {
    let cn: Vec<f64> = (0..p)
        .map(|j| (0..n).map(|i| jac[i * p + j].powi(2)).sum::<f64>().sqrt())
        .collect();
    let js = Matrix::from_fn(n, p, |i, j| {
        if cn[j] > 0.0 {
            jac[i * p + j] / cn[j]
        } else {
            0.0
        }
    });
    let (_, sv, v) = js.svd()?;
    let smax = sv.first().copied().unwrap_or(0.0);
    let smin = sv.get(p.saturating_sub(1)).copied().unwrap_or(0.0);
    let cond = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    let mut c = vec![vec![0.0; p]; p];
    for i in 0..p {
        for j in 0..p {
            let mut acc = 0.0;
            for (k, &s) in sv.iter().enumerate().take(p) {
                acc += v[(i, k)] * v[(j, k)] / (s * s);
            }
            c[i][j] = if cn[i] > 0.0 && cn[j] > 0.0 {
                acc / (cn[i] * cn[j])
            } else {
                f64::INFINITY
            };
        }
    }
    Ok((c, cond))
}

// ---------------------------------------------------------------------------------------------------
// quantiles

/// `ln Gamma(x)`, x > 0 (Lanczos, g = 7, n = 9; Numerical Recipes 3rd ed. §6.1 coefficients).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, &g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * core::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised incomplete beta `I_x(a, b)` by Lentz's continued fraction (Numerical Recipes §6.4).
fn inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let cf = |a: f64, b: f64, x: f64| {
        let tiny = 1e-300;
        let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
        let mut c = 1.0;
        let mut d = 1.0 - qab * x / qap;
        if d.abs() < tiny {
            d = tiny;
        }
        d = 1.0 / d;
        let mut h = d;
        for m in 1..20_000 {
            let m = m as f64;
            let m2 = 2.0 * m;
            let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
            d = 1.0 + aa * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + aa / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            h *= d * c;
            let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
            d = 1.0 + aa * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + aa / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        h
    };
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * cf(b, a, 1.0 - x) / b
    }
}

/// `erf(x)` by its Taylor series (|x| <= 4, absolute error ~1e-12) and 1 beyond.
fn erf(x: f64) -> f64 {
    if x.abs() > 5.5 {
        return x.signum();
    }
    let mut term = x;
    let mut sum = x;
    let x2 = x * x;
    for n in 1..200 {
        term *= -x2 / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    sum * 2.0 / core::f64::consts::PI.sqrt()
}

/// Two-sided quantile: `q` with `P(|X| <= q) = level`, X standard normal (`dof = None`) or Student's t.
/// The CDF (`erf`, or `1 - I_{v/(v+t^2)}(v/2, 1/2)/2`, A&S 26.7.1) is inverted by bisection.
pub fn two_sided_quantile(level: f64, dof: Option<f64>) -> f64 {
    let central = |q: f64| match dof {
        None => erf(q / core::f64::consts::SQRT_2),
        Some(v) if v > 1e7 => erf(q / core::f64::consts::SQRT_2),
        Some(v) => 1.0 - inc_beta(v / 2.0, 0.5, v / (v + q * q)),
    };
    let (mut a, mut b) = (0.0f64, 1.0f64);
    while central(b) < level && b < 1e12 {
        b *= 2.0;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if central(m) < level {
            a = m;
        } else {
            b = m;
        }
        if b - a <= 1e-15 * b {
            break;
        }
    }
    0.5 * (a + b)
}

/// Ljung–Box portmanteau statistic of the (real or complex) sequence over `h` lags, and the 95 % point of
/// its chi-square distribution (Wilson–Hilferty), `dof = h` per real component.
fn ljung_box(re: &[f64], im: Option<&[f64]>) -> Option<(f64, f64, usize)> {
    let n = re.len();
    let h = (n / 5).min(10);
    if h < 2 {
        return None;
    }
    let z = |k: usize| C64::new(re[k], im.map_or(0.0, |v| v[k]));
    let c0: f64 = (0..n).map(|k| z(k).norm_sqr()).sum();
    if !(c0 > 0.0) {
        return None;
    }
    let comps = if im.is_some() { 2.0 } else { 1.0 };
    let mut q = 0.0;
    for j in 1..=h {
        let c: C64 = (0..n - j).map(|k| z(k) * z(k + j).conj()).sum();
        q += (c / c0).norm_sqr() / (n - j) as f64;
    }
    q *= comps * n as f64 * (n as f64 + 2.0);
    let dof = comps * h as f64;
    let zq = 1.644_853_626_951_472_2;
    let crit = dof * (1.0 - 2.0 / (9.0 * dof) + zq * (2.0 / (9.0 * dof)).sqrt()).powi(3);
    Some((q, crit, dof as usize))
}

// ---------------------------------------------------------------------------------------------------
// FRD fit

/// Lines in normalised frequency with the square roots of their weights.
struct Lines {
    nu: Vec<f64>,
    h: Vec<C64>,
    sw: Vec<f64>,
}

fn check_options(opts: &FitOptions) -> Result<()> {
    if !(opts.confidence > 0.0 && opts.confidence < 1.0) {
        return Err(Error::InvalidInput(format!(
            "confidence {} is not in (0, 1); use e.g. 0.95",
            opts.confidence
        )));
    }
    if let Some((lo, hi)) = opts.delay_bounds_s
        && !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi >= lo)
    {
        return Err(Error::InvalidInput(format!(
            "delay bounds ({lo}, {hi}) s: need 0 <= lo <= hi, both finite"
        )));
    }
    Ok(())
}

fn check_frd(frd: &Frd) -> Result<()> {
    let n = frd.freq_rad_s.len();
    if n != frd.response.len() {
        return Err(Error::InvalidInput(format!(
            "the FRD has {n} frequencies and {} responses",
            frd.response.len()
        )));
    }
    if n == 0 {
        return Err(Error::InvalidInput("the FRD has no lines".into()));
    }
    for (k, (&w, h)) in frd.freq_rad_s.iter().zip(&frd.response).enumerate() {
        if !(w.is_finite() && w > 0.0) {
            return Err(Error::InvalidInput(format!(
                "FRD line {}: frequency {w} rad/s is not positive and finite",
                k + 1
            )));
        }
        if !(h.re.is_finite() && h.im.is_finite()) {
            return Err(Error::InvalidInput(format!(
                "FRD line {} ({w} rad/s): the response {h} is not finite",
                k + 1
            )));
        }
        if k > 0 && !(w > frd.freq_rad_s[k - 1]) {
            return Err(Error::InvalidInput(format!(
                "FRD frequencies are not strictly increasing at line {} ({w} after {} rad/s)",
                k + 1,
                frd.freq_rad_s[k - 1]
            )));
        }
    }
    if let Some(sd) = &frd.std_dev {
        if sd.len() != n {
            return Err(Error::InvalidInput(format!(
                "the FRD has {n} lines and {} standard deviations",
                sd.len()
            )));
        }
        // 0 is a noiseless estimate (Weighting::Auto then weighs relative errors, see `weights`)
        if let Some(k) = sd.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
            return Err(Error::InvalidInput(format!(
                "FRD line {}: standard deviation {} is negative or not finite",
                k + 1,
                sd[k]
            )));
        }
    }
    Ok(())
}

/// The note when [`Weighting::Auto`] falls back to relative weights for a noiseless FRD.
fn weight_notes(frd: &Frd, opts: &FitOptions, known: bool) -> Vec<String> {
    let mut notes = Vec::new();
    if opts.weighting == Weighting::Auto && frd.std_dev.is_some() && !known {
        notes.push(
            "weighting: the FRD's standard deviation is 0 at some lines (a noiseless estimate): relative errors weighed instead of 1/std^2"
                .to_string(),
        );
    }
    notes
}

/// Weights and whether they are known inverse variances.
fn weights(frd: &Frd, wt: Weighting) -> Result<(Vec<f64>, bool)> {
    let rel = |frd: &Frd| -> Result<Vec<f64>> {
        frd.response
            .iter()
            .enumerate()
            .map(|(k, h)| {
                let m = h.norm_sqr();
                if m > 0.0 {
                    Ok(1.0 / m)
                } else {
                    Err(Error::InvalidInput(format!(
                        "FRD line {} is exactly zero: relative weighting 1/|H|^2 is undefined (use Weighting::Uniform)",
                        k + 1
                    )))
                }
            })
            .collect()
    };
    Ok(match (wt, &frd.std_dev) {
        // known variances only when every line has one (a noiseless estimate has std 0)
        (Weighting::Auto, Some(sd)) if sd.iter().all(|&s| s > 0.0) => {
            (sd.iter().map(|s| 1.0 / (s * s)).collect(), true)
        }
        (Weighting::Auto, _) | (Weighting::Relative, _) => (rel(frd)?, false),
        (Weighting::Uniform, _) => (vec![1.0; frd.freq_rad_s.len()], false),
    })
}

/// Sanathanan–Koerner fit of `B/A` (orders m, n, monic A) to `h` at `nu`, `iters` iterations; the
/// coefficients `[b0..bm, a1..an]`.
fn sk_fit(m: usize, n: usize, lines: &Lines, h: &[C64], iters: usize) -> Option<Vec<f64>> {
    let p = m + 1 + n;
    let nl = lines.nu.len();
    if 2 * nl < p {
        return None;
    }
    let mut x: Vec<f64> = Vec::new();
    let mut prev_a = vec![C64::new(1.0, 0.0); nl];
    for _ in 0..iters {
        let mut amat = Mat::<f64>::zeros(2 * nl, p);
        let mut rhs = Mat::<f64>::zeros(2 * nl, 1);
        for k in 0..nl {
            let s = C64::new(0.0, lines.nu[k]);
            let wk = lines.sw[k] / prev_a[k].norm();
            let mut pw = C64::new(wk, 0.0);
            for i in (0..=m).rev() {
                amat[(2 * k, i)] = pw.re;
                amat[(2 * k + 1, i)] = pw.im;
                pw *= s;
            }
            let mut pw = -h[k] * wk;
            for i in (0..n).rev() {
                amat[(2 * k, m + 1 + i)] = pw.re;
                amat[(2 * k + 1, m + 1 + i)] = pw.im;
                pw *= s;
            }
            // pw is now -h wk s^n
            rhs[(2 * k, 0)] = -pw.re;
            rhs[(2 * k + 1, 0)] = -pw.im;
        }
        let sol = amat.qr().solve_lstsq(&rhs);
        let xn: Vec<f64> = (0..p).map(|i| sol[(i, 0)]).collect();
        if xn.iter().any(|v| !v.is_finite()) {
            break;
        }
        let change = x
            .iter()
            .zip(&xn)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, f64::max)
            / xn.iter().map(|v| v.abs()).fold(1e-300, f64::max);
        x = xn;
        for k in 0..nl {
            let s = C64::new(0.0, lines.nu[k]);
            let mut a = C64::new(1.0, 0.0);
            for &c in &x[m + 1..] {
                a = a * s + c;
            }
            prev_a[k] = if a.norm() > 0.0 {
                a
            } else {
                C64::new(1.0, 0.0)
            };
        }
        if change < 1e-12 {
            break;
        }
    }
    (!x.is_empty()).then_some(x)
}

/// Internal parameters of `form` for a fixed delay `tau` (internal units), from linear fits.
fn init_at_delay(form: Form, lines: &Lines, tau: f64, sk_iters: usize) -> Option<Vec<f64>> {
    let h: Vec<C64> = lines
        .nu
        .iter()
        .zip(&lines.h)
        .map(|(&nu, &h)| h * C64::new(0.0, nu * tau).exp())
        .collect();
    let w = |k: usize| lines.sw[k] * lines.sw[k];
    let nl = h.len();
    match form {
        Form::KDelay => {
            let (mut a, mut b) = (0.0, 0.0);
            for k in 0..nl {
                a += w(k) * h[k].re;
                b += w(k);
            }
            Some(vec![a / b, tau])
        }
        Form::Ipdt => {
            let (mut a, mut b) = (0.0, 0.0);
            for k in 0..nl {
                a += w(k) * (-h[k].im / lines.nu[k]);
                b += w(k) / lines.nu[k].powi(2);
            }
            Some(vec![a / b, tau])
        }
        Form::Fopdt => {
            let x = sk_fit(0, 1, lines, &h, sk_iters)?;
            if x[1] > 0.0 {
                Some(vec![x[0] / x[1], tau, 1.0 / x[1]])
            } else {
                let k0 = init_at_delay(Form::KDelay, lines, tau, 1)?[0];
                Some(vec![k0, tau, 1e-3])
            }
        }
        Form::Sopdt => {
            let x = sk_fit(0, 2, lines, &h, sk_iters)?;
            let (a1, a2) = (x[1], x[2]);
            if !(a2 > 0.0) {
                let k0 = init_at_delay(Form::KDelay, lines, tau, 1)?[0];
                return Some(vec![k0, tau, 1.0, 1e-3]);
            }
            let disc = a1 * a1 - 4.0 * a2;
            let (t1, t2) = if disc >= 0.0 && a1 > 0.0 {
                let r1 = 0.5 * (a1 + disc.sqrt()); // -p for the fast pole
                let r2 = a2 / r1;
                (1.0 / r2, 1.0 / r1)
            } else {
                let t = 1.0 / a2.sqrt();
                (t * 1.05, t / 1.05)
            };
            Some(vec![x[0] / a2, tau, t1, t2])
        }
        Form::Rational { zeros, poles, .. } => {
            let mut x = sk_fit(zeros, poles, lines, &h, sk_iters)?;
            if form.delay_index().is_some() {
                x.push(tau);
            }
            Some(x)
        }
    }
}

/// The profile cost at a fixed delay: the linear fits of [`init_at_delay`] and, for a rational form (whose
/// Sanathanan–Koerner fixed point is not the least-squares optimum and, away from the true delay, may hold
/// nearly cancelling pole-zero pairs), Levenberg–Marquardt on the rational part with the delay held.
fn profile(
    form: Form,
    lines: &Lines,
    tau: f64,
    sk_iters: usize,
    lm_iters: usize,
) -> Option<(f64, Vec<f64>)> {
    if let Form::KDelay | Form::Ipdt = form {
        return gain_profile(form, lines, tau);
    }
    let th = init_at_delay(form, lines, tau, sk_iters)?;
    let mut grad = vec![C64::new(0.0, 0.0); th.len()];
    match (form, form.delay_index()) {
        (Form::Rational { .. }, Some(di)) => {
            let mut lo = vec![f64::NEG_INFINITY; th.len()];
            let mut hi = vec![f64::INFINITY; th.len()];
            lo[di] = tau;
            hi[di] = tau;
            let r = refine_frd(form, lines, &th, &lo, &hi, lm_iters).ok()?;
            r.cost.is_finite().then_some((r.cost, r.th))
        }
        _ => {
            let c = frd_cost(form, &th, lines, &mut grad);
            c.is_finite().then_some((c, th))
        }
    }
}

/// The profile of a model linear in its gain at delay `tau` (`K e^{-s tau}`, `K e^{-s tau}/s`): with
/// `h_k = H_k e^{j nu_k tau}` and the basis `b_k` (1 or `1/(j nu_k)`), the best gain is
/// `K = sum w Re(h conj b) / sum w |b|^2` and the cost `sum w |K b - h|^2 = sum w |H|^2 - K sum w Re(h conj b)`
/// (the same cost as [`frd_cost`], in closed form): one `sin_cos` per line, no allocation but the result.
fn gain_profile(form: Form, lines: &Lines, tau: f64) -> Option<(f64, Vec<f64>)> {
    let (mut a, mut b, mut hh) = (0.0, 0.0, 0.0);
    for k in 0..lines.nu.len() {
        let w = lines.sw[k] * lines.sw[k];
        let (sn, cs) = (lines.nu[k] * tau).sin_cos();
        let h = lines.h[k] * C64::new(cs, sn);
        hh += w * lines.h[k].norm_sqr();
        match form {
            Form::Ipdt => {
                a += w * (-h.im / lines.nu[k]);
                b += w / (lines.nu[k] * lines.nu[k]);
            }
            _ => {
                a += w * h.re;
                b += w;
            }
        }
    }
    if !(b > 0.0) {
        return None;
    }
    let k = a / b;
    let c = (hh - k * a).max(0.0);
    (c.is_finite() && k.is_finite()).then(|| (c, vec![k, tau]))
}

/// Weighted cost `sum w |G - H|^2` of internal parameters.
fn frd_cost(form: Form, th: &[f64], lines: &Lines, grad: &mut [C64]) -> f64 {
    let mut c = 0.0;
    for k in 0..lines.nu.len() {
        let g = eval_grad(form, th, lines.nu[k], grad);
        c += (lines.sw[k] * (g - lines.h[k])).norm_sqr();
    }
    c
}

/// The LM refinement on an FRD from internal `th0`.
fn refine_frd(
    form: Form,
    lines: &Lines,
    th0: &[f64],
    lo: &[f64],
    hi: &[f64],
    max_iter: usize,
) -> Result<Lm> {
    let p = th0.len();
    let nl = lines.nu.len();
    let mut grad = vec![C64::new(0.0, 0.0); p];
    levenberg_marquardt(th0, lo, hi, 2 * nl, max_iter, |th, r, jac| {
        match jac {
            Some(j) => {
                for k in 0..nl {
                    let g = eval_grad(form, th, lines.nu[k], &mut grad);
                    let e = (g - lines.h[k]) * lines.sw[k];
                    r[2 * k] = e.re;
                    r[2 * k + 1] = e.im;
                    for i in 0..p {
                        let d = grad[i] * lines.sw[k];
                        j[2 * k * p + i] = d.re;
                        j[(2 * k + 1) * p + i] = d.im;
                    }
                }
            }
            None => {
                for k in 0..nl {
                    let g = eval_grad(form, th, lines.nu[k], &mut grad);
                    let e = (g - lines.h[k]) * lines.sw[k];
                    r[2 * k] = e.re;
                    r[2 * k + 1] = e.im;
                }
            }
        }
        Ok(())
    })
}

/// Golden-section minimum of `f` on `[x0, x3]`, to a bracket of `tol`: `(x, f(x))`.
fn golden<F: Fn(f64) -> f64>(mut x0: f64, mut x3: f64, tol: f64, f: F) -> (f64, f64) {
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = x3 - gr * (x3 - x0);
    let mut x2 = x0 + gr * (x3 - x0);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if x3 - x0 <= tol {
            break;
        }
        if f1 <= f2 {
            x3 = x2;
            x2 = x1;
            f2 = f1;
            x1 = x3 - gr * (x3 - x0);
            f1 = f(x1);
        } else {
            x0 = x1;
            x1 = x2;
            f1 = f2;
            x2 = x0 + gr * (x3 - x0);
            f2 = f(x2);
        }
    }
    if f1 <= f2 { (x1, f1) } else { (x2, f2) }
}

/// A start for a rational form with a delay: the group delay `-d arg H/dw` of the top tenth of the lines
/// (at least three) is the delay plus the rational part's own group delay there; the latter is taken from
/// the rational part fitted (Sanathanan–Koerner) at the current delay estimate, and the estimate updated,
/// `tau <- gd_H - gd_R(tau)`, until it settles (at most 8 times). Internal parameters, the delay held
/// for the rational part's final LM.
fn group_delay_start(
    form: Form,
    lines: &Lines,
    w: &[f64],
    (a, b): (f64, f64),
    ws: f64,
) -> Option<(f64, Vec<f64>)> {
    let di = form.delay_index()?;
    let n = w.len();
    let m = (n / 10).max(3).min(n);
    let top = n - m..n;
    let gd_h = phase_slope(&w[top.clone()], &lines.h[top.clone()]);
    let mut tau = gd_h.clamp(a, b);
    let mut grad = vec![C64::new(0.0, 0.0); form.n_params()];
    for _ in 0..8 {
        let mut th = init_at_delay(form, lines, tau * ws, 30)?;
        th[di] = 0.0;
        let r: Vec<C64> = top
            .clone()
            .map(|k| eval_grad(form, &th, lines.nu[k], &mut grad))
            .collect();
        let next = (gd_h - phase_slope(&w[top.clone()], &r)).clamp(a, b);
        let done = (next - tau).abs() <= 1e-9 * (tau.abs() + 1.0 / w[n - 1]);
        tau = next;
        if done {
            break;
        }
    }
    profile(form, lines, tau * ws, 30, 60).map(|x| (tau, x.1))
}

/// `-d arg H/dw` (s) by least squares over the upper half of the lines, the phase unwrapped (not clamped:
/// a rational part's group delay may be negative).
fn phase_slope(w: &[f64], h: &[C64]) -> f64 {
    let n = w.len();
    if n < 2 {
        return 0.0;
    }
    let mut ph = Vec::with_capacity(n);
    let mut prev = h[0].arg();
    let mut off = 0.0;
    ph.push(prev);
    for z in &h[1..] {
        let a = z.arg();
        let d = a - prev;
        if d > core::f64::consts::PI {
            off -= 2.0
                * core::f64::consts::PI
                * ((d + core::f64::consts::PI) / (2.0 * core::f64::consts::PI)).floor();
        } else if d < -core::f64::consts::PI {
            off += 2.0
                * core::f64::consts::PI
                * ((-d + core::f64::consts::PI) / (2.0 * core::f64::consts::PI)).floor();
        }
        ph.push(a + off);
        prev = a;
    }
    let s = (n / 2).min(n - 2);
    let (ws, ps) = (&w[s..], &ph[s..]);
    let m = ws.len() as f64;
    let wm = ws.iter().sum::<f64>() / m;
    let pm = ps.iter().sum::<f64>() / m;
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in ws.iter().zip(ps) {
        num += (x - wm) * (y - pm);
        den += (x - wm) * (x - wm);
    }
    if den > 0.0 { -num / den } else { 0.0 }
}

/// Delay guess (s) from the slope of the unwrapped phase over the upper half of the lines, at least 0.
fn phase_slope_delay(w: &[f64], h: &[C64]) -> f64 {
    phase_slope(w, h).max(0.0)
}

/// Fits `form` to the frequency-response data by weighted complex least squares with the exact delay
/// (method in the module documentation).
///
/// ```
/// use seigyo::ident::Frd;
/// use seigyo::ident::fit::{FitOptions, Form, fit_frd};
/// // Seed 000 §2.3: G = 0.4 e^{-0.008 s} measured on 1..200 Hz lines.
/// let g: seigyo::Tf = "0.4*exp(-0.008*s)".parse()?;
/// let w: Vec<f64> = (1..=200).map(|k| 2.0 * std::f64::consts::PI * k as f64).collect();
/// let frd = Frd { response: w.iter().map(|&w| g.eval_jw(w)).collect(), freq_rad_s: w,
///                 std_dev: None, coherence: None, notes: vec![] };
/// let fit = fit_frd(&frd, Form::KDelay, &FitOptions::default())?;
/// assert!((fit.parameters[0].value - 0.4).abs() < 1e-10 && (fit.parameters[1].value - 0.008).abs() < 1e-12);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn fit_frd(frd: &Frd, form: Form, opts: &FitOptions) -> Result<ModelFit> {
    check_options(opts)?;
    check_frd(frd)?;
    let p = form.n_params();
    let nl = frd.freq_rad_s.len();
    if 2 * nl <= p {
        return Err(Error::InvalidInput(format!(
            "the FRD has {nl} lines ({} real values) for the {p} parameters of {form}: use more lines or a lower order",
            2 * nl
        )));
    }
    let (w, known) = weights(frd, opts.weighting)?;
    let mut notes = weight_notes(frd, opts, known);
    let (wmin, wmax) = (frd.freq_rad_s[0], frd.freq_rad_s[nl - 1]);
    let ws = (wmin * wmax).sqrt();
    let mut lines = Lines {
        nu: frd.freq_rad_s.iter().map(|x| x / ws).collect(),
        h: frd.response.clone(),
        sw: w.iter().map(|x| x.sqrt()).collect(),
    };
    let lo_hi = |lo_s: f64, hi_s: f64| -> (Vec<f64>, Vec<f64>) {
        let mut lo = vec![f64::NEG_INFINITY; p];
        let mut hi = vec![f64::INFINITY; p];
        if let Some(i) = form.delay_index() {
            lo[i] = lo_s * ws;
            hi[i] = hi_s * ws;
        }
        (lo, hi)
    };
    let mut grad = vec![C64::new(0.0, 0.0); p];
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    let (lo, hi);
    if form.delay_index().is_some() {
        let tau0 = phase_slope_delay(&frd.freq_rad_s, &frd.response);
        let (a, b) = match opts.delay_bounds_s {
            Some(bd) => bd,
            None => (0.0, 2.0 * tau0 + 8.0 * core::f64::consts::PI / wmax),
        };
        (lo, hi) = lo_hi(a, opts.delay_bounds_s.map_or(f64::INFINITY, |b| b.1));
        let max_gap = frd
            .freq_rad_s
            .windows(2)
            .map(|x| x[1] - x[0])
            .fold(0.0f64, f64::max);
        if max_gap > 0.0 && b * max_gap > core::f64::consts::PI {
            notes.push(format!(
                "the delay search reaches {b:.6e} s, beyond pi/(largest line gap) = {:.6e} s: there the phase turns more than pi between adjacent lines and delays {:.6e} s apart fit lines on a uniform grid equally; the minimum within the range is reported",
                core::f64::consts::PI / max_gap,
                2.0 * core::f64::consts::PI / max_gap
            ));
        }
        let step = core::f64::consts::PI / (4.0 * wmax);
        let ngrid = (((b - a) / step).ceil() as usize).clamp(1, 20_000);
        let mut grid: Vec<(f64, f64, Vec<f64>)> = Vec::with_capacity(ngrid + 1);
        for i in 0..=ngrid {
            let tau = (a + (b - a) * i as f64 / ngrid as f64) * ws;
            if let Some((c, th)) = profile(form, &lines, tau, 6, 8) {
                grid.push((tau, c, th));
            }
        }
        // local minima of the scan, best first
        let mut mins: Vec<usize> = (0..grid.len())
            .filter(|&i| {
                (i == 0 || grid[i].1 <= grid[i - 1].1)
                    && (i + 1 == grid.len() || grid[i].1 <= grid[i + 1].1)
            })
            .collect();
        mins.sort_by(|&x, &y| grid[x].1.total_cmp(&grid[y].1));
        let hstep = step * ws;
        let (ta, tb) = (a * ws, b * ws);
        let c_best = mins.first().map_or(0.0, |&i| grid[i].1);
        for &i in mins.iter().take(3) {
            if grid[i].1 > 2.0 * c_best + 1e-300 && !starts.is_empty() {
                continue; // not a contender (a runner-up within 10 % is what the notes name)
            }
            // golden-section search of the linear-fit cost V(tau) within one grid step either side
            let (x0, x3) = ((grid[i].0 - hstep).max(ta), (grid[i].0 + hstep).min(tb));
            let (tau, fc) = golden(x0, x3, 1e-7 * hstep, |tau| {
                profile(form, &lines, tau, 10, 15).map_or(f64::INFINITY, |x| x.0)
            });
            let (tau, fc) = if fc <= grid[i].1 {
                (tau, fc)
            } else {
                (grid[i].0, grid[i].1)
            };
            let th = profile(form, &lines, tau, 30, 30).map_or_else(|| grid[i].2.clone(), |x| x.1);
            starts.push((fc, th));
        }
        if let Form::Rational { .. } = form {
            // A rational part's profile V(tau) is a needle in a plateau: away from the true delay the
            // linear fits settle on other branches (nearly cancelling pole-zero pairs) and only within a
            // few 1/(10 w_max) of the delay does the cost fall to the data's level. The coarse grid steps
            // over it; the delay read off the top lines' group delay, corrected by the fitted rational
            // part's own group delay there (a fixed-point iteration), lands inside it.
            let top = group_delay_start(form, &lines, &frd.freq_rad_s, (a, b), ws);
            if let Some((tau, th)) = top {
                starts.push((0.0, th));
                // and a fine grid (step pi/(32 w_max)) one phase wrap either side of that delay
                let fine = core::f64::consts::PI / (32.0 * wmax);
                let half = core::f64::consts::PI / wmax;
                let (fa, fb) = ((tau - half).max(a), (tau + half).min(b));
                if fb > fa {
                    let nf = ((fb - fa) / fine).ceil() as usize;
                    let mut bestf: Option<(f64, f64)> = None;
                    for i in 0..=nf {
                        let t = (fa + (fb - fa) * i as f64 / nf.max(1) as f64) * ws;
                        if let Some((c, _)) = profile(form, &lines, t, 6, 8)
                            && bestf.is_none_or(|b| c < b.1)
                        {
                            bestf = Some((t, c));
                        }
                    }
                    if let Some((t0, _)) = bestf {
                        let step = fine * ws;
                        let (x0, x3) = ((t0 - step).max(ta), (t0 + step).min(tb));
                        let (t, fc) = golden(x0, x3, 1e-7 * step, |t| {
                            profile(form, &lines, t, 10, 15).map_or(f64::INFINITY, |x| x.0)
                        });
                        if let Some((_, th)) = profile(form, &lines, t, 30, 30) {
                            starts.push((fc, th));
                        }
                    }
                }
            }
        }
    } else {
        (lo, hi) = lo_hi(0.0, 0.0);
        if let Some(th) = init_at_delay(form, &lines, 0.0, 30) {
            starts.push((0.0, th));
        }
    }
    if starts.is_empty() {
        return Err(Error::Numerical(format!(
            "no initial {form} model could be fitted to the FRD (the linear fits failed at every delay)"
        )));
    }
    let mut results: Vec<Lm> = Vec::new();
    let mut last_err = None;
    for (_, th) in &starts {
        match refine_frd(form, &lines, th, &lo, &hi, opts.max_iterations) {
            Ok(r) => results.push(r),
            Err(e) => last_err = Some(e),
        }
    }
    results.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let scale = phys_scale(form, ws);
    if results.is_empty() {
        return Err(last_err.unwrap_or_else(|| Error::Numerical("the refinement failed".into())));
    }
    let mut best = results.swap_remove(0);
    if !known && opts.weighting != Weighting::Uniform {
        // relative weights: 1/|G(j w_k)|^2 of the fitted model instead of the noisy 1/|H_k|^2 (iteratively
        // reweighted least squares; weighting by the data biases the gain toward the smaller |H_k|)
        for _ in 0..2 {
            let mut ok = true;
            for k in 0..nl {
                let g = eval_grad(form, &best.th, lines.nu[k], &mut grad).norm();
                if g > 0.0 && g.is_finite() {
                    lines.sw[k] = 1.0 / g;
                } else {
                    ok = false;
                }
            }
            if !ok {
                break;
            }
            best = refine_frd(form, &lines, &best.th, &lo, &hi, opts.max_iterations)?;
        }
    }
    if let Some(di) = form.delay_index() {
        for r in &results {
            let dt = (r.th[di] - best.th[di]).abs() / ws;
            if r.cost <= 1.1 * best.cost && dt > 1e-6 * (best.th[di].abs() / ws + 1.0 / wmax) {
                notes.push(format!(
                    "ambiguous delay: tau = {:.9e} s fits nearly as well (cost {:.6e} against {:.6e}); the lines up to {wmax:.6e} rad/s cannot separate delays about 2 pi/w_max = {:.6e} s apart well",
                    r.th[di] * scale[di],
                    r.cost,
                    best.cost,
                    2.0 * core::f64::consts::PI / wmax
                ));
                break;
            }
        }
        if let Some((a, b)) = opts.delay_bounds_s {
            let tau = best.th[di] / ws;
            let tol = 1e-9 * (b.abs() + 1.0 / wmax);
            if (tau - a).abs() <= tol || (tau - b).abs() <= tol {
                notes.push(format!(
                    "the delay {tau:.9e} s is at its bound ({a}, {b}) s: the optimum is probably outside; widen delay_bounds_s"
                ));
            }
        }
    }
    let n = 2 * nl;
    finish(
        Fitted::standard(form, &best.th, &scale, &[])?,
        &best,
        &scale,
        n,
        known,
        opts,
        notes,
        |r| {
            let re: Vec<f64> = (0..nl).map(|k| r[2 * k]).collect();
            let im: Vec<f64> = (0..nl).map(|k| r[2 * k + 1]).collect();
            (re, Some(im))
        },
    )
}

/// What [`finish`] reports: the form, its parameter names (all of them, in order) and the fitted model.
struct Fitted {
    form: FittedForm,
    names: Vec<String>,
    model: Tf,
}

impl Fitted {
    /// A standard form's model from internal parameters `th` (physical = `th * scale`); `extra` names the
    /// parameters after the form's own (a time fit's `y_offset`).
    fn standard(form: Form, th: &[f64], scale: &[f64], extra: &[&str]) -> Result<Fitted> {
        let nf = form.n_params();
        let phys: Vec<f64> = th.iter().zip(scale).map(|(a, b)| a * b).collect();
        let mut names = form.param_names();
        names.extend(extra.iter().map(|x| x.to_string()));
        Ok(Fitted {
            form: FittedForm::Standard(form),
            names,
            model: build_tf(form, &phys[..nf])?,
        })
    }
}

/// Uncertainty, criteria, residual notes.
#[allow(clippy::too_many_arguments)]
fn finish<S>(
    fitted: Fitted,
    best: &Lm,
    scale: &[f64],
    n: usize,
    known: bool,
    opts: &FitOptions,
    mut notes: Vec<String>,
    split: S,
) -> Result<ModelFit>
where
    S: Fn(&[f64]) -> (Vec<f64>, Option<Vec<f64>>),
{
    let Fitted { form, names, model } = fitted;
    let p = best.th.len();
    let phys: Vec<f64> = best.th.iter().zip(scale).map(|(a, b)| a * b).collect();
    let (cov_int, cond) = inv_normal(&best.jac, n, p)?;
    let dof = n.saturating_sub(p);
    let (sigma2, q) = if known {
        notes.push("intervals: the FRD's std_dev are taken as known (weights 1/std^2, sigma^2 = 1/2 per real component); normal quantile".into());
        (0.5, two_sided_quantile(opts.confidence, None))
    } else {
        let s2 = if dof > 0 {
            best.cost / dof as f64
        } else {
            f64::NAN
        };
        notes.push(format!(
            "intervals: residual variance estimated from the fit (cost/(n - p), n - p = {dof}); Student's t quantile"
        ));
        (
            s2,
            two_sided_quantile(opts.confidence, Some(dof.max(1) as f64)),
        )
    };
    if cond > 1e10 {
        notes.push(format!(
            "ill-conditioned covariance (scaled condition number {cond:.3e}): some parameters are nearly unidentifiable from these data; their intervals are unreliable"
        ));
    }
    let covariance: Vec<Vec<f64>> = (0..p)
        .map(|i| {
            (0..p)
                .map(|j| sigma2 * cov_int[i][j] * scale[i] * scale[j])
                .collect()
        })
        .collect();
    let parameters: Vec<Param> = (0..p)
        .map(|i| {
            let se = covariance[i][i].max(0.0).sqrt();
            let se = if se.is_finite() { se } else { f64::INFINITY };
            Param {
                name: names[i].clone(),
                value: phys[i],
                std_err: se,
                ci: (phys[i] - q * se, phys[i] + q * se),
            }
        })
        .collect();
    let (re, im) = split(&best.r);
    let ncomp = if im.is_some() { 2.0 } else { 1.0 };
    let sig = (sigma2 * ncomp).sqrt();
    let residuals: Vec<f64> = match &im {
        Some(im) => re
            .iter()
            .zip(im)
            .map(|(a, b)| (a * a + b * b).sqrt() / sig)
            .collect(),
        None => re.iter().map(|a| a / sig).collect(),
    };
    if let Some((qs, crit, d)) = ljung_box(&re, im.as_deref())
        && qs > crit
    {
        notes.push(format!(
            "residuals not white: Ljung-Box Q = {qs:.3} > {crit:.3} (95 %, {d} dof): the model misses structure (order, delay) or the noise is correlated; the intervals are then optimistic"
        ));
    }
    let nn = n as f64;
    let pp = p as f64;
    let aic = nn * (best.cost.max(f64::MIN_POSITIVE) / nn).ln() + 2.0 * pp;
    let aicc = if nn - pp - 1.0 > 0.0 {
        aic + 2.0 * pp * (pp + 1.0) / (nn - pp - 1.0)
    } else {
        f64::INFINITY
    };
    let nl = re.len() as f64;
    Ok(ModelFit {
        form,
        model,
        parameters,
        covariance,
        confidence: opts.confidence,
        quantile: q,
        cost: best.cost,
        rms_residual: (best.cost / nl).sqrt(),
        residuals,
        n_data: n,
        aic,
        aicc,
        iterations: best.iterations,
        notes,
    })
}

/// Fits `tf:M/N` (with delay) for every `M <= N`, `N <= max_poles`, `M <= max_zeros`, and chooses the order
/// of least AICc; each candidate is also fitted without every 4th line and its RMS weighted error on those
/// held-out lines is reported (`validation_rms`). Needs at least 8 lines.
pub fn select_order(
    frd: &Frd,
    max_zeros: usize,
    max_poles: usize,
    opts: &FitOptions,
) -> Result<OrderSelection> {
    check_frd(frd)?;
    let nl = frd.freq_rad_s.len();
    if nl < 8 {
        return Err(Error::InvalidInput(format!(
            "order selection needs at least 8 lines (every 4th is held out), the FRD has {nl}"
        )));
    }
    if max_poles == 0 || max_poles > 12 {
        return Err(Error::InvalidInput(format!(
            "max_poles = {max_poles}: choose 1..=12"
        )));
    }
    let pick = |keep: bool| -> Frd {
        let idx: Vec<usize> = (0..nl).filter(|k| (k % 4 == 3) != keep).collect();
        Frd {
            freq_rad_s: idx.iter().map(|&k| frd.freq_rad_s[k]).collect(),
            response: idx.iter().map(|&k| frd.response[k]).collect(),
            std_dev: frd
                .std_dev
                .as_ref()
                .map(|s| idx.iter().map(|&k| s[k]).collect()),
            coherence: None,
            notes: Vec::new(),
        }
    };
    let (est, val) = (pick(true), pick(false));
    let (wv, _) = weights(&val, opts.weighting)?;
    let mut candidates = Vec::new();
    let mut notes = Vec::new();
    let mut best: Option<(f64, Form)> = None;
    let mut best_val: Option<(f64, Form)> = None;
    for poles in 1..=max_poles {
        for zeros in 0..=max_zeros.min(poles) {
            let form = Form::Rational {
                zeros,
                poles,
                delay: true,
            };
            let all = match fit_frd(frd, form, opts) {
                Ok(f) => f,
                Err(e) => {
                    notes.push(format!("{form}: {e}"));
                    continue;
                }
            };
            let vr = fit_frd(&est, form, opts).map(|f| {
                let s: f64 = val
                    .freq_rad_s
                    .iter()
                    .zip(&val.response)
                    .zip(&wv)
                    .map(|((&w, &h), &wk)| wk * (f.model.eval_jw(w) - h).norm_sqr())
                    .sum();
                (s / val.freq_rad_s.len() as f64).sqrt()
            });
            let validation_rms = match vr {
                Ok(v) => v,
                Err(e) => {
                    notes.push(format!("{form} (estimation lines): {e}"));
                    f64::INFINITY
                }
            };
            if best.is_none_or(|b| all.aicc < b.0) {
                best = Some((all.aicc, form));
            }
            if best_val.is_none_or(|b| validation_rms < b.0) {
                best_val = Some((validation_rms, form));
            }
            candidates.push(OrderCandidate {
                form,
                n_params: form.n_params(),
                cost: all.cost,
                aic: all.aic,
                aicc: all.aicc,
                validation_rms,
            });
        }
    }
    let Some((_, chosen)) = best else {
        return Err(Error::Numerical(format!(
            "no candidate order could be fitted: {}",
            notes.join("; ")
        )));
    };
    let fit = fit_frd(frd, chosen, opts)?;
    Ok(OrderSelection {
        candidates,
        chosen,
        fit,
        best_validation: best_val.map_or(chosen, |b| b.1),
        notes,
    })
}

// ---------------------------------------------------------------------------------------------------
// time-domain fit

/// Fits `form` to the response of `output` to `input` in `rec` by output error: the model is simulated
/// exactly ([`crate::time::simulate`], the delay as an exact shift of the rational part's response) with
/// the input **linear between samples** (`Input::Samples`) or **held** ([`InputHold::Zoh`], `Input::Held`). The record is taken to start at rest: the
/// input is used relative to its first sample and the output gets a fitted offset `y_offset` (the last
/// parameter). Initial guess: a step-response reading (gain from the final tenth, Smith's 28.3 %/63.2 %
/// times, `T = 1.5 (t63 - t28)`, `tau = t63 - T`, from the first input change), then a coarse scan;
/// Levenberg–Marquardt with a central-difference Jacobian refines all parameters. Covariance
/// `sigma^2 (J^T J)^{-1}` with `sigma^2` from the residual, Student's t intervals.
pub fn fit_time(
    rec: &Record,
    input: &str,
    output: &str,
    form: Form,
    opts: &FitOptions,
) -> Result<ModelFit> {
    check_options(opts)?;
    let p = form.n_params() + 1;
    let td = TimeData::new(rec, input, output, p, &form.to_string(), opts)?;
    let n = td.n;
    let ws = 1.0 / td.scale_t;
    let mut scale = phys_scale(form, ws);
    scale.push(1.0);
    let (ts, du) = (&td.ts, &td.du);
    // simulate y^ = offset + y0(t - tau)
    let model_out = |th: &[f64], out: &mut [f64]| -> Result<()> {
        let phys: Vec<f64> = th.iter().zip(&scale).map(|(a, b)| a * b).collect();
        let nf = form.n_params();
        let di = form.delay_index();
        let tau = di.map_or(0.0, |i| phys[i]);
        let mut rat = phys[..nf].to_vec();
        if let Some(i) = di {
            rat[i] = 0.0;
        }
        let g = build_tf(form, &rat)?;
        shifted_response(&g, (tau, opts.input_hold), ts, du, phys[nf], out)
    };
    let (k0, tau0, tc, y0) = (td.k0, td.tau0, td.tc, td.y0);
    let (dlo, dhi) = (td.dlo, td.dhi);
    let guess = |k: f64, tau: f64, t: f64| -> Vec<f64> {
        let mut v = match form {
            Form::KDelay => vec![k, tau + t],
            Form::Fopdt => vec![k, tau, t],
            Form::Sopdt => vec![k, tau, 0.7 * t, 0.3 * t],
            Form::Ipdt => vec![k / t.max(td.horizon / 100.0), tau],
            Form::Rational {
                zeros,
                poles,
                delay,
            } => {
                let pole = poles as f64 / t;
                let a = Poly::new(vec![1.0, pole]).pow(poles as u32);
                let mut v = vec![0.0; zeros];
                v.push(k * pole.powi(poles as i32));
                v.extend_from_slice(&a.coeffs()[1..]);
                if delay {
                    v.push(tau);
                }
                v
            }
        };
        if let Some(i) = form.delay_index() {
            v[i] = v[i].clamp(dlo, dhi);
        }
        v.push(y0);
        v.iter().zip(&scale).map(|(a, b)| a / b).collect()
    };
    let mut lo = vec![f64::NEG_INFINITY; p];
    let mut hi = vec![f64::INFINITY; p];
    if let Some(i) = form.delay_index() {
        lo[i] = dlo / scale[i];
        hi[i] = dhi / scale[i];
    }
    let mut out = vec![0.0; n];
    let mut th0 = guess(k0, tau0, tc);
    let mut c0 = td.sse(&model_out, &th0, &mut out).unwrap_or(f64::INFINITY);
    // coarse scan over delay and time constant around the reading
    for &ft in &[0.5, 1.0, 2.0] {
        for &fd in &[0.0, 0.5, 1.0, 1.5] {
            let th = guess(k0, tau0 * fd, tc * ft);
            if let Some(c) = td.sse(&model_out, &th, &mut out)
                && c < c0
            {
                c0 = c;
                th0 = th;
            }
        }
    }
    let mut notes = vec![time_fit_note(opts.input_hold)];
    let best = td.refine(&model_out, &th0, &lo, &hi, opts.max_iterations)?;
    if let Some(i) = form.delay_index() {
        td.delay_note(best.th[i] * scale[i], opts, &mut notes);
    }
    finish(
        Fitted::standard(form, &best.th, &scale, &["y_offset"])?,
        &best,
        &scale,
        n,
        false,
        opts,
        notes,
        |r| (r.to_vec(), None),
    )
}

/// The first note of every time-domain fit.
fn time_fit_note(hold: InputHold) -> String {
    format!(
        "time fit: the input is {} between samples; u and y relative to the record's start (y_offset fitted)",
        match hold {
            InputHold::Linear => "linear",
            InputHold::Zoh => "held (zero-order hold)",
        }
    )
}

/// `out_i = offset + y_g(t_i - tau)`: the response of the rational (or delayed) `g` to the input `du`
/// (linear between the samples `ts` or held), shifted by the delay `tau` exactly (the dense output between
/// steps).
fn shifted_response(
    g: &Tf,
    (tau, hold): (f64, InputHold),
    ts: &[f64],
    du: &[f64],
    offset: f64,
    out: &mut [f64],
) -> Result<()> {
    let input = match hold {
        InputHold::Linear => Input::Samples { t: ts, u: du },
        InputHold::Zoh => Input::Held { t: ts, u: du },
    };
    let r = simulate(g, &input, ts, None)?;
    for (o, &t) in out.iter_mut().zip(ts) {
        let tt = t - tau;
        *o = offset + if tt <= 0.0 { 0.0 } else { r.eval(tt) };
    }
    Ok(())
}

/// A checked time-domain record relative to its start, with a step reading of its gain, delay and time
/// constant (the starting values of [`fit_time`] and [`fit_time_expr`]).
struct TimeData<'a> {
    /// Time from the record's start.
    ts: Vec<f64>,
    /// Input relative to its first sample.
    du: Vec<f64>,
    y: &'a [f64],
    n: usize,
    horizon: f64,
    /// The internal time unit, a tenth of the record.
    scale_t: f64,
    y0: f64,
    k0: f64,
    tau0: f64,
    tc: f64,
    /// Delay bounds (s).
    dlo: f64,
    dhi: f64,
}

impl<'a> TimeData<'a> {
    /// Checks the record for `p` parameters (with the offset) of the model `what`.
    fn new(
        rec: &'a Record,
        input: &str,
        output: &str,
        p: usize,
        what: &str,
        opts: &FitOptions,
    ) -> Result<TimeData<'a>> {
        let names = || rec.names.join(", ");
        let u = rec.signal(input).ok_or_else(|| {
            Error::InvalidInput(format!(
                "no input signal '{input}' in the record (signals: {})",
                names()
            ))
        })?;
        let y = rec.signal(output).ok_or_else(|| {
            Error::InvalidInput(format!(
                "no output signal '{output}' in the record (signals: {})",
                names()
            ))
        })?;
        let n = rec.t.len();
        if u.len() != n || y.len() != n {
            return Err(Error::InvalidInput(format!(
                "signals '{input}' ({}) and '{output}' ({}) must have as many samples as time ({n})",
                u.len(),
                y.len()
            )));
        }
        for (name, v) in [("time", &rec.t[..]), (input, u), (output, y)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "signal '{name}' is not finite at sample {} ({}): remove or interpolate it",
                    i + 1,
                    v[i]
                )));
            }
        }
        if let Some(i) = rec.t.windows(2).position(|w| !(w[1] > w[0])) {
            return Err(Error::InvalidInput(format!(
                "time is not strictly increasing at sample {}",
                i + 2
            )));
        }
        if n < p + 2 {
            return Err(Error::InvalidInput(format!(
                "the record has {n} samples for the {p} parameters of {what} with its output offset: record more samples"
            )));
        }
        let (umin, umax) = u
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if !(umax > umin) {
            return Err(Error::InvalidInput(format!(
                "input '{input}' is constant ({umin}): it excites nothing; record a step or a richer input"
            )));
        }
        let t0 = rec.t[0];
        let ts: Vec<f64> = rec.t.iter().map(|t| t - t0).collect();
        let horizon = ts[n - 1];
        if let Some((lo, hi)) = opts.delay_bounds_s
            && hi > horizon
        {
            return Err(Error::InvalidInput(format!(
                "the delay bound {hi} s is longer than the record ({horizon} s; lower bound {lo} s): a delay that long shows nothing of the response; shorten the bound or record longer"
            )));
        }
        let du: Vec<f64> = u.iter().map(|x| x - u[0]).collect();
        // a step reading
        let m10 = (n / 10).max(1);
        let yend = y[n - m10..].iter().sum::<f64>() / m10 as f64;
        let uend = du[n - m10..].iter().sum::<f64>() / m10 as f64;
        let y0 = y[0];
        let i_step = du.iter().position(|x| x.abs() > 0.0).unwrap_or(0);
        let t_step = ts[i_step.saturating_sub(1)];
        let k0 = if uend.abs() > 1e-12 * (umax - umin) {
            (yend - y0) / uend
        } else {
            1.0
        };
        let cross = |f: f64| -> f64 {
            let target = y0 + f * (yend - y0);
            let up = yend >= y0;
            ts.iter()
                .zip(y)
                .skip(i_step)
                .find(|(_, yy)| if up { **yy >= target } else { **yy <= target })
                .map_or(horizon / 2.0, |(t, _)| *t)
        };
        let (t28, t63) = (cross(0.283), cross(0.632));
        let tc = (1.5 * (t63 - t28)).max(horizon / 1000.0);
        let tau0 = (t63 - t_step - tc).clamp(0.0, horizon / 2.0);
        let (dlo, dhi) = opts.delay_bounds_s.unwrap_or((0.0, horizon));
        Ok(TimeData {
            ts,
            du,
            y,
            n,
            horizon,
            scale_t: horizon / 10.0,
            y0,
            k0,
            tau0,
            tc,
            dlo,
            dhi,
        })
    }

    /// The sum of squared output errors of the model output `f` at `th`.
    fn sse<F>(&self, f: &F, th: &[f64], out: &mut [f64]) -> Option<f64>
    where
        F: Fn(&[f64], &mut [f64]) -> Result<()>,
    {
        f(th, out).ok()?;
        let c: f64 = out.iter().zip(self.y).map(|(a, b)| (a - b).powi(2)).sum();
        c.is_finite().then_some(c)
    }

    /// Levenberg–Marquardt on the output error of `f` with a central-difference Jacobian.
    fn refine<F>(&self, f: &F, th0: &[f64], lo: &[f64], hi: &[f64], iters: usize) -> Result<Lm>
    where
        F: Fn(&[f64], &mut [f64]) -> Result<()>,
    {
        let (n, p, y) = (self.n, th0.len(), self.y);
        let mut rp = vec![0.0; n];
        let mut rm = vec![0.0; n];
        levenberg_marquardt(th0, lo, hi, n, iters, |th, r, jac| {
            f(th, r)?;
            for i in 0..n {
                r[i] -= y[i];
            }
            if let Some(j) = jac {
                let mut tp = th.to_vec();
                for k in 0..p {
                    let h = 1e-6 * th[k].abs().max(1e-3);
                    let (a, b) = ((th[k] + h).min(hi[k]), (th[k] - h).max(lo[k]));
                    tp[k] = a;
                    f(&tp, &mut rp)?;
                    tp[k] = b;
                    f(&tp, &mut rm)?;
                    tp[k] = th[k];
                    for i in 0..n {
                        j[i * p + k] = (rp[i] - rm[i]) / (a - b);
                    }
                }
            }
            Ok(())
        })
    }

    /// The note on a fitted delay `tau` (s) at a bound or at 0.
    fn delay_note(&self, tau: f64, opts: &FitOptions, notes: &mut Vec<String>) {
        let tol = 1e-9 * self.horizon;
        let (dlo, dhi) = (self.dlo, self.dhi);
        if opts.delay_bounds_s.is_some() && ((tau - dlo).abs() <= tol || (tau - dhi).abs() <= tol) {
            notes.push(format!(
                "the delay {tau:.9e} s is at its bound ({dlo}, {dhi}) s: widen delay_bounds_s"
            ));
        } else if tau <= tol {
            notes.push(
                "the delay is at 0: the data show no dead time (or the model's lags absorb it)"
                    .into(),
            );
        }
    }
}
