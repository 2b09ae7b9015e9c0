use super::*;

/// The request runs exactly the variant it stands for (bit-identical metrics and samples).
#[test]
fn step_request_equals_the_variants() {
    let g = crate::expr::parse("exp(-0.2*s)/(s^2+0.8*s+1)").unwrap();
    let opt = StepOptions::default();
    let a = step_analysis(&g, Some(20.0), 201, &opt).unwrap();
    let b = StepRequest::new(&g)
        .horizon(20.0)
        .points(201)
        .run()
        .unwrap();
    assert_eq!(a.response.y, b.response.y);
    assert_eq!(a.info.settling_time, b.info.settling_time);
    let roots = crate::stability::characteristic_roots(g.den(), 3).unwrap();
    let c = step_analysis_coarse(&g, None, 100, &opt, &roots).unwrap();
    let d = StepRequest::new(&g)
        .points(100)
        .roots(&roots)
        .coarse()
        .run()
        .unwrap();
    assert_eq!(c.response.y, d.response.y);
    assert_eq!(c.info.iae, d.info.iae);
    // Bad requests are refused before any work.
    let bad = StepOptions {
        settling_band: 1.5,
        ..opt
    };
    let e = StepRequest::new(&g).options(bad).run().unwrap_err();
    assert!(e.is_input_error());
}
use crate::expr::parse;

/// First order plus delay: `y(t) = K (1 - e^{-(t-L)/T})` for `t >= L`.
#[test]
fn foptd_step_is_exact() {
    let (k, tt, l) = (2.0, 0.7, 0.33);
    let g = parse(&format!("{k}*exp(-{l}*s)/({tt}*s+1)")).unwrap();
    let r = step(&g, 5.0, 1001).unwrap();
    for (t, y) in r.t.iter().zip(r.y.iter()) {
        let want = if *t < l {
            0.0
        } else {
            k * (1.0 - (-(t - l) / tt).exp())
        };
        assert!(
            (y - want).abs() <= 1e-6 * want.abs().max(1e-3),
            "t={t}: {y} vs {want}"
        );
    }
}
