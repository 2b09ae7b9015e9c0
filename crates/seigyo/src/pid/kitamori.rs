//! Kitamori partial model matching (seed 001 §4.2.1).

use super::{Pid, Structure, Tuning, TuningWarning};
use crate::error::{Error, Result};
use crate::poly::Poly;
use crate::tf::Tf;

/// Kitamori's standard reference-model coefficients `alpha_2..alpha_5` (Kitamori, Trans. SICE 15, 1979):
/// `1/M(s) = 1 + sigma s + 0.5 (sigma s)^2 + 0.15 (sigma s)^3 + 0.03 (sigma s)^4 + 0.003 (sigma s)^5`.
pub const KITAMORI_ALPHA: [f64; 4] = [0.5, 0.15, 0.03, 0.003];

/// Kitamori partial model matching (seed 001 §4.2.1) for the PID (`C = ki/s + kp + kd s` on the error), PI-D
/// and I-PD structures: the Maclaurin series of the closed loop's `1/T(s)`, delay included, is matched to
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
/// - PI-D (`u = (kp + ki/s)(r - y) - kd s y`): `1/T = 1 + s (a(s) + kd s)/(ki + kp s)`, so
///   `a_0 + (a_1 + kd) s + a_2 s^2 + a_3 s^3 = (ki + kp s)(sigma + alpha_2 sigma^2 s + alpha_3 sigma^3 s^2
///   + alpha_4 sigma^4 s^3)`: `ki = a_0/sigma`, `kp = (a_2 - a_0 alpha_3 sigma^2)/(alpha_2 sigma^2)`,
///   `kd = a_0 alpha_2 sigma + kp sigma - a_1`, and `sigma` solves
///   `a_0 (alpha_2 alpha_4 - alpha_3^2) sigma^3 + alpha_3 a_2 sigma - alpha_2 a_3 = 0`.
///
/// The tests check each design by expanding the designed closed loop and comparing its coefficients.
///
/// ```
/// use seigyo::{approx::denominator_series, pid::{KITAMORI_ALPHA, Structure, kitamori, loops}};
/// // The matching's definition is the truth: the designed closed loop T has 1/T(s) = 1 + sigma s
/// // + alpha_2 sigma^2 s^2 + alpha_3 sigma^3 s^3 + ... (seed 002 eq. 29-32), checked by expanding T.
/// let g = "exp(-0.1*s)/(0.1*s+1)".parse()?;
/// let t = kitamori(&g, Structure::Pid, None, None)?;
/// let inv = denominator_series(&loops(&g, &t.pid, Structure::Pid)?.reference, 3)?;
/// let sigma = inv[1];
/// assert!((inv[0] - 1.0).abs() < 1e-12 && sigma > 0.0);
/// assert!((inv[2] - KITAMORI_ALPHA[0] * sigma.powi(2)).abs() < 1e-9 * sigma.powi(2));
/// assert!((inv[3] - KITAMORI_ALPHA[1] * sigma.powi(3)).abs() < 1e-9 * sigma.powi(3));
/// # Ok::<(), seigyo::Error>(())
/// ```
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
            let gains = |s: f64| {
                (
                    a[1] / s - a[0] * a2,
                    a[0] / s,
                    a[2] / s - a[1] * a2 + a[0] * (a2 * a2 - a3) * s,
                )
            };
            let cubic = || {
                Poly::new([
                    a[0] * (a4 - 2.0 * a2 * a3 + a2 * a2 * a2),
                    a[1] * (a3 - a2 * a2),
                    a[2] * a2,
                    -a[3],
                ])
            };
            let sg = match sigma {
                Some(s) => s,
                None => matching_sigma(&cubic(), &gains, g, "s^3")?,
            };
            let (p, i, d) = gains(sg);
            (p, i, d, sg)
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
        Structure::PiD => {
            let gains = |s: f64| {
                let kp = (a[2] - a[0] * a3 * s * s) / (a2 * s * s);
                (kp, a[0] / s, a[0] * a2 * s + kp * s - a[1])
            };
            let cubic = || Poly::new([a[0] * (a2 * a4 - a3 * a3), 0.0, a3 * a[2], -a2 * a[3]]);
            let sg = match sigma {
                Some(s) => s,
                None => matching_sigma(&cubic(), &gains, g, "s^4")?,
            };
            let (p, i, d) = gains(sg);
            (p, i, d, sg)
        }
        Structure::TwoDof { .. } => {
            return Err(Error::InvalidInput(
                "Kitamori matching is defined for the PID, PI-D and I-PD structures".into(),
            ));
        }
    };
    let mut warnings = Vec::new();
    if kp < 0.0 || ki <= 0.0 || kd < 0.0 {
        warnings.push(TuningWarning::NotPositive { kp, ki, kd });
    }
    let pid = Pid::new(kp, ki, kd, 0.0)?;
    let mut t = Tuning::new(
        pid,
        format!(
            "Kitamori partial model matching ({structure:?}), sigma = {sg}, alpha = [{a2}, {a3}, {a4}]"
        ),
        warnings,
    );
    t.structure = structure;
    Ok(t)
}

/// The smallest positive root of the matching condition whose gains are all positive (else the smallest
/// positive root, with the gains' sign left to the caller's warning).
fn matching_sigma(
    cubic: &Poly,
    gains: &dyn Fn(f64) -> (f64, f64, f64),
    g: &Tf,
    term: &str,
) -> Result<f64> {
    let mut cands: Vec<f64> = cubic
        .real_roots()?
        .into_iter()
        .filter(|x| *x > 0.0)
        .collect();
    cands.sort_by(f64::total_cmp);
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
                "no positive sigma matches the {term} term for {g}: give sigma"
            ))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::parse;
    use crate::pid::loops;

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
            for st in [Structure::Pid, Structure::PiD, Structure::IPd] {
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
        // a structure the method has no setting for is a mistake in the request (exit 2), as a form is
        // in `rule()`
        let e = kitamori(
            &parse("1/(s+1)").unwrap(),
            Structure::TwoDof { b: 0.5, c: 0.0 },
            None,
            None,
        )
        .err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("PID, PI-D and I-PD")),
            "{e:?}"
        );
    }
}
