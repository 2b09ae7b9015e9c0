//! The continuous algebraic Riccati equation: closed form, scipy's solutions
//! (`fixtures/care_scipy.json`, made by `fixtures/make_care.py`), many random problems, and the problems
//! without a stabilizing solution.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::linalg::{Matrix, care};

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
