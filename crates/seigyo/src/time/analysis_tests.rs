use super::*;

/// `G = e^{-0.2 s}/(s^2 + 0.8 s + 1)` (`wn = 1`, `zeta = 0.4`, `wd = sqrt(1 - zeta^2)`): for `t' = t - 0.2 >= 0`
/// the step response is `1 - e^{-zeta t'} (cos wd t' + zeta/wd sin wd t')` and the step response of `s G`
/// (the impulse response of `G`) is `e^{-zeta t'} sin(wd t')/wd`; the peak is at `t' = pi/wd` with overshoot
/// `100 e^{-zeta pi/wd}` % (Ogata, *Modern Control Engineering*, 5th ed., §5-3).
fn second_order() -> (Tf, Tf, impl Fn(f64) -> (f64, f64)) {
    let g = crate::expr::parse("exp(-0.2*s)/(s^2+0.8*s+1)").unwrap();
    let sg = crate::expr::parse("s*exp(-0.2*s)/(s^2+0.8*s+1)").unwrap();
    let (z, wd) = (0.4f64, (1.0f64 - 0.16).sqrt());
    let exact = move |t: f64| {
        let t = t - 0.2;
        if t < 0.0 {
            return (0.0, 0.0);
        }
        let e = (-z * t).exp();
        (
            1.0 - e * ((wd * t).cos() + z / wd * (wd * t).sin()),
            e * (wd * t).sin() / wd,
        )
    };
    (g, sg, exact)
}

/// Each setting of the request does what it says, checked against the closed forms of [`second_order`]:
/// a fixed horizon and number of points give that grid and the exact samples (to 1e-8, the simulation's
/// refinement target being 1e-9 of the peak); precomputed roots and the coarse step give the same exact
/// metrics (peak time and overshoot to 1e-6); a model added by `also` is simulated on the first one's grid
/// and matches its own closed form.
#[test]
fn step_request_settings_against_closed_forms() {
    let (g, sg, exact) = second_order();
    let wd = (1.0f64 - 0.16).sqrt();
    let (tp, os) = (
        core::f64::consts::PI / wd + 0.2,
        100.0 * (-0.4 * core::f64::consts::PI / wd).exp(),
    );
    let a = StepRequest::new(&g)
        .horizon(20.0)
        .points(201)
        .run()
        .unwrap();
    assert_eq!((a.response.t.len(), a.horizon_auto), (201, false));
    assert_eq!(a.response.t[200], 20.0);
    for (t, y) in a.response.t.iter().zip(&a.response.y) {
        assert!(
            (y - exact(*t).0).abs() < 1e-8,
            "t = {t}: {y} vs {}",
            exact(*t).0
        );
    }
    let roots = crate::stability::characteristic_roots(g.den(), 3).unwrap();
    for coarse in [false, true] {
        let mut r = StepRequest::new(&g).points(100).roots(&roots);
        if coarse {
            r = r.coarse();
        }
        let b = r.run().unwrap();
        assert!(b.horizon_auto && b.response.t.len() == 100);
        let i = &b.info;
        assert!(
            (i.peak_time.unwrap() - tp).abs() < 1e-6,
            "{:?} vs {tp}",
            i.peak_time
        );
        assert!(
            (i.overshoot_pct.unwrap() - os).abs() < 1e-6,
            "{:?} vs {os}",
            i.overshoot_pct
        );
        assert_eq!(i.steady_state, Some(1.0));
    }
    let v = StepRequest::new(&g)
        .horizon(20.0)
        .points(201)
        .also(&sg, StepOptions::default().for_disturbance())
        .run_all()
        .unwrap();
    assert_eq!(v.len(), 2);
    assert_eq!(v[0].response.t, v[1].response.t);
    assert_eq!((v[0].info.reference, v[1].info.reference), (1.0, 0.0));
    for (k, a) in v.iter().enumerate() {
        for (t, y) in a.response.t.iter().zip(&a.response.y) {
            let want = if k == 0 { exact(*t).0 } else { exact(*t).1 };
            assert!((y - want).abs() < 1e-8, "model {k}, t = {t}: {y} vs {want}");
        }
    }
    // `run` is the first analysis of `run_all`.
    let first = StepRequest::new(&g)
        .horizon(20.0)
        .points(201)
        .also(&sg, StepOptions::default())
        .run()
        .unwrap();
    assert_eq!(first.response.y, v[0].response.y);
}

/// Bad requests are refused as input errors before any work: a settling band outside (0, 1) (also on a
/// model added by `also`), a horizon that is not a positive time, fewer than two points.
#[test]
fn step_request_refuses_bad_input() {
    let (g, sg, _) = second_order();
    let bad = StepOptions {
        settling_band: 1.5,
        ..StepOptions::default()
    };
    for r in [
        StepRequest::new(&g).options(bad),
        StepRequest::new(&g).also(&sg, bad),
        StepRequest::new(&g).horizon(-1.0),
        StepRequest::new(&g).horizon(f64::NAN),
        StepRequest::new(&g).horizon(10.0).points(1),
    ] {
        let e = r.run_all().unwrap_err();
        assert!(e.is_input_error(), "{e}");
    }
}

/// Issue 18 item 6: the window a plot shows. `T = 10 (s + 0.1)/((s + 10)(s + 0.099)) 0.99` has a nearly
/// cancelled slow root (its residue is 0.01 of the step): the horizon follows it (7/0.099 = 70 s) while
/// the response settles into its 2 % band in well under a second (`1 - e^{-10 t}` reaches 0.98 at
/// `ln 50/10 = 0.39 s`, the slow mode's 1 % stays inside). The window is 1.5 times the settling time;
/// the view, read from the dense output, matches the partial-fraction closed form; an unstable model's
/// window is its horizon.
#[test]
fn view_horizon_follows_the_response_not_the_slowest_root() {
    let g = crate::expr::parse("0.99*10*(s+0.1)/((s+10)*(s+0.099))").unwrap();
    let a = StepRequest::new(&g).points(400).run().unwrap();
    let h = a.response.horizon_s;
    assert!(h > 60.0, "{h}");
    let ts = a.info.settling_time.unwrap();
    assert!(ts < 1.0 && ts > 0.3, "{ts}");
    let w = a.view_horizon();
    // a monotone response: its "peak" is at the end of the run, not a feature
    assert!(a.info.peak_time.unwrap() > 0.98 * h);
    assert!((w - 1.5 * ts).abs() < 1e-12 && w < h / 20.0, "{w} {ts}");
    // the view: equally spaced, from the dense output (the closed form of the partial fractions)
    let (t, y) = a.view(w, 101);
    assert_eq!(t.len(), 101);
    assert!((t[100] - w).abs() < 1e-12 && t[0] == 0.0);
    // T/s = 1/s + r1/(s + 10) + r2/(s + 0.099)
    let r1 = 0.99 * 10.0 * (-10.0 + 0.1) / ((-10.0) * (-10.0 + 0.099));
    let r2 = 0.99 * 10.0 * (-0.099 + 0.1) / ((-0.099) * (-0.099 + 10.0));
    for (t, y) in t.iter().zip(&y) {
        let exact = 1.0 + r1 * (-10.0 * t).exp() + r2 * (-0.099 * t).exp();
        assert!((y - exact).abs() < 1e-6, "{t}: {y} vs {exact}");
    }
    // unstable: no metrics, the whole horizon
    let u = StepRequest::new(&crate::expr::parse("1/(s-1)").unwrap())
        .points(50)
        .run()
        .unwrap();
    assert_eq!(u.view_horizon(), u.response.horizon_s);
}

/// The window includes an overshoot's peak that comes after the settling time (an overshoot smaller than
/// the band): seed 003's CDM loop `3.125/(0.25 s^3 + 1.25 s^2 + 3.125 s + 3.125)` settles at 1.94 s and
/// peaks (1 % over) at 2.44 s.
#[test]
fn view_horizon_includes_a_late_peak() {
    let g = crate::expr::parse("3.125/(0.25*s^3+1.25*s^2+3.125*s+3.125)").unwrap();
    let a = StepRequest::new(&g).points(400).run().unwrap();
    let (ts, tp) = (a.info.settling_time.unwrap(), a.info.peak_time.unwrap());
    assert!(
        tp > ts && (ts - 1.9448).abs() < 1e-3 && (tp - 2.444).abs() < 1e-2,
        "{ts} {tp}"
    );
    assert!((a.view_horizon() - 1.5 * tp).abs() < 1e-12);
}
