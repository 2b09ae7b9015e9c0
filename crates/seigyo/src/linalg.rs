//! Linear algebra: the one home of everything matrix-shaped.
//!
//! Dense factorizations come from [faer] (pinned in the workspace). This module wraps the few calls the
//! core needs so that later Schur, Sylvester and Riccati code has a single place to live. The public type
//! is [`Matrix`] (MATLAB text form, JSON as rows) with its methods (eigenvalues, SVD, solves, inverse,
//! `expm`, `logm`), the Lyapunov and Sylvester solvers and the Riccati solvers ([`care`], [`care_cross`],
//! [`gcare`], [`dare`], [`dare_cross`]); faer types stay inside the crate.
//!
//! Hand-written here, and why:
//! - [`hessenberg_eigenvalues`]: the Francis double-shift QR iteration on an upper Hessenberg matrix
//!   (Wilkinson & Reinsch, *Handbook for Automatic Computation* II, procedure `hqr`; Golub & Van Loan,
//!   *Matrix Computations*, 4th ed., Alg. 7.5.2). faer 0.24 computes the same eigenvalues, but its blocked,
//!   allocation-heavy path costs about 10 µs for a 4×4 companion matrix, and polynomial roots are in the
//!   inner loop of margins, pole placement and the CDM screen optimisation. For small Hessenberg matrices this
//!   routine takes well under a microsecond; if it ever fails to converge the caller falls back to faer.
//! - [`balance`]: Parlett–Reinsch diagonal scaling by powers of two (exact in floating point), applied to
//!   companion matrices before the QR iteration (Parlett & Reinsch, Numer. Math. 13, 1969).
//! - [`hessenberg_reduce`] and [`expm_small`]: the same reason, for the small general matrices of
//!   state-space conversions and discretization (measured: c2d by ZOH of a 6th-order transfer function went
//!   from 23 µs to 13 µs).

mod matrix;
mod riccati;
mod schur;
mod sylvester;

pub(crate) use faer::{Mat, MatRef};
pub use matrix::Matrix;
pub use num_complex::Complex64 as C64;
pub(crate) use riccati::care_ref;
pub use riccati::{
    AXIS_TOL, Care, Dare, GRAPH_TOL, Gcare, GcareOutcome, RESIDUAL_TOL, care, care_cross, dare,
    dare_cross, gcare,
};
pub use sylvester::{dlyap, lyap, schur, sylvester};

use crate::error::{Error, Result};

/// Reduces a dense row-major `n × n` matrix to upper Hessenberg form in place by Householder reflections
/// (Golub & Van Loan, Alg. 7.4.2); similar to the original, so the eigenvalues are kept.
pub fn hessenberg_reduce(a: &mut [f64], n: usize) {
    let mut v = vec![0.0; n];
    for k in 0..n.saturating_sub(2) {
        let alpha: f64 = (k + 1..n)
            .map(|i| a[i * n + k] * a[i * n + k])
            .sum::<f64>()
            .sqrt();
        if alpha == 0.0 {
            continue;
        }
        let x0 = a[(k + 1) * n + k];
        let r = if x0 >= 0.0 { -alpha } else { alpha };
        for i in k + 1..n {
            v[i] = a[i * n + k];
        }
        v[k + 1] -= r;
        let vnorm2: f64 = (k + 1..n).map(|i| v[i] * v[i]).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        // A <- H A, H = I - 2 v v^T / (v^T v), on rows k+1..n
        for j in 0..n {
            let dot: f64 = (k + 1..n).map(|i| v[i] * a[i * n + j]).sum();
            let f = 2.0 * dot / vnorm2;
            for i in k + 1..n {
                a[i * n + j] -= f * v[i];
            }
        }
        // A <- A H, on columns k+1..n
        for i in 0..n {
            let dot: f64 = (k + 1..n).map(|j| a[i * n + j] * v[j]).sum();
            let f = 2.0 * dot / vnorm2;
            for j in k + 1..n {
                a[i * n + j] -= f * v[j];
            }
        }
        for i in k + 2..n {
            a[i * n + k] = 0.0;
        }
    }
}

/// Eigenvalues of a general real square matrix: for small matrices (n <= 48) Householder reduction to
/// Hessenberg form and the Francis QR iteration of [`hessenberg_eigenvalues`]; otherwise (or if that does
/// not converge) faer's nonsymmetric eigensolver.
pub(crate) fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<C64>> {
    let n = a.nrows();
    if a.ncols() == n && n > 0 && n <= 48 {
        let mut h = vec![0.0; n * n];
        let mut finite = true;
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = a[(i, j)];
                finite &= a[(i, j)].is_finite();
            }
        }
        if finite {
            balance(&mut h, n);
            hessenberg_reduce(&mut h, n);
            if let Some(ev) = hessenberg_eigenvalues(&mut h, n) {
                if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                    return Ok(ev);
                }
            }
        }
    }
    eigenvalues_faer(a)
}

/// Eigenvalues by faer's nonsymmetric eigensolver.
pub(crate) fn eigenvalues_faer(a: MatRef<'_, f64>) -> Result<Vec<C64>> {
    if a.nrows() != a.ncols() {
        return Err(Error::InvalidInput(format!(
            "eigenvalues need a square matrix, got {}x{}",
            a.nrows(),
            a.ncols()
        )));
    }
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    if a.as_ref()
        .col_iter()
        .any(|c| c.iter().any(|x| !x.is_finite()))
    {
        return Err(Error::InvalidInput("matrix has non-finite entries".into()));
    }
    a.eigenvalues()
        .map_err(|e| Error::Numerical(format!("eigenvalue iteration failed: {e:?}")))
}

/// Singular values of a real matrix, in nonincreasing order.
pub(crate) fn singular_values(a: MatRef<'_, f64>) -> Result<Vec<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(Vec::new());
    }
    a.singular_values()
        .map_err(|e| Error::Numerical(format!("SVD failed: {e:?}")))
}

/// Full SVD `A = U diag(s) V^T` of a real matrix.
pub(crate) fn svd(a: MatRef<'_, f64>) -> Result<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    let s = a
        .svd()
        .map_err(|e| Error::Numerical(format!("SVD failed: {e:?}")))?;
    let sv = (0..a.nrows().min(a.ncols()))
        .map(|i| s.S().column_vector()[i])
        .collect();
    Ok((s.U().to_owned(), sv, s.V().to_owned()))
}

/// Solves the square system `A x = b` by LU with full pivoting; fails when `A` is numerically singular
/// (reciprocal condition estimate below `rcond_min`).
pub(crate) fn solve(a: MatRef<'_, f64>, b: &[f64], rcond_min: f64) -> Result<Vec<f64>> {
    let n = a.nrows();
    if a.ncols() != n || b.len() != n {
        return Err(Error::InvalidInput("solve: dimension mismatch".into()));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let sv = singular_values(a)?;
    let smax = sv[0];
    let smin = sv[n - 1];
    if !(smax > 0.0) || smin / smax < rcond_min {
        return Err(Error::Numerical(format!(
            "singular linear system (reciprocal condition number {:.3e})",
            if smax > 0.0 { smin / smax } else { 0.0 }
        )));
    }
    use faer::linalg::solvers::Solve;
    let lu = a.full_piv_lu();
    let rhs = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
    let x = lu.solve(&rhs);
    Ok((0..n).map(|i| x[(i, 0)]).collect())
}

/// The minimum-norm least-squares solution of `A x = b` (any shape) by the SVD, singular values below
/// `rcond * s_max` treated as zero; returns `x` and the numerical rank.
pub(crate) fn lstsq(a: MatRef<'_, f64>, b: &[f64], rcond: f64) -> Result<(Vec<f64>, usize)> {
    let (m, n) = (a.nrows(), a.ncols());
    if b.len() != m {
        return Err(Error::InvalidInput("lstsq: dimension mismatch".into()));
    }
    if m == 0 || n == 0 {
        return Ok((vec![0.0; n], 0));
    }
    let (u, s, v) = svd(a)?;
    let smax = s.first().copied().unwrap_or(0.0);
    let mut x = vec![0.0; n];
    let mut rank = 0;
    for (k, &sk) in s.iter().enumerate() {
        if !(sk > rcond * smax) || sk == 0.0 {
            continue;
        }
        rank += 1;
        let c: f64 = (0..m).map(|i| u[(i, k)] * b[i]).sum::<f64>() / sk;
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += c * v[(j, k)];
        }
    }
    Ok((x, rank))
}

/// The inverse of a square matrix by LU with full pivoting; fails when it is numerically singular
/// (reciprocal condition estimate below `rcond_min`).
pub(crate) fn inverse(a: MatRef<'_, f64>, rcond_min: f64) -> Result<Mat<f64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::InvalidInput(
            "inverse: the matrix is not square".into(),
        ));
    }
    if n == 0 {
        // the empty matrix is its own inverse (a static interconnection of zero signals)
        return Ok(Mat::zeros(0, 0));
    }
    let sv = singular_values(a)?;
    let (smax, smin) = (sv[0], sv[n - 1]);
    if !(smax > 0.0) || smin / smax < rcond_min {
        return Err(Error::Numerical(format!(
            "singular matrix (reciprocal condition number {:.3e})",
            if smax > 0.0 { smin / smax } else { 0.0 }
        )));
    }
    use faer::linalg::solvers::Solve;
    Ok(a.full_piv_lu().solve(Mat::<f64>::identity(n, n)))
}

fn fro(m: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)] * m[(i, j)];
        }
    }
    s.sqrt()
}

/// Solves the complex square system `A x = B` (several right-hand sides) by partial-pivoting LU.
pub(crate) fn solve_complex(a: MatRef<'_, C64>, b: MatRef<'_, C64>) -> Mat<C64> {
    use faer::linalg::solvers::Solve;
    a.partial_piv_lu().solve(b)
}

/// Matrix exponential `e^A` by scaling and squaring with the [7/7] Padé approximant (Higham, SIAM J. Matrix
/// Anal. Appl. 26, 2005: for `||A/2^s||_1 <= 0.95` the [7/7] approximant is accurate to double precision).
/// Hand-written because faer 0.24 has no matrix exponential; the arithmetic is [`expm_small`]'s.
pub(crate) fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::InvalidInput("expm needs a square matrix".into()));
    }
    if n >= EXPM_BLOCKED_MIN {
        return expm_blocked(a);
    }
    let flat: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
    let e = expm_small(&flat, n)?;
    Ok(Mat::from_fn(n, n, |i, j| e[i * n + j]))
}

/// From this size on [`expm`] multiplies and solves with faer's blocked kernels (below it the plain loops of
/// [`expm_small`] are faster: `benches/core.rs`, `expm_*`).
pub(crate) const EXPM_BLOCKED_MIN: usize = 24;

/// [`expm`] with faer's matrix products and LU: the same [7/7] Padé scaling and squaring as [`expm_small`].
fn expm_blocked(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    use faer::linalg::solvers::Solve;
    let n = a.nrows();
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm1.is_finite() {
        return Err(Error::InvalidInput("expm: non-finite matrix".into()));
    }
    const THETA7: f64 = 0.95;
    let s = if norm1 > THETA7 {
        (norm1 / THETA7).log2().ceil() as i32
    } else {
        0
    };
    if s > 1000 {
        return Err(Error::Numerical(
            "expm: the matrix norm is too large".into(),
        ));
    }
    let scale = 0.5f64.powi(s);
    let x = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let b = [
        17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
    ];
    let x2 = &x * &x;
    let x4 = &x2 * &x2;
    let x6 = &x4 * &x2;
    let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let inner = Mat::from_fn(n, n, |i, j| {
        b[7] * x6[(i, j)] + b[5] * x4[(i, j)] + b[3] * x2[(i, j)] + b[1] * eye(i, j)
    });
    let u = &x * &inner;
    let v = Mat::from_fn(n, n, |i, j| {
        b[6] * x6[(i, j)] + b[4] * x4[(i, j)] + b[2] * x2[(i, j)] + b[0] * eye(i, j)
    });
    let q = &v - &u;
    let lu = q.partial_piv_lu();
    let mut r = lu.solve(&v + &u);
    if r.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
        return Err(Error::Numerical("expm: singular Padé denominator".into()));
    }
    for _ in 0..s {
        r = &r * &r;
    }
    if r.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
        return Err(Error::Numerical("expm overflowed".into()));
    }
    Ok(r)
}

/// `e^A` for a dense matrix given row-major (`n × n`): [7/7] Padé scaling and squaring with plain loops (for
/// the 5–20-dimensional augmented matrices of time stepping and discretization, faer's general kernels cost
/// several times more than the arithmetic).
pub fn expm_small(a: &[f64], n: usize) -> Result<Vec<f64>> {
    if a.len() != n * n {
        return Err(Error::InvalidInput("expm_small: dimension mismatch".into()));
    }
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[i * n + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm1.is_finite() {
        return Err(Error::InvalidInput("expm: non-finite matrix".into()));
    }
    const THETA7: f64 = 0.95;
    let s = if norm1 > THETA7 {
        (norm1 / THETA7).log2().ceil() as i32
    } else {
        0
    };
    if s > 1000 {
        return Err(Error::Numerical(
            "expm: the matrix norm is too large".into(),
        ));
    }
    let scale = 0.5f64.powi(s);
    let x: Vec<f64> = a.iter().map(|v| v * scale).collect();
    let mm = |p: &[f64], q: &[f64]| -> Vec<f64> {
        let mut r = vec![0.0; n * n];
        for i in 0..n {
            for k in 0..n {
                let pik = p[i * n + k];
                if pik != 0.0 {
                    for j in 0..n {
                        r[i * n + j] += pik * q[k * n + j];
                    }
                }
            }
        }
        r
    };
    let b = [
        17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
    ];
    let x2 = mm(&x, &x);
    let x4 = mm(&x2, &x2);
    let x6 = mm(&x4, &x2);
    let eye = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let inner: Vec<f64> = (0..n * n)
        .map(|k| b[7] * x6[k] + b[5] * x4[k] + b[3] * x2[k] + b[1] * eye(k / n, k % n))
        .collect();
    let u = mm(&x, &inner);
    let v: Vec<f64> = (0..n * n)
        .map(|k| b[6] * x6[k] + b[4] * x4[k] + b[2] * x2[k] + b[0] * eye(k / n, k % n))
        .collect();
    // Solve (V - U) R = (V + U) by Gaussian elimination with partial pivoting.
    let mut q: Vec<f64> = (0..n * n).map(|k| v[k] - u[k]).collect();
    let mut r: Vec<f64> = (0..n * n).map(|k| v[k] + u[k]).collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| q[i * n + col].abs().total_cmp(&q[j * n + col].abs()))
            .unwrap_or(col);
        if q[piv * n + col] == 0.0 {
            return Err(Error::Numerical("expm: singular Padé denominator".into()));
        }
        if piv != col {
            for j in 0..n {
                q.swap(piv * n + j, col * n + j);
                r.swap(piv * n + j, col * n + j);
            }
        }
        let d = q[col * n + col];
        for i in col + 1..n {
            let f = q[i * n + col] / d;
            if f != 0.0 {
                for j in col..n {
                    q[i * n + j] -= f * q[col * n + j];
                }
                for j in 0..n {
                    r[i * n + j] -= f * r[col * n + j];
                }
            }
        }
    }
    for col in (0..n).rev() {
        let d = q[col * n + col];
        for j in 0..n {
            let mut acc = r[col * n + j];
            for k in col + 1..n {
                acc -= q[col * n + k] * r[k * n + j];
            }
            r[col * n + j] = acc / d;
        }
    }
    for _ in 0..s {
        r = mm(&r, &r);
    }
    if r.iter().any(|x| !x.is_finite()) {
        return Err(Error::Numerical("expm overflowed".into()));
    }
    Ok(r)
}

/// Principal matrix logarithm by inverse scaling and squaring: Denman–Beavers square roots until
/// `||A - I||_1 <= 0.25`, then the series `log(I + X) = X - X^2/2 + ...` to 60 terms, times `2^k` (Higham,
/// *Functions of Matrices*, 2008, §11.5 and §6.3). Fails for a matrix with eigenvalues on the closed negative
/// real axis (no real logarithm). Hand-written: faer 0.24 has none.
pub(crate) fn logm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    use faer::linalg::solvers::Solve;
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::InvalidInput("logm needs a square matrix".into()));
    }
    for z in eigenvalues(a)? {
        if z.re <= 0.0 && z.im.abs() <= 1e-12 * z.norm().max(1e-300) {
            return Err(Error::Unsupported(format!(
                "the matrix has the eigenvalue {z} on the closed negative real axis: it has no real logarithm"
            )));
        }
    }
    let eye = Mat::<f64>::identity(n, n);
    let norm1 = |m: &Mat<f64>| {
        (0..n)
            .map(|j| (0..n).map(|i| m[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let mut y = a.to_owned();
    let mut k = 0;
    while norm1(&(&y - &eye)) > 0.25 {
        if k > 60 {
            return Err(Error::Numerical(
                "logm: square roots did not converge".into(),
            ));
        }
        // Denman–Beavers iteration for sqrt(y).
        let mut yy = y.clone();
        let mut zz = eye.clone();
        for _ in 0..100 {
            let yi = yy.partial_piv_lu().solve(&eye);
            let zi = zz.partial_piv_lu().solve(&eye);
            let yn = (&yy + &zi) * 0.5;
            let zn = (&zz + &yi) * 0.5;
            let diff = norm1(&(&yn - &yy));
            yy = yn;
            zz = zn;
            if diff <= 1e-15 * norm1(&yy) {
                break;
            }
        }
        y = yy;
        k += 1;
    }
    let x = &y - &eye;
    let mut term = x.clone();
    let mut acc = x.clone();
    for j in 2..=60 {
        term = &term * &x;
        let c = if j % 2 == 0 { -1.0 } else { 1.0 } / j as f64;
        acc = &acc + &(&term * c);
        if norm1(&term) * (1.0 / j as f64) < 1e-18 * norm1(&acc).max(1e-300) {
            break;
        }
    }
    Ok(&acc * 2f64.powi(k))
}

/// Parlett–Reinsch balancing of a dense row-major `n × n` matrix in place, by powers of two.
pub fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    const SQRDX: f64 = RADIX * RADIX;
    // Each sweep strictly reduces the norm; 100 sweeps is far beyond what any matrix needs.
    for _sweep in 0..100 {
        let mut done = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            let mut cc = c;
            while cc < g && f < 1e150 {
                f *= RADIX;
                cc *= SQRDX;
            }
            g = r * RADIX;
            while cc > g && f > 1e-150 {
                f /= RADIX;
                cc /= SQRDX;
            }
            if (cc + r) / f < 0.95 * s {
                done = false;
                let ginv = 1.0 / f;
                for j in 0..n {
                    a[i * n + j] *= ginv;
                }
                for j in 0..n {
                    a[j * n + i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Eigenvalues of an upper Hessenberg matrix (row-major, `n × n`, destroyed) by the Francis
/// double-shift QR iteration with exceptional shifts. Returns `None` if an eigenvalue needs more than
/// 60 iterations (the caller then uses faer).
pub fn hessenberg_eigenvalues(h: &mut [f64], n: usize) -> Option<Vec<C64>> {
    // 1-based indexing in the iteration mirrors the published algorithm and keeps it checkable.
    let at = |i: usize, j: usize| (i - 1) * n + (j - 1);
    let mut wr = vec![0.0; n + 1];
    let mut wi = vec![0.0; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += h[at(i, j)].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    while nn >= 1 {
        let mut its = 0;
        loop {
            // Look for a single small subdiagonal element.
            let mut l = nn;
            while l >= 2 {
                let mut s = h[at(l - 1, l - 1)].abs() + h[at(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if h[at(l, l - 1)].abs() + s == s {
                    h[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = h[at(nn, nn)];
            if l == nn {
                // One root found.
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = h[at(nn - 1, nn - 1)];
            let mut w = h[at(nn, nn - 1)] * h[at(nn - 1, nn)];
            if l == nn - 1 {
                // Two roots found.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + z.copysign(p);
                    wr[nn - 1] = x + z;
                    wr[nn] = if z != 0.0 { x - w / z } else { x + z };
                    wi[nn - 1] = 0.0;
                    wi[nn] = 0.0;
                } else {
                    wr[nn - 1] = x + p;
                    wr[nn] = x + p;
                    wi[nn - 1] = -z;
                    wi[nn] = z;
                }
                if nn < 2 {
                    return None;
                }
                nn -= 2;
                break;
            }
            if its == 60 {
                return None;
            }
            if its == 10 || its == 20 || its == 40 {
                // Exceptional shift.
                t += x;
                for i in 1..=nn {
                    h[at(i, i)] -= x;
                }
                let s = h[at(nn, nn - 1)].abs() + h[at(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Form the shift and look for two consecutive small subdiagonal elements.
            let mut m = nn - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = h[at(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / h[at(m + 1, m)] + h[at(m, m + 1)];
                q = h[at(m + 1, m + 1)] - z - rr - ss;
                r = h[at(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = h[at(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (h[at(m - 1, m - 1)].abs() + z.abs() + h[at(m + 1, m + 1)].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            if !(p.is_finite() && q.is_finite() && r.is_finite()) {
                return None;
            }
            for i in (m + 2)..=nn {
                h[at(i, i - 2)] = 0.0;
                if i != m + 2 {
                    h[at(i, i - 3)] = 0.0;
                }
            }
            // Double QR step on rows l..nn and columns m..nn.
            for k in m..nn {
                if k != m {
                    p = h[at(k, k - 1)];
                    q = h[at(k + 1, k - 1)];
                    r = if k != nn - 1 {
                        h[at(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            h[at(k, k - 1)] = -h[at(k, k - 1)];
                        }
                    } else {
                        h[at(k, k - 1)] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    let z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nn {
                        let mut pp = h[at(k, j)] + q * h[at(k + 1, j)];
                        if k != nn - 1 {
                            pp += r * h[at(k + 2, j)];
                            h[at(k + 2, j)] -= pp * z;
                        }
                        h[at(k + 1, j)] -= pp * y;
                        h[at(k, j)] -= pp * x;
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for i in l..=mmin {
                        let mut pp = x * h[at(i, k)] + y * h[at(i, k + 1)];
                        if k != nn - 1 {
                            pp += z * h[at(i, k + 2)];
                            h[at(i, k + 2)] -= pp * r;
                        }
                        h[at(i, k + 1)] -= pp * q;
                        h[at(i, k)] -= pp;
                    }
                }
            }
            if l >= nn - 1 {
                break;
            }
        }
    }
    Some((1..=n).map(|i| C64::new(wr[i], wi[i])).collect())
}

#[cfg(test)]
mod tests;
