//! The algebraic Riccati equations and LQ design: closed forms, scipy's and python-control's solutions
//! (`fixtures/care_scipy.json` by `fixtures/make_care.py`; `fixtures/riccati_scipy.json` by
//! `fixtures/make_riccati.py`: CARE with cross term, DARE with and without, lqr, dlqr, lqe, dlqe), hundreds
//! of seeded random problems, the estimator/regulator duality, and the problems without a stabilizing
//! solution or with bad input (by error kind and message).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::Error;
use seigyo::linalg::{GcareOutcome, Matrix, care, care_cross, dare, dare_cross, gcare};
use seigyo::robust::{dlqe, dlqr, lqe, lqr};

fn mat(v: &serde_json::Value) -> Matrix {
    let rows = v.as_array().unwrap();
    let n = rows.len();
    let m = rows[0].as_array().unwrap().len();
    Matrix::from_fn(n, m, |i, j| rows[i][j].as_f64().unwrap())
}

fn fro(m: &Matrix) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)] * m[(i, j)];
        }
    }
    s.sqrt()
}

/// Scalar: `2 a x - b^2 x^2/r + q = 0`, `x = (a r + sqrt(a^2 r^2 + b^2 q r))/b^2`.
#[test]
fn scalar_closed_form() {
    for (a, b, q, r) in [
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.2),
        (5.0, 2.0, 0.0, 1.0),
    ] {
        let c = care(
            &Matrix::from_fn(1, 1, |_, _| a),
            &Matrix::from_fn(1, 1, |_, _| b),
            &Matrix::from_fn(1, 1, |_, _| q),
            &Matrix::from_fn(1, 1, |_, _| r),
        )
        .unwrap();
        let want = (a * r + (a * a * r * r + b * b * q * r).sqrt()) / (b * b);
        assert!(
            (c.x[(0, 0)] - want).abs() <= 1e-13 * want.abs().max(1.0),
            "{a} {b} {q} {r}"
        );
    }
}

#[test]
fn matches_scipy() {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("fixtures/care_scipy.json")).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    for (k, c) in cases.iter().enumerate() {
        let (a, b, q, r, x) = (
            mat(&c["a"]),
            mat(&c["b"]),
            mat(&c["q"]),
            mat(&c["r"]),
            mat(&c["x"]),
        );
        let s = care(&a, &b, &q, &r).unwrap();
        let err = fro(&(&s.x - &x)) / fro(&x).max(1e-300);
        assert!(err < 1e-8, "case {k}: relative difference {err:e}");
        assert!(
            s.relative_residual <= 1e-10,
            "case {k}: residual {:e}",
            s.relative_residual
        );
    }
}

/// Many random stabilizable/detectable problems (a fixed-seed generator): residual <= 1e-10 relative, and
/// the closed loop stable.
#[test]
fn random_problems() {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut worst = 0.0f64;
    for trial in 0..300 {
        let n = 1 + trial % 8;
        let m = 1 + trial % 2;
        let a = Matrix::from_fn(n, n, |_, _| 2.0 * rnd());
        let b = Matrix::from_fn(n, m, |_, _| rnd());
        let c = Matrix::from_fn(n, n, |_, _| rnd());
        let q = &(&c.transpose() * &c) + &(&Matrix::identity(n) * 1e-2);
        let r = &Matrix::identity(m) * (0.5 + rnd().abs());
        let s = care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("trial {trial} (n = {n}): {e}"));
        worst = worst.max(s.relative_residual);
        assert!(
            s.relative_residual <= 1e-10,
            "trial {trial}: {:e}",
            s.relative_residual
        );
        assert!(s.closed_loop_poles.iter().all(|p| p.re < 0.0));
    }
    assert!(worst > 0.0);
}

/// No stabilizing solution: an unstable mode that B does not reach; an undamped mode that Q does not see.
#[test]
fn no_stabilizing_solution() {
    let a = Matrix::from_fn(2, 2, |i, j| if i == j { [1.0, -1.0][i] } else { 0.0 });
    let b = Matrix::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let q = Matrix::identity(2);
    let r = Matrix::identity(1);
    let e = care(&a, &b, &q, &r).unwrap_err();
    assert!(e.to_string().contains("no stabilizing solution"), "{e}");
    // an oscillator not seen by Q and not reached by B
    let a = Matrix::from_fn(3, 3, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => -1.0,
        (2, 2) => -1.0,
        _ => 0.0,
    });
    let b = Matrix::from_fn(3, 1, |i, _| if i == 2 { 1.0 } else { 0.0 });
    let q = Matrix::from_fn(3, 3, |i, j| if i == 2 && j == 2 { 1.0 } else { 0.0 });
    // no stabilizing solution: a computation without an answer
    let e = care(&a, &b, &q, &r).map(|_| ()).unwrap_err();
    assert!(matches!(e, seigyo::Error::Numerical(_)), "{e:?}");
    // bad input: A 2x2 with B 3x1 (dimension mismatch), R = 0 (not positive definite)
    let z = Matrix::zeros(1, 1);
    let i2 = Matrix::identity(2);
    let e = care(&i2, &b, &q, &r).map(|_| ()).unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
    let e = care(&a, &b, &q, &z).map(|_| ()).unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
}

fn m1(v: f64) -> Matrix {
    Matrix::from_fn(1, 1, |_, _| v)
}

fn rel_diff(a: &Matrix, b: &Matrix) -> f64 {
    fro(&(a - b)) / fro(b).max(1e-300)
}

/// A fixed-seed xorshift generator of uniform numbers in [-1, 1).
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn fixture() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/riccati_scipy.json")).unwrap()
}

/// scipy's `solve_continuous_are(..., s=S)` and `solve_discrete_are` (with and without `s`): relative
/// difference of `X` <= 1e-8, our residual <= 1e-10 (16 cases each, n 1..8, m 1..3).
#[test]
fn matches_scipy_cross_terms_and_dare() {
    let v = fixture();
    for name in ["care_s", "dare", "dare_s"] {
        let cases = v[name].as_array().unwrap();
        assert_eq!(cases.len(), 16, "{name}");
        for (k, c) in cases.iter().enumerate() {
            let (a, b, q, r, x) = (
                mat(&c["a"]),
                mat(&c["b"]),
                mat(&c["q"]),
                mat(&c["r"]),
                mat(&c["x"]),
            );
            let (got, res) = match name {
                "care_s" => {
                    let s = care_cross(&a, &b, &q, &r, &mat(&c["s"])).unwrap();
                    (s.x, s.relative_residual)
                }
                "dare" => {
                    let s = dare(&a, &b, &q, &r).unwrap();
                    (s.x, s.relative_residual)
                }
                _ => {
                    let s = dare_cross(&a, &b, &q, &r, &mat(&c["s"])).unwrap();
                    (s.x, s.relative_residual)
                }
            };
            let err = rel_diff(&got, &x);
            assert!(err < 1e-8, "{name} case {k}: relative difference {err:e}");
            assert!(res <= 1e-10, "{name} case {k}: residual {res:e}");
        }
    }
}

/// python-control's `lqr`, `dlqr` (with N), `lqe`, `dlqe`: gains and Riccati solutions within 1e-8
/// (relative), 16 cases each.
#[test]
fn matches_python_control_lq() {
    let v = fixture();
    for name in ["lqr", "dlqr"] {
        for (k, c) in v[name].as_array().unwrap().iter().enumerate() {
            let (a, b, q, r, n) = (
                mat(&c["a"]),
                mat(&c["b"]),
                mat(&c["q"]),
                mat(&c["r"]),
                mat(&c["n"]),
            );
            let s = if name == "lqr" {
                lqr(&a, &b, &q, &r, Some(&n)).unwrap()
            } else {
                dlqr(&a, &b, &q, &r, Some(&n)).unwrap()
            };
            let (ek, ex) = (rel_diff(&s.k, &mat(&c["k"])), rel_diff(&s.x, &mat(&c["x"])));
            assert!(
                ek < 1e-8 && ex < 1e-8,
                "{name} case {k}: K {ek:e}, X {ex:e}"
            );
        }
    }
    for name in ["lqe", "dlqe"] {
        for (k, c) in v[name].as_array().unwrap().iter().enumerate() {
            let (a, g, cm, qn, rn) = (
                mat(&c["a"]),
                mat(&c["g"]),
                mat(&c["c"]),
                mat(&c["qn"]),
                mat(&c["rn"]),
            );
            let s = if name == "lqe" {
                lqe(&a, &g, &cm, &qn, &rn, None).unwrap()
            } else {
                dlqe(&a, &g, &cm, &qn, &rn, None).unwrap()
            };
            let (el, ep) = (rel_diff(&s.l, &mat(&c["l"])), rel_diff(&s.p, &mat(&c["p"])));
            assert!(
                el < 1e-8 && ep < 1e-8,
                "{name} case {k}: L {el:e}, P {ep:e}"
            );
        }
    }
}

/// A random problem: `A` with eigenvalues spread over decades (`±10^[-2, 2]`, a similarity by a random
/// well-conditioned matrix), stable or unstable; `B` `n × m`; `Q = C^T C + 1e-3 I`; `R` with condition
/// number up to 1e6; a cross term `S` that keeps `[Q S; S^T R] > 0` half of the time.
struct Problem {
    a: Matrix,
    b: Matrix,
    q: Matrix,
    r: Matrix,
    s: Matrix,
}

fn random_problem(
    rnd: &mut impl FnMut() -> f64,
    n: usize,
    m: usize,
    trial: usize,
    discrete: bool,
) -> Problem {
    // T = I + 0.4 E (well conditioned), A = T D T^-1 with D block-diagonal (real or complex pairs)
    let t =
        &Matrix::identity(n) + &(&Matrix::from_fn(n, n, |_, _| rnd()) * (0.4 / (n as f64).sqrt()));
    let mut d = Matrix::zeros(n, n);
    let mut i = 0;
    while i < n {
        let mag = if discrete {
            // spectral radius 0.2 .. 1.6: stable and unstable
            0.2 + 0.7 * (rnd() + 1.0)
        } else {
            10f64.powf(2.0 * rnd())
        };
        let sign = if rnd() < -0.4 { 1.0 } else { -1.0 }; // about 30% unstable modes
        if i + 1 < n && rnd() > 0.0 {
            let (re, im) = if discrete {
                let th = std::f64::consts::PI * rnd().abs();
                (mag * th.cos(), mag * th.sin())
            } else {
                (sign * mag * 0.3, mag)
            };
            d[(i, i)] = re;
            d[(i + 1, i + 1)] = re;
            d[(i, i + 1)] = im;
            d[(i + 1, i)] = -im;
            i += 2;
        } else {
            d[(i, i)] = if discrete {
                mag * rnd().signum()
            } else {
                sign * mag
            };
            i += 1;
        }
    }
    let a = &(&t * &d) * &t.inverse(1e-12).unwrap();
    let b = Matrix::from_fn(n, m, |_, _| rnd());
    let c = Matrix::from_fn(n, n, |_, _| rnd());
    let q = &(&c.transpose() * &c) + &(&Matrix::identity(n) * 1e-3);
    // R = U diag(10^[0, 6]) U^T for every fourth trial, else diag(0.5..1.5)
    let r = if trial % 4 == 0 && m > 1 {
        let (u, _, _) = Matrix::from_fn(m, m, |_, _| rnd()).svd().unwrap();
        let dd = Matrix::from_fn(m, m, |i, j| {
            if i == j {
                10f64.powf(6.0 * i as f64 / (m - 1) as f64)
            } else {
                0.0
            }
        });
        let r = &(&u * &dd) * &u.transpose();
        Matrix::from_fn(m, m, |i, j| 0.5 * (r[(i, j)] + r[(j, i)]))
    } else {
        Matrix::from_fn(m, m, |i, j| if i == j { 1.0 + 0.5 * rnd() } else { 0.0 })
    };
    let s = if trial % 2 == 1 {
        // S = 0.5 Q^(1/2) W R^(1/2)-like: small enough for [Q S; S' R] > 0 (checked below by the solver's
        // success; the Schur complement Q - S R^-1 S^T >= 0 when |S| small)
        let s = Matrix::from_fn(n, m, |_, _| 0.02 * rnd());
        &s * r.norm_max().sqrt().min(1.0)
    } else {
        Matrix::zeros(n, m)
    };
    Problem { a, b, q, r, s }
}

/// 400 random CARE problems (n 1..20, m 1..4, stable and unstable A with poles over four decades, cross
/// terms, R with condition up to 1e6): residual <= 1e-9 relative, closed loop strictly stable, `X`
/// symmetric positive semidefinite where `[Q S; S^T R] >= 0` guarantees it (checked via x^T X x > 0 on
/// random vectors is skipped: the eigenvalue check is in the unit tests).
#[test]
fn random_care_wide() {
    let mut rnd = rng(0xC0FF_EE12_3456_789B);
    let mut worst = 0.0f64;
    for trial in 0..400 {
        let n = 1 + trial % 20;
        let m = 1 + (trial / 20) % 4;
        let p = random_problem(&mut rnd, n, m, trial, false);
        let s = care_cross(&p.a, &p.b, &p.q, &p.r, &p.s)
            .unwrap_or_else(|e| panic!("trial {trial} (n = {n}, m = {m}): {e}"));
        worst = worst.max(s.relative_residual);
        assert!(
            s.relative_residual <= 1e-9,
            "trial {trial} (n = {n}, m = {m}): residual {:e}",
            s.relative_residual
        );
        assert!(
            s.closed_loop_poles.iter().all(|z| z.re < 0.0),
            "trial {trial}"
        );
        // the gain is the documented formula
        let k = &p.r.inverse(1e-14).unwrap() * &(&(&p.b.transpose() * &s.x) + &p.s.transpose());
        assert!(rel_diff(&s.k, &k) < 1e-9, "trial {trial}");
    }
    assert!(worst > 0.0);
}

/// 400 random DARE problems (n 1..20, m 1..4, spectral radius 0.2..1.6, cross terms, R with condition up
/// to 1e6): residual <= 1e-9 relative, closed loop strictly inside the unit circle.
#[test]
fn random_dare_wide() {
    let mut rnd = rng(0xDA2E_0000_1234_5678);
    let mut worst = 0.0f64;
    for trial in 0..400 {
        let n = 1 + trial % 20;
        let m = 1 + (trial / 20) % 4;
        let p = random_problem(&mut rnd, n, m, trial, true);
        let s = dare_cross(&p.a, &p.b, &p.q, &p.r, &p.s)
            .unwrap_or_else(|e| panic!("trial {trial} (n = {n}, m = {m}): {e}"));
        worst = worst.max(s.relative_residual);
        assert!(
            s.relative_residual <= 1e-9,
            "trial {trial} (n = {n}, m = {m}): residual {:e}",
            s.relative_residual
        );
        assert!(
            s.closed_loop_poles.iter().all(|z| z.norm() < 1.0),
            "trial {trial}"
        );
    }
    assert!(worst > 0.0);
}

/// The H∞-type Riccati equation with indefinite `G = B2 B2^T - γ^-2 B1 B1^T`: 200 random problems with a
/// large `γ` (a stabilizing `X >= 0` exists) give residual <= 1e-9 and `A - G X` stable; lowering `γ`
/// to 0.01 on a stable `A` with `Q = C^T C` makes the outcome no longer stabilizing-and-`X >= 0`.
#[test]
fn gcare_indefinite_random() {
    let mut rnd = rng(0x6CA2_E000_0000_0001);
    let mut lost = 0;
    for trial in 0..200 {
        let n = 1 + trial % 12;
        let a = Matrix::from_fn(n, n, |i, j| rnd() - if i == j { 1.5 } else { 0.0 });
        let b1 = Matrix::from_fn(n, 1 + trial % 2, |_, _| rnd());
        let b2 = Matrix::from_fn(n, 1 + trial % 3, |_, _| rnd());
        let c = Matrix::from_fn(1 + trial % 2, n, |_, _| rnd());
        let q = &c.transpose() * &c;
        let g_of = |gamma: f64| {
            &(&b2 * &b2.transpose()) - &(&(&b1 * &b1.transpose()) * (1.0 / (gamma * gamma)))
        };
        match gcare(&a, &g_of(1e3), &q).unwrap() {
            GcareOutcome::Stabilizing(s) => {
                assert!(
                    s.relative_residual <= 1e-9,
                    "trial {trial}: {:e}",
                    s.relative_residual
                );
                assert!(
                    s.closed_loop_poles.iter().all(|z| z.re < 0.0),
                    "trial {trial}"
                );
                assert!(
                    s.is_psd(1e-10),
                    "trial {trial}: min eigenvalue {:e}",
                    s.min_eigenvalue
                );
            }
            other => panic!("trial {trial}: {other:?}"),
        }
        match gcare(&a, &g_of(0.01), &q).unwrap() {
            GcareOutcome::Stabilizing(s) if s.is_psd(1e-10) => {}
            _ => lost += 1,
        }
    }
    // a tiny γ is below the optimum for most plants
    assert!(lost > 50, "{lost}");
}

/// `gcare` along a γ sweep of the H∞ X-Riccati equation `A'X + XA - X (B2 B2' - γ^-2 B1 B1') X + C'C = 0`:
/// every solution it calls stabilizing is checked here independently — the residual recomputed from `X`
/// (relative to the terms, at most 1e-6) and the eigenvalues of `A - G X` (open left half-plane) — and the
/// feasible set `{γ : stabilizing X >= 0}` must be an interval `[γ_x, ∞)` on the grid (Doyle et al., IEEE TAC
/// 34, 1989: `X∞(γ)` exists and is `>= 0` for every `γ` above the first that has one), up to one grid step of
/// numerical doubt at its edge. Unstable and stable `A`, 40 γ values from 100 down to 0.01 on 150 plants.
/// Before the `Inaccurate` outcome, candidates with relative residuals of 0.4–0.9 were returned as
/// stabilizing near the edge (seen by the H∞ synthesis).
#[test]
fn gcare_gamma_sweep_is_accurate_and_monotone() {
    let mut rnd = rng(0x6CA2_E000_0000_0002);
    let (mut feasible_seen, mut inaccurate) = (0, 0);
    for trial in 0..150 {
        let n = 2 + trial % 7;
        let shift = if trial % 2 == 0 { 1.5 } else { 0.2 };
        let a = Matrix::from_fn(n, n, |i, j| rnd() - if i == j { shift } else { 0.0 });
        let b1 = Matrix::from_fn(n, 1 + trial % 2, |_, _| rnd());
        let b2 = Matrix::from_fn(n, 1 + trial % 3, |_, _| rnd());
        let c = Matrix::from_fn(1 + trial % 2, n, |_, _| rnd());
        let q = &c.transpose() * &c;
        let mut feasible = Vec::new();
        for k in 0..40 {
            let gamma = 100f64 * (1e-4f64).powf(k as f64 / 39.0);
            let g =
                &(&b2 * &b2.transpose()) - &(&(&b1 * &b1.transpose()) * (1.0 / (gamma * gamma)));
            let ok = match gcare(&a, &g, &q).unwrap() {
                GcareOutcome::Stabilizing(s) => {
                    let x = &s.x;
                    let xa = x * &a;
                    let xgx = &(x * &g) * x;
                    let res = &(&(&xa + &xa.transpose()) - &xgx) + &q;
                    let den = 2.0 * xa.norm_fro() + xgx.norm_fro() + q.norm_fro();
                    let rel = res.norm_fro() / den.max(1e-300);
                    assert!(
                        rel <= 1e-6,
                        "trial {trial}, γ = {gamma:e}: residual {rel:e}"
                    );
                    let acl = &a - &(&g * x);
                    let worst = acl
                        .eigenvalues()
                        .unwrap()
                        .iter()
                        .map(|z| z.re)
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        worst < 0.0,
                        "trial {trial}, γ = {gamma:e}: A - G X pole {worst:e}"
                    );
                    s.is_psd(1e-8)
                }
                GcareOutcome::Inaccurate { .. } => {
                    inaccurate += 1;
                    false
                }
                _ => false,
            };
            feasible.push(ok);
        }
        // decreasing γ: feasible, then (after at most one doubtful step) infeasible for good
        if let Some(first_bad) = feasible.iter().position(|f| !f) {
            let later_good = feasible[first_bad + 1..]
                .iter()
                .skip(1)
                .filter(|f| **f)
                .count();
            assert_eq!(
                later_good, 0,
                "trial {trial}: feasible set not an interval: {feasible:?}"
            );
        }
        feasible_seen += feasible.iter().filter(|f| **f).count();
    }
    assert!(feasible_seen > 1000, "{feasible_seen}");
    eprintln!("γ sweep: {feasible_seen} feasible points, {inaccurate} inaccurate outcomes");
}

/// Closed forms: the scalar DARE `a^2 x - x - a^2 b^2 x^2/(r + b^2 x) + q = 0`, the double-integrator LQR
/// (`X = [√3 1; 1 √3]`, `K = [1 √3]`) and the scalar H∞-type equation.
#[test]
fn closed_forms() {
    for (a, b, q, r) in [
        (1.0f64, 1.0f64, 1.0f64, 1.0f64),
        (2.0, 0.5, 3.0, 0.2),
        (0.5, 2.0, 0.0, 1.0),
        (-1.5, 1.0, 2.0, 4.0),
    ] {
        // b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0, the positive root
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let s = dare(&m1(a), &m1(b), &m1(q), &m1(r)).unwrap();
        assert!(
            (s.x[(0, 0)] - x).abs() <= 1e-13 * x.max(1.0),
            "{a} {b} {q} {r}: {} vs {x}",
            s.x[(0, 0)]
        );
        let k = a * b * x / (r + b * b * x);
        assert!((s.k[(0, 0)] - k).abs() <= 1e-13 * k.abs().max(1.0));
    }
    let a: Matrix = "0 1; 0 0".parse().unwrap();
    let b: Matrix = "0; 1".parse().unwrap();
    let s = lqr(&a, &b, &Matrix::identity(2), &Matrix::identity(1), None).unwrap();
    let r3 = 3f64.sqrt();
    let x: Matrix = format!("{r3} 1; 1 {r3}").parse().unwrap();
    assert!(
        rel_diff(&s.x, &x) < 1e-13
            && (s.k[(0, 1)] - r3).abs() < 1e-13
            && (s.k[(0, 0)] - 1.0).abs() < 1e-13
    );
    // poles of s^2 + √3 s + 1: -√3/2 ± j/2
    for p in &s.closed_loop_poles {
        assert!((p.re + r3 / 2.0).abs() < 1e-12 && (p.im.abs() - 0.5).abs() < 1e-12);
    }
    // 2 a x - g x^2 + q = 0 with g < 0 and a real stabilizing root: a = -2, g = -1, q = 1: x^2 - 4x + 1 = 0,
    // x = 2 - √3 (a - g x = -2 + x < 0)
    let GcareOutcome::Stabilizing(s) = gcare(&m1(-2.0), &m1(-1.0), &m1(1.0)).unwrap() else {
        panic!()
    };
    assert!((s.x[(0, 0)] - (2.0 - r3)).abs() < 1e-14);
}

/// Duality: the Kalman gain is the transposed LQR gain of the dual system, continuous and discrete; and
/// the discrete LQR of a sampled system approaches the continuous one as `Ts -> 0`
/// (`X_d / Ts -> X_c` with `Q_d = Q Ts`, `R_d = R Ts`).
#[test]
fn duality() {
    let mut rnd = rng(0xD0A1_1177_0000_0042);
    for trial in 0..60 {
        let n = 1 + trial % 7;
        let (w, p) = (1 + trial % 3, 1 + trial % 2);
        let mut a = Matrix::from_fn(n, n, |_, _| rnd());
        let g = Matrix::from_fn(n, w, |_, _| rnd());
        let c = Matrix::from_fn(p, n, |_, _| rnd());
        let qn = &Matrix::identity(w) * 2.0;
        let rn = &Matrix::identity(p) * 0.5;
        let nn = Matrix::from_fn(w, p, |_, _| 0.1 * rnd());
        let e = lqe(&a, &g, &c, &qn, &rn, Some(&nn)).unwrap();
        let gq = &(&g * &qn) * &g.transpose();
        let k = lqr(&a.transpose(), &c.transpose(), &gq, &rn, Some(&(&g * &nn))).unwrap();
        assert!(
            rel_diff(&e.l, &k.k.transpose()) < 1e-12 && rel_diff(&e.p, &k.x) < 1e-12,
            "trial {trial}"
        );
        // L = (P C^T + G NN) RN^-1
        let l = &(&(&e.p * &c.transpose()) + &(&g * &nn)) * &rn.inverse(1e-14).unwrap();
        assert!(rel_diff(&e.l, &l) < 1e-10, "trial {trial}");
        // discrete
        let rho = a
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        a = &a * (1.2 / rho.max(1e-3));
        let e = dlqe(&a, &g, &c, &qn, &rn, None).unwrap();
        let k = dlqr(&a.transpose(), &c.transpose(), &gq, &rn, None).unwrap();
        assert!(rel_diff(&e.l, &k.k.transpose()) < 1e-12, "trial {trial}");
        assert!(e.closed_loop_poles.iter().all(|z| z.norm() < 1.0));
        // MATLAB's innovation gain M and python-control's predictor gain: L = A M
        let m = e.m.clone().unwrap();
        assert!(rel_diff(&e.l, &(&a * &m)) < 1e-10, "trial {trial}");
    }
    // continuous limit of the discrete LQR: double integrator, Euler-sampled
    let a: Matrix = "0 1; 0 0".parse().unwrap();
    let b: Matrix = "0; 1".parse().unwrap();
    let xc = lqr(&a, &b, &Matrix::identity(2), &Matrix::identity(1), None)
        .unwrap()
        .x;
    let mut prev = f64::INFINITY;
    for ts in [1e-1, 1e-2, 1e-3] {
        let ad = &Matrix::identity(2) + &(&a * ts);
        let bd = &b * ts;
        let xd = dlqr(
            &ad,
            &bd,
            &(&Matrix::identity(2) * ts),
            &(&Matrix::identity(1) * ts),
            None,
        )
        .unwrap()
        .x;
        let err = rel_diff(&xd, &xc);
        assert!(err < prev && err < 2.0 * ts, "Ts = {ts}: {err:e}");
        prev = err;
    }
}

/// Bad input and no stabilizing solution, each by error kind and message content.
#[test]
fn errors_by_kind_and_message() {
    let i2 = Matrix::identity(2);
    let i1 = Matrix::identity(1);
    let b: Matrix = "0; 1".parse().unwrap();
    let a: Matrix = "0 1; -1 0".parse().unwrap();
    let expect = |e: Error, kind: &str, words: &[&str]| {
        assert_eq!(e.kind(), kind, "{e}");
        let msg = e.to_string();
        for w in words {
            assert!(msg.contains(w), "{msg:?} lacks {w:?}");
        }
    };
    // mismatched sizes
    expect(
        care(&i2, &Matrix::zeros(3, 1), &i2, &i1).unwrap_err(),
        "invalid_input",
        &["dimension mismatch", "B is 3×1"],
    );
    expect(
        dare(&i2, &b, &Matrix::identity(3), &i1).unwrap_err(),
        "invalid_input",
        &["Q is 3×3"],
    );
    expect(
        care_cross(&i2, &b, &i2, &i1, &Matrix::zeros(1, 2)).unwrap_err(),
        "invalid_input",
        &["S is 1×2"],
    );
    expect(
        care(&Matrix::zeros(2, 3), &b, &i2, &i1).unwrap_err(),
        "invalid_input",
        &["A is 2×3", "square"],
    );
    // non-symmetric Q
    let qn: Matrix = "1 2; 0 1".parse().unwrap();
    expect(
        care(&a, &b, &qn, &i1).unwrap_err(),
        "invalid_input",
        &["Q must be symmetric"],
    );
    expect(
        dare(&a, &b, &qn, &i1).unwrap_err(),
        "invalid_input",
        &["Q must be symmetric"],
    );
    // indefinite R (care, lqr, dlqr); singular R (dare)
    let ri: Matrix = "1 0; 0 -1".parse().unwrap();
    let b2 = Matrix::identity(2);
    expect(
        care(&a, &b2, &i2, &ri).unwrap_err(),
        "invalid_input",
        &["R must be positive definite"],
    );
    expect(
        lqr(&a, &b2, &i2, &ri, None).unwrap_err(),
        "invalid_input",
        &["lqr", "positive definite"],
    );
    expect(
        dlqr(&a, &b2, &i2, &ri, None).unwrap_err(),
        "invalid_input",
        &["dlqr", "positive definite"],
    );
    expect(
        dare(&a, &b, &i2, &Matrix::zeros(1, 1)).unwrap_err(),
        "invalid_input",
        &["R is singular"],
    );
    // non-finite
    expect(
        care(&a, &b, &(&i2 * f64::NAN), &i1).unwrap_err(),
        "invalid_input",
        &["non-finite"],
    );
    // unstabilizable: the unstable mode 1 (continuous) / 2 (discrete) that B does not reach
    let au: Matrix = "1 0; 0 -1".parse().unwrap();
    expect(
        care(&au, &b, &i2, &i1).unwrap_err(),
        "numerical",
        &[
            "no stabilizing solution",
            "not the graph",
            "not stabilizable",
        ],
    );
    let GcareOutcome::NotAGraph { rcond } = gcare(&au, &(&b * &b.transpose()), &i2).unwrap() else {
        panic!()
    };
    assert!(rcond < 1e-12);
    let ad: Matrix = "2 0; 0 0.5".parse().unwrap();
    expect(
        dare(&ad, &b, &i2, &i1).unwrap_err(),
        "numerical",
        &["no stabilizing solution", "not stabilizable"],
    );
    // undetectable in the dual: an unstable mode the output does not see
    expect(
        lqe(&au, &i2, &"0 1".parse().unwrap(), &i2, &i1, None).unwrap_err(),
        "numerical",
        &["lqe", "no stabilizing solution"],
    );
    // imaginary-axis Hamiltonian eigenvalues: an undamped oscillator that Q does not see and B does not reach
    let a3: Matrix = "0 1 0; -1 0 0; 0 0 -1".parse().unwrap();
    let b3: Matrix = "0; 0; 1".parse().unwrap();
    let q3: Matrix = "0 0 0; 0 0 0; 0 0 1".parse().unwrap();
    expect(
        care(&a3, &b3, &q3, &i1).unwrap_err(),
        "numerical",
        &["imaginary axis"],
    );
    let GcareOutcome::ImaginaryAxis { distance, .. } =
        gcare(&a3, &(&b3 * &b3.transpose()), &q3).unwrap()
    else {
        panic!()
    };
    assert!(distance < 1e-8, "{distance:e}");
    // the same for gcare with an indefinite G: 2x + x^2 + 2 = 0 has no real root, H has eigenvalues ±j
    assert!(matches!(
        gcare(&m1(1.0), &m1(-1.0), &m1(2.0)).unwrap(),
        GcareOutcome::ImaginaryAxis { .. }
    ));
    // unit circle: a rotation that Q does not see and B does not reach
    let th = 0.7f64;
    let ar = Matrix::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) | (1, 1) => th.cos(),
        (0, 1) => th.sin(),
        (1, 0) => -th.sin(),
        (2, 2) => 0.5,
        _ => 0.0,
    });
    expect(
        dare(&ar, &b3, &q3, &i1).unwrap_err(),
        "numerical",
        &["no stabilizing solution", "unit circle"],
    );
    // gcare's own input checks
    expect(
        gcare(&i2, &qn, &i2).unwrap_err(),
        "invalid_input",
        &["G must be symmetric"],
    );
}

/// `G = 0`: the equation is the Lyapunov equation `A^T X + X A + Q = 0`, with a stabilizing solution exactly
/// when `A` is Hurwitz. 300 random problems (n 1..12, A from `random_problem`: 78 stable, the rest with an unstable mode):
/// stable A gives `Stabilizing` with X equal to `lyap(A^T, Q)` (an independent call of the Lyapunov solver,
/// checked by its own residual) to 1e-10 relative and `A`'s eigenvalues as the closed-loop poles; any
/// unstable A is refused. `Q = 0` with stable A (the X∞ of an H∞ model-matching problem) gives X = 0
/// exactly.
#[test]
fn gcare_without_g_is_a_lyapunov_equation() {
    let mut rnd = rng(0x0005_eed0_f000_06a0);
    let (mut stable, mut unstable) = (0, 0);
    for trial in 0..300 {
        let n = 1 + trial % 12;
        let p = random_problem(&mut rnd, n, 1, trial, false);
        let g = Matrix::zeros(n, n);
        let hurwitz =
            p.a.eigenvalues()
                .unwrap()
                .iter()
                .all(|z| z.re < -1e-9 * fro(&p.a));
        let out = gcare(&p.a, &g, &p.q).unwrap();
        match (hurwitz, out) {
            (true, GcareOutcome::Stabilizing(s)) => {
                stable += 1;
                let want = seigyo::linalg::lyap(&p.a.transpose(), &p.q).unwrap();
                // the reference's own residual, so that the comparison is against a checked truth
                let res = &(&(&p.a.transpose() * &want) + &(&want * &p.a)) + &p.q;
                assert!(
                    fro(&res) <= 1e-11 * (2.0 * fro(&p.a) * fro(&want) + fro(&p.q)),
                    "trial {trial}: lyap residual"
                );
                assert!(
                    rel_diff(&s.x, &want) < 1e-10,
                    "trial {trial}: {}",
                    rel_diff(&s.x, &want)
                );
                assert!(s.relative_residual < 1e-12, "trial {trial}");
                let mut ev = p.a.eigenvalues().unwrap();
                let mut cl = s.closed_loop_poles.clone();
                ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
                cl.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
                for (x, y) in ev.iter().zip(&cl) {
                    assert!((x - y).norm() <= 1e-12 * (1.0 + x.norm()), "trial {trial}");
                }
                // Q = 0: X = 0 exactly, accepted
                let z = gcare(&p.a, &g, &Matrix::zeros(n, n)).unwrap();
                let GcareOutcome::Stabilizing(z) = z else {
                    panic!("trial {trial}: Q = 0 refused: {z:?}")
                };
                assert_eq!(fro(&z.x), 0.0, "trial {trial}");
            }
            (false, GcareOutcome::Stabilizing(_)) => {
                panic!("trial {trial}: unstable A with G = 0 has no stabilizing solution")
            }
            (false, _) => unstable += 1,
            (true, o) => panic!("trial {trial}: stable A refused: {o:?}"),
        }
    }
    assert!(stable >= 60 && unstable >= 100, "{stable} {unstable}");
}

/// Scale invariance: `X` solves `(A, G, Q)` exactly when `X / k²` solves `(A, k² G, Q / k²)` (the equation
/// divided by `k²`; the same closed loop `A − G X`). Over `k = 10^-4 .. 10^4` every random CARE problem must
/// give the same verdict and `k² X_k = X_1` to 1e-7 relative — including problems with a slow closed-loop pole
/// (a mode at `−1e-3` that `B` does not reach), which an axis test scaled by the unbalanced `||H||` (of
/// order `k²` here) called "on the imaginary axis" (the crane's regularized H∞ filter Riccati, and the
/// companion-form S&P Example 2.11 plant, were refused so).
#[test]
fn care_verdict_is_invariant_under_g_q_scaling() {
    let mut rnd = rng(0x5ca1_e001);
    let mut checked = 0;
    for trial in 0..120 {
        let n = 2 + trial % 7;
        let mut p = random_problem(&mut rnd, n, 1 + trial % 2, trial, false);
        if trial % 2 == 0 {
            // an unreachable stable slow mode: the last state decoupled, A[n-1][n-1] = -1e-3, B's row 0
            for j in 0..n {
                p.a[(n - 1, j)] = 0.0;
                p.a[(j, n - 1)] = 0.0;
            }
            p.a[(n - 1, n - 1)] = -1e-3;
            for j in 0..p.b.ncols() {
                p.b[(n - 1, j)] = 0.0;
            }
        }
        let rinv = p.r.inverse(1e-12).unwrap();
        let g = &(&p.b * &rinv) * &p.b.transpose();
        let g = Matrix::from_fn(n, n, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
        let base = gcare(&p.a, &g, &p.q).unwrap();
        let GcareOutcome::Stabilizing(x1) = base else {
            continue; // an unstabilizable draw: the verdict is tested below for the solvable ones
        };
        for e in [-4, -2, 2, 4] {
            let k2 = 10f64.powi(2 * e);
            let out = gcare(&p.a, &(&g * k2), &(&p.q * (1.0 / k2))).unwrap();
            let GcareOutcome::Stabilizing(xk) = out else {
                panic!("trial {trial}, k = 1e{e}: refused: {out:?}")
            };
            let back = &xk.x * k2;
            assert!(
                rel_diff(&back, &x1.x) < 1e-7,
                "trial {trial}, k = 1e{e}: {}",
                rel_diff(&back, &x1.x)
            );
        }
        checked += 1;
    }
    assert!(checked > 80, "{checked}");
}
