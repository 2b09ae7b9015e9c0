use super::*;
use crate::expr::parse;
use crate::pid::Pid;

/// Seed 000: `G = 0.4 e^{-0.008 s}`, second-order Padé, multiple-root placement. The design is checked
/// by substitution (`Dg Dc + Ng Nc = (s + wp)^4`), the gains by rebuilding the controller from eq. (5),
/// and the seed's closed forms of §3.2.2 by the exact sign changes: `tau_d = 0` at `wp = 2 sqrt(3)/tau`
/// (68.9 Hz) and the common asymptote (`d1 = 0`) at `wp = (sqrt(3)(1 + sqrt(2)) - 3)/tau` (23.5 Hz; the
/// seed writes `sqrt(3 + 2 sqrt 2)`, which is `1 + sqrt 2`).
#[test]
fn seed_000_pole_placement() {
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let tau = 0.008;
    let two_pi = 2.0 * core::f64::consts::PI;
    for hz in [40.0, 50.0] {
        let wp = two_pi * hz;
        let d = pole_placement(&g, Placement::Multiple, wp, 2).unwrap();
        let model = crate::approx::pade(&g, 2, None).unwrap().model;
        let (ng, dg) = (
            model.num().as_poly().unwrap(),
            model.den().as_poly().unwrap(),
        );
        let cl = &(&dg * &Poly::new(d.den.clone())) + &(&ng * &Poly::new(d.num.clone()));
        let want = Poly::new([1.0, wp]).pow(4);
        for k in 0..=4 {
            assert!(
                (cl.coeff(k) - want.coeff(k)).abs() <= 1e-9 * want.coeff(k).abs().max(1.0),
                "{hz} Hz s^{k}"
            );
        }
        // eq. (5) rebuilds the controller: Kp + Ki/s + Kd s/(tau_d s + 1) = Nc/Dc
        let (kp, ki, kd, td) = (
            d.kp.unwrap(),
            d.ki.unwrap(),
            d.kd.unwrap(),
            d.tau_d.unwrap(),
        );
        let c = Pid::new(kp, ki, kd, td).unwrap().tf().unwrap();
        let cz = Tf::rational(Poly::new(d.num.clone()), Poly::new(d.den.clone())).unwrap();
        for w in [1.0, 100.0, 1000.0] {
            assert!((c.eval_jw(w) - cz.eval_jw(w)).norm() < 1e-9 * cz.eval_jw(w).norm());
        }
        // 40 and 50 Hz are in the admissible interval: all four positive
        assert!(
            kp > 0.0 && ki > 0.0 && kd > 0.0 && td > 0.0,
            "{hz} Hz: {kp} {ki} {kd} {td}"
        );
        // and the loop with the exact delay is stable
        let l = c.mul(&g).unwrap();
        assert!(
            crate::freq::nyquist_stability(&l).unwrap().stable,
            "{hz} Hz"
        );
    }
    // the closed forms of §3.2.2, against sign changes found by bisection on the designs
    let f = |wp: f64, which: usize| -> f64 {
        let d = pole_placement(&g, Placement::Multiple, wp, 2).unwrap();
        match which {
            0 => d.tau_d.unwrap(),
            _ => d.den[1], // d1
        }
    };
    let bis = |which: usize, mut a: f64, mut b: f64| -> f64 {
        let fa = f(a, which);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if (f(m, which) > 0.0) == (fa > 0.0) {
                a = m
            } else {
                b = m
            }
        }
        0.5 * (a + b)
    };
    let td_zero = bis(0, two_pi * 60.0, two_pi * 80.0);
    assert!(
        (td_zero - 2.0 * 3f64.sqrt() / tau).abs() < 1e-6 * td_zero,
        "{} vs {}",
        td_zero / two_pi,
        2.0 * 3f64.sqrt() / tau / two_pi
    );
    let asym = bis(1, two_pi * 15.0, two_pi * 26.0);
    let closed = (3f64.sqrt() * (1.0 + 2f64.sqrt()) - 3.0) / tau;
    assert!(
        (asym - closed).abs() < 1e-6 * closed,
        "{} vs {}",
        asym / two_pi,
        closed / two_pi
    );
    // Kp changes sign at 27.7 Hz (multiple roots) and 36.0 Hz (Butterworth), as the seed reports
    let kp_zero = |pl: Placement, lo: f64, hi: f64| -> f64 {
        let k = |wp: f64| pole_placement(&g, pl, wp, 2).unwrap().kp.unwrap();
        let (mut a, mut b) = (two_pi * lo, two_pi * hi);
        let ka = k(a);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if (k(m) > 0.0) == (ka > 0.0) {
                a = m
            } else {
                b = m
            }
        }
        0.5 * (a + b) / two_pi
    };
    assert!((kp_zero(Placement::Multiple, 24.0, 40.0) - 27.7).abs() < 0.05);
    // The seed reports 36.0 Hz for Butterworth placement; the exact sign change of Kp is at 35.09 Hz
    // (Kp(35 Hz) = -0.04 < 0 < Kp(35.5 Hz) = 0.16). The test holds the exact value.
    assert!((kp_zero(Placement::Butterworth, 30.0, 45.0) - 35.0936).abs() < 1e-3);
    // A second route to the same design: the Sylvester-matrix Diophantine solver of `poly`.
    let wp = two_pi * 36.0;
    let model = crate::approx::pade(&g, 2, None).unwrap().model;
    let (ng, dg) = (
        model.num().as_poly().unwrap(),
        model.den().as_poly().unwrap(),
    );
    let target = Placement::Butterworth.polynomial(4, wp).unwrap();
    let (x, y) = crate::poly::diophantine(&(&dg * &Poly::s()), &ng, &target).unwrap();
    let d = pole_placement(&g, Placement::Butterworth, wp, 2).unwrap();
    let dd = &x * &Poly::s();
    for (a, b) in dd.coeffs().iter().zip(&d.den) {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{dd:?} vs {:?}",
            d.den
        );
    }
    for (a, b) in y.coeffs().iter().zip(&d.num) {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{y:?} vs {:?}",
            d.num
        );
    }
    let r = pole_placement(&g, Placement::Multiple, 0.0, 2);
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("pole frequency")),
        "{r:?}"
    );
}

/// Seed 000 Fig. 7 and §3.2.1: the multiple-root sweep 1–200 Hz has its asymptote at 23.5 Hz, Kp
/// positive from 27.65 Hz and tau_d negative from 68.9 Hz: the admissible interval is 27.65–68.92 Hz
/// (seed: 27.7–68.9 Hz). Every sign change is refined below the 0.1 Hz grid.
#[test]
fn seed_000_sweep() {
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let sw = pole_placement_sweep(&g, Placement::Multiple, (1.0, 200.0, 0.1), 2, None).unwrap();
    assert_eq!(sw.f_hz.len(), 1991);
    let asym = (3f64.sqrt() * (1.0 + 2f64.sqrt()) - 3.0) / 0.008 / (2.0 * core::f64::consts::PI);
    assert_eq!(sw.limits.asymptote_hz.len(), 1);
    assert!(
        (sw.limits.asymptote_hz[0] - asym).abs() < 1e-6,
        "{:?} vs {asym}",
        sw.limits.asymptote_hz
    );
    let td0 = 2.0 * 3f64.sqrt() / 0.008 / (2.0 * core::f64::consts::PI);
    assert_eq!(
        sw.limits.admissible_hz.len(),
        1,
        "{:?}",
        sw.limits.admissible_hz
    );
    let [lo, hi] = sw.limits.admissible_hz[0];
    assert!(
        (lo - 27.6534).abs() < 1e-3 && (hi - td0).abs() < 1e-6,
        "{lo} {hi}"
    );
    assert!(
        sw.limits.sign_changes_hz[3]
            .iter()
            .any(|f| (f - td0).abs() < 1e-6)
    );
    // the exact-delay verdict: designs at 40 and 50 Hz are stable, at 70 Hz not
    let at = |hz: f64| sw.closed_loop_stable[((hz - 1.0) / 0.1).round() as usize];
    assert!(at(40.0) && at(50.0) && !at(70.0));
}

/// Bessel and ITAE targets: the reverse Bessel polynomials `theta_2 = s^2 + 3 s + 3`,
/// `theta_4 = s^4 + 10 s^3 + 45 s^2 + 105 s + 105` scaled to the constant term `wp^n`; the ITAE
/// forms' poles are stable and the n = 2 form has damping 0.7.
#[test]
fn bessel_and_itae_targets() {
    let wp = 3.0;
    for (n, theta) in [
        (2usize, vec![1.0, 3.0, 3.0]),
        (4, vec![1.0, 10.0, 45.0, 105.0, 105.0]),
    ] {
        let p = Placement::Bessel.polynomial(n, wp).unwrap();
        let c: f64 = theta[n];
        let c = c.powf(1.0 / n as f64);
        for k in 0..=n {
            // coefficient of s^(n-k): theta_k (wp/c)^k
            let want = theta[k] * (wp / c).powi(k as i32);
            assert!((p.coeffs()[k] - want).abs() < 1e-12 * want, "n {n} k {k}");
        }
        assert!((p.coeff(0) - wp.powi(n as i32)).abs() < 1e-9);
    }
    for n in 1..=6 {
        let p = Placement::Itae.polynomial(n, wp).unwrap();
        assert!(p.roots().unwrap().iter().all(|z| z.re < 0.0), "ITAE {n}");
    }
    let p2 = Placement::Itae.polynomial(2, 1.0).unwrap();
    assert!((p2.coeff(1) / 2.0 - 0.7).abs() < 1e-15);
    // a tabulated form not defined for this order: a computation that cannot be done, not a typo
    let r = Placement::Itae.polynomial(7, 1.0);
    assert!(
        matches!(&r, Err(Error::Unsupported(m)) if m.contains("not 7")),
        "{r:?}"
    );
    // the placements give stable designs for seed 000's plant at 50 Hz, and placement at given poles
    // reproduces the multiple-root design
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let wp = 2.0 * core::f64::consts::PI * 50.0;
    for pl in [Placement::Bessel, Placement::Itae] {
        let d = pole_placement(&g, pl, wp, 2).unwrap();
        assert!(d.kp.unwrap().is_finite(), "{pl:?}");
    }
    let a = pole_placement(&g, Placement::Multiple, wp, 2).unwrap();
    let poles = vec![crate::linalg::C64::new(-wp, 0.0); 4];
    let b = pole_placement_at(&g, &poles, 2).unwrap();
    for (x, y) in a.num.iter().zip(&b.num) {
        assert!((x - y).abs() < 1e-9 * x.abs().max(1.0));
    }
    let r = pole_placement_at(&g, &poles[..3], 2);
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("needs 4 closed-loop poles, got 3")),
        "{r:?}"
    );
    let half = [
        crate::linalg::C64::new(-wp, wp),
        crate::linalg::C64::new(-wp, 0.0),
        crate::linalg::C64::new(-wp, 0.0),
        crate::linalg::C64::new(-wp, 0.0),
    ];
    let r = pole_placement_at(&g, &half, 2);
    assert!(
        matches!(&r, Err(Error::InvalidInput(m)) if m.contains("needs its conjugate")),
        "{r:?}"
    );
}

/// Seed 000 Fig. 8: the limits against the delay 5–50 ms are `c/tau` (the design depends on `wp tau`
/// only), with the closed forms `tau_d = 0` at `2 sqrt(3)/tau` and the asymptote at
/// `(sqrt(3)(1 + sqrt(2)) - 3)/tau` rad/s; Kp's sign change at `0.2212.../tau` Hz-s.
#[test]
fn seed_000_limits_against_delay() {
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let delays = [0.005, 0.008, 0.02, 0.05];
    let lim =
        pole_placement_delay_sweep(&g, Placement::Multiple, 1.0, 200.0, 0.1, 2, &delays).unwrap();
    let two_pi = 2.0 * core::f64::consts::PI;
    let asym = (3f64.sqrt() * (1.0 + 2f64.sqrt()) - 3.0) / two_pi;
    let td0 = 2.0 * 3f64.sqrt() / two_pi;
    let kp0 = 27.6534 * 0.008;
    for l in &lim {
        let tau = l.delay_s;
        assert_eq!(l.limits.asymptote_hz.len(), 1, "{l:?}");
        assert!(
            (l.limits.asymptote_hz[0] * tau - asym).abs() < 1e-8,
            "{l:?}"
        );
        assert!(
            l.limits.sign_changes_hz[3]
                .iter()
                .any(|f| (f * tau - td0).abs() < 1e-8),
            "{l:?}"
        );
        assert_eq!(l.limits.admissible_hz.len(), 1, "{l:?}");
        let [lo, hi] = l.limits.admissible_hz[0];
        assert!(
            (lo * tau - kp0).abs() < 1e-5 && (hi * tau - td0).abs() < 1e-8,
            "{l:?}"
        );
    }
    // with the 160 Hz series filter the 40 and 50 Hz designs stay stable, 70 Hz does not
    let f = lowpass2(160.0).unwrap();
    let sw =
        pole_placement_sweep(&g, Placement::Multiple, (40.0, 70.0, 10.0), 2, Some(&f)).unwrap();
    assert_eq!(sw.closed_loop_stable, vec![true, true, true, false]);
}

/// The 70 Hz design has tau_d < 0: an unstable controller pole, and a closed-loop root far in the right
/// half-plane (beyond the Padé candidates' radius) that the root list must show, not only the count.
#[test]
fn far_rhp_root_is_listed() {
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let d = pole_placement(
        &g,
        Placement::Multiple,
        2.0 * core::f64::consts::PI * 70.0,
        2,
    )
    .unwrap();
    let c = Tf::rational(Poly::new(d.num.clone()), Poly::new(d.den.clone())).unwrap();
    let cl = c.mul(&g).unwrap().feedback_unity().unwrap();
    let r = crate::stability::characteristic_roots(cl.den(), 3).unwrap();
    assert!(!r.stable);
    let top = &r.roots[0];
    assert!(
        top.re > 1e4 && top.im == 0.0 && top.relative_residual < 1e-12,
        "{r:?}"
    );
    // without a filter this loop is even neutral with a difference-operator radius > 1 (infinitely many
    // right-half-plane roots): the verdict says so
    assert!(r.neutral_radius.unwrap() > 1.0);
}
