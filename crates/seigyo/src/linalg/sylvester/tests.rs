//! Schur, Sylvester and Lyapunov against independent truths: closed forms, the Kronecker form of the
//! equation solved by LU (a different algorithm on a different matrix), and residuals, on seeded random
//! problems with real and complex eigenvalues, companion matrices (nalgebra's Schur hangs on them, its
//! #611) and badly scaled ones.

use super::*;

/// splitmix64: a seeded generator for reproducible random problems.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn mat(&mut self, n: usize, m: usize) -> Mat<f64> {
        Mat::from_fn(n, m, |_, _| self.next())
    }
}

/// `vec(X)` from `(I_m ⊗ A + B^T ⊗ I_n) vec(X) = vec(C)` by faer's LU: the independent route.
fn kronecker(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let (n, m) = (a.nrows(), b.nrows());
    let k = Mat::from_fn(n * m, n * m, |r, col| {
        let (i, kk) = (r % n, r / n);
        let (j, l) = (col % n, col / n);
        let mut v = 0.0;
        if kk == l {
            v += a[(i, j)];
        }
        if i == j {
            v += b[(l, kk)];
        }
        v
    });
    let rhs: Vec<f64> = (0..n * m).map(|r| c[(r % n, r / n)]).collect();
    let x = crate::linalg::solve(k.as_ref(), &rhs, 1e-14).unwrap();
    Mat::from_fn(n, m, |i, j| x[j * n + i])
}

fn max_abs(m: MatRef<'_, f64>) -> f64 {
    let mut v = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

#[test]
fn schur_of_random_and_companion_matrices() {
    let mut rng = Rng(7);
    let mut complex_blocks = 0;
    for case in 0..300 {
        let n = 1 + case % 14;
        let a = if case % 5 == 4 {
            // a companion matrix of a random monic polynomial
            let c: Vec<f64> = (0..n).map(|_| rng.next() * 3.0).collect();
            Mat::from_fn(n, n, |i, j| {
                if i == 0 {
                    -c[j]
                } else if i == j + 1 {
                    1.0
                } else {
                    0.0
                }
            })
        } else {
            rng.mat(n, n)
        };
        let (u, t) = real_schur(a.as_ref()).unwrap();
        // orthogonal U, quasi-triangular T, A = U T U^T
        let e = u.transpose() * &u - Mat::<f64>::identity(n, n);
        assert!(
            max_abs(e.as_ref()) < 1e-13 * n as f64,
            "case {case}: U^T U - I"
        );
        let r = &a - &u * &t * u.transpose();
        assert!(
            max_abs(r.as_ref()) < 1e-13 * n as f64 * (1.0 + max_abs(a.as_ref())),
            "case {case}"
        );
        let bl = blocks(t.as_ref()).unwrap();
        for &(i, p) in &bl {
            if p == 2 {
                complex_blocks += 1;
                // a 2×2 block holds a complex pair: negative discriminant
                let (w, x, y, z) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
                assert!(
                    (w - z) * (w - z) + 4.0 * x * y < 0.0,
                    "case {case}: block at {i} is real"
                );
            }
        }
        // the eigenvalues of the blocks are faer's eigenvalues of A (an independent route: Francis QR)
        let mut mine: Vec<(f64, f64)> = Vec::new();
        for &(i, p) in &bl {
            if p == 1 {
                mine.push((t[(i, i)], 0.0));
            } else {
                let (w, x, y, z) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
                let re = 0.5 * (w + z);
                let im = (-(w - z) * (w - z) - 4.0 * x * y).sqrt() * 0.5;
                mine.push((re, im));
                mine.push((re, -im));
            }
        }
        let mut theirs: Vec<(f64, f64)> = crate::linalg::eigenvalues_faer(a.as_ref())
            .unwrap()
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        let key = |v: &(f64, f64)| {
            (v.0 * 1e6).round() as i64 * 1_000_000_000 + (v.1 * 1e6).round() as i64
        };
        mine.sort_by_key(key);
        theirs.sort_by_key(key);
        for (p, q) in mine.iter().zip(&theirs) {
            assert!(
                (p.0 - q.0).abs() + (p.1 - q.1).abs() < 1e-6,
                "case {case}: {p:?} vs {q:?}"
            );
        }
    }
    assert!(
        complex_blocks > 100,
        "the random cases exercise 2×2 blocks ({complex_blocks})"
    );
}

#[test]
fn sylvester_agrees_with_the_kronecker_form() {
    let mut rng = Rng(11);
    for case in 0..400 {
        let (n, m) = (1 + case % 9, 1 + (case / 9) % 7);
        // shift A and B apart so that A and -B share no eigenvalue (random shifts of both signs)
        let mut a = rng.mat(n, n);
        let mut b = rng.mat(m, m);
        let shift = 2.0 + 3.0 * rng.next().abs();
        for i in 0..n {
            a[(i, i)] += shift;
        }
        for i in 0..m {
            b[(i, i)] += if case % 2 == 0 { shift } else { -3.0 * shift };
        }
        // badly scaled cases: one equation scaled by 1e6
        if case % 7 == 0 {
            a = Mat::from_fn(n, n, |i, j| a[(i, j)] * 1e6);
        }
        let c = rng.mat(n, m);
        let x = sylvester_ref(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
        let xk = kronecker(a.as_ref(), b.as_ref(), c.as_ref());
        let d = &x - &xk;
        assert!(
            max_abs(d.as_ref()) <= 1e-10 * max_abs(xk.as_ref()).max(1e-300),
            "case {case} ({n}×{m}): Bartels–Stewart and Kronecker differ by {:e}",
            max_abs(d.as_ref())
        );
        let r = &a * &x + &x * &b - &c;
        let scale =
            (max_abs(a.as_ref()) + max_abs(b.as_ref())) * max_abs(x.as_ref()) + max_abs(c.as_ref());
        assert!(
            max_abs(r.as_ref()) <= 1e-13 * (n + m) as f64 * scale,
            "case {case}: residual"
        );
    }
}

#[test]
fn lyapunov_gramians_by_hand_and_at_random() {
    // 1/(s+1)(s+2) in controllable form: A = [0 1; -2 -3], B = [0; 1]. The Gramian solves
    // A X + X A^T + B B^T = 0; by hand (three linear equations in x11, x12, x22):
    // 2 x12 = 0, x22 - 2 x11 - 3 x12 = 0, -4 x12 - 6 x22 + 1 = 0 -> x12 = 0, x22 = 1/6, x11 = 1/12
    let a = Matrix::from_rows(&[[0.0, 1.0], [-2.0, -3.0]]).unwrap();
    let q = Matrix::from_rows(&[[0.0, 0.0], [0.0, 1.0]]).unwrap();
    let x = lyap(&a, &q).unwrap();
    for (i, j, v) in [
        (0, 0, 1.0 / 12.0),
        (0, 1, 0.0),
        (1, 0, 0.0),
        (1, 1, 1.0 / 6.0),
    ] {
        assert!((x[(i, j)] - v).abs() < 1e-15, "x{i}{j} = {}", x[(i, j)]);
    }
    // random stable A (eigenvalues shifted left), Q = B B^T: X symmetric positive semidefinite, residual
    let mut rng = Rng(5);
    for case in 0..200 {
        let n = 1 + case % 12;
        let mut a = rng.mat(n, n);
        for i in 0..n {
            a[(i, i)] -= 2.0 + n as f64 * 0.5;
        }
        let b = rng.mat(n, 2);
        let q = &b * b.transpose();
        let x = lyap_ref(a.as_ref(), q.as_ref()).unwrap();
        for i in 0..n {
            for j in 0..n {
                assert_eq!(x[(i, j)], x[(j, i)], "case {case}: symmetric");
            }
        }
        let r = &a * &x + &x * a.transpose() + &q;
        assert!(
            max_abs(r.as_ref()) < 1e-12 * (1.0 + max_abs(x.as_ref())) * n as f64,
            "case {case}"
        );
        // positive semidefinite: every eigenvalue >= -tol
        let ev = crate::linalg::eigenvalues_faer(x.as_ref()).unwrap();
        assert!(
            ev.iter().all(|z| z.re > -1e-12 * max_abs(x.as_ref())),
            "case {case}: {ev:?}"
        );
    }
}

#[test]
fn bad_input_is_named() {
    let a = Matrix::from_rows(&[[1.0, 2.0]]).unwrap();
    let one = Matrix::identity(1);
    let e = sylvester(&a, &one, &one).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput(m) if m.contains("square")),
        "{e}"
    );
    let e = sylvester(&one, &one, &Matrix::identity(2)).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput(m) if m.contains("C is 2×2")),
        "{e}"
    );
    let e = schur(&Matrix::from_rows(&[[f64::NAN]]).unwrap()).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput(m) if m.contains("non-finite")),
        "{e}"
    );
    // A = 1 and -B = 1 share an eigenvalue: no unique solution
    let e = sylvester(&one, &(&one * -1.0), &one).unwrap_err();
    assert!(
        matches!(&e, Error::Unsupported(m) if m.contains("share an eigenvalue")),
        "{e}"
    );
    // an eigenvalue on the imaginary axis: lyap has no unique solution
    let osc = Matrix::from_rows(&[[0.0, 1.0], [-1.0, 0.0]]).unwrap();
    let e = lyap(&osc, &Matrix::identity(2)).unwrap_err();
    assert!(matches!(&e, Error::Unsupported(_)), "{e}");
    // empty problems have the empty solution
    assert_eq!(
        sylvester(&Matrix::zeros(0, 0), &one, &Matrix::zeros(0, 1))
            .unwrap()
            .shape(),
        (0, 1)
    );
}

/// `vec(X)` from `(B^T ⊗ A - I) vec(X) = vec(C)` by faer's LU (the Stein equation `A X B - X = C`).
fn kronecker_stein(a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let (n, m) = (a.nrows(), b.nrows());
    let k = Mat::from_fn(n * m, n * m, |r, col| {
        let (i, kk) = (r % n, r / n);
        let (j, l) = (col % n, col / n);
        a[(i, j)] * b[(l, kk)] - if r == col { 1.0 } else { 0.0 }
    });
    let rhs: Vec<f64> = (0..n * m).map(|r| c[(r % n, r / n)]).collect();
    let x = crate::linalg::solve(k.as_ref(), &rhs, 1e-14).unwrap();
    Mat::from_fn(n, m, |i, j| x[j * n + i])
}

#[test]
fn stein_and_dlyap_agree_with_the_kronecker_form_and_the_gramian_series() {
    let mut rng = Rng(23);
    for case in 0..300 {
        let (n, m) = (1 + case % 8, 1 + (case / 8) % 6);
        // spectral radii below 1 and above 1 (no product of eigenvalues near 1 on average)
        let ka = if case % 3 == 0 { 3.0 } else { 0.3 };
        let a = Mat::from_fn(n, n, |_, _| rng.next() * ka / (n as f64).sqrt());
        let b = Mat::from_fn(m, m, |_, _| rng.next() * 0.3 / (m as f64).sqrt());
        let c = rng.mat(n, m);
        let x = stein_ref(a.as_ref(), b.as_ref(), c.as_ref()).unwrap();
        let xk = kronecker_stein(a.as_ref(), b.as_ref(), c.as_ref());
        let d = &x - &xk;
        assert!(
            max_abs(d.as_ref()) <= 1e-10 * max_abs(xk.as_ref()).max(1e-300),
            "case {case} ({n}×{m}): {:e}",
            max_abs(d.as_ref())
        );
    }
    // the discrete Gramian against its series sum_k A^k Q (A^T)^k (converging: spectral radius <= 0.6)
    for case in 0..100 {
        let n = 1 + case % 10;
        let a = Mat::from_fn(n, n, |_, _| rng.next() * 0.6 / (n as f64).sqrt() / 1.8);
        let bm = rng.mat(n, 1);
        let q = &bm * bm.transpose();
        let x = dlyap_ref(a.as_ref(), q.as_ref()).unwrap();
        let mut sum = Mat::<f64>::zeros(n, n);
        let mut term = q.clone();
        for _ in 0..400 {
            sum += &term;
            term = &a * &term * a.transpose();
        }
        let d = &x - &sum;
        assert!(
            max_abs(d.as_ref()) <= 1e-12 * max_abs(sum.as_ref()),
            "case {case}"
        );
        for i in 0..n {
            for j in 0..n {
                assert_eq!(x[(i, j)], x[(j, i)]);
            }
        }
    }
    // an eigenvalue on the unit circle (a rotation): no unique solution
    let rot = Matrix::from_rows(&[[0.0, 1.0], [-1.0, 0.0]]).unwrap();
    let e = dlyap(&rot, &Matrix::identity(2)).unwrap_err();
    assert!(
        matches!(&e, Error::Unsupported(m) if m.contains("is 1")),
        "{e}"
    );
    let e = dlyap(&Matrix::identity(2), &Matrix::identity(3)).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidInput(m) if m.contains("C is 3×3")),
        "{e}"
    );
}
