//! The real Schur form and the Sylvester and Lyapunov equations solved on it (Bartels–Stewart).
//!
//! - [`schur`]: `A = U T U^T` with `U` orthogonal and `T` upper quasi-triangular (1×1 blocks for real
//!   eigenvalues, 2×2 blocks in LAPACK's standard form for complex pairs), by Householder reduction to
//!   Hessenberg form and the Francis double-shift QR iteration of LAPACK's `DLAHQR` (hand-written in
//!   `linalg/schur.rs`: faer 0.24 has no public Schur form, `docs/dev/faer-schur.md`). Should that
//!   iteration hit its limit, faer's public QZ algorithm on the pencil `(A, I)` is the fallback: it gives
//!   `A = Q S Z^T`, `I = Q R Z^T` with `S` quasi-triangular and `R` upper triangular, so `Z^T = R^-1 Q^T`
//!   and `A = Q (S R^-1) Q^T` — a similarity by the orthogonal `Q` onto the quasi-triangular `S R^-1`; its
//!   residual `||A - U T U^T||` is checked (QZ reports no failure to converge); its 2×2 blocks are not in
//!   standard form.
//! - [`sylvester`]: `A X + X B = C` (MATLAB's `sylvester(A, B, C)`), by Bartels & Stewart (Comm. ACM 15,
//!   1972, Algorithm 432): with `A = U R U^T`, `B = V S V^T` and `F = U^T C V`, the quasi-triangular
//!   equation `R Y + Y S = F` is solved block by block — for each block column `k` of `S` (left to right)
//!   and block row `i` of `R` (bottom to top), the `p×q` system (`p, q ∈ {1, 2}`)
//!   `R_ii Y_ik + Y_ik S_kk = F_ik - sum_{j>i} R_ij Y_jk - sum_{l<k} Y_il S_lk`, in Kronecker form
//!   `(I_q ⊗ R_ii + S_kk^T ⊗ I_p) vec(Y_ik) = vec(rhs)` by Gaussian elimination with complete pivoting
//!   (Golub & Van Loan, *Matrix Computations*, 4th ed., §7.6.3) — and `X = U Y V^T`. It has a unique
//!   solution exactly when `A` and `-B` share no eigenvalue.
//! - [`lyap`]: `A X + X A^T + Q = 0` (MATLAB's `lyap(A, Q)`), the Sylvester equation with `B = A^T`,
//!   `C = -Q`; symmetric `Q` gives the symmetric `X` (symmetrised).
//! - [`dlyap`]: `A X A^T - X + Q = 0` (MATLAB's `dlyap(A, Q)`), through the Stein equation
//!   `A X B - X = C` solved the same way (Barraud, IEEE TAC 22, 1977; Golub & Van Loan §7.6.3 for the
//!   sweep): with `A = U R U^T`, `B = V S V^T`, `R Y S - Y = F`; for block column `k` of `S` and block row
//!   `i` of `R` (bottom to top), `R_ii Y_ik S_kk - Y_ik = G_ik - sum_{j>i} R_ij Y_jk S_kk` with
//!   `G_k = F_k - R sum_{l<k} Y_l S_lk`, in Kronecker form `(S_kk^T ⊗ R_ii - I) vec(Y_ik) = vec(rhs)`.
//!   Unique exactly when no product of an eigenvalue of `A` and one of `B` is 1.
//!
//! Hand-written (faer 0.24 has no Sylvester or Lyapunov solver, nor a public Schur form).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::ComputeEigenvectors;
use faer::linalg::gevd::{GeneralizedSchurParams, gen_hessenberg, qz_real};
use faer::{Mat, MatRef, Par, auto};

use super::{Matrix, fro};
use crate::error::{Error, Result};

/// Largest dimension the solvers accept (dense `O(n^3)` work and `O(n^2)` memory).
const MAX_DIM: usize = 2000;

/// The real Schur form `A = U T U^T` of a square matrix (MATLAB's `[U, T] = schur(A)`): `U` orthogonal,
/// `T` upper quasi-triangular with its complex-conjugate eigenvalue pairs in 2×2 blocks in LAPACK's standard
/// form `[[a, b], [c, a]]`, `b c < 0` (real eigenvalues always in 1×1 blocks); the eigenvalues appear in no
/// particular order. Computed by the Francis double-shift QR iteration (LAPACK `DLAHQR`), with faer's QZ
/// on `(A, I)` as the fallback (module docs; its 2×2 blocks are not standardized). Fails when `A` is not square or not finite, or when neither
/// iteration converged.
///
/// ```
/// use seigyo::linalg::{Matrix, schur};
/// let a: Matrix = "[0 1; -2 -3]".parse()?;
/// let (u, t) = schur(&a)?;
/// // real eigenvalues -1 and -2: T is triangular, its diagonal the eigenvalues
/// assert_eq!(t.get(1, 0), Some(0.0));
/// let mut d = [t.get(0, 0).unwrap(), t.get(1, 1).unwrap()];
/// d.sort_by(f64::total_cmp);
/// assert!((d[0] + 2.0).abs() < 1e-14 && (d[1] + 1.0).abs() < 1e-14);
/// // U T U^T rebuilds A
/// let ut = &(&u * &t) * &u.transpose();
/// assert!((&ut - &a).norm_max() < 1e-14);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn schur(a: &Matrix) -> Result<(Matrix, Matrix)> {
    let (u, t) = real_schur(a.as_ref())?;
    Ok((Matrix::from_mat(u), Matrix::from_mat(t)))
}

/// The solution `X` of the Sylvester equation `A X + X B = C` (`A` n×n, `B` m×m, `C` n×m; MATLAB's
/// `sylvester(A, B, C)`). Fails with a reason when the dimensions do not fit, an entry is not finite, or `A`
/// and `-B` share an eigenvalue (then the equation has no unique solution).
///
/// ```
/// use seigyo::linalg::{Matrix, sylvester};
/// // scalar: 2 x + x 3 = 10 gives x = 2
/// let x = sylvester(&"2".parse()?, &"3".parse()?, &"10".parse()?)?;
/// assert!((x.get(0, 0).unwrap() - 2.0).abs() < 1e-15);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn sylvester(a: &Matrix, b: &Matrix, c: &Matrix) -> Result<Matrix> {
    sylvester_ref(a.as_ref(), b.as_ref(), c.as_ref()).map(Matrix::from_mat)
}

/// The solution `X` of the continuous Lyapunov equation `A X + X A^T + Q = 0` (MATLAB's `lyap(A, Q)`). For a
/// stable `A` and `Q = B B^T` it is the controllability Gramian `int_0^inf e^{At} B B^T e^{A^T t} dt`.
/// Symmetric `Q` gives a symmetric `X`. Fails as [`sylvester`] does, in particular when two eigenvalues of
/// `A` add up to zero (an eigenvalue on the imaginary axis, or a pair `λ`, `-λ`).
///
/// ```
/// use seigyo::linalg::{Matrix, lyap};
/// // x' = -x + u: the Gramian of 1/(s+1) is int e^{-2t} dt = 1/2
/// let x = lyap(&"-1".parse()?, &"1".parse()?)?;
/// assert!((x.get(0, 0).unwrap() - 0.5).abs() < 1e-15);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn lyap(a: &Matrix, q: &Matrix) -> Result<Matrix> {
    lyap_ref(a.as_ref(), q.as_ref()).map(Matrix::from_mat)
}

/// [`lyap`] on faer views.
pub(crate) fn lyap_ref(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let c = Mat::from_fn(q.nrows(), q.ncols(), |i, j| -q[(i, j)]);
    let mut x = sylvester_ref(a, a.transpose(), c.as_ref())?;
    symmetrize_like(&mut x, q);
    Ok(x)
}

/// The solution `X` of the discrete Lyapunov (Stein) equation `A X A^T - X + Q = 0` (MATLAB's
/// `dlyap(A, Q)`). For a Schur-stable `A` (every `|λ| < 1`) and `Q = B B^T` it is the discrete
/// controllability Gramian `sum_k A^k B B^T (A^T)^k`. Symmetric `Q` gives a symmetric `X`. Fails with a
/// reason for mismatched or non-finite input and when two eigenvalues of `A` multiply to 1 (an eigenvalue
/// on the unit circle, or a pair `λ`, `1/λ`): then there is no unique solution.
///
/// ```
/// use seigyo::linalg::{Matrix, dlyap};
/// // x[k+1] = 0.5 x[k] + u[k]: the Gramian is sum 0.25^k = 4/3
/// let x = dlyap(&"0.5".parse()?, &"1".parse()?)?;
/// assert!((x.get(0, 0).unwrap() - 4.0 / 3.0).abs() < 1e-15);
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn dlyap(a: &Matrix, q: &Matrix) -> Result<Matrix> {
    dlyap_ref(a.as_ref(), q.as_ref()).map(Matrix::from_mat)
}

/// [`dlyap`] on faer views.
pub(crate) fn dlyap_ref(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let c = Mat::from_fn(q.nrows(), q.ncols(), |i, j| -q[(i, j)]);
    let mut x = stein_ref(a, a.transpose(), c.as_ref())?;
    symmetrize_like(&mut x, q);
    Ok(x)
}

/// `(X + X^T)/2` when `q` is exactly symmetric (the equation's solution then is too).
fn symmetrize_like(x: &mut Mat<f64>, q: MatRef<'_, f64>) {
    let n = x.nrows();
    let symmetric =
        q.nrows() == q.ncols() && (0..n).all(|i| (0..i).all(|j| q[(i, j)] == q[(j, i)]));
    if symmetric {
        for i in 0..n {
            for j in 0..i {
                let m = 0.5 * (x[(i, j)] + x[(j, i)]);
                x[(i, j)] = m;
                x[(j, i)] = m;
            }
        }
    }
}

/// Dimension checks shared by the Sylvester and Stein equations: `A` n×n, `B` m×m, `C` n×m, finite.
fn check_equation(
    what: &str,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Result<()> {
    let (n, m) = (a.nrows(), b.nrows());
    if a.ncols() != n || b.ncols() != m {
        return Err(Error::InvalidInput(format!(
            "{what}: A ({}×{}) and B ({}×{}) must be square",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols()
        )));
    }
    if c.nrows() != n || c.ncols() != m {
        return Err(Error::InvalidInput(format!(
            "{what}: C is {}×{}, the equation needs {n}×{m}",
            c.nrows(),
            c.ncols()
        )));
    }
    if n > MAX_DIM || m > MAX_DIM {
        return Err(Error::InvalidInput(format!(
            "{what}: dimension {} exceeds {MAX_DIM}",
            n.max(m)
        )));
    }
    for (w, x) in [("A", a), ("B", b), ("C", c)] {
        check_finite(w, x)?;
    }
    Ok(())
}

/// The solution of the Stein equation `A X B - X = C` (module docs).
pub(crate) fn stein_ref(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    let x = on_schur_forms("stein", a, b, c, quasi_triangular_stein)?;
    let res = a * &x * b - &x - c;
    let scale = (fro(a) * fro(b) + 1.0) * fro(x.as_ref()) + fro(c);
    check_residual("stein", res.as_ref(), scale, "an eigenvalue product near 1")?;
    Ok(x)
}

/// `R Y S - Y = F` for upper quasi-triangular `R` (n×n) and `S` (m×m), block by block (module docs).
fn quasi_triangular_stein(
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    f: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    let (n, m) = (r.nrows(), s.nrows());
    let (rb, sb) = (blocks(r)?, blocks(s)?);
    let mut y = Mat::<f64>::zeros(n, m);
    let scale = 1.0 + fro(r) * fro(s);
    for &(k0, q) in &sb {
        // G_k = F_k - R (sum_{l<k} Y_l S_lk)
        let w = Mat::from_fn(n, q, |i, dk| {
            (0..k0).map(|l| y[(i, l)] * s[(l, k0 + dk)]).sum::<f64>()
        });
        let rw = r * &w;
        for &(i0, p) in rb.iter().rev() {
            // Z = sum_{j >= i0+p} R_ij Y_jk (p×q); rhs = G_ik - Z S_kk
            let mut z = [[0.0f64; 2]; 2];
            for (di, zr) in z.iter_mut().enumerate().take(p) {
                for (dk, zv) in zr.iter_mut().enumerate().take(q) {
                    *zv = (i0 + p..n).map(|j| r[(i0 + di, j)] * y[(j, k0 + dk)]).sum();
                }
            }
            let mut rhs = [0.0f64; 4];
            for dk in 0..q {
                for di in 0..p {
                    let zs: f64 = (0..q).map(|dl| z[di][dl] * s[(k0 + dl, k0 + dk)]).sum();
                    rhs[dk * p + di] = f[(i0 + di, k0 + dk)] - rw[(i0 + di, dk)] - zs;
                }
            }
            // (S_kk^T ⊗ R_ii - I)
            let entry = |di: usize, dj: usize, dk: usize, dl: usize| {
                r[(i0 + di, i0 + dj)] * s[(k0 + dl, k0 + dk)]
                    - if dk == dl && di == dj { 1.0 } else { 0.0 }
            };
            let sol = solve_block(p, q, entry, rhs, scale).map_err(|_| {
                Error::Unsupported(
                    "dlyap: an eigenvalue of A times one of B is 1 (to working precision): no unique solution"
                        .into(),
                )
            })?;
            put_block(&mut y, (i0, p), (k0, q), &sol);
        }
    }
    Ok(y)
}

/// The frame both equations share: with the real Schur forms `A = U R U^T`, `B = V S V^T`, the
/// quasi-triangular equation for `Y = U^T X V` with right-hand side `F = U^T C V` is solved by `sweep`,
/// and `X = U Y V^T`.
fn on_schur_forms(
    what: &str,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    sweep: fn(MatRef<'_, f64>, MatRef<'_, f64>, MatRef<'_, f64>) -> Result<Mat<f64>>,
) -> Result<Mat<f64>> {
    check_equation(what, a, b, c)?;
    let (n, m) = (a.nrows(), b.nrows());
    if n == 0 || m == 0 {
        return Ok(Mat::zeros(n, m));
    }
    let (u, r) = real_schur(a)?;
    let (v, s) = real_schur(b)?;
    let f = u.transpose() * c * &v;
    let y = sweep(r.as_ref(), s.as_ref(), f.as_ref())?;
    Ok(&u * &y * v.transpose())
}

/// A backward-stable solve leaves a residual of a few eps times `scale` (the size of the equation's
/// terms); far more means the Schur forms or the block solves went wrong, i.e. the equation is nearly
/// singular (`why`).
fn check_residual(what: &str, res: MatRef<'_, f64>, scale: f64, why: &str) -> Result<()> {
    if fro(res) <= 1e-8 * scale.max(f64::MIN_POSITIVE) {
        return Ok(());
    }
    Err(Error::Numerical(format!(
        "{what}: residual {:.1e} relative to {scale:.1e} (ill-conditioned: {why})",
        fro(res)
    )))
}

/// The `p×q` block equation in Kronecker form, `K vec(Y) = vec(rhs)` with `K[dk p + di][dl p + dj] =
/// entry(di, dj, dk, dl)` (column-major `vec`), solved by [`solve_small`].
fn solve_block(
    p: usize,
    q: usize,
    entry: impl Fn(usize, usize, usize, usize) -> f64,
    mut rhs: [f64; 4],
    scale: f64,
) -> Result<[f64; 4]> {
    let mut k = [[0.0f64; 4]; 4];
    for dk in 0..q {
        for di in 0..p {
            for dl in 0..q {
                for dj in 0..p {
                    k[dk * p + di][dl * p + dj] = entry(di, dj, dk, dl);
                }
            }
        }
    }
    solve_small(&mut k, &mut rhs, p * q, scale)
}

/// Writes the solved block `vec(Y_ik)` (column-major) into `y` at rows `i0..i0+p`, columns `k0..k0+q`.
fn put_block(y: &mut Mat<f64>, (i0, p): (usize, usize), (k0, q): (usize, usize), sol: &[f64; 4]) {
    for dk in 0..q {
        for di in 0..p {
            y[(i0 + di, k0 + dk)] = sol[dk * p + di];
        }
    }
}

fn check_finite(what: &str, m: MatRef<'_, f64>) -> Result<()> {
    if (0..m.ncols()).any(|j| (0..m.nrows()).any(|i| !m[(i, j)].is_finite())) {
        return Err(Error::InvalidInput(format!(
            "{what} has non-finite entries"
        )));
    }
    Ok(())
}

/// [`sylvester`] on faer views.
pub(crate) fn sylvester_ref(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    let x = on_schur_forms("sylvester", a, b, c, quasi_triangular_sylvester)?;
    let res = a * &x + &x * b - c;
    let scale = (fro(a) + fro(b)) * fro(x.as_ref()) + fro(c);
    check_residual(
        "sylvester",
        res.as_ref(),
        scale,
        "A and -B nearly share an eigenvalue",
    )?;
    Ok(x)
}

/// The diagonal blocks of an upper quasi-triangular matrix: `(start, size)` with size 1 or 2.
fn blocks(t: MatRef<'_, f64>) -> Result<Vec<(usize, usize)>> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            if i + 2 < n && t[(i + 2, i + 1)] != 0.0 {
                return Err(Error::Numerical(
                    "real Schur form: two adjacent nonzero subdiagonal entries (not converged)"
                        .into(),
                ));
            }
            out.push((i, 2));
            i += 2;
        } else {
            out.push((i, 1));
            i += 1;
        }
    }
    Ok(out)
}

/// `R Y + Y S = F` for upper quasi-triangular `R` (n×n) and `S` (m×m), block by block (module docs).
fn quasi_triangular_sylvester(
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    f: MatRef<'_, f64>,
) -> Result<Mat<f64>> {
    let (n, m) = (r.nrows(), s.nrows());
    let rb = blocks(r)?;
    let sb = blocks(s)?;
    let mut y = Mat::<f64>::zeros(n, m);
    // the size of the problem, for the singularity test of the small systems
    let scale = fro(r) + fro(s);
    for &(k0, q) in &sb {
        for &(i0, p) in rb.iter().rev() {
            // rhs = F_ik - sum_{j > i} R_ij Y_jk - sum_{l < k} Y_il S_lk
            let mut rhs = [0.0f64; 4];
            for dk in 0..q {
                for di in 0..p {
                    let (ii, kk) = (i0 + di, k0 + dk);
                    let mut v = f[(ii, kk)];
                    for j in i0 + p..n {
                        v -= r[(ii, j)] * y[(j, kk)];
                    }
                    for l in 0..k0 {
                        v -= y[(ii, l)] * s[(l, kk)];
                    }
                    rhs[dk * p + di] = v;
                }
            }
            // (I_q ⊗ R_ii + S_kk^T ⊗ I_p)
            let entry = |di: usize, dj: usize, dk: usize, dl: usize| {
                (if dk == dl { r[(i0 + di, i0 + dj)] } else { 0.0 })
                    + if di == dj { s[(k0 + dl, k0 + dk)] } else { 0.0 }
            };
            let sol = solve_block(p, q, entry, rhs, scale)?;
            put_block(&mut y, (i0, p), (k0, q), &sol);
        }
    }
    Ok(y)
}

/// `K x = b` for `d <= 4` by Gaussian elimination with complete pivoting; a pivot below `64 eps scale`
/// means `A` and `-B` share an eigenvalue (to working precision: an exactly singular block comes out of
/// rounding with a pivot of a few `eps scale`).
fn solve_small(k: &mut [[f64; 4]; 4], b: &mut [f64; 4], d: usize, scale: f64) -> Result<[f64; 4]> {
    let mut perm = [0usize, 1, 2, 3];
    let tiny = 64.0 * f64::EPSILON * scale.max(f64::MIN_POSITIVE);
    for c in 0..d {
        // complete pivoting: the largest entry of the trailing block
        let (mut pi, mut pj, mut best) = (c, c, -1.0);
        for (i, row) in k.iter().enumerate().take(d).skip(c) {
            for (j, x) in row.iter().enumerate().take(d).skip(c) {
                if x.abs() > best {
                    (pi, pj, best) = (i, j, x.abs());
                }
            }
        }
        if best <= tiny {
            return Err(Error::Unsupported(
                "sylvester: A and -B share an eigenvalue (to working precision): no unique solution"
                    .into(),
            ));
        }
        k.swap(c, pi);
        b.swap(c, pi);
        if pj != c {
            for row in k.iter_mut() {
                row.swap(c, pj);
            }
            perm.swap(c, pj);
        }
        for i in c + 1..d {
            let l = k[i][c] / k[c][c];
            if l != 0.0 {
                for j in c..d {
                    k[i][j] -= l * k[c][j];
                }
                b[i] -= l * b[c];
            }
        }
    }
    let mut x = [0.0f64; 4];
    for c in (0..d).rev() {
        let mut v = b[c];
        for j in c + 1..d {
            v -= k[c][j] * x[j];
        }
        x[c] = v / k[c][c];
    }
    // undo the column permutation: solution entry perm[c] is x[c]
    let mut out = [0.0f64; 4];
    for c in 0..d {
        out[perm[c]] = x[c];
    }
    Ok(out)
}

/// The real Schur form of a square matrix on faer views (see [`schur`]).
pub(crate) fn real_schur(a: MatRef<'_, f64>) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::InvalidInput(format!(
            "schur: the matrix is {}×{}, not square",
            a.nrows(),
            a.ncols()
        )));
    }
    if n > MAX_DIM {
        return Err(Error::InvalidInput(format!(
            "schur: dimension {n} exceeds {MAX_DIM}"
        )));
    }
    check_finite("schur: the matrix", a)?;
    if n == 0 {
        return Ok((Mat::zeros(0, 0), Mat::zeros(0, 0)));
    }
    let flat: Vec<f64> = (0..n * n).map(|k| a[(k % n, k / n)]).collect();
    match super::schur::francis_schur(&flat, n) {
        Ok((u, t)) => {
            let u = Mat::from_fn(n, n, |i, j| u[i + j * n]);
            let t = Mat::from_fn(n, n, |i, j| t[i + j * n]);
            Ok((u, t))
        }
        // the QR iteration hit its limit: QZ on (A, I) is the fallback
        Err(_) => qz_schur(a),
    }
}

/// The real Schur form by faer's public QZ on the pencil `(A, I)` (module docs): the fallback of
/// [`real_schur`] when the Francis iteration does not converge. `A` is square, finite and nonempty.
pub(super) fn qz_schur(a: MatRef<'_, f64>) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    let mut s = a.to_owned();
    // B = I is already upper triangular, as the generalized Hessenberg reduction requires
    let mut rr = Mat::<f64>::identity(n, n);
    let mut q = Mat::<f64>::identity(n, n);
    let mut z = Mat::<f64>::identity(n, n);
    let sp: GeneralizedSchurParams = auto!(f64);
    let req = StackReq::any_of(&[
        gen_hessenberg::generalized_hessenberg_scratch::<f64>(n, auto!(f64)),
        qz_real::hessenberg_to_qz_scratch::<f64>(n, Par::Seq, sp),
    ]);
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    gen_hessenberg::generalized_hessenberg(
        s.as_mut(),
        rr.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        Par::Seq,
        stack,
        auto!(f64),
    );
    let (mut ar, mut ai, mut be) = (
        Mat::<f64>::zeros(n, 1),
        Mat::<f64>::zeros(n, 1),
        Mat::<f64>::zeros(n, 1),
    );
    qz_real::hessenberg_to_qz(
        s.as_mut(),
        rr.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        ar.as_mut().col_mut(0),
        ai.as_mut().col_mut(0),
        be.as_mut().col_mut(0),
        ComputeEigenvectors::Yes,
        Par::Seq,
        sp,
        stack,
    );
    // T = S R^-1 (R upper triangular, ~ I): column j of T from T R = S
    let mut t = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        let d = rr[(j, j)];
        if !(d.abs() > 0.5) {
            return Err(Error::Numerical(format!(
                "schur: the QZ iteration left a triangular factor of I with diagonal {d:e}"
            )));
        }
        for i in 0..n {
            let mut v = s[(i, j)];
            for k in 0..j {
                v -= t[(i, k)] * rr[(k, j)];
            }
            t[(i, j)] = v / d;
        }
    }
    // quasi-triangular: entries below the subdiagonal are rounding; a negligible subdiagonal entry is a
    // deflation (LAPACK's test |t_{i+1,i}| <= eps (|t_ii| + |t_{i+1,i+1}|))
    for j in 0..n {
        for i in j + 2..n {
            t[(i, j)] = 0.0;
        }
        if j + 1 < n
            && t[(j + 1, j)].abs() <= f64::EPSILON * (t[(j, j)].abs() + t[(j + 1, j + 1)].abs())
        {
            t[(j + 1, j)] = 0.0;
        }
    }
    blocks(t.as_ref())?;
    let res = a - &q * &t * q.transpose();
    if !(fro(res.as_ref()) <= 1e-10 * (n as f64) * fro(a).max(f64::MIN_POSITIVE)) {
        return Err(Error::Numerical(format!(
            "schur: ||A - U T U^T|| = {:.1e} (the QZ iteration did not converge)",
            fro(res.as_ref())
        )));
    }
    Ok((q, t))
}

#[cfg(test)]
mod tests;
