//! Issue 13 regressions of the design layer: negative-gain plants (item 10), every tuning result checked
//! by the characteristic roots (item 10), pole placement on higher Padé orders (item 15), bounded cost and
//! infeasible specifications of the optimiser (item 12).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap (workspace lints: library code only)

use seigyo::expr::parse;
use seigyo::fit::FitMethod;
use seigyo::pid::{self, Form, Rule, Tuning};
use seigyo::stability::characteristic_roots;

fn closed_loop_stable(g: &seigyo::Tf, t: &Tuning) -> bool {
    let lp = pid::loops(g, &t.pid, t.structure).unwrap();
    characteristic_roots(lp.reference.den(), 3).unwrap().stable
}

/// Item 10. `-e^{-s}/(s + 1)`: the loop `C G` equals `(-C)(-G)`, so the truth is the design for
/// `e^{-s}/(s + 1)` with its gains negated, and a stable loop (checked by the characteristic roots).
#[test]
#[allow(clippy::type_complexity)]
fn negative_gain_plants_are_designed_for_minus_g() {
    let g = parse("-exp(-s)/(s+1)").unwrap();
    let gp = parse("exp(-s)/(s+1)").unwrap();
    assert_eq!(pid::low_frequency_sign(&g), Some(-1.0));
    assert_eq!(pid::low_frequency_sign(&gp), Some(1.0));
    // an integrator: the sign of lim s G(s)
    assert_eq!(
        pid::low_frequency_sign(&parse("-2*exp(-s)/s").unwrap()),
        Some(-1.0)
    );
    let mut cases = 0;
    let designs: Vec<(&str, Box<dyn Fn(&seigyo::Tf) -> seigyo::Result<Tuning>>)> = vec![
        ("zn-ultimate", Box::new(|g| pid::zn_ultimate(g, Form::Pid))),
        (
            "zn-ultimate PI",
            Box::new(|g| pid::zn_ultimate(g, Form::Pi)),
        ),
        (
            "amigo",
            Box::new(|g| pid::rule(g, Rule::Amigo, Form::Pid, FitMethod::Step)),
        ),
        (
            "simc",
            Box::new(|g| pid::rule(g, Rule::Simc { tau_c: None }, Form::Pi, FitMethod::Step)),
        ),
        (
            "cohen-coon",
            Box::new(|g| pid::rule(g, Rule::CohenCoon, Form::Pi, FitMethod::Step)),
        ),
        (
            "optimal",
            Box::new(|g| {
                let plants = [g.clone()];
                pid::optimize(&pid::Problem {
                    plants: &plants,
                    form: Form::Pi,
                    structure: pid::Structure::Pid,
                    n: None,
                    criterion: pid::Criterion::Iae,
                    input: pid::StepInput::Reference,
                    spec: pid::Spec::default(),
                    step: seigyo::time::StepOptions::default(),
                    horizon: None,
                    cancel: Default::default(),
                })
            }),
        ),
    ];
    for (name, f) in &designs {
        let neg = f(&g).unwrap_or_else(|e| panic!("{name}: {e}"));
        let pos = f(&gp).unwrap();
        assert!(closed_loop_stable(&g, &neg), "{name}: {:?}", neg.pid);
        for (a, b) in [
            (neg.pid.kp, pos.pid.kp),
            (neg.pid.ki, pos.pid.ki),
            (neg.pid.kd, pos.pid.kd),
        ] {
            assert!(
                (a + b).abs() <= 1e-6 * b.abs().max(1e-12),
                "{name}: {a} vs {b}"
            );
        }
        cases += 1;
    }
    eprintln!("{cases} rules checked on a negative-gain plant");
}

/// Item 10: a result known to be unstable is an error. `e^{-s}/(s + 1)` has the ultimate gain 2.2618
/// (`w tan`-condition `w = -tan w`, `w = 2.0288`, `K = sqrt(1 + w^2)`), so `kp = 3` is unstable and
/// `kp = 2` stable.
#[test]
fn unstable_tunings_are_errors() {
    let g = parse("exp(-s)/(s+1)").unwrap();
    let t = |kp: f64| {
        Tuning::new(
            pid::Pid::new(kp, 0.0, 0.0, 0.0).unwrap(),
            "P".into(),
            vec![],
        )
    };
    let e = pid::check_closed_loop(&g, t(3.0)).unwrap_err();
    assert!(
        !e.is_input_error() && e.to_string().contains("UNSTABLE"),
        "{e}"
    );
    assert!(pid::check_closed_loop(&g, t(2.0)).is_ok());
    let w: f64 = 2.028757838110434;
    assert!((w + w.tan()).abs() < 1e-12);
    let ku = (1.0 + w * w).sqrt();
    assert!(pid::check_closed_loop(&g, t(0.999 * ku)).is_ok());
    // just above the ultimate gain the loop is unstable: a design without an answer (Unsupported, exit 1)
    let e = pid::check_closed_loop(&g, t(1.001 * ku))
        .map(|_| ())
        .unwrap_err();
    assert!(matches!(e, seigyo::Error::Unsupported(_)), "{e:?}");
    // loop shaping to a crossover the plant cannot hold stably: refused instead of a warning
    // (wc = 3 rad/s on e^{-s}/(s+1) with PM 30 deg: the loop crosses -1 at a lower frequency)
    if let Ok(t) = pid::loopshape(&g, Form::Pid, 3.0, 30.0, None) {
        assert!(closed_loop_stable(&g, &t));
    }
}

/// Item 15: pole placement on a Padé(3) model gives a third-order controller (no PID form) and the loop
/// with the exact delay is judged by its characteristic roots.
#[test]
fn pole_placement_on_pade_3() {
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let pp = pid::pole_placement(
        &g,
        pid::Placement::Multiple,
        2.0 * std::f64::consts::PI * 50.0,
        3,
    )
    .unwrap();
    assert!(
        pp.kp.is_none() && pp.den.len() == 4 && pp.num.len() == 4,
        "{pp:?}"
    );
    let c = seigyo::Tf::rational(
        seigyo::Poly::new(pp.num.clone()),
        seigyo::Poly::new(pp.den.clone()),
    )
    .unwrap();
    let l = c.mul(&g).unwrap();
    let r = characteristic_roots(&(l.den() + l.num()), 3).unwrap();
    assert!(r.stable, "{r:?}");
}

fn problem<'a>(plants: &'a [seigyo::Tf], spec: pid::Spec) -> pid::Problem<'a> {
    pid::Problem {
        plants,
        form: Form::Pid,
        structure: pid::Structure::Pid,
        n: None,
        criterion: pid::Criterion::Iae,
        input: pid::StepInput::Reference,
        spec,
        step: seigyo::time::StepOptions::default(),
        horizon: None,
        cancel: Default::default(),
    }
}

/// Item 12: `L = 0.1 .. 1e6` on `e^{-Ls}/(s + 1)` spans time scales 0.1 s .. 1e6 s: refused at once
/// (bad input), not simulated for minutes.
#[test]
fn unbounded_simulation_cost_is_refused() {
    let plants = [
        parse("exp(-0.1*s)/(s+1)").unwrap(),
        // past the plant expressions' delay limit: built directly
        seigyo::Tf::with_delay(
            seigyo::Poly::constant(1.0),
            seigyo::Poly::new([1.0, 1.0]),
            1e6,
        )
        .unwrap(),
    ];
    let t0 = std::time::Instant::now();
    let e = pid::optimize(&problem(&plants, pid::Spec::default())).unwrap_err();
    assert!(
        e.is_input_error() && e.to_string().contains("time scales"),
        "{e}"
    );
    assert!(t0.elapsed().as_secs_f64() < 5.0);
}

/// Item 12: PM 179 deg on `e^{-s}/(s + 1)`. By hand: at a crossover `C(j wc) = e^{-j 1 deg}/G(j wc)`,
/// `Im T = sqrt(1 + w^2) sin(w + atan w - 1 deg) > 0` for `w > 0.0087` needs `kd > Im T/w ~ 2`, while the
/// ideal derivative on this relative-degree-1 plant needs `kd < 1` (`|L(j inf)| = kd`); below
/// `w = 0.0087` the integral gain `ki = -w Im T < 4e-5` is 1e4 times below the start design's.
/// Refused before optimising, with the reason.
#[test]
fn infeasible_phase_margin_is_refused_early() {
    let plants = [parse("exp(-s)/(s+1)").unwrap()];
    let spec = pid::Spec {
        pm_deg: Some(179.0),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let e = pid::optimize(&problem(&plants, spec)).unwrap_err();
    assert!(
        e.to_string()
            .contains("specification cannot be met: PM 179 deg"),
        "{e}"
    );
    assert!(t0.elapsed().as_secs_f64() < 20.0);
    // a reachable margin still optimises
    let spec = pid::Spec {
        pm_deg: Some(50.0),
        ..Default::default()
    };
    let t = pid::optimize(&problem(&plants, spec)).unwrap();
    assert!(closed_loop_stable(&plants[0], &t));
}

/// Kp of seed 000's pole placement by a route that shares no code with `seigyo::pid::pole_placement`:
/// `G = K e^{-L s}`, `K = 0.4`, `L = 0.008 s`, in the dimensionless variable `p = L s` (which leaves Kp
/// unchanged: `Ki/s = Ki L/p`, `Kd s/(tau_d s + 1) = (Kd/L) p/((tau_d/L) p + 1)`). The [2/2] Padé model is
/// `K (1 - p/2 + p^2/12)/(1 + p/2 + p^2/12)` (b = 1/12, a = 1/2); the controller
/// `C = (n2 p^2 + n1 p + n0)/(d2 p^2 + d1 p)` and the target `T(p) = p^4 + t3 p^3 + t2 p^2 + t1 p + t0`
/// (`wp L` in place of `wp`). Matching `(d2 p^2 + d1 p)(b p^2 + a p + 1) + K (b p^2 - a p + 1)(n2 p^2 +
/// n1 p + n0) = T(p)` coefficient by coefficient (derived by hand):
/// `p^4: b d2 + K b n2 = 1`, `p^3: a d2 + b d1 + K (b n1 - a n2) = t3`,
/// `p^2: d2 + a d1 + K (n2 - a n1 + b n0) = t2`, `p^1: d1 + K (n1 - a n0) = t1`, `p^0: K n0 = t0`,
/// solved here by Gaussian elimination with partial pivoting; then `Kp = (n1 d1 - n0 d2)/d1^2` (from
/// `C = Kp + Ki/p + Kd p/(tau_d p + 1)` with `tau_d = d2/d1`, by hand).
#[allow(clippy::needless_range_loop)] // the elimination by row and column index, as written
fn seed000_kp_by_coefficients(target_roots_pairs: &dyn Fn(f64) -> [f64; 5], hz: f64) -> f64 {
    let (k, l, a, b) = (0.4, 0.008, 0.5, 1.0 / 12.0);
    let t = target_roots_pairs(2.0 * std::f64::consts::PI * hz * l);
    let mut m = [
        [b, 0.0, k * b, 0.0, 0.0, t[0]],
        [a, b, -k * a, k * b, 0.0, t[1]],
        [1.0, a, k, -k * a, k * b, t[2]],
        [0.0, 1.0, 0.0, k, -k * a, t[3]],
        [0.0, 0.0, 0.0, 0.0, k, t[4]],
    ];
    for col in 0..5 {
        let piv = (col..5)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap();
        m.swap(col, piv);
        for r in col + 1..5 {
            let f = m[r][col] / m[col][col];
            for c in col..6 {
                m[r][c] -= f * m[col][c];
            }
        }
    }
    let mut x = [0.0; 5];
    for r in (0..5).rev() {
        let s: f64 = (r + 1..5).map(|c| m[r][c] * x[c]).sum();
        x[r] = (m[r][5] - s) / m[r][r];
    }
    let [d2, d1, _n2, n1, n0] = x;
    (n1 * d1 - n0 * d2) / (d1 * d1)
}

/// The 4th-order Butterworth polynomial at `w`, highest power first: the pole pairs at angles
/// `pi/8` and `3 pi/8` from the negative real axis, `(p^2 + 2 cos(pi/8) w p + w^2)(p^2 + 2 cos(3 pi/8) w p + w^2)`.
fn butterworth4(w: f64) -> [f64; 5] {
    let (c1, c3) = (
        2.0 * (std::f64::consts::PI / 8.0).cos(),
        2.0 * (3.0 * std::f64::consts::PI / 8.0).cos(),
    );
    [
        1.0,
        (c1 + c3) * w,
        (2.0 + c1 * c3) * w * w,
        (c1 + c3) * w * w * w,
        w.powi(4),
    ]
}

/// `(p + w)^4`, highest power first (binomial coefficients).
fn multiple4(w: f64) -> [f64; 5] {
    [1.0, 4.0 * w, 6.0 * w * w, 4.0 * w.powi(3), w.powi(4)]
}

fn bisect_sign_change(f: &dyn Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    assert!(flo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// Issue 14 item 6: the Butterworth `Kp = 0` crossing of seed 000 (pinned in `pid::placement`'s unit test at
/// 35.0936 Hz; the seed prints 36.0 Hz, read off a plot) by an independent route: bisection on the
/// hand-derived coefficient equations of `seed000_kp_by_coefficients`. Truth from that route: 35.09355 Hz
/// (python/numpy on the same equations: 35.093552653); tolerance 1e-4 Hz. The multiple-root crossing of the
/// same route: 27.65335 Hz (the seed's 27.7 Hz, and the CLI sweep's admissible interval starts at 27.6534).
/// The library's Kp changes sign in the same place: opposite signs 0.001 Hz either side.
#[test]
fn seed000_kp_zero_crossings_by_an_independent_route() {
    let bw = bisect_sign_change(
        &|hz| seed000_kp_by_coefficients(&butterworth4, hz),
        30.0,
        45.0,
    );
    assert!((bw - 35.093_552_65).abs() < 1e-4, "{bw}");
    let mr = bisect_sign_change(&|hz| seed000_kp_by_coefficients(&multiple4, hz), 24.0, 40.0);
    assert!((mr - 27.653_352_63).abs() < 1e-4, "{mr}");
    let g = parse("0.4*exp(-0.008*s)").unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    for (placement, hz) in [
        (pid::Placement::Butterworth, bw),
        (pid::Placement::Multiple, mr),
    ] {
        let kp = |f: f64| {
            pid::pole_placement(&g, placement, two_pi * f, 2)
                .unwrap()
                .kp
                .unwrap()
        };
        let (below, above) = (kp(hz - 1e-3), kp(hz + 1e-3));
        assert!(
            below < 0.0 && above > 0.0,
            "{placement:?}: Kp {below}, {above}"
        );
        // and the values agree away from the crossing (the same design by two routes), to 1e-9 relative
        for f in [30.0, 40.0, 50.0] {
            let ours = kp(f);
            let want = match placement {
                pid::Placement::Butterworth => seed000_kp_by_coefficients(&butterworth4, f),
                _ => seed000_kp_by_coefficients(&multiple4, f),
            };
            assert!(
                (ours - want).abs() <= 1e-9 * want.abs(),
                "{placement:?} {f} Hz: {ours} vs {want}"
            );
        }
    }
}
