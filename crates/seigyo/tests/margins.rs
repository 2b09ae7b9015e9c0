//! Margins and Nyquist stability against independent truths (closed forms, published values recomputed by
//! an independent bisection written here, and root counts of characteristic polynomials).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)
#![allow(clippy::type_complexity)]

use seigyo::expr::parse;
use seigyo::freq::{MarginWarning, margins, nyquist_stability, rhp_zeros_quasi, sensitivity};
use seigyo::{C64, Poly, Tf};
use std::f64::consts::PI;

/// Bisection for a sign change of `f` on `[a, b]` (test-local, independent of the library).
fn root(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa0 = f(a);
    assert!(fa0 * f(b) < 0.0, "no bracket");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa0 > 0.0) {
            a = m
        } else {
            b = m
        }
    }
    0.5 * (a + b)
}

/// Seed 002 eq. (16): for `s + a + K exp(-s) = 0` (P control of `exp(-s)/(s+a)`), the limit gain is
/// `sqrt(y1^2 + a^2)`, `y1` the root of `tan y = -y/a` in `(0, pi)`. So the gain margin of `exp(-s)/(s+a)`
/// is that value, at the phase crossover `w = y1`.
#[test]
fn gain_margin_of_first_order_plus_delay_matches_seed_002_eq16() {
    for a in [0.25, 0.5, 1.0, 2.0, 5.0, 20.0] {
        // tan y = -y/a  <=>  a sin y + y cos y = 0, in (pi/2, pi) for a > 0.
        let y1 = root(|y| a * y.sin() + y * y.cos(), PI / 2.0, PI);
        let want = (y1 * y1 + a * a).sqrt();
        let l = parse(&format!("exp(-s)/(s+{a})")).unwrap();
        let m = margins(&l).unwrap();
        let gm = m.gain_margin.unwrap();
        assert!((gm - want).abs() <= 1e-10 * want, "a={a}: {gm} vs {want}");
        assert!((m.phase_crossover_rad_s.unwrap() - y1).abs() <= 1e-10 * y1);
        // The loop K exp(-s)/(s+a) is stable exactly for K below that limit (and a + K > 0).
        for (k, stable) in [(0.98 * want, true), (1.02 * want, false)] {
            let lk = parse(&format!("{k}*exp(-s)/(s+{a})")).unwrap();
            assert_eq!(
                nyquist_stability(&lk).unwrap().stable,
                stable,
                "a={a}, K={k}"
            );
        }
    }
}

/// `K exp(-T s)/s`: gain crossover at `w = K`, `PM = 90° - K T`, phase crossover at `pi/(2T)`, `GM = pi/(2 K T)`,
/// delay margin `(pi/2 - K T)/K`.
#[test]
fn integrator_plus_delay_closed_forms() {
    for (k, t) in [(1.0, 0.1), (2.0, 0.3), (10.0, 0.01), (0.5, 2.0)] {
        let l = Tf::with_delay(Poly::constant(k), Poly::new([1.0, 0.0]), t).unwrap();
        let m = margins(&l).unwrap();
        let pm = 90.0 - (k * t).to_degrees();
        assert!((m.gain_crossover_rad_s.unwrap() - k).abs() < 1e-12 * k);
        assert!(
            (m.phase_margin_deg.unwrap() - pm).abs() < 1e-9,
            "{:?}",
            m.phase_margin_deg
        );
        assert!((m.phase_crossover_rad_s.unwrap() - PI / (2.0 * t)).abs() < 1e-9 / t);
        assert!((m.gain_margin.unwrap() - PI / (2.0 * k * t)).abs() < 1e-9);
        assert!((m.delay_margin_s.unwrap() - (PI / 2.0 - k * t) / k).abs() < 1e-12);
        assert_eq!(m.closed_loop_stable, k * t < PI / 2.0);
        assert_eq!(m.method, "exact");
        // Phase crossovers repeat every 2 pi / T: w_m = (4m + 1) pi / (2T); GM grows like w_m / K.
        for (i, p) in m.crossings.phase.iter().enumerate() {
            let w = (4.0 * i as f64 + 1.0) * PI / (2.0 * t);
            assert!(
                (p.w_rad_s - w).abs() < 1e-8 * w,
                "crossing {i}: {} vs {w}",
                p.w_rad_s
            );
            assert!((p.gain_margin - w / k).abs() < 1e-8 * w / k);
        }
        assert!(m.crossings.phase.len() >= 2);
    }
}

/// `K / (s (s+1) (s+2))`: phase crossover at `sqrt(2)`, `GM = 6/K` (Routh: `s^3 + 3 s^2 + 2 s + K`).
#[test]
fn third_order_rational_closed_form() {
    for k in [0.5, 1.0, 3.0, 5.9, 6.1, 12.0] {
        let l = parse(&format!("{k}/(s*(s+1)*(s+2))")).unwrap();
        let m = margins(&l).unwrap();
        assert!((m.phase_crossover_rad_s.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((m.gain_margin.unwrap() - 6.0 / k).abs() < 1e-12 * 6.0 / k);
        assert_eq!(m.closed_loop_stable, k < 6.0);
        // PM from an independent bisection on |L(jw)| = 1.
        let mag = |w: f64| (k / (w * ((1.0 + w * w) * (4.0 + w * w)).sqrt())).ln();
        let wc = root(mag, 1e-6, 1e3);
        let ph = -90.0 - wc.atan().to_degrees() - (wc / 2.0).atan().to_degrees();
        assert!((m.gain_crossover_rad_s.unwrap() - wc).abs() < 1e-9 * wc);
        assert!((m.phase_margin_deg.unwrap() - (180.0 + ph)).abs() < 1e-8);
    }
}

/// Seed 003 §5 prints two open loops and Table 7 their phase margins, 98.427° (optimal servo) and 52.936°
/// (CDM). Recomputed here by bisection on `|L(jw)| = 1` with a direct evaluation of the printed rational
/// functions. The optimal-servo value holds. For the CDM loop *as printed*, `(2.125 s + 3.15)/(...)`, the
/// phase margin is 52.683°, not 52.936°: the table's value belongs to `2.125 s + 3.125`, which is the exact
/// CDM solution for `gamma = [2.5, 2]`, `tau = 1` (`a1 = 3.125`, `a0 = a1/tau`). So "3.15" is a misprint of
/// 3.125; both loops are tested with their true margins.
#[test]
fn seed_003_phase_margins() {
    let den = |s: C64| 0.25 * s * s * s + 1.25 * s * s + s;
    let cases: [(&str, Box<dyn Fn(C64) -> C64>, f64); 3] = [
        (
            "(2.7616*s^2 + 9.0614*s + 10)/(0.25*s^3 + 1.25*s^2 + s)",
            Box::new(move |s| (2.7616 * s * s + 9.0614 * s + 10.0) / den(s)),
            98.427,
        ),
        (
            "(2.125*s + 3.125)/(0.25*s^3 + 1.25*s^2 + s)",
            Box::new(move |s| (2.125 * s + 3.125) / den(s)),
            52.936,
        ),
        (
            "(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)",
            Box::new(move |s| (2.125 * s + 3.15) / den(s)),
            52.683,
        ),
    ];
    for (expr, f, seed_or_true) in cases {
        let wc = root(|w| f(C64::new(0.0, w)).norm().ln(), 1e-3, 1e3);
        let pm_independent = 180.0 + f(C64::new(0.0, wc)).arg().to_degrees();
        let m = margins(&parse(expr).unwrap()).unwrap();
        assert!(
            (m.phase_margin_deg.unwrap() - pm_independent).abs() < 1e-9,
            "{expr}"
        );
        assert!(
            (m.phase_margin_deg.unwrap() - seed_or_true).abs() < 1e-3,
            "{expr}: {:?}",
            m.phase_margin_deg
        );
        // Table 7: infinite gain margin (phase never reaches -180°).
        assert!(m.gain_margin.is_none() && m.crossings.phase.is_empty());
        assert!(m.closed_loop_stable);
    }
}

/// The Nyquist verdict against the roots of the closed-loop characteristic polynomial, on many random
/// rational loops (stable and unstable open loops, integrators).
#[test]
fn nyquist_agrees_with_closed_loop_roots() {
    let mut seed = 0xdeadbeefu64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for _ in 0..400 {
        let nd = 1 + (rnd() * 4.0) as usize;
        let nn = (rnd() * nd as f64) as usize;
        let mut den: Vec<f64> = (0..=nd).map(|_| rnd() * 4.0 - 1.0).collect();
        den[0] = 1.0;
        if rnd() < 0.2 {
            *den.last_mut().unwrap() = 0.0; // an integrator
        }
        let num: Vec<f64> = (0..=nn).map(|_| rnd() * 6.0 - 3.0).collect();
        let (n, d) = (Poly::new(num), Poly::new(den));
        if n.is_zero() {
            continue;
        }
        let l = Tf::rational(n.clone(), d.clone()).unwrap();
        let cl = &d + &n;
        let r = cl.roots().unwrap();
        let ol = d.roots().unwrap();
        if r.iter()
            .chain(ol.iter())
            .any(|z| z.re.abs() < 1e-4 * (1.0 + z.norm()) && !(z.norm() == 0.0))
        {
            continue;
        }
        let want = r.iter().filter(|z| z.re > 0.0).count() as i64;
        let ny = nyquist_stability(&l).unwrap();
        assert_eq!(ny.closed_loop_rhp_poles, Some(want), "L = {l}: roots {r:?}");
        assert_eq!(ny.stable, want == 0);
        checked += 1;
    }
    assert!(checked > 250, "{checked}");
}

/// With delays: the Nyquist count `Z = N + P` equals the argument-principle count on the characteristic
/// quasi-polynomial itself, and matches the known stability boundary of `K exp(-s)/(s - a)` (unstable open
/// loop, P = 1): stable iff `a < K < sqrt(y^2 + a^2)` with `y` the root in `(0, pi)` of `y cot y = -a`... here
/// checked through the independent quasi-polynomial count.
#[test]
fn nyquist_with_delay_agrees_with_quasi_polynomial_count() {
    let loops = [
        "2*exp(-0.1*s)/(0.1*s+1)",
        "5*exp(-0.5*s)/(s+1)",
        "0.6*exp(-1*s)/(s-0.5)",
        "0.9*exp(-0.5*s)/(s-0.5)",
        "3*exp(-0.2*s)/(s*(s+1))",
        "30*exp(-0.2*s)/(s*(s+1))",
        "0.4*exp(-0.008*s)/(1e-3*s^2 + 0.05*s + 1)",
        "exp(-0.3*s)*(s+2)/((s+1)*(s^2+0.2*s+4))",
    ];
    for e in loops {
        let l = parse(e).unwrap();
        let ny = nyquist_stability(&l).unwrap();
        let cl = l.den() + l.num();
        let z = rhp_zeros_quasi(&cl).unwrap();
        assert_eq!(ny.closed_loop_rhp_poles, Some(z), "{e}");
        assert_eq!(ny.stable, z == 0, "{e}");
    }
}

/// A neutral loop: `L = K exp(-s)` with `|K| >= 1` is not stable whatever a finite count says.
#[test]
fn neutral_loop_with_radius_at_least_one_is_unstable() {
    assert!(
        !nyquist_stability(&parse("1.2*exp(-0.1*s)").unwrap())
            .unwrap()
            .stable
    );
    assert!(
        !nyquist_stability(&parse("exp(-0.1*s)").unwrap())
            .unwrap()
            .stable
    );
    let ok = nyquist_stability(&parse("0.4*exp(-0.008*s)").unwrap()).unwrap();
    assert!(ok.stable);
    // Biproper loop with delay, |L(inf)| = 0.5: (s+2)/(2s+1) e^{-s}
    let m = margins(&parse("0.4*exp(-0.008*s)").unwrap()).unwrap();
    // phase crossovers at (2m+1) pi / 0.008, gain margin 2.5 each
    assert!((m.gain_margin.unwrap() - 2.5).abs() < 1e-12);
    assert!((m.crossings.phase[0].w_rad_s - PI / 0.008).abs() < 1e-8);
    assert!(m.phase_margin_deg.is_none() && m.delay_margin_s.is_none());
}

/// Sensitivity peaks: for `L = 1/s` (|S| = w/sqrt(1+w^2) -> 1, |T| = 1/sqrt(1+w^2) -> 1) no interior peak;
/// for `L = K e^{-s}/(s+1)` the peak equals the inverse of the closest distance of L(jw) to -1, recomputed
/// here on a dense independent grid.
#[test]
fn sensitivity_peak_is_inverse_distance_to_minus_one() {
    let l = parse("2*exp(-0.1*s)/(0.1*s+1)").unwrap();
    let s = sensitivity(&l, None).unwrap();
    let mut dmin = f64::INFINITY;
    let mut wbest = 0.0;
    let mut w = 1e-2;
    while w < 1e3 {
        let v = C64::new(0.0, -0.1 * w).exp() * 2.0 / C64::new(1.0, 0.1 * w);
        let d = (v + 1.0).norm();
        if d < dmin {
            dmin = d;
            wbest = w;
        }
        w *= 1.0 + 1e-5;
    }
    assert!(
        (s.ms - 1.0 / dmin).abs() < 1e-6 * s.ms,
        "{} vs {}",
        s.ms,
        1.0 / dmin
    );
    assert!((s.ms_w_rad_s - wbest).abs() < 1e-3 * wbest);
}

/// Margins refuse an improper loop with a clear message.
#[test]
fn improper_loop_is_refused() {
    let e = margins(&parse("s+1").unwrap()).unwrap_err().to_string();
    assert!(e.contains("improper"), "{e}");
}

/// Loops with an internal delay take the sampled path and say so; they agree with the exact path on a loop
/// that can be written both ways.
#[test]
fn sampled_path_agrees_with_exact_path() {
    // exp(-s)/(s+1) written with a common factor that keeps the numerator multi-term: (e^{-s} + e^{-2s})/(s+1)
    let l = parse("(exp(-s) + 0.5*exp(-2*s))/(s+1)").unwrap();
    let m = margins(&l).unwrap();
    assert_eq!(m.method, "sampled");
    assert!(
        m.warnings
            .iter()
            .any(|w| matches!(w, MarginWarning::Sampled { .. }))
    );
    // independent: phase crossover where Im L = 0, Re L < 0, first one.
    let f = |w: f64| {
        let s = C64::new(0.0, w);
        ((-s).exp() + 0.5 * (-2.0 * s).exp()) / (s + 1.0)
    };
    let w1 = m.crossings.phase[0].w_rad_s;
    assert!(f(w1).im.abs() < 1e-10 && f(w1).re < 0.0);
    assert!((m.crossings.phase[0].gain_margin - 1.0 / f(w1).norm()).abs() < 1e-9);
}

/// Unstable first-order plant with delay under P control, `s - a + K exp(-s) = 0` (`a = 0.5`): on the stability
/// boundary `s = jw` gives `K cos w = a`, `w = K sin w`, i.e. `tan w = w / a`, `K = sqrt(w^2 + a^2)` (the
/// unstable-pole counterpart of seed 002 eq. 15-16); below `K = a` the loop cannot hold the pole. The Nyquist
/// count (P = 1) must give exactly the interval `a < K < K_max`.
#[test]
fn unstable_plant_with_delay_stability_interval() {
    let a: f64 = 0.5;
    let w = root(|w| w.sin() * a - w * w.cos(), 1e-6, PI / 2.0 - 1e-9);
    let kmax = (w * w + a * a).sqrt();
    for (k, want) in [
        (0.45, false),
        (0.55, true),
        (1.0, true),
        (0.99 * kmax, true),
        (1.01 * kmax, false),
    ] {
        let l = parse(&format!("{k}*exp(-s)/(s-{a})")).unwrap();
        let ny = nyquist_stability(&l).unwrap();
        assert_eq!(ny.open_loop_rhp_poles, 1);
        assert_eq!(ny.stable, want, "K={k}, Kmax={kmax}");
    }
}

/// A loop with an internal delay (a Smith-predictor-like inner loop inside the open loop): the Nyquist count
/// `N = Z - P` from the quasi-polynomials agrees with a direct count on the closed loop written out by hand.
#[test]
fn nyquist_with_internal_delay_in_the_open_loop() {
    // L = C G with G = feedback(exp(-0.2 s)/(s+1), 0.5): D = s + 1 + 0.5 e^{-0.2 s}, N = e^{-0.2 s}.
    for (k, stable) in [(0.5, true), (1.0, true), (20.0, false)] {
        let l = parse(&format!("{k}*feedback(exp(-0.2*s)/(s+1), 0.5)")).unwrap();
        assert!(l.has_internal_delays());
        let ny = nyquist_stability(&l).unwrap();
        assert_eq!(ny.open_loop_rhp_poles, 0);
        // Closed loop of L: s + 1 + (0.5 + k) e^{-0.2 s} = 0, a first-order-plus-delay P loop with gain 0.5 + k:
        // stable iff 0.5 + k < sqrt(y^2 + a^2)/L-scaled (seed 002 eq. 16 with L = 0.2: a = 0.2, K = 0.2 (0.5 + k)).
        let a = 0.2;
        let y1 = root(|y| a * y.sin() + y * y.cos(), PI / 2.0, PI);
        let kmax = (y1 * y1 + a * a).sqrt() / 0.2;
        assert_eq!(0.5 + k < kmax, stable);
        assert_eq!(ny.stable, stable, "k={k}");
    }
}

/// Seed 002 eq. (12)-(16): `s + a + K e^{-s} = 0` is stable exactly for `-a < K < sqrt(y1^2 + a^2)`
/// (`y1` as above); the lower end is the real root crossing at `s = 0`. For the unstable plant
/// `e^{-s}/(s - a)`, `0 < a < 1`, the interval is `a < K < w/sin w` with `tan w = w/a` in `(0, pi/2)`;
/// for `a >= 1` no gain stabilises it. For `e^{-s}/s` it is `(0, pi/2)`. Each end is checked by the
/// characteristic roots just inside and outside.
#[test]
fn stable_gains_of_first_order_plus_delay_match_the_closed_forms() {
    use seigyo::freq::stable_gains;
    use seigyo::stability::characteristic_roots;
    let check_ends = |e: &str, lo: f64, hi: f64| {
        for (k, st) in [
            (lo + 1e-6 * lo.abs().max(1.0), true),
            (lo - 1e-6 * lo.abs().max(1.0), false),
            (hi * (1.0 - 1e-6), true),
            (hi * (1.0 + 1e-6), false),
        ] {
            let g = parse(&format!("feedback({k}*{e})")).unwrap();
            assert_eq!(
                characteristic_roots(g.den(), 3).unwrap().stable,
                st,
                "{e}, K = {k}"
            );
        }
    };
    for a in [0.25, 1.0, 2.0, 5.0] {
        let y1 = root(|y| a * y.sin() + y * y.cos(), PI / 2.0, PI);
        let hi = (y1 * y1 + a * a).sqrt();
        let e = format!("exp(-s)/(s+{a})");
        let sg = stable_gains(&parse(&e).unwrap()).unwrap();
        assert_eq!(sg.intervals.len(), 1, "a={a}: {:?}", sg.intervals);
        let [l, h] = sg.intervals[0];
        assert!((l + a).abs() < 1e-10 * a, "a={a}: {l}");
        assert!((h - hi).abs() < 1e-10 * hi, "a={a}: {h} vs {hi}");
        check_ends(&e, -a, hi);
    }
    for a in [0.2, 0.5, 0.9] {
        let w = root(|w| a * w.sin() - w * w.cos(), 1e-9, PI / 2.0 - 1e-12);
        let hi = w / w.sin();
        let e = format!("exp(-s)/(s-{a})");
        let sg = stable_gains(&parse(&e).unwrap()).unwrap();
        assert_eq!(sg.intervals.len(), 1, "a={a}: {:?}", sg.intervals);
        let [l, h] = sg.intervals[0];
        assert!((l - a).abs() < 1e-10, "a={a}: {l}");
        assert!((h - hi).abs() < 1e-9 * hi, "a={a}: {h} vs {hi}");
        check_ends(&e, a, hi);
    }
    assert!(
        stable_gains(&parse("exp(-s)/(s-1.5)").unwrap())
            .unwrap()
            .intervals
            .is_empty()
    );
    let sg = stable_gains(&parse("exp(-s)/s").unwrap()).unwrap();
    assert_eq!(sg.intervals.len(), 1, "{:?}", sg.intervals);
    assert!(sg.intervals[0][0] == 0.0 && (sg.intervals[0][1] - PI / 2.0).abs() < 1e-12);
    // without a delay: 1/(s+1) is stable for every K > -1
    let sg = stable_gains(&parse("1/(s+1)").unwrap()).unwrap();
    assert_eq!(sg.intervals, vec![[-1.0, f64::INFINITY]]);
}

// ControlSystems.jl's 18-state loop (JuliaControl/ControlSystems.jl, lib/ControlSystemsBase/test/test_analysis.jl,
// commit b2b7dc43, the `marginplottest` model "From JuliaSimControl ... Controller-reduction"), copied exactly.
include!("fixtures/csjl_marginplottest.rs");

/// Bisection on the state-space response `C (jwI - A)^-1 B` (an LU solve at each frequency, independent of
/// the transfer-function expansion and of `freq`) for a sign change of `f` on `[a, b]`.
fn ss_root(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no bracket on [{a}, {b}]");
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m
        } else {
            b = m
        }
    }
    0.5 * (a + b)
}

/// Issue 13 item 2: an 18-state loop from ControlSystems.jl's tests lost its second phase crossover (21.958
/// rad/s). Their test asserts (`margin(G, allMargins=true)`) phase crossovers at `[0.9788420039794175,
/// 21.96146912516854]` rad/s with gain margins `[0.19398511072183675, 11.886085245062574]` and one gain
/// crossover at 3.484166418318219 rad/s with PM 50.783187269018754°: values of their frequency grid, 1.3e-4
/// (relative) from the true crossings. The truth here: bisection of `Im G(jw)` and of `|G(jw)| - 1` on the
/// state-space response (at ControlSystems.jl's 0.9788420 `Im G = -8.3e-4`, at 0.9787124 `5e-14`).
///
/// The plant holds an exact double integrator (states 15-18: `(x15 + x16)'' = 0`); the characteristic
/// polynomial from the eigenvalues ends in `2.0e-6 s + 2.0e-9` (rounding), which puts a resonance at
/// `±j 2.1e-8` and with it a phase crossover there. The loop is checked as converted (both true crossings
/// kept) and with those two coefficients set to their exact 0 (then exactly ControlSystems.jl's list).
#[test]
fn controlsystems_jl_18_state_loop_keeps_both_phase_crossovers() {
    use seigyo::linalg::Matrix;
    use seigyo::ss::StateSpace;
    let a = Matrix::from_fn(18, 18, |i, j| CSJL_A[i][j]);
    let b = Matrix::from_fn(18, 1, |i, _| CSJL_B[i]);
    let c = Matrix::from_fn(1, 18, |_, j| CSJL_C[j]);
    let d = Matrix::from_fn(1, 1, |_, _| 0.0);
    let sys = StateSpace::new(a, b, c, d).unwrap();
    let g = |w: f64| sys.eval_jw(w)[(0, 0)];
    let converted = sys.to_tf(0, 0).unwrap();
    let (num, den, _) = converted.as_rational_delay().unwrap();
    let mut dc = den.raw().to_vec();
    let n = dc.len();
    dc[n - 2..].fill(0.0);
    let exact = Tf::rational(num.clone(), Poly::new(dc)).unwrap();
    let csjl_w = [0.9788420039794175, 21.96146912516854];
    let csjl_gm = [0.19398511072183675, 11.886085245062574];
    let truth: Vec<(f64, f64)> = csjl_w
        .iter()
        .map(|&w0| {
            let w = ss_root(&|w| g(w).im, w0 * 0.99, w0 * 1.01);
            assert!(g(w).re < 0.0);
            (w, 1.0 / g(w).norm())
        })
        .collect();
    assert!((truth[1].0 - 21.958472756828677).abs() < 1e-9 * 21.96);
    let wgc = ss_root(&|w| g(w).norm() - 1.0, 3.4, 3.6);
    let pm_true = 180.0 + g(wgc).arg().to_degrees();
    for (name, l, low) in [("converted", &converted, 1e-3), ("exact", &exact, 0.0)] {
        let m = margins(l).unwrap();
        let pc: Vec<(f64, f64)> = m
            .crossings
            .phase
            .iter()
            .filter(|p| p.w_rad_s > low)
            .map(|p| (p.w_rad_s, p.gain_margin))
            .collect();
        assert_eq!(pc.len(), 2, "{name}: phase crossovers {pc:?}");
        for i in 0..2 {
            let ((w, gm), (wt, gmt)) = (pc[i], truth[i]);
            assert!((w - wt).abs() < 1e-9 * wt, "{name} {i}: {w} vs {wt}");
            assert!(
                (gm - gmt).abs() < 1e-8 * gmt,
                "{name} {i}: GM {gm} vs {gmt}"
            );
            // ControlSystems.jl's grid values are within 2e-4 of the truth (its gain crossover 2.3e-4)
            assert!((w - csjl_w[i]).abs() < 2e-4 * w && (gm - csjl_gm[i]).abs() < 2e-3 * gm);
        }
        assert_eq!(m.crossings.gain.len(), 1, "{name}");
        assert!((m.gain_crossover_rad_s.unwrap() - wgc).abs() < 1e-9 * wgc);
        let pm = m.phase_margin_deg.unwrap();
        assert!((pm - pm_true).abs() < 1e-7, "{name}: PM {pm} vs {pm_true}");
        assert!(
            (wgc - 3.484166418318219).abs() < 3e-4 * wgc && (pm - 50.783187269018754).abs() < 5e-3,
            "{name}: {wgc} {pm} vs ControlSystems.jl"
        );
        assert_eq!(m.gain_margin, Some(pc[0].1), "{name}: headline GM");
        // The near-axis resonance of the converted loop (damping 1.7e-8) once cut every march step to
        // 1e-16 of the frequency: 23 s, the gain search out of its budget and the phase march stalled.
        assert!(
            !m.warnings.contains(&MarginWarning::GainBudget),
            "{name}: {:?}",
            m.warnings
        );
    }
}

/// `K e^{-s}/s` with `K = 1e6`: phase crossovers at `(4m + 1) pi/2` (closed form), 1.6 million of them below
/// the search bound `10 K`. The list stops at `MAX_PHASE_CROSSINGS`, every entry is the closed form, the
/// listing bound is the last one (the list is complete below it), and the result says it was truncated. (It
/// used to stop after a million march steps near 1e6 rad/s and claim the bound 1e7.)
#[test]
fn dense_delay_crossings_are_listed_to_an_honest_bound() {
    use seigyo::freq::MAX_PHASE_CROSSINGS;
    let k = 1e6;
    let l = Tf::with_delay(Poly::constant(k), Poly::new([1.0, 0.0]), 1.0).unwrap();
    let m = margins(&l).unwrap();
    assert_eq!(m.crossings.phase.len(), MAX_PHASE_CROSSINGS);
    for (i, p) in m.crossings.phase.iter().enumerate() {
        let w = (4.0 * i as f64 + 1.0) * PI / 2.0;
        assert!(
            (p.w_rad_s - w).abs() < 1e-9 * w,
            "crossing {i}: {} vs {w}",
            p.w_rad_s
        );
        assert!((p.gain_margin - w / k).abs() < 1e-9 * w / k);
    }
    let last = m.crossings.phase.last().unwrap().w_rad_s;
    assert_eq!(m.phase_crossover_bound_rad_s, Some(last));
    // the warning carries the listing bound and the count: the closed-form last crossing and the cap
    assert!(
        m.warnings.iter().any(|w| matches!(
            w,
            MarginWarning::PhaseListedTo { listed_to_rad_s, count: MAX_PHASE_CROSSINGS, .. }
                if *listed_to_rad_s == last
        )),
        "{:?}",
        m.warnings
    );
    // beyond the bound |L| = K/w > 1 still: the result does not hide it
    assert!(m.max_gain_beyond_bound.unwrap() > 1.0);
}

/// Horner's rule at `jw` in double-double (`qd`): the test's own evaluation of a given loop.
fn eval_dd(n: &Poly, d: &Poly, tau: f64, w: f64) -> C64 {
    use num_complex::Complex;
    use qd::Quad;
    let z = Quad::from(0.0);
    let s = Complex::new(z, Quad::from(w));
    let h = |p: &Poly| {
        p.raw().iter().fold(Complex::new(z, z), |acc, &c| {
            acc * s + Complex::new(Quad::from(c), z)
        })
    };
    let (a, b) = (h(n), h(d));
    let q = a * b.conj();
    let m = b.norm_sqr();
    C64::new((q.re / m).0, (q.im / m).0) * C64::from_polar(1.0, -w * tau)
}

/// A loop of the margins differential test (seed 0x5e16_0003) whose six zeros and four poles cluster within
/// 0.01 of -4.54: its computed roots put the factored phase 7.4e-4 rad off, and a phase crossover was listed
/// at 8.389805 where `L = -7.787 - 0.0058i`. The truth: bisection of `Im L(jw)` evaluated in double-double
/// from the given coefficients (8.398284711 rad/s).
#[test]
fn clustered_roots_do_not_move_a_phase_crossover() {
    let n = Poly::new([
        -7.557472083350119,
        -217.1481485382591,
        -2798.8459260268783,
        -21862.228673153673,
        -117393.18483552463,
        -451279.3238898528,
        -1192962.6407705776,
        -1911973.2894475532,
        -1375036.507290246,
    ]);
    let d = Poly::new([
        1.0,
        28.971607121079025,
        389.2289709548711,
        3192.4318214627224,
        17528.92093072971,
        65996.6940918449,
        166345.52631582384,
        255962.52069970348,
        182627.68403726403,
    ]);
    let tau = 0.026338744848729483;
    let l = Tf::with_delay(n.clone(), d.clone(), tau).unwrap();
    let truth = root(|w| eval_dd(&n, &d, tau, w).im, 8.39, 8.41);
    assert!(eval_dd(&n, &d, tau, truth).re < 0.0);
    let m = margins(&l).unwrap();
    let got: Vec<f64> = m.crossings.phase.iter().map(|p| p.w_rad_s).collect();
    assert!(
        got.iter().any(|&w| (w - truth).abs() < 1e-10 * truth),
        "{got:?} vs {truth}"
    );
    for &w in got.iter().filter(|w| **w > 0.0) {
        let v = eval_dd(&n, &d, tau, w);
        assert!(
            v.re < 0.0 && v.im.abs() < 1e-9 * v.norm(),
            "listed {w}: L = {v}"
        );
    }
}

/// `L = 1e-16/(s^2 + 2e-5 s + 1)^4`: gain crossovers where `|1 - w^2|^4 = 1e-16`, at `w = 1 ± 5e-5`, where
/// `sum |c_k| w^k / |D(jw)| = 16/1e-16`: rounding the coefficients alone (relative 1.1e-16) moves `|L|` there
/// by a factor of order one, so the crossings are not determined to 1e-6 and the result must say so. The
/// well-conditioned `1/(s+1)^4` (condition 4 at its crossings) gets no such warning.
#[test]
fn ill_conditioned_crossings_are_flagged() {
    let d = Poly::from_roots(
        &[
            C64::new(-1e-5, 1.0),
            C64::new(-1e-5, -1.0),
            C64::new(-1e-5, 1.0),
            C64::new(-1e-5, -1.0),
            C64::new(-1e-5, 1.0),
            C64::new(-1e-5, -1.0),
            C64::new(-1e-5, 1.0),
            C64::new(-1e-5, -1.0),
        ],
        1.0,
    );
    let l = Tf::rational(Poly::constant(1e-16), d).unwrap();
    let m = margins(&l).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| matches!(w, MarginWarning::IllConditioned { .. })),
        "{:?}",
        m.warnings
    );
    let ok =
        margins(&Tf::rational(Poly::constant(4.0), Poly::new([1.0, 4.0, 6.0, 4.0, 1.0])).unwrap())
            .unwrap();
    assert!(
        !ok.warnings
            .iter()
            .any(|w| matches!(w, MarginWarning::IllConditioned { .. })),
        "{:?}",
        ok.warnings
    );
}
