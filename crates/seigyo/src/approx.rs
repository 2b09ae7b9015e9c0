//! Rational approximations of dead time, used only where a method needs a rational model (and then said):
//! Padé approximants of `exp(-T s)` of any orders, `pade(model)` replacing every delay of a model, the
//! approximation error against frequency, and Kitamori's denominator series (the Maclaurin coefficients of
//! `1/G(s)`, delay included).

use serde::Serialize;

use crate::delay::QuasiPoly;
use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;
use crate::tf::Tf;

/// Highest Padé order accepted (beyond it the coefficients under- and overflow long before it helps).
pub const MAX_PADE_ORDER: usize = 60;

/// Coefficients (ascending powers of `x`) of the `[m/n]` Padé approximant `exp(-x) ≈ P(x)/Q(x)`:
/// `p_k = (-1)^k (m+n-k)! m! / ((m+n)! k! (m-k)!)`, `q_k = (m+n-k)! n! / ((m+n)! k! (n-k)!)`
/// (Baker & Graves-Morris, *Padé Approximants*, 2nd ed., §1.2). Computed by the ratio of consecutive terms,
/// which is exact in rational arithmetic and accurate to a few ulps in floating point.
pub fn pade_coefficients(m: usize, n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    if m > MAX_PADE_ORDER || n > MAX_PADE_ORDER {
        return Err(Error::InvalidInput(format!(
            "Padé orders above {MAX_PADE_ORDER} are not supported"
        )));
    }
    if m + n == 0 {
        return Ok((vec![1.0], vec![1.0]));
    }
    let series = |deg: usize, sign: f64| -> Vec<f64> {
        let mut c = vec![0.0; deg + 1];
        c[0] = 1.0;
        for k in 1..=deg {
            // c_k / c_{k-1} = (deg - k + 1) / (k (m + n - k + 1))
            c[k] = c[k - 1] * sign * (deg - k + 1) as f64 / (k as f64 * (m + n - k + 1) as f64);
        }
        c
    };
    Ok((series(m, -1.0), series(n, 1.0)))
}

/// `[m/n]` Padé approximant of `exp(-T s)` as polynomials in `s` (descending), `den` monic in `s^0`
/// (`den(0) = 1`).
///
/// ```
/// // [1/1]: e^{-T s} ~ (1 - T s/2)/(1 + T s/2); [2/2]: (1 - T s/2 + T^2 s^2/12)/(1 + T s/2 + T^2 s^2/12)
/// // (Baker & Graves-Morris §1.2; seed 002 Table 1).
/// let (n, d) = seigyo::approx::pade_delay(0.2, 1, 1)?;
/// assert_eq!((n.coeffs(), d.coeffs()), (&[-0.1, 1.0][..], &[0.1, 1.0][..]));
/// let (n, d) = seigyo::approx::pade_delay(0.2, 2, 2)?;
/// let want_n = [0.04 / 12.0, -0.1, 1.0];
/// assert!(n.coeffs().iter().zip(&want_n).all(|(a, b)| (a - b).abs() < 1e-16));
/// assert!((d.coeffs()[0] - 0.04 / 12.0).abs() < 1e-16 && d.coeffs()[1] == 0.1);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn pade_delay(t: f64, m: usize, n: usize) -> Result<(Poly, Poly)> {
    crate::delay::check_delay(t)?;
    let (p, q) = pade_coefficients(m, n)?;
    let scale = |c: &[f64]| -> Poly {
        let desc: Vec<f64> = (0..c.len())
            .rev()
            .map(|k| c[k] * t.powi(k as i32))
            .collect();
        Poly::new(desc)
    };
    Ok((scale(&p), scale(&q)))
}

/// A model with its delays replaced by Padé approximants.
#[derive(Clone, Debug, Serialize)]
pub struct PadeModel {
    /// The rational approximation.
    #[serde(skip)]
    pub model: Tf,
    /// Its numerator, descending.
    pub num: Vec<f64>,
    /// Its denominator, descending.
    pub den: Vec<f64>,
    /// Numerator and denominator orders of each approximant.
    pub orders: (usize, usize),
    /// The delays that were replaced (s).
    pub delays_replaced_s: Vec<f64>,
    /// Where the approximation is poor.
    pub warnings: Vec<ApproxWarning>,
}

/// What [`pade`] says about its model; serialised as the sentence of its `Display`.
#[derive(Clone, Debug, PartialEq)]
pub enum ApproxWarning {
    /// The model has no delay: nothing was replaced.
    NoDelay,
    /// An `[m/n]` approximant with `m > n` is improper.
    Improper {
        /// Numerator order.
        m: usize,
        /// Denominator order.
        n: usize,
    },
    /// The approximant of `exp(-tau s)` is off by more than 0.1 below the model's fastest dynamics.
    OrderTooLow {
        /// Numerator order.
        m: usize,
        /// Denominator order.
        n: usize,
        /// The (largest) delay replaced (s).
        tau: f64,
        /// Where the error reaches 0.1 (rad/s).
        valid_to_rad_s: f64,
        /// The model's fastest feature frequency (rad/s).
        fastest_rad_s: f64,
    },
    /// Which approximant replaced the delays, and where its error stays below 0.1.
    Replaced {
        /// Numerator order.
        m: usize,
        /// Denominator order.
        n: usize,
        /// `w T` below which `|error| < 0.1`.
        valid_wt: f64,
    },
}

impl core::fmt::Display for ApproxWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ApproxWarning::NoDelay => {
                write!(f, "the model has no delay: nothing was approximated")
            }
            ApproxWarning::Improper { m, n } => write!(
                f,
                "a [{m}/{n}] approximant has more zeros than poles: the approximation is improper"
            ),
            ApproxWarning::OrderTooLow {
                m,
                n,
                tau,
                valid_to_rad_s,
                fastest_rad_s,
            } => write!(
                f,
                "the [{m}/{n}] approximant of exp(-{tau}*s) is off by more than 0.1 beyond w = {valid_to_rad_s:.4} rad/s, below the model's fastest dynamics ({fastest_rad_s:.4} rad/s): raise the order"
            ),
            ApproxWarning::Replaced { m, n, valid_wt } => write!(
                f,
                "exp(-T*s) replaced by the [{m}/{n}] Padé approximant (|error| < 0.1 for w T < {valid_wt:.3})"
            ),
        }
    }
}

crate::serde_util::serialize_as_text!(ApproxWarning);

/// `|exp(-j w T) - P(jw T)/Q(jw T)|` at each frequency: the approximation error as data.
pub fn pade_error(t: f64, m: usize, n: usize, w: &[f64]) -> Result<Vec<f64>> {
    let (p, q) = pade_delay(t, m, n)?;
    Ok(w.iter()
        .map(|&w| {
            let exact = C64::new(0.0, -w * t).exp();
            (exact - p.eval_jw(w) / q.eval_jw(w)).norm()
        })
        .collect())
}

/// The largest `w T` for which the `[n/n]` approximant's error stays below `tol` (found by bisection on
/// the error curve): beyond it the approximation is not meaningful.
pub fn pade_valid_wt(m: usize, n: usize, tol: f64) -> Result<f64> {
    let err = |x: f64| -> Result<f64> { Ok(pade_error(1.0, m, n, &[x])?[0]) };
    let (mut lo, mut hi) = (0.0, 1.0);
    while err(hi)? < tol && hi < 1e4 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if err(mid)? < tol {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// Replaces every delay of `g` by its `[m/n]` Padé approximant (the same orders for each delay), keeping the
/// model's rational part exact. Terms with equal delays share one approximant, so `N/D` with the same delay
/// in both keeps a common denominator that cancels exactly.
///
/// ```
/// use seigyo::{C64, Tf};
/// // e^{-0.2 s}/(s + 1) with the [1/1] approximant: (1 - 0.1 s)/((1 + 0.1 s)(s + 1)).
/// let g: Tf = "exp(-0.2*s)/(s+1)".parse()?;
/// let p = seigyo::approx::pade(&g, 1, None)?;
/// let jw = C64::new(0.0, 3.0);
/// let want = (1.0 - 0.1 * jw) / ((1.0 + 0.1 * jw) * (jw + 1.0));
/// assert!((p.model.eval(jw) - want).norm() < 1e-15);
/// assert_eq!(p.delays_replaced_s, vec![0.2]);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn pade(g: &Tf, n: usize, m: Option<usize>) -> Result<PadeModel> {
    let m = m.unwrap_or(n);
    let delays = g.delays();
    let mut warnings = Vec::new();
    if delays.is_empty() {
        warnings.push(ApproxWarning::NoDelay);
    }
    if m > n {
        warnings.push(ApproxWarning::Improper { m, n });
    }
    let approx: Vec<(f64, Poly, Poly)> = delays
        .iter()
        .map(|&t| pade_delay(t, m, n).map(|(p, q)| (t, p, q)))
        .collect::<Result<_>>()?;
    // q(s) = sum_k p_k(s) e^{-tau_k s} -> sum_k p_k P_k prod_{j != k} Q_j over the union of delays.
    let rationalize = |q: &QuasiPoly| -> Poly {
        let mut acc = Poly::zero();
        for (tau, p) in q.terms() {
            let mut term = p.clone();
            for (t, pp, qq) in &approx {
                let same = (t - tau).abs() <= 1e-12 * t.max(1.0);
                term = if same { &term * pp } else { &term * qq };
            }
            acc = &acc + &term;
        }
        acc
    };
    let num = rationalize(g.num());
    let den = rationalize(g.den());
    let model = Tf::rational(num.clone(), den.clone())?;
    // Meaningfulness: compare the error at the model's own feature frequencies with a tolerance.
    if !delays.is_empty() {
        let tau = delays.iter().cloned().fold(0.0, f64::max);
        let feats = crate::freq::feature_frequencies(&Tf::rational(
            g.num()
                .terms()
                .iter()
                .fold(Poly::zero(), |a, (_, p)| &a + p),
            g.den().terms()[0].1.clone(),
        )?);
        let wmax = feats.iter().cloned().fold(0.0, f64::max);
        let valid = pade_valid_wt(m, n, 0.1)?;
        if wmax * tau > valid {
            warnings.push(ApproxWarning::OrderTooLow {
                m,
                n,
                tau,
                valid_to_rad_s: valid / tau,
                fastest_rad_s: wmax,
            });
        }
        warnings.push(ApproxWarning::Replaced {
            m,
            n,
            valid_wt: valid,
        });
    }
    Ok(PadeModel {
        num: model
            .num()
            .as_poly()
            .map(|p| p.coeffs().to_vec())
            .unwrap_or_default(),
        den: model
            .den()
            .as_poly()
            .map(|p| p.coeffs().to_vec())
            .unwrap_or_default(),
        model,
        orders: (m, n),
        delays_replaced_s: delays,
        warnings,
    })
}

/// Ascending power series of a quasi-polynomial at `s = 0` to `order`:
/// `sum_k p_k(s) sum_j (-tau_k s)^j / j!`.
fn quasi_series(q: &QuasiPoly, order: usize) -> Vec<f64> {
    let mut out = vec![0.0; order + 1];
    for (tau, p) in q.terms() {
        // exp(-tau s) series
        let mut e = vec![0.0; order + 1];
        e[0] = 1.0;
        for j in 1..=order {
            e[j] = e[j - 1] * (-tau) / j as f64;
        }
        for i in 0..=order.min(p.degree()) {
            let pi = p.coeff(i);
            if pi == 0.0 {
                continue;
            }
            for j in 0..=order - i {
                out[i + j] += pi * e[j];
            }
        }
    }
    out
}

/// Kitamori's denominator series: the Maclaurin coefficients `a_0, a_1, ..., a_order` of `1/G(s)`, delay
/// included: `1/G(s) = a_0 + a_1 s + a_2 s^2 + ...` (seed 002 eq. 29; Kitamori, Trans. SICE 15, 1979).
/// Exact (to rounding) for any model, as the quotient of the two quasi-polynomials' series. Fails when
/// `G(0) = 0` (then `1/G` has a pole at the origin and no Maclaurin series).
///
/// ```
/// // 1/G for G = e^{-s}/(s + 1) is (1 + s) e^{s} = 1 + 2 s + (3/2) s^2 + (2/3) s^3 + ...
/// // (the Cauchy product of 1 + s with 1 + s + s^2/2 + s^3/6).
/// let g: seigyo::Tf = "exp(-s)/(s+1)".parse()?;
/// let a = seigyo::approx::denominator_series(&g, 3)?;
/// let want = [1.0, 2.0, 1.5, 2.0 / 3.0];
/// assert!(a.iter().zip(&want).all(|(x, y)| (x - y).abs() < 1e-15));
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn denominator_series(g: &Tf, order: usize) -> Result<Vec<f64>> {
    if order > 200 {
        return Err(Error::InvalidInput(
            "at most 200 terms of the denominator series".into(),
        ));
    }
    let n = quasi_series(g.num(), order);
    let d = quasi_series(g.den(), order);
    if n[0] == 0.0 {
        return Err(Error::Unsupported(format!(
            "G(0) = 0 for {g}: 1/G(s) has a pole at s = 0 and no Maclaurin series"
        )));
    }
    // a = d / n as power series: a_k = (d_k - sum_{i<k} a_i n_{k-i}) / n_0
    let mut a = vec![0.0; order + 1];
    for k in 0..=order {
        let mut acc = d[k];
        for i in 0..k {
            acc -= a[i] * n[k - i];
        }
        a[k] = acc / n[0];
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact rational arithmetic (i128 fractions) for the closed form of the coefficients.
    fn fact(k: u32) -> i128 {
        (1..=k as i128).product::<i128>().max(1)
    }

    fn gcd(a: i128, b: i128) -> i128 {
        if b == 0 { a.abs() } else { gcd(b, a % b) }
    }

    /// Padé coefficients against the closed form `(m+n-k)! m! / ((m+n)! k! (m-k)!)` in exact rational
    /// arithmetic, for every `(m, n)` with `m + n <= 16`; and the defining property: `Q(x) e^{-x} - P(x)`
    /// has no terms below `x^(m+n+1)` (checked with exact rational Taylor coefficients of `e^{-x}`).
    #[test]
    fn pade_coefficients_match_the_closed_form_exactly() {
        for m in 0..=8u32 {
            for n in 0..=8u32 {
                let (p, q) = pade_coefficients(m as usize, n as usize).unwrap();
                let exact = |deg: u32, k: u32| -> (i128, i128) {
                    let num = fact(m + n - k) * fact(deg);
                    let den = fact(m + n) * fact(k) * fact(deg - k);
                    let g = gcd(num, den);
                    (num / g, den / g)
                };
                for k in 0..=m {
                    let (a, b) = exact(m, k);
                    let want = if k % 2 == 1 {
                        -(a as f64) / b as f64
                    } else {
                        a as f64 / b as f64
                    };
                    assert!(
                        (p[k as usize] - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                        "[{m}/{n}] p{k}"
                    );
                }
                for k in 0..=n {
                    let (a, b) = exact(n, k);
                    let want = a as f64 / b as f64;
                    assert!(
                        (q[k as usize] - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                        "[{m}/{n}] q{k}"
                    );
                }
                // Defining property in exact arithmetic: coefficients of Q(x) e^{-x} - P(x) for j <= m+n.
                let l = fact(m + n); // common denominator for all coefficients as integers times 1/(l * j!)
                for j in 0..=(m + n) {
                    // sum_{k<=min(j,n)} q_k (-1)^(j-k)/(j-k)! - p_j, scaled by (m+n)! j!
                    let mut acc: i128 = 0;
                    for k in 0..=j.min(n) {
                        let qk = fact(m + n - k) * fact(n) / (fact(k) * fact(n - k)); // q_k * (m+n)!
                        let term = qk * fact(j) / fact(j - k); // * j!/(j-k)!
                        acc += if (j - k) % 2 == 0 { term } else { -term };
                    }
                    if j <= m {
                        let pj = fact(m + n - j) * fact(m) / (fact(j) * fact(m - j));
                        acc -= if j % 2 == 0 {
                            pj * fact(j)
                        } else {
                            -pj * fact(j)
                        };
                    }
                    assert_eq!(acc, 0, "[{m}/{n}]: coefficient of x^{j} (scale {l})");
                }
            }
        }
    }

    /// Seed 002 Table 1 against the closed form. Every entry holds except one: the [2/3] numerator is printed
    /// `1 - (3/5) x + (1/10) x^2/2!`, but the closed form (and the defining property above) give
    /// `1 - (2/5) x + (1/10) x^2/2!`: a misprint of 2/5 as 3/5.
    #[test]
    fn seed_002_table_1() {
        let check = |m: usize, n: usize, p: &[f64], q: &[f64]| {
            let (pp, qq) = pade_coefficients(m, n).unwrap();
            for (a, b) in pp.iter().zip(p) {
                assert!((a - b).abs() < 1e-15, "[{m}/{n}] num {pp:?} vs {p:?}");
            }
            for (a, b) in qq.iter().zip(q) {
                assert!((a - b).abs() < 1e-15, "[{m}/{n}] den {qq:?} vs {q:?}");
            }
        };
        // (table entries with x^k/k! written out)
        check(1, 1, &[1.0, -0.5], &[1.0, 0.5]);
        check(2, 2, &[1.0, -0.5, 1.0 / 12.0], &[1.0, 0.5, 1.0 / 12.0]);
        check(
            3,
            3,
            &[1.0, -0.5, 0.1, -1.0 / 120.0],
            &[1.0, 0.5, 0.1, 1.0 / 120.0],
        );
        check(0, 1, &[1.0], &[1.0, 1.0]);
        check(1, 2, &[1.0, -1.0 / 3.0], &[1.0, 2.0 / 3.0, 1.0 / 6.0]);
        // [2/3] with the corrected numerator coefficient 2/5 (the seed prints 3/5)
        check(2, 3, &[1.0, -0.4, 0.05], &[1.0, 0.6, 0.15, 1.0 / 60.0]);
        let (p23, _) = pade_coefficients(2, 3).unwrap();
        assert!(
            (p23[1] + 0.6).abs() > 0.1,
            "the seed's 3/5 is not the Padé coefficient"
        );
        check(
            3,
            4,
            &[1.0, -3.0 / 7.0, 1.0 / 14.0, -1.0 / 210.0],
            &[1.0, 4.0 / 7.0, 1.0 / 7.0, 2.0 / 105.0, 1.0 / 840.0],
        );
    }

    #[test]
    fn pade_model_and_error() {
        let g = crate::expr::parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
        let p = pade(&g, 2, None).unwrap();
        // exp(-0.1s) ~ (1 - 0.05 s + s^2/1200)/(1 + 0.05 s + s^2/1200)
        for w in [0.1, 1.0, 5.0] {
            let want = (1.0 - C64::new(0.0, 0.05 * w) - w * w / 1200.0)
                / (1.0 + C64::new(0.0, 0.05 * w) - w * w / 1200.0)
                / C64::new(1.0, 0.1 * w);
            assert!((p.model.eval_jw(w) - want).norm() < 1e-14);
        }
        // pade_valid_wt(2, 2, 0.1) is the w T where |e^{-jx} - P/Q| first reaches 0.1
        assert!(
            p.warnings
                .iter()
                .any(|w| matches!(w, ApproxWarning::Replaced { m: 2, n: 2, .. }))
        );
        // the sentence users read (and JSON carries), pinned as text
        assert_eq!(
            ApproxWarning::Replaced {
                m: 2,
                n: 2,
                valid_wt: 1.23456
            }
            .to_string(),
            "exp(-T*s) replaced by the [2/2] Padé approximant (|error| < 0.1 for w T < 1.235)"
        );
        assert_eq!(
            serde_json::to_string(&ApproxWarning::Improper { m: 3, n: 2 }).unwrap(),
            "\"a [3/2] approximant has more zeros than poles: the approximation is improper\""
        );
        // The error grows with w T; the [n/n] approximant is all-pass (|P/Q| = 1): error <= 2.
        let e = pade_error(1.0, 3, 3, &[0.1, 1.0, 10.0, 100.0]).unwrap();
        assert!(e[0] < 1e-9 && e[1] < 1e-3 && e[2] > 0.1 && e.iter().all(|x| *x <= 2.0 + 1e-12));
        // feedback: the same delay in N and D shares one approximant; the result is exact at w = 0
        let cl = crate::expr::parse("feedback(2*exp(-0.1*s)/(0.1*s+1))").unwrap();
        let pc = pade(&cl, 5, None).unwrap();
        assert!((pc.model.dc_gain().unwrap() - 2.0 / 3.0).abs() < 1e-14);
        assert!((pc.model.eval_jw(3.0) - cl.eval_jw(3.0)).norm() < 1e-8);
    }

    /// Kitamori's series of `K e^{-Ls}/(Ts+1)`: `1/G = (1 + T s) e^{L s}/K`, so
    /// `a_k = (L^k/k! + T L^(k-1)/(k-1)!)/K`.
    #[test]
    fn denominator_series_closed_form() {
        let (k, t, l): (f64, f64, f64) = (2.0, 0.7, 0.3);
        let g = crate::expr::parse(&format!("{k}*exp(-{l}*s)/({t}*s+1)")).unwrap();
        let a = denominator_series(&g, 8).unwrap();
        let f = |j: i32| -> f64 { (1..=j).map(|x| x as f64).product::<f64>() };
        for (j, aj) in a.iter().enumerate() {
            let j = j as i32;
            let want = (l.powi(j) / f(j)
                + if j > 0 {
                    t * l.powi(j - 1) / f(j - 1)
                } else {
                    0.0
                })
                / k;
            // the series division cancels terms of size ~ a_0: rounding relative to that scale
            assert!(
                (aj - want).abs() <= 1e-14 * a[0].abs().max(want.abs()),
                "a{j}: {aj} vs {want}"
            );
        }
        let e = denominator_series(&crate::expr::parse("s/(s+1)").unwrap(), 3).err();
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains("G(0) = 0 for s/(s + 1)")),
            "{e:?}"
        );
    }
}
