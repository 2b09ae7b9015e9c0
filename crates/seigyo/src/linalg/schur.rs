//! The real Schur form `A = U T U^T` by Householder reduction to Hessenberg form and the Francis
//! implicit double-shift QR iteration with accumulation of `U`.
//!
//! Hand-written because faer 0.24 has no public Schur decomposition (its `real_schur` module is
//! crate-private, `docs/dev/faer-schur.md`); the public QZ route on `(A, I)` that [`super::schur`] used
//! before costs several times more. The algorithm is LAPACK's `DLAHQR` (LAPACK 3.1+): the small-subdiagonal
//! deflation criterion of Ahues & Tisseur (LAPACK Working Note 122, 1997), the "two consecutive small
//! subdiagonals" test for the start of the bulge, exceptional shifts after 10 and 20 iterations without a
//! deflation, and every converged 2×2 block standardized by `DLANV2` (complex pairs as `[[a, b], [c, a]]`
//! with `b c < 0`, real pairs split into two 1×1 blocks by a rotation). See Golub & Van Loan, *Matrix
//! Computations*, 4th ed., §7.4 (Alg. 7.4.2, Householder Hessenberg reduction) and §7.5 (Alg. 7.5.1–7.5.2,
//! the Francis step); LAPACK's documentation of `DLAHQR`, `DLANV2` and `DLARFG`. The same iteration, for
//! eigenvalues only and on row-major input, is [`super::hessenberg_eigenvalues`].
//!
//! Storage is column-major in flat buffers; all work arrays are allocated before the iteration starts.

use crate::error::{Error, Result};

/// Column-major index of `(i, j)` in an `n × n` buffer.
#[inline(always)]
fn ix(n: usize, i: usize, j: usize) -> usize {
    i + j * n
}

/// `DLARFG`: the Householder reflector `H = I - tau v v^T`, `v = [1; x']`, with `H [alpha; x] = [beta; 0]`.
/// Returns `(beta, tau)` and overwrites `x` by the tail of `v`.
fn householder(alpha: f64, x: &mut [f64]) -> (f64, f64) {
    let xnorm = x.iter().fold(0.0f64, |s, &v| s.hypot(v));
    if xnorm == 0.0 {
        return (alpha, 0.0);
    }
    let mut alpha = alpha;
    let mut beta = -alpha.hypot(xnorm).copysign(alpha);
    let safmin = f64::MIN_POSITIVE / f64::EPSILON;
    let mut knt = 0;
    if beta.abs() < safmin {
        let rsafmn = 1.0 / safmin;
        while beta.abs() < safmin && knt < 20 {
            knt += 1;
            x.iter_mut().for_each(|v| *v *= rsafmn);
            beta *= rsafmn;
            alpha *= rsafmn;
        }
        let xnorm = x.iter().fold(0.0f64, |s, &v| s.hypot(v));
        beta = -alpha.hypot(xnorm).copysign(alpha);
    }
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    x.iter_mut().for_each(|v| *v *= scal);
    for _ in 0..knt {
        beta *= safmin;
    }
    (beta, tau)
}

/// Reduces the column-major `n × n` matrix `a` to upper Hessenberg form `H = U^T A U` in place and writes
/// the orthogonal `U` into `u` (Golub & Van Loan, Alg. 7.4.2). `v` and `w` are work arrays of length `n`.
fn hessenberg_with_u(a: &mut [f64], u: &mut [f64], n: usize, v: &mut [f64], w: &mut [f64]) {
    u.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        u[ix(n, i, i)] = 1.0;
    }
    for k in 0..n.saturating_sub(2) {
        // reflector for a[k+1.., k]
        let m = n - k - 1;
        let alpha = a[ix(n, k + 1, k)];
        v[1..m].copy_from_slice(&a[ix(n, k + 2, k)..ix(n, n, k)]);
        let (beta, tau) = householder(alpha, &mut v[1..m]);
        v[0] = 1.0;
        a[ix(n, k + 1, k)] = beta;
        a[ix(n, k + 2, k)..ix(n, n, k)]
            .iter_mut()
            .for_each(|x| *x = 0.0);
        if tau == 0.0 {
            continue;
        }
        let v = &v[..m];
        // left: A[k+1.., k+1..] -= tau v (v^T A)
        for j in k + 1..n {
            let col = &mut a[ix(n, k + 1, j)..ix(n, n, j)];
            let s: f64 = col.iter().zip(v).map(|(x, y)| x * y).sum();
            let s = tau * s;
            col.iter_mut().zip(v).for_each(|(x, y)| *x -= s * y);
        }
        // right on A and U: M[.., k+1..] -= tau (M v) v^T
        for mat in [&mut *a, &mut *u] {
            w.iter_mut().for_each(|x| *x = 0.0);
            for (r, &vr) in v.iter().enumerate() {
                let col = &mat[ix(n, 0, k + 1 + r)..ix(n, n, k + 1 + r)];
                w.iter_mut().zip(col).for_each(|(x, y)| *x += vr * y);
            }
            for (r, &vr) in v.iter().enumerate() {
                let f = tau * vr;
                let col = &mut mat[ix(n, 0, k + 1 + r)..ix(n, n, k + 1 + r)];
                col.iter_mut().zip(w.iter()).for_each(|(x, y)| *x -= f * y);
            }
        }
    }
}

/// `DLANV2`: the Schur factorization of a real 2×2 matrix in standard form,
/// `[[a, b], [c, d]] = [[cs, -sn], [sn, cs]] [[aa, bb], [cc, dd]] [[cs, sn], [-sn, cs]]`, where either
/// `cc = 0` (real eigenvalues `aa`, `dd`) or `aa = dd` and `bb cc < 0` (the complex pair
/// `aa ± sqrt(bb cc)`). Returns `([aa, bb, cc, dd], cs, sn)`.
pub(crate) fn lanv2(a: f64, b: f64, c: f64, d: f64) -> ([f64; 4], f64, f64) {
    const MULTPL: f64 = 4.0;
    let eps = f64::EPSILON;
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let (mut cs, mut sn);
    // safmn2 = 2^floor(log2(safmin / eps) / 2), as LAPACK
    let safmn2 = 2f64.powi(((f64::MIN_POSITIVE / eps).log2() / 2.0) as i32);
    let safmx2 = 1.0 / safmn2;
    let sign = |x: f64| if x >= 0.0 { 1.0 } else { -1.0 };
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        // swap rows and columns
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && sign(b) != sign(c) {
        cs = 1.0;
        sn = 0.0;
    } else {
        let mut temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * sign(b) * sign(c);
        let scale = p.abs().max(bcmax);
        let mut z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * eps {
            // real eigenvalues
            z = p + (scale.sqrt() * z.sqrt()).copysign(p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // complex or (almost) equal real eigenvalues: make the diagonal equal
            let mut count = 0;
            let mut sigma = b + c;
            loop {
                count += 1;
                let scale = temp.abs().max(sigma.abs());
                if scale >= safmx2 {
                    sigma *= safmn2;
                    temp *= safmn2;
                    if count <= 20 {
                        continue;
                    }
                }
                if scale <= safmn2 {
                    sigma *= safmx2;
                    temp *= safmx2;
                    if count <= 20 {
                        continue;
                    }
                }
                break;
            }
            p = 0.5 * temp;
            let tau = sigma.hypot(temp);
            cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            sn = -(p / (tau * cs)) * sign(sigma);
            // [aa bb; cc dd] = [a b; c d] [cs -sn; sn cs]
            let aa = a * cs + b * sn;
            let bb = -a * sn + b * cs;
            let cc = c * cs + d * sn;
            let dd = -c * sn + d * cs;
            // [a b; c d] = [cs sn; -sn cs] [aa bb; cc dd]
            a = aa * cs + cc * sn;
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            d = -bb * sn + dd * cs;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if sign(b) == sign(c) {
                        // real eigenvalues: reduce to upper triangular form
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        let p = (sab * sac).copysign(c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs1 = sab * tau;
                        let sn1 = sac * tau;
                        let t = cs * cs1 - sn * sn1;
                        sn = cs * sn1 + sn * cs1;
                        cs = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs;
                    cs = -sn;
                    sn = t;
                }
            }
        }
    }
    ([a, b, c, d], cs, sn)
}

/// Plane rotation of two strided sequences: `x <- cs x + sn y`, `y <- cs y - sn x` (BLAS `drot`).
#[inline(always)]
fn rot(buf: &mut [f64], x0: usize, y0: usize, stride: usize, len: usize, cs: f64, sn: f64) {
    for k in 0..len {
        let (xi, yi) = (x0 + k * stride, y0 + k * stride);
        let (x, y) = (buf[xi], buf[yi]);
        buf[xi] = cs * x + sn * y;
        buf[yi] = cs * y - sn * x;
    }
}

/// `DLAHQR` with `WANTT = WANTZ = true` on the full range: reduces the column-major upper Hessenberg
/// `h` (`n × n`) to real Schur form `T = Z^T H Z` in place, post-multiplying `z` by the transformations.
/// Returns `Err(i)` (1-based, as LAPACK's `INFO`) if the active block ending at row `i` did not converge
/// within `30 max(10, n)` iterations.
fn lahqr(h: &mut [f64], z: &mut [f64], n: usize) -> std::result::Result<(), usize> {
    if n <= 1 {
        return Ok(());
    }
    // 1-based indexing below mirrors DLAHQR and keeps it checkable against the reference
    let at = |i: usize, j: usize| (i - 1) + (j - 1) * n;
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    const KEXSH: usize = 10;
    // clear out the trash
    for j in 1..n.saturating_sub(2) {
        h[at(j + 2, j)] = 0.0;
        h[at(j + 3, j)] = 0.0;
    }
    if n >= 3 {
        h[at(n, n - 2)] = 0.0;
    }
    let nh = n as f64;
    let safmin = f64::MIN_POSITIVE;
    let ulp = f64::EPSILON;
    let smlnum = safmin * (nh / ulp);
    let (i1, i2) = (1usize, n);
    let itmax = 30 * n.max(10);
    let mut kdefl = 0usize;
    let mut i = n;
    let mut v = [0.0f64; 3];
    while i >= 1 {
        let mut l = 1usize;
        let mut converged = false;
        for _its in 0..=itmax {
            // look for a single small subdiagonal element
            let mut k = i;
            while k > l {
                let hkk1 = h[at(k, k - 1)].abs();
                if hkk1 <= smlnum {
                    break;
                }
                let mut tst = h[at(k - 1, k - 1)].abs() + h[at(k, k)].abs();
                if tst == 0.0 {
                    if k >= 3 {
                        tst += h[at(k - 1, k - 2)].abs();
                    }
                    if k < n {
                        tst += h[at(k + 1, k)].abs();
                    }
                }
                // the conservative small-subdiagonal criterion of Ahues & Tisseur (LAWN 122)
                if hkk1 <= ulp * tst {
                    let hk1k = h[at(k - 1, k)].abs();
                    let ab = hkk1.max(hk1k);
                    let ba = hkk1.min(hk1k);
                    let hkk = h[at(k, k)].abs();
                    let dif = (h[at(k - 1, k - 1)] - h[at(k, k)]).abs();
                    let aa = hkk.max(dif);
                    let bb = hkk.min(dif);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 1 {
                // H(l, l-1) is negligible
                h[at(l, l - 1)] = 0.0;
            }
            // exit when a 1×1 or 2×2 block has split off
            if l + 1 >= i {
                converged = true;
                break;
            }
            kdefl += 1;
            // shifts
            let (h11, h12, h21, h22);
            if kdefl % (2 * KEXSH) == 0 {
                // exceptional shift
                let s = h[at(i, i - 1)].abs() + h[at(i - 1, i - 2)].abs();
                h11 = DAT1 * s + h[at(i, i)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl % KEXSH == 0 {
                // exceptional shift
                let s = h[at(l + 1, l)].abs() + h[at(l + 2, l + 1)].abs();
                h11 = DAT1 * s + h[at(l, l)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else {
                // Wilkinson's double shift: the eigenvalues of the trailing 2×2 block
                h11 = h[at(i - 1, i - 1)];
                h21 = h[at(i, i - 1)];
                h12 = h[at(i - 1, i)];
                h22 = h[at(i, i)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                (rt1r, rt1i, rt2r, rt2i) = (0.0, 0.0, 0.0, 0.0);
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    // complex conjugate shifts
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    // real shifts (use only the one closer to h22, twice)
                    let r1 = tr + rtdisc;
                    let r2 = tr - rtdisc;
                    let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
                        r1 * s
                    } else {
                        r2 * s
                    };
                    rt1r = r;
                    rt2r = r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }
            // look for two consecutive small subdiagonal elements
            let mut m = i - 2;
            loop {
                let h21s0 = h[at(m + 1, m)];
                let s = (h[at(m, m)] - rt2r).abs() + rt2i.abs() + h21s0.abs();
                let h21s = h21s0 / s;
                v[0] = h21s * h[at(m, m + 1)] + (h[at(m, m)] - rt1r) * ((h[at(m, m)] - rt2r) / s)
                    - rt1i * (rt2i / s);
                v[1] = h21s * (h[at(m, m)] + h[at(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[at(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v[0] /= s;
                v[1] /= s;
                v[2] /= s;
                if m == l {
                    break;
                }
                let h00 = h[at(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = v[0].abs()
                    * (h[at(m - 1, m - 1)].abs() + h[at(m, m)].abs() + h[at(m + 1, m + 1)].abs());
                if h00 <= ulp * h01 {
                    break;
                }
                m -= 1;
            }
            // double-shift QR step
            for k in m..i {
                // the first iteration determines a reflection from the vector v; later ones chase the
                // bulge, taking the reflection from column k-1
                let nr = 3.min(i - k + 1);
                if k > m {
                    for (r, vr) in v.iter_mut().enumerate().take(nr) {
                        *vr = h[at(k + r, k - 1)];
                    }
                }
                let (beta, t1) = householder(v[0], &mut v[1..nr]);
                v[0] = beta;
                if k > m {
                    h[at(k, k - 1)] = v[0];
                    h[at(k + 1, k - 1)] = 0.0;
                    if k < i - 1 {
                        h[at(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    // DLAHQR: this instead of H(k, k-1) = -H(k, k-1) avoids a bug when v(2) and v(3)
                    // underflow
                    h[at(k, k - 1)] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    // rows k..k+2 of H, columns k..i2
                    for j in k..=i2 {
                        let sum = h[at(k, j)] + v2 * h[at(k + 1, j)] + v3 * h[at(k + 2, j)];
                        h[at(k, j)] -= sum * t1;
                        h[at(k + 1, j)] -= sum * t2;
                        h[at(k + 2, j)] -= sum * t3;
                    }
                    // columns k..k+2 of H, rows i1..min(k+3, i)
                    let (ck, ck1, ck2) = (at(1, k), at(1, k + 1), at(1, k + 2));
                    for j in i1..=(k + 3).min(i) {
                        let r = j - 1;
                        let sum = h[ck + r] + v2 * h[ck1 + r] + v3 * h[ck2 + r];
                        h[ck + r] -= sum * t1;
                        h[ck1 + r] -= sum * t2;
                        h[ck2 + r] -= sum * t3;
                    }
                    // columns k..k+2 of Z
                    for r in 0..n {
                        let sum = z[ck + r] + v2 * z[ck1 + r] + v3 * z[ck2 + r];
                        z[ck + r] -= sum * t1;
                        z[ck1 + r] -= sum * t2;
                        z[ck2 + r] -= sum * t3;
                    }
                } else if nr == 2 {
                    for j in k..=i2 {
                        let sum = h[at(k, j)] + v2 * h[at(k + 1, j)];
                        h[at(k, j)] -= sum * t1;
                        h[at(k + 1, j)] -= sum * t2;
                    }
                    let (ck, ck1) = (at(1, k), at(1, k + 1));
                    for j in i1..=i {
                        let r = j - 1;
                        let sum = h[ck + r] + v2 * h[ck1 + r];
                        h[ck + r] -= sum * t1;
                        h[ck1 + r] -= sum * t2;
                    }
                    for r in 0..n {
                        let sum = z[ck + r] + v2 * z[ck1 + r];
                        z[ck + r] -= sum * t1;
                        z[ck1 + r] -= sum * t2;
                    }
                }
            }
        }
        if !converged {
            return Err(i);
        }
        if l + 1 == i {
            // a 2×2 block split off: standardize it (DLANV2) and apply the rotation to the rest of H and to Z
            let ([a, b, c, d], cs, sn) = lanv2(
                h[at(i - 1, i - 1)],
                h[at(i - 1, i)],
                h[at(i, i - 1)],
                h[at(i, i)],
            );
            h[at(i - 1, i - 1)] = a;
            h[at(i - 1, i)] = b;
            h[at(i, i - 1)] = c;
            h[at(i, i)] = d;
            if i2 > i {
                // rows i-1 and i, columns i+1..i2
                rot(h, at(i - 1, i + 1), at(i, i + 1), n, i2 - i, cs, sn);
            }
            // columns i-1 and i, rows i1..i-2
            rot(h, at(i1, i - 1), at(i1, i), 1, i - i1 - 1, cs, sn);
            rot(z, at(1, i - 1), at(1, i), 1, n, cs, sn);
        }
        // reset the deflation counter and go on with the active block above
        kdefl = 0;
        if l == 1 {
            break;
        }
        i = l - 1;
    }
    Ok(())
}

/// The real Schur form of the column-major `n × n` matrix `a`: returns `(U, T)` column-major with
/// `A = U T U^T`, `U` orthogonal, `T` upper quasi-triangular with its 2×2 blocks in `DLANV2` standard form
/// (module docs). Fails with [`Error::Numerical`] if the QR iteration needs more than `30 max(10, n)`
/// iterations for one block (`DLAHQR`'s limit).
pub(crate) fn francis_schur(a: &[f64], n: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut t = a.to_vec();
    let mut u = vec![0.0; n * n];
    let mut v = vec![0.0; n];
    let mut w = vec![0.0; n];
    hessenberg_with_u(&mut t, &mut u, n, &mut v, &mut w);
    lahqr(&mut t, &mut u, n).map_err(|i| {
        Error::Numerical(format!(
            "schur: the Francis QR iteration (DLAHQR) did not converge within its limit of {} iterations \
             for the block ending at row {i}",
            30 * n.max(10)
        ))
    })?;
    for j in 0..n {
        for i in j + 2..n {
            t[ix(n, i, j)] = 0.0;
        }
    }
    Ok((u, t))
}

#[cfg(test)]
mod tests;
