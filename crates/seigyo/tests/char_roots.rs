//! Characteristic roots of delay systems against closed forms and an independent count.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::expr::parse;
use seigyo::freq::nyquist_stability;
use seigyo::stability::{StabilityNote, characteristic_roots, lambert_w};
use seigyo::{C64, Poly};
use std::f64::consts::PI;

/// `s + K e^{-L s} = 0` has the roots `W_k(-K L)/L` over all branches `k` (Lambert W); the principal
/// branch gives the rightmost root. The computed rightmost roots must be those values.
#[test]
fn roots_of_s_plus_k_exp_are_lambert_w() {
    for (k, l) in [(1.0, 1.0), (0.5, 2.0), (3.0, 0.1), (0.2, 1.0)] {
        let g = parse(&format!("feedback({k}*exp(-{l}*s)/s)")).unwrap();
        let r = characteristic_roots(g.den(), 9).unwrap();
        let mut want: Vec<C64> = (-6..=6)
            .map(|b| lambert_w(b, C64::new(-k * l, 0.0)) / l)
            .collect();
        want.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        want.dedup_by(|a, b| (*a - *b).norm() < 1e-9);
        for (i, root) in r.roots.iter().enumerate() {
            let z = C64::new(root.re, root.im);
            let d = want
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-9 * z.norm().max(1.0),
                "K={k} L={l} root {i} {z} not a Lambert-W root"
            );
            assert!(root.relative_residual < 1e-12);
        }
        // rightmost = principal branch
        let w0 = lambert_w(0, C64::new(-k * l, 0.0)) / l;
        assert!(
            (C64::new(r.roots[0].re, r.roots[0].im.abs()) - C64::new(w0.re, w0.im.abs())).norm()
                < 1e-9 * w0.norm().max(1.0)
        );
        assert!((r.spectral_abscissa - w0.re).abs() < 1e-9);
        assert_eq!(r.stable, w0.re < 0.0);
    }
}

/// Seed 002 §2: `x' = -x(t - L)`, i.e. `feedback(exp(-L s)/s)`, characteristic equation `s + e^{-Ls} = 0`.
/// The exact stability boundary is `L = pi/2` (the root pair crosses the axis at `s = ±j`, where
/// `cos L = 0`, `sin L = 1`). The seed's text argues from `sigma ≈ 0, omega -> 0` that `L > 1` is
/// unstable; that reasoning does not hold: `L = 1.2` and `L = 1.5` are stable. The sweep finds the boundary.
#[test]
fn seed_002_stability_boundary_of_x_dot_minus_x_delayed() {
    let stable_at = |l: f64| {
        let g = parse(&format!("feedback(exp(-{l}*s)/s)")).unwrap();
        let r = characteristic_roots(g.den(), 4).unwrap();
        assert_eq!(
            r.stable,
            nyquist_stability(&parse(&format!("exp(-{l}*s)/s")).unwrap())
                .unwrap()
                .stable
        );
        r.stable
    };
    for l in [0.2, 0.5, 1.0, 1.2, 1.5, 1.57] {
        assert!(
            stable_at(l),
            "L = {l} is stable (contrary to the seed's L > 1 argument for L > 1)"
        );
    }
    for l in [1.58, 2.0, 3.0] {
        assert!(!stable_at(l), "L = {l}");
    }
    // Bisection on the verdict: the boundary is pi/2 to 1e-9.
    let (mut a, mut b) = (1.0, 2.0);
    for _ in 0..40 {
        let m = 0.5 * (a + b);
        let g = parse(&format!("feedback(exp(-{m}*s)/s)")).unwrap();
        if characteristic_roots(g.den(), 2).unwrap().spectral_abscissa < 0.0 {
            a = m
        } else {
            b = m
        }
    }
    assert!((0.5 * (a + b) - PI / 2.0).abs() < 1e-9, "{}", 0.5 * (a + b));
}

/// Several delays and neutral equations: the roots are checked by the independent argument-principle count
/// and by the residual on the exact equation; the verdict agrees with the Nyquist criterion on the loop.
#[test]
fn several_delays_and_neutral_cases_agree_with_nyquist() {
    let loops = [
        "2*exp(-0.1*s)/(0.1*s+1)",
        "0.5*exp(-0.3*s)/(s+1) + 0.4*exp(-0.7*s)/(s+1)",
        "exp(-0.3*s)*(s+2)/((s+1)*(s^2+0.2*s+4))",
        "0.5*(s+2)/(s+1)*exp(-0.3*s)",
        "0.9*(s+3)/(s+1)*exp(-0.2*s)",
        "1.2*(s+1)/(s+2)*exp(-0.5*s)",
        "3*exp(-0.2*s)/(s*(s+1))",
        "30*exp(-0.2*s)/(s*(s+1))",
        "0.8*(s+1)*exp(-0.1*s)/(s*(0.5*s+1)*(0.2*s+1)*(0.1*s+1))",
    ];
    for e in loops {
        let l = parse(e).unwrap();
        let cl = l.feedback_unity().unwrap();
        let r = characteristic_roots(cl.den(), 10).unwrap();
        let ny = nyquist_stability(&l).unwrap();
        assert_eq!(
            r.stable,
            ny.stable,
            "{e}: roots {:?}, nyquist {:?}",
            r.roots.first(),
            ny
        );
        for root in &r.roots {
            assert!(root.relative_residual < 1e-9, "{e}");
        }
        if r.neutral_radius.map(|x| x < 1.0).unwrap_or(true) {
            assert!(
                r.notes
                    .iter()
                    .all(|n| !matches!(n, StabilityNote::Unconfirmed)),
                "{e}: {:?}",
                r.notes
            );
        }
    }
}

/// A neutral loop with radius >= 1 is unstable however the computed roots look.
#[test]
fn neutral_radius_at_least_one() {
    let cl = parse("feedback(1.5*(s+1)/(s+2)*exp(-0.5*s))").unwrap();
    let r = characteristic_roots(cl.den(), 6).unwrap();
    assert_eq!(r.kind, seigyo::delay::DelayClass::Neutral);
    // closed loop: (s+2) + 1.5 (s+1) e^{-0.5 s}: difference operator 1 + 1.5 e^{-0.5 s}, radius 1.5
    assert!((r.neutral_radius.unwrap() - 1.5).abs() < 1e-12);
    assert!(!r.stable);
    assert!(
        (r.spectral_abscissa - 1.5f64.ln() / 0.5).abs() < 1e-9
            || r.spectral_abscissa > 1.5f64.ln() / 0.5
    );
}

/// The roots' verdict against the Nyquist count on many random loops with one or two delays (lags, leads,
/// integrators, unstable poles, biproper neutral loops). Loops too close to the stability boundary to be
/// classified in floating point (spectral abscissa within 1e-6 of 0) are skipped.
#[test]
fn verdict_agrees_with_nyquist_on_random_loops() {
    let mut seed = 0x1234_5678_9abc_def1u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for _ in 0..150 {
        let k = 0.1 + 5.0 * rnd();
        let a = -0.5 + 3.0 * rnd();
        let t1 = 0.05 + rnd();
        let l1 = 0.02 + rnd();
        let e = match (rnd() * 5.0) as usize {
            0 => format!("{k}*exp(-{l1}*s)/(s+{a})"),
            1 => format!("{k}*exp(-{l1}*s)/(s*({t1}*s+1))"),
            2 => format!("{k}*({t1}*s+1)*exp(-{l1}*s)/((s+{a})*(0.3*s+1))"),
            3 => format!(
                "{}*(s+{})/(s+{})*exp(-{l1}*s)",
                0.9 * rnd(),
                0.5 + rnd(),
                0.5 + rnd()
            ),
            _ => format!(
                "{k}*exp(-{l1}*s)/((s+1)*({t1}*s+1)) + 0.3*exp(-{}*s)/(s+2)",
                0.5 * l1 + 0.01
            ),
        };
        let l = parse(&e).unwrap();
        let cl = l.feedback_unity().unwrap();
        let r = characteristic_roots(cl.den(), 4).unwrap();
        if r.spectral_abscissa.abs() < 1e-6 {
            continue;
        }
        let ny = nyquist_stability(&l).unwrap();
        assert_eq!(
            r.stable, ny.stable,
            "{e}: abscissa {}, nyquist {:?}",
            r.spectral_abscissa, ny
        );
        // The verdict came from the computed roots themselves, not from the count overriding them.
        assert!(
            !r.notes
                .iter()
                .any(|n| matches!(n, StabilityNote::CountOverrides { .. })),
            "{e}: {:?}",
            r.notes
        );
        assert_eq!(
            r.stable,
            r.roots[0].re < 0.0 && r.neutral_radius.map(|x| x < 1.0).unwrap_or(true),
            "{e}"
        );
        checked += 1;
    }
    assert!(checked > 120, "{checked}");
}

/// Seed 002 §2 against `L`: the roots of `s + e^{-Ls} = 0` are `W_k(-L)/L` (Lambert W). The study's
/// rightmost roots match the branches 0 and -1 (a real pair for `L < 1/e`, then a complex pair), and its one
/// stability boundary is `L = pi/2` to `1e-9`.
#[test]
fn root_study_of_s_plus_delayed_feedback_matches_lambert_w() {
    use seigyo::delay::QuasiPoly;
    use seigyo::stability::root_study;
    let family = |l: f64| -> seigyo::Result<QuasiPoly> {
        Ok(QuasiPoly::from_terms(vec![
            (0.0, Poly::new(vec![1.0, 0.0])),
            (l, Poly::new(vec![1.0])),
        ]))
    };
    let values: Vec<f64> = (1..=30).map(|k| 0.1 * k as f64).collect();
    let st = root_study(&family, &values, 2).unwrap();
    assert_eq!(st.boundaries.len(), 1);
    assert!(
        (st.boundaries[0] - PI / 2.0).abs() < 1e-9,
        "{:?}",
        st.boundaries
    );
    for (i, &l) in values.iter().enumerate() {
        let w0 = lambert_w(0, C64::new(-l, 0.0)) / l;
        let wm = lambert_w(-1, C64::new(-l, 0.0)) / l;
        // near L = 1/e the two real roots merge (a double root: accurate to ~sqrt(eps))
        let tol = if (l - (-1.0f64).exp()).abs() < 0.05 {
            1e-6
        } else {
            1e-9
        };
        let r: Vec<C64> = st.roots[i].iter().map(|z| C64::new(z.re, z.im)).collect();
        // the pair {W_0, W_-1} (real for L < 1/e) or {W_0, conj W_0}, in either order
        let second = if l < (-1.0f64).exp() { wm } else { w0.conj() };
        let near = |a: C64, b: C64| (a - b).norm() < tol * (1.0 + b.norm());
        assert!(
            (near(r[0], w0) && near(r[1], second)) || (near(r[0], second) && near(r[1], w0)),
            "L={l}: {:?} vs {w0}, {second}",
            &r[..2]
        );
        assert!((st.abscissa[i] - w0.re).abs() < tol * (1.0 + w0.norm()));
        assert_eq!(st.stable[i], l < PI / 2.0);
    }
    // one value, and values not increasing: the request is malformed (input errors)
    let e = root_study(&family, &[1.0], 2).map(|_| ()).unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
    let e = root_study(&family, &[1.0, 0.5], 2).map(|_| ()).unwrap_err();
    assert!(matches!(e, seigyo::Error::InvalidInput(_)), "{e:?}");
}
