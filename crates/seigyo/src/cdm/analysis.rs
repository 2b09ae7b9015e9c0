//! CDM analysis of a characteristic polynomial: stability indices, their limits, the equivalent time
//! constant, Manabe's standard form and the coefficient diagram (seed 003 eq. 3-7).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::linalg::C64;
use crate::poly::Poly;

/// `log10` of the span `a_0 tau^n / a_n = prod_{k=1}^{n-1} gamma_k^{n-k}` of the standard form of degree `n`.
pub fn standard_span_decades(n: usize) -> f64 {
    standard_gamma(n)
        .iter()
        .enumerate()
        .map(|(k, g)| (n - 1 - k) as f64 * g.log10())
        .sum()
}

/// Manabe's standard form: `gamma_1 = 2.5`, the others `2`.
pub fn standard_gamma(n: usize) -> Vec<f64> {
    (1..n).map(|i| if i == 1 { 2.5 } else { 2.0 }).collect()
}

/// The coefficient diagram of a characteristic polynomial as data (against `i`, the power of `s`).
#[derive(Clone, Debug, Serialize)]
pub struct Diagram {
    /// `i = 0..n`.
    pub i: Vec<usize>,
    /// `log10 |a_i|` (null where `a_i = 0`).
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub log10_a: Vec<f64>,
    /// `gamma_i` for `i = 1..n-1` (index `i - 1`).
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub gamma: Vec<f64>,
    /// `gamma_i*` for `i = 1..n-1`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub gamma_limit: Vec<f64>,
}

/// The CDM analysis of a characteristic polynomial.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    /// The coefficients, descending (`a_n .. a_0`).
    pub coeffs: Vec<f64>,
    /// `gamma_1 .. gamma_{n-1}`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub gamma: Vec<f64>,
    /// `gamma_1* .. gamma_{n-1}*`.
    #[serde(serialize_with = "crate::serde_util::finite_vec")]
    pub gamma_limit: Vec<f64>,
    /// `tau = a_1/a_0` (s).
    #[serde(serialize_with = "crate::serde_util::finite_or_null")]
    pub tau: f64,
    /// Stability from the roots.
    pub stable: bool,
    /// Lipatov–Sokolov's sufficient condition `gamma_i > 1.12 gamma_i*` for every `i` (then the polynomial
    /// is stable).
    pub sufficient_condition_met: bool,
    /// The necessary condition `gamma_i gamma_{i+1} > 1` (i.e. `a_i a_{i+1} > a_{i-1} a_{i+2}`) for every `i`
    /// (if it fails the polynomial is unstable).
    pub necessary_condition_met: bool,
    /// A plain-words verdict.
    pub verdict: String,
    /// The roots.
    #[serde(serialize_with = "crate::serde_util::complex_vec")]
    pub roots: Vec<C64>,
    /// The diagram.
    pub diagram: Diagram,
}

/// `gamma_i` (`i = 1..n-1`) of descending coefficients.
pub fn stability_indices(desc: &[f64]) -> Vec<f64> {
    let n = desc.len().saturating_sub(1);
    let a = |i: usize| desc[n - i];
    (1..n)
        .map(|i| a(i) * a(i) / (a(i + 1) * a(i - 1)))
        .collect()
}

/// `gamma_i* = 1/gamma_{i+1} + 1/gamma_{i-1}` with `gamma_0 = gamma_n = inf`.
pub fn stability_limits(gamma: &[f64]) -> Vec<f64> {
    let m = gamma.len();
    (0..m)
        .map(|k| {
            let up = if k + 1 < m { 1.0 / gamma[k + 1] } else { 0.0 };
            let down = if k >= 1 { 1.0 / gamma[k - 1] } else { 0.0 };
            up + down
        })
        .collect()
}

/// The polynomial with `a_0`, `tau` and the indices `gamma_1..gamma_{n-1}`, descending:
/// `a_i = a_0 tau^i / prod_{k=1}^{i-1} gamma_k^{i-k}` (from `a_{i+1}/a_i = (a_i/a_{i-1})/gamma_i`).
///
/// Seed 003's eq. (7) writes the product as `prod_{j=1}^{i-1} 1/gamma_{i-j}` — without the exponent `j`;
/// its own expanded form (`a_n = a_0 tau^n/(gamma_1^{n-1} ... gamma_{n-1})`) has it. The compact form is a
/// misprint from `n = 3` on (test `rebuild_from_gamma_and_tau`).
pub fn from_gamma(a0: f64, tau: f64, gamma: &[f64]) -> Poly {
    let n = gamma.len() + 1;
    let mut asc = vec![0.0; n + 1];
    asc[0] = a0;
    if n >= 1 {
        asc[1] = a0 * tau;
    }
    let mut ratio = tau; // a_i/a_{i-1}
    for i in 2..=n {
        ratio /= gamma[i - 2];
        asc[i] = asc[i - 1] * ratio;
    }
    asc.reverse();
    Poly::new(asc)
}

/// Analyses a characteristic polynomial (descending coefficients, degree >= 2, all positive for the
/// indices to mean anything).
///
/// ```
/// use seigyo::cdm::{analyze, from_gamma, standard_gamma};
/// // Manabe's standard form of degree 4 with a0 = tau = 1, gamma = (2.5, 2, 2): by hand a1 = 1,
/// // a2 = a1^2/(gamma_1 a0) = 0.4, a3 = a2^2/(gamma_2 a1) = 0.08, a4 = a3^2/(gamma_3 a2) = 0.008.
/// let p = from_gamma(1.0, 1.0, &standard_gamma(4));
/// let want = [0.008, 0.08, 0.4, 1.0, 1.0];
/// assert!(p.coeffs().iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-15));
/// let a = analyze(&p)?;
/// assert!(a.gamma.iter().zip([2.5, 2.0, 2.0]).all(|(g, w)| (g - w).abs() < 1e-12));
/// assert!((a.tau - 1.0).abs() < 1e-15 && a.stable && a.sufficient_condition_met);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn analyze(p: &Poly) -> Result<Analysis> {
    let desc = p.coeffs().to_vec();
    let n = p.degree();
    if n < 2 {
        return Err(Error::InvalidInput(format!(
            "the coefficient diagram needs a polynomial of degree >= 2, got degree {n}"
        )));
    }
    if desc.iter().any(|c| !c.is_finite()) {
        return Err(Error::InvalidInput(
            "the coefficients must be finite".into(),
        ));
    }
    let gamma = stability_indices(&desc);
    let gamma_limit = stability_limits(&gamma);
    let a = |i: usize| desc[n - i];
    let tau = a(1) / a(0);
    let mut roots = p.roots()?;
    crate::poly::sort_roots(&mut roots);
    let stable = roots.iter().all(|z| z.re < 0.0);
    let positive = desc.iter().all(|c| *c > 0.0) || desc.iter().all(|c| *c < 0.0);
    let sufficient = positive && gamma.iter().zip(&gamma_limit).all(|(g, l)| *g > 1.12 * l);
    let necessary =
        positive && gamma.windows(2).all(|w| w[0] * w[1] > 1.0) && gamma.iter().all(|g| *g > 0.0);
    let verdict = if !positive {
        "not all coefficients have the same sign: unstable (a necessary condition for stability fails)"
            .to_string()
    } else if sufficient {
        format!(
            "stable: every gamma_i exceeds 1.12 gamma_i* (Lipatov-Sokolov sufficient condition); tau = {tau:.6} s"
        )
    } else if !necessary {
        "unstable: gamma_i gamma_{i+1} <= 1 for some i (a_i a_{i+1} <= a_{i-1} a_{i+2})".to_string()
    } else if stable {
        "stable by the roots, though the sufficient condition gamma_i > 1.12 gamma_i* fails somewhere: little margin".to_string()
    } else {
        "unstable by the roots (the conditions on gamma are inconclusive here)".to_string()
    };
    let diagram = Diagram {
        i: (0..=n).collect(),
        log10_a: (0..=n)
            .map(|i| {
                if a(i) != 0.0 {
                    a(i).abs().log10()
                } else {
                    f64::NAN
                }
            })
            .collect(),
        gamma: gamma.clone(),
        gamma_limit: gamma_limit.clone(),
    };
    Ok(Analysis {
        coeffs: desc,
        gamma,
        gamma_limit,
        tau,
        stable,
        sufficient_condition_met: sufficient,
        necessary_condition_met: necessary,
        verdict,
        roots,
        diagram,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seed 003 eq. (4): for `s^2 + 2 zeta wn s + wn^2`, `gamma_1 = 4 zeta^2`; eq. (6)/(7) rebuild the
    /// polynomial; the seed's compact product (without the exponent) does not.
    #[test]
    fn rebuild_from_gamma_and_tau() {
        let (z, wn) = (0.6, 3.0);
        let a = analyze(&Poly::new([1.0, 2.0 * z * wn, wn * wn])).unwrap();
        assert!((a.gamma[0] - 4.0 * z * z).abs() < 1e-14);
        let p = Poly::new([0.01, 0.3, 2.0, 7.0, 5.0, 1.5]);
        let an = analyze(&p).unwrap();
        let q = from_gamma(1.5, an.tau, &an.gamma);
        for (x, y) in p.coeffs().iter().zip(q.coeffs()) {
            assert!((x - y).abs() < 1e-12 * x.abs(), "{p:?} vs {q:?}");
        }
        // the seed's compact form: a_i = a_0 tau^i prod_{j=1}^{i-1} 1/gamma_{i-j} (no exponent)
        let n = 5;
        let printed_a3 = 1.5 * an.tau.powi(3) / (an.gamma[1] * an.gamma[0]);
        let true_a3 = p.coeff(3);
        assert!(
            (printed_a3 - true_a3).abs() > 0.1 * true_a3,
            "{printed_a3} {true_a3} (n = {n})"
        );
    }

    /// For n = 3 the conditions are exact (Hurwitz: a_2 a_1 > a_3 a_0 iff gamma_1 gamma_2 > 1); the
    /// standard form is stable with the sufficient condition met.
    #[test]
    fn conditions_and_standard_form() {
        for n in 3..=8 {
            let p = from_gamma(1.0, 1.0, &standard_gamma(n));
            let a = analyze(&p).unwrap();
            assert!(
                a.stable && a.sufficient_condition_met && a.necessary_condition_met,
                "{n}"
            );
            for (g, w) in a.gamma.iter().zip(standard_gamma(n)) {
                assert!((g - w).abs() < 1e-12);
            }
        }
        let unstable = analyze(&Poly::new([1.0, 1.0, 1.0, 1.5])).unwrap(); // a2 a1 = 1 < a3 a0 = 1.5
        assert!(!unstable.stable && !unstable.necessary_condition_met);
        let e = analyze(&Poly::new([1.0, 2.0])).err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("degree 1")),
            "{e:?}"
        );
    }
}
