//! Hammarling's method: the Cholesky-type factor `U` of the solution `X = U U^H` of a Lyapunov or Stein
//! equation with a positive semidefinite right-hand side, computed directly, without forming `X` (S. J.
//! Hammarling, "Numerical solution of the stable, non-negative definite Lyapunov equation", IMA J. Numer.
//! Anal. 2, 1982; the Stein form: Hammarling, Systems & Control Letters 17, 1991). A small singular value of
//! the factor is then known to about `eps ||U||`, where a factor taken from a computed `X` is only known to
//! `sqrt(eps ||X||)`: the difference between a zero Hankel singular value of `1e-15 σ_1` and one of
//! `1e-6 σ_1`.
//!
//! On the complex Schur form `T` (upper triangular) the method is a scalar recurrence. With
//! `T = [T11 t; 0 τ]`, `B = [B1; r]` (`r` the last row) and `U = [U1 u; 0 ν]`, the equation
//! `T X + X T^H + B B^H = 0` splits into
//!
//! - `ν = |r| / sqrt(−2 Re τ)`,
//! - `(T11 + τ̄ I) u = −ν t − sqrt(−2 Re τ) B1 ρ^H` with `ρ = r/|r|`,
//! - the same equation for `(T11, U1)` with `B1 ← B1 − sqrt(−2 Re τ) u ρ`,
//!
//! and `T X T^H − X + B B^H = 0` (with `s = sqrt(1 − |τ|^2)`) into
//!
//! - `ν = |r| / s`,
//! - `(τ̄ T11 − I) u = −τ̄ ν t − s B1 ρ^H`,
//! - the same equation for `(T11, U1)` with `B1 ← B1 + (s w − (1 + τ) z) ρ`, `w = T11 u + ν t`,
//!   `z = B1 ρ^H`,
//!
//! each derived by expanding the blocks of `U U^H` (the last two by checking that the `(1,1)` block's
//! remainder is `B̂ B̂^H`); `r = 0` gives `ν = 0`, `u = 0`, `B1` unchanged. The complex Schur form comes from
//! the real one by a unitary 2×2 rotation of each complex-pair block onto its eigenvector. Hand-written:
//! neither faer nor any Rust crate has it.

use faer::{Mat, MatRef};

use crate::error::{Error, Result};
use crate::linalg::C64;

/// A complex dense matrix, row-major.
struct Cm {
    m: usize,
    v: Vec<C64>,
}

impl Cm {
    fn zeros(n: usize, m: usize) -> Cm {
        Cm {
            m,
            v: vec![C64::new(0.0, 0.0); n * m],
        }
    }
    fn at(&self, i: usize, j: usize) -> C64 {
        self.v[i * self.m + j]
    }
    fn set(&mut self, i: usize, j: usize, x: C64) {
        self.v[i * self.m + j] = x;
    }
}

/// The complex Schur form `A = Z T Z^H` from the real one `A = U T_r U^T`: each 2×2 block `S` of `T_r`
/// with complex eigenvalues is rotated by the unitary `G = [x, y]`, `x` the unit eigenvector of `S` for the
/// eigenvalue with positive imaginary part (`x ∝ [s12; λ − s11]`, `s12 ≠ 0` for a complex pair), `y ⊥ x`,
/// so that `G^H S G = [λ *; 0 λ̄]`.
fn complex_schur(u: MatRef<'_, f64>, t: MatRef<'_, f64>) -> (Cm, Cm) {
    let n = t.nrows();
    let mut tc = Cm::zeros(n, n);
    let mut z = Cm::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            tc.set(i, j, C64::new(t[(i, j)], 0.0));
            z.set(i, j, C64::new(u[(i, j)], 0.0));
        }
    }
    let mut k = 0;
    while k + 1 < n {
        if t[(k + 1, k)] == 0.0 {
            k += 1;
            continue;
        }
        let (a, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        let tr = 0.5 * (a + d);
        let disc = 0.25 * (a - d) * (a - d) + b * c;
        if disc >= 0.0 || b == 0.0 {
            // real eigenvalues in a 2×2 block (not standardized): leave it; the recurrence below then
            // sees a nonzero subdiagonal, which `factor` refuses
            k += 2;
            continue;
        }
        let lam = C64::new(tr, (-disc).sqrt());
        let (mut x1, mut x2) = (C64::new(b, 0.0), lam - a);
        let nx = (x1.norm_sqr() + x2.norm_sqr()).sqrt();
        x1 /= nx;
        x2 /= nx;
        // G = [[x1, -conj(x2)], [x2, conj(x1)]]
        let g = [[x1, -x2.conj()], [x2, x1.conj()]];
        // T <- G^H T (rows k, k+1)
        for j in 0..n {
            let (p, q) = (tc.at(k, j), tc.at(k + 1, j));
            tc.set(k, j, g[0][0].conj() * p + g[1][0].conj() * q);
            tc.set(k + 1, j, g[0][1].conj() * p + g[1][1].conj() * q);
        }
        // T <- T G, Z <- Z G (columns k, k+1)
        for m in [&mut tc, &mut z] {
            for i in 0..n {
                let (p, q) = (m.at(i, k), m.at(i, k + 1));
                m.set(i, k, p * g[0][0] + q * g[1][0]);
                m.set(i, k + 1, p * g[0][1] + q * g[1][1]);
            }
        }
        tc.set(k + 1, k, C64::new(0.0, 0.0));
        k += 2;
    }
    (z, tc)
}

/// The real factor `L` (`n × n`) with `L L^T = X` for `A X + X A^T + B B^T = 0` (continuous) or
/// `A X A^T − X + B B^T = 0` (discrete), given the real Schur form `A = U T U^T` of a stable `A` (module
/// docs). `X = Z U_c U_c^H Z^H` with the complex factor `L_c = Z U_c`; `X` real means
/// `X = Re L_c Re L_c^T + Im L_c Im L_c^T = F F^T`, `F = [Re L_c, Im L_c]`, compressed to `n` columns by the
/// QR factorization `F^T = Q R`, `L = R^T`.
pub(crate) fn factor(
    u: MatRef<'_, f64>,
    t: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    discrete: bool,
) -> Result<Mat<f64>> {
    let (n, m) = (t.nrows(), b.ncols());
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let (z, tc) = complex_schur(u, t);
    for k in 0..n.saturating_sub(1) {
        if tc.at(k + 1, k) != C64::new(0.0, 0.0) {
            return Err(Error::Numerical(
                "Gramian factor: the Schur form has a 2×2 block with real eigenvalues".into(),
            ));
        }
    }
    // W = Z^H B (n × m), the right-hand side, reduced from the bottom
    let mut w = Cm::zeros(n, m);
    for i in 0..n {
        for j in 0..m {
            let mut s = C64::new(0.0, 0.0);
            for k in 0..n {
                s += z.at(k, i).conj() * b[(k, j)];
            }
            w.set(i, j, s);
        }
    }
    let mut uc = Cm::zeros(n, n);
    let mut rho = vec![C64::new(0.0, 0.0); m];
    let mut zv = vec![C64::new(0.0, 0.0); n];
    let mut uv = vec![C64::new(0.0, 0.0); n];
    for k in (0..n).rev() {
        let tau = tc.at(k, k);
        let nr = (0..m).map(|j| w.at(k, j).norm_sqr()).sum::<f64>().sqrt();
        let scale = if discrete {
            1.0 - tau.norm_sqr()
        } else {
            -2.0 * tau.re
        };
        if !(scale > 0.0) {
            return Err(Error::Unsupported(format!(
                "Gramian factor: the pole {tau} is not stable"
            )));
        }
        let sq = scale.sqrt();
        let nu = nr / sq;
        uc.set(k, k, C64::new(nu, 0.0));
        if nr == 0.0 || k == 0 {
            continue;
        }
        for j in 0..m {
            rho[j] = w.at(k, j) / nr;
        }
        // z = B1 ρ^H
        for i in 0..k {
            let mut s = C64::new(0.0, 0.0);
            for j in 0..m {
                s += w.at(i, j) * rho[j].conj();
            }
            zv[i] = s;
        }
        // right-hand side, then back substitution with the upper-triangular (T11 + τ̄ I) or (τ̄ T11 − I)
        let tb = tau.conj();
        for i in 0..k {
            uv[i] = if discrete {
                -(tb * tc.at(i, k) * nu) - zv[i] * sq
            } else {
                -(tc.at(i, k) * nu) - zv[i] * sq
            };
        }
        for i in (0..k).rev() {
            let mut s = uv[i];
            for j in i + 1..k {
                let tij = if discrete {
                    tb * tc.at(i, j)
                } else {
                    tc.at(i, j)
                };
                s -= tij * uv[j];
            }
            let d = if discrete {
                tb * tc.at(i, i) - 1.0
            } else {
                tc.at(i, i) + tb
            };
            uv[i] = s / d;
        }
        for i in 0..k {
            uc.set(i, k, uv[i]);
        }
        // the reduced right-hand side B1
        if discrete {
            // w_vec = T11 u + ν t, B1 += (s w_vec − (1 + τ) z) ρ
            for i in 0..k {
                let mut s = tc.at(i, k) * nu;
                for j in i..k {
                    s += tc.at(i, j) * uv[j];
                }
                let coef = s * sq - (tau + 1.0) * zv[i];
                for j in 0..m {
                    let x = w.at(i, j) + coef * rho[j];
                    w.set(i, j, x);
                }
            }
        } else {
            for i in 0..k {
                let coef = uv[i] * sq;
                for j in 0..m {
                    let x = w.at(i, j) - coef * rho[j];
                    w.set(i, j, x);
                }
            }
        }
    }
    // L_c = Z U_c, F^T = [Re L_c, Im L_c]^T (2n × n), L = R^T
    let mut ft = Mat::<f64>::zeros(2 * n, n);
    for i in 0..n {
        for j in 0..n {
            let mut s = C64::new(0.0, 0.0);
            for k in 0..=j {
                s += z.at(i, k) * uc.at(k, j);
            }
            ft[(j, i)] = s.re;
            ft[(n + j, i)] = s.im;
        }
    }
    let qr = ft.qr();
    let r = qr.thin_R();
    Ok(Mat::from_fn(n, n, |i, j| r[(j, i)]))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::linalg::{Matrix, schur};

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// 400 random stable systems (n 1..14, half discrete, complex pairs and real poles): `L L^T` solves the
    /// equation as the crate's Bartels–Stewart `lyap`/`dlyap` does (1e-10 relative, both checked against
    /// each other, neither against itself); with a block `B` cannot reach (rows `k..n` zero and `A` block
    /// upper triangular, so those states are uncontrollable), the factor's trailing singular values are at
    /// rounding level, 1e-13 of its largest.
    #[test]
    fn factor_solves_the_equation_and_reveals_rank() {
        let mut s = 0x4a33_a11e_u64;
        for trial in 0..400 {
            let discrete = trial % 2 == 1;
            let n = 1 + trial % 14;
            let m = 1 + trial % 3;
            let hidden = if n > 2 && trial % 3 == 0 { n / 3 } else { 0 };
            let mut a = Mat::from_fn(n, n, |_, _| lcg(&mut s));
            for i in n - hidden..n {
                for j in 0..n - hidden {
                    a[(i, j)] = 0.0;
                }
            }
            let ev = crate::linalg::eigenvalues(a.as_ref()).unwrap();
            let a = if discrete {
                let r = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
                Mat::from_fn(n, n, |i, j| a[(i, j)] * 0.9 / r)
            } else {
                let mx = ev.iter().map(|z| z.re).fold(f64::MIN, f64::max);
                Mat::from_fn(n, n, |i, j| a[(i, j)] - if i == j { mx + 0.2 } else { 0.0 })
            };
            let b = Mat::from_fn(n, m, |i, _| if i < n - hidden { lcg(&mut s) } else { 0.0 });
            let am = Matrix::from_mat(a.clone());
            let (u, t) = schur(&am).unwrap();
            let l = factor(u.as_ref(), t.as_ref(), b.as_ref(), discrete).unwrap();
            let x = &l * l.transpose();
            let bb = Matrix::from_mat(&b * b.transpose());
            let x0 = if discrete {
                crate::linalg::dlyap(&am, &bb).unwrap()
            } else {
                crate::linalg::lyap(&am, &bb).unwrap()
            };
            let x0 = x0.as_ref();
            let err = (&x - x0).norm_l2() / x0.norm_l2().max(1e-300);
            assert!(err < 1e-10, "trial {trial}: {err:e}");
            if hidden > 0 {
                let sv = crate::linalg::singular_values(l.as_ref()).unwrap();
                for k in n - hidden..n {
                    assert!(
                        sv[k] <= 1e-13 * sv[0],
                        "trial {trial}: σ_{k} = {:e} σ_1",
                        sv[k] / sv[0]
                    );
                }
            }
        }
    }
}
