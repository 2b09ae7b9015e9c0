use super::*;
use crate::expr::parse;
use crate::time::*;

fn info(e: &str, t: Option<f64>) -> StepInfo {
    StepRequest::new(&parse(e).unwrap())
        .horizon(t)
        .points(2001)
        .run()
        .unwrap()
        .info
}

/// The joint simulation of several responses over one denominator equals the separate ones (same grid,
/// same steps), for a retarded and a neutral loop, with numerators carrying delays the denominator lacks.
#[test]
fn joint_simulation_equals_separate() {
    use crate::pid::{Pid, Structure, loops};
    for (plant, pid) in [
        ("exp(-0.5*s)/(s+1)^2", Pid::new(0.8, 0.4, 0.0, 0.0).unwrap()),
        (
            "exp(-0.1*s)/(0.1*s+1)",
            Pid::new(1.36, 8.75, 0.0525, 0.0).unwrap(),
        ),
        ("exp(-0.3*s)/(s+1)", Pid::new(1.0, 1.0, 0.2, 0.02).unwrap()),
    ] {
        let g = parse(plant).unwrap();
        let lp = loops(&g, &pid, Structure::TwoDof { b: 0.5, c: 0.0 }).unwrap();
        let t = time_grid(6.0, 700);
        let gs = [&lp.reference, &lp.disturbance, &lp.control];
        let joint = simulate_many(&gs, &Input::Step, &t, Some(6.0 / 400.0)).unwrap();
        for (k, gk) in gs.iter().enumerate() {
            let one = simulate(gk, &Input::Step, &t, Some(6.0 / 400.0)).unwrap();
            let scale = one.y.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
            for (a, b) in joint[k].y.iter().zip(&one.y) {
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "{plant} output {k}: {a} vs {b}"
                );
            }
        }
    }
    // different denominators are refused
    let a = parse("1/(s+1)").unwrap();
    let b = parse("1/(s+2)").unwrap();
    let e = simulate_many(&[&a, &b], &Input::Step, &time_grid(1.0, 10), None).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("common denominator")),
        "{e:?}"
    );
}

/// The coarse variant (internal step <= horizon/250) changes no metric by more than 1e-6 (relative) on
/// neutral and retarded PID loops with dead time.
#[test]
fn coarse_step_metrics_agree() {
    for (plant, c) in [
        (
            "exp(-0.1*s)/(0.1*s+1)",
            "0.6*2.2618*(1+1/(0.155*s)+0.0387*s)",
        ),
        ("exp(-0.5*s)/(s+1)^3", "0.8*(1+1/(2*s))"),
        ("exp(-1*s)/(s^2+s+1)", "0.62+0.6/s+0.72*s/(0.01*s+1)"),
    ] {
        let l = parse(&format!("({c})*({plant})")).unwrap();
        let cl = l.feedback_unity().unwrap();
        let roots = crate::stability::characteristic_roots(cl.den(), 3).unwrap();
        let o = StepOptions::default();
        let req = StepRequest::new(&cl).points(1000).options(o).roots(&roots);
        let a = req.clone().run().unwrap().info;
        let b = req.coarse().run().unwrap().info;
        // The integrals are quadratures over the 1000 output samples: across the jumps of a neutral loop
        // (ideal derivative) they are good to ~1e-4 whatever the internal step (IAE 0.1494240 at h/500,
        // 0.1494302 at h/250, 0.1494280 at h/8000 for the first loop), hence their looser bound.
        for (x, y, what, tol) in [
            (a.rise_time, b.rise_time, "rise", 1e-6),
            (a.settling_time, b.settling_time, "settling", 1e-6),
            (a.peak, b.peak, "peak", 1e-6),
            (a.iae, b.iae, "iae", 5e-4),
            (a.itae, b.itae, "itae", 5e-4),
        ] {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!((x - y).abs() <= tol * x.abs(), "{plant} {what}: {x} vs {y}");
        }
    }
}

#[test]
fn first_order_closed_forms() {
    let i = info("1/(s+1)", Some(20.0));
    assert!((i.rise_time.unwrap() - 9f64.ln()).abs() < 1e-8);
    assert!((i.settling_time.unwrap() - 50f64.ln()).abs() < 1e-8);
    assert_eq!(i.overshoot_pct, Some(0.0));
    // IAE = ISE*2 = ITAE = 1 - O(e^-20)
    assert!(
        (i.iae.unwrap() - 1.0).abs() < 1e-7
            && (i.ise.unwrap() - 0.5).abs() < 1e-7
            && (i.itae.unwrap() - 1.0).abs() < 1e-6
    );
    // with a delay: the rise time is unchanged, settling shifts by L
    let i = info("exp(-0.37*s)/(s+1)", Some(20.0));
    assert!((i.rise_time.unwrap() - 9f64.ln()).abs() < 1e-8);
    assert!((i.settling_time.unwrap() - 0.37 - 50f64.ln()).abs() < 1e-8);
}

#[test]
fn second_order_overshoot_and_peak_time() {
    for zeta in [0.2, 0.5, 0.7] {
        let wn: f64 = 3.0;
        let i = info(
            &format!("{}/(s^2 + {}*s + {})", wn * wn, 2.0 * zeta * wn, wn * wn),
            None,
        );
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let os = 100.0 * (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (i.overshoot_pct.unwrap() - os).abs() < 1e-7 * os,
            "zeta {zeta}: {:?} vs {os}",
            i.overshoot_pct
        );
        assert!((i.peak_time.unwrap() - std::f64::consts::PI / wd).abs() < 1e-6);
    }
}

#[test]
fn inverse_negative_and_unstable_responses() {
    // (1 - s)/(s+1)^2: y = 1 - e^-t - 2 t e^-t, minimum -0.2131 at t = 0.5
    let i = info("(1-s)/(s+1)^2", None);
    assert!((i.undershoot_pct.unwrap() - 100.0 * (2.0 * (-0.5f64).exp() - 1.0)).abs() < 1e-3);
    // negative gain: normalised metrics equal the positive ones
    let a = info("-2/(s+1)", Some(20.0));
    assert!((a.rise_time.unwrap() - 9f64.ln()).abs() < 1e-8 && a.steady_state == Some(-2.0));
    assert_eq!(a.steady_state_error, Some(3.0));
    let u = info("1/(s-1)", Some(5.0));
    assert!(
        !u.stable && u.settling_time.is_none() && u.rise_time.is_none() && u.steady_state.is_none()
    );
    // an integrator does not settle
    let n = info("1/s", Some(5.0));
    assert!(n.settling_time.is_none() && n.steady_state.is_none());
}

/// A disturbance step rejected by a PI loop returns to 0: its peak is the largest deviation. For
/// `s/(s+1)^2` the response is `t e^{-t}`, peak `1/e` at `t = 1`.
#[test]
fn returning_response_reports_its_peak_deviation() {
    let i = info("s/(s+1)^2", Some(30.0));
    // (1e-6: the accuracy the simulation guarantees, issue 3)
    assert!(
        (i.peak.unwrap() - (-1f64).exp()).abs() < 1e-6 * (-1f64).exp(),
        "{:?}",
        i.peak
    );
    // a flat maximum: a value error e moves the peak time by ~sqrt(e / y"), here ~1e-4
    assert!(
        (i.peak_time.unwrap() - 1.0).abs() < 1e-3,
        "{:?}",
        i.peak_time
    );
    assert!(i.rise_time.is_none() && i.overshoot_pct.is_none());
}

#[test]
fn metrics_do_not_depend_on_the_output_grid() {
    let g = parse("2*exp(-0.1*s)/(0.1*s+1)").unwrap();
    let cl = g.feedback_unity().unwrap();
    let a = StepRequest::new(&cl)
        .horizon(10.0)
        .points(60)
        .run()
        .unwrap()
        .info;
    let b = StepRequest::new(&cl)
        .horizon(10.0)
        .points(6000)
        .run()
        .unwrap()
        .info;
    for (x, y) in [
        (a.rise_time, b.rise_time),
        (a.settling_time, b.settling_time),
        (a.peak_time, b.peak_time),
        (a.overshoot_pct, b.overshoot_pct),
    ] {
        assert!(
            (x.unwrap() - y.unwrap()).abs() < 1e-6 * y.unwrap().abs().max(1.0),
            "{x:?} vs {y:?}"
        );
    }
}

/// The notes are typed and serialise as the sentences the JSON output has always carried (the CLI's
/// snapshots hold the same text): an unstable model (`1/(s - 1)`, root `s = 1`) gets only `Unstable`; the
/// step of `1/(s + 1)` is `1 - e^{-t}`, which at the horizon `t = 1` is 0.632, outside the 2 % band and
/// below the 90 % rise threshold, so both the rise and the settling notes are given, the band as 2.000 %.
#[test]
fn step_notes_are_typed_and_serialise_as_their_sentences() {
    let un = StepRequest::new(&parse("1/(s-1)").unwrap())
        .horizon(2.0)
        .points(50)
        .run()
        .unwrap()
        .info;
    assert_eq!(un.notes, vec![StepNote::Unstable]);
    assert_eq!(
        serde_json::to_value(&un).unwrap()["notes"],
        serde_json::json!(["the model is unstable: the response does not settle; no step metrics"])
    );
    let short = info("1/(s+1)", Some(1.0));
    assert_eq!(
        short.notes,
        vec![
            StepNote::RiseNotReached,
            StepNote::NotSettled { band: 0.02 }
        ]
    );
    assert_eq!(
        serde_json::to_value(&short).unwrap()["notes"],
        serde_json::json!([
            "the response does not reach the rise thresholds within the horizon",
            "the response does not settle into the 2.000 % band within the horizon"
        ])
    );
}
