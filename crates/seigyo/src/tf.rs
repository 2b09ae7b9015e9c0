//! SISO transfer functions with exact dead time: `G(s) = N(s) / D(s)` with quasi-polynomials `N`, `D`.
//!
//! The representation keeps every delay exact under `+ - * /`, integer powers and `feedback`. A delay in the
//! denominator is an *internal* delay (a delay inside a loop); the denominator is then the closed loop's
//! characteristic quasi-polynomial `sum_k p_k(s) exp(-tau_k s)`. The normal form has the smallest delay of
//! `D` equal to zero; a numerator delay that would become negative is a prediction and is refused.

use core::fmt;

use crate::delay::{DelayClass, QuasiPoly};
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::{Poly, ZERO_POLY, cancel_common_roots, fmt_num, write_poly};

/// Highest polynomial degree the algebra builds before refusing (a guard against `(s+1)^1000`-style blow-up).
pub const MAX_DEGREE: usize = 400;
/// Most delay terms one quasi-polynomial may carry.
pub const MAX_TERMS: usize = 256;

/// A SISO transfer function with exact delays.
///
/// # Example
/// Models come from the expression parser ([`str::parse`]) or from polynomials; `+ - *` and unary `-` combine
/// them with the delays exact (the operators panic only where the methods [`Tf::add`], [`Tf::mul`], ...
/// return an error: coefficient overflow or the size limits); division and feedback are fallible methods.
///
/// ```
/// use seigyo::{C64, Poly, Tf};
/// let g = Tf::with_delay(Poly::constant(2.0), Poly::new([0.1, 1.0]), 0.1)?; // 2 e^{-0.1 s}/(0.1 s + 1)
/// let c: Tf = "1 + 1/s".parse()?; // a PI controller
/// let l = &c * &g;
/// // Pointwise truth at w = 10: C(j10) = 1 - 0.1j and G(j10) = 2 e^{-j}/(1 + j).
/// let want = C64::new(1.0, -0.1) * 2.0 * C64::new(0.0, -1.0).exp() / C64::new(1.0, 1.0);
/// assert!((l.eval_jw(10.0) - want).norm() < 1e-14);
/// assert_eq!((&l - &l).dc_gain(), Some(0.0));
/// assert_eq!((2.0 * &g).dc_gain(), Some(4.0));
/// # Ok::<(), seigyo::Error>(())
/// ```
#[derive(Clone, PartialEq)]
pub struct Tf {
    num: QuasiPoly,
    den: QuasiPoly,
}

impl fmt::Debug for Tf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Tf({self})")
    }
}

impl Tf {
    /// `num / den`, normalised; errors on a zero denominator, non-finite coefficients, predictions
    /// (`exp(+T s)`), and on blow-up beyond [`MAX_DEGREE`]/[`MAX_TERMS`].
    pub fn new(num: QuasiPoly, den: QuasiPoly) -> Result<Self> {
        if den.is_zero() {
            return Err(Error::InvalidInput(
                "division by zero: the denominator is identically zero".into(),
            ));
        }
        if !num.is_finite() || !den.is_finite() {
            return Err(Error::InvalidInput(
                "coefficients are not finite (overflow or a non-finite number)".into(),
            ));
        }
        for q in [&num, &den] {
            if q.max_degree() > MAX_DEGREE {
                return Err(Error::InvalidInput(format!(
                    "model degree {} exceeds the limit of {MAX_DEGREE}",
                    q.max_degree()
                )));
            }
            if q.terms().len() > MAX_TERMS {
                return Err(Error::InvalidInput(format!(
                    "model has {} delay terms, more than the limit of {MAX_TERMS}",
                    q.terms().len()
                )));
            }
        }
        if num.is_zero() {
            return Ok(Tf {
                num,
                den: QuasiPoly::from_poly(Poly::constant(1.0)),
            });
        }
        let shift = den.min_delay();
        let (num, den) = if shift > 0.0 {
            (num.shift(-shift), den.shift(-shift))
        } else {
            (num, den)
        };
        if num.min_delay() < 0.0 {
            return Err(Error::InvalidInput(format!(
                "the model predicts the future: it contains exp(+{}*s) (a dead time must be exp(-T*s) with T >= 0)",
                fmt_num(-num.min_delay())
            )));
        }
        Ok(Tf { num, den })
    }

    /// A rational transfer function `num/den` (polynomials in descending powers).
    pub fn rational(num: Poly, den: Poly) -> Result<Self> {
        Self::new(QuasiPoly::from_poly(num), QuasiPoly::from_poly(den))
    }

    /// `num/den * exp(-delay s)`.
    pub fn with_delay(num: Poly, den: Poly, delay: f64) -> Result<Self> {
        crate::delay::check_delay(delay)?;
        Self::new(QuasiPoly::delayed(num, delay), QuasiPoly::from_poly(den))
    }

    /// The constant gain `k`.
    pub fn gain(k: f64) -> Result<Self> {
        Self::rational(Poly::constant(k), Poly::constant(1.0))
    }

    /// The Laplace variable `s`.
    pub fn s() -> Self {
        Tf {
            num: QuasiPoly::from_poly(Poly::s()),
            den: QuasiPoly::from_poly(Poly::constant(1.0)),
        }
    }

    /// A pure delay `exp(-tau s)`.
    pub fn delay(tau: f64) -> Result<Self> {
        Self::with_delay(Poly::constant(1.0), Poly::constant(1.0), tau)
    }

    /// Numerator quasi-polynomial.
    pub fn num(&self) -> &QuasiPoly {
        &self.num
    }

    /// Denominator quasi-polynomial: the characteristic (quasi-)polynomial of the model.
    pub fn den(&self) -> &QuasiPoly {
        &self.den
    }

    /// `Some((num, den, delay))` when the model is rational apart from one input/output delay.
    /// `None` for internal delays and for a numerator with several delays (`exp(-s) + exp(-2*s)`, which is
    /// not one delayed polynomial: it used to come back as the zero numerator).
    pub fn as_rational_delay(&self) -> Option<(&Poly, &Poly, f64)> {
        let (d, td) = self.den.as_single()?;
        if td != 0.0 {
            return None;
        }
        if self.num.is_zero() {
            return Some((&ZERO_POLY, d, 0.0));
        }
        let (n, t) = self.num.as_single()?;
        Some((n, d, t))
    }

    /// The parallel branches `n_k(s)/d(s) exp(-tau_k s)` of a model whose denominator has no delay
    /// (several input/output delays, e.g. `1/(s+1) + exp(-s)/(s+2)`), one per numerator delay, increasing;
    /// `None` with internal delays.
    pub fn io_delay_branches(&self) -> Option<Vec<(Poly, Poly, f64)>> {
        let (d, td) = self.den.as_single()?;
        if td != 0.0 {
            return None;
        }
        Some(
            self.num
                .terms()
                .iter()
                .map(|(t, n)| (n.clone(), d.clone(), *t))
                .collect(),
        )
    }

    /// True if the denominator contains delays (a delay inside a loop).
    pub fn has_internal_delays(&self) -> bool {
        self.den.terms().len() > 1
    }

    /// Every distinct delay of the model, input/output (numerator) and internal (denominator), increasing.
    pub fn delays(&self) -> Vec<f64> {
        let mut d: Vec<f64> = self
            .num
            .delays()
            .into_iter()
            .chain(self.den.delays())
            .filter(|&t| t > 0.0)
            .collect();
        d.sort_by(f64::total_cmp);
        d.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(1.0));
        d
    }

    /// Relative degree `deg D_0 - max_k deg N_k` (negative: improper).
    pub fn relative_degree(&self) -> isize {
        let d0 = self.den.terms()[0].1.degree() as isize;
        d0 - self.num.max_degree() as isize
    }

    /// Proper: no numerator term outgrows the undelayed denominator term, and the denominator is not of
    /// advanced type.
    pub fn is_proper(&self) -> bool {
        self.relative_degree() >= 0 && self.den.classify() != DelayClass::Advanced
    }

    /// Strictly proper.
    pub fn is_strictly_proper(&self) -> bool {
        self.relative_degree() >= 1 && self.den.classify() != DelayClass::Advanced
    }

    /// `G(s)` at a complex point.
    #[inline]
    pub fn eval(&self, s: C64) -> C64 {
        self.num.eval(s) / self.den.eval(s)
    }

    /// `G(jw)`, the delays exact: `exp(-j w tau)`.
    ///
    /// ```
    /// use seigyo::Tf;
    /// // A pure delay: |e^{-j w T}| = 1 and its phase is -w T.
    /// let d = Tf::delay(0.5)?;
    /// let h = d.eval_jw(3.0);
    /// assert!((h.norm() - 1.0).abs() < 1e-15 && (h.arg() + 1.5).abs() < 1e-15);
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    #[inline]
    pub fn eval_jw(&self, w: f64) -> C64 {
        self.num.eval_jw(w) / self.den.eval_jw(w)
    }

    /// The poles: roots of the denominator. With internal delays there are infinitely many; this returns
    /// an error that says so (the characteristic-roots solver computes the rightmost ones).
    ///
    /// ```
    /// use seigyo::{Error, Tf};
    /// // s^2 + 3 s + 2 = (s + 1)(s + 2): poles -1 and -2, rightmost first.
    /// let p = "1/(s^2+3*s+2)".parse::<Tf>()?.poles()?;
    /// assert!((p[0].re + 1.0).abs() < 1e-14 && (p[1].re + 2.0).abs() < 1e-14);
    /// let e = "1/(s+exp(-s))".parse::<Tf>()?.poles().unwrap_err(); // infinitely many
    /// assert!(matches!(&e, Error::Unsupported(m) if m.contains("infinitely many")));
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn poles(&self) -> Result<Vec<C64>> {
        match self.den.as_poly() {
            Some(d) => d.roots(),
            None => Err(Error::Unsupported(format!(
                "the model has internal delays: its poles are the infinitely many roots of the quasi-polynomial {}",
                self.den
            ))),
        }
    }

    /// The zeros: roots of the numerator when it is one delayed polynomial; with several numerator delays
    /// there are infinitely many, and this returns an error that says so.
    ///
    /// ```
    /// use seigyo::Tf;
    /// let z = "(s-1)*exp(-0.2*s)/(s+1)^2".parse::<Tf>()?.zeros()?; // the zero of s - 1
    /// assert_eq!(z.len(), 1);
    /// assert!((z[0].re - 1.0).abs() < 1e-14 && z[0].im == 0.0);
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn zeros(&self) -> Result<Vec<C64>> {
        if self.num.is_zero() {
            return Ok(Vec::new());
        }
        match self.num.as_single() {
            Some((p, _)) => p.roots(),
            None => Err(Error::Unsupported(format!(
                "the numerator {} has several delays: its zeros are infinitely many",
                self.num
            ))),
        }
    }

    /// DC gain `lim_{s->0} G(s)`, exact: by L'Hôpital on the quasi-polynomials when both vanish at 0.
    /// `None` when the limit is infinite (an integrator).
    ///
    /// ```
    /// use seigyo::Tf;
    /// // (1 - e^{-s})/s -> 1 as s -> 0 (L'Hôpital: the derivative of 1 - e^{-s} at 0 is 1).
    /// assert_eq!("(1-exp(-s))/s".parse::<Tf>()?.dc_gain(), Some(1.0));
    /// assert_eq!("1/(s*(s+1))".parse::<Tf>()?.dc_gain(), None); // an integrator
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn dc_gain(&self) -> Option<f64> {
        if self.num.is_zero() {
            return Some(0.0);
        }
        let lim = 64.min(self.num.max_degree().max(self.den.max_degree()) + 2);
        let first = |q: &QuasiPoly| {
            (0..=lim)
                .map(|k| (k, q.derivative_at_zero(k)))
                .find(|(_, v)| *v != 0.0)
        };
        let (kn, vn) = first(&self.num)?;
        let (kd, vd) = first(&self.den)?;
        match kn.cmp(&kd) {
            core::cmp::Ordering::Greater => Some(0.0),
            core::cmp::Ordering::Equal => Some(vn / vd),
            core::cmp::Ordering::Less => None,
        }
    }

    /// Near-common-factor cancellation (`minreal`) of a model that is rational apart from one I/O delay:
    /// a pole and a zero within `tol * max(1, |p|)` cancel. Returns the reduced model and the cancelled roots.
    ///
    /// ```
    /// use seigyo::Tf;
    /// // (s + 1)/((s + 1)(s + 2)) = 1/(s + 2): the factor s + 1 cancels, the DC gain 1/2 stays.
    /// let (g, cancelled) = "(s+1)/(s^2+3*s+2)".parse::<Tf>()?.minreal(1e-9)?;
    /// assert_eq!(cancelled.len(), 1);
    /// assert!((cancelled[0].re + 1.0).abs() < 1e-12);
    /// assert_eq!(g.den().as_poly().unwrap().degree(), 1);
    /// assert!((g.dc_gain().unwrap() - 0.5).abs() < 1e-15);
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn minreal(&self, tol: f64) -> Result<(Tf, Vec<C64>)> {
        let (n, d, t) = self.as_rational_delay().ok_or_else(|| {
            Error::Unsupported(
                "minreal needs a model that is rational apart from one input/output delay".into(),
            )
        })?;
        let (n2, d2, c) = cancel_common_roots(n, d, tol)?;
        Ok((Tf::with_delay(n2, d2, t)?, c))
    }

    /// Unity negative feedback `G / (1 + G)`.
    pub fn feedback_unity(&self) -> Result<Tf> {
        self.feedback(&Tf::gain(1.0)?)
    }

    /// Negative feedback `G / (1 + G H)` = `N_g D_h / (D_g D_h + N_g N_h)`: the closed-loop denominator is
    /// the characteristic quasi-polynomial, delays included.
    ///
    /// ```
    /// use seigyo::Tf;
    /// // 1/(s+1) under the feedback gain 2: 1/(s + 1 + 2) = 1/(s + 3).
    /// let g: Tf = "1/(s+1)".parse()?;
    /// let cl = g.feedback(&Tf::gain(2.0)?)?;
    /// assert_eq!(cl.den().as_poly().unwrap().coeffs(), &[1.0, 3.0]);
    /// // With a delay the characteristic equation keeps it: s + 1 + exp(-s) (seed 002 eq. 12 with a = K = 1).
    /// let cl = "exp(-s)/(s+1)".parse::<Tf>()?.feedback_unity()?;
    /// assert!(cl.has_internal_delays() && cl.dc_gain() == Some(0.5));
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    pub fn feedback(&self, h: &Tf) -> Result<Tf> {
        let num = &self.num * &h.den;
        let den = &(&self.den * &h.den) + &(&self.num * &h.num);
        if den.is_zero() {
            return Err(Error::InvalidInput(
                "feedback: 1 + G*H is identically zero (an algebraic loop with no solution)".into(),
            ));
        }
        Tf::new(num, den)
    }

    /// `G^k` for an integer `k` (negative: inverse).
    pub fn powi(&self, k: i32) -> Result<Tf> {
        let base = if k < 0 { self.inv()? } else { self.clone() };
        let mut acc = Tf::gain(1.0)?;
        for _ in 0..k.unsigned_abs() {
            acc = acc.mul(&base)?;
        }
        Ok(acc)
    }

    /// `1 / G`.
    pub fn inv(&self) -> Result<Tf> {
        if self.num.is_zero() {
            return Err(Error::InvalidInput(
                "division by zero: the divisor is identically zero".into(),
            ));
        }
        Tf::new(self.den.clone(), self.num.clone())
    }

    /// `G1 + G2` (common denominator kept when the denominators are equal).
    pub fn add(&self, o: &Tf) -> Result<Tf> {
        if self.den == o.den {
            return Tf::new(&self.num + &o.num, self.den.clone());
        }
        Tf::new(
            &(&self.num * &o.den) + &(&o.num * &self.den),
            &self.den * &o.den,
        )
    }

    /// `G1 - G2`.
    pub fn sub(&self, o: &Tf) -> Result<Tf> {
        self.add(&o.neg())
    }

    /// `-G`.
    pub fn neg(&self) -> Tf {
        Tf {
            num: self.num.scale(-1.0),
            den: self.den.clone(),
        }
    }

    /// `G1 G2` (series connection).
    pub fn mul(&self, o: &Tf) -> Result<Tf> {
        Tf::new(&self.num * &o.num, &self.den * &o.den)
    }

    /// `G1 / G2`.
    pub fn div(&self, o: &Tf) -> Result<Tf> {
        if o.num.is_zero() {
            return Err(Error::InvalidInput(
                "division by zero: the divisor is identically zero".into(),
            ));
        }
        Tf::new(&self.num * &o.den, &self.den * &o.num)
    }

    /// Series connection `G2 G1` (signal passes `self` first).
    pub fn series(&self, o: &Tf) -> Result<Tf> {
        o.mul(self)
    }

    /// Parallel connection `G1 + G2`.
    pub fn parallel(&self, o: &Tf) -> Result<Tf> {
        self.add(o)
    }

    /// `k G` (a static gain in series); errors on a non-finite `k`. `k = 0` gives the zero model `0/1`.
    pub fn scale(&self, k: f64) -> Result<Tf> {
        Tf::new(self.num.scale(k), self.den.clone())
    }
}

impl core::str::FromStr for Tf {
    type Err = Error;

    /// Parses the plant-expression grammar of [`crate::expr`] (`"exp(-0.1*s)/(0.1*s+1)"`).
    ///
    /// ```
    /// use seigyo::{Error, Tf};
    /// let g: Tf = "2*exp(-0.1*s)/(0.1*s+1)".parse()?;
    /// // DC gain of K e^{-Ls}/(Ts+1) is K.
    /// assert_eq!(g.dc_gain(), Some(2.0));
    /// let e = "exp(0.1*s)".parse::<Tf>().unwrap_err(); // a prediction is refused, with its column
    /// assert!(matches!(&e, Error::Parse { message, .. } if message.contains("prediction")), "{e:?}");
    /// # Ok::<(), seigyo::Error>(())
    /// ```
    fn from_str(s: &str) -> Result<Tf> {
        crate::expr::parse(s)
    }
}

/// The result of an operator, or the panic that the operator documents (the checked methods return the
/// error instead).
#[track_caller]
fn op_result(r: Result<Tf>, op: &str) -> Tf {
    match r {
        Ok(t) => t,
        Err(e) => panic!("Tf operator {op}: {e} (the method Tf::{op} returns this as an error)"),
    }
}

/// Binary operators between transfer functions, for every combination of owned and borrowed operands
/// (the pattern of nalgebra's and faer's matrix operators: the borrowed form does the work).
macro_rules! tf_binop {
    ($trait:ident, $f:ident, $doc:literal) => {
        impl core::ops::$trait<&Tf> for &Tf {
            type Output = Tf;
            #[doc = $doc]
            ///
            /// # Panics
            /// When the exact result cannot be represented: a coefficient overflows to a non-finite value or
            /// the result outgrows [`MAX_DEGREE`]/[`MAX_TERMS`]. The method of the same name
            #[doc = concat!("([`Tf::", stringify!($f), "`]) returns these cases as an [`Error`].")]
            #[track_caller]
            fn $f(self, rhs: &Tf) -> Tf {
                op_result(Tf::$f(self, rhs), stringify!($f))
            }
        }
        impl core::ops::$trait<Tf> for &Tf {
            type Output = Tf;
            #[doc = $doc]
            #[track_caller]
            fn $f(self, rhs: Tf) -> Tf {
                op_result(Tf::$f(self, &rhs), stringify!($f))
            }
        }
        impl core::ops::$trait<&Tf> for Tf {
            type Output = Tf;
            #[doc = $doc]
            #[track_caller]
            fn $f(self, rhs: &Tf) -> Tf {
                op_result(Tf::$f(&self, rhs), stringify!($f))
            }
        }
        impl core::ops::$trait<Tf> for Tf {
            type Output = Tf;
            #[doc = $doc]
            #[track_caller]
            fn $f(self, rhs: Tf) -> Tf {
                op_result(Tf::$f(&self, &rhs), stringify!($f))
            }
        }
        impl core::ops::$trait<f64> for &Tf {
            type Output = Tf;
            #[doc = $doc]
            /// with the constant gain `rhs`.
            #[track_caller]
            fn $f(self, rhs: f64) -> Tf {
                let k = op_result(Tf::gain(rhs), stringify!($f));
                op_result(Tf::$f(self, &k), stringify!($f))
            }
        }
        impl core::ops::$trait<f64> for Tf {
            type Output = Tf;
            #[doc = $doc]
            /// with the constant gain `rhs`.
            #[track_caller]
            fn $f(self, rhs: f64) -> Tf {
                core::ops::$trait::$f(&self, rhs)
            }
        }
        impl core::ops::$trait<&Tf> for f64 {
            type Output = Tf;
            #[doc = $doc]
            /// with the constant gain `self` on the left.
            #[track_caller]
            fn $f(self, rhs: &Tf) -> Tf {
                let k = op_result(Tf::gain(self), stringify!($f));
                op_result(Tf::$f(&k, rhs), stringify!($f))
            }
        }
        impl core::ops::$trait<Tf> for f64 {
            type Output = Tf;
            #[doc = $doc]
            /// with the constant gain `self` on the left.
            #[track_caller]
            fn $f(self, rhs: Tf) -> Tf {
                core::ops::$trait::$f(self, &rhs)
            }
        }
    };
}

tf_binop!(
    Add,
    add,
    "`G1 + G2` (parallel connection), delays exact; `a + b` is [`Tf::add`] without the `Result`."
);
tf_binop!(
    Sub,
    sub,
    "`G1 - G2`, delays exact; `a - b` is [`Tf::sub`] without the `Result`."
);
tf_binop!(
    Mul,
    mul,
    "`G1 G2` (series connection), delays exact; `a * b` is [`Tf::mul`] without the `Result`."
);

impl core::ops::Neg for &Tf {
    type Output = Tf;
    /// `-G` (never fails).
    fn neg(self) -> Tf {
        Tf::neg(self)
    }
}

impl core::ops::Neg for Tf {
    type Output = Tf;
    /// `-G` (never fails).
    fn neg(self) -> Tf {
        Tf::neg(&self)
    }
}

/// Serialised as its expression (its `Display` form, which [`crate::expr::parse`] reads back), as
/// `results.json` writes plants and controllers.
impl serde::Serialize for Tf {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl fmt::Display for Tf {
    /// An expression the parser reads back: `(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)`,
    /// `exp(-0.1*s)/(0.1*s + 1)`, or with internal delays `(num)/((s + 1) + (2)*exp(-0.1*s))`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((n, d, t)) = self.as_rational_delay() {
            let unit_den = d.degree() == 0 && d.leading() == 1.0;
            let unit_num = n.degree() == 0 && n.leading() == 1.0 && t != 0.0;
            if !unit_num {
                if n.raw().iter().filter(|c| **c != 0.0).count() > 1 && (!unit_den || t != 0.0) {
                    write!(f, "(")?;
                    write_poly(f, n, "s")?;
                    write!(f, ")")?;
                } else {
                    write_poly(f, n, "s")?;
                }
            }
            if t != 0.0 {
                if !unit_num {
                    write!(f, "*")?;
                }
                write!(f, "exp(-{}*s)", fmt_num(t))?;
            }
            if !unit_den {
                write!(f, "/(")?;
                write_poly(f, d, "s")?;
                write!(f, ")")?;
            }
            return Ok(());
        }
        write!(f, "({})/({})", self.num, self.den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foptd(k: f64, t: f64, l: f64) -> Tf {
        Tf::with_delay(Poly::constant(k), Poly::new([t, 1.0]), l).unwrap()
    }

    #[test]
    fn feedback_keeps_the_delay_in_the_characteristic_equation() {
        let g = foptd(2.0, 0.1, 0.1);
        let cl = g.feedback_unity().unwrap();
        assert!(cl.has_internal_delays());
        // D + N = 0.1 s + 1 + 2 exp(-0.1 s)
        let terms = cl.den().terms();
        assert_eq!(terms.len(), 2);
        assert_eq!(terms[0].1.coeffs(), &[0.1, 1.0]);
        assert_eq!((terms[1].0, terms[1].1.coeffs()), (0.1, &[2.0][..]));
        for w in [0.0, 0.7, 13.0, 400.0] {
            let l = g.eval_jw(w);
            assert!((cl.eval_jw(w) - l / (1.0 + l)).norm() < 1e-14);
        }
        assert_eq!(cl.dc_gain(), Some(2.0 / 3.0));
    }

    #[test]
    fn predictions_and_zero_denominators_are_refused() {
        let e = Tf::delay(1.0).unwrap().inv().err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("predicts the future")),
            "{e:?}"
        );
        let e = Tf::delay(-0.1).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("exp(0.1*s) is a prediction")),
            "{e:?}"
        );
        let z = Tf::s().sub(&Tf::s()).unwrap();
        let e = Tf::gain(1.0).unwrap().div(&z).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("division by zero")),
            "{e:?}"
        );
        let e = Tf::gain(-1.0).unwrap().feedback_unity().err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("identically zero")),
            "{e:?}"
        );
    }

    #[test]
    fn dc_gain_limits() {
        let integ = Tf::rational(Poly::constant(1.0), Poly::s()).unwrap();
        assert_eq!(integ.dc_gain(), None);
        // (1 - exp(-s))/s -> 1 as s -> 0 (L'Hôpital on a quasi-polynomial)
        let q = QuasiPoly::from_terms(vec![
            (0.0, Poly::constant(1.0)),
            (1.0, Poly::constant(-1.0)),
        ]);
        let g = Tf::new(q, QuasiPoly::from_poly(Poly::s())).unwrap();
        assert_eq!(g.dc_gain(), Some(1.0));
        assert_eq!(Tf::s().dc_gain(), Some(0.0));
    }

    #[test]
    fn display() {
        let g = Tf::rational(Poly::new([2.125, 3.15]), Poly::new([0.25, 1.25, 1.0, 0.0])).unwrap();
        assert_eq!(g.to_string(), "(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)");
        assert_eq!(foptd(1.0, 0.1, 0.1).to_string(), "exp(-0.1*s)/(0.1*s + 1)");
        assert_eq!(
            Tf::with_delay(Poly::constant(0.4), Poly::constant(1.0), 0.008)
                .unwrap()
                .to_string(),
            "0.4*exp(-0.008*s)"
        );
    }

    /// Issue 13 item 5: a numerator with two delays and no delay-free part is kept and shown (it printed
    /// `0/(s + 1)`): `(exp(-s) + exp(-2 s))/(s + 1)` at s = 0 is 2 (hand evaluation).
    #[test]
    fn several_numerator_delays_are_kept() {
        let g = crate::expr::parse("(exp(-s)+exp(-2*s))/(s+1)").unwrap();
        assert!(g.as_rational_delay().is_none());
        let shown = g.to_string();
        assert_eq!(shown, "(exp(-1*s) + exp(-2*s))/(s + 1)");
        let back = crate::expr::parse(&shown).unwrap();
        assert_eq!(back, g);
        assert_eq!(g.dc_gain(), Some(2.0));
        let b = g.io_delay_branches().unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!((b[0].2, b[1].2), (1.0, 2.0));
        // 1/(s+1) + exp(-s)/(s+2): two branches over the common denominator (s+1)(s+2).
        let g = crate::expr::parse("1/(s+1)+exp(-s)/(s+2)").unwrap();
        assert!(g.as_rational_delay().is_none());
        let b = g.io_delay_branches().unwrap();
        assert_eq!(b[0].0.coeffs(), &[1.0, 2.0]);
        assert_eq!(b[1].0.coeffs(), &[1.0, 1.0]);
        assert_eq!(b[0].1.coeffs(), &[1.0, 3.0, 2.0]);
    }
}
