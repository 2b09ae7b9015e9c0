//! Controllability and observability Gramians of stable systems, continuous and discrete, and their
//! square-root factors (python-control's `gram(sys, 'c' | 'o' | 'cf' | 'of')`).
//!
//! - Continuous (`A` Hurwitz): `A P + P A^T + B B^T = 0`, `A^T Q + Q A + C^T C = 0`, i.e.
//!   `P = int_0^inf e^{At} B B^T e^{A^T t} dt`, `Q = int_0^inf e^{A^T t} C^T C e^{At} dt`.
//! - Discrete (`A` Schur-stable): `A P A^T - P + B B^T = 0`, `A^T Q A - Q + C^T C = 0`, i.e.
//!   `P = sum_k A^k B B^T (A^T)^k`.
//!
//! Both Gramians come from **one** real Schur form `A = U T U^T` ([`crate::linalg::schur`]) through their
//! square-root factors `P = R R^T`, `Q = L L^T`, computed by Hammarling's method (IMA J. Numer. Anal. 2,
//! 1982; the Stein form: Syst. Control Lett. 17, 1991; SLICOT `SB03OD` does the same) directly on the Schur
//! form without forming the Gramian (module `hammarling`, the recurrences derived there); `Q`'s through the
//! index reversal `J` (`J_ij = δ_{i, n-1-j}`), `A^T = (U J) T' (U J)^T` with `T' = J T^T J` upper
//! quasi-triangular again. The residual of each Gramian in its original equation is checked. The factor's
//! small singular values are known to about `eps ||L||`, so a zero Hankel singular value of a non-minimal
//! system comes out at rounding level (`1e-14 σ_1`), where a factor taken from a computed Gramian by an
//! eigendecomposition (this module's first method) is only accurate to `sqrt(eps)` and gave `1e-6 σ_1` for
//! an uncontrollable mode near the unit circle. Hand-written: faer has no Lyapunov solver, and the crate's
//! [`crate::linalg::lyap`] computes two Schur forms per equation (four for both Gramians), which the
//! balanced-reduction speed target cannot afford.

use faer::{Mat, MatRef};

mod hammarling;

use crate::error::{Error, Result};
use crate::linalg::{C64, Matrix, schur};
use crate::ss::{Sampling, StateSpace};

/// Which Gramian (python-control's `'c'` and `'o'`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GramianKind {
    /// `P`: `A P + P A^T + B B^T = 0` (continuous), `A P A^T - P + B B^T = 0` (discrete).
    Controllability,
    /// `Q`: `A^T Q + Q A + C^T C = 0` (continuous), `A^T Q A - Q + C^T C = 0` (discrete).
    Observability,
}

/// The controllability or observability Gramian of a stable system (python-control's `gram(sys, 'c')` and
/// `gram(sys, 'o')`, MATLAB's `gram(sys, 'c')`):
///
/// - continuous (`A` Hurwitz): `A P + P A^T + B B^T = 0`, `A^T Q + Q A + C^T C = 0`;
/// - discrete (`A` Schur-stable): `A P A^T - P + B B^T = 0`, `A^T Q A - Q + C^T C = 0`.
///
/// Both from one real Schur form `A = U T U^T` ([`crate::linalg::schur`]) as `R R^T` and `L L^T` of
/// Hammarling's factors ([`gram_factor`], module docs); the residual of the original equation is checked
/// (relative `1e-9`). Fails with [`Error::Unsupported`] naming the pole when the system is not stable (a Gramian of
/// an unstable system is not the integral above), [`Error::InvalidInput`] for a bad sample time.
///
/// ```
/// use seigyo::robust::{GramianKind, gram};
/// use seigyo::ss::{Sampling, StateSpace};
/// // x' = -x + u, y = 2 x: P = int e^{-2t} dt = 1/2, Q = 4/2 = 2
/// let g = StateSpace::from_rows(&[vec![-1.0]], &[vec![1.0]], &[vec![2.0]], &[vec![0.0]])?;
/// let p = gram(&g, Sampling::Continuous, GramianKind::Controllability)?;
/// let q = gram(&g, Sampling::Continuous, GramianKind::Observability)?;
/// assert!((p[(0, 0)] - 0.5).abs() < 1e-15 && (q[(0, 0)] - 2.0).abs() < 1e-15);
/// // discrete x[k+1] = 0.5 x[k] + u[k]: P = sum 0.25^k = 4/3
/// let d = StateSpace::from_rows(&[vec![0.5]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]])?;
/// let p = gram(&d, Sampling::Discrete { ts: 0.1 }, GramianKind::Controllability)?;
/// assert!((p[(0, 0)] - 4.0 / 3.0).abs() < 1e-15);
/// // unstable: refused, naming the pole
/// let u = StateSpace::from_rows(&[vec![1.0]], &[vec![1.0]], &[vec![1.0]], &[vec![0.0]])?;
/// assert!(gram(&u, Sampling::Continuous, GramianKind::Controllability).is_err());
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn gram(sys: &StateSpace, sampling: Sampling, kind: GramianKind) -> Result<Matrix> {
    let g = Gramians::new(sys, sampling, kind.into())?;
    let w = match kind {
        GramianKind::Controllability => g.p,
        GramianKind::Observability => g.q,
    };
    w.map(Matrix::from_mat)
        .ok_or_else(|| Error::Numerical("gram: the Gramian was not computed".into()))
}

/// The square-root factor `L` (`n × n`) of the Gramian, `W = L L^T` (python-control's `gram(sys, 'cf')`
/// and `'of'`, MATLAB's `'cf'`), by Hammarling's method on the Schur form (module docs): computed without
/// forming `W`, so that its small singular values, and the Hankel singular values built from them, are
/// accurate to about `eps ||L||` — a semidefinite Gramian of a non-minimal system gives singular values of
/// `L` at rounding level, not at `sqrt(eps)`. Fails as [`gram`].
///
/// ```
/// use seigyo::robust::{GramianKind, gram, gram_factor};
/// use seigyo::ss::{Sampling, StateSpace};
/// // two states, the second neither reached nor seen: P has rank 1, so L has one zero singular value
/// let g = StateSpace::from_rows(
///     &[vec![-1.0, 0.0], vec![0.0, -2.0]], &[vec![1.0], vec![0.0]], &[vec![1.0, 0.0]], &[vec![0.0]],
/// )?;
/// let l = gram_factor(&g, Sampling::Continuous, GramianKind::Controllability)?;
/// assert_eq!(l.shape(), (2, 2));
/// let sv = l.singular_values()?;
/// assert!((sv[0] - 0.5f64.sqrt()).abs() < 1e-15 && sv[1] == 0.0);
/// let p = gram(&g, Sampling::Continuous, GramianKind::Controllability)?;
/// assert!((&(&l * &l.transpose()) - &p).norm_max() < 1e-15);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn gram_factor(sys: &StateSpace, sampling: Sampling, kind: GramianKind) -> Result<Matrix> {
    let (r, l) = Gramians::factors(sys, sampling)?;
    Ok(Matrix::from_mat(match kind {
        GramianKind::Controllability => r,
        GramianKind::Observability => l,
    }))
}

/// Which Gramians to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Want {
    P,
    Q,
}

impl From<GramianKind> for Want {
    fn from(k: GramianKind) -> Self {
        match k {
            GramianKind::Controllability => Want::P,
            GramianKind::Observability => Want::Q,
        }
    }
}

/// The Gramians of a stable system from one real Schur form of `A`.
pub(crate) struct Gramians {
    /// Controllability Gramian.
    pub p: Option<Mat<f64>>,
    /// Observability Gramian.
    pub q: Option<Mat<f64>>,
}

/// `true` for a discrete sampling; an input error for a sample time that is not finite and positive.
pub(crate) fn is_discrete(sampling: Sampling) -> Result<bool> {
    match sampling {
        Sampling::Continuous => Ok(false),
        Sampling::Discrete { ts } if ts.is_finite() && ts > 0.0 => Ok(true),
        Sampling::Discrete { ts } => Err(Error::InvalidInput(format!(
            "the sample time must be finite and positive, got {ts}"
        ))),
    }
}

/// The eigenvalues of an upper quasi-triangular matrix (its 1×1 and 2×2 diagonal blocks).
pub(crate) fn quasi_triangular_eigenvalues(t: MatRef<'_, f64>) -> Vec<C64> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            let mean = 0.5 * (a + d);
            let disc = 0.25 * (a - d) * (a - d) + b * c;
            if disc < 0.0 {
                let im = (-disc).sqrt();
                out.push(C64::new(mean, im));
                out.push(C64::new(mean, -im));
            } else {
                let r = disc.sqrt();
                out.push(C64::new(mean + r, 0.0));
                out.push(C64::new(mean - r, 0.0));
            }
            i += 2;
        } else {
            out.push(C64::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    out
}

/// Fails with [`Error::Unsupported`] naming the first pole that is not strictly stable.
pub(crate) fn check_stable(poles: &[C64], discrete: bool, what: &str) -> Result<()> {
    for z in poles {
        let unstable = if discrete {
            z.norm() >= 1.0
        } else {
            z.re >= 0.0
        };
        if unstable {
            return Err(Error::Unsupported(format!(
                "{what} needs a stable system ({}), but it has the pole {z}",
                if discrete {
                    "every |pole| < 1"
                } else {
                    "every pole in Re s < 0"
                }
            )));
        }
    }
    Ok(())
}

impl Gramians {
    /// The requested Gramians of `sys` (stable, else an error).
    pub(crate) fn new(sys: &StateSpace, sampling: Sampling, want: Want) -> Result<Self> {
        let discrete = is_discrete(sampling)?;
        Self::from_parts(
            sys.a().as_ref(),
            sys.b().as_ref(),
            sys.c().as_ref(),
            discrete,
            want,
        )
    }

    /// [`Gramians::new`] on faer views: `P = R R^T`, `Q = L L^T` from Hammarling's factors
    /// ([`factor_parts`]), the residual of each in its original equation checked.
    pub(crate) fn from_parts(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        discrete: bool,
        want: Want,
    ) -> Result<Self> {
        let (r, l) = factor_parts(a, b, c, discrete, want != Want::Q, want != Want::P)?;
        let p = match r {
            Some(r) => {
                let p = &r * r.transpose();
                check_lyap_residual(a, p.as_ref(), (b * b.transpose()).as_ref(), discrete, false)?;
                Some(p)
            }
            None => None,
        };
        let q = match l {
            Some(l) => {
                let q = &l * l.transpose();
                check_lyap_residual(a, q.as_ref(), (c.transpose() * c).as_ref(), discrete, true)?;
                Some(q)
            }
            None => None,
        };
        Ok(Gramians { p, q })
    }
}

/// Hammarling's square-root factors `P = R R^T` (when `want_p`) and `Q = L L^T` (when `want_q`), each
/// `n × n`, on one real Schur form `A = U T U^T`; `Q`'s through the index reversal `J` (`J_ij =
/// δ_{i, n-1-j}`): `A^T = (U J) T' (U J)^T` with `T' = J T^T J` upper quasi-triangular again. Fails for an
/// unstable `A` (naming the pole).
pub(crate) fn factor_parts(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
    want_p: bool,
    want_q: bool,
) -> Result<(Option<Mat<f64>>, Option<Mat<f64>>)> {
    let n = a.nrows();
    if n == 0 {
        return Ok((
            want_p.then(|| Mat::zeros(0, 0)),
            want_q.then(|| Mat::zeros(0, 0)),
        ));
    }
    let (u, t) = schur(&Matrix::from_mat(a.to_owned()))?;
    let (u, t) = (u.as_ref(), t.as_ref());
    check_stable(&quasi_triangular_eigenvalues(t), discrete, "a Gramian")?;
    let r = if want_p {
        Some(hammarling::factor(u, t, b, discrete)?)
    } else {
        None
    };
    let l = if want_q {
        let tr = Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
        let uj = Mat::from_fn(n, n, |i, j| u[(i, n - 1 - j)]);
        Some(hammarling::factor(
            uj.as_ref(),
            tr.as_ref(),
            c.transpose(),
            discrete,
        )?)
    } else {
        None
    };
    Ok((r, l))
}

impl Gramians {
    /// The square-root factors `P = R R^T`, `Q = L L^T` (each `n × n`) by Hammarling's method
    /// ([`factor_parts`]), the residual of `R R^T` and `L L^T` in the original equations checked.
    pub(crate) fn factors(sys: &StateSpace, sampling: Sampling) -> Result<(Mat<f64>, Mat<f64>)> {
        let discrete = is_discrete(sampling)?;
        let (a, b, c) = (sys.a().as_ref(), sys.b().as_ref(), sys.c().as_ref());
        let (Some(r), Some(l)) = factor_parts(a, b, c, discrete, true, true)? else {
            return Err(Error::Numerical("Gramian factors: not computed".into()));
        };
        let p = &r * r.transpose();
        check_lyap_residual(a, p.as_ref(), (b * b.transpose()).as_ref(), discrete, false)?;
        let q = &l * l.transpose();
        check_lyap_residual(a, q.as_ref(), (c.transpose() * c).as_ref(), discrete, true)?;
        Ok((r, l))
    }
}

fn fro(m: MatRef<'_, f64>) -> f64 {
    m.norm_l2()
}

/// The residual of `A W + W A^T + F` (or `A^T W + W A + F`, `transposed`), or of the Stein form, relative to
/// the size of its terms, must be a few rounding errors (`1e-9`); otherwise the equation is too close to
/// singular (an eigenvalue near the stability boundary) for the computed Gramian to be trusted.
fn check_lyap_residual(
    a: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    f: MatRef<'_, f64>,
    discrete: bool,
    transposed: bool,
) -> Result<()> {
    let aa = if transposed { a.transpose() } else { a };
    let (res, scale) = if discrete {
        let awa = aa * w * aa.transpose();
        (&awa - w + f, fro(awa.as_ref()) + fro(w) + fro(f))
    } else {
        let aw = aa * w;
        (&aw + aw.transpose() + f, 2.0 * fro(aw.as_ref()) + fro(f))
    };
    let r = fro(res.as_ref());
    if r <= 1e-9 * scale.max(f64::MIN_POSITIVE) {
        return Ok(());
    }
    Err(Error::Numerical(format!(
        "Gramian: Lyapunov residual {r:.1e} relative to {scale:.1e} (ill-conditioned: a pole close to the stability boundary)"
    )))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// The quasi-triangular solvers against the crate's `lyap`/`dlyap` (two Schur forms per equation).
    #[test]
    fn against_linalg_lyap() {
        let mut s = 7u64;
        for case in 0..200 {
            let n = 1 + case % 9;
            let discrete = case % 2 == 1;
            let a = Mat::from_fn(n, n, |_, _| lcg(&mut s));
            // stabilize: shift (continuous) or scale (discrete)
            let ev = crate::linalg::eigenvalues(a.as_ref()).unwrap();
            let a = if discrete {
                let r = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
                Mat::from_fn(n, n, |i, j| a[(i, j)] * 0.95 / r)
            } else {
                let m = ev.iter().map(|z| z.re).fold(f64::MIN, f64::max);
                Mat::from_fn(n, n, |i, j| a[(i, j)] - if i == j { m + 0.1 } else { 0.0 })
            };
            let b = Mat::from_fn(n, 2, |_, _| lcg(&mut s));
            let c = Mat::from_fn(3, n, |_, _| lcg(&mut s));
            let gp = Gramians::from_parts(a.as_ref(), b.as_ref(), c.as_ref(), discrete, Want::P)
                .unwrap();
            let gq = Gramians::from_parts(a.as_ref(), b.as_ref(), c.as_ref(), discrete, Want::Q)
                .unwrap();
            let g = Gramians { p: gp.p, q: gq.q };
            let am = Matrix::from_mat(a.clone());
            let bb = Matrix::from_mat(&b * b.transpose());
            let cc = Matrix::from_mat(c.transpose() * &c);
            let (p0, q0) = if discrete {
                (
                    crate::linalg::dlyap(&am, &bb).unwrap(),
                    crate::linalg::dlyap(&am.transpose(), &cc).unwrap(),
                )
            } else {
                (
                    crate::linalg::lyap(&am, &bb).unwrap(),
                    crate::linalg::lyap(&am.transpose(), &cc).unwrap(),
                )
            };
            let p = Matrix::from_mat(g.p.unwrap());
            let q = Matrix::from_mat(g.q.unwrap());
            assert!(
                (&p - &p0).norm_fro() <= 1e-9 * p0.norm_fro(),
                "case {case} P"
            );
            assert!(
                (&q - &q0).norm_fro() <= 1e-9 * q0.norm_fro(),
                "case {case} Q"
            );
        }
    }
}
