use super::*;

fn sorted(mut v: Vec<C64>) -> Vec<C64> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

/// The hand-written QR iteration against faer's eigensolver on random Hessenberg matrices.
#[test]
fn hqr_matches_faer_on_random_hessenberg() {
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for n in 1..=9 {
        for _ in 0..20 {
            let mut h = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    if i <= j + 1 {
                        h[i * n + j] = rnd();
                    }
                }
            }
            let m = Mat::<f64>::from_fn(n, n, |i, j| h[i * n + j]);
            let ours = sorted(hessenberg_eigenvalues(&mut h.clone(), n).expect("converges"));
            let theirs = sorted(eigenvalues_faer(m.as_ref()).unwrap());
            // Compare as multisets: every eigenvalue of ours close to one of faer's.
            for z in &ours {
                let d = theirs
                    .iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-8, "n={n}: {z} not among {theirs:?}");
            }
            let sum_ours: C64 = ours.iter().sum();
            let trace: f64 = (0..n).map(|i| m[(i, i)]).sum();
            assert!((sum_ours.re - trace).abs() < 1e-10 * (1.0 + trace.abs()));
        }
    }
}

/// e^A for a rotation generator and a Jordan block, against closed forms.
#[test]
fn expm_closed_forms() {
    let t: f64 = 7.3;
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => -t,
        (1, 0) => t,
        _ => 0.0,
    });
    let e = expm(a.as_ref()).unwrap();
    assert!((e[(0, 0)] - t.cos()).abs() < 1e-13 && (e[(1, 0)] - t.sin()).abs() < 1e-13);
    // Jordan block [[l, 1], [0, l]]: e^l [[1, 1], [0, 1]]
    let l: f64 = -3.0;
    let j = Mat::from_fn(2, 2, |i, k| {
        if i == k {
            l
        } else if k == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let e = expm(j.as_ref()).unwrap();
    assert!((e[(0, 1)] - l.exp()).abs() < 1e-15 && (e[(0, 0)] - l.exp()).abs() < 1e-15);
}

/// `e^A` against its Taylor series summed in extended steps (an independent, slow method) for a
/// matrix of moderate norm, and the semigroup identity `e^A e^A = e^{2A}`.
#[test]
fn expm_against_taylor_series() {
    let n = 6;
    let a: Vec<f64> = (0..n * n)
        .map(|k| ((k * 7919 % 23) as f64 - 11.0) / 8.0)
        .collect();
    let e = expm_small(&a, n).unwrap();
    // Taylor series of e^{A/16} (converges fast), then squared four times.
    let mut term: Vec<f64> = (0..n * n)
        .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
        .collect();
    let mut sum = term.clone();
    let x: Vec<f64> = a.iter().map(|v| v / 16.0).collect();
    let mm = |p: &[f64], q: &[f64]| -> Vec<f64> {
        (0..n * n)
            .map(|k| (0..n).map(|l| p[(k / n) * n + l] * q[l * n + k % n]).sum())
            .collect()
    };
    for j in 1..40 {
        term = mm(&term, &x).iter().map(|v| v / j as f64).collect();
        for k in 0..n * n {
            sum[k] += term[k];
        }
    }
    for _ in 0..4 {
        sum = mm(&sum, &sum);
    }
    for k in 0..n * n {
        assert!(
            (e[k] - sum[k]).abs() <= 1e-12 * sum[k].abs().max(1.0),
            "{k}: {} vs {}",
            e[k],
            sum[k]
        );
    }
    let a2: Vec<f64> = a.iter().map(|v| 2.0 * v).collect();
    let e2 = expm_small(&a2, n).unwrap();
    let ee = mm(&e, &e);
    for k in 0..n * n {
        assert!((e2[k] - ee[k]).abs() <= 1e-11 * e2[k].abs().max(1.0));
    }
}

#[test]
fn small_eigenvalues_match_faer_on_random_matrices() {
    let mut seed = 987654321u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    for n in 1..=12 {
        for _ in 0..10 {
            let m = Mat::<f64>::from_fn(n, n, |_, _| rnd());
            let ours = sorted(eigenvalues(m.as_ref()).unwrap());
            let theirs = sorted(eigenvalues_faer(m.as_ref()).unwrap());
            for z in &ours {
                let d = theirs
                    .iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-9, "n={n}: {z} not among {theirs:?}");
            }
        }
    }
}

#[test]
fn logm_inverts_expm() {
    let a = Mat::from_fn(3, 3, |i, j| {
        [[-1.0, 2.0, 0.0], [-2.0, -1.0, 0.5], [0.0, 0.3, -4.0]][i][j]
    });
    let e = expm(a.as_ref()).unwrap();
    let l = logm(e.as_ref()).unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert!(
                (l[(i, j)] - a[(i, j)]).abs() < 1e-12,
                "{i},{j}: {} vs {}",
                l[(i, j)],
                a[(i, j)]
            );
        }
    }
    let neg = Mat::from_fn(1, 1, |_, _| -2.0);
    let r = logm(neg.as_ref());
    assert!(
        matches!(&r, Err(Error::Unsupported(m)) if m.contains("eigenvalue -2") && m.contains("no real logarithm")),
        "{:?}",
        r.as_ref().err()
    );
}

#[test]
fn balance_keeps_eigenvalues() {
    // A badly scaled matrix with known eigenvalues 1, 2, 3 (upper triangular in disguise).
    let n = 3;
    let mut a = vec![1.0, 1e6, 1e12, 0.0, 2.0, 1e6, 0.0, 0.0, 3.0];
    balance(&mut a, n);
    let ev = sorted(hessenberg_eigenvalues(&mut a, n).unwrap());
    for (k, z) in ev.iter().enumerate() {
        assert!((z.re - (k as f64 + 1.0)).abs() < 1e-12 && z.im == 0.0);
    }
}

/// The blocked path of `expm` (n >= EXPM_BLOCKED_MIN) against closed forms at n = 24..64: a block diagonal of
/// rotation generators `[[0, -w], [w, 0]]` (e^ = rotations by w), a Jordan block of size n with eigenvalue
/// l (e^J has `e^l / k!` on its k-th superdiagonal), and agreement with the plain loops of `expm_small` on
/// random dense matrices (the same algorithm, other rounding) to 1e-12 relative.
#[test]
fn expm_blocked_path_closed_forms() {
    for n in [EXPM_BLOCKED_MIN, 32, 40, 64] {
        let w: Vec<f64> = (0..n / 2).map(|k| 0.3 + 1.7 * k as f64).collect();
        let a = Mat::from_fn(n, n, |i, j| {
            let b = i / 2;
            if b != j / 2 || 2 * b + 1 >= n {
                0.0
            } else if i % 2 == 0 && j % 2 == 1 {
                -w[b]
            } else if i % 2 == 1 && j % 2 == 0 {
                w[b]
            } else {
                0.0
            }
        });
        let e = expm(a.as_ref()).unwrap();
        for b in 0..n / 2 {
            let (c, s) = (w[b].cos(), w[b].sin());
            let i = 2 * b;
            // squarings of a rotation by up to 2^s lose ~s ulps of the angle, relative to max(w)
            let tol = 1e-14 * w[n / 2 - 1];
            assert!(
                (e[(i, i)] - c).abs() < tol && (e[(i + 1, i)] - s).abs() < tol,
                "n {n} block {b}: {} {} vs {c} {s}",
                e[(i, i)],
                e[(i + 1, i)]
            );
        }
        let l = -0.7;
        let j = Mat::from_fn(n, n, |i, k| {
            if i == k {
                l
            } else if k == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let e = expm(j.as_ref()).unwrap();
        let mut fact = 1.0;
        for k in 0..n {
            if k > 0 {
                fact *= k as f64;
            }
            let truth = l.exp() / fact;
            let got = e[(0, k)];
            assert!(
                (got - truth).abs() <= 1e-13 * truth.abs().max(1e-300) + 1e-16,
                "n {n} superdiagonal {k}: {got:e} vs {truth:e}"
            );
        }
        let mut seed = 99u64 + n as u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let flat: Vec<f64> = (0..n * n)
            .map(|_| rnd() * 4.0 / (n as f64).sqrt())
            .collect();
        let m = Mat::from_fn(n, n, |i, k| flat[i * n + k]);
        let e1 = expm(m.as_ref()).unwrap();
        let e2 = expm_small(&flat, n).unwrap();
        let scale = e2.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for i in 0..n {
            for k in 0..n {
                assert!(
                    (e1[(i, k)] - e2[i * n + k]).abs() <= 1e-12 * scale,
                    "n {n} ({i}, {k})"
                );
            }
        }
    }
}
