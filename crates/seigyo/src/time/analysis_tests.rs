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
