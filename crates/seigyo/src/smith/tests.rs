use super::*;
use crate::expr::parse;

fn pi_loop(k: f64) -> (Tf, SmithPredictor) {
    // Gc = k (s + 1)/s on G = e^{-s}/(s + 1): the delay-free loop Gc G = k/s, T0 = k/(s + k)
    let g = parse("exp(-1*s)/(s+1)").unwrap();
    let gc = parse(&format!("{k}*(s+1)/s")).unwrap();
    let sp = SmithPredictor::new(gc, &g).unwrap();
    (g, sp)
}

/// Seed 002 eqs. 17–19 with a perfect model: the delay leaves the characteristic equation.
#[test]
fn perfect_model_loops() {
    let g = parse("2*exp(-0.5*s)/((s+1)*(0.3*s+1))").unwrap();
    let gc = parse("1.5*(s+1)/s").unwrap();
    let sp = SmithPredictor::new(gc.clone(), &g).unwrap();
    let lp = loops(&g, &sp).unwrap();
    let g0 = parse("2/((s+1)*(0.3*s+1))").unwrap();
    let l0 = gc.mul(&g0).unwrap();
    for w in [0.05, 0.7, 3.0, 20.0] {
        let s = C64::new(0.0, w);
        let e = (-0.5 * s).exp();
        let (l, gw) = (l0.eval_jw(w), g0.eval_jw(w));
        let t = l * e / (1.0 + l);
        let d = gw * e / (1.0 + l) * (1.0 + l * (1.0 - e));
        assert!(
            (lp.reference.eval_jw(w) - t).norm() < 1e-12 * t.norm(),
            "{w}"
        );
        assert!(
            (lp.disturbance.eval_jw(w) - d).norm() < 1e-12 * d.norm(),
            "{w}"
        );
    }
    // eq. 18: 1 + Gc G = 0, a polynomial
    let x = lp.reference.den().as_poly().expect("the delay cancels");
    // (the PI zero cancels the plant pole at -1, which stays a closed-loop root)
    let want = &Poly::new([1.0, 1.0])
        * &(&(&Poly::new([1.0, 0.0]) * &Poly::new([0.3, 1.0])) + &Poly::constant(3.0));
    assert_eq!(x.degree(), 3);
    let r = x.leading() / want.leading();
    for k in 0..=3 {
        assert!((x.coeff(k) - r * want.coeff(k)).abs() < 1e-12);
    }
    // the plant modes the predictor cannot move (the model's and the plant's common factor)
    assert_eq!(verdict(&g, &sp).unwrap().hidden_poles.len(), 2);
}

/// The exact mismatch range, checked by the characteristic roots just inside and outside both ends; the
/// seed's bound (eqs. 22–24 on `T0 = k/(s + k)`: `w0 = sqrt(3) k`, `beta = 1`, so
/// `|dL| < 2/(sqrt(3) k) asin(1/2) = pi/(3 sqrt(3) k)`) in closed form, inside the exact range; the delay
/// margin of the loop equals the range's upper end.
#[test]
fn mismatch_range_by_roots_and_bound() {
    for k in [0.5, 1.0, 5.0] {
        let (g, sp) = pi_loop(k);
        let m = mismatch(&sp).unwrap();
        let [lo, hi] = m.delay_mismatch_range_s;
        let bound = m.mismatch_bound_s.unwrap();
        let closed = core::f64::consts::PI / (3.0 * 3f64.sqrt() * k);
        assert!(
            (bound - closed).abs() < 1e-10 * closed,
            "{k}: {bound} vs {closed}"
        );
        // (lo = -1 = -L: stable down to no delay; the bound need not be below L)
        assert!(
            bound <= hi && (lo == -1.0 || bound <= -lo),
            "{k}: {bound} outside [{lo}, {hi}]"
        );
        let stable = |dl: f64| {
            crate::stability::characteristic_roots(&sp.characteristic(1.0 + dl).unwrap(), 3)
                .unwrap()
                .stable
        };
        assert!(stable(0.999 * hi) && !stable(1.001 * hi), "{k}: hi {hi}");
        if lo > -1.0 {
            assert!(stable(0.999 * lo) && !stable(1.001 * lo), "{k}: lo {lo}");
        } else {
            assert!(stable(-0.999), "{k}: stable down to no delay");
        }
        // the delay margin from the loop's crossovers is the same number
        let lp = loops(&g, &sp).unwrap();
        let mg = crate::freq::margins(&lp.open_loop).unwrap();
        let dm = mg
            .crossings
            .gain
            .iter()
            .map(|c| c.delay_margin_s)
            .fold(f64::INFINITY, f64::min);
        assert!((dm - hi).abs() < 1e-7 * hi, "{k}: {dm} vs {hi}");
    }
    // k = 5: both ends finite (seed 002 Fig. 6: a fast loop tolerates little mismatch either way)
    let [lo, hi] = mismatch(&pi_loop(5.0).1).unwrap().delay_mismatch_range_s;
    assert!(
        (lo + 0.321426).abs() < 1e-5 && (hi - 0.298201).abs() < 1e-5,
        "{lo} {hi}"
    );
}

/// Seed 002 Fig. 7 / eq. 27: a low-pass `H = K/(T s + 1)` in the measurement path. With `K < 1` it
/// widens the stable mismatch range here (k = 1: 2.35 s -> 2.73 s for K = 0.8, T = 0.5), but with
/// `K = 1` (no steady-state error) the same `T` narrows it (2.35 -> 1.95 s): the widening the seed shows
/// comes with the static gain `1/K` of the reference response.
#[test]
fn filtered_predictor() {
    let (g, sp) = pi_loop(1.0);
    let plain = mismatch(&sp).unwrap().delay_mismatch_range_s[1];
    let with = |kh: f64, th: f64| {
        let h = parse(&format!("{kh}/({th}*s+1)")).unwrap();
        let f = pi_loop(1.0).1.with_filter(h).unwrap();
        (mismatch(&f).unwrap(), f)
    };
    let (m08, f08) = with(0.8, 0.5);
    let (m10, _) = with(1.0, 0.5);
    assert!(
        m08.delay_mismatch_range_s[1] > 1.1 * plain,
        "{m08:?} vs {plain}"
    );
    assert!(
        m10.delay_mismatch_range_s[1] < 0.9 * plain,
        "{m10:?} vs {plain}"
    );
    // the reference response's static gain is 1/K
    let lp = loops(&g, &f08).unwrap();
    assert!((lp.reference.dc_gain().unwrap() - 1.25).abs() < 1e-12);
    // checked by roots
    let hi = m08.delay_mismatch_range_s[1];
    let st = |dl: f64| {
        let p = parse(&format!("exp(-{}*s)/(s+1)", 1.0 + dl)).unwrap();
        let lp = loops(&p, &f08).unwrap();
        crate::stability::characteristic_roots(lp.reference.den(), 3)
            .unwrap()
            .stable
    };
    assert!(st(0.999 * hi) && !st(1.001 * hi));
}

/// IMC: with a perfect model the reference loop is `e^{-Ls}/(lambda s + 1)^r`.
#[test]
fn imc_reference_loop() {
    let g = parse("2*exp(-0.4*s)/((s+1)*(0.2*s+1))").unwrap();
    let sp = imc(&g, 0.3).unwrap();
    let lp = loops(&g, &sp).unwrap();
    for w in [0.1, 1.0, 4.0, 30.0] {
        let s = C64::new(0.0, w);
        let want = (-0.4 * s).exp() / (0.3 * s + 1.0).powi(2);
        assert!((lp.reference.eval_jw(w) - want).norm() < 1e-12, "{w}");
    }
    let e = imc(&parse("(1-s)*exp(-s)/(s+1)^2").unwrap(), 0.5).err();
    assert!(
        matches!(&e, Some(Error::Unsupported(m)) if m.contains("zero 1+0i")),
        "{e:?}"
    );
    let e = imc(&parse("exp(-s)/(s-1)").unwrap(), 0.5).err();
    assert!(
        matches!(&e, Some(Error::Unsupported(m)) if m.contains("pole 1+0i")),
        "{e:?}"
    );
    let e = imc(&g, 0.0).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("lambda")),
        "{e:?}"
    );
    let a = analyze(&g, &sp, &crate::time::StepOptions::default(), 500).unwrap();
    let r = a.analysis.responses.as_ref().unwrap();
    assert!(a.verdict().unwrap().stable && r.reference.info.overshoot_pct.unwrap() < 1e-6);
}

/// The rightmost root crosses zero at the ends of the exact range.
#[test]
fn rightmost_root_changes_sign_at_the_range() {
    let (_, sp) = pi_loop(5.0);
    let [lo, hi] = mismatch(&sp).unwrap().delay_mismatch_range_s;
    let r = rightmost_root_against_mismatch(&sp, &[0.99 * lo, 1.01 * lo, 0.99 * hi, 1.01 * hi])
        .unwrap();
    assert!(
        r[0] < 0.0 && r[1] > 0.0 && r[2] < 0.0 && r[3] > 0.0,
        "{r:?}"
    );
    let e = rightmost_root_against_mismatch(&sp, &[-2.0]).err();
    assert!(
        matches!(&e, Some(Error::InvalidInput(m)) if m.contains("mismatch -2 s")),
        "{e:?}"
    );
}

/// Issue 13 item 8: a Smith predictor around an unstable or integrating plant is not internally
/// stable whatever the controller. Independent truth: the full characteristic equation is
/// `Dm (Dc Dm + Nc Nm) = 0` for a perfect model (eq. 18 times the hidden factor `Dm`), so for
/// `e^{-s}/(s - 1)` the root `s = 1` stays (with `Gc = 2`, `X = s + 1`), and for `e^{-s}/s` the root
/// `s = 0` stays (with `Gc = 1`, `X = s + 1`).
#[test]
fn hidden_modes_decide_the_verdict() {
    for (plant, gc, hidden) in [("exp(-s)/(s-1)", "2", 1.0), ("exp(-s)/s", "1", 0.0)] {
        let g = parse(plant).unwrap();
        let sp = SmithPredictor::new(parse(gc).unwrap(), &g).unwrap();
        let v = verdict(&g, &sp).unwrap();
        assert!(!v.stable, "{plant}: {v:?}");
        assert!(v.delay_margin_s.is_none(), "{plant}");
        assert_eq!(v.hidden_poles.len(), 1);
        assert!(
            (v.hidden_poles[0].re - hidden).abs() < 1e-12,
            "{plant}: {v:?}"
        );
        // X = s + 1: the visible roots alone would say stable
        assert!(
            v.roots.stable && (v.roots.spectral_abscissa + 1.0).abs() < 1e-9,
            "{v:?}"
        );
        assert!(v.spectral_abscissa >= hidden);
        let e = mismatch(&sp).err();
        let pole = format!("the pole {hidden}:");
        assert!(
            matches!(&e, Some(Error::Unsupported(m)) if m.contains(&pole) && m.contains("hidden mode")),
            "{plant}: {e:?}"
        );
        let a = analyze(&g, &sp, &crate::time::StepOptions::default(), 300).unwrap();
        assert!(!a.verdict().unwrap().stable && a.mismatch.is_none());
        assert!(a.analysis.step.is_none() && a.analysis.responses.is_none() && !a.notes.is_empty());
    }
    // the integrator's hidden mode: the input-disturbance step is never rejected. By hand,
    // Y/D = e^{-s} Aeq/(s X) with Aeq = s + 1 - e^{-s}, X = s + 1: y(inf) = Aeq'(0)/X(0) = 2
    let g = parse("exp(-s)/s").unwrap();
    let sp = SmithPredictor::new(parse("1").unwrap(), &g).unwrap();
    let lp = loops(&g, &sp).unwrap();
    let y = crate::time::simulate(
        &lp.disturbance,
        &crate::time::Input::Step,
        &crate::time::time_grid(40.0, 401),
        None,
    )
    .unwrap()
    .y;
    assert!((y[400] - 2.0).abs() < 1e-6, "{}", y[400]);
}

/// Issue 13 item 15: the delay margin of the loop as it is. Plant `e^{-2.55 s}/(s + 1)`, model
/// `e^{-s}/(s + 1)`, `Gc = 2 (s + 1)/s`. Two independent truths: (1) for the model's rational part the
/// stable mismatch range `(lo, hi)` around `Lm = 1` gives the margin `1 + hi - 2.55`; (2) bisection on
/// the verdict of the exact characteristic roots (stable at `2.55 + dt`?) to 1e-9 s.
#[test]
fn delay_margin_of_the_actual_loop() {
    let model = parse("exp(-1*s)/(s+1)").unwrap();
    let sp = SmithPredictor::new(parse("2*(s+1)/s").unwrap(), &model).unwrap();
    let hi = mismatch(&sp).unwrap().delay_mismatch_range_s[1];
    let stable_at = |tau: f64| {
        let q = sp.characteristic(tau).unwrap();
        crate::stability::characteristic_roots(&q, 3)
            .unwrap()
            .stable
    };
    let mut cases = 0;
    for tau in [0.3, 1.0, 1.7, 2.55] {
        let p = parse(&format!("exp(-{tau}*s)/(s+1)")).unwrap();
        let v = verdict(&p, &sp).unwrap();
        assert!(v.stable, "{tau}: {v:?}");
        assert!((v.current_mismatch_s - (tau - 1.0)).abs() < 1e-15);
        let dm = v.delay_margin_s.unwrap();
        assert!(
            (dm - (1.0 + hi - tau)).abs() < 1e-7,
            "{tau}: {dm} vs {}",
            1.0 + hi - tau
        );
        // bisection on the roots' verdict
        let (mut lo_t, mut hi_t) = (tau, tau + 2.0 * dm + 1.0);
        assert!(stable_at(lo_t) && !stable_at(hi_t));
        while hi_t - lo_t > 1e-9 {
            let mid = 0.5 * (lo_t + hi_t);
            if stable_at(mid) {
                lo_t = mid;
            } else {
                hi_t = mid;
            }
        }
        assert!(
            (lo_t - tau - dm).abs() < 1e-6,
            "{tau}: bisection {} vs {dm}",
            lo_t - tau
        );
        cases += 1;
    }
    eprintln!("delay margin checked by bisection on {cases} loops");
    // the case: about 0.077 s, not the 1.627 s of the mismatch range
    let p = parse("exp(-2.55*s)/(s+1)").unwrap();
    let dm = verdict(&p, &sp).unwrap().delay_margin_s.unwrap();
    assert!(dm < 0.1 && (hi - 1.627235).abs() < 1e-5, "{dm} {hi}");
    // a plant whose rational part differs from the model's: bisection only
    let p = parse("exp(-1.2*s)/((s+1)*(0.1*s+1))").unwrap();
    let v = verdict(&p, &sp).unwrap();
    let dm = v.delay_margin_s.unwrap();
    let st = |t: f64| {
        let p = parse(&format!("exp(-{t}*s)/((s+1)*(0.1*s+1))")).unwrap();
        verdict(&p, &sp).unwrap().roots.stable
    };
    assert!(st(1.2 + 0.999 * dm) && !st(1.2 + 1.001 * dm), "{dm}");
}

/// Issue 14: the verdict, notes and warnings are typed, and serialise as the same sentences as before.
/// Independent truth: the hidden modes of `hidden_modes_decide_the_verdict` (`s = 1` for `e^{-s}/(s - 1)`,
/// `s = 0` for `e^{-s}/s`) and, for the stable `pi_loop(2)` (perfect model: `Dc Dm + Nc Nm =
/// s (s + 1) + 2 (s + 1) = (s + 1)(s + 2)`, hidden pole -1), the abscissa -1 to 1e-9; with a filter
/// `H != 1` the seed 002 bound does not apply (its derivation assumes H = 1).
#[test]
fn verdict_and_notes_are_typed() {
    let g = parse("exp(-s)/(s-1)").unwrap();
    let sp = SmithPredictor::new(parse("2").unwrap(), &g).unwrap();
    let a = analyze(&g, &sp, &crate::time::StepOptions::default(), 300).unwrap();
    match a.verdict().unwrap().reason {
        SmithStability::HiddenUnstablePole { pole } => {
            assert!((pole.re - 1.0).abs() < 1e-12 && pole.im == 0.0, "{pole}")
        }
        ref r => panic!("{r:?}"),
    }
    assert!(
        a.notes
            .iter()
            .any(|n| matches!(n, SmithNote::NoMismatchRange { .. }))
    );
    assert!(a.notes.iter().any(|n| matches!(
        n,
        SmithNote::NoSteps {
            verdict: SmithStability::HiddenUnstablePole { .. }
        }
    )));
    // the JSON text is the sentence
    let j = serde_json::to_value(&a.notes).unwrap();
    assert_eq!(
        j[1].as_str().unwrap(),
        "no step responses: the closed loop is NOT stable: the unstable plant pole 1 is a hidden mode of the Smith predictor (a root of the characteristic equation whatever the controller)"
    );
    let g = parse("exp(-s)/s").unwrap();
    let sp = SmithPredictor::new(parse("1").unwrap(), &g).unwrap();
    assert_eq!(
        verdict(&g, &sp).unwrap().reason,
        SmithStability::HiddenIntegrator
    );

    let (g, sp) = pi_loop(2.0);
    match verdict(&g, &sp).unwrap().reason {
        SmithStability::Stable { spectral_abscissa } => {
            assert!(
                (spectral_abscissa + 1.0).abs() < 1e-9,
                "{spectral_abscissa}"
            )
        }
        r => panic!("{r:?}"),
    }
    // the filter of `filtered_predictor` (its nominal loop is stable there)
    let f = pi_loop(1.0)
        .1
        .with_filter(parse("0.8/(0.5*s+1)").unwrap())
        .unwrap();
    let m = mismatch(&f).unwrap();
    assert!(
        m.warnings.contains(&SmithWarning::BoundNeedsPlainPredictor),
        "{m:?}"
    );
    assert_eq!(
        serde_json::to_value(&m.warnings).unwrap()[m.warnings.len() - 1],
        "the bound of seed 002 eqs. 22–24 is derived for the plain predictor (H = 1); with a filter only the exact range applies"
    );
}
