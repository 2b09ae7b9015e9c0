use super::*;
use crate::discrete::*;

/// Discrete P loop `K/(z - 1)` (a sampled integrator): closed-loop pole `1 - K`, stable for `0 < K < 2`;
/// phase crossover at the Nyquist frequency where `L = -K/2`, so `GM = 2/K`.
#[test]
fn sampled_integrator_loop() {
    for k in [0.5, 1.0, 1.9, 2.1] {
        let l = DiscreteTf::new(Poly::constant(k), Poly::new([1.0, -1.0]), 0.1).unwrap();
        let m = discrete_margins(&l).unwrap();
        assert_eq!(m.margins.closed_loop_stable, k < 2.0, "K={k}");
        assert!(
            (m.margins.gain_margin.unwrap() - 2.0 / k).abs() < 1e-9,
            "{:?}",
            m.margins.gain_margin
        );
        assert!(
            (m.margins.phase_crossover_rad_s.unwrap() - core::f64::consts::PI / 0.1).abs() < 1e-6
        );
        // the shared Nyquist record, read on the unit circle: the open-loop pole z = 1 is on the circle
        // (frequency 0), none outside (P = 0); the closed-loop pole 1 - K is outside for K > 2 (Z = 1)
        let ny = &m.margins.nyquist;
        assert_eq!(ny.open_loop_rhp_poles, 0, "K={k}");
        assert_eq!(ny.open_loop_imaginary_poles_rad_s.len(), 1, "K={k}");
        assert!(ny.open_loop_imaginary_poles_rad_s[0].abs() < 1e-9, "K={k}");
        assert_eq!(ny.closed_loop_rhp_poles, Some(i64::from(k > 2.0)), "K={k}");
        assert_eq!(ny.encirclements_cw, i64::from(k > 2.0), "K={k}");
        assert_eq!(
            m.margins.phase_crossover_bound_rad_s,
            Some(core::f64::consts::PI / 0.1)
        );
        assert_eq!(m.ts, 0.1);
    }
    // K = 1.5: |L| = 1.5/(2 sin(wT/2)) = 1 at wT = 2 asin(0.75); PM = 90 - (wT/2 in degrees)
    let l = DiscreteTf::new(Poly::constant(1.5), Poly::new([1.0, -1.0]), 0.1).unwrap();
    let m = discrete_margins(&l).unwrap();
    let th = 2.0 * 0.75f64.asin();
    assert!((m.margins.gain_crossover_rad_s.unwrap() - th / 0.1).abs() < 1e-9);
    assert!((m.margins.phase_margin_deg.unwrap() - (90.0 - (th / 2.0).to_degrees())).abs() < 1e-9);
    // the one gain crossover's delay margin: PM (rad) / wc = (pi/2 - th/2) / (th/T)
    assert_eq!(m.margins.crossings.gain.len(), 1);
    let dm = (core::f64::consts::FRAC_PI_2 - th / 2.0) / (th / 0.1);
    assert!((m.margins.crossings.gain[0].delay_margin_s - dm).abs() < 1e-9);
    assert!((m.margins.delay_margin_s.unwrap() - dm).abs() < 1e-9);
    let h = DiscreteTf::new(Poly::constant(0.5), Poly::new([1.0, -0.5]), 0.1).unwrap();
    let y = h.step(30);
    // y[0] = 0, y[k] = 1 - 0.5^k
    assert_eq!(y[0], 0.0);
    assert!((y[5] - (1.0 - 0.5f64.powi(5))).abs() < 1e-15);
    assert!(h.stability().unwrap().stable && (h.dc_gain().unwrap() - 1.0).abs() < 1e-15);
}

/// The ZOH discretization of a stable continuous loop keeps stability for a small sample time and its
/// phase margin approaches the continuous one less the hold's lag `w T/2`.
#[test]
fn zoh_margins_approach_the_continuous_ones() {
    let g = crate::expr::parse("2*exp(-0.1*s)/(0.1*s+1)").unwrap();
    let mc = crate::freq::margins(&g).unwrap();
    let d = c2d(&g, 0.001, Method::Zoh, FractionalDelay::Thiran)
        .unwrap()
        .tf;
    let md = discrete_margins(&d).unwrap();
    assert!(md.margins.closed_loop_stable);
    let wc = mc.gain_crossover_rad_s.unwrap();
    let expected_pm = mc.phase_margin_deg.unwrap() - (wc * 0.001 / 2.0).to_degrees();
    assert!(
        (md.margins.phase_margin_deg.unwrap() - expected_pm).abs() < 0.05,
        "{:?} vs {expected_pm}",
        md.margins.phase_margin_deg
    );
    assert!((md.margins.gain_crossover_rad_s.unwrap() - wc).abs() < 1e-3 * wc);
}
