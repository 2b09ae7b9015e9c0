//! Quasi-polynomials `q(s) = sum_k p_k(s) exp(-tau_k s)`: the numerators and denominators of transfer
//! functions with exact dead time, and the characteristic equations of loops that contain delays.

use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::{Poly, fmt_num, write_poly};
use core::fmt;

/// Two delays closer than this (relative, with an absolute floor of 1e-12 s) are the same delay, so that
/// `exp(-0.1 s) exp(-0.2 s)` and `exp(-0.3 s)` combine.
const DELAY_MERGE_TOL: f64 = 1e-12;

/// `sum_k p_k(s) exp(-tau_k s)` with distinct `tau_k >= 0` in increasing order and nonzero `p_k`.
///
/// ```
/// use seigyo::{C64, Poly, delay::QuasiPoly};
/// // q(s) = s + 1 + 2 e^{-0.1 s}, the characteristic quasi-polynomial of 2 e^{-0.1 s}/(s + 1) in a loop.
/// let q = QuasiPoly::from_terms(vec![(0.0, Poly::new([1.0, 1.0])), (0.1, Poly::constant(2.0))]);
/// let s = C64::new(0.3, 2.0);
/// let want = s + 1.0 + 2.0 * (-0.1 * s).exp();
/// assert!((q.eval(s) - want).norm() < 1e-15);
/// assert_eq!(q.delays(), vec![0.0, 0.1]);
/// ```
#[derive(Clone, PartialEq, Default)]
pub struct QuasiPoly {
    terms: Vec<(f64, Poly)>,
}

impl fmt::Debug for QuasiPoly {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "QuasiPoly[{self}]")
    }
}

/// How the principal (undelayed) term of a characteristic quasi-polynomial compares with the delayed ones
/// (Bellman & Cooke, *Differential-Difference Equations*, 1963, ch. 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayClass {
    /// No delayed terms: an ordinary polynomial.
    Rational,
    /// Every delayed term has a lower degree than the undelayed one.
    Retarded,
    /// Some delayed term has the same degree as the undelayed one (a delayed direct feedthrough).
    Neutral,
    /// Some delayed term has a higher degree, or there is no undelayed term: not a causal system.
    Advanced,
}

fn same_delay(a: f64, b: f64) -> bool {
    (a - b).abs() <= DELAY_MERGE_TOL * a.abs().max(b.abs()).max(1.0)
}

impl QuasiPoly {
    /// The zero quasi-polynomial.
    pub fn zero() -> Self {
        QuasiPoly { terms: Vec::new() }
    }

    /// A polynomial without delay.
    pub fn from_poly(p: Poly) -> Self {
        Self::from_terms(vec![(0.0, p)])
    }

    /// `p(s) exp(-tau s)`.
    pub fn delayed(p: Poly, tau: f64) -> Self {
        Self::from_terms(vec![(tau, p)])
    }

    /// From `(tau_k, p_k)` pairs in any order; equal delays are merged and zero terms dropped.
    pub fn from_terms(mut terms: Vec<(f64, Poly)>) -> Self {
        terms.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out: Vec<(f64, Poly)> = Vec::with_capacity(terms.len());
        for (tau, p) in terms {
            match out.last_mut() {
                Some((t, q)) if same_delay(*t, tau) => *q = &*q + &p,
                _ => out.push((tau, p)),
            }
        }
        out.retain(|(_, p)| !p.is_zero());
        QuasiPoly { terms: out }
    }

    /// The terms `(tau_k, p_k)`, delays increasing.
    pub fn terms(&self) -> &[(f64, Poly)] {
        &self.terms
    }

    /// True for the zero quasi-polynomial.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// `Some(p)` if this is a polynomial without delay (or zero).
    pub fn as_poly(&self) -> Option<Poly> {
        match self.terms.as_slice() {
            [] => Some(Poly::zero()),
            [(t, p)] if *t == 0.0 => Some(p.clone()),
            _ => None,
        }
    }

    /// `Some((p, tau))` if this is a single term `p(s) exp(-tau s)`.
    pub fn as_single(&self) -> Option<(&Poly, f64)> {
        match self.terms.as_slice() {
            [(t, p)] => Some((p, *t)),
            _ => None,
        }
    }

    /// The smallest delay (0 for the zero quasi-polynomial).
    pub fn min_delay(&self) -> f64 {
        self.terms.first().map(|t| t.0).unwrap_or(0.0)
    }

    /// The delays of the terms.
    pub fn delays(&self) -> Vec<f64> {
        self.terms.iter().map(|t| t.0).collect()
    }

    /// Highest polynomial degree over the terms.
    pub fn max_degree(&self) -> usize {
        self.terms.iter().map(|t| t.1.degree()).max().unwrap_or(0)
    }

    /// `q(s) exp(-tau s)` (tau may be negative: a shift used in normalisation).
    pub fn shift(&self, tau: f64) -> Self {
        let mut terms = self.terms.clone();
        for t in &mut terms {
            t.0 += tau;
            if t.0.abs() <= DELAY_MERGE_TOL * t.0.abs().max(1.0) {
                t.0 = 0.0;
            }
        }
        QuasiPoly { terms }
    }

    /// `k q(s)`.
    pub fn scale(&self, k: f64) -> Self {
        Self::from_terms(self.terms.iter().map(|(t, p)| (*t, p.scale(k))).collect())
    }

    /// `q(s)` at a complex point.
    #[inline]
    pub fn eval(&self, s: C64) -> C64 {
        let mut acc = C64::new(0.0, 0.0);
        for (tau, p) in &self.terms {
            let v = p.eval_c(s);
            acc += if *tau == 0.0 {
                v
            } else {
                v * (-s * *tau).exp()
            };
        }
        acc
    }

    /// `q(jw)` on the imaginary axis.
    #[inline]
    pub fn eval_jw(&self, w: f64) -> C64 {
        let mut acc = C64::new(0.0, 0.0);
        for (tau, p) in &self.terms {
            let v = p.eval_jw(w);
            acc += if *tau == 0.0 {
                v
            } else {
                let (sn, cs) = (w * tau).sin_cos();
                v * C64::new(cs, -sn)
            };
        }
        acc
    }

    /// The derivative `q'(s) = sum_k (p_k' - tau_k p_k) exp(-tau_k s)`.
    pub fn derivative(&self) -> Self {
        Self::from_terms(
            self.terms
                .iter()
                .map(|(t, p)| (*t, &p.derivative() - &p.scale(*t)))
                .collect(),
        )
    }

    /// `q^(k)(0)`, the `k`-th derivative at the origin.
    pub fn derivative_at_zero(&self, k: usize) -> f64 {
        let mut q = self.clone();
        for _ in 0..k {
            q = q.derivative();
        }
        q.terms.iter().map(|(_, p)| p.coeff(0)).sum()
    }

    /// All coefficients finite.
    pub fn is_finite(&self) -> bool {
        self.terms
            .iter()
            .all(|(t, p)| t.is_finite() && p.is_finite())
    }

    /// Classification as a characteristic equation (see [`DelayClass`]).
    pub fn classify(&self) -> DelayClass {
        match self.terms.as_slice() {
            [] => DelayClass::Advanced,
            [(t, _)] if *t == 0.0 => DelayClass::Rational,
            [(t, _), ..] if *t != 0.0 => DelayClass::Advanced,
            [(_, p0), rest @ ..] => {
                let n0 = p0.degree();
                let nmax = rest.iter().map(|(_, p)| p.degree()).max().unwrap_or(0);
                if nmax < n0 {
                    DelayClass::Retarded
                } else if nmax == n0 {
                    DelayClass::Neutral
                } else {
                    DelayClass::Advanced
                }
            }
        }
    }

    /// For a neutral quasi-polynomial, the coefficients `c_k = lead(p_k) / lead(p_0)` of the delayed terms of
    /// the principal degree: the difference operator `1 + sum_k c_k exp(-tau_k s)`. An upper bound of its
    /// spectral radius on the imaginary axis is `sum_k |c_k|`; for a single delay it is exactly `|c_1|`
    /// (Hale & Verduyn Lunel, *Introduction to Functional Differential Equations*, 1993, §9.1).
    pub fn neutral_coefficients(&self) -> Vec<(f64, f64)> {
        let Some((t0, p0)) = self.terms.first() else {
            return Vec::new();
        };
        if *t0 != 0.0 {
            return Vec::new();
        }
        let n0 = p0.degree();
        self.terms[1..]
            .iter()
            .filter(|(_, p)| p.degree() == n0)
            .map(|(t, p)| (*t, p.leading() / p0.leading()))
            .collect()
    }
}

impl core::ops::Add for &QuasiPoly {
    type Output = QuasiPoly;
    fn add(self, o: &QuasiPoly) -> QuasiPoly {
        let mut t = self.terms.clone();
        t.extend(o.terms.iter().cloned());
        QuasiPoly::from_terms(t)
    }
}

impl core::ops::Sub for &QuasiPoly {
    type Output = QuasiPoly;
    fn sub(self, o: &QuasiPoly) -> QuasiPoly {
        self + &o.scale(-1.0)
    }
}

impl core::ops::Mul for &QuasiPoly {
    type Output = QuasiPoly;
    fn mul(self, o: &QuasiPoly) -> QuasiPoly {
        let mut t = Vec::with_capacity(self.terms.len() * o.terms.len());
        for (ta, pa) in &self.terms {
            for (tb, pb) in &o.terms {
                t.push((ta + tb, pa * pb));
            }
        }
        QuasiPoly::from_terms(t)
    }
}

impl fmt::Display for QuasiPoly {
    /// Writes `(s + 1) + (2)*exp(-0.1*s)`, readable by the expression parser.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        for (i, (tau, p)) in self.terms.iter().enumerate() {
            if i > 0 {
                write!(f, " + ")?;
            }
            // A unit coefficient of a delay is left out: `exp(-1*s) + exp(-2*s)`.
            if *tau != 0.0 && p.degree() == 0 && p.leading() == 1.0 {
                write!(f, "exp(-{}*s)", fmt_num(*tau))?;
                continue;
            }
            let multi = self.terms.len() > 1 || *tau != 0.0;
            if multi {
                write!(f, "(")?;
            }
            write_poly(f, p, "s")?;
            if multi {
                write!(f, ")")?;
            }
            if *tau != 0.0 {
                write!(f, "*exp(-{}*s)", fmt_num(*tau))?;
            }
        }
        Ok(())
    }
}

/// The longest dead time a model may be given with (s): the plant expressions' `exp(-T*s)` ([`crate::expr::parse`])
/// and every front end's dead-time field ([`check_dead_time`]) refuse longer ones with one message. Longer
/// delays are not a different model but a different time unit: every computation on them (the roots'
/// chains, the margins' crossings, the simulations' steps) grows with the delay over the plant's time
/// constants, and `exp(-1e9*s)` would take hours.
pub const MAX_DELAY_S: f64 = 1e4;

/// A dead time as a model is given it: finite, nonnegative ([`check_delay`]) and at most [`MAX_DELAY_S`].
///
/// ```
/// use seigyo::delay::{MAX_DELAY_S, check_dead_time};
/// assert_eq!(check_dead_time(0.5)?, 0.5);
/// assert!(check_dead_time(MAX_DELAY_S).is_ok());
/// let e = check_dead_time(1e9).unwrap_err();
/// assert!(e.is_input_error() && e.to_string() == "a dead time must be at most 1e4 s, not 1e9 s");
/// // the expression parser refuses it with the same message (and the column)
/// let e = seigyo::expr::parse("exp(-1e9*s)/(s+1)").unwrap_err();
/// assert!(e.to_string().starts_with("a dead time must be at most 1e4 s, not 1e9 s at column"));
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn check_dead_time(tau: f64) -> Result<f64> {
    let tau = check_delay(tau)?;
    if tau > MAX_DELAY_S {
        return Err(Error::InvalidInput(format!(
            "a dead time must be at most {} s, not {} s",
            sci(MAX_DELAY_S),
            sci(tau)
        )));
    }
    Ok(tau)
}

/// `1e4`, `2.5e9`, `0.5`: powers of ten beyond 1000 written with their exponent.
fn sci(x: f64) -> String {
    if x.abs() >= 1e4 {
        format!("{x:e}")
    } else {
        fmt_num(x)
    }
}

/// Checks that a delay is a finite, nonnegative number.
pub fn check_delay(tau: f64) -> Result<f64> {
    if !tau.is_finite() {
        return Err(Error::InvalidInput(format!("delay {tau} is not finite")));
    }
    if tau < 0.0 {
        return Err(Error::InvalidInput(format!(
            "exp({}*s) is a prediction, not a dead time: a delay must be exp(-T*s) with T >= 0",
            fmt_num(-tau)
        )));
    }
    Ok(tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn algebra_and_evaluation() {
        let a = QuasiPoly::from_terms(vec![
            (0.0, Poly::new([1.0, 1.0])),
            (0.1, Poly::constant(2.0)),
        ]);
        let b = QuasiPoly::delayed(Poly::constant(1.0), 0.2);
        let ab = &a * &b;
        assert_eq!(ab.delays(), vec![0.2, 0.30000000000000004]);
        let s = C64::new(0.3, 2.0);
        assert!((ab.eval(s) - a.eval(s) * b.eval(s)).norm() < 1e-14);
        // merging of numerically equal delays: 0.1 + 0.2 vs 0.3
        let c = &QuasiPoly::delayed(Poly::constant(1.0), 0.3) - &ab;
        assert_eq!(c.terms().len(), 2);
        for w in [0.0, 1.0, 77.0] {
            assert!((a.eval_jw(w) - a.eval(C64::new(0.0, w))).norm() < 1e-13);
        }
        // derivative: d/ds[(s+1) + 2 e^{-0.1 s}] = 1 - 0.2 e^{-0.1 s}
        let d = a.derivative();
        assert!((d.eval(s) - (1.0 - 0.2 * (-s * 0.1).exp())).norm() < 1e-14);
    }

    #[test]
    fn classification() {
        let r = QuasiPoly::from_terms(vec![
            (0.0, Poly::new([1.0, 1.0])),
            (1.0, Poly::constant(2.0)),
        ]);
        assert_eq!(r.classify(), DelayClass::Retarded);
        let n = QuasiPoly::from_terms(vec![
            (0.0, Poly::new([1.0, 1.0])),
            (1.0, Poly::new([0.5, 2.0])),
        ]);
        assert_eq!(n.classify(), DelayClass::Neutral);
        assert_eq!(n.neutral_coefficients(), vec![(1.0, 0.5)]);
        assert_eq!(
            QuasiPoly::from_poly(Poly::new([1.0, 2.0])).classify(),
            DelayClass::Rational
        );
    }
}
