//! Regression tests of issue 13 items 1, 2 and 9 (wrong stability verdicts, lost crossings, infinities
//! printed as numbers). Each states its independent truth.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::Tf;
use seigyo::expr::parse;
use seigyo::freq::{margins, nyquist_stability};

fn tf(e: &str) -> Tf {
    parse(e).unwrap_or_else(|err| panic!("{e}: {err}"))
}

/// `e^{-tau s}/(s + 1)` built directly: delays beyond the plant expressions' limit
/// ([`seigyo::delay::MAX_DELAY_S`]) still have to be handled by the numerics.
fn long_delay(tau: f64) -> Tf {
    Tf::with_delay(
        seigyo::Poly::constant(1.0),
        seigyo::Poly::new([1.0, 1.0]),
        tau,
    )
    .unwrap()
}

/// Closed-loop characteristic polynomial `D + N` of the loop `N/D`, solved by hand:
/// - `3(1-s)/(s+1)`: `s + 1 + 3 - 3s = 4 - 2s`, root `+2`;
/// - `(1-3s)/(s+1)`: `s + 1 + 1 - 3s = 2 - 2s`, root `+1`;
/// - `-2s/(s+1)`: `1 - s`, root `+1`;
/// - `-2(s+3)/(s+1)`: `-s - 5`, root `-5` (stable: a negative count is impossible);
/// - `0.5(1-s)/(s+1)`: `1.5 + 0.5 s`, root `-3` (stable);
/// - `(3.845665 s^2 - 0.443071 s + 0.018976)/s (1-s)/(s+1)^2`: `s(s+1)^2 + (1-s)(...)`, leading coefficient
///   `1 - 3.845665 < 0` while the constant term `0.018976 > 0`: a sign change, so at least one root in the
///   right half-plane (Descartes/Routh first column).
#[test]
fn biproper_and_non_minimum_phase_verdicts() {
    let cases = [
        ("3*(1-s)/(s+1)", false, Some(1)),
        ("(1-3*s)/(s+1)", false, Some(1)),
        ("(-2*s)/(s+1)", false, Some(1)),
        ("(-2)*(s+3)/(s+1)", true, Some(0)),
        ("0.5*(1-s)/(s+1)", true, Some(0)),
        (
            "(3.845665*s^2 - 0.443071*s + 0.018976)/s*(1-s)/(s+1)^2",
            false,
            None,
        ),
    ];
    for (e, stable, z) in cases {
        let ny = nyquist_stability(&tf(e)).unwrap();
        assert_eq!(ny.stable, stable, "{e}: {ny:?}");
        if let Some(z) = z {
            assert_eq!(ny.closed_loop_rhp_poles, Some(z), "{e}: {ny:?}");
        }
        assert!(
            ny.closed_loop_rhp_poles.is_none_or(|z| z >= 0),
            "{e}: {ny:?}"
        );
        let m = margins(&tf(e)).unwrap();
        assert_eq!(m.closed_loop_stable, stable, "{e}");
    }
}

/// `1 + L(j inf) = 0` (`L = -(s+2)/(s+1)`: `1 + L = -1/(s+1)`, the closed loop `L/(1+L) = (s+2)` is
/// improper): not well posed, so not stable, with the reason; never an error or a "stable".
#[test]
fn ill_posed_loop_is_not_stable() {
    let ny = nyquist_stability(&tf("-(s+2)/(s+1)")).unwrap();
    assert!(!ny.stable);
    assert!(
        ny.reason
            .as_deref()
            .unwrap_or("")
            .contains("not well posed"),
        "{ny:?}"
    );
}

/// `e^{-1e5 s}/(s+1)`: `|L(jw)| = 1/sqrt(1+w^2) < 1` for `w > 0` and `L(0) = 1`, so `1 + L` never
/// vanishes or encircles 0: stable for every delay (small-gain theorem). `1/(1e-300 s + 1)`: closed-loop
/// pole `-2e300`, stable.
#[test]
fn long_delays_and_extreme_coefficients_are_stable() {
    for (e, g) in [
        ("exp(-1e5*s)/(s+1)", long_delay(1e5)),
        ("exp(-1e6*s)/(s+1)", long_delay(1e6)),
        ("1/(1e-300*s+1)", tf("1/(1e-300*s+1)")),
        ("0.9*exp(-1e3*s)", tf("0.9*exp(-1e3*s)")),
    ] {
        let ny = nyquist_stability(&g).unwrap();
        assert!(ny.stable, "{e}: {ny:?}");
        assert_eq!(ny.closed_loop_rhp_poles, Some(0), "{e}");
    }
    // the plant expressions refuse such delays as input (one limit for every front end)
    assert!(parse("exp(-1e5*s)/(s+1)").unwrap_err().is_input_error());
}

/// The gain margin at `w = inf`: `0.5(1-s)/(s+1) -> -0.5` as `w -> inf`, on the negative real axis, so
/// GM = 2 there (MATLAB's `margin` reports `Gm = 2` at `Wcg = Inf` for this loop).
#[test]
fn gain_margin_at_infinite_frequency() {
    let m = margins(&tf("0.5*(1-s)/(s+1)")).unwrap();
    let gm = m.gain_margin.expect("a gain margin");
    assert!((gm - 2.0).abs() < 1e-12, "{gm}");
    assert!(m.phase_crossover_rad_s.unwrap().is_infinite());
}

/// Crossings of loops whose poles spread over decades (the coefficients span 1e-16 .. 1).
/// Truth for `10/((s+1)(0.01 s+1)^8)`: the phase crossover solves `atan w + 8 atan(0.01 w) = pi`, and
/// the gain margin is `sqrt(1+w^2) (1+1e-4 w^2)^4 / 10` there; both computed here by bisection on the
/// closed forms (independent of the library): w = 20.5246 rad/s, GM = 2.42366 (issue 13).
#[test]
fn crossings_survive_pole_spread() {
    let phase = |w: f64| w.atan() + 8.0 * (0.01 * w).atan() - std::f64::consts::PI;
    let (mut a, mut b) = (1.0, 100.0);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if phase(m) > 0.0 { b = m } else { a = m }
    }
    let wpc = 0.5 * (a + b);
    let gm = (1.0 + wpc * wpc).sqrt() * (1.0 + 1e-4 * wpc * wpc).powi(4) / 10.0;
    assert!((wpc - 20.5246).abs() < 1e-4 && (gm - 2.42366).abs() < 1e-5);
    let m = margins(&tf("10/((s+1)*(0.01*s+1)^8)")).unwrap();
    let g = m.gain_margin.expect("gain margin");
    assert!((g - gm).abs() < 1e-9 * gm, "{g} vs {gm}");
    assert!((m.phase_crossover_rad_s.unwrap() - wpc).abs() < 1e-9 * wpc);
    // Gain crossovers: |L| = 1 solved by bisection on the closed-form magnitude.
    for (e, k, order) in [
        ("100/((s+1)*(0.01*s+1)^8)", 100.0, 8),
        ("1e3/((s+1)*(0.01*s+1)^4)", 1e3, 4),
    ] {
        let mag =
            |w: f64| k / ((1.0 + w * w).sqrt() * (1.0 + 1e-4 * w * w).powf(order as f64 / 2.0));
        let (mut a, mut b): (f64, f64) = (1e-3, 1e5);
        for _ in 0..300 {
            let m = (a * b).sqrt();
            if mag(m) > 1.0 { a = m } else { b = m }
        }
        let wgc = (a * b).sqrt();
        let m = margins(&tf(e)).unwrap();
        let got = m
            .gain_crossover_rad_s
            .unwrap_or_else(|| panic!("{e}: no gain crossover"));
        assert!((got - wgc).abs() < 1e-8 * wgc, "{e}: {got} vs {wgc}");
    }
}

/// Item 9: `S = 1/(1 + e^{-s})` has poles on the axis at `w = (2k+1) pi` (`1 + e^{-j pi} = 0`), so `Ms` is
/// unbounded, not 2e12; `1/(s^2+1)`: `1 + L = (s^2+2)/(s^2+1)` vanishes at `w = sqrt 2`.
/// `e^{-1e6 s}/(s+1)`: the peak of `|S|` is at the first phase crossover, `w (1e6) + atan w = pi`, where
/// `|S| = 1/(1 - 1/sqrt(1+w^2))`; solved here by bisection (about 2.03e11 at 3.14159e-6 rad/s).
#[test]
fn sensitivity_peaks_unbounded_and_spiralling() {
    use seigyo::freq::sensitivity;
    for e in ["exp(-s)", "1/(s^2+1)"] {
        let s = sensitivity(&tf(e), None).unwrap();
        assert!(s.ms.is_infinite(), "{e}: Ms = {}", s.ms);
    }
    let tau = 1e6;
    let f = |w: f64| w * tau + w.atan() - std::f64::consts::PI;
    let (mut a, mut b) = (1e-9, 1e-5);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 { b = m } else { a = m }
    }
    let w1 = 0.5 * (a + b);
    let ms_true = 1.0 / (1.0 - 1.0 / (1.0 + w1 * w1).sqrt());
    let s = sensitivity(&long_delay(1e6), None).unwrap();
    assert!(
        (s.ms - ms_true).abs() < 1e-3 * ms_true,
        "Ms {} vs {ms_true} at {} vs {w1}",
        s.ms,
        s.ms_w_rad_s
    );
}

/// Issue 18 item 1: a CDM design's roots and verdict are those of its characteristic (quasi-)polynomial
/// `P(s) = Ac Ap + Bc Bp e^{-Ls}` (the loop's [`characteristic`](seigyo::design::Loop::characteristic)),
/// never of a transfer function that also holds the zeros of `Bc`. Independent truths:
/// - seed 003's plant `Ap = 0.25 s^3 + 1.25 s^2 + s`, `Bp = 1` with `Ac = 1`, `Bc = -0.5 s + 0.3`: `P =
///   0.25 s^3 + 1.25 s^2 + 0.5 s + 0.3` by hand, Hurwitz (all coefficients positive and `a2 a1 = 0.625 >
///   a3 a0 = 0.075`), three roots with the sum `-a2/a3 = -5` and the product `-a0/a3 = -1.2` (Vieta); `Bc`'s
///   zero `+0.6` is no root;
/// - seed 003's design `Bc = 2.125 s + 3.125`: `P = 0.25 s^3 + 1.25 s^2 + 3.125 s + 3.125`, three roots
///   (sum -5, product -12.5), `-k0/k1 = -1.4706` none of them;
/// - `Ap = s`, `Bp = 1`, `Ac = 1`, `Bc = k`, `L = 1`: `s + k e^{-s}` is stable exactly for `0 < k < pi/2`
///   (Hayes 1950); at `k = pi/2` its rightmost roots are `+-i pi/2`.
#[test]
fn cdm_roots_and_verdict_come_from_the_characteristic_polynomial() {
    use seigyo::Poly;
    use seigyo::cdm::control_loop;
    use seigyo::design::AnalysisOptions;
    let ap = Poly::new([0.25, 1.25, 1.0, 0.0]);
    let bp = Poly::new([1.0]);
    let opts = AnalysisOptions {
        roots: 12,
        ..Default::default()
    };
    for (bc, want, sum, product) in [
        (vec![-0.5, 0.3], vec![0.25, 1.25, 0.5, 0.3], -5.0, -1.2),
        (
            vec![2.125, 3.125],
            vec![0.25, 1.25, 3.125, 3.125],
            -5.0,
            -12.5,
        ),
    ] {
        let bcp = Poly::new(bc.clone());
        let ba = Poly::constant(want[3]);
        let lp = control_loop(&ap, &bp, 0.0, &Poly::new([1.0]), &bcp, &ba).unwrap();
        let p = lp.characteristic.as_poly().unwrap();
        assert_eq!(p.coeffs(), want.as_slice(), "Bc = {bcp}");
        let a = lp.analyze(&opts).unwrap();
        assert!(a.closed_loop_stable, "Bc = {bcp}: P = {p} is Hurwitz");
        assert_eq!(a.roots.len(), 3, "Bc = {bcp}: {:?}", a.roots);
        let s: seigyo::linalg::C64 = a.roots.iter().sum();
        let pr = a
            .roots
            .iter()
            .fold(seigyo::linalg::C64::new(1.0, 0.0), |x, r| x * r);
        assert!((s.re - sum).abs() < 1e-9 && s.im.abs() < 1e-9, "{s}");
        assert!((pr.re - product).abs() < 1e-9 && pr.im.abs() < 1e-9, "{pr}");
        let zero_of_bc = -bc[1] / bc[0];
        assert!(
            a.roots.iter().all(|r| (r.re - zero_of_bc).abs() > 1e-3),
            "Bc's zero {zero_of_bc} is listed as a root: {:?}",
            a.roots
        );
        assert!(a.roots.iter().all(|r| r.re < 0.0));
    }
    let s = Poly::new([1.0, 0.0]);
    let verdict = |k: f64| {
        let lp = control_loop(
            &s,
            &Poly::new([1.0]),
            1.0,
            &Poly::new([1.0]),
            &Poly::new([k]),
            &Poly::new([k]),
        )
        .unwrap();
        let terms = lp.characteristic.terms();
        assert_eq!(terms.len(), 2, "{}", lp.characteristic);
        assert_eq!((terms[0].0, terms[0].1.coeffs()), (0.0, &[1.0, 0.0][..]));
        assert_eq!((terms[1].0, terms[1].1.coeffs()), (1.0, &[k][..]));
        lp.analyze(&opts).unwrap()
    };
    assert!(verdict(1.5).closed_loop_stable);
    assert!(!verdict(1.65).closed_loop_stable);
    let edge = verdict(std::f64::consts::FRAC_PI_2);
    assert!(
        edge.roots
            .iter()
            .any(|r| r.re.abs() < 1e-8 && (r.im.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-8),
        "{:?}",
        edge.roots
    );
}
