//! The hand-written real Schur form against its defining properties on thousands of seeded matrices:
//! residual `||A - U T U^T||_F / ||A||_F <= 20 n eps`, orthogonality `||U^T U - I||_F <= 20 n eps`, `T`
//! upper quasi-triangular with its 2×2 blocks in standard form (equal diagonal, `b c < 0`), and the
//! eigenvalues read off `T` matched one to one against faer's (relative tolerance below).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use super::*;
use faer::Mat;

/// splitmix64: a seeded generator for reproducible random problems.
struct Rng(u64);
impl Rng {
    fn next_u(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// uniform in [-1, 1)
    fn next(&mut self) -> f64 {
        (self.next_u() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn below(&mut self, k: usize) -> usize {
        (self.next_u() % k as u64) as usize
    }
}

fn fro(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `(A - U T U^T, U^T U - I)` Frobenius norms.
fn residuals(a: &[f64], u: &[f64], t: &[f64], n: usize) -> (f64, f64) {
    let mu = Mat::from_fn(n, n, |i, j| u[i + j * n]);
    let mt = Mat::from_fn(n, n, |i, j| t[i + j * n]);
    let ma = Mat::from_fn(n, n, |i, j| a[i + j * n]);
    let r = &ma - &mu * &mt * mu.transpose();
    let o = mu.transpose() * &mu - Mat::<f64>::identity(n, n);
    (r.norm_l2(), o.norm_l2())
}

/// The eigenvalues read off the quasi-triangular `T`, checking the block structure on the way.
fn block_eigenvalues(t: &[f64], n: usize) -> Vec<(f64, f64)> {
    let at = |i: usize, j: usize| t[i + j * n];
    for j in 0..n {
        for i in j + 2..n {
            assert_eq!(at(i, j), 0.0, "T({i},{j}) below the subdiagonal");
        }
    }
    let mut ev = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && at(i + 1, i) != 0.0 {
            assert!(
                i + 2 >= n || at(i + 2, i + 1) == 0.0,
                "two adjacent subdiagonals at {i}"
            );
            let (a, b, c, d) = (at(i, i), at(i, i + 1), at(i + 1, i), at(i + 1, i + 1));
            assert_eq!(a, d, "2×2 block at {i} not standardized: diagonal {a} {d}");
            assert!(b * c < 0.0, "2×2 block at {i} with b c = {} >= 0", b * c);
            let im = b.abs().sqrt() * c.abs().sqrt();
            ev.push((a, im));
            ev.push((a, -im));
            i += 2;
        } else {
            ev.push((at(i, i), 0.0));
            i += 1;
        }
    }
    ev
}

/// Greedy one-to-one matching of `ours` against faer's eigenvalues; returns the largest distance relative
/// to `max(1, ||A||_F)`.
fn eig_mismatch(a: &[f64], n: usize, ours: &[(f64, f64)]) -> f64 {
    let ma = Mat::from_fn(n, n, |i, j| a[i + j * n]);
    let theirs = ma.eigenvalues().unwrap();
    let scale = fro(a).max(1.0);
    let mut used = vec![false; n];
    let mut worst = 0.0f64;
    for &(re, im) in ours {
        let (mut best, mut bj) = (f64::INFINITY, 0);
        for (j, z) in theirs.iter().enumerate() {
            if !used[j] {
                let d = (z.re - re).hypot(z.im - im);
                if d < best {
                    (best, bj) = (d, j);
                }
            }
        }
        used[bj] = true;
        worst = worst.max(best / scale);
    }
    worst
}

/// Checks one matrix; `eig_tol` is the relative eigenvalue tolerance (`None`: skip, for defective
/// matrices whose eigenvalues are only determined to `eps^(1/k)`).
fn check(a: &[f64], n: usize, eig_tol: Option<f64>, what: &str) -> (usize, usize) {
    let (u, t) = francis_schur(a, n).unwrap_or_else(|e| panic!("{what} n={n}: {e}"));
    let (r, o) = residuals(a, &u, &t, n);
    let tol = 20.0 * (n.max(1) as f64) * f64::EPSILON;
    let na = fro(a);
    assert!(
        r <= tol * na.max(f64::MIN_POSITIVE) || (na == 0.0 && r == 0.0),
        "{what} n={n}: residual {:e} (||A|| {na:e})",
        r / na
    );
    assert!(o <= tol, "{what} n={n}: orthogonality {o:e}");
    let ev = block_eigenvalues(&t, n);
    if let Some(tol) = eig_tol {
        let m = eig_mismatch(a, n, &ev);
        assert!(m <= tol, "{what} n={n}: eigenvalue mismatch {m:e}");
    }
    let pairs = (0..n.saturating_sub(1))
        .filter(|&i| t[i + 1 + i * n] != 0.0)
        .count();
    (1, pairs)
}

fn companion(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut a = vec![0.0; n * n];
    for j in 0..n {
        a[j * n] = rng.next() * 3.0; // first row: coefficients
        if j + 1 < n {
            a[(j + 1) + j * n] = 1.0;
        }
    }
    a
}

#[test]
fn random_and_structured_matrices() {
    let mut rng = Rng(0x5C4E_0001);
    let (mut cases, mut pairs) = (0usize, 0usize);
    let mut add = |c: (usize, usize)| {
        cases += c.0;
        pairs += c.1;
    };
    for rep in 0..1200 {
        let n = 1 + rep % 60;
        // dense random
        let a: Vec<f64> = (0..n * n).map(|_| rng.next()).collect();
        add(check(&a, n, Some(1e-8), "random"));
        // companion of a random polynomial (nalgebra #611)
        let a = companion(&mut rng, n);
        add(check(&a, n, None, "companion"));
        if rep % 3 == 0 {
            // graded entries over 1e±8 (unbalanced): a_ij = r 10^(8 (i - j) / n)
            let a: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (i, j) = ((k % n) as f64, (k / n) as f64);
                    rng.next() * 10f64.powf(8.0 * (i - j) / n as f64)
                })
                .collect();
            add(check(&a, n, None, "graded"));
            // scaled by 1e±8 as a whole
            let s = if rep % 2 == 0 { 1e8 } else { 1e-8 };
            let a: Vec<f64> = (0..n * n).map(|_| s * rng.next()).collect();
            add(check(&a, n, Some(1e-8), "scaled"));
        }
        if rep % 4 == 0 {
            // repeated / clustered eigenvalues: Q diag(d) Q^T with d from a few values (normal: eigenvalues
            // well conditioned), Q from the Schur form of a random matrix
            let r: Vec<f64> = (0..n * n).map(|_| rng.next()).collect();
            let (q, _) = francis_schur(&r, n).unwrap();
            let vals = [1.0, -2.0, 1.0 + 1e-10, 3.5];
            let d: Vec<f64> = (0..n).map(|_| vals[rng.below(vals.len())]).collect();
            let a: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (i, j) = (k % n, k / n);
                    (0..n).map(|l| q[i + l * n] * d[l] * q[j + l * n]).sum()
                })
                .collect();
            add(check(&a, n, Some(1e-8), "clustered"));
            // Jordan blocks (defective): eigenvalue 2 with ones on the superdiagonal, similarity by Q
            let mut jb = vec![0.0; n * n];
            for i in 0..n {
                jb[i + i * n] = 2.0;
                if i + 1 < n && rng.below(4) != 0 {
                    jb[i + (i + 1) * n] = 1.0;
                }
            }
            add(check(&jb, n, None, "jordan"));
            let a: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (i, j) = (k % n, k / n);
                    let mut s = 0.0;
                    for l in 0..n {
                        for m in 0..n {
                            s += q[i + l * n] * jb[l + m * n] * q[j + m * n];
                        }
                    }
                    s
                })
                .collect();
            add(check(&a, n, None, "jordan-rotated"));
            // already upper triangular
            let a: Vec<f64> = (0..n * n)
                .map(|k| if k % n <= k / n { rng.next() } else { 0.0 })
                .collect();
            add(check(&a, n, Some(1e-10), "triangular"));
            // zero matrix
            add(check(&vec![0.0; n * n], n, Some(0.0), "zero"));
            // integer matrix with rotations: blocks [[0, 1], [-1, 0]] along the diagonal
            let mut a = vec![0.0; n * n];
            for i in (0..n.saturating_sub(1)).step_by(2) {
                a[i + (i + 1) * n] = 1.0;
                a[(i + 1) + i * n] = -1.0;
            }
            add(check(&a, n, Some(1e-12), "rotations"));
        }
    }
    assert!(cases > 4000, "{cases} cases");
    assert!(pairs > 1000, "complex pairs exercised: {pairs}");
}

#[test]
fn lanv2_standard_form() {
    let mut rng = Rng(7);
    for k in 0..20000 {
        let s = 10f64.powi(rng.below(17) as i32 - 8);
        let (a, b, c, d) = if k % 5 == 0 {
            // equal diagonal, nearly equal eigenvalues
            let x = rng.next();
            (x, rng.next() * s, rng.next() * 1e-12, x)
        } else {
            (
                rng.next() * s,
                rng.next() * s,
                rng.next() * s,
                rng.next() * s,
            )
        };
        let ([aa, bb, cc, dd], cs, sn) = lanv2(a, b, c, d);
        assert!((cs * cs + sn * sn - 1.0).abs() < 4.0 * f64::EPSILON);
        if cc != 0.0 {
            assert_eq!(aa, dd);
            assert!(bb * cc < 0.0);
        }
        // [a b; c d] = [cs -sn; sn cs] [aa bb; cc dd] [cs sn; -sn cs]
        let m = [[aa, bb], [cc, dd]];
        let r = [[cs, -sn], [sn, cs]];
        let mut back = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                for p in 0..2 {
                    for q in 0..2 {
                        back[i][j] += r[i][p] * m[p][q] * r[j][q];
                    }
                }
            }
        }
        let scale = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
        let err = (back[0][0] - a)
            .abs()
            .max((back[0][1] - b).abs())
            .max((back[1][0] - c).abs())
            .max((back[1][1] - d).abs());
        assert!(
            err <= 8.0 * f64::EPSILON * scale,
            "k={k}: {err:e} vs {scale:e}"
        );
    }
}

#[test]
fn tiny_and_special() {
    // 1×1, 2×2 real pair (split), 2×2 complex, exactly standard input
    for (a, n) in [
        (vec![3.0], 1),
        (vec![1.0, 3.0, 2.0, 4.0], 2),
        (vec![0.0, -2.0, 1.0, 0.0], 2),
        (vec![1.0, 0.0, 0.0, 1.0], 2),
        (vec![0.0; 9], 3),
    ] {
        check(&a, n, Some(1e-14), "tiny");
    }
    // 0×0
    let (u, t) = francis_schur(&[], 0).unwrap();
    assert!(u.is_empty() && t.is_empty());
}
