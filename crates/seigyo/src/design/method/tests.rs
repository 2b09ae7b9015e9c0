use super::*;

#[test]
fn the_method_names_are_the_serde_tags() {
    // MethodKind's table and Method's tags come from one macro list; check the generated pair agrees
    for (k, n) in MethodKind::ALL.iter().zip(MethodKind::NAMES) {
        assert_eq!(k.name(), *n);
    }
    assert_eq!(MethodKind::NAMES.len(), 6);
    assert_eq!(TuneRule::parse("zn-ultimate"), Ok(TuneRule::ZnUltimate));
    assert_eq!(
        TuneRule::parse("zn"),
        Err(Error::InvalidInput(
            "unknown rule 'zn' (zn-ultimate, zn-step, takahashi, cohen-coon, chr, amigo, simc, imc, kitamori, loopshape, optimal, spec)".into()
        ))
    );
}

use crate::design::Extras;

fn plant(e: &str) -> Tf {
    crate::expr::parse(e).unwrap()
}

/// Issue 18 item 7: a Smith predictor's delay margin. `e^{-s}/(s + 1)` with the perfect model and the PI
/// `(s + 1)/s` (the studio's "analyse as given" default, PM 68.2 deg) was shown with a delay margin of
/// 0 s. Independent truth: with an extra plant delay `d` the loop's characteristic equation is
/// `s + 1 - e^{-s} + e^{-(1 + d) s} = 0` (`Gc Gm = 1/s`); a root `s = jw` needs
/// `|1 + jw - e^{-jw}| = 1` (found here by bisection on a dense scan of w) and then `(1 + d) w` equals
/// the phase of `-(1 + jw - e^{-jw})`'s conjugate modulo 2 pi: the smallest positive `d` is the margin.
/// It also equals the phase margin over the crossover frequency (one gain crossover).
#[test]
fn smith_delay_margin_against_the_imaginary_axis_crossing() {
    let g = plant("exp(-1*s)/(s+1)");
    let m = Method::Smith(SmithParams {
        controller: Some(plant("(s+1)/s")),
        model: None,
        imc_lambda: None,
    });
    let d = m.design("smith", &Context::new(&g)).unwrap();
    let a = &d.analysis;
    assert!(a.closed_loop_stable && a.margins_meaningful());
    let dm = a.delay_margin_s.unwrap();
    // the crossing: |1 + jw - e^{-jw}| = 1
    let f = |w: f64| {
        let (re, im) = (1.0 - w.cos(), w + w.sin());
        (re * re + im * im).sqrt() - 1.0
    };
    let mut best = f64::INFINITY;
    let n = 200_000;
    for k in 0..n {
        let (mut lo, mut hi) = (
            1e-6 + 50.0 * k as f64 / n as f64,
            1e-6 + 50.0 * (k + 1) as f64 / n as f64,
        );
        if f(lo) * f(hi) > 0.0 {
            continue;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let w = 0.5 * (lo + hi);
        // e^{-j w (1 + d)} = -(1 + jw - e^{-jw}) = z: w (1 + d) = -arg z (mod 2 pi)
        let (zr, zi) = (-(1.0 - w.cos()), -(w + w.sin()));
        let phi = -zi.atan2(zr);
        for j in -3..20 {
            let d = (phi + 2.0 * std::f64::consts::PI * j as f64) / w - 1.0;
            if d > 0.0 {
                best = best.min(d);
            }
        }
    }
    assert!(
        (dm - best).abs() < 1e-7,
        "delay margin {dm}, crossing {best}"
    );
    assert!((best - 2.348451031).abs() < 1e-6, "{best}");
    let pm = a.phase_margin_deg.unwrap();
    assert!((pm - 68.185).abs() < 0.01, "{pm}");
    let wc = a.margins.crossings.gain[0].w_rad_s;
    assert!(
        (pm.to_radians() / wc - dm).abs() < 1e-6,
        "PM/wc {} vs {dm}",
        pm.to_radians() / wc
    );
}

/// Issue 18 item 7: the margins of an unstable closed loop are not stability margins. A P controller on
/// `e^{-0.1 s}/(0.1 s + 1)` is stable for `k` below the ultimate gain `sqrt(1 + x^2) = 2.2618` with
/// `x + atan x = pi` (`x = 0.1 w`): `k = 1` stable, `k = 3` not, though both have finite crossing figures.
#[test]
fn margins_of_an_unstable_loop_are_marked() {
    let g = plant("exp(-0.1*s)/(0.1*s+1)");
    let p = |k: f64| {
        Method::Pid(PidParams {
            kp: Some(k),
            ..Default::default()
        })
        .design("P", &Context::new(&g))
        .unwrap()
        .analysis
    };
    let (ok, bad) = (p(1.0), p(3.0));
    assert!(ok.closed_loop_stable && ok.margins_meaningful());
    assert!(!bad.closed_loop_stable && !bad.margins_meaningful());
    assert!(bad.gain_margin_db.is_some_and(|x| x < 0.0) && bad.delay_margin_s.is_none());
}

/// Issue 18 item 7: a pole-placement design with a negative derivative-filter constant says so. Seed
/// 000's `0.4 e^{-0.008 s}` at 80 Hz gives `tau_d < 0`: the controller's pole `s = -1/tau_d` (its
/// denominator `s (tau_d s + 1)`) is in the right half-plane; at 40 Hz `tau_d > 0` and no note.
#[test]
fn pole_placement_notes_a_negative_filter() {
    let g = plant("0.4*exp(-0.008*s)");
    let pp = |hz: f64| {
        Method::PolePlacement(PolePlacementParams {
            pole_hz: Some(hz),
            ..Default::default()
        })
        .design("pp", &Context::new(&g))
        .unwrap()
    };
    let d = pp(80.0);
    let Extras::PolePlacement {
        tau_d,
        controller_rhp_poles,
        warnings,
        ..
    } = &d.design
    else {
        panic!("{:?}", d.design)
    };
    let td = tau_d.unwrap();
    assert!(td < 0.0);
    assert_eq!(
        warnings,
        &vec![crate::pid::PlacementWarning::NegativeFilter { tau_d: td }]
    );
    assert!((controller_rhp_poles[0] + 1.0 / td).abs() < 1e-6 * controller_rhp_poles[0]);
    let text = warnings[0].to_string();
    assert!(
        text.contains("negative") && text.contains("unstable controller"),
        "{text}"
    );
    let ok = pp(40.0);
    let Extras::PolePlacement {
        tau_d, warnings, ..
    } = &ok.design
    else {
        panic!()
    };
    assert!(tau_d.unwrap() > 0.0 && warnings.is_empty());
    // serialised: the sentence; no key at all without warnings (results.json unchanged)
    let v = serde_json::to_value(&d).unwrap();
    assert_eq!(v["design"]["warnings"][0], serde_json::json!(text));
    assert!(
        serde_json::to_value(&ok).unwrap()["design"]
            .get("warnings")
            .is_none()
    );
}

/// Issue 18 item 7: which CDM targets can be set. Seed 003's DC motor (`Ap = 0.25 s^3 + 1.25 s^2 + s`,
/// `Bp = 1`) with `Ac = 1`, `Bc = k1 s + k0`: 3 unknowns (`k1`, `k0`, `a_0`) for the 4 coefficients of
/// `P`, so with `gamma_1`, `gamma_2` fixed `tau` follows (= 1, by hand: a_1 = 3.125 = a_0); a fixed
/// `tau` has no design and the design screen's "tau target" row always failed. With deg Ac = deg Bc = 2
/// (6 unknowns, 6 conditions) every target can be set. The problems name the key at fault, with the
/// message the design refuses with.
#[test]
fn cdm_targets_that_can_be_set() {
    let g = plant("1/(0.25*s^3+1.25*s^2+s)");
    let cdm = |ac: usize,
               bc: usize,
               gamma: Option<Vec<f64>>,
               tau: Option<f64>,
               range: Option<[f64; 2]>| CdmParams {
        ac_deg: Some(ac),
        bc_deg: Some(bc),
        gamma,
        tau,
        tau_range: range,
        ..Default::default()
    };
    let seed = cdm(0, 1, Some(vec![2.5, 2.0]), None, Some([1.0, 10.0]));
    let (st, pr) = seed.structure(&g).unwrap();
    assert_eq!((st.degree, st.unknowns, st.equations), (3, 3, 4));
    assert_eq!((st.gamma_count(), st.dependent_targets()), (2, 1));
    assert!(pr.is_empty());
    assert!(!seed.tau_settable(&g).unwrap());
    // tau fixed: refused, named tau (as given) or tau_range
    for (p, key) in [
        (cdm(0, 1, Some(vec![2.5, 2.0]), Some(1.1), None), "tau"),
        (
            cdm(0, 1, Some(vec![2.5, 2.0]), None, Some([1.1, 1.1])),
            "tau_range",
        ),
    ] {
        let (_, pr) = p.structure(&g).unwrap();
        assert_eq!(pr.len(), 1);
        assert_eq!(pr[0].key, key);
        let e = Method::Cdm(p).design("c", &Context::new(&g)).unwrap_err();
        assert!(
            e.to_string().ends_with(&pr[0].message),
            "{e} / {}",
            pr[0].message
        );
        assert!(
            pr[0].message.contains("3 unknowns")
                && pr[0].message.contains("4 coefficient conditions")
        );
    }
    // a gamma list of the wrong length: named gamma
    let (_, pr) = cdm(0, 1, Some(vec![2.5, 2.0, 2.0]), None, Some([1.0, 10.0]))
        .structure(&g)
        .unwrap();
    assert_eq!(pr[0].key, "gamma");
    assert!(
        pr[0].message.contains("give 2 stability indices"),
        "{}",
        pr[0].message
    );
    // enough freedom: tau settable, and a fixed tau designs
    let free = cdm(2, 2, None, Some(2.0), None);
    let (st, pr) = free.structure(&g).unwrap();
    assert_eq!(
        (st.unknowns, st.equations, st.dependent_targets()),
        (6, 6, 0)
    );
    assert!(pr.is_empty() && free.tau_settable(&g).unwrap());
    let d = Method::Cdm(free).design("c", &Context::new(&g)).unwrap();
    let Extras::Cdm { tau, .. } = d.design else {
        panic!()
    };
    assert!((tau - 2.0).abs() < 1e-6, "{tau}");
}
