use super::*;

fn p(c: &[f64]) -> Poly {
    Poly::new(c.to_vec())
}

#[test]
fn arithmetic_and_eval() {
    let a = p(&[1.0, 2.0]); // s + 2
    let b = p(&[1.0, -3.0, 1.0]);
    assert_eq!((&a * &b).coeffs(), &[1.0, -1.0, -5.0, 2.0]);
    assert_eq!((&a + &b).coeffs(), &[1.0, -2.0, 3.0]);
    assert_eq!((&b - &b).coeffs(), &[0.0]);
    assert_eq!(b.derivative().coeffs(), &[2.0, -3.0]);
    // compose: b(a(s)) = (s+2)^2 - 3(s+2) + 1 = s^2 + s - 1
    assert_eq!(b.compose(&a).coeffs(), &[1.0, 1.0, -1.0]);
    assert_eq!(b.mirror().coeffs(), &[1.0, 3.0, 1.0]);
    let z = C64::new(0.3, -1.7);
    let direct = z * z - 3.0 * z + 1.0;
    assert!((b.eval_c(z) - direct).norm() < 1e-14);
    for w in [0.0, 0.5, 3.0, 100.0] {
        let q = p(&[2.0, -1.0, 3.0, 0.5, 7.0]);
        let d = q.eval_c(C64::new(0.0, w));
        assert!((q.eval_jw(w) - d).norm() <= 1e-14 * (1.0 + d.norm()));
    }
    let (q, r) = p(&[1.0, 0.0, 0.0, -1.0]).div_rem(&p(&[1.0, -1.0])).unwrap();
    assert_eq!(q.coeffs(), &[1.0, 1.0, 1.0]);
    assert!(r.is_zero());
}

#[test]
fn multiple_roots_are_exact_when_the_coefficients_are() {
    // (s+100)^4 = s^4 + 400 s^3 + 60000 s^2 + 4e6 s + 1e8: all coefficients exact in binary.
    let q = p(&[1.0, 100.0]).pow(4);
    let r = q.roots().unwrap();
    assert_eq!(r.len(), 4);
    for z in &r {
        assert_eq!(*z, C64::new(-100.0, 0.0), "{r:?}");
    }
    // Mixed: (s+1)^3 (s-2)(s^2+2s+5)
    let q = &(&p(&[1.0, 1.0]).pow(3) * &p(&[1.0, -2.0])) * &p(&[1.0, 2.0, 5.0]);
    let r = q.roots().unwrap();
    let expect = [
        C64::new(2.0, 0.0),
        C64::new(-1.0, 2.0),
        C64::new(-1.0, 0.0),
        C64::new(-1.0, 0.0),
        C64::new(-1.0, 0.0),
        C64::new(-1.0, -2.0),
    ];
    for (a, b) in r.iter().zip(expect.iter()) {
        assert!((a - b).norm() < 1e-12, "{r:?}");
    }
}

#[test]
fn distinct_close_roots_stay_distinct() {
    // (s+1)(s+1.001): not a double root; both must come back to about 1e-10.
    let q = &p(&[1.0, 1.0]) * &p(&[1.0, 1.001]);
    let r = q.roots().unwrap();
    assert!(
        (r[0].re + 1.0).abs() < 1e-10 && (r[1].re + 1.001).abs() < 1e-10,
        "{r:?}"
    );
}

#[test]
fn wilkinson_like_and_scaled() {
    // Roots 1..10: each back to a relative accuracy that the conditioning allows (~1e-8 here).
    let roots: Vec<C64> = (1..=10).map(|k| C64::new(k as f64, 0.0)).collect();
    let q = Poly::from_roots(&roots, 1.0);
    let mut r = q.roots().unwrap();
    r.reverse();
    for (k, z) in r.iter().enumerate() {
        assert!(
            (z.re - (k + 1) as f64).abs() < 1e-7 && z.im.abs() < 1e-7,
            "{r:?}"
        );
    }
    // Widely scaled roots 1e-3, 1, 1e3 with zero roots.
    let q = &Poly::from_roots(
        &[
            C64::new(-1e-3, 0.0),
            C64::new(-1.0, 0.0),
            C64::new(-1e3, 0.0),
        ],
        2.0,
    ) * &p(&[1.0, 0.0, 0.0]);
    let r = q.roots().unwrap();
    let want = [0.0, 0.0, -1e-3, -1.0, -1e3];
    for (z, w) in r.iter().zip(want) {
        assert!(
            (z.re - w).abs() <= 1e-13 * w.abs().max(1e-3) && z.im == 0.0,
            "{r:?}"
        );
    }
}

#[test]
fn roots_errors() {
    let r = Poly::zero().roots();
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("zero polynomial")),
        "{r:?}"
    );
    let r = p(&[1.0, f64::NAN]).roots();
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("non-finite")),
        "{r:?}"
    );
    assert!(p(&[3.0]).roots().unwrap().is_empty());
}

#[test]
fn diophantine_by_substitution() {
    // A = s^2 + s (plant den), B = 1, C = (s+1)^3 ... and a coprime pair with deg B > 0.
    let cases = [
        (
            p(&[1.0, 1.0, 0.0]),
            p(&[2.0, 1.0]),
            p(&[1.0, 3.0, 3.0, 1.0]),
        ),
        (
            p(&[0.25, 1.25, 1.0, 0.0]),
            p(&[1.0]),
            p(&[0.25, 1.25, 3.125, 3.125]),
        ),
        (
            p(&[1.0, -2.0, 0.0]),
            p(&[1.0, 3.0]),
            Poly::from_roots(&[C64::new(-5.0, 0.0); 5], 1.0),
        ),
    ];
    for (a, b, c) in cases {
        let (x, y) = diophantine(&a, &b, &c).unwrap();
        assert!(y.degree() < a.degree() || y.is_zero());
        let lhs = &(&a * &x) + &(&b * &y);
        let diff = &lhs - &c;
        assert!(diff.norm_inf() <= 1e-10 * c.norm_inf(), "{lhs:?} vs {c:?}");
    }
}

#[test]
fn diophantine_not_coprime() {
    let a = p(&[1.0, 3.0, 2.0]); // (s+1)(s+2)
    let b = p(&[1.0, 1.0]); // s+1
    let e = diophantine(&a, &b, &p(&[1.0, 0.0, 0.0, 1.0])).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("not coprime") && msg.contains("-1"), "{msg}");
}

#[test]
fn minreal_cancels_within_tolerance() {
    let num = p(&[1.0, 1.0 + 1e-10]);
    let den = p(&[1.0, 3.0, 2.0]);
    let (n, d, c) = cancel_common_roots(&num, &den, 1.5e-8).unwrap();
    assert_eq!(c.len(), 1);
    assert_eq!(n.coeffs(), &[1.0]);
    assert!((d.coeffs()[1] - 2.0).abs() < 1e-9);
    let (_, _, c) = cancel_common_roots(&p(&[1.0, 1.001]), &den, 1.5e-8).unwrap();
    assert!(c.is_empty());
}

#[test]
fn display_round_trips_as_text() {
    assert_eq!(
        p(&[0.25, 1.25, 1.0, 0.0]).to_string(),
        "0.25*s^3 + 1.25*s^2 + s"
    );
    assert_eq!(p(&[-1.0, 0.0, -2.5]).to_string(), "-s^2 - 2.5");
}
